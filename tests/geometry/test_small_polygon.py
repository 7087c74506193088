"""The plain-Python path for triangles and convex quads agrees with the general analysis,
and the lint fast path for faces finds what the full analysis finds (minus the checker's)."""

from __future__ import annotations

import random

import numpy as np
import pytest
from geomkit import prim, vertex

from mgfe_lsp.geometry import ConfirmCache, check_primitives, mesh_scene
from mgfe_lsp.geometry.polygon import analyse_polygon
from mgfe_lsp.rules.geometry import (
    CHECKER_FACE_KINDS,
    FLOAT32_INFO,
    PRECISION_ERROR,
    PRECISION_WARN,
    polygon_issue,
)

CHECKER_CODES = {
    found[0].code for k in CHECKER_FACE_KINDS if (found := polygon_issue(k, "", False, False))
}


def _random_polygon(rng: random.Random) -> np.ndarray:
    k = rng.choice((3, 4))
    kind = rng.random()
    angles = sorted(rng.uniform(0, 2 * np.pi) for _ in range(k))
    if kind < 0.5:  # convex, in a random plane, at a random scale and place
        pts2 = np.array([[np.cos(a), np.sin(a), 0.0] for a in angles])
    else:  # arbitrary: reflex, bow-tie, collinear and lifted vertices all occur
        pts2 = np.array([[rng.choice((0, 1, 2)), rng.choice((0, 1, 2)), 0.0] for _ in range(k)])
        pts2[:, 2] = [rng.choice((0.0, 0.0, 0.3)) for _ in range(k)]
    q, _ = np.linalg.qr(np.array([[rng.gauss(0, 1) for _ in range(3)] for _ in range(3)]))
    scale = 10 ** rng.uniform(-4, 4)
    return pts2 @ q.T * scale + np.array([rng.uniform(-1e3, 1e3) for _ in range(3)])


def test_fast_path_matches_general_path():
    rng = random.Random(7)
    taken = 0
    for _ in range(600):
        pts = _random_polygon(rng)
        names = [f"p{i}" for i in range(len(pts))]
        fast = analyse_polygon(names, pts)
        slow = analyse_polygon(names, pts, fast=False)
        assert fast.issues == slow.issues
        assert fast.ok == slow.ok
        if not slow.ok:
            continue
        taken += fast.convex
        assert [c.tolist() for c in fast.contours] == [c.tolist() for c in slow.contours]
        for a, b in ((fast.points, slow.points), (fast.axes, slow.axes)):
            assert np.allclose(a, b, rtol=1e-9, atol=1e-9 * fast.extent)
        assert np.allclose(fast.origin, slow.origin)
        assert fast.area == pytest.approx(slow.area, rel=1e-9)
        assert fast.min_edge == pytest.approx(slow.min_edge, rel=1e-9)
        assert fast.planarity == pytest.approx(slow.planarity, abs=1e-12)
    assert taken > 200  # the fast path did answer for most convex polygons


def test_convex_fan_triangulation_covers_the_quad():
    pts = [(0, 0, 0), (2, 0, 0), (2.5, 1, 0), (0, 1, 0)]
    m = mesh_scene([prim("f", [vertex(p) for p in pts], [], closed=False)], 0.1)
    assert len(m.faces) == 2
    a, b, c = (m.vertices[m.faces[:, i]] for i in range(3))
    normals = np.cross(b - a, c - a)
    assert np.all(normals[:, 2] > 0)
    assert 0.5 * normals[:, 2].sum() == pytest.approx(2.25)


def test_lint_fast_path_agrees_with_the_full_analysis():
    rng = random.Random(11)
    precision = {"MG614", "MG620"}
    compared = 0
    for _ in range(300):
        pts = _random_polygon(rng)
        t = np.eye(4)
        t[:3, 3] = [10 ** rng.uniform(0, 9), 0, 0]  # exercise the precision checks too
        p = prim("f", [vertex(x) for x in pts], [], transform=t, closed=False)
        lint = {d.code for d in check_primitives([p], cache=ConfirmCache())}
        full = {d.code for d in check_primitives([p], cache=ConfirmCache(), checked=False)}
        # Both paths judge precision on the smallest edge against the largest coordinate,
        # measured slightly differently: compare them away from the thresholds only.
        world = pts + t[:3, 3]
        edges = np.linalg.norm(np.roll(pts, -1, axis=0) - pts, axis=1)
        ratio = edges[edges > 0].min() / np.abs(world).max() if np.any(edges > 0) else 1.0
        if any(0.1 < ratio / th < 10 for th in (PRECISION_ERROR, PRECISION_WARN, FLOAT32_INFO)):
            lint, full = lint - precision, full - precision
        else:
            compared += 1
        assert lint <= full
        assert full - lint <= CHECKER_CODES
    assert compared > 100
