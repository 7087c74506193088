"""Turn a `Tolerance` into segment counts for a whole scene, within clamps and a budget.

Planning is analytic: triangle counts are predicted from the formulas in
`tessellate.predicted_triangles`, so a tolerance that would need billions of triangles is
refused before anything is allocated.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mgfe_lsp.diagnostics import Diagnostic
from mgfe_lsp.geometry.checks import TransformInfo, add
from mgfe_lsp.geometry.shapes import Shape, ellipsoid_radius
from mgfe_lsp.geometry.tessellate import Segments, predicted_triangles
from mgfe_lsp.geometry.tolerance import (
    _N_CAP,
    HARD_TRIANGLE_LIMIT,
    Tolerance,
    _ceil_to,
    circle_error,
    segments_for,
    sphere_error,
    sphere_segments_for,
    torus_error,
    torus_segments_for,
)
from mgfe_lsp.rules import geometry as geometry_rules
from mgfe_lsp.semantics.scene import Primitive


@dataclass
class Planned:
    index: int  # position in the caller's primitive list
    prim: Primitive
    shape: Shape
    segments: Segments
    triangles: int
    eps_local: float
    error_local: float  # closed-form deviation at the chosen counts (local units)
    clamped: bool


def world_bounds(prim: Primitive, shape: Shape) -> tuple[np.ndarray, np.ndarray]:
    lo, hi = shape.bounds()
    c = np.array(
        [[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
    )
    placement = shape.placement(np.asarray(prim.transform, dtype=np.float64))
    w = c @ placement[:3, :3].T + placement[:3, 3]
    return w.min(axis=0), w.max(axis=0)


def choose_segments(shape: Shape, eps: float, tol: Tolerance) -> tuple[Segments, float, bool]:
    """Counts for `eps` (local units), the resulting closed-form error, and whether clamped."""
    p = shape.params
    kw = {"n_min": tol.n_min, "n_max": tol.n_max}
    free = {"n_min": tol.n_min, "n_max": 1 << 62}
    if shape.kind == "sph":
        n = sphere_segments_for(p["r"], eps, **kw)
        clamped = n >= tol.n_max - 3 and sphere_segments_for(p["r"], eps, **free) > n
        return Segments(n), sphere_error(p["r"], n), clamped
    if shape.kind in ("cone", "ring"):
        # The rim sagitta bounds both directions of the deviation (facets lie closer).
        r = max(p["r1"], p["r2"]) if shape.kind == "cone" else p["rmax"]
        n = segments_for(r, eps, **kw)
        clamped = n >= tol.n_max - 3 and segments_for(r, eps, **free) > n
        return Segments(n), circle_error(r, n), clamped
    if shape.kind == "torus":
        nu, nv = torus_segments_for(p["R"], p["r"], eps, **kw)
        clamped = False
        if max(nu, nv) >= tol.n_max - 3:
            fu, fv = torus_segments_for(p["R"], p["r"], eps, **free)
            clamped = fu > nu or fv > nv
        return Segments(nu, nv), torus_error(p["R"], p["r"], nu, nv), clamped
    return Segments(), 0.0, False


def _usable(eps: float) -> float:
    """A local tolerance the formulas can take: an instance scaled to 1e-320 by an array
    divides the world tolerance into infinity (and one scaled to 1e300 into zero), which
    means "as coarse (or as fine) as the clamps allow", not an error."""
    return min(max(eps, 1e-300), 1e300)


class _Counts:
    """The scene's triangle count as a function of the common tolerance factor, in arrays.

    The same counts as `choose_segments` and `predicted_triangles` give one shape at a time
    (tests compare them), computed for all shapes at once: the budget search evaluates the
    scene some fifty times, and ten thousand array instances must not cost fifty times ten
    thousand Python calls.
    """

    def __init__(self, shapes: list[Shape], eps: list[float], tol: Tolerance) -> None:
        self.lo = float(_ceil_to(tol.n_min, 4))
        self.hi = max(self.lo, float(4 * (tol.n_max // 4)))
        sph: list[tuple[float, float]] = []
        linear: list[tuple[float, float, int]] = []  # (radius, eps, triangles per segment)
        tori: list[tuple[float, float, float, int]] = []  # (R + r, r, eps, horn)
        self.fixed = 0
        for shape, e in zip(shapes, eps, strict=True):
            p = shape.params
            if shape.kind == "sph":
                sph.append((p["r"], e))
            elif shape.kind == "cone":
                per = predicted_triangles(shape, Segments(1))
                linear.append((max(p["r1"], p["r2"]), e, per))
            elif shape.kind == "ring":
                linear.append((p["rmax"], e, predicted_triangles(shape, Segments(1))))
            elif shape.kind == "torus":
                tori.append((p["R"] + p["r"], p["r"], e, int(bool(p["horn"]))))
            else:
                self.fixed += predicted_triangles(shape, Segments())
        self.sph = np.array(sph, dtype=np.float64).reshape(-1, 2)
        self.linear = np.array(linear, dtype=np.float64).reshape(-1, 3)
        self.tori = np.array(tori, dtype=np.float64).reshape(-1, 4)

    def _n(self, r: np.ndarray, tol: np.ndarray, sphere: bool) -> np.ndarray:
        """`sphere_segments_for` (sphere) or `segments_for`, elementwise."""
        r = np.abs(r)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            ratio = tol / r
            s = np.sqrt(np.minimum(ratio, 1.0) if sphere else np.minimum(ratio, 1.0) / 2.0)
            asin = np.arcsin(s)
            need = np.pi / asin if sphere else np.pi / (2.0 * asin)
        floor = 4.0 if sphere else 3.0
        need = np.where(s == 0, _N_CAP, np.minimum(_N_CAP, need))
        need = np.where(ratio >= 1.0, floor, np.maximum(need, floor))
        n = np.clip(4.0 * np.ceil(need / 4.0), self.lo, self.hi)
        return np.where((r == 0) | ~np.isfinite(r), self.lo, n)

    def total(self, factor: float) -> int:
        out = self.fixed
        if len(self.sph):
            n = self._n(self.sph[:, 0], self.sph[:, 1] * factor, sphere=True)
            out += int(np.sum(n * n - 2 * n))
        if len(self.linear):
            n = self._n(self.linear[:, 0], self.linear[:, 1] * factor, sphere=False)
            out += int(np.sum(n * self.linear[:, 2]))
        if len(self.tori):
            half = self.tori[:, 2] * factor / 2
            nu = self._n(self.tori[:, 0], half, sphere=False)
            nv = self._n(self.tori[:, 1], half, sphere=False)
            out += int(np.sum(2 * nu * nv - 2 * nu * self.tori[:, 3]))
        return out


def plan(
    items: list[tuple[int, Primitive, Shape]],
    tol: Tolerance,
    *,
    fixed_triangles: int = 0,
    transforms: TransformInfo | None = None,
) -> tuple[list[Planned], list[Diagnostic]]:
    """Segment counts for every shape, honouring n_min/n_max, the budget and the hard limit.

    `fixed_triangles` counts towards the budget and the hard limit: faces the lint path
    checked without a `Shape` (their triangle count does not depend on the tolerance).
    """
    out: list[Diagnostic] = []
    if not items:
        return [], out
    transforms = transforms or TransformInfo()
    diagonal = 0.0
    if tol.mode == "relative":
        los, his = [], []
        for _, prim, shape in items:
            # Curved shapes in plain floats, as the precision check left them (`world_bounds`
            # costs ~15 us an item in numpy).
            box = shape.world_box(prim.transform, transforms.get(prim.transform)[2])
            if box is None:
                lo, hi = world_bounds(prim, shape)
                los.append(lo.tolist())
                his.append(hi.tolist())
            else:
                (c0, c1, c2), (e0, e1, e2) = box
                los.append([c0 - e0, c1 - e1, c2 - e2])
                his.append([c0 + e0, c1 + e1, c2 + e2])
        lo = np.min(los, axis=0)
        hi = np.max(his, axis=0)
        diagonal = float(np.linalg.norm(hi - lo))
    base_eps = []
    for _, prim, shape in items:
        smax = float(transforms.get(prim.transform)[0][0])
        centre = None
        radius = 0.0
        if tol.mode == "pixels" and tol.eye is not None:
            lo, hi = world_bounds(prim, shape)
            centre = 0.5 * (lo + hi)
            radius = ellipsoid_radius(shape) * smax
        base_eps.append(_usable(tol.world_eps(diagonal, centre, radius) / smax))

    def run(factor: float) -> list[Planned]:
        res = []
        for (i, prim, shape), eps in zip(items, base_eps, strict=True):
            e = _usable(eps * factor)
            seg, err, clamped = choose_segments(shape, e, tol)
            ntri = predicted_triangles(shape, seg)
            res.append(Planned(i, prim, shape, seg, ntri, e, err, clamped))
        return res

    planned = run(1.0)
    total = sum(p.triangles for p in planned)
    budget = max(min(tol.budget, HARD_TRIANGLE_LIMIT) - fixed_triangles, 1)
    if total > budget:
        # The search evaluates the whole scene at every step: in arrays, so that its cost
        # is a few numpy operations a step, not a Python call per primitive per step.
        counts = _Counts([s for _, _, s in items], base_eps, tol)
        lo_f, hi_f = 0.0, 40.0  # log2 of the factor
        while counts.total(2.0**hi_f) > budget and hi_f < 200:
            hi_f *= 2
        for _ in range(40):
            mid = 0.5 * (lo_f + hi_f)
            if counts.total(2.0**mid) > budget:
                lo_f = mid
            else:
                hi_f = mid
        factor = 2.0**hi_f
        coarse = run(factor)
        worst = max(planned, key=lambda p: p.triangles)
        new_total = sum(p.triangles for p in coarse)
        add(out, worst.prim, geometry_rules.triangle_budget(total, budget, factor, new_total))
        planned = coarse
    for p in planned:
        if p.clamped:
            found = geometry_rules.tolerance_clamped(
                p.shape.keyword, tol.n_max, p.error_local, p.eps_local
            )
            add(out, p.prim, found)
    kept: list[Planned] = []
    running = fixed_triangles
    refused = 0
    for p in planned:
        if p.triangles > HARD_TRIANGLE_LIMIT or running + p.triangles > HARD_TRIANGLE_LIMIT:
            refused += 1
            if p.triangles > HARD_TRIANGLE_LIMIT or refused == 1:
                found = geometry_rules.tessellation_refused(
                    p.shape.keyword, p.triangles, running, HARD_TRIANGLE_LIMIT
                )
                add(out, p.prim, found)
            continue
        running += p.triangles
        kept.append(p)
    return kept, out
