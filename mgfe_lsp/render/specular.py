"""One bounce of specular light: what mirrors, metals and glass show, as `rpict -ab 0` traces.

A surface that `Material.mirror` marks sends one ray in its mirror direction; the surface
that ray meets is shaded with direct light (no further bounce) and added, times the
specular reflectance: `rs` with its colour, or the Fresnel reflectance for glass. Clear
glass (`Material.dielectric`) also transmits: one-sided glass is a solid whose `ts` is that
of a 5 mm pane (the MGF specification), so it darkens along its chord as e^(ln(ts + rs)/5 mm);
that transmission is added as the see-through layer, without bending (a preview does not
need the lens). Rough specular surfaces use the mirror direction too (one ray, no blur).

Secondary rays go through Embree when it is in use, else a numpy Moller-Trumbore test of
every triangle, within a budget of ray-triangle pairs (beyond it the bounce is left out and
the frame's stats say so).
"""

from __future__ import annotations

import numpy as np

from mgfe_lsp.render.intersect import canonical_hits
from mgfe_lsp.render.linalg import affine, linear
from mgfe_lsp.render.scene import RenderScene, SceneMesh
from mgfe_lsp.render.shade import Hits, Lighting, hits_from, shade

#: Most ray-triangle pairs the numpy tester takes on for one bounce (about a second).
MAX_PAIRS = 60_000_000

#: Thickness (m) for which a one-sided transmitting material's `ts` is given (MGF spec).
PANE = 0.005

#: Kinds a ray leaving the surface cannot meet again (convex or flat).
_NO_SELF_HIT = ("sph", "cone", "face", "ring", "box")


def fresnel(cos_i: np.ndarray, n: np.ndarray | float) -> np.ndarray:
    """Unpolarised Fresnel reflectance of light arriving from outside (index 1) on a medium
    of index n, at incidence cosines cos_i in [0, 1]."""
    c = np.clip(cos_i, 0.0, 1.0)
    sin_t2 = (1.0 - c * c) / (n * n)
    cos_t = np.sqrt(np.maximum(0.0, 1.0 - sin_t2))
    rs = ((c - n * cos_t) / np.maximum(c + n * cos_t, 1e-300)) ** 2
    rp = ((n * c - cos_t) / np.maximum(n * c + cos_t, 1e-300)) ** 2
    return np.asarray(0.5 * (rs + rp))


def _moller_trumbore(
    o: np.ndarray,
    d: np.ndarray,
    w: np.ndarray,
    eps: float,
    own: tuple[np.ndarray, np.ndarray] | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Nearest of the triangles `w` (3 coordinates, 3 corners, T) beyond eps for each ray:
    (index into w or -1, distance or inf). `own`: (item per triangle, item per ray) that a
    ray does not meet. Rays are taken in blocks of ~2M pairs."""
    n_rays, n_tris = len(o), w.shape[2]
    best_t = np.full(n_rays, np.inf)
    best = np.full(n_rays, -1, dtype=np.int64)
    v0 = w[:, 0, :]
    e1 = w[:, 1, :] - v0
    e2 = w[:, 2, :] - v0
    step = max(1, 2_000_000 // max(n_tris, 1))
    for a in range(0, n_rays, step):
        oo, dd = o[a : a + step], d[a : a + step]
        dx, dy, dz = dd[:, 0:1], dd[:, 1:2], dd[:, 2:3]
        px = dy * e2[2] - dz * e2[1]
        py = dz * e2[0] - dx * e2[2]
        pz = dx * e2[1] - dy * e2[0]
        det = e1[0] * px + e1[1] * py + e1[2] * pz
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = 1.0 / det
            tx, ty, tz = oo[:, 0:1] - v0[0], oo[:, 1:2] - v0[1], oo[:, 2:3] - v0[2]
            u = (tx * px + ty * py + tz * pz) * inv
            qx = ty * e1[2] - tz * e1[1]
            qy = tz * e1[0] - tx * e1[2]
            qz = tx * e1[1] - ty * e1[0]
            v = (dx * qx + dy * qy + dz * qz) * inv
            t = (e2[0] * qx + e2[1] * qy + e2[2] * qz) * inv
        ok = (u >= 0) & (v >= 0) & (u + v <= 1) & (t > eps) & np.isfinite(t)
        if own is not None:
            ok &= own[0][None, :] != own[1][a : a + step, None]
        t = np.where(ok, t, np.inf)
        j = np.argmin(t, axis=1)
        tj = t[np.arange(len(j)), j]
        best_t[a : a + step] = tj
        best[a : a + step] = np.where(np.isfinite(tj), j, -1)
    return best, best_t


#: Up to this many items, rays are first tested against each item's bounding sphere.
MAX_GROUPS = 512


def _groups(mesh: SceneMesh) -> list[tuple[int, np.ndarray, np.ndarray, float]]:
    """Per item: (item, its triangle indices, bounding-sphere centre and radius)."""
    order = np.argsort(mesh.item, kind="stable")
    items, starts = np.unique(mesh.item[order], return_index=True)
    bounds = list(starts[1:]) + [len(order)]
    out = []
    for i, a, b in zip(items, starts, bounds, strict=True):
        idx = order[a:b]
        pts = mesh.tris[idx].reshape(-1, 3)
        c = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
        out.append((int(i), idx, c, float(np.max(np.linalg.norm(pts - c, axis=1)))))
    return out


def nearest_triangles(
    mesh: SceneMesh, o: np.ndarray, d: np.ndarray, skip_item: np.ndarray, eps: float
) -> tuple[np.ndarray, np.ndarray] | None:
    """First triangle hit beyond eps by each ray (triangle index or -1, distance), with
    numpy (Moller-Trumbore; each item's bounding sphere first when there are few items);
    None when the pairs to test exceed MAX_PAIRS. Rays skip the items in `skip_item`."""
    n_rays, n_tris = len(o), len(mesh.tris)
    best_t = np.full(n_rays, np.inf)
    best = np.full(n_rays, -1, dtype=np.int64)
    if n_rays == 0 or n_tris == 0:
        return best, best_t
    groups = _groups(mesh) if len(np.unique(mesh.item)) <= MAX_GROUPS else None
    if groups is None:
        if n_rays * n_tris > MAX_PAIRS:
            return None
        groups = [(-2, np.arange(n_tris), np.zeros(3), np.inf)]
    tasks = []
    pairs = 0
    for item, idx, c, r in groups:
        sel = skip_item != item
        if np.isfinite(r):
            oc = o - c
            b = np.einsum("ij,ij->i", oc, d)
            disc = b * b - (np.einsum("ij,ij->i", oc, oc) - r * r)
            sel &= (disc >= 0) & (-b + np.sqrt(np.maximum(disc, 0.0)) > eps)
        rays = np.flatnonzero(sel)
        if len(rays):
            tasks.append((item, idx, rays))
            pairs += len(rays) * len(idx)
    if pairs > MAX_PAIRS:
        return None
    soa = mesh.world_soa()
    for item, idx, rays in tasks:
        # All triangles at once (item -2): the per-ray skips go inside the test.
        own = (mesh.item, skip_item[rays]) if item == -2 else None
        j, t = _moller_trumbore(o[rays], d[rays], soa[:, :, idx], eps, own)
        closer = t < best_t[rays]
        best_t[rays[closer]] = t[closer]
        best[rays[closer]] = idx[j[closer]]
    return best, best_t


def _trace(
    mesh: SceneMesh, caster: object, o: np.ndarray, d: np.ndarray, skip: np.ndarray, eps: float
) -> tuple[np.ndarray, np.ndarray] | None:
    from mgfe_lsp.render.embree import EmbreeCaster

    if isinstance(caster, EmbreeCaster):
        tri, t = caster.nearest_any(o, d, eps)
        own = (tri >= 0) & (mesh.item[np.maximum(tri, 0)] == skip)
        if np.any(own):  # met its own convex surface at a grazing start: look past it
            sel = np.flatnonzero(own)
            t2i, t2 = caster.nearest_any(o[sel] + d[sel] * t[sel, None], d[sel], eps)
            tri[sel] = t2i
            t[sel] = np.where(t2i >= 0, t[sel] + t2, np.inf)
        return tri, t
    return nearest_triangles(mesh, o, d, skip, eps)


def _chord(scene: RenderScene, mesh: SceneMesh, hits: Hits) -> np.ndarray:
    """Length of each ray's path through the solid it hit (its far root on the true
    surface; 0 where that is unknown)."""
    out = np.zeros(len(hits.pixel))
    origin = hits.position - hits.direction * hits.distance[:, None]
    for i in np.unique(hits.item):
        place = mesh.placements.get(int(i))
        if place is None:
            continue
        sel = np.flatnonzero(hits.item == i)
        shape = scene.items[int(i)].shape
        inv = np.linalg.inv(place)
        oc = affine(origin[sel], inv)
        dc = linear(hits.direction[sel], inv[:3, :3])
        roots = np.stack(canonical_hits(shape.kind, shape.params, shape.closed, oc, dc), axis=1)
        far = np.where(np.isfinite(roots), roots, -np.inf).max(axis=1)
        out[sel] = np.where(np.isfinite(far), np.maximum(far - hits.distance[sel], 0.0), 0.0)
    return out


def see_through(
    scene: RenderScene,
    mesh: SceneMesh,
    hits: Hits,
    lighting: Lighting,
    caster: object,
) -> np.ndarray | None:
    """Radiance (N, 3) of what lies behind each of `hits` (transmitting surfaces) along the
    same ray, past the surface's own item when that is convex (both walls of a glass ball);
    None when the secondary rays exceed the budget (the caller then uses the z-buffer)."""
    lo, hi = scene.bounds()
    size = float(np.linalg.norm(hi - lo)) or 1.0
    kinds = np.array([it.shape.kind in _NO_SELF_HIT for it in scene.items], dtype=bool)
    skip = np.where(kinds[hits.item], hits.item, -1)
    o = hits.position + hits.direction * (1e-6 * size)
    found = _trace(mesh, caster, o, hits.direction, skip, 1e-7 * size)
    if found is None:
        return None
    tri, t = found
    out = np.zeros((len(o), 3))
    ok = np.flatnonzero(tri >= 0)
    if len(ok):
        behind = hits_from(scene, mesh, o[ok], ok, tri[ok], hits.direction[ok], t[ok].copy())
        out[ok] = shade(scene, behind, lighting, o[ok])
    return out


def specular_bounce(
    scene: RenderScene,
    mesh: SceneMesh,
    hits: Hits,
    lighting: Lighting,
    caster: object,
    stats: dict[str, float],
) -> tuple[np.ndarray, np.ndarray]:
    """(reflected radiance (N, 3) to add at each hit, see-through weight (N, 3) for the
    transmitting ones), for the hits of `hits`."""
    mats = scene.materials
    n_hits = len(hits.pixel)
    added = np.zeros((n_hits, 3))
    weight = np.zeros((n_hits, 3))
    mirror = np.array([m.mirror for m in mats], dtype=bool)[hits.material]
    glass = np.array([m.dielectric for m in mats], dtype=bool)[hits.material]
    thin = np.array([m.transmits and not m.dielectric for m in mats], dtype=bool)
    weight[thin[hits.material]] = np.array([m.ts for m in mats])[hits.material][thin[hits.material]]
    sel = np.flatnonzero(mirror)
    if len(sel) == 0 and not np.any(glass):
        return added, weight
    d = hits.direction[sel]
    n = hits.normal[sel]
    front = np.einsum("ij,ij->i", n, -d) >= 0
    n = np.where(front[:, None], n, -n)
    cos_i = np.einsum("ij,ij->i", n, -d)
    nr = np.array([m.nr for m in mats])[hits.material[sel]]
    refl = np.array([m.rs_rgb for m in mats])[hits.material[sel]]
    is_glass = glass[sel]
    if np.any(is_glass):
        refl[is_glass] = fresnel(cos_i[is_glass], nr[is_glass])[:, None]
    lo, hi = scene.bounds()
    size = float(np.linalg.norm(hi - lo)) or 1.0
    eps = 1e-7 * size
    r = d + 2.0 * cos_i[:, None] * n
    o = hits.position[sel] + n * (1e-6 * size)
    kinds = np.array([it.shape.kind in _NO_SELF_HIT for it in scene.items], dtype=bool)
    items = hits.item[sel]
    skip = np.where(kinds[items], items, -1)
    found = _trace(mesh, caster, o, r, skip, eps)
    if found is None:
        stats["specular_skipped"] = float(len(sel))
    else:
        tri, t = found
        ok = np.flatnonzero(tri >= 0)
        stats["specular_rays"] = float(len(sel))
        if len(ok):
            second = hits_from(scene, mesh, o[ok], ok, tri[ok], r[ok], t[ok].copy())
            added[sel[ok]] = refl[ok] * shade(scene, second, lighting, o[ok])
    if np.any(glass):
        g = np.flatnonzero(glass)
        mat_g = hits.material[g]
        cos_g = np.abs(np.einsum("ij,ij->i", hits.normal[g], hits.direction[g]))
        t_in = 1.0 - fresnel(cos_g, np.array([m.nr for m in mats])[mat_g])
        # A pane (two-sided glass) transmits its measured ts, surface losses included.
        w = np.array([m.ts_rgb for m in mats])[mat_g]
        solid = np.array([m.sides == 1 for m in mats], dtype=bool)[mat_g]
        if np.any(solid):
            # Internal transmittance per metre from the 5 mm pane's (ts + rs, as mgf2rad).
            pane_m = np.array([np.clip(m.ts_rgb + m.rs, 1e-300, 1.0) for m in mats])
            pane = pane_m[mat_g]
            chord = _chord(scene, mesh, hits.subset(g))
            w[solid] = (t_in[solid, None] ** 2) * pane[solid] ** (chord[solid, None] / PANE)
        weight[g] = w
    return added, weight
