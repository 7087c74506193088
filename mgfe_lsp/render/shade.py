"""Surface shading: analytic normals, light samples, shadow maps and the reflection model.

Radiance units throughout (an emitter's radiance is ed / (pi * 179) as mgf2rad writes it), so
an image can be compared with `rpict -ab 0` at one fixed exposure. Direct light only: from
emitting surfaces (sampled by area), `ies` point sources, or, when the scene has neither, a
headlight with a little ambient light (which casts no visible shadow).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from mgfe_lsp.render.camera import Camera
from mgfe_lsp.render.linalg import affine, dot, linear
from mgfe_lsp.render.raster import rasterize
from mgfe_lsp.render.scene import Material, RenderScene, SceneMesh


@dataclass
class Hits:
    """First hits of the primary rays (only pixels that hit something)."""

    pixel: np.ndarray  # (N,) flat index into the H*W image
    position: np.ndarray  # (N, 3)
    normal: np.ndarray  # (N, 3) unit, outward (winding and sign), not yet facing the eye
    material: np.ndarray  # (N,)
    item: np.ndarray  # (N,)
    distance: np.ndarray  # (N,) along the ray
    direction: np.ndarray  # (N, 3) unit ray direction
    #: Where shadow queries start: the facet point (curved surfaces are shaded on the true
    #: surface, but the facets that cast shadows may lie a little outside it).
    shadow_origin: np.ndarray | None = None

    def subset(self, keep: np.ndarray) -> Hits:
        so = None if self.shadow_origin is None else self.shadow_origin[keep]
        return Hits(
            self.pixel[keep],
            self.position[keep],
            self.normal[keep],
            self.material[keep],
            self.item[keep],
            self.distance[keep],
            self.direction[keep],
            so,
        )

    @property
    def shadow_points(self) -> np.ndarray:
        return self.position if self.shadow_origin is None else self.shadow_origin


def canonical_normals(kind: str, params: dict[str, float], q: np.ndarray) -> np.ndarray:
    """Outward unit normals of a canonical shape at points q (N, 3) on or near it."""
    if kind == "sph":
        n = q.copy()
    elif kind == "cone":
        rho = np.hypot(q[:, 0], q[:, 1])
        safe = np.where(rho > 0, rho, 1.0)
        h = params["h"]
        n = np.column_stack(
            [q[:, 0] / safe * h, q[:, 1] / safe * h, np.full(len(q), params["r1"] - params["r2"])]
        )
    elif kind == "torus":
        rho = np.hypot(q[:, 0], q[:, 1])
        safe = np.where(rho > 0, rho, 1.0)
        c = np.column_stack([q[:, 0] / safe, q[:, 1] / safe, np.zeros(len(q))]) * params["R"]
        n = q - c
    else:
        raise ValueError(kind)
    ln = np.linalg.norm(n, axis=1, keepdims=True)
    return np.asarray(np.divide(n, ln, out=np.zeros_like(n), where=ln > 0))


def smooth_normals(
    scene: RenderScene,
    mesh: SceneMesh,
    items: np.ndarray,
    pos: np.ndarray,
    flat: np.ndarray,
    eye: np.ndarray,
    dirs: np.ndarray,
    dist: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Exact normals and distances for hits on curved surfaces: each ray is intersected with
    its item's true surface, taking the root nearest the facet hit (silhouette pixels whose
    ray misses the true surface keep the facet)."""
    from mgfe_lsp.render.intersect import canonical_hits

    out = flat.copy()
    t_out = dist.copy()
    for i in np.unique(items):
        place = mesh.placements.get(int(i))
        if place is None:
            continue
        sel = np.flatnonzero(items == i)
        shape = scene.items[int(i)].shape
        inv = np.linalg.inv(place)
        if eye.ndim == 2:  # one origin per ray (secondary rays)
            oc = affine(eye[sel], inv)
        else:
            oc = np.broadcast_to(inv[:3, :3] @ eye + inv[:3, 3], (len(sel), 3))
        dc = linear(dirs[sel], inv[:3, :3])
        best = np.full(len(sel), np.nan)
        for c in canonical_hits(shape.kind, shape.params, shape.closed, oc, dc):
            closer = np.isfinite(c) & (
                ~np.isfinite(best) | (np.abs(c - dist[sel]) < np.abs(best - dist[sel]))
            )
            best = np.where(closer, c, best)
        # Accept the true surface only near the facet (within a tenth of the distance).
        ok = np.isfinite(best) & (np.abs(best - dist[sel]) <= 0.1 * dist[sel])
        q = oc + np.where(ok, best, dist[sel])[:, None] * dc
        nc = canonical_normals(shape.kind, shape.params, q) * shape.sign
        if shape.kind == "cone":
            h = shape.params["h"]
            caps = (q[:, 2] <= 1e-9 * h) | (q[:, 2] >= h * (1 - 1e-9))
            ok &= ~caps  # a wall root on the rim is the cap's hit
        nw = linear(nc, inv[:3, :3].T)  # inverse transpose of the linear part
        ln = np.linalg.norm(nw, axis=1, keepdims=True)
        nw = np.divide(nw, ln, out=flat[sel].copy(), where=ln > 0)
        # Keep the facet's side: a normal that disagrees with its facet is numerical noise.
        good = np.einsum("ij,ij->i", nw, flat[sel]) > 0
        out[sel] = np.where(good[:, None], nw, flat[sel])
        t_out[sel] = np.where(ok, best, dist[sel])
    return out, t_out


def culled_back(scene: RenderScene) -> np.ndarray:
    """Per material: invisible from behind (one-sided; emitters stay opaque, as in Radiance,
    where a light source seen from behind is black)."""
    return np.array([m.sides == 1 and not m.emitter for m in scene.materials], dtype=bool)


def raster_hits(
    scene: RenderScene,
    mesh: SceneMesh,
    cam: Camera,
    *,
    exclude: np.ndarray | None = None,
    cancel: Callable[[], bool] | None = None,
) -> Hits:
    """Primary visibility with the z-buffer (triangles marked in `exclude` left out)."""
    sel = mesh.visible if exclude is None else mesh.visible & ~exclude
    idx = np.flatnonzero(sel)
    world = mesh.world_soa()
    if len(idx) < len(sel):
        world = world[:, :, idx]
    cull = culled_back(scene)[mesh.material[idx]] if len(idx) else None
    ids, depth = rasterize(
        camera_soa(cam, world), cam.tan_h, cam.tan_v, cam.width, cam.height, cam.near, cull, cancel
    )
    pix = np.flatnonzero(ids >= 0)
    tri = idx[ids[pix]]
    dirs = cam.directions().reshape(-1, 3)[pix]
    dist = depth[pix] / dot(dirs, cam.forward)
    return hits_from(scene, mesh, cam.eye, pix, tri, dirs, dist)


def camera_soa(cam: Camera, world: np.ndarray) -> np.ndarray:
    """World triangles (3 coordinates, 3 corners, T) to camera space in the same layout."""
    basis = np.stack([cam.right, cam.up, cam.forward])
    # One (3, 3) @ (3, 9T) product: BLAS is fast in this shape (unlike (N, 3) @ (3, 3)).
    rel = world.reshape(3, -1) - cam.eye[:, None]
    return np.asarray((basis @ rel).reshape(world.shape))


def hits_from(
    scene: RenderScene,
    mesh: SceneMesh,
    eye: np.ndarray,
    pix: np.ndarray,
    tri: np.ndarray,
    dirs: np.ndarray,
    dist: np.ndarray,
) -> Hits:
    """Hits of rays from `eye` (one point, or one origin per ray) given the triangle each
    pixel's ray hit and how far."""
    pos = eye + dirs * dist[:, None]
    facet = pos
    flat = mesh.normal[tri]
    smooth = mesh.smooth[tri]
    normal = flat.copy()
    if np.any(smooth):
        normal[smooth], dist[smooth] = smooth_normals(
            scene,
            mesh,
            mesh.item[tri][smooth],
            pos[smooth],
            flat[smooth],
            eye[smooth] if eye.ndim == 2 else eye,
            dirs[smooth],
            dist[smooth],
        )
        pos = eye + dirs * dist[:, None]
    return Hits(pix, pos, normal, mesh.material[tri], mesh.item[tri], dist, dirs, facet)


# ------------------------------------------------------------------ lights


@dataclass
class LightSample:
    position: np.ndarray  # (3,)
    normal: np.ndarray | None  # emitting side, None for a point source
    power: np.ndarray  # radiance * area (RGB) for surfaces, intensity (W/sr) for points
    area: float  # 0 for a point source


def _r2(n: int) -> np.ndarray:
    """The R2 low-discrepancy sequence in the unit square (deterministic, well spread)."""
    g = 1.32471795724474602596
    k = np.arange(1, n + 1)
    return np.column_stack([(0.5 + k / g) % 1.0, (0.5 + k / (g * g)) % 1.0])


def emitter_samples(scene: RenderScene, mesh: SceneMesh, count: int) -> list[LightSample]:
    """About `count` area samples over the emitting triangles (at least one per emitter)."""
    emit = np.array([m.emitter for m in scene.materials], dtype=bool)
    if not len(mesh.tris) or not np.any(emit):
        return []
    sel = np.flatnonzero(emit[mesh.material])
    if len(sel) == 0:
        return []
    t = mesh.tris[sel]
    area = 0.5 * np.linalg.norm(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]), axis=1)
    items = mesh.item[sel]
    total = float(area.sum())
    if not total > 0:
        return []
    out: list[LightSample] = []
    for i in np.unique(items):
        s = items == i
        a = area[s]
        ai = float(a.sum())
        if not ai > 0:
            continue
        n = max(1, int(round(count * ai / total)))
        cum = np.concatenate([[0.0], np.cumsum(a) / ai])
        uv = _r2(n)
        # The first coordinate picks a triangle by area and is reused inside it, so the
        # points stay stratified over the whole emitter.
        pick = np.clip(np.searchsorted(cum, uv[:, 0], side="right") - 1, 0, len(a) - 1)
        width = np.maximum(cum[pick + 1] - cum[pick], 1e-300)
        u1 = np.clip((uv[:, 0] - cum[pick]) / width, 0.0, 1.0)
        su = np.sqrt(u1)
        b1, b2 = su * (1.0 - uv[:, 1]), su * uv[:, 1]
        tri = t[s][pick]
        p = (
            tri[:, 0]
            + b1[:, None] * (tri[:, 1] - tri[:, 0])
            + b2[:, None] * (tri[:, 2] - tri[:, 0])
        )
        nrm = mesh.normal[sel][s][pick]
        mat: Material = scene.materials[int(mesh.material[sel][s][0])]
        for k in range(n):
            out.append(LightSample(p[k], nrm[k], mat.emit * (ai / n), ai / n))
    return out


_FACES = (
    (np.array([1.0, 0, 0]), np.array([0, 0, 1.0])),
    (np.array([-1.0, 0, 0]), np.array([0, 0, 1.0])),
    (np.array([0, 1.0, 0]), np.array([0, 0, 1.0])),
    (np.array([0, -1.0, 0]), np.array([0, 0, 1.0])),
    (np.array([0, 0, 1.0]), np.array([0, 1.0, 0])),
    (np.array([0, 0, -1.0]), np.array([0, 1.0, 0])),
)


class ShadowMap:
    """Depth maps around one light position: one wide frustum along an emitter's normal
    (directions beyond it carry under a quarter of the emitted light and are taken as lit),
    or a cube of six faces for a point source."""

    #: Half-angle tangent of the wide frustum (76 degrees off the normal).
    WIDE = 4.0

    def __init__(
        self,
        mesh: SceneMesh,
        one_sided: np.ndarray,
        origin: np.ndarray,
        normal: np.ndarray | None,
        res: int,
        near: float,
        skip: np.ndarray | None = None,
    ) -> None:
        self.origin = origin
        self.res = res
        self.views: list[tuple[Camera, np.ndarray, float]] = []
        world = mesh.world_soa() if skip is None else mesh.world_soa()[:, :, ~skip]
        cull = one_sided[mesh.material if skip is None else mesh.material[~skip]]
        if normal is not None:
            ax = np.asarray(normal, dtype=np.float64)
            up = np.eye(3)[int(np.argmin(np.abs(ax)))]
            views = [(ax, up, self.WIDE, (3 * res) // 2)]
        else:
            views = [(a, u, 1.0, res) for a, u in _FACES]
        # A unit step from a light at 1e16 rounds back onto it: far out, the point looked at
        # is as far off as the light is from zero (nearer in, the unit step keeps every bit).
        scale = float(np.max(np.abs(origin)))
        reach = scale if scale >= 2.0**26 else 1.0
        for axis, up, tan, r in views:
            ahead = origin + np.asarray(axis, dtype=np.float64) * reach
            cam = Camera.look_at(origin, ahead, up, (90.0, 90.0), r, r).with_near(near)
            _, depth = rasterize(camera_soa(cam, world), tan, tan, r, r, near, cull)
            self.views.append((cam, depth.reshape(r, r), tan))

    def lit(self, points: np.ndarray, normals: np.ndarray) -> np.ndarray:
        """Fraction in [0, 1] of a 2x2 texel footprint that sees the light."""
        out = np.ones(len(points))
        todo = np.ones(len(points), dtype=bool)
        for cam, depth, tan in self.views:
            r = depth.shape[0]
            q0 = cam.to_camera(points)
            z0 = q0[:, 2]
            inside = (
                todo & (z0 > 0) & (np.abs(q0[:, 0]) <= tan * z0) & (np.abs(q0[:, 1]) <= tan * z0)
            )
            sel = np.flatnonzero(inside)
            if len(sel) == 0:
                continue
            todo[sel] = False
            dist = np.linalg.norm(points[sel] - self.origin, axis=1)
            texel = 2.0 * tan * dist / r  # world size of a texel at that distance (at most)
            p = points[sel] + normals[sel] * (1.5 * texel)[:, None]
            q = cam.to_camera(p)
            z = np.maximum(q[:, 2], 1e-300)
            fx = (q[:, 0] / z / tan + 1.0) * (0.5 * r) - 0.5
            fy = (1.0 - q[:, 1] / z / tan) * (0.5 * r) - 0.5
            # Behind the light's plane z is clamped and fx, fy overflow: clip them first, as
            # the texel indices are below (an infinite float has no integer).
            ix = np.floor(np.clip(fx, -1.0, r)).astype(np.int64)
            iy = np.floor(np.clip(fy, -1.0, r)).astype(np.int64)
            bias = q[:, 2] * 1e-6 + 2.0 * texel
            acc = np.zeros(len(sel))
            for dy in (0, 1):
                for dx in (0, 1):
                    jx = np.clip(ix + dx, 0, r - 1)
                    jy = np.clip(iy + dy, 0, r - 1)
                    acc += q[:, 2] <= depth[jy, jx] + bias
            out[sel] = acc / 4.0
        return out


#: Smoother surfaces reflect the light samples only in their mirror direction, which a
#: handful of point samples would catch as isolated sparkles: no highlight below this.
MIN_ROUGHNESS = 0.02


@dataclass
class Lighting:
    samples: list[LightSample]
    shadows: list[Callable[[np.ndarray, np.ndarray], np.ndarray]]
    headlight: bool


def shade(scene: RenderScene, hits: Hits, lighting: Lighting, eye: np.ndarray) -> np.ndarray:
    """Outgoing radiance (N, 3) towards the eye at each hit."""
    n_hits = len(hits.pixel)
    out = np.zeros((n_hits, 3))
    if n_hits == 0:
        return out
    mats = scene.materials
    rd = np.array([m.rd for m in mats])[hits.material]
    td = np.array([m.td for m in mats])[hits.material]
    rs = np.array([m.rs for m in mats])[hits.material]
    ra = np.array([m.rs_a for m in mats])[hits.material]
    emit = np.array([m.emit for m in mats])[hits.material]
    v = -hits.direction
    n = hits.normal
    front = np.einsum("ij,ij->i", n, v) >= 0
    n = np.where(front[:, None], n, -n)  # the side the eye sees
    out += np.where(front[:, None], emit, 0.0)  # emitters emit from their front side
    if lighting.headlight:
        c = np.abs(np.einsum("ij,ij->i", n, v))
        out += rd * (0.25 + 0.75 * c)[:, None] / math.pi
        return out
    # Irradiance on the seen side and on the other (for diffuse transmission), and the
    # specular part, accumulated over lights; the reflectances multiply once at the end.
    e_front = np.zeros((n_hits, 3))
    e_back = np.zeros((n_hits, 3))
    spec = np.zeros((n_hits, 3))
    glossy = (rs > 0) & (ra >= MIN_ROUGHNESS)
    transmits = np.any(td > 0, axis=1)
    pos = hits.position
    for s, lit in zip(lighting.samples, lighting.shadows, strict=True):
        w = s.position - pos
        d2 = np.einsum("ij,ij->i", w, w)
        inv_d = 1.0 / np.sqrt(np.maximum(d2, 1e-300))
        cos_x = np.einsum("ij,ij->i", n, w) * inv_d
        if s.normal is not None:
            cos_s = np.maximum(0.0, -dot(w, s.normal) * inv_d)
            # Solid angle of a small disc, bounded as the point comes close to it.
            geom = cos_s / (d2 + s.area / math.pi)
        else:
            geom = 1.0 / np.maximum(d2, 1e-300)
        need = (geom > 0) & ((cos_x > 0) | ((cos_x < 0) & transmits))
        idx = np.flatnonzero(need)
        if len(idx) == 0:
            continue
        cx = cos_x[idx]
        side = np.sign(cx)
        vis = lit(hits.shadow_points[idx], n[idx] * side[:, None])
        e = geom[idx] * np.abs(cx) * vis  # irradiance per unit power
        contrib = e[:, None] * s.power[None, :]
        refl = cx > 0
        e_front[idx[refl]] += contrib[refl]
        if not np.all(refl):
            e_back[idx[~refl]] += contrib[~refl]
        sel = refl & glossy[idx]
        if np.any(sel):
            j = idx[sel]
            l = w[j] * inv_d[j, None]  # noqa: E741
            spec[j] += _ward(n[j], l, v[j], rs[j], ra[j])[:, None] * contrib[sel]
    out += rd * e_front / math.pi + td * e_back / math.pi + spec
    return out


def _ward(
    n: np.ndarray,
    l: np.ndarray,  # noqa: E741
    v: np.ndarray,
    rho: np.ndarray,
    alpha: np.ndarray,
) -> np.ndarray:
    """Isotropic Ward specular BRDF, per point (roughness at least 0.05: a point-sampled
    mirror highlight would fall between the light samples)."""
    a = np.maximum(alpha, 0.05)
    h = l + v
    hn = np.linalg.norm(h, axis=1)
    h = h / np.where(hn > 0, hn, 1.0)[:, None]
    ch = np.clip(np.einsum("ij,ij->i", h, n), 1e-6, 1.0)
    tan2 = (1.0 - ch * ch) / (ch * ch)
    cl = np.clip(np.einsum("ij,ij->i", l, n), 1e-6, 1.0)
    cv = np.clip(np.einsum("ij,ij->i", v, n), 1e-6, 1.0)
    # Bounded at grazing angles, where the Ward normalisation diverges.
    root = np.maximum(np.sqrt(cl * cv), 0.05)
    return np.asarray(rho * np.exp(-tan2 / (a * a)) / (4 * math.pi * a * a * root))
