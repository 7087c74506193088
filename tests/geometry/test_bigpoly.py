"""The large-convex-polygon path gives what the general polygon analysis gives."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from mgfe_lsp.geometry.bigpoly import MIN_VERTICES, large_convex_polygon
from mgfe_lsp.geometry.polygon import analyse_polygon


def _polygon(n: int, seed: int, warp: float, star: bool, scale: float, shift: float) -> np.ndarray:
    """A convex polygon (an ellipse, jittered angles) or, with `star`, one with reflex corners."""
    rng = np.random.default_rng(seed)
    angles = np.linspace(0, 2 * math.pi, n, endpoint=False)
    angles += rng.uniform(-0.3, 0.3) * (2 * math.pi / n) * rng.uniform(size=n)
    radii = np.where(np.arange(n) % 2, 0.4, 1.0) if star else np.ones(n)
    a, b = 1.0, rng.uniform(0.2, 1.0)
    ring = np.stack([a * radii * np.cos(angles), b * radii * np.sin(angles),
                     warp * rng.normal(size=n)], 1)  # fmt: skip
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))  # a random rotation (or reflection)
    return (ring @ q.T) * scale + shift


@settings(max_examples=60, deadline=None)
@given(
    st.integers(MIN_VERTICES, 90),
    st.integers(0, 2**31),
    st.sampled_from([0.0, 1e-5, 1e-2]),
    st.booleans(),
    st.sampled_from([1.0, 1e-4, 1e5]),
    st.sampled_from([0.0, 3.0, 1e6]),
)
def test_fast_result_is_the_general_one(n, seed, warp, star, scale, shift):
    pts = _polygon(n, seed, warp, star, scale, shift)
    names = [f"v{i}" for i in range(n)]
    fast = large_convex_polygon(names, pts)
    full = analyse_polygon(names, pts)
    if star:
        assert fast is None
        return
    assert fast is not None  # the path really is exercised
    assert full.ok and fast.ok
    assert [k for k, _ in fast.issues] == [k for k, _ in full.issues]
    assert fast.names == full.names
    assert len(fast.contours) == len(full.contours) == 1
    assert np.array_equal(fast.contours[0], full.contours[0])
    for field in ("origin", "axes", "points", "local_points"):
        assert np.allclose(
            getattr(fast, field), getattr(full, field), rtol=1e-12, atol=1e-12 * scale
        )
    for field in ("extent", "area", "planarity", "min_edge"):
        assert math.isclose(getattr(fast, field), getattr(full, field), rel_tol=1e-9,
                            abs_tol=1e-15)  # fmt: skip


def test_seams_welds_and_small_faces_take_the_general_path():
    pts = _polygon(40, 1, 0.0, False, 1.0, 0.0)
    names = [f"v{i}" for i in range(40)]
    assert large_convex_polygon(names, pts) is not None
    assert large_convex_polygon(names[:-1] + ["v0"], pts) is None  # a name comes back
    welded = pts.copy()
    welded[5] = welded[4] + 1e-14
    assert large_convex_polygon(names, welded) is None
    assert large_convex_polygon(names[:8], pts[:8]) is None
    assert large_convex_polygon(names[::-1], pts[::-1]) is not None  # clockwise is convex too
