"""Participating media: single scattering of the scene's light, ray-marched.

* `fullspace`: homogeneous everywhere; the view-ray transmittance is closed-form e^(-kt d)
  and the in-scattered light is integrated over steps with the exact per-step weight
  (1 - e^(-kt dt)) / kt.
* Media inside closed solids: the view ray's interval through the solid comes from the
  closed-form intersections of its canonical shape (triangles for prisms); inside it the
  march uses the piecewise-constant extinction and albedo of `ktgridfile`/`albedogridfile`
  grids (cells over the solid's world bounding box, docs/gridfile.md), or the constant
  values. Light reaching a point through a homogeneous medium is attenuated by the exact
  length inside the solid; through a grid medium by a transmittance precomputed once per
  light sample on the grid's points (a deep shadow map) and interpolated.
* Emission `em` is a radiance source em / (pi * 179) per unit optical depth, so an opaque
  emitting medium glows like a surface with `ed em`.
* Medium boundaries are not visible surfaces (a null interface, as in Mitsuba).

Phase functions take cos theta between the light's propagation direction and the scattered
direction (forward = +1): Isotropic; Henyey-Greenstein with g = k; Schlick with k (native,
not an HG approximation); Schlick2 = r * Schlick(k) + (1 - r) * Schlick(l).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from mgfe_lsp.geometry.plan import world_bounds
from mgfe_lsp.geometry.tessellate import Segments, build_local
from mgfe_lsp.render.camera import Camera
from mgfe_lsp.render.intersect import canonical_hits, triangle_roots
from mgfe_lsp.render.linalg import affine, dot, linear
from mgfe_lsp.render.scene import EFFICACY, RenderScene
from mgfe_lsp.semantics.scene import MediumState

if TYPE_CHECKING:
    from mgfe_lsp.render.shade import LightSample

# ------------------------------------------------------------------ phase functions


def phase_hg(c: np.ndarray, g: float) -> np.ndarray:
    return np.asarray((1 - g * g) / (4 * math.pi * (1 + g * g - 2 * g * c) ** 1.5))


def phase_schlick(c: np.ndarray, k: float) -> np.ndarray:
    return np.asarray((1 - k * k) / (4 * math.pi * (1 - k * c) ** 2))


def phase(medium: MediumState, c: np.ndarray) -> np.ndarray:
    kind = medium.phf_type
    if kind == "Henyey-Greenstein":
        return phase_hg(c, medium.k)
    if kind == "Schlick":
        return phase_schlick(c, medium.k)
    if kind == "Schlick2":
        mixed: np.ndarray = medium.r * phase_schlick(c, medium.k) + (1 - medium.r) * phase_schlick(
            c, medium.l
        )
        return mixed
    iso: np.ndarray = np.full(np.shape(c), 1 / (4 * math.pi))
    return iso


def sample_hg(g: float, u: np.ndarray) -> np.ndarray:
    """cos theta distributed as HG(g), from uniform u in [0, 1)."""
    if abs(g) < 1e-4:
        return np.asarray(1 - 2 * u)
    s = (1 - g * g) / (1 - g + 2 * g * u)
    return np.asarray((1 + g * g - s * s) / (2 * g))


def sample_schlick(k: float, u: np.ndarray) -> np.ndarray:
    """cos theta distributed as Schlick(k) (inverse of its closed-form CDF)."""
    if abs(k) < 1e-6:
        return np.asarray(1 - 2 * u)
    return np.asarray((2 * u + k - 1) / (2 * k * u + 1 - k))


def mean_cosine_schlick(k: float) -> float:
    """The exact mean cosine of Schlick(k)."""
    if abs(k) < 1e-6:
        return 0.0
    return 1 / k - (1 - k * k) / (2 * k * k) * math.log((1 + k) / (1 - k))


# ------------------------------------------------------------------ volumes


@dataclass
class Volume:
    """One medium: a closed solid (or everything, for fullspace) with its values."""

    medium: MediumState
    kind: str | None  # canonical kind, None for fullspace
    params: dict[str, float]
    closed: bool
    inv: np.ndarray  # world -> canonical (or primitive-local for prisms)
    tris: np.ndarray | None  # local triangles for prisms
    lo: np.ndarray
    hi: np.ndarray
    kt_grid: np.ndarray | None  # (nz, ny, nx) factors
    albedo_grid: np.ndarray | None

    @property
    def homogeneous(self) -> bool:
        return self.kt_grid is None and self.albedo_grid is None

    def interval(self, o: np.ndarray, d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(t_in, t_out) of rays o + t d through the solid (t_in >= 0; empty: t_out <= t_in)."""
        n = len(o)
        if self.kind is None:
            return np.zeros(n), np.full(n, np.inf)
        oc = affine(o, self.inv)
        dc = linear(d, self.inv[:3, :3])
        if self.tris is not None:
            roots = triangle_roots(oc, dc, self.tris)
        else:
            roots = canonical_hits(self.kind, self.params, self.closed, oc, dc)
        r = np.stack(roots, axis=1)
        have = np.isfinite(r)
        t_in = np.where(have, r, np.inf).min(axis=1)
        t_out = np.where(have, r, -np.inf).max(axis=1)
        ok = have.sum(axis=1) >= 2
        t_in = np.where(ok, np.maximum(t_in, 0.0), 0.0)
        t_out = np.where(ok, t_out, 0.0)
        return t_in, t_out

    def values(self, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Extinction and albedo at world points (grid cells, nearest)."""
        m = self.medium
        kt = np.full(len(p), m.kt)
        al = np.full(len(p), m.albedo)
        for grid, out in ((self.kt_grid, kt), (self.albedo_grid, al)):
            if grid is None:
                continue
            nz, ny, nx = grid.shape
            span = np.where(self.hi > self.lo, self.hi - self.lo, 1.0)
            f = (p - self.lo) / span
            i = np.clip((f[:, 0] * nx).astype(np.int64), 0, nx - 1)
            j = np.clip((f[:, 1] * ny).astype(np.int64), 0, ny - 1)
            k = np.clip((f[:, 2] * nz).astype(np.int64), 0, nz - 1)
            out *= grid[k, j, i]
        return kt, al


def volumes(scene: RenderScene) -> list[Volume]:
    """Every medium of the scene (cached on the scene object)."""
    cached = scene.grids.get("__volumes__")
    if cached is not None:
        return list(cached)
    from mgfe_lsp.semantics.gridfile import Grid, parse_grid
    from mgfe_lsp.workspace.loader import Loader

    loader = Loader()

    def grid(path: str | None, kind: str) -> np.ndarray | None:
        if not path:
            return None
        text = loader.read_text(path)
        g = parse_grid(text, kind) if text is not None else None
        return np.asarray(g.values, dtype=np.float64) if isinstance(g, Grid) else None

    out: list[Volume] = []
    for m in scene.fullspace:
        out.append(
            Volume(
                m,
                None,
                {},
                True,
                np.eye(4),
                None,
                np.full(3, -np.inf),
                np.full(3, np.inf),
                None,
                None,
            )
        )
    for it in scene.items:
        if it.medium is None or not it.shape.solid:
            continue
        m = it.medium
        lo, hi = world_bounds(it.prim, it.shape)
        transform = np.asarray(it.prim.transform, dtype=np.float64)
        if it.shape.kind == "prism":
            mesh = build_local(it.shape, Segments())
            tris = mesh.vertices[mesh.faces]
            inv = np.linalg.inv(transform)
        else:
            tris = None
            inv = np.linalg.inv(transform @ it.shape.frame)
        out.append(
            Volume(
                m,
                it.shape.kind,
                it.shape.params,
                it.shape.closed,
                inv,
                tris,
                lo,
                hi,
                grid(m.ktgridfile, "kt"),
                grid(m.albedogridfile, "albedo"),
            )
        )
    scene.grids["__volumes__"] = out
    return out


# ------------------------------------------------------------------ light through media


def _bounded_transmittance(vols: list[Volume], p: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Transmittance from points p to one light position through the bounded homogeneous
    media (exact inside lengths)."""
    w = target - p
    dist = np.linalg.norm(w, axis=1)
    d = w / np.maximum(dist, 1e-300)[:, None]
    tau = np.zeros(len(p))
    for v in vols:
        t0, t1 = v.interval(p, d)
        inside = np.clip(np.minimum(t1, dist) - t0, 0.0, None)
        tau += v.medium.kt * inside
    return np.exp(-tau)


class GridTransmittance:
    """Light transmittance to one light sample through one grid medium, precomputed on the
    grid's points and looked up trilinearly."""

    def __init__(self, vol: Volume, light: np.ndarray, steps: int = 32) -> None:
        self.light = light
        nz, ny, nx = vol.kt_grid.shape if vol.kt_grid is not None else (16, 16, 16)
        self.n = np.array([max(nx, 8), max(ny, 8), max(nz, 8)]) + 1
        self.vol = vol
        gx, gy, gz = (np.linspace(vol.lo[a], vol.hi[a], self.n[a]) for a in range(3))
        pts = np.stack(np.meshgrid(gx, gy, gz, indexing="ij"), axis=-1).reshape(-1, 3)
        w = light - pts
        dist = np.linalg.norm(w, axis=1)
        d = w / np.maximum(dist, 1e-300)[:, None]
        t0, t1 = vol.interval(pts, d)
        t1 = np.minimum(t1, dist)
        length = np.clip(t1 - t0, 0.0, None)
        tau = np.zeros(len(pts))
        for k in range(steps):
            t = t0 + (k + 0.5) / steps * length
            kt, _ = vol.values(pts + t[:, None] * d)
            tau += kt * length / steps
        self.tau = tau.reshape(tuple(self.n))

    def __call__(self, p: np.ndarray) -> np.ndarray:
        v = self.vol
        q = p.copy()
        out = np.ones(len(p))
        # A point outside the grid's box sees the light through the box only if its path
        # crosses it; then the transmittance is the one stored where the path enters.
        outside = np.any((p < v.lo) | (p > v.hi), axis=1)
        if np.any(outside):
            o = p[outside]
            w = self.light - o
            dist = np.linalg.norm(w, axis=1)
            d = w / np.maximum(dist, 1e-300)[:, None]
            t0, t1 = v.interval(o, d)
            crosses = (np.minimum(t1, dist) > t0) & (t0 > 0)
            q[outside] = o + t0[:, None] * d
            out[np.flatnonzero(outside)[~crosses]] = 0.0  # marked: transmittance 1 below
        span = np.where(v.hi > v.lo, v.hi - v.lo, 1.0)
        f = np.clip((q - v.lo) / span, 0.0, 1.0) * (self.n - 1)
        i0 = np.minimum(f.astype(np.int64), self.n - 2)
        fr = f - i0
        tau = np.zeros(len(p))
        for dx in (0, 1):
            for dy in (0, 1):
                for dz in (0, 1):
                    wgt = (
                        np.where(dx, fr[:, 0], 1 - fr[:, 0])
                        * np.where(dy, fr[:, 1], 1 - fr[:, 1])
                        * np.where(dz, fr[:, 2], 1 - fr[:, 2])
                    )
                    tau += wgt * self.tau[i0[:, 0] + dx, i0[:, 1] + dy, i0[:, 2] + dz]
        return np.where(out > 0, np.exp(-tau), 1.0)


def wrap_lighting(scene: RenderScene, lighting: object) -> object:
    """Attenuate every light sample's shadow function by the media between point and light."""
    from mgfe_lsp.render.shade import Lighting

    assert isinstance(lighting, Lighting)
    vols = volumes(scene)
    if not vols or lighting.headlight:
        return lighting
    # Light on its way to a point in fullspace fog loses only what the fog absorbs, as in
    # Radiance's -me/-ma (its shadow rays see kt (1 - albedo)): the light scattered out of
    # that path is taken as scattered back into it by the unbounded fog. Bounded media keep
    # strict single scattering (every interaction removes the light), as volpath does.
    full_kt = sum(v.medium.kt * (1.0 - v.medium.albedo) for v in vols if v.kind is None)
    homog = [v for v in vols if v.kind is not None and v.homogeneous]
    grids = [v for v in vols if v.kind is not None and not v.homogeneous]
    wrapped: list[Callable[[np.ndarray, np.ndarray], np.ndarray]] = []
    for s, lit in zip(lighting.samples, lighting.shadows, strict=True):
        gts = [GridTransmittance(v, s.position) for v in grids]

        def f(
            p: np.ndarray,
            n: np.ndarray,
            lit: Callable[..., np.ndarray] = lit,
            pos: np.ndarray = s.position,
            gts: list[GridTransmittance] = gts,
        ) -> np.ndarray:
            out = lit(p, n)
            if full_kt > 0:
                out = out * np.exp(-full_kt * np.linalg.norm(pos - p, axis=1))
            if homog:
                out = out * _bounded_transmittance(homog, p, pos)
            for g in gts:
                out = out * g(p)
            return out

        wrapped.append(f)
    return Lighting(lighting.samples, wrapped, False)


# ------------------------------------------------------------------ view rays

#: Ambient radiance the default (headlight) lighting scatters in media.
AMBIENT = 0.5 / math.pi


#: In-scattering uses at most this many light samples (every point along every view ray
#: queries each of them); their power is shared among the ones kept.
INSCATTER_LIGHTS = 8


def _inscatter_lights(lighting: object) -> list[tuple[LightSample, Callable[..., np.ndarray]]]:
    from mgfe_lsp.render.shade import Lighting, LightSample

    assert isinstance(lighting, Lighting)
    pairs = list(zip(lighting.samples, lighting.shadows, strict=True))
    if len(pairs) <= INSCATTER_LIGHTS:
        return pairs
    step = len(pairs) / INSCATTER_LIGHTS
    keep = [pairs[int(i * step)] for i in range(INSCATTER_LIGHTS)]
    total = sum((p[0].power for p in pairs), np.zeros(3))
    kept = sum((p[0].power for p in keep), np.zeros(3))
    scale = np.divide(total, kept, out=np.ones(3), where=kept > 0)
    return [(LightSample(s.position, s.normal, s.power * scale, s.area), f) for s, f in keep]


def _light_at(lighting: object, medium_pts: np.ndarray, d: np.ndarray, vol: Volume) -> np.ndarray:
    """In-scattered radiance per unit scattering coefficient at points (before attenuation
    towards the eye): sum over lights of L * geom * visibility * phase."""
    from mgfe_lsp.render.shade import Lighting

    assert isinstance(lighting, Lighting)
    out = np.zeros((len(medium_pts), 3))
    if lighting.headlight:
        return out + AMBIENT
    zero = np.zeros_like(medium_pts)
    for s, lit in _inscatter_lights(lighting):
        w = s.position - medium_pts
        d2 = np.einsum("ij,ij->i", w, w)
        dist = np.sqrt(d2)
        l = w / np.maximum(dist, 1e-300)[:, None]  # noqa: E741
        if s.normal is not None:
            geom = np.maximum(0.0, -dot(l, s.normal)) / (d2 + s.area / math.pi)
        else:
            geom = 1.0 / np.maximum(d2, 1e-300)
        need = geom > 0
        if not np.any(need):
            continue
        idx = np.flatnonzero(need)
        vis = lit(medium_pts[idx], zero[idx])
        cos = np.einsum("ij,ij->i", l[idx], d[idx])
        out[idx] += (geom[idx] * vis * phase(vol.medium, cos))[:, None] * s.power[None, :]
    return out


def media_mask(scene: RenderScene, cam: Camera) -> list[np.ndarray]:
    """Per bounded medium, which view rays (H*W) pass through it (its silhouette)."""
    d = cam.directions().reshape(-1, 3)
    o = np.broadcast_to(cam.eye, d.shape)
    out = []
    for v in volumes(scene):
        if v.kind is not None:
            t0, t1 = v.interval(o, d)
            out.append(t1 > t0)
    return out


def apply_media(
    scene: RenderScene,
    cam: Camera,
    img: np.ndarray,
    dist: np.ndarray,
    lighting: object,
    steps: int,
    rays: np.ndarray | None = None,
    poll: Callable[[], object] | None = None,
) -> np.ndarray:
    """Attenuate the surface radiance along each view ray and add in-scatter and emission
    (only along the view rays `rays`, indices into H*W, when given). `poll` is called at
    every step of the march (it raises to stop a cancelled or overdue render)."""
    if rays is not None:
        out = img.copy()
        dirs = cam.directions().reshape(-1, 3)[rays]
        out[rays] = _march(scene, cam.eye, dirs, img[rays], dist[rays], lighting, steps, poll)
        return out
    d = cam.directions().reshape(-1, 3)
    return _march(scene, cam.eye, d, img, dist, lighting, steps, poll)


def _march(
    scene: RenderScene,
    eye: np.ndarray,
    d: np.ndarray,
    img: np.ndarray,
    dist: np.ndarray,
    lighting: object,
    steps: int,
    poll: Callable[[], object] | None = None,
) -> np.ndarray:
    from mgfe_lsp.render.shade import Lighting

    vols = volumes(scene)
    if not vols:
        return img
    # Fullspace fog scatters no light of the sources towards the eye, as Radiance's global
    # medium (-me/-ma) does: the scattered light is kept on the lights' paths instead (see
    # wrap_lighting), and what reaches the eye from the fog itself is its ambient radiance,
    # which direct lighting (rpict -av 0) sets to zero; the headlight's ambient stays.
    ambient_only = isinstance(lighting, Lighting) and lighting.headlight
    o = np.broadcast_to(eye, d.shape)
    lo, hi = scene.bounds()
    far = float(np.max(np.linalg.norm(np.array([lo, hi]) - eye, axis=1))) * 2.0
    t_end = np.where(np.isfinite(dist), dist, far)
    out = img.copy()
    # Each medium attenuates what lies behind it along the ray; media are taken in order of
    # their entry distance, so nearer ones also attenuate the light of farther ones.
    segs = []
    for v in vols:
        t0, t1 = v.interval(o, d)
        t1 = np.minimum(t1, t_end)
        segs.append((v, t0, t1))
    order = sorted(
        range(len(segs)),
        key=lambda i: (
            float(np.nanmedian(np.where(segs[i][2] > segs[i][1], segs[i][1], np.nan)))
            if np.any(segs[i][2] > segs[i][1])
            else np.inf
        ),
        reverse=True,
    )
    for i in order:  # farthest first: each layer attenuates what was accumulated behind it
        v, t0, t1 = segs[i]
        sel = np.flatnonzero(t1 > t0)
        if len(sel) == 0:
            continue
        a, b = t0[sel], t1[sel]
        length = b - a
        ds = d[sel]
        trans = np.ones(len(sel))
        add = np.zeros((len(sel), 3))
        em = v.medium.em / (math.pi * EFFICACY)
        for k in range(steps):
            if poll is not None:
                poll()
            ta = a + k / steps * length
            mid = ta + 0.5 / steps * length
            p = o[sel] + mid[:, None] * ds
            kt, al = v.values(p)
            dt = length / steps
            absorbed = 1.0 - np.exp(-kt * dt)  # = kt * (1 - e^(-kt dt)) / kt
            if np.any(al > 0) or em > 0:
                src = np.zeros((len(sel), 3))
                if np.any(al > 0) and (v.kind is not None or ambient_only):
                    src += al[:, None] * _light_at(lighting, p, ds, v)
                src += em
                add += (trans * absorbed)[:, None] * src
            trans = trans * (1.0 - absorbed)
        out[sel] = out[sel] * trans[:, None] + add
    return out
