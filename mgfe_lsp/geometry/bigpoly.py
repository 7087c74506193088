"""`analyse_polygon` in O(n log n) for the large polygons that are clearly convex.

`polygon.analyse_polygon` compares every pair of vertices and of edges (welding, seams,
crossings): exact for any polygon, but a 2,000-vertex face costs seconds and 4 million-entry
matrices. A face whose vertices are all distinct (no seams, no welds) and that turns the same
way, clearly, at every corner, once around, is simple: nothing can cross or touch. For such a
face the analysis needs no pair at all, and `large_convex_polygon` builds the same result the
general analysis would (a property test compares the two). Anything else, or anything close to
a threshold, gets None and takes the general path.
"""

from __future__ import annotations

import math

import numpy as np

from mgfe_lsp.geometry.polygon import (
    AREA_EPS,
    CROSS_EPS,
    PLANAR_WARN,
    PolygonAnalysis,
    _frame,
    _signed_area_2d,
    newell,
)

#: Faces with fewer vertices take `midpoly` or the general path.
MIN_VERTICES = 16
#: Clear convexity: every corner turns by more than asin(_TURN) and no edge is shorter than
#: _EDGES of the longest, so no vertex comes nearer a non-adjacent edge than 1e-7 of the
#: longest edge (the general path's touching tolerance is 1e-9 of an edge); and every
#: corner's orientation value is 100 times the general path's collinearity bound.
_TURN = 1e-5
_EDGES = 1e-2
_ORIENT = 100 * CROSS_EPS
#: Distinct points on a grid this fine (unit extent) are far apart for the welding (1e-12).
_GRID = 1e-9


def _distinct(unit: np.ndarray) -> bool:
    """True when no two points are within half a grid cell (so none would be welded).

    Two points closer than that share a cell on at least one of the 8 grids shifted by half a
    cell along each axis, so a duplicate-free rounding on all 8 proves them apart.
    """
    n = len(unit)
    for shift in range(8):
        offset = np.array([(shift >> a) & 1 for a in range(3)], dtype=np.float64) * 0.5
        cells = np.floor(unit / _GRID + offset)
        if len(np.unique(cells, axis=0)) < n:
            return False
    return True


def large_convex_polygon(names: list[str], points: np.ndarray) -> PolygonAnalysis | None:
    """The `analyse_polygon(names, points)` result of a large, clearly convex face, or None."""
    n = len(names)
    if n < MIN_VERTICES or len(set(names)) < n:
        return None
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    if not np.isfinite(pts).all():
        return None
    origin0 = pts.mean(axis=0)
    extent0 = float(np.max(np.linalg.norm(pts - origin0, axis=1)))
    if not extent0 > 0:
        return None
    scale = extent0
    unit = (pts - origin0) / scale
    if not _distinct(unit):
        return None
    normal = newell(unit)
    nlen = float(np.linalg.norm(normal))
    if nlen <= 1e3 * AREA_EPS:
        return None
    axes = _frame(normal, unit[1] - unit[0])
    fp = unit @ axes.T
    xy = fp[:, :2]
    e = np.roll(xy, -1, axis=0) - xy
    lengths = np.sqrt((e * e).sum(axis=1))
    if not lengths.min() > _EDGES * lengths.max():
        return None
    prev = np.roll(e, 1, axis=0)
    cross = prev[:, 0] * e[:, 1] - prev[:, 1] * e[:, 0]
    dot = (prev * e).sum(axis=1)
    if not (cross > np.maximum(_TURN * np.roll(lengths, 1) * lengths, _ORIENT)).all():
        return None
    # All left turns: once around (a pentagram turns twice).
    if abs(float(np.arctan2(cross, dot).sum()) - 2 * math.pi) > 1.0:
        return None
    planarity = float(np.max(np.abs(fp[:, 2])))
    issues: list[tuple[str, str]] = []
    if planarity > PLANAR_WARN:
        issues.append(
            ("non-planar", f"vertices leave the plane by {planarity:.3g} of the polygon size")
        )
    return PolygonAnalysis(
        origin=origin0,
        axes=axes,
        extent=extent0,
        points=fp * scale,
        names=list(names),
        contours=[np.arange(n, dtype=np.int64)],
        area=_signed_area_2d(xy) * scale * scale,
        planarity=planarity,
        min_edge=float(lengths.min()) * scale,
        issues=issues,
        local_points=pts,
    )
