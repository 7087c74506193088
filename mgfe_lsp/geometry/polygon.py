"""Planar polygons with seams and holes: analysis before any triangle is made.

MGF writes a face with holes either as `fh` (separate contours) or as one `f` whose outline
runs into each hole and back along the same edge (a seam). Vertices are identified by their
MGF name, then by position, so a seam edge is recognised as the pair (a, b), (b, a) and
removed; what is left are the contours. A seam whose sides only partly coincide (the way back
passes a vertex of the way in) is first split at that vertex, and a contour that visits a
vertex twice (a hole hanging from one vertex) is split there into loops. Everything is decided
in a frame centred on the polygon and scaled to unit size, so nothing underflows; whether a
vertex touches an edge is judged relative to that edge's own length (a convex sliver with a
0.4-unit side next to a 1e6-unit one is simple), and whether two edges cross is decided with
exact rational arithmetic wherever the floating-point sign is in doubt.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

#: Relative thresholds (the polygon is scaled to unit extent first).
AREA_EPS = 1e-12
WELD_EPS = 1e-12
PLANAR_WARN = 1e-3
CROSS_EPS = 1e-12
#: A vertex touches an edge when it is within this fraction of the edge's length of it.
TOUCH_REL = 1e-9
#: Orientation values below this bound (times the magnitude of the terms) are recomputed exactly.
_ORIENT_DOUBT = 16 * 2.0**-52


@dataclass
class PolygonAnalysis:
    """Result of `analyse_polygon`; `issues` are (kind, message) pairs, kinds below.

    kinds: "repeated" (dropped consecutive duplicates), "degenerate" (zero area or a contour
    with fewer than 3 vertices), "self-intersecting", "holes" (a contour outside the outline,
    nested or touching, or a hole of zero area), "hole-direction" (a hole going the outline's
    way; reversed), "non-planar" (out-of-plane / extent above PLANAR_WARN).
    """

    origin: np.ndarray  # (3,) centroid of the distinct points, local coordinates
    axes: np.ndarray  # (3, 3) rows x, y, z of the frame; z is the unit Newell normal
    extent: float  # max distance of a point from the origin
    points: np.ndarray  # (P, 3) distinct points in frame coordinates (unscaled)
    names: list[str]  # one MGF name per distinct point
    contours: list[np.ndarray]  # outline first (CCW about z), then holes (CW)
    area: float  # net area (outline minus holes), frame units
    planarity: float  # max |z| / extent
    min_edge: float
    issues: list[tuple[str, str]] = field(default_factory=list)
    #: The distinct points exactly as written (local coordinates), for exact placement.
    local_points: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    #: A single strictly convex contour (set by the small-polygon fast path): a fan
    #: triangulates it, no triangulator needed.
    convex: bool = False

    @property
    def cap_triangles(self) -> int:
        """Triangles in a triangulation of the contours: each hole adds two."""
        return sum(len(c) for c in self.contours) + 2 * (len(self.contours) - 1) - 2

    @property
    def ok(self) -> bool:
        bad = {"degenerate", "self-intersecting", "holes"}
        return not any(kind in bad for kind, _ in self.issues)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross product without np.cross's per-call overhead."""
    return np.stack(
        [
            a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
            a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
            a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0],
        ],
        axis=-1,
    )


def _frame(normal: np.ndarray, first_edge: np.ndarray) -> np.ndarray:
    z = normal / np.linalg.norm(normal)
    x = first_edge - np.dot(first_edge, z) * z
    if np.linalg.norm(x) < 1e-9:
        # Pick any axis not parallel to z.
        x = np.eye(3)[int(np.argmin(np.abs(z)))]
        x = x - np.dot(x, z) * z
    x = x / np.linalg.norm(x)
    return np.stack([x, _cross(z, x), z])


def newell(points: np.ndarray) -> np.ndarray:
    """Twice the vector area of the closed polygon (the sum of edge cross products)."""
    nxt = np.concatenate([points[1:], points[:1]])
    area: np.ndarray = _cross(points, nxt).sum(axis=0)
    return area


def _signed_area_2d(xy: np.ndarray) -> float:
    x, y = xy[:, 0], xy[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def _split_seams(seq: list[int]) -> list[list[int]]:
    """Remove edges traversed both ways and walk what is left into closed contours."""
    edges = [(seq[i], seq[(i + 1) % len(seq)]) for i in range(len(seq))]
    alive = [True] * len(edges)
    for i, (a, b) in enumerate(edges):
        if not alive[i]:
            continue
        for j in range(len(edges)):
            if j != i and alive[j] and edges[j] == (b, a):
                alive[i] = alive[j] = False
                break
    contours: list[list[int]] = []
    remaining = [i for i in range(len(edges)) if alive[i]]
    used = set()
    for start in remaining:
        if start in used:
            continue
        contour = []
        i = start
        while i not in used:
            used.add(i)
            contour.append(edges[i][0])
            end = edges[i][1]
            # Prefer the next live edge in written order that starts where this one ends.
            candidates = [j for j in remaining if j not in used and edges[j][0] == end]
            if not candidates:
                break
            later = [j for j in candidates if j > i]
            i = later[0] if later else candidates[0]
        contours.append(contour)
    return contours


def _orient_signs(a0: np.ndarray, a1: np.ndarray, b: np.ndarray) -> np.ndarray:
    """sign(orient(a0[i], a1[i], b[j])) for all i, j: exact, however thin the triangle.

    The floating-point value decides where it is clearly larger than its rounding error;
    the few entries in doubt are recomputed with rational arithmetic on the same doubles.
    """
    ux = a1[:, None, 0] - a0[:, None, 0]
    uy = a1[:, None, 1] - a0[:, None, 1]
    vx = b[None, :, 0] - a0[:, None, 0]
    vy = b[None, :, 1] - a0[:, None, 1]
    o = ux * vy - uy * vx
    bound = _ORIENT_DOUBT * (np.abs(ux * vy) + np.abs(uy * vx) + np.abs(ux) + np.abs(uy))
    sign: np.ndarray = np.sign(o)
    for i, j in zip(*np.nonzero(np.abs(o) <= bound), strict=True):
        sign[i, j] = _exact_orient_sign(
            float(a0[i, 0]), float(a0[i, 1]), float(a1[i, 0]), float(a1[i, 1]),
            float(b[j, 0]), float(b[j, 1]),
        )  # fmt: skip
    return sign


def _exact_orient_sign(ax: float, ay: float, bx: float, by: float, cx: float, cy: float) -> int:
    """sign((b - a) x (c - a)) in exact arithmetic on the doubles.

    Every double is an integer over a power of two; over the largest of those denominators
    all six are integers, and the sign is that of the same expression in Python integers
    (as exact as `Fraction`, without a gcd per operation: the doubtful entries are often many,
    the collinear vertices of axis-aligned walls).

    Those usually share a coordinate, and then one product is exactly zero: a difference of
    two doubles has the sign of the exact difference, so the other product's sign is exact.
    """
    ux, uy, vx, vy = bx - ax, by - ay, cx - ax, cy - ay
    if ux == 0 or vy == 0:
        return -((uy > 0) - (uy < 0)) * ((vx > 0) - (vx < 0))
    if uy == 0 or vx == 0:
        return ((ux > 0) - (ux < 0)) * ((vy > 0) - (vy < 0))
    ratios = [v.as_integer_ratio() for v in (ax, ay, bx, by, cx, cy)]
    k = max(d.bit_length() for _, d in ratios)
    iax, iay, ibx, iby, icx, icy = [n << (k - d.bit_length()) for n, d in ratios]
    exact = (ibx - iax) * (icy - iay) - (iby - iay) * (icx - iax)
    return (exact > 0) - (exact < 0)


def _segments_cross(
    p: np.ndarray, q: np.ndarray, adjacent: np.ndarray, ids: tuple[np.ndarray, np.ndarray]
) -> np.ndarray:
    """Pairwise test of 2-D segments p[i]->q[i]; True where two segments meet improperly.

    Segments that share no vertex may not cross (decided exactly) nor touch (a vertex within
    TOUCH_REL of the other segment's length of it); segments that share a vertex (neighbours
    in a contour, or a hole hanging from a vertex of the outline) may only meet there: they
    must not fold back over each other.
    """
    d = q - p
    s1 = _orient_signs(p, q, p)  # s1[i, j]: side of p[j] w.r.t. segment i
    s2 = _orient_signs(p, q, q)
    proper = (s1 * s2 < 0) & (s1.T * s2.T < 0)

    dd = (d * d).sum(-1)
    length = np.sqrt(dd)

    def on_segment(pt: np.ndarray) -> np.ndarray:
        # pt[j] within TOUCH_REL * |segment i| of segment i (its ends included).
        rel = pt[None, :, :] - p[:, None, :]
        t = (rel * d[:, None, :]).sum(-1)
        cross = d[:, None, 0] * rel[..., 1] - d[:, None, 1] * rel[..., 0]
        tol = TOUCH_REL * dd[:, None]
        near: np.ndarray = (np.abs(cross) <= tol) & (t >= -tol) & (t <= dd[:, None] + tol)
        return near

    touch = on_segment(p) | on_segment(q)
    touch = touch | touch.T
    bad: np.ndarray = proper | touch
    np.fill_diagonal(bad, False)
    pid, qid = ids
    share = (
        (pid[:, None] == pid[None, :]) | (pid[:, None] == qid[None, :])
        | (qid[:, None] == pid[None, :]) | (qid[:, None] == qid[None, :])
    ) | adjacent  # fmt: skip
    np.fill_diagonal(share, False)
    ii, jj = np.nonzero(share)
    if len(ii):
        bad[ii, jj] = False
        # From the shared vertex, the two segments must leave in different directions.
        at_p_i = (pid[ii] == pid[jj]) | (pid[ii] == qid[jj])
        at_p_j = (pid[jj] == pid[ii]) | (pid[jj] == qid[ii])
        u = np.where(at_p_i[:, None], d[ii], -d[ii])
        w = np.where(at_p_j[:, None], d[jj], -d[jj])
        cross = u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0]
        dot = (u * w).sum(-1)
        fold = (np.abs(cross) <= TOUCH_REL * length[ii] * length[jj]) & (dot > 0)
        bad[ii[fold], jj[fold]] = True
        bad = bad | bad.T
    return bad


def _split_t_junctions(seq: list[int], xy: np.ndarray) -> list[int]:
    """Insert, into each edge, the polygon's vertices that lie on it (sorted along it), so
    that a seam whose two sides only partly coincide cancels edge for edge."""
    pts = sorted(set(seq))
    # The distance test in Python floats (the same roundings as on numpy scalars) rules out
    # almost every vertex; `t` stays numpy's dot product (it may fuse its multiply-add).
    xs, ys = xy[:, 0].tolist(), xy[:, 1].tolist()
    out: list[int] = []
    for i, a in enumerate(seq):
        b = seq[(i + 1) % len(seq)]
        out.append(a)
        pa, d = xy[a], xy[b] - xy[a]
        dd = float(d @ d)
        if dd == 0:
            continue
        ax, ay = xs[a], ys[a]
        dx, dy = xs[b] - ax, ys[b] - ay
        near = TOUCH_REL * dd
        inner = []
        for k in pts:
            if k == a or k == b or abs(dx * (ys[k] - ay) - dy * (xs[k] - ax)) > near:
                continue
            t = float((xy[k] - pa) @ d)
            if 0 < t < dd:
                inner.append((t, k))
        out.extend(k for _, k in sorted(inner))
    return out


def _split_pinches(contour: list[int]) -> list[list[int]]:
    """Split a closed contour that visits a vertex more than once into simple loops."""
    if len(set(contour)) == len(contour):
        return [contour]
    loops: list[list[int]] = []
    stack: list[int] = []
    where: dict[int, int] = {}
    for k in [*contour, contour[0]]:
        if k in where:
            at = where[k]
            loop = stack[at:]
            if len(loop) > 0:
                loops.append(loop)
            for gone in stack[at + 1 :]:
                where.pop(gone, None)
            del stack[at + 1 :]
        else:
            where[k] = len(stack)
            stack.append(k)
    return [lp for lp in loops if lp]


def _point_in_polygon(pt: np.ndarray, xy: np.ndarray) -> bool:
    x, y = pt
    xs, ys = xy[:, 0], xy[:, 1]
    xn, yn = np.roll(xs, -1), np.roll(ys, -1)
    crosses = (ys > y) != (yn > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        xi = xs + (y - ys) * (xn - xs) / (yn - ys)
    return bool(np.count_nonzero(crosses & (x < xi)) % 2)


def analyse_polygon(
    names: list[str],
    points: np.ndarray,
    holes: list[int] | None = None,
    *,
    fast: bool = True,
) -> PolygonAnalysis:
    """Identify vertices, split seams/holes into contours and test simplicity and planarity.

    `names`/`points` are the vertices as written; `holes` (for `fh`) gives the index where
    each hole contour starts. The outline is CCW about the returned frame's z axis. `fast`
    lets triangles and convex quads take a plain-Python path with the same result.
    """
    if fast and not holes and len(names) in (3, 4):
        small = _small_polygon(names, points)
        if small is not None:
            return small
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    issues: list[tuple[str, str]] = []
    origin0 = pts.mean(axis=0)
    extent0 = float(np.max(np.linalg.norm(pts - origin0, axis=1))) if len(pts) else 0.0
    scale = extent0 if extent0 > 0 else 1.0
    unit = (pts - origin0) / scale

    # Identify by name, then weld distinct names at the same position. The closeness
    # matrix is computed once; the loop itself runs on Python lists (polygons are small).
    close = (np.abs(unit[:, None, :] - unit[None, :, :]).max(axis=2) <= WELD_EPS).tolist()
    index_of: dict[str, int] = {}
    first_of_point: list[int] = []  # written position of each distinct point's first use
    uniq_names: list[str] = []
    ids: list[int] = []
    for i, name in enumerate(names):
        k = index_of.get(name)
        if k is None:
            row = close[i]
            k = next((j for j, w in enumerate(first_of_point) if row[w]), None)
            if k is None:
                k = len(first_of_point)
                first_of_point.append(i)
                uniq_names.append(name)
            index_of[name] = k
        ids.append(k)
    uniq = unit[first_of_point]
    written = pts[first_of_point]

    bounds = [0, *(holes or []), len(ids)]
    raw_contours = [ids[bounds[i] : bounds[i + 1]] for i in range(len(bounds) - 1)]
    cleaned: list[list[int]] = []
    for c in raw_contours:
        dedup = [k for i, k in enumerate(c) if k != c[i - 1]] if len(c) > 1 else list(c)
        if len(dedup) < len(c):
            dropped = len(c) - len(dedup)
            issues.append(("repeated", f"{dropped} repeated consecutive vertex(es) dropped"))
        cleaned.append(dedup)

    upts = uniq
    # Newell normal of the written order: seams cancel, holes subtract.
    # Newell normal of the outline as written: for a seam polygon seams cancel and holes
    # subtract; for `fh` the holes are separate contours and do not take part.
    normal = newell(upts[cleaned[0]]) if len(cleaned[0]) >= 3 else np.zeros(3)
    nlen = float(np.linalg.norm(normal))
    first_edge = upts[cleaned[0][1]] - upts[cleaned[0][0]] if len(cleaned[0]) >= 2 else None
    if nlen <= 2 * AREA_EPS or first_edge is None:
        axes = np.eye(3)
        issues.append(("degenerate", "the polygon has zero area (collinear or cancelling)"))
        frame_pts = upts
        return PolygonAnalysis(
            origin0, axes, extent0, frame_pts * scale, uniq_names, [], 0.0, 0.0, 0.0, issues
        )
    axes = _frame(normal, first_edge)
    fp = upts @ axes.T  # unit-scaled frame coordinates
    planarity = float(np.max(np.abs(fp[:, 2]))) if len(fp) else 0.0
    if planarity > PLANAR_WARN:
        issues.append(
            ("non-planar", f"vertices leave the plane by {planarity:.3g} of the polygon size")
        )

    if holes:
        contours = cleaned
    else:
        seq = cleaned[0]
        if len(set(seq)) < len(seq):  # only a contour that comes back can have seams
            seq = _split_t_junctions(seq, fp[:, :2])
        contours = [lp for c in _split_seams(seq) for lp in _split_pinches(c)]
    contours = [c for c in contours if len(c) > 0]
    if any(len(c) < 3 for c in contours) or not contours:
        issues.append(("degenerate", "a contour has fewer than 3 distinct vertices"))
        return PolygonAnalysis(
            origin0, axes, extent0, fp * scale, uniq_names, [], 0.0, planarity, 0.0, issues
        )

    xy = fp[:, :2]
    areas = [_signed_area_2d(xy[c]) for c in contours]
    outer = int(np.argmax(np.abs(areas)))
    order = [outer] + [i for i in range(len(contours)) if i != outer]
    contours = [contours[i] for i in order]
    areas = [areas[i] for i in order]
    if areas[0] < 0:  # cannot happen for the Newell frame unless holes outweigh the outline
        contours[0] = contours[0][::-1]
        areas[0] = -areas[0]
    for i in range(1, len(contours)):
        if areas[i] > 0:
            if holes:
                issues.append(("hole-direction", f"hole {i} runs the outline's way; reversed"))
                contours[i] = contours[i][::-1]
                areas[i] = -areas[i]
            else:
                issues.append(("holes", "a seam joins a second region instead of a hole"))
    if abs(areas[0]) <= AREA_EPS:
        issues.append(("degenerate", "the outline has zero area (collinear vertices)"))
    elif any(abs(a) <= AREA_EPS for a in areas[1:]):
        issues.append(("holes", "a hole has zero area (collinear vertices)"))

    # Edges of all contours, with adjacency in contour order.
    p_list, q_list, owner = [], [], []
    for ci, c in enumerate(contours):
        for i in range(len(c)):
            p_list.append(c[i])
            q_list.append(c[(i + 1) % len(c)])
            owner.append(ci)
    e_p, e_q = np.array(p_list), np.array(q_list)
    m = len(e_p)
    adjacent = np.zeros((m, m), dtype=bool)
    start = 0
    for c in contours:
        k = len(c)
        idx = np.arange(start, start + k)
        adjacent[idx, np.roll(idx, -1)] = True
        start += k
    # A vertex visited twice within one contour (after pinches were split off) is a knot.
    shared = any(len(set(c)) < len(c) for c in contours)
    bad = _segments_cross(xy[e_p], xy[e_q], adjacent, (e_p, e_q))
    if shared or bad.any():
        issues.append(("self-intersecting", "edges cross or touch (the polygon is not simple)"))
    elif len(contours) > 1:
        outline = xy[contours[0]]
        on_outline = set(contours[0])
        for i, c in enumerate(contours[1:], start=1):
            # A vertex of the hole off the outline (a hole may hang from an outline vertex);
            # failing that, the middle of its first edge.
            k = next((k for k in c if k not in on_outline), None)
            probe = xy[k] if k is not None else (xy[c[0]] + xy[c[1]]) / 2
            if not _point_in_polygon(probe, outline):
                issues.append(("holes", f"contour {i} lies outside the outline"))
            elif any(_point_in_polygon(probe, xy[o]) for o in contours[1:] if o is not c):
                issues.append(("holes", f"hole {i} lies inside another hole"))

    edges = xy[e_q] - xy[e_p]
    min_edge = float(np.min(np.linalg.norm(edges, axis=1))) * scale
    return PolygonAnalysis(
        origin=origin0,
        axes=axes,
        extent=extent0,
        points=fp * scale,
        names=uniq_names,
        contours=[np.asarray(c, dtype=np.int64) for c in contours],
        area=float(sum(areas)) * scale * scale,
        planarity=planarity,
        min_edge=min_edge,
        issues=issues,
        local_points=written,
    )


Vec3 = tuple[float, float, float]


def centre_extent(pts: list[Vec3]) -> tuple[Vec3, float]:
    """The centroid of the points and their largest distance from it, in plain floats (the
    general path's `origin0` and `extent0`)."""
    k = len(pts)
    ox = sum(p[0] for p in pts) / k
    oy = sum(p[1] for p in pts) / k
    oz = sum(p[2] for p in pts) / k
    extent = max(math.sqrt((x - ox) ** 2 + (y - oy) ** 2 + (z - oz) ** 2) for x, y, z in pts)
    return (ox, oy, oz), extent


def plane_frame(
    z: Vec3, a: Vec3, b: Vec3, points: list[Vec3], min_x: float
) -> tuple[Vec3, Vec3, list[Vec3]] | None:
    """`_frame` in plain floats: the x axis along the edge a -> b projected off the unit
    normal z (None when that projection is shorter than `min_x`), y = z x x, and `points`
    in the frame."""
    e = (b[0] - a[0], b[1] - a[1], b[2] - a[2])
    d = e[0] * z[0] + e[1] * z[1] + e[2] * z[2]
    x = (e[0] - d * z[0], e[1] - d * z[1], e[2] - d * z[2])
    xl = math.sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2])
    if xl < min_x:
        return None
    x = (x[0] / xl, x[1] / xl, x[2] / xl)
    y = (z[1] * x[2] - z[2] * x[1], z[2] * x[0] - z[0] * x[2], z[0] * x[1] - z[1] * x[0])
    fp = [
        (
            p[0] * x[0] + p[1] * x[1] + p[2] * x[2],
            p[0] * y[0] + p[1] * y[1] + p[2] * y[2],
            p[0] * z[0] + p[1] * z[1] + p[2] * z[2],
        )
        for p in points
    ]
    return x, y, fp


def _small_polygon(names: list[str], points: np.ndarray) -> PolygonAnalysis | None:
    """`analyse_polygon` for a triangle or strictly convex quad, in plain Python.

    numpy costs about 0.3 ms per call on 3-4 points, which dominated the checks of meshes
    written as faces. Returns None for anything else (repeated or welded vertices, zero
    area, a reflex or collinear corner), which then takes the general path; where it
    answers, it gives the general path's result (tested on random polygons).
    """
    if len(set(names)) != len(names):
        return None
    pts = [(float(p[0]), float(p[1]), float(p[2])) for p in points]
    k = len(pts)
    (ox, oy, oz), extent = centre_extent(pts)
    if not extent > 0:
        return None
    u = [((x - ox) / extent, (y - oy) / extent, (z - oz) / extent) for x, y, z in pts]
    for i in range(k):
        for j in range(i + 1, k):
            a, b = u[i], u[j]
            if max(abs(a[0] - b[0]), abs(a[1] - b[1]), abs(a[2] - b[2])) <= WELD_EPS:
                return None
    nx = ny = nz = 0.0
    for i in range(k):
        a, b = u[i], u[(i + 1) % k]
        nx += a[1] * b[2] - a[2] * b[1]
        ny += a[2] * b[0] - a[0] * b[2]
        nz += a[0] * b[1] - a[1] * b[0]
    nlen = math.sqrt(nx * nx + ny * ny + nz * nz)
    if nlen <= 2 * AREA_EPS:
        return None
    z = (nx / nlen, ny / nlen, nz / nlen)
    frame = plane_frame(z, u[0], u[1], u, 1e-9)  # below: the general path picks another axis
    if frame is None:
        return None
    x, y, fp = frame
    area = 0.0
    for i in range(k):
        area += fp[i][0] * fp[(i + 1) % k][1] - fp[(i + 1) % k][0] * fp[i][1]
    area *= 0.5
    if area <= AREA_EPS:
        return None
    # Strict convexity: every corner turns left by more than the crossing threshold, so
    # no edge can cross or touch another (and no vertex is collinear with its neighbours).
    edges = [(fp[(i + 1) % k][0] - fp[i][0], fp[(i + 1) % k][1] - fp[i][1]) for i in range(k)]
    for i in range(k):
        ea, eb = edges[i - 1], edges[i]
        if ea[0] * eb[1] - ea[1] * eb[0] <= CROSS_EPS:
            return None
    if k == 4 and any(_near_py(fp, i, j) for i, j in ((0, 2), (2, 0), (1, 3), (3, 1))):
        return None  # a vertex within TOUCH_REL of an opposite edge: the general path decides
    planarity = max(abs(p[2]) for p in fp)
    issues: list[tuple[str, str]] = []
    if planarity > PLANAR_WARN:
        issues.append(
            ("non-planar", f"vertices leave the plane by {planarity:.3g} of the polygon size")
        )
    min_edge = min(math.sqrt(a * a + b * b) for a, b in edges) * extent
    frame = np.array(fp) * extent
    return PolygonAnalysis(
        origin=np.array([ox, oy, oz]),
        axes=np.array([x, y, z]),
        extent=extent,
        points=frame,
        names=list(names),
        contours=[np.arange(k, dtype=np.int64)],
        area=area * extent * extent,
        planarity=planarity,
        min_edge=min_edge,
        issues=issues,
        local_points=np.array(pts),
        convex=True,
    )


def _near_py(fp: list[tuple[float, float, float]], i: int, j: int) -> bool:
    """Whether an end of edge j is within TOUCH_REL * |edge i| of edge i (the general path's
    touch test, for a quad in plain Python)."""
    k = len(fp)
    (px, py, _), (qx, qy, _) = fp[i], fp[(i + 1) % k]
    dx, dy = qx - px, qy - py
    dd = dx * dx + dy * dy
    tol = TOUCH_REL * dd
    for x, y, _ in (fp[j], fp[(j + 1) % k]):
        rx, ry = x - px, y - py
        t = rx * dx + ry * dy
        if abs(dx * ry - dy * rx) <= tol and -tol <= t <= dd + tol:
            return True
    return False


def triangulate(
    points2d: np.ndarray, contours: list[np.ndarray], convex: bool = False
) -> np.ndarray:
    """Triangles (CCW) over the outline minus the holes, indexing `points2d`.

    Uses manifold3d's triangulator, which keeps every input vertex (collinear ones too), so
    the caps of a prism meet its walls edge for edge.
    """
    if len(contours) == 1 and len(contours[0]) == 3:
        return contours[0].reshape(1, 3).copy()
    if convex and len(contours) == 1:
        c = contours[0]
        return np.stack([np.full(len(c) - 2, c[0]), c[1:-1], c[2:]], axis=1).astype(np.int64)
    import manifold3d as m3  # only meshing a concave or holed polygon needs it

    polys = [np.ascontiguousarray(points2d[c], dtype=np.float64) for c in contours]
    tris = np.asarray(m3.triangulate(polys), dtype=np.int64).reshape(-1, 3)
    lookup = np.concatenate(contours)
    return lookup[tris]
