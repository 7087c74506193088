"""The plain-float analysis of sph, cyl, cone, ring and torus (`checks._curved_shape`,
`_curved_precision`, `shapes.curved_world_box`) gives what the numpy computation it replaced
gives: the same findings, the same `Shape` and the same world box, up to rounding.

`reference_analyse` is that numpy computation, kept here as the specification.
"""

from __future__ import annotations

import math
from typing import Any
from unittest import mock

import numpy as np
import pytest
from geomkit import prim, vertex
from hypothesis import given, settings
from hypothesis import strategies as st

import mgfe_lsp.geometry.plan as plan_module
from mgfe_lsp.diagnostics import Diagnostic
from mgfe_lsp.geometry import ConfirmCache, check_primitives
from mgfe_lsp.geometry.checks import (
    TransformInfo,
    _arity_ok,
    _finite,
    _ftiny,
    _inward,
    _max_coord,
    _precision,
    add,
    analyse,
)
from mgfe_lsp.geometry.pipeline import _analyse_all
from mgfe_lsp.geometry.plan import world_bounds
from mgfe_lsp.geometry.shapes import Shape, curved_world_box, rigid
from mgfe_lsp.geometry.tolerance import Tolerance
from mgfe_lsp.rules import geometry as geometry_rules
from mgfe_lsp.rules import values as value_rules
from mgfe_lsp.semantics.scene import Primitive

# numpy warns when the extreme cases overflow, as it always has on them.
pytestmark = pytest.mark.filterwarnings("ignore:.*encountered in:RuntimeWarning")

# ---------------------------------------------------------------- the numpy reference


def _ref_make_axes(w: np.ndarray) -> np.ndarray:
    """mgflib's make_axes in numpy: columns u, v, w; v starts as the first axis with
    |w_i| < 0.6."""
    w = w / np.linalg.norm(w)
    v = np.zeros(3)
    v[next(i for i in range(3) if abs(w[i]) < 0.6)] = 1.0
    u = np.cross(v, w)
    u = u / np.linalg.norm(u)
    return np.column_stack([u, np.cross(w, u), w])


def _ref_normal(p: Primitive, out: list[Diagnostic]) -> np.ndarray | None:
    n = p.vertices[0].normal
    usable = n is not None and float(np.linalg.norm(n)) != 0.0
    add(out, p, value_rules.missing_centre_normal(p.keyword, p.vertices[0].name, usable))
    return np.asarray(n, dtype=np.float64) if usable else None


def _ref_shape(p: Primitive, dialect_closed: bool | None, out: list[Diagnostic]) -> Shape | None:
    kw = p.keyword
    pts = [np.asarray(v.point, dtype=np.float64) for v in p.vertices]
    if kw == "sph":
        r = p.numbers[0]
        found = value_rules.geometry_degenerate_sphere(r)
        if found is not None:
            add(out, p, found)
            return None
        _ftiny(p, out, "sphere radius", r)
        _inward(p, out, "radius", r)
        sign = 1 if r > 0 else -1
        return Shape("sph", kw, rigid(np.eye(3), pts[0]), sign, True, {"r": abs(r)}, None, [abs(r)])
    if kw in ("cyl", "cone"):
        r1, r2 = (p.numbers[0], p.numbers[0]) if kw == "cyl" else p.numbers
        closed = p.closed if dialect_closed is None else dialect_closed
        axis = pts[1] - pts[0]
        h = float(np.linalg.norm(axis))
        degenerate = value_rules.geometry_degenerate_cone(kw, r1, r2, h)
        for found in degenerate:
            add(out, p, found)
        if degenerate:
            return None
        for name, r in (
            (("radius", r1), ("second radius", r2)) if kw == "cone" else (("radius", r1),)
        ):
            _ftiny(p, out, f"{kw} {name}", r)
        sign = 1 if (r1 > 0 or r2 > 0) else -1
        _inward(p, out, "radius", sign)
        params = {"r1": abs(r1), "r2": abs(r2), "h": h}
        feats = [h] + [abs(r) for r in (r1, r2) if r != 0]
        frame = rigid(_ref_make_axes(axis), pts[0])
        return Shape("cone", kw, frame, sign, closed, params, None, feats)
    if kw == "torus":
        n = _ref_normal(p, out)
        rmin, rmax = p.numbers
        found = value_rules.geometry_degenerate_torus(rmin, rmax)
        if found is not None:
            add(out, p, found)
            return None
        s = (1 if rmin > 0 else -1) if rmin != 0 else (1 if rmax > 0 else -1)
        if n is None:
            return None
        _ftiny(p, out, "torus inner radius", rmin)
        _inward(p, out, "radii", s)
        big, small = abs(rmin + rmax) / 2, abs(rmax - rmin) / 2
        horn = rmin == 0
        add(out, p, geometry_rules.horn_torus(rmin))
        if horn:
            big = small
        feats = [small, big] + ([abs(rmin)] if rmin != 0 else [])
        params = {"R": big, "r": small, "horn": float(horn)}
        return Shape("torus", kw, rigid(_ref_make_axes(n), pts[0]), s, True, params, None, feats)
    assert kw == "ring"
    n = _ref_normal(p, out)
    rmin, rmax = p.numbers
    found = value_rules.geometry_degenerate_ring(rmin, rmax)
    if found is not None:
        add(out, p, found)
        return None
    if n is None:
        return None
    _ftiny(p, out, "ring inner radius", rmin)
    feats = [rmax, rmax - rmin] + ([rmin] if rmin > 0 else [])
    params = {"rmin": rmin, "rmax": rmax}
    return Shape("ring", kw, rigid(_ref_make_axes(n), pts[0]), 1, False, params, None, feats)


def reference_analyse(
    p: Primitive, dialect_closed: bool | None = None
) -> tuple[Shape | None, list[Diagnostic]]:
    """`checks.analyse` for the curved keywords as it was, in numpy."""
    out: list[Diagnostic] = []
    if not _arity_ok(p):
        return None, out
    sv, finite_xf, _ = TransformInfo().get(p.transform)
    found = geometry_rules.non_finite_geometry(p.keyword, finite_xf and _finite(p))
    if found is None:
        found = geometry_rules.overflowing_geometry(p.keyword, _max_coord(p))
    if found is None:
        found = geometry_rules.singular_transform(p.keyword, sv.tolist())
    if found is not None:
        add(out, p, found)
        return None, out
    for x in p.numbers:
        add(out, p, geometry_rules.size_out_of_range(x))
    shape = _ref_shape(p, dialect_closed, out)
    if shape is not None and not _precision(p, shape, sv, out):
        shape = None
    return shape, out


# ---------------------------------------------------------------- random primitives


def _mostly(common: st.SearchStrategy[Any], rare: list[Any]) -> st.SearchStrategy[Any]:
    """`common` nine draws in ten, one of `rare` otherwise: most primitives stay meshable,
    so the shapes and the precision findings get compared, not only the early refusals."""
    return st.integers(0, 9).flatmap(lambda k: st.sampled_from(rare) if k == 0 else common)


SPECIAL = [0.0, -0.0, 1e-300, -1e-300, 1e200, -1e200, 1e-7, 1e-6, 1e100, 1e-100, 3e-324]
size = st.one_of(
    _mostly(st.floats(1e-3, 10), SPECIAL),
    _mostly(st.floats(-10, 10), SPECIAL + [math.nan, math.inf, -math.inf]),
)
coord = _mostly(
    st.floats(-1e3, 1e3),
    [0.0, 1e9, -1e12, 1e-200, 1e-160, 1e150, -1e150, 2e150, math.nan, math.inf],
)
point = st.tuples(coord, coord, coord)
# Normals whose squares overflow are left out: make_axes divides by zero on them (through
# the API only: the checker reads such numbers as 1).
ncomp = _mostly(st.floats(-1e3, 1e3), [0.0, 1.0, -1.0, 1e-170, 1e-160, 1e-200, 1e150, math.nan])
normal = _mostly(st.tuples(ncomp, ncomp, ncomp), [None])
factor = _mostly(
    st.floats(-10, 10), [0.0, -1.0, 1e-151, 1e-140, 1e-20, 1e8, 1e200, 1e300, math.nan]
)
shift = _mostly(st.floats(-1e3, 1e3), [0.0, 1e9, -1e12, 1e140, 1e300, math.inf])


@st.composite
def transforms(draw: st.DrawFn) -> np.ndarray:
    """Rotations, per-axis scales (mirrors, singular and extreme ones), translations, or an
    arbitrary matrix."""
    if draw(st.integers(0, 3)):
        m = np.eye(4)
        if draw(st.booleans()):
            a, b, c = (draw(st.floats(-math.pi, math.pi)) for _ in range(3))
            ca, sa, cb, sb, cc, sc = (f(x) for x in (a, b, c) for f in (math.cos, math.sin))
            rz = np.array([[ca, -sa, 0], [sa, ca, 0], [0, 0, 1]])
            ry = np.array([[cb, 0, sb], [0, 1, 0], [-sb, 0, cb]])
            rx = np.array([[1, 0, 0], [0, cc, -sc], [0, sc, cc]])
            m[:3, :3] = rz @ ry @ rx
        if draw(st.booleans()):
            uniform = draw(factor)
            scale = [uniform] * 3 if draw(st.booleans()) else [draw(factor) for _ in range(3)]
            m[:3, :3] = m[:3, :3] @ np.diag(scale)
        m[:3, 3] = [draw(shift) for _ in range(3)]
        return m
    m = np.eye(4)
    m[:3, :] = np.array([[draw(factor) for _ in range(4)] for _ in range(3)])
    return m


@st.composite
def curved(draw: st.DrawFn) -> Primitive:
    kw = draw(st.sampled_from(["sph", "cyl", "cone", "ring", "torus"]))
    a = vertex(draw(point), draw(normal))
    a = type(a)(a.name, a.point, None if a.normal == (0.0, 0.0, 0.0) else a.normal)
    t = draw(transforms())
    closed = draw(st.booleans())
    if kw == "sph":
        return prim("sph", [a], [draw(size)], transform=t, closed=closed)
    if kw in ("ring", "torus"):
        r = [draw(size), draw(size)]
        if draw(st.booleans()):  # in the order and signs the keyword wants
            r = sorted(abs(x) for x in r)
            r = [-x for x in r] if kw == "torus" and draw(st.booleans()) else r
        return prim(kw, [a], r, transform=t, closed=closed)
    # The end point: anywhere, or a small step from the base (and sometimes the base itself).
    if draw(st.booleans()):
        b = vertex(draw(point))
    else:
        step = draw(st.tuples(*[st.sampled_from([0.0, 1e-9, 1.0, -2.5, 1e-170])] * 3))
        b = vertex(tuple(x + d for x, d in zip(a.point, step, strict=True)))
    r1 = draw(size)
    if kw == "cyl":  # as written, or as the checker records it (both radii)
        return prim("cyl", [a, b], [r1] if draw(st.booleans()) else [r1, r1], transform=t)
    return prim("cone", [a, b], [r1, draw(size)], transform=t, closed=closed)


# ---------------------------------------------------------------- comparisons


def _close(x: float, y: float) -> bool:
    if math.isnan(x) or math.isnan(y):
        return math.isnan(x) and math.isnan(y)
    return x == y or abs(x - y) <= 1e-12 * max(abs(x), abs(y))


def _found(diags: list[Diagnostic]) -> list[tuple[str, str, object]]:
    return [(d.code, d.message, d.severity) for d in diags]


def _assert_same(p: Primitive, dialect_closed: bool | None) -> None:
    ref_shape, ref = reference_analyse(p, dialect_closed)
    tr = TransformInfo()
    got_shape, got = analyse(p, dialect_closed, checked=True, transforms=tr)
    assert _found(got) == _found(ref)
    assert _found(analyse(p, dialect_closed)[1]) == _found(ref)  # checked=False alike
    assert (got_shape is None) == (ref_shape is None)
    if got_shape is None or ref_shape is None:
        return
    assert (got_shape.kind, got_shape.keyword, got_shape.sign, got_shape.closed) == (
        ref_shape.kind,
        ref_shape.keyword,
        ref_shape.sign,
        ref_shape.closed,
    )
    assert got_shape.poly is None and ref_shape.poly is None
    assert got_shape.params.keys() == ref_shape.params.keys()
    for k, v in ref_shape.params.items():
        assert _close(got_shape.params[k], v), (k, got_shape.params[k], v)
    assert len(got_shape.features) == len(ref_shape.features)
    for x, y in zip(got_shape.features, ref_shape.features, strict=True):
        assert _close(x, y)
    assert got_shape.frame.shape == (4, 4) and got_shape.frame.dtype == np.float64
    lo, hi = ref_shape.bounds()  # the confirmation cache's key, from the size in floats
    assert got_shape.size == float(np.max(hi - lo))
    assert got_shape.key() == ref_shape.key()
    for x, y in zip(got_shape.frame.ravel(), ref_shape.frame.ravel(), strict=True):
        assert _close(float(x), float(y))
    # The world box plan's relative tolerance takes, against the corner-by-corner one.
    box = curved_world_box(got_shape, tr.get(p.transform)[2])
    lo, hi = world_bounds(p, ref_shape)
    if box is None:  # left to numpy: only past 1e300
        assert not np.all(np.maximum(np.abs(lo), np.abs(hi)) <= 1e300)
        return
    centre, half = box
    scale = float(np.max(np.maximum(np.abs(lo), np.abs(hi))))
    for i in range(3):
        assert abs((centre[i] - half[i]) - lo[i]) <= 1e-12 * scale
        assert abs((centre[i] + half[i]) - hi[i]) <= 1e-12 * scale


@settings(max_examples=3000, deadline=None)
@given(curved(), st.sampled_from([None, True, False]))
def test_curved_analysis_matches_numpy(p: Primitive, dialect_closed: bool | None) -> None:
    _assert_same(p, dialect_closed)


@settings(max_examples=300, deadline=None)
@given(st.lists(curved(), min_size=1, max_size=8))
def test_check_primitives_matches_numpy_pipeline(prims: list[Primitive]) -> None:
    """The whole lint path, with the numpy analysis and world boxes patched back in."""
    prims = [
        prim(p.keyword, p.vertices, p.numbers, transform=p.transform, closed=p.closed, start=20 * i)
        for i, p in enumerate(prims)
    ]
    got = check_primitives(prims, cache=ConfirmCache())
    got_plan = _plan(prims)
    with (
        mock.patch("mgfe_lsp.geometry.pipeline.analyse", _reference_for_pipeline),
        mock.patch.object(Shape, "world_box", lambda *_: None),
    ):
        ref = check_primitives(prims, cache=ConfirmCache())
        ref_plan = _plan(prims)
    assert _found(got) == _found(ref)
    # The relative tolerance (from the scene's world box) and the counts it gives.
    assert [p.index for p in got_plan] == [p.index for p in ref_plan]
    if not ref_plan:
        return
    # Each corner is rounded to its own coordinates' precision: the diagonal (1e3 tolerances)
    # agrees to that of the scene's largest coordinate, whatever size the scene has.
    far = max(float(np.max(np.abs(np.array(world_bounds(r.prim, r.shape))))) for r in ref_plan)
    for g, r in zip(got_plan, ref_plan, strict=True):
        smax = float(np.linalg.svd(r.prim.transform[:3, :3], compute_uv=False)[0])
        slack = 1e-12 * (abs(r.eps_local) + 1e-3 * far / smax)
        same = g.eps_local == r.eps_local  # also where a box overflowed (slack nan)
        assert same or abs(g.eps_local - r.eps_local) <= slack, (g.eps_local, r.eps_local)
        assert g.segments == r.segments


def _plan(prims: list[Primitive]) -> list[plan_module.Planned]:
    _, items, _, _ = _analyse_all(prims, None, checked=True)
    return plan_module.plan(items, Tolerance.relative(1e-3))[0]


def _reference_for_pipeline(
    p: Primitive,
    dialect_closed: bool | None = None,
    *,
    checked: bool = False,
    transforms: TransformInfo | None = None,
) -> tuple[Shape | None, list[Diagnostic]]:
    return reference_analyse(p, dialect_closed)


def test_examples_cover_every_outcome() -> None:
    """Hand-picked cases the random ones must agree on: each keyword meshed, degenerate,
    inward, at the precision limits, mirrored and left to numpy past 1e300."""
    mirror = np.diag([-1.0, 1.0, 1.0, 1.0])
    far = np.eye(4)
    far[:3, 3] = (1e9, 0.0, 0.0)
    huge = np.diag([1e300, 1e300, 1e300, 1.0])
    n = (0.0, 0.3, 1.0)
    cases = [
        prim("sph", [vertex((1, 2, 3))], [1.5]),
        prim("sph", [vertex((1, 2, 3))], [-1e-7], transform=mirror),
        prim("sph", [vertex((0, 0, 0))], [1e-6], transform=far),
        prim("sph", [vertex((0, 0, 0))], [1e-5], transform=far),
        prim("sph", [vertex((0, 0, 0))], [10.0], transform=huge),
        prim("cyl", [vertex((0, 0, 0)), vertex((0, 0, 2))], [0.5]),
        prim("cyl", [vertex((0, 0, 0)), vertex((0, 0, 0))], [0.5]),
        prim("cone", [vertex((1, 0, 0)), vertex((0, 1e-9, 2))], [0.5, 0.0], transform=far),
        prim("cone", [vertex((1, 0, 0)), vertex((0, 1, 2))], [0.5, -0.2]),
        prim("cone", [vertex((1, 0, 0)), vertex((0, 1, 2))], [-0.5, -0.2], transform=mirror),
        prim("ring", [vertex((0, 0, 0), n)], [0.0, 2.0], transform=far),
        prim("ring", [vertex((0, 0, 0), n)], [1.0, 0.5]),
        prim("ring", [vertex((0, 0, 0), (1e-170, 0.0, 0.0))], [0.5, 1.0]),
        prim("ring", [vertex((0, 0, 0))], [0.5, 1.0]),
        prim("torus", [vertex((0, 0, 0), n)], [0.0, 2.0]),
        prim("torus", [vertex((0, 0, 0), n)], [-0.5, -2.0], transform=mirror),
        prim("torus", [vertex((0, 0, 0), (1e-160, 0.0, 0.0))], [2.0, 1.0]),
    ]
    codes: set[str] = set()
    for p in cases:
        for dialect in (None, True, False):
            _assert_same(p, dialect)
        codes.update(d.code for d in analyse(p)[1])
    # The precision warning, the float32 note, degenerate, inward, horn, missing normal.
    assert {"MG614", "MG620", "MG317", "MG617", "MG616", "MG318"} <= codes, codes


@settings(max_examples=300, deadline=None)
@given(st.lists(transforms(), min_size=1, max_size=6), st.data())
def test_transform_info_shares_singular_values_by_value(
    ms: list[np.ndarray], data: st.DataObject
) -> None:
    """One `TransformInfo` over many matrices (some with one linear part and different
    translations, some with -0.0 for 0.0) answers what a fresh one answers for each."""
    for m in list(ms):
        twin = m.copy()
        twin[:3, 3] += data.draw(st.sampled_from([0.0, 1.0, 1e9]))
        ms.append(twin)
        neg = m.copy()
        neg[:3, :3][neg[:3, :3] == 0] = -0.0
        ms.append(neg)
    shared = TransformInfo()
    for m in data.draw(st.permutations(ms)):
        sv, finite, rows = shared.get(m)
        ref_sv, ref_finite, ref_rows = TransformInfo().get(m)
        assert finite == ref_finite
        assert np.array(rows).tobytes() == np.array(ref_rows).tobytes()
        assert sv.tobytes() == ref_sv.tobytes()


def test_world_box_is_remembered_per_transform_object() -> None:
    """The box the precision check left on a shape is the plan's only for that very matrix."""
    t = np.eye(4)
    t[:3, 3] = (5.0, 0.0, 0.0)
    p = prim("cyl", [vertex((0, 0, 0)), vertex((0, 0, 2))], [0.5], transform=t)
    tr = TransformInfo()
    shape, _ = analyse(p, transforms=tr)
    assert shape is not None
    assert shape.world_box(t, tr.get(t)[2]) == ([5.0, 0.0, 1.0], [0.5, 0.5, 1.0])
    other = t.copy()
    other[:3, 3] = (0.0, 7.0, 0.0)  # equal to `t` in nothing but shape: computed afresh
    assert shape.world_box(other, tr.get(other)[2]) == ([0.0, 7.0, 1.0], [0.5, 0.5, 1.0])
    with mock.patch("mgfe_lsp.geometry.shapes.curved_world_box") as compute:
        shape.world_box(other, tr.get(other)[2])
    compute.assert_not_called()


@pytest.mark.parametrize("kw, numbers", [("ring", [0.0, 1.0]), ("torus", [0.2, 1.0])])
@pytest.mark.parametrize("scale", [1e200, 1e-160])
def test_a_normal_whose_squares_overflow_or_underflow_is_still_a_direction(kw, numbers, scale):
    # Built through the API (the checker reads numbers above 1e30 as 1): the frame used to
    # divide by a zero length, a traceback instead of the verdict of the unit normal.
    for n in ((1.0, 0.0, 0.0), (1.0, 1.0, 0.0), (0.3, -0.4, 1.0)):
        big = tuple(c * scale for c in n)
        got = check_primitives([prim(kw, [vertex((0, 0, 0), normal=big)], numbers)])
        unit = check_primitives([prim(kw, [vertex((0, 0, 0), normal=n)], numbers)])
        assert [(d.code, d.message) for d in got] == [(d.code, d.message) for d in unit]
