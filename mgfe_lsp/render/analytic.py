"""The exact ray caster: closed-form intersections with the canonical shapes (the test
reference, and the ray-interval finder of participating media).

Rays are taken into each shape's canonical frame with the inverse placement and are not
renormalised there, so the ray parameter t means the same distance in world space.
sph, cone/cyl (with caps when closed), ring, box and torus (a quartic solved through its
companion matrix) are exact; faces and prisms are planar, so their triangles are exact too.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from mgfe_lsp.geometry.tessellate import Segments, build_local
from mgfe_lsp.render.camera import Camera
from mgfe_lsp.render.intersect import INF, canonical_hits, triangle_roots
from mgfe_lsp.render.linalg import affine, linear
from mgfe_lsp.render.scene import Item, RenderScene
from mgfe_lsp.render.shade import Hits, canonical_normals, culled_back


def _triangles(o: np.ndarray, d: np.ndarray, tris: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Nearest positive hit over a few triangles: (t, triangle index; inf and -1 for none)."""
    roots = np.stack(triangle_roots(o, d, tris), axis=1)
    roots = np.where(roots > 0, roots, np.inf)
    which = np.argmin(roots, axis=1)
    best = roots[np.arange(len(o)), which]
    return best, np.where(np.isfinite(best), which, -1)


class AnalyticCaster:
    """Exact first hits and shadow rays against every item of a scene."""

    def __init__(self, scene: RenderScene, eps: float | None = None) -> None:
        self.scene = scene
        lo, hi = scene.bounds()
        self.size = float(np.linalg.norm(hi - lo)) or 1.0
        self.eps = 1e-9 * self.size if eps is None else eps
        self.cull = np.append(culled_back(scene), False)  # one spare for "no material"
        self.entries: list[tuple[Item, np.ndarray, np.ndarray, np.ndarray | None]] = []
        index: list[int] = []
        for i, it in enumerate(scene.items):
            if it.medium is not None and it.shape.solid:
                continue  # a medium's boundary is not a visible surface
            if it.shape.kind in ("face", "prism"):
                mesh = build_local(it.shape, Segments())
                place = np.asarray(it.prim.transform, dtype=np.float64)
                # The written winding; its normal maps to the world by the inverse transpose
                # (mirrors included), as the tessellated scene's does.
                tris = mesh.vertices[mesh.faces]
            else:
                place = np.asarray(it.prim.transform, dtype=np.float64) @ it.shape.frame
                tris = None
            self.entries.append((it, place, np.linalg.inv(place), tris))
            index.append(i)
        self.item_of = np.array(index + [-1], dtype=np.int64)  # entry -> item (-1: none)
        self.mat_of = np.array([scene.items[i].material for i in index] + [0], dtype=np.int64)

    def nearest(
        self,
        o: np.ndarray,
        d: np.ndarray,
        tmax: np.ndarray | None = None,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(t, entry index, world normal) of the nearest hit beyond eps (inf/-1 where none)."""
        n = len(o)
        best = np.full(n, INF) if tmax is None else tmax.copy()
        who = np.full(n, -1)
        normal = np.zeros((n, 3))
        for k, (it, _place, inv, tris) in enumerate(self.entries):
            oc = affine(o, inv)
            dc = linear(d, inv[:3, :3])
            if tris is not None:
                t, tri = _triangles(oc, dc, tris)
                t = np.where(t > self.eps, t, INF)
                nrm_c = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
                nc = nrm_c[np.maximum(tri, 0)]
            else:
                cands = canonical_hits(it.shape.kind, it.shape.params, it.shape.closed, oc, dc)
                t = np.full(n, INF)
                for c in cands:
                    t = np.where((c > self.eps) & (c < t), c, t)
                q = oc + np.where(np.isfinite(t), t, 0.0)[:, None] * dc
                nc = self._normal(it, q)
            better = t < best
            if not np.any(better):
                continue
            nw = linear(nc[better], inv[:3, :3].T)
            nw /= np.maximum(np.linalg.norm(nw, axis=1, keepdims=True), 1e-300)
            if tris is None:
                nw *= it.shape.sign
            best = np.where(better, t, best)
            who = np.where(better, k, who)
            normal[better] = nw
        return best, who, normal

    def _normal(self, it: Item, q: np.ndarray) -> np.ndarray:
        kind = it.shape.kind
        if kind in ("sph", "cone", "torus"):
            nc = canonical_normals(kind, it.shape.params, q)
            if kind == "cone":
                h = it.shape.params["h"]
                tol = 1e-9 * max(h, 1e-300)
                nc[np.abs(q[:, 2]) <= tol] = (0.0, 0.0, -1.0)
                nc[np.abs(q[:, 2] - h) <= tol] = (0.0, 0.0, 1.0)
            return nc
        if kind == "ring":
            return np.tile([0.0, 0.0, 1.0], (len(q), 1))
        half = 0.5 * np.array([it.shape.params[k] for k in ("sx", "sy", "sz")])
        rel = q / half
        axis = np.argmax(np.abs(rel), axis=1)
        nc = np.zeros_like(q)
        nc[np.arange(len(q)), axis] = np.sign(rel[np.arange(len(q)), axis])
        return nc

    def primary(self, cam: Camera) -> Hits:
        d = cam.directions().reshape(-1, 3)
        o = np.broadcast_to(cam.eye, d.shape)
        t, who, normal = self.nearest(o, d)
        # One-sided surfaces seen from behind are invisible: continue past them.
        for _ in range(4):
            mats = self.mat_of[who]
            back = (who >= 0) & self.cull[mats] & (np.einsum("ij,ij->i", normal, d) > 0)
            if not np.any(back):
                break
            sel = np.flatnonzero(back)
            t2, w2, n2 = self.nearest(o[sel] + t[sel, None] * d[sel], d[sel])
            t[sel] = np.where(np.isfinite(t2), t[sel] + t2, INF)
            who[sel], normal[sel] = w2, n2
        pix = np.flatnonzero(who >= 0)
        items = self.item_of[who[pix]]
        mats = self.mat_of[who[pix]]
        pos = cam.eye + d[pix] * t[pix, None]
        return Hits(pix, pos, normal[pix], mats, items, t[pix], d[pix])

    def shadow_function(
        self, origin: np.ndarray, normal: np.ndarray | None
    ) -> Callable[[np.ndarray, np.ndarray], np.ndarray]:
        emit = [self.scene.materials[e[0].material].emitter for e in self.entries]

        def lit(points: np.ndarray, normals: np.ndarray) -> np.ndarray:
            p = points + normals * (1e-7 * self.size)
            w = origin - p
            dist = np.linalg.norm(w, axis=1)
            d = w / np.maximum(dist, 1e-300)[:, None]
            keep = [e for e, em in zip(self.entries, emit, strict=True) if not em]
            saved = self.entries
            self.entries = keep
            try:
                _, who, _ = self.nearest(p, d, dist * (1 - 1e-7))
            finally:
                self.entries = saved
            return np.asarray(who < 0, dtype=np.float64)

        return lit
