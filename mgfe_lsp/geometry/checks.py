"""Analytic checks on primitive parameters, made before any mesh exists.

`analyse(prim)` applies mgflib's validity rules (sign rules, zero sizes, coincident ends),
adds the ones mgflib lacks (finiteness, simple and planar prism bases, precision of small
features at large coordinates) and, when the primitive is sound, returns its canonical
`Shape`. Each fact found goes to the one rule check that turns it into a finding
(`mgfe_lsp.rules`), placed on the entity. These checks decide
self-intersection for every primitive: no mesh-level test is needed (or available).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from mgfe_lsp.diagnostics import Diagnostic
from mgfe_lsp.geometry.bigpoly import large_convex_polygon
from mgfe_lsp.geometry.midpoly import MAX_VERTICES, mid_polygon
from mgfe_lsp.geometry.polygon import analyse_polygon
from mgfe_lsp.geometry.shapes import (
    IDENTITY,
    Shape,
    axes_rows,
    rigid,
    rigid_rows,
)
from mgfe_lsp.rules import geometry as geometry_rules
from mgfe_lsp.rules import media as media_rules
from mgfe_lsp.rules import values as value_rules
from mgfe_lsp.rules.geometry import CHECKER_FACE_KINDS, FLOAT32_INFO, MAX_COORD, MIN_SCALE, Found
from mgfe_lsp.semantics.scene import Primitive, Vertex

__all__ = [
    "CHECKER_FACE_KINDS", "FLOAT32_INFO", "TransformInfo", "add", "analyse",
    "lint_small_face",
]  # fmt: skip


def add(out: list[Diagnostic], prim: Primitive, found: Found | None) -> None:
    """Place a rule's finding (if any) on the primitive's entity."""
    if found is not None:
        rule, message, severity = found
        out.append(Diagnostic(rule, message, prim.start, prim.end, path=prim.path,
                              severity=severity))  # fmt: skip


#: (vertices, numbers) of the fixed-arity keywords.
_NEED = {
    "sph": (1, 1),
    "cyl": (2, 1),
    "cone": (2, 2),
    "ring": (1, 2),
    "torus": (1, 2),
    "rectprism": (2, 0),
}


def _arity_ok(prim: Primitive) -> bool:
    nv, nn = len(prim.vertices), len(prim.numbers)
    if prim.keyword == "cyl":
        # The checker records a cylinder as the cone it is: both radii, equal.
        return nv == 2 and (nn == 1 or (nn == 2 and prim.numbers[0] == prim.numbers[1]))
    need = _NEED.get(prim.keyword)
    if need is not None:
        return (nv, nn) == need
    if prim.keyword == "prism":
        return nv >= 3 and nn == 1
    if prim.keyword in ("f", "fh"):
        return nv >= 3
    return False


def _finite(prim: Primitive) -> bool:
    # Loops rather than generators: a microsecond a primitive.
    isfinite = math.isfinite
    for x in prim.numbers:
        if not isfinite(x):
            return False
    for v in prim.vertices:
        for x in v.point:
            if not isfinite(x):
                return False
        if v.normal is not None:
            for x in v.normal:
                if not isfinite(x):
                    return False
    return True


def _max_coord(prim: Primitive) -> float:
    """The largest vertex coordinate magnitude: distances, axes and polygon frames square it."""
    top = 0.0
    for v in prim.vertices:
        for c in v.point:
            a = abs(c)
            if a > top:
                top = a
    return top


def _ftiny(prim: Primitive, out: list[Diagnostic], what: str, x: float) -> None:
    add(out, prim, geometry_rules.below_ftiny(what, x))


def _inward(prim: Primitive, out: list[Diagnostic], what: str, sign: float) -> None:
    add(out, prim, geometry_rules.inward_normals(prim.keyword, what, sign))


class TransformInfo:
    """Per-call cache of what the checks need from a transform (shared by a context's prims).

    Keyed by object identity: the checker hands every primitive of one `xf` context the same
    matrix object; the value keeps it alive so an id is never reused within a call. The
    singular values are also shared by value of the linear part (its bytes, so -0.0 and nan
    payloads stay apart): each `xf -t` group of a scene is a context of its own (500 in an
    office of 1500 cylinders) but few of them rotate or scale differently, and an SVD costs
    about 20 us.
    """

    def __init__(self) -> None:
        self._by_id: dict[int, tuple[np.ndarray, np.ndarray, bool, list[list[float]]]] = {}
        self._sv: dict[bytes, np.ndarray] = {}

    def get(self, transform: np.ndarray) -> tuple[np.ndarray, bool, list[list[float]]]:
        hit = self._by_id.get(id(transform))
        if hit is None or hit[0] is not transform:
            m = np.asarray(transform, dtype=np.float64)
            finite = bool(np.all(np.isfinite(m)))
            if finite:
                linear = m[:3, :3]
                key = linear.tobytes()
                sv = self._sv.get(key)
                if sv is None:
                    sv = self._sv[key] = np.linalg.svd(linear, compute_uv=False)
            else:
                sv = np.ones(3)
            hit = (transform, sv, finite, m[:3].tolist())
            self._by_id[id(transform)] = hit
        return hit[1], hit[2], hit[3]


def analyse(
    prim: Primitive,
    dialect_closed: bool | None = None,
    *,
    checked: bool = False,
    transforms: TransformInfo | None = None,
) -> tuple[Shape | None, list[Diagnostic]]:
    """Check one primitive's parameters; return its canonical shape when it can be meshed.

    `dialect_closed` overrides `prim.closed` for cyl/cone (True: MGFE, closed solids;
    False: MGF, open tubes). `fullspace` and malformed arities (reported by the semantic
    stage) give (None, []). `checked`: the primitive comes from the semantic checker, so the
    face findings it already reports (`CHECKER_FACE_KINDS`) are left out.
    """
    out: list[Diagnostic] = []
    if not _arity_ok(prim):
        return None, out
    sv, finite_xf, rows = (transforms or TransformInfo()).get(prim.transform)
    found = geometry_rules.non_finite_geometry(prim.keyword, finite_xf and _finite(prim))
    if found is None:
        found = geometry_rules.overflowing_geometry(prim.keyword, _max_coord(prim))
    if found is None:
        found = geometry_rules.singular_transform(prim.keyword, sv.tolist())
    if found is not None:
        add(out, prim, found)
        return None, out
    for x in prim.numbers:
        add(out, prim, geometry_rules.size_out_of_range(x))
    if prim.keyword in _CURVED:
        shape = _curved_shape(prim, dialect_closed, out)
        if shape is not None and not _curved_precision(prim, shape, sv, rows, out):
            shape = None
        return shape, out
    shape = _shape(prim, dialect_closed, out, checked)
    if shape is not None and not _precision(prim, shape, sv, out):
        shape = None
    return shape, out


#: Keywords whose shape and precision are computed in plain floats (`_curved_shape`).
_CURVED = frozenset(("sph", "cyl", "cone", "ring", "torus"))


def _curved_shape(
    prim: Primitive, dialect_closed: bool | None, out: list[Diagnostic]
) -> Shape | None:
    """The shape of a sph, cyl, cone, ring or torus and its findings, in plain floats.

    Numpy costs a few microseconds a call on 3-vectors and 4x4 matrices (a lint meets
    thousands of cylinders); the arithmetic is the numpy version's, so the findings, the
    parameters and the frame are the same (tests compare them with that version).
    """
    kw = prim.keyword
    centre = prim.vertices[0].point
    if kw == "sph":
        r = prim.numbers[0]
        found = value_rules.geometry_degenerate_sphere(r)
        if found is not None:
            add(out, prim, found)
            return None
        _ftiny(prim, out, "sphere radius", r)
        _inward(prim, out, "radius", r)
        sign = 1 if r > 0 else -1
        frame = rigid_rows(IDENTITY, centre)
        return Shape("sph", kw, frame, sign, True, {"r": abs(r)}, None, [abs(r)])

    if kw in ("cyl", "cone"):
        r1, r2 = (prim.numbers[0], prim.numbers[0]) if kw == "cyl" else prim.numbers
        closed = prim.closed if dialect_closed is None else dialect_closed
        end = prim.vertices[1].point
        axis = (end[0] - centre[0], end[1] - centre[1], end[2] - centre[2])
        h = math.sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2])
        degenerate = value_rules.geometry_degenerate_cone(kw, r1, r2, h)
        for found in degenerate:
            add(out, prim, found)
        if degenerate:
            return None
        for name, r in (
            (("radius", r1), ("second radius", r2)) if kw == "cone" else (("radius", r1),)
        ):
            _ftiny(prim, out, f"{kw} {name}", r)
        sign = 1 if (r1 > 0 or r2 > 0) else -1
        _inward(prim, out, "radius", sign)
        params = {"r1": abs(r1), "r2": abs(r2), "h": h}
        feats = [h] + [abs(r) for r in (r1, r2) if r != 0]
        frame = rigid_rows(axes_rows(axis), centre)
        return Shape("cone", kw, frame, sign, closed, params, None, feats)

    # ring, torus: the centre vertex's normal is the axis.
    n = prim.vertices[0].normal
    # Zero exactly when numpy's norm is (a sum of squares, no cancellation): a normal whose
    # squares underflow has no direction either.
    usable = n is not None and (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]) != 0.0
    add(out, prim, value_rules.missing_centre_normal(kw, prim.vertices[0].name, usable))
    rmin, rmax = prim.numbers
    if kw == "torus":
        found = value_rules.geometry_degenerate_torus(rmin, rmax)
        if found is not None:
            add(out, prim, found)
            return None
        s = (1 if rmin > 0 else -1) if rmin != 0 else (1 if rmax > 0 else -1)
        if n is None or not usable:
            return None
        _ftiny(prim, out, "torus inner radius", rmin)
        _inward(prim, out, "radii", s)
        big, small = abs(rmin + rmax) / 2, abs(rmax - rmin) / 2
        horn = rmin == 0
        add(out, prim, geometry_rules.horn_torus(rmin))
        if horn:
            big = small  # exactly, so the inner ring lands on the axis
        feats = [small, big] + ([abs(rmin)] if rmin != 0 else [])
        params = {"R": big, "r": small, "horn": float(horn)}
        frame = rigid_rows(axes_rows(n), centre)
        return Shape("torus", kw, frame, s, True, params, None, feats)

    found = value_rules.geometry_degenerate_ring(rmin, rmax)
    if found is not None:
        add(out, prim, found)
        return None
    if n is None or not usable:
        return None
    _ftiny(prim, out, "ring inner radius", rmin)
    feats = [rmax, rmax - rmin] + ([rmin] if rmin > 0 else [])
    params = {"rmin": rmin, "rmax": rmax}
    frame = rigid_rows(axes_rows(n), centre)
    return Shape("ring", kw, frame, 1, False, params, None, feats)


def _curved_precision(
    prim: Primitive,
    shape: Shape,
    sv: np.ndarray,
    rows: list[list[float]],
    out: list[Diagnostic],
) -> bool:
    """`_precision` for a curved shape, from its world box in plain floats (`rows`: the
    transform's 3x4); numpy's version decides when the box overflows."""
    box = shape.world_box(prim.transform, rows)
    if box is None:
        return _precision(prim, shape, sv, out)
    centre, half = box
    # Finite: the box, at least the smallest feature times the smallest scale over sqrt 3
    # wide, is below 1e300.
    feature = min(shape.features) * float(sv[-1])
    coord = max(abs(centre[0]) + half[0], abs(centre[1]) + half[1], abs(centre[2]) + half[2])
    coord = max(coord, feature)
    if coord > 0 and feature / coord >= FLOAT32_INFO:
        # The rule's ratio at or above its largest threshold: nothing to report, and the
        # rule would format its message (a microsecond and a half) before deciding that.
        return True
    return _precision_ratio(prim, feature, coord, out)


def _shape(
    prim: Primitive, dialect_closed: bool | None, out: list[Diagnostic], checked: bool = False
) -> Shape | None:
    """The canonical shape of a rectprism, prism or face (`_curved_shape` does the rest)."""
    kw = prim.keyword
    pts = [np.asarray(v.point, dtype=np.float64) for v in prim.vertices]
    if kw == "rectprism":
        d = pts[1] - pts[0]
        found, built = media_rules.geometry_rectprism_corners(d.tolist())
        add(out, prim, found)
        if not built:
            return None
        size = np.abs(d)
        params = {"sx": float(size[0]), "sy": float(size[1]), "sz": float(size[2])}
        centre = 0.5 * (pts[0] + pts[1])
        return Shape(
            "box", kw, rigid(np.eye(3), centre), 1, True, params, None, list(map(float, size))
        )

    # prism, f, fh: polygons.
    solid = kw == "prism"
    length = prim.numbers[0] if solid else 0.0
    if solid:
        found = value_rules.geometry_degenerate_prism(length)
        if found is not None:
            add(out, prim, found)
            return None
    names = [v.name for v in prim.vertices]
    holes = prim.holes if kw == "fh" else None
    corners = np.array(pts)
    poly = None if prim.holes else large_convex_polygon(names, corners)
    if poly is None:
        poly = mid_polygon(names, corners, holes)  # None beyond its size, or in doubt
    if poly is None:
        poly = analyse_polygon(names, corners, holes)
    for kind, message in poly.issues:
        add(out, prim, geometry_rules.polygon_issue(kind, message, solid, checked))
    if not poly.ok:
        return None
    frame = rigid(poly.axes.T, poly.origin)
    if solid:
        _ftiny(prim, out, "prism length", length)
        _inward(prim, out, "length", length)
        feats = [abs(length), poly.min_edge]
        sign = 1 if length > 0 else -1
        return Shape("prism", kw, frame, sign, True, {"length": length}, poly, feats)
    return Shape("face", kw, frame, 1, False, {}, poly, [poly.min_edge])


def _precision(prim: Primitive, shape: Shape, sv: np.ndarray, out: list[Diagnostic]) -> bool:
    """Compare the smallest feature (world units) with the largest world coordinate."""
    lo, hi = shape.bounds()
    corners = np.array(
        [[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
    )
    placement = shape.placement(np.asarray(prim.transform, dtype=np.float64))
    world = corners @ placement[:3, :3].T + placement[:3, 3]
    feature = min(shape.features) * float(sv[-1])
    coord = max(float(np.max(np.abs(world))), feature)
    return _precision_ratio(prim, feature, coord, out)


def lint_small_face(
    prim: Primitive, transforms: TransformInfo, out: list[Diagnostic]
) -> int | None:
    """The lint-path checks of a checked triangle or strictly convex quad, in plain Python.

    Such a face cannot self-intersect or have holes, and what else the polygon analysis
    finds (repeats, planarity, zero area) the checker reports: only finiteness, the
    transform and precision remain. Returns its triangle count, or None when the face needs
    the full analysis (other sizes, holes, reflex corners, non-finite numbers).

    Faces of 5 to 48 vertices go through `midpoly.mid_polygon` (plain Python too), which
    proves them simple or leaves them to the full analysis.
    """
    vs = prim.vertices
    k = len(vs)
    if prim.keyword not in ("f", "fh") or not normals_finite(vs):
        return None  # a non-finite normal: the general path reports it
    got = _usable_transform(transforms, prim.transform)
    if got is None:
        return None
    sv, m = got
    if prim.holes or k not in (3, 4):
        return _lint_mid_face(prim, sv, m, out)
    pts = [v.point for v in vs]
    if not all(math.isfinite(c) for p in pts for c in p):
        return None
    edges = [
        (b[0] - a[0], b[1] - a[1], b[2] - a[2]) for a, b in zip(pts, pts[1:] + pts[:1], strict=True)
    ]
    # Newell normal; every corner must turn the same way about it, clearly (strictly convex).
    nx = ny = nz = 0.0
    for a, b in zip(pts, pts[1:] + pts[:1], strict=True):
        nx += (a[1] - b[1]) * (a[2] + b[2])
        ny += (a[2] - b[2]) * (a[0] + b[0])
        nz += (a[0] - b[0]) * (a[1] + b[1])
    lengths = [math.sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]) for e in edges]
    size = max(lengths)
    nlen = math.sqrt(nx * nx + ny * ny + nz * nz)
    if not size > 0 or nlen <= 1e-9 * size * size:
        return None
    for i in range(k):
        a, b = edges[i - 1], edges[i]
        turn = (
            (a[1] * b[2] - a[2] * b[1]) * nx
            + (a[2] * b[0] - a[0] * b[2]) * ny
            + (a[0] * b[1] - a[1] * b[0]) * nz
        )
        if turn <= 1e-9 * nlen * size * size:
            return None
    coord = _world_extent(pts, m)
    feature = min(lengths) * float(sv[-1])
    _precision_ratio(prim, feature, max(coord, feature), out)
    return k - 2


def _lint_mid_face(
    prim: Primitive, sv: np.ndarray, m: list[list[float]], out: list[Diagnostic]
) -> int | None:
    """`lint_small_face` for a face of 5 to 48 vertices, or with holes or seams: simple
    (proved in plain Python) and with nothing but what the checker reports, only the
    transform and precision are left to check, measured as for the small faces."""
    vs = prim.vertices
    if len(vs) > MAX_VERTICES:
        return None
    pts = [v.point for v in vs]
    if not all(abs(c) <= MAX_COORD for p in pts for c in p):
        return None  # non-finite or overflowing: the full analysis reports it
    holes = prim.holes if prim.keyword == "fh" else None
    poly = mid_polygon([v.name for v in vs], pts, holes)
    if poly is None or any(kind not in CHECKER_FACE_KINDS for kind, _ in poly.issues):
        return None
    coord = _world_extent(pts, m)
    feature = poly.min_edge * float(sv[-1])
    _precision_ratio(prim, feature, max(coord, feature), out)
    return poly.cap_triangles


def normals_finite(vs: Sequence[Vertex]) -> bool:
    """Whether every vertex normal given is finite: on the lint path a face's normals matter
    for nothing else (a smoothed mesh gives every vertex one)."""
    for v in vs:
        n = v.normal
        if n is not None and not (
            math.isfinite(n[0]) and math.isfinite(n[1]) and math.isfinite(n[2])
        ):
            return False
    return True


def _usable_transform(
    transforms: TransformInfo, transform: np.ndarray
) -> tuple[np.ndarray, list[list[float]]] | None:
    """(singular values, 3x4 rows) of a finite, clearly non-singular transform: what the
    lint's face paths take; anything else is left to the full analysis."""
    sv, finite_xf, m = transforms.get(transform)
    if not finite_xf or sv[0] == 0 or sv[-1] <= 1e-12 * sv[0] or sv[-1] < MIN_SCALE:
        return None
    return sv, m


def _world_extent(pts: list[tuple[float, float, float]], m: list[list[float]]) -> float:
    """The largest |world coordinate| of the points under the transform's 3x4 rows."""
    coord = 0.0
    for p in pts:
        for row in m:
            w = abs(row[0] * p[0] + row[1] * p[1] + row[2] * p[2] + row[3])
            if w > coord:
                coord = w
    return coord


def _precision_ratio(prim: Primitive, feature: float, coord: float, out: list[Diagnostic]) -> bool:
    found, meshed = geometry_rules.precision(feature, coord)
    add(out, prim, found)
    return meshed
