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
)
from mgfe_lsp.rules.geometry import MAX_COORD

MIN_VERTICES = 5
#: Larger faces take the general path (the pairs grow as n^2) or, when convex, `bigpoly`.
MAX_VERTICES = 48
#: How far clear of each threshold a decision must be (the thresholds times this).
_MARGIN = 4.0


def mid_polygon(
    names: list[str], points: np.ndarray | Sequence[Sequence[float]]
) -> PolygonAnalysis | None:
    """The `analyse_polygon(names, points)` result of a clearly simple face, or None."""
    k = len(names)
    if not MIN_VERTICES <= k <= MAX_VERTICES or len(set(names)) != k:
        return None
    pts = [(float(p[0]), float(p[1]), float(p[2])) for p in points]
    if not all(abs(c) <= MAX_COORD for p in pts for c in p):
        return None  # non-finite or overflowing (squares of differences would overflow)
    ox = sum(p[0] for p in pts) / k
    oy = sum(p[1] for p in pts) / k
    oz = sum(p[2] for p in pts) / k
    extent = max(math.sqrt((x - ox) ** 2 + (y - oy) ** 2 + (z - oz) ** 2) for x, y, z in pts)
    if not extent > 0:
        return None
    u = [((x - ox) / extent, (y - oy) / extent, (z - oz) / extent) for x, y, z in pts]
    for i in range(k):
        a = u[i]
        for j in range(i + 1, k):
            b = u[j]
            if max(abs(a[0] - b[0]), abs(a[1] - b[1]), abs(a[2] - b[2])) <= _MARGIN * WELD_EPS:
                return None  # welded (or nearly): the general path identifies them
    nx = ny = nz = 0.0
    for i in range(k):
        a, b = u[i], u[(i + 1) % k]
        nx += a[1] * b[2] - a[2] * b[1]
        ny += a[2] * b[0] - a[0] * b[2]
        nz += a[0] * b[1] - a[1] * b[0]
    nlen = math.sqrt(nx * nx + ny * ny + nz * nz)
    if nlen <= _MARGIN * 2 * AREA_EPS:
        return None
    z = (nx / nlen, ny / nlen, nz / nlen)
    e = (u[1][0] - u[0][0], u[1][1] - u[0][1], u[1][2] - u[0][2])
    d = e[0] * z[0] + e[1] * z[1] + e[2] * z[2]
    x = (e[0] - d * z[0], e[1] - d * z[1], e[2] - d * z[2])
    xl = math.sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2])
    if xl < 1e-6:
        return None  # the general path picks another axis below 1e-9
    x = (x[0] / xl, x[1] / xl, x[2] / xl)
    y = (z[1] * x[2] - z[2] * x[1], z[2] * x[0] - z[0] * x[2], z[0] * x[1] - z[1] * x[0])
    fp = [
        (
            p[0] * x[0] + p[1] * x[1] + p[2] * x[2],
            p[0] * y[0] + p[1] * y[1] + p[2] * y[2],
            p[0] * z[0] + p[1] * z[1] + p[2] * z[2],
        )
        for p in u
    ]
    planarity = max(abs(p[2]) for p in fp)
    if abs(planarity - PLANAR_WARN) <= 1e-9:
        return None
    area = 0.0
    for i in range(k):
        area += fp[i][0] * fp[(i + 1) % k][1] - fp[(i + 1) % k][0] * fp[i][1]
    area *= 0.5
    if area <= _MARGIN * AREA_EPS:
        return None  # zero or negative (the outline winds the other way about its normal)
    xs = [p[0] for p in fp]
    ys = [p[1] for p in fp]
    ex = [xs[(i + 1) % k] - xs[i] for i in range(k)]
    ey = [ys[(i + 1) % k] - ys[i] for i in range(k)]
    dd = [ex[i] * ex[i] + ey[i] * ey[i] for i in range(k)]
    for i in range(k):
        # Corner i, between edges i - 1 and i: leaving it, the two must clearly not run the
        # same way (a fold back); running straight on through it is fine.
        ux, uy, wx, wy = -ex[i - 1], -ey[i - 1], ex[i], ey[i]
        size = math.sqrt(dd[i - 1] * dd[i])
        near = _MARGIN * TOUCH_REL * size
        if abs(ux * wy - uy * wx) <= near and ux * wx + uy * wy > -near:
            return None
    # Each edge's box, widened by more than the touching distance (edges are at most 2 long
    # at unit extent): two edges with disjoint boxes neither cross nor touch.
    pad = 4 * _MARGIN * TOUCH_REL
    lox = [min(xs[i], xs[(i + 1) % k]) - pad for i in range(k)]
    hix = [max(xs[i], xs[(i + 1) % k]) + pad for i in range(k)]
    loy = [min(ys[i], ys[(i + 1) % k]) - pad for i in range(k)]
    hiy = [max(ys[i], ys[(i + 1) % k]) + pad for i in range(k)]
    for i in range(k):
        for j in range(i + 2, k if i else k - 1):  # not its neighbours (edge k-1 is edge 0's)
            if lox[j] > hix[i] or lox[i] > hix[j] or loy[j] > hiy[i] or loy[i] > hiy[j]:
                continue
            if not _clear(xs, ys, ex, ey, dd, i, j, k):
                return None
    lengths = [math.sqrt(v) for v in dd]
    issues: list[tuple[str, str]] = []
    if planarity > PLANAR_WARN:
        issues.append(
            ("non-planar", f"vertices leave the plane by {planarity:.3g} of the polygon size")
        )
    return PolygonAnalysis(
        origin=np.array([ox, oy, oz]),
        axes=np.array([x, y, z]),
        extent=extent,
        points=np.array(fp) * extent,
        names=list(names),
        contours=[np.arange(k, dtype=np.int64)],
        area=area * extent * extent,
        planarity=planarity,
        min_edge=min(lengths) * extent,
        issues=issues,
        local_points=np.array(pts),
    )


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
    xs: list[float], ys: list[float], ex: list[float], ey: list[float], dd: list[float],
    i: int, j: int, k: int,
) -> bool:  # fmt: skip
    """Whether edges i and j (sharing no vertex) clearly neither cross nor touch."""
    ends = ((i, (i + 1) % k), (j, (j + 1) % k))
    for a, b in ((0, 1), (1, 0)):
        s, (m0, m1) = ends[a][0], ends[b]
        px, py, dx, dy, d2 = xs[s], ys[s], ex[s], ey[s], dd[s]
        tol = _MARGIN * TOUCH_REL * d2
        for m in (m0, m1):
            vx, vy = xs[m] - px, ys[m] - py
            t = vx * dx + vy * dy
            if abs(dx * vy - dy * vx) <= tol and -tol <= t <= d2 + tol:
                return False  # a vertex on (or nearly on) the other edge
    (i0, i1), (j0, j1) = ends
    if _sign(xs, ys, i0, i1, j0) * _sign(xs, ys, i0, i1, j1) >= 0:
        return True
    return _sign(xs, ys, j0, j1, i0) * _sign(xs, ys, j0, j1, i1) >= 0
