"""`analyse_polygon` in plain Python for faces of 5 to 48 distinct vertices, clearly simple.

The general analysis spends 0.6-2 ms on such a face in numpy calls on arrays of a few rows:
L-shaped rooms, octagonal columns, notched walls. Plain floats decide them about five times
faster at 6 vertices, three times at 40. The frame is built exactly as the general path
builds it (the centroid, unit extent, Newell normal and first edge), and simplicity is proved
pair by pair: every two edges that share no vertex are clearly apart (boxes apart, or no
crossing and no vertex within four times the touching tolerance of the other edge; signs in
doubt are decided exactly, as there), and at every corner the two edges clearly do not fold
back over each other. Anything else, or anything close to a threshold, gets None and takes
the general path, which decides it exactly; property tests compare the two.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from mgfe_lsp.geometry.polygon import (
    _ORIENT_DOUBT,
    AREA_EPS,
    PLANAR_WARN,
    TOUCH_REL,
    WELD_EPS,
    PolygonAnalysis,
    _exact_orient_sign,
    _split_pinches,
    _split_seams,
    centre_extent,
    plane_frame,
)
from mgfe_lsp.rules.geometry import MAX_COORD

MIN_VERTICES = 5
#: Larger faces take the general path (the pairs grow as n^2) or, when convex, `bigpoly`.
MAX_VERTICES = 48
#: How far clear of each threshold a decision must be (the thresholds times this).
_MARGIN = 4.0
_WELD = _MARGIN * WELD_EPS


def mid_polygon(
    names: list[str],
    points: np.ndarray | Sequence[Sequence[float]],
    holes: list[int] | None = None,
) -> PolygonAnalysis | None:
    """The `analyse_polygon(names, points, holes)` result of a clearly simple face, or None.

    A face with distinct names needs 5 or more vertices (smaller ones have their own path);
    one whose outline comes back through a vertex (a seam to a hole) or an `fh` with `holes`
    may have fewer. Contours must not share a vertex (a hole hanging from the outline).
    """
    k = len(names)
    seams = not holes and len(set(names)) != k
    if k > MAX_VERTICES or k < (3 if holes or seams else MIN_VERTICES):
        return None
    pts = [(float(p[0]), float(p[1]), float(p[2])) for p in points]
    if not all(abs(c) <= MAX_COORD for p in pts for c in p):
        return None  # non-finite or overflowing (squares of differences would overflow)
    (ox, oy, oz), extent = centre_extent(pts)
    if not extent > 0:
        return None
    # Identify by name; distinct names must be clearly apart (the general path would weld
    # them). A name's first use gives its point, as there.
    index_of: dict[str, int] = {}
    ids: list[int] = []
    u: list[tuple[float, float, float]] = []
    first: list[int] = []
    for i, name in enumerate(names):
        j = index_of.get(name)
        if j is None:
            px, py, pz = pts[i]
            p = ((px - ox) / extent, (py - oy) / extent, (pz - oz) / extent)
            for q in u:  # (the first test fails for nearly every pair)
                if abs(p[0] - q[0]) <= _WELD and abs(p[1] - q[1]) <= _WELD:
                    if abs(p[2] - q[2]) <= _WELD:
                        return None  # welded (or nearly): the general path identifies them
            j = index_of[name] = len(u)
            u.append(p)
            first.append(i)
        ids.append(j)
    bounds = [0, *(holes or []), k]
    raw = [ids[bounds[i] : bounds[i + 1]] for i in range(len(bounds) - 1)]
    if any(c[i] == c[i - 1] for c in raw for i in range(len(c))):
        return None  # a repeat next to itself: the general path drops and reports it
    outline = raw[0]
    n0 = len(outline)
    if n0 < 3:
        return None
    nx = ny = nz = 0.0
    for i in range(n0):
        a, b = u[outline[i]], u[outline[(i + 1) % n0]]
        nx += a[1] * b[2] - a[2] * b[1]
        ny += a[2] * b[0] - a[0] * b[2]
        nz += a[0] * b[1] - a[1] * b[0]
    nlen = math.sqrt(nx * nx + ny * ny + nz * nz)
    if nlen <= _MARGIN * 2 * AREA_EPS:
        return None
    z = (nx / nlen, ny / nlen, nz / nlen)
    # Clear of 1e-9, below which the general path picks another axis.
    frame = plane_frame(z, u[outline[0]], u[outline[1]], u, 1e-6)
    if frame is None:
        return None
    x, y, fp = frame
    planarity = max(abs(p[2]) for p in fp)
    if abs(planarity - PLANAR_WARN) <= 1e-9:
        return None
    xs = [p[0] for p in fp]
    ys = [p[1] for p in fp]
    if holes:
        contours = raw
    elif seams:
        seq = _split_t_junctions(outline, xs, ys)
        if seq is None:
            return None
        contours = [lp for c in _split_seams(seq) for lp in _split_pinches(c)]
    else:
        contours = raw
    contours = [c for c in contours if c]
    if not contours or any(len(c) < 3 for c in contours):
        return None
    if sum(map(len, contours)) != len({i for c in contours for i in c}):
        return None  # a vertex shared by two contours or visited twice: the general path
    areas = [_area(xs, ys, c) for c in contours]
    order = sorted(range(len(contours)), key=lambda i: -abs(areas[i]))
    if len(order) > 1 and abs(areas[order[1]]) >= (1 - 1e-9) * abs(areas[order[0]]):
        return None  # which contour is the outline is in doubt
    outer = order[0]
    order = [outer] + [i for i in range(len(contours)) if i != outer]
    contours = [contours[i] for i in order]
    areas = [areas[i] for i in order]
    if areas[0] < 0:
        contours[0] = contours[0][::-1]
        areas[0] = -areas[0]
    issues: list[tuple[str, str]] = []
    if planarity > PLANAR_WARN:
        issues.append(
            ("non-planar", f"vertices leave the plane by {planarity:.3g} of the polygon size")
        )
    for i in range(1, len(contours)):
        if areas[i] > 0:
            if not holes:
                return None  # a seam to a second region: the general path reports it
            issues.append(("hole-direction", f"hole {i} runs the outline's way; reversed"))
            contours[i] = contours[i][::-1]
            areas[i] = -areas[i]
    if any(abs(a) <= _MARGIN * AREA_EPS for a in areas):
        return None
    # Edges of every contour: (from, to) vertex ids, neighbours within a contour.
    edges: list[tuple[int, int]] = []
    starts: list[int] = []
    for c in contours:
        starts.append(len(edges))
        edges += [(c[i], c[(i + 1) % len(c)]) for i in range(len(c))]
    m = len(edges)
    ex = [xs[b] - xs[a] for a, b in edges]
    ey = [ys[b] - ys[a] for a, b in edges]
    dd = [ex[i] * ex[i] + ey[i] * ey[i] for i in range(m)]
    prev = [0] * m  # the edge before each one in its contour
    for c, s0 in zip(contours, starts, strict=True):
        for i in range(len(c)):
            prev[s0 + i] = s0 + (i - 1) % len(c)
    for i in range(m):
        # The corner between an edge and the one before: leaving it, the two must clearly
        # not run the same way (a fold back); running straight on through it is fine.
        j = prev[i]
        ux, uy, wx, wy = -ex[j], -ey[j], ex[i], ey[i]
        near = _MARGIN * TOUCH_REL * math.sqrt(dd[j] * dd[i])
        if abs(ux * wy - uy * wx) <= near and ux * wx + uy * wy > -near:
            return None
    # Each edge's box, widened by more than the touching distance (edges are at most 2 long
    # at unit extent): two edges with disjoint boxes neither cross nor touch.
    pad = 4 * _MARGIN * TOUCH_REL
    box = [
        (min(xs[a], xs[b]) - pad, max(xs[a], xs[b]) + pad,
         min(ys[a], ys[b]) - pad, max(ys[a], ys[b]) + pad)
        for a, b in edges
    ]  # fmt: skip
    for i in range(m):
        lox, hix, loy, hiy = box[i]
        for j in range(i + 1, m):
            bl = box[j]
            if bl[0] > hix or lox > bl[1] or bl[2] > hiy or loy > bl[3]:
                continue
            if j == prev[i] or i == prev[j]:
                continue  # neighbours: the corner test above
            if not _clear(xs, ys, edges, ex, ey, dd, i, j):
                return None
    # With every edge clear of every other, each hole lies wholly inside or outside the
    # outline and the other holes: its first vertex tells.
    for i in range(1, len(contours)):
        probe = contours[i][0]
        if not _inside(xs, ys, probe, contours[0]):
            return None  # outside the outline: the general path reports it
        if any(_inside(xs, ys, probe, o) for o in contours[1:] if o is not contours[i]):
            return None  # nested
    return PolygonAnalysis(
        origin=np.array([ox, oy, oz]),
        axes=np.array([x, y, z]),
        extent=extent,
        points=np.array(fp) * extent,
        names=[names[i] for i in first],
        contours=[np.asarray(c, dtype=np.int64) for c in contours],
        area=sum(areas) * extent * extent,
        planarity=planarity,
        min_edge=min(math.sqrt(v) for v in dd) * extent,
        issues=issues,
        local_points=np.array([pts[i] for i in first]),
    )


def _area(xs: list[float], ys: list[float], c: list[int]) -> float:
    n = len(c)
    s = 0.0
    for i in range(n):
        a, b = c[i], c[(i + 1) % n]
        s += xs[a] * ys[b] - xs[b] * ys[a]
    return 0.5 * s


def _split_t_junctions(seq: list[int], xs: list[float], ys: list[float]) -> list[int] | None:
    """`polygon._split_t_junctions` in floats, or None where a vertex is near the test's
    thresholds (on an edge's line or at its ends) and the general path should decide."""
    pts = sorted(set(seq))
    n = len(seq)
    out: list[int] = []
    for i, a in enumerate(seq):
        b = seq[(i + 1) % n]
        out.append(a)
        ax, ay = xs[a], ys[a]
        dx, dy = xs[b] - ax, ys[b] - ay
        dd = dx * dx + dy * dy
        if dd == 0:
            continue
        near = TOUCH_REL * dd
        inner = []
        for k in pts:
            if k == a or k == b:
                continue
            vx, vy = xs[k] - ax, ys[k] - ay
            off = abs(dx * vy - dy * vx)
            if off > _MARGIN * near:
                continue
            if off * _MARGIN >= near:
                return None  # near the line's tolerance
            t = vx * dx + vy * dy
            if abs(t) <= 1e-9 * dd or abs(t - dd) <= 1e-9 * dd:
                return None
            if 0 < t < dd:
                inner.append((t, k))
        out.extend(k for _, k in sorted(inner))
    return out


def _inside(xs: list[float], ys: list[float], k: int, contour: list[int]) -> bool:
    """`polygon._point_in_polygon` (even-odd ray casting), in floats."""
    x, y = xs[k], ys[k]
    inside = False
    n = len(contour)
    for i in range(n):
        a, b = contour[i], contour[(i + 1) % n]
        ya, yb = ys[a], ys[b]
        if (ya > y) != (yb > y):
            xi = xs[a] + (y - ya) * (xs[b] - xs[a]) / (yb - ya)
            if x < xi:
                inside = not inside
    return inside


def _sign(xs: list[float], ys: list[float], a: int, b: int, c: int) -> int:
    """sign((b - a) x (c - a)), exact where the floating-point value is in doubt (as the
    general path decides it)."""
    ux, uy = xs[b] - xs[a], ys[b] - ys[a]
    vx, vy = xs[c] - xs[a], ys[c] - ys[a]
    o = ux * vy - uy * vx
    if abs(o) > _ORIENT_DOUBT * (abs(ux * vy) + abs(uy * vx) + abs(ux) + abs(uy)):
        return 1 if o > 0 else -1
    return _exact_orient_sign(xs[a], ys[a], xs[b], ys[b], xs[c], ys[c])


def _clear(
    xs: list[float], ys: list[float], edges: list[tuple[int, int]], ex: list[float],
    ey: list[float], dd: list[float], i: int, j: int,
) -> bool:  # fmt: skip
    """Whether edges i and j (sharing no vertex) clearly neither cross nor touch."""
    for s, other in ((i, edges[j]), (j, edges[i])):
        (px, py), dx, dy, d2 = (xs[edges[s][0]], ys[edges[s][0]]), ex[s], ey[s], dd[s]
        tol = _MARGIN * TOUCH_REL * d2
        for m in other:
            vx, vy = xs[m] - px, ys[m] - py
            t = vx * dx + vy * dy
            if abs(dx * vy - dy * vx) <= tol and -tol <= t <= d2 + tol:
                return False  # a vertex on (or nearly on) the other edge
    (i0, i1), (j0, j1) = edges[i], edges[j]
    if _sign(xs, ys, i0, i1, j0) * _sign(xs, ys, i0, i1, j1) >= 0:
        return True
    return _sign(xs, ys, j0, j1, i0) * _sign(xs, ys, j0, j1, i1) >= 0
