"""The plain-Python path for faces of 5 to 48 vertices agrees with the general analysis
wherever it answers, answers for the common shapes, and the lint path built on it finds what
the full analysis finds (minus the checker's own findings)."""

from __future__ import annotations

import math
import random

import numpy as np
import pytest
from geomkit import prim, vertex

from mgfe_lsp.geometry import ConfirmCache, check_primitives, mesh_scene
from mgfe_lsp.geometry.checks import TransformInfo, lint_small_face
from mgfe_lsp.geometry.midpoly import mid_polygon
from mgfe_lsp.geometry.polygon import analyse_polygon
from mgfe_lsp.rules.geometry import CHECKER_FACE_KINDS, polygon_issue

CHECKER_CODES = {
    found[0].code for k in CHECKER_FACE_KINDS if (found := polygon_issue(k, "", False, False))
}


def _place(rng: random.Random, pts2: np.ndarray) -> np.ndarray:
    q, _ = np.linalg.qr(np.array([[rng.gauss(0, 1) for _ in range(3)] for _ in range(3)]))
    scale = 10 ** rng.uniform(-4, 4)
    return pts2 @ q.T * scale + np.array([rng.uniform(-1e3, 1e3) for _ in range(3)])


def _random_polygon(rng: random.Random) -> np.ndarray:
    k = rng.choice((rng.randint(5, 15), rng.randint(5, 48)))
    kind = rng.random()
    if kind < 0.3:  # convex
        angles = sorted(rng.uniform(0, 2 * np.pi) for _ in range(k))
        pts2 = np.array([[np.cos(a), np.sin(a), 0.0] for a in angles])
    elif kind < 0.6:  # star-shaped about the centre: concave, simple
        angles = sorted(rng.uniform(0, 2 * np.pi) for _ in range(k))
        radii = [rng.uniform(0.2, 1.0) for _ in range(k)]
        pts2 = np.array(
            [[r * np.cos(a), r * np.sin(a), 0.0] for a, r in zip(angles, radii, strict=True)]
        )
    elif kind < 0.8:  # on a small grid: collinear runs, touches, crossings, bow-ties
        pts2 = np.array([[rng.randint(0, 3), rng.randint(0, 3), 0.0] for _ in range(k)])
    elif kind < 0.9:  # axis-aligned, with notches cut from the top: L, U and comb rooms
        cuts = sorted(rng.sample(range(1, 20), 2 * rng.randint(1, 2)), reverse=True)
        top = [(20, 5)]
        for right, left in zip(cuts[::2], cuts[1::2], strict=True):
            depth = rng.choice((2, 3, 5))  # 5: the notch reaches the bottom edge (touches)
            top += [(right, 5), (right, 5 - depth), (left, 5 - depth), (left, 5)]
        pts2 = np.array([(0, 0, 0), (20, 0, 0)] + [(x, y, 0) for x, y in top] + [(0, 5, 0)],
                        dtype=float)  # fmt: skip
    else:  # a convex polygon with one vertex lifted or pushed onto an edge
        angles = [2 * np.pi * i / k for i in range(k)]
        pts2 = np.array([[np.cos(a), np.sin(a), 0.0] for a in angles])
        i = rng.randrange(k)
        if rng.random() < 0.5:
            pts2[i, 2] = rng.choice((1e-4, 1e-3, 0.3))
        else:
            pts2[i] = (pts2[i - 1] + pts2[(i + 1) % k]) / 2 + rng.choice((0.0, 1e-10, 1e-6))
    return _place(rng, pts2)


def test_mid_path_matches_general_path():
    rng = random.Random(13)
    taken = concave = 0
    for _ in range(1500):
        pts = _random_polygon(rng)
        names = [f"p{i}" for i in range(len(pts))]
        mid = mid_polygon(names, pts)
        slow = analyse_polygon(names, pts, fast=False)
        if mid is None:
            continue
        taken += 1
        assert slow.ok, "the plain path proved simple a polygon the general path rejects"
        assert mid.issues == slow.issues
        assert [c.tolist() for c in mid.contours] == [c.tolist() for c in slow.contours]
        for a, b in ((mid.points, slow.points), (mid.axes, slow.axes)):
            assert np.allclose(a, b, rtol=1e-9, atol=1e-9 * mid.extent)
        assert np.allclose(mid.origin, slow.origin)
        assert mid.area == pytest.approx(slow.area, rel=1e-9)
        assert mid.min_edge == pytest.approx(slow.min_edge, rel=1e-9)
        assert mid.planarity == pytest.approx(slow.planarity, abs=1e-12)
        concave += abs(mid.area) < 0.99 * _hull_area(mid.points[:, :2])
    assert taken > 500 and concave > 100  # it answered, for concave faces too


def _holed(rng: random.Random) -> tuple[list[str], np.ndarray, list[int] | None]:
    """An outline with holes, as `fh` contours or as one `f` with seams into each hole:
    inside, outside, overlapping or touching the outline, either way round."""
    n = rng.randint(3, 8)
    names = [f"o{i}" for i in range(n)]
    pts = [(np.cos(2 * np.pi * i / n), np.sin(2 * np.pi * i / n)) for i in range(n)]
    seams = rng.random() < 0.5
    holes: list[int] = []
    count = rng.randint(1, 2)
    if seams:
        names.append("o0")  # back to the start, then along a seam into each hole
        pts.append(pts[0])
    for h in range(count):
        m = rng.randint(3, 5)
        r = rng.choice((0.2, 0.2, 0.3, 0.9, 1.2))
        cx, cy = rng.choice(((0.0, 0.0), (0.35, 0.0), (-0.35, 0.1), (0.8, 0.0), (3.0, 0.0)))
        ring = [(cx + r * np.cos(2 * np.pi * i / m), cy + r * np.sin(2 * np.pi * i / m))
                for i in range(m)]  # fmt: skip
        if rng.random() < 0.8:
            ring = ring[::-1]  # clockwise, as holes go
        holes.append(len(names))
        names += [f"h{h}_{i}" for i in range(m)]
        pts += ring
        if seams:
            names.append(f"h{h}_0")
            pts.append(ring[0])
            if h < count - 1:
                names.append("o0")
                pts.append(pts[0])
    xyz = np.array([(x, y, rng.choice((0.0, 0.0, 0.0, 1e-3))) for x, y in pts])
    return names, _place(rng, xyz), None if seams else holes


def test_mid_path_matches_general_path_with_holes_and_seams():
    rng = random.Random(19)
    taken = 0
    kinds: set[str] = set()
    for _ in range(1500):
        names, pts, holes = _holed(rng)
        mid = mid_polygon(names, pts, holes)
        slow = analyse_polygon(names, pts, holes, fast=False)
        if mid is None:
            continue
        taken += 1
        kinds |= {kind for kind, _ in mid.issues}
        assert slow.ok
        assert mid.issues == slow.issues
        assert mid.names == slow.names
        assert [c.tolist() for c in mid.contours] == [c.tolist() for c in slow.contours]
        for a, b in ((mid.points, slow.points), (mid.axes, slow.axes)):
            assert np.allclose(a, b, rtol=1e-9, atol=1e-9 * mid.extent)
        assert np.allclose(mid.local_points, slow.local_points)
        assert mid.area == pytest.approx(slow.area, rel=1e-9)
        assert mid.min_edge == pytest.approx(slow.min_edge, rel=1e-9)
        assert mid.planarity == pytest.approx(slow.planarity, abs=1e-12)
    assert taken > 250 and "hole-direction" in kinds


def _hull_area(xy: np.ndarray) -> float:
    pts = sorted(map(tuple, xy))
    hull: list[tuple[float, float]] = []
    for seq in (pts, pts[::-1]):
        part: list[tuple[float, float]] = []
        for p in seq:
            while len(part) >= 2:
                (ax, ay), (bx, by) = part[-2], part[-1]
                if (bx - ax) * (p[1] - ay) - (by - ay) * (p[0] - ax) > 0:
                    break
                part.pop()
            part.append(p)
        hull += part[:-1]
    pairs = zip(hull, hull[1:] + hull[:1], strict=True)
    return 0.5 * abs(sum(a[0] * b[1] - b[0] * a[1] for a, b in pairs))


@pytest.mark.parametrize(
    "pts",
    [
        # A bow-tie pentagon, a comb whose tooth touches the back, a vertex on a far edge,
        # an edge running back over its neighbour, two vertices welded.
        [(0, 0, 0), (2, 2, 0), (2, 0, 0), (0, 2, 0), (-1, 1, 0)],
        [(0, 0, 0), (4, 0, 0), (4, 3, 0), (3, 3, 0), (3, 0, 0), (2, 3, 0), (0, 3, 0)],
        [(0, 0, 0), (4, 0, 0), (4, 2, 0), (2, 0, 0), (0, 2, 0)],
        [(0, 0, 0), (4, 0, 0), (2, 0, 0), (2, 2, 0), (0, 2, 0)],
        [(0, 0, 0), (1, 0, 0), (1, 1e-14, 0), (1, 1, 0), (0, 1, 0)],
    ],
)
def test_what_the_mid_path_leaves_to_the_general_path(pts):
    names = [f"p{i}" for i in range(len(pts))]
    assert mid_polygon(names, np.array(pts, dtype=float)) is None


@pytest.mark.parametrize("bad", [math.nan, math.inf, 1e200])
def test_unusable_numbers_are_left_to_the_full_analysis(bad):
    pts = [(0, 0, 0), (2, 0, 0), (2, 1, 0), (1, 1, 0), (1, 2, bad), (0, 2, 0)]
    p = prim("f", [vertex(x) for x in pts], [], closed=False)
    assert mid_polygon([f"p{i}" for i in range(6)], pts) is None
    assert lint_small_face(p, TransformInfo(), []) is None
    assert {d.code for d in check_primitives([p], cache=ConfirmCache())} == {"MG601"}


def test_an_l_shaped_room_is_decided_in_plain_python_and_meshes_as_before():
    pts = [(0, 0, 0), (2, 0, 0), (2, 1, 0), (1, 1, 0), (1, 2, 0), (0, 2, 0)]
    names = [f"p{i}" for i in range(6)]
    mid = mid_polygon(names, np.array(pts, dtype=float))
    assert mid is not None and mid.ok and mid.area == pytest.approx(3.0)
    p = prim("f", [vertex(x) for x in pts], [], closed=False)
    assert lint_small_face(p, TransformInfo(), []) == 4
    m = mesh_scene([p], 0.1)
    a, b, c = (m.vertices[m.faces[:, i]] for i in range(3))
    assert len(m.faces) == 4 and 0.5 * np.cross(b - a, c - a)[:, 2].sum() == pytest.approx(3.0)


def test_the_lint_path_agrees_with_the_full_analysis():
    rng = random.Random(17)
    compared = 0
    for _ in range(400):
        pts = _random_polygon(rng)
        p = prim("f", [vertex(x) for x in pts], [], closed=False)
        lint = {d.code for d in check_primitives([p], cache=ConfirmCache())}
        full = {d.code for d in check_primitives([p], cache=ConfirmCache(), checked=False)}
        compared += lint_small_face(p, TransformInfo(), []) is not None
        assert lint <= full
        assert full - lint <= CHECKER_CODES
    assert compared > 100


def test_the_lint_path_agrees_with_the_full_analysis_with_holes_and_seams():
    rng = random.Random(23)
    compared = 0
    for _ in range(300):
        names, pts, holes = _holed(rng)
        vs = [vertex(x, name=nm) for nm, x in zip(names, pts, strict=True)]
        p = prim("fh" if holes else "f", vs, [], closed=False, holes=holes)
        lint = {d.code for d in check_primitives([p], cache=ConfirmCache())}
        full = {d.code for d in check_primitives([p], cache=ConfirmCache(), checked=False)}
        compared += lint_small_face(p, TransformInfo(), []) is not None
        assert lint <= full
        assert full - lint <= CHECKER_CODES
    assert compared > 30


def test_a_wall_with_a_window_seam_is_decided_in_plain_python():
    # A wall with a window, written the way rad2mgf writes holes: one face with a seam.
    out = [(0, 0, 0), (4, 0, 0), (4, 0, 3), (0, 0, 3)]
    win = [(1, 0, 1), (1, 0, 2), (3, 0, 2), (3, 0, 1)]
    names = ["a", "b", "c", "d", "a", "w0", "w1", "w2", "w3", "w0"]
    pts = np.array([*out, out[0], *win, win[0]], dtype=float)
    mid = mid_polygon(names, pts)
    assert mid is not None and mid.ok and len(mid.contours) == 2
    assert mid.area == pytest.approx(12.0 - 2.0)
    p = prim("f", [vertex(x, name=n) for n, x in zip(names, pts, strict=True)], [], closed=False)
    assert lint_small_face(p, TransformInfo(), []) == 8 + 2 - 2  # as tessellation counts
    m = mesh_scene([p], 0.1)
    a, b, c = (m.vertices[m.faces[:, i]] for i in range(3))
    assert len(m.faces) == 8
    assert 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1).sum() == pytest.approx(10.0)
