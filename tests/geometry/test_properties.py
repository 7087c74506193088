"""Property tests: random valid primitives are always watertight and within the error bound."""

from __future__ import annotations

import math

import numpy as np
from geomkit import cone, cyl, prism, rectprism, rotation, scaling, sph, torus, translation
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from mgfe_lsp.diagnostics import Severity
from mgfe_lsp.geometry import ConfirmCache, Tolerance, check_primitives, mesh_scene
from mgfe_lsp.geometry.checks import analyse
from mgfe_lsp.geometry.confirm import confirm_mesh, expected_genus
from mgfe_lsp.geometry.plan import plan
from mgfe_lsp.geometry.polygon import analyse_polygon, triangulate
from mgfe_lsp.geometry.tessellate import Mesh, predicted_triangles

SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])

size = st.floats(0.05, 20.0)
sign = st.sampled_from([1.0, -1.0])


@st.composite
def star_polygon(draw, min_n=3, max_n=12):
    n = draw(st.integers(min_n, max_n))
    cuts = sorted(draw(st.lists(st.floats(0.0, 1.0), min_size=n, max_size=n, unique=True)))
    angles = [2 * math.pi * c for c in cuts]
    gaps = np.diff(angles + [angles[0] + 2 * math.pi])
    if gaps.max() >= math.pi * 0.95 or gaps.min() < 1e-3:
        angles = [2 * math.pi * (i + 0.5 * c) / n for i, c in enumerate(cuts)]
    radii = draw(st.lists(st.floats(0.3, 1.0), min_size=n, max_size=n))
    return [(r * math.cos(a), r * math.sin(a)) for r, a in zip(radii, angles, strict=True)]


@st.composite
def valid_solid(draw):
    """(primitive, exact volume, exact surface area) in local units."""
    kind = draw(st.sampled_from(["sph", "cyl", "cone", "apex", "torus", "horn", "box", "prism"]))
    s = draw(sign)
    if kind == "sph":
        r = draw(size)
        return sph(s * r), s * 4 / 3 * math.pi * r**3, 4 * math.pi * r**2
    if kind in ("cyl", "cone", "apex"):
        h = draw(size)
        r1 = draw(size)
        r2 = r1 if kind == "cyl" else (0.0 if kind == "apex" else draw(size))
        a = np.array([0.0, 0.0, 0.0])
        direction = np.array(draw(st.tuples(*[st.floats(-1, 1)] * 3))) + [0, 0, 1.5]
        b = a + h * direction / np.linalg.norm(direction)
        p = cyl(s * r1, a, b) if kind == "cyl" else cone(s * r1, s * r2, a, b)
        vol = math.pi * h / 3 * (r1 * r1 + r1 * r2 + r2 * r2)
        area = math.pi * (r1 + r2) * math.hypot(h, r1 - r2) + math.pi * (r1 * r1 + r2 * r2)
        return p, s * vol, area
    if kind in ("torus", "horn"):
        rmax = draw(size)
        rmin = 0.0 if kind == "horn" else rmax * draw(st.floats(0.02, 0.95))
        big, small = (rmin + rmax) / 2, (rmax - rmin) / 2
        normal = draw(st.tuples(*[st.floats(-1, 1)] * 3).filter(lambda v: np.linalg.norm(v) > 0.1))
        p = torus(s * rmin, s * rmax, n=normal)
        return p, s * 2 * math.pi**2 * big * small**2, 4 * math.pi**2 * big * small
    if kind == "box":
        d = np.array([draw(size), draw(size), draw(size)])
        p = rectprism((0, 0, 0), tuple(d))
        return p, float(np.prod(d)), float(2 * (d[0] * d[1] + d[1] * d[2] + d[0] * d[2]))
    pts = draw(star_polygon())
    length = s * draw(size)
    x, y = np.array(pts).T
    area = 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))
    return prism(pts, length), area * length, 0.0


placement = st.tuples(
    st.tuples(*[st.floats(-1e3, 1e3)] * 3),
    st.tuples(*[st.floats(-1, 1)] * 3).filter(lambda v: np.linalg.norm(v) > 0.1),
    st.floats(0, 2 * math.pi),
    st.floats(0.1, 10.0),
    st.booleans(),
)


def _place(p, t, axis, angle, scale, mirror):
    m = translation(t) @ rotation(axis, angle) @ scaling(scale)
    if mirror:
        m = m @ scaling((1.0, 1.0, -1.0))
    p.transform = m
    p.mirrored = mirror
    return scale


@SETTINGS
@given(valid_solid(), placement, st.floats(1e-4, 1e-1))
def test_random_solids_are_watertight_and_within_the_volume_bound(solid, where, rel):
    p, volume, area = solid
    scale = _place(p, *where)
    assert not [
        d
        for d in check_primitives([p], cache=ConfirmCache())
        if d.effective_severity >= Severity.WARNING
    ]
    shape, _ = analyse(p)
    assert shape is not None
    eps = rel * shape.size * scale  # world units
    tol = Tolerance.absolute(eps, n_max=4096)
    m = mesh_scene([p], tol)
    # The full-resolution placed mesh passes the same manifold3d checks as the cached one.
    world = Mesh(m.vertices, m.faces)
    result = confirm_mesh(world, shape.sign, expected_genus(shape))
    assert result.ok, result.reason
    planned, _ = plan([(0, p, shape)], tol)
    assert len(m.faces) == predicted_triangles(shape, planned[0].segments)
    # Deviation meets the tolerance (no clamp at these sizes) ...
    assert planned[0].error_local * scale <= eps * (1 + 1e-12)
    # ... so the volume lies within (max deviation) x (surface area) of the exact one.
    exact = volume * scale**3
    bound = planned[0].error_local * scale * area * scale**2
    assert abs(result.volume - exact) <= bound + 1e-9 * abs(exact)
    assert math.copysign(1, result.volume) == shape.sign


@SETTINGS
@given(star_polygon(3, 40))
def test_star_polygons_triangulate_to_their_area(pts):
    xyz = np.c_[np.array(pts), np.zeros(len(pts))]
    poly = analyse_polygon([f"p{i}" for i in range(len(pts))], xyz)
    assert poly.ok, poly.issues
    tris = triangulate(poly.points[:, :2], poly.contours)
    assert len(tris) == len(pts) - 2
    v = poly.points[tris]
    cross = np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0])[:, 2]
    assert np.all(cross >= -1e-12)  # all CCW about the Newell normal
    assert abs(0.5 * cross.sum() - poly.area) < 1e-9


@SETTINGS
@given(star_polygon(4, 12), st.integers(0, 11), st.floats(0.05, 0.9))
def test_lifting_one_vertex_is_detected_as_non_planar(pts, which, lift):
    xyz = np.c_[np.array(pts), np.zeros(len(pts))]
    rest = np.delete(xyz, which % len(pts), axis=0)
    # If the other vertices are (nearly) collinear, a tilted plane (nearly) holds them and the
    # lifted one too: only a well-spread rest makes the lift measurable.
    spread = np.linalg.svd(rest[:, :2] - rest[:, :2].mean(0), compute_uv=False)
    assume(spread[1] > 0.1 * spread[0])
    xyz[which % len(pts), 2] = lift
    poly = analyse_polygon([f"p{i}" for i in range(len(pts))], xyz)
    assert any(kind == "non-planar" for kind, _ in poly.issues)


@SETTINGS
@given(st.lists(valid_solid(), min_size=1, max_size=6), st.integers(200, 5000))
def test_budget_is_respected(solids, budget):
    prims = [s[0] for s in solids]
    m = mesh_scene(prims, Tolerance.absolute(1e-6, budget=budget))
    # The coarsest the clamps allow: everything at n_min.
    floor = len(mesh_scene(prims, Tolerance.absolute(1e30)).faces)
    assert len(m.faces) <= max(budget, floor)
    items = [(i, p, analyse(p)[0]) for i, p in enumerate(prims)]
    unbounded, _ = plan(items, Tolerance.absolute(1e-6, budget=10**12))
    over = sum(q.triangles for q in unbounded) > budget
    assert any(d.code == "MG642" for d in m.diagnostics) == over
