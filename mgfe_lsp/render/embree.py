"""Visibility through Intel Embree (the optional `embree` extra, package `embreex`).

The same tessellated scene as the z-buffer, traced with ray queries: primary rays give the
same first hits, and shadows are exact occlusion rays instead of shadow maps. Embree works in
float32, so triangles are moved to coordinates about the scene's centre first.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from mgfe_lsp.render.camera import Camera
from mgfe_lsp.render.linalg import dot
from mgfe_lsp.render.scene import RenderScene, SceneMesh
from mgfe_lsp.render.shade import Hits, culled_back, hits_from


def available() -> bool:
    """embreex importable (and not switched off with MGFE_RENDER_NO_EMBREE=1)."""
    import os

    if os.environ.get("MGFE_RENDER_NO_EMBREE") == "1":
        return False
    try:
        import embreex.rtcore_scene  # type: ignore[import-untyped, import-not-found, unused-ignore]  # noqa: F401
    except ImportError:
        return False
    return True


class EmbreeCaster:
    def __init__(self, scene: RenderScene, mesh: SceneMesh) -> None:
        from embreex import rtcore_scene as rtcs  # type: ignore[import-untyped, import-not-found, unused-ignore]
        from embreex.mesh_construction import TriangleMesh  # type: ignore[import-untyped, import-not-found, unused-ignore]

        self.scene = scene
        self.mesh = mesh
        t = mesh.tris
        self.centre = (
            0.5 * (t.reshape(-1, 3).min(axis=0) + t.reshape(-1, 3).max(axis=0))
            if len(t)
            else np.zeros(3)
        )
        self.size = float(np.ptp(t.reshape(-1, 3), axis=0).max()) if len(t) else 1.0
        emit = np.array([m.emitter for m in scene.materials], dtype=bool)
        self.cull = culled_back(scene)

        def build(sel: np.ndarray) -> tuple[Any, np.ndarray]:
            idx = np.flatnonzero(sel)
            sc = rtcs.EmbreeScene()
            if len(idx):
                TriangleMesh(sc, (t[idx] - self.centre).astype(np.float32))
            return sc, idx

        self.primary_scene, self.primary_idx = build(mesh.visible)
        self._shadow: tuple[Any, np.ndarray] | None = None
        self._all: tuple[Any, np.ndarray] | None = None
        self._shadow_sel = ~emit[mesh.material]
        self._build = build

    def nearest_any(
        self, o: np.ndarray, d: np.ndarray, eps: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """First hit beyond eps among all triangles, in view or not (secondary rays):
        (triangle index or -1, distance)."""
        if self._all is None:
            self._all = self._build(np.ones(len(self.mesh.tris), dtype=bool))
        sc, idx = self._all
        if len(idx) == 0 or len(o) == 0:
            return np.full(len(o), -1, dtype=np.int64), np.full(len(o), np.inf)
        start = o + d * eps
        r = sc.run((start - self.centre).astype(np.float32), d.astype(np.float32), output=1)
        prim = np.asarray(r["primID"], dtype=np.int64)
        tri = np.where(prim >= 0, idx[np.maximum(prim, 0)], -1)
        t = np.where(tri >= 0, np.asarray(r["tfar"], dtype=np.float64) + eps, np.inf)
        return tri, t

    @property
    def shadow_scene(self) -> Any:
        if self._shadow is None:  # built on the first shadow query only
            self._shadow = self._build(self._shadow_sel)
        return self._shadow[0]

    @property
    def shadow_idx(self) -> np.ndarray:
        if self._shadow is None:
            self._shadow = self._build(self._shadow_sel)
        return self._shadow[1]

    def _trace(self, o: np.ndarray, d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        if len(self.primary_idx) == 0:
            return np.full(len(o), -1), np.full(len(o), np.inf)
        r = self.primary_scene.run(
            (o - self.centre).astype(np.float32),
            d.astype(np.float32),
            output=1,
        )
        prim = np.asarray(r["primID"], dtype=np.int64)
        tri = np.where(prim >= 0, self.primary_idx[np.maximum(prim, 0)], -1)
        t = np.asarray(r["tfar"], dtype=np.float64)
        # Embree's float32 distance, refined in float64 on the hit triangle's plane.
        hit = np.flatnonzero(tri >= 0)
        if len(hit):
            n = self.mesh.normal[tri[hit]]
            v0 = self.mesh.tris[tri[hit], 0]
            den = np.einsum("ij,ij->i", n, d[hit])
            exact = np.einsum("ij,ij->i", n, v0 - o[hit]) / np.where(den != 0, den, 1.0)
            good = (den != 0) & np.isfinite(exact) & (np.abs(exact - t[hit]) <= 1e-3 * t[hit])
            t[hit] = np.where(good, exact, t[hit])
        return tri, t

    def primary(self, cam: Camera) -> Hits:
        d = cam.directions().reshape(-1, 3)
        # Start at the near plane, as the z-buffer clips (an eye on a surface sees past it).
        near = cam.near / np.maximum(dot(d, cam.forward), 1e-12)
        o = cam.eye + d * near[:, None]
        tri, t = self._trace(o, d)
        if len(self.primary_idx) == 0:
            none = np.zeros(0, dtype=np.int64)
            return hits_from(self.scene, self.mesh, cam.eye, none, none, d[:0], t[:0])
        total = np.where(tri >= 0, t + near, np.inf)
        # One-sided faces seen from behind are invisible: continue past them.
        for _ in range(4):
            hit = tri >= 0
            mats = self.mesh.material[np.maximum(tri, 0)]
            back = (
                hit
                & self.cull[mats]
                & (np.einsum("ij,ij->i", self.mesh.normal[np.maximum(tri, 0)], d) > 0)
            )
            if not np.any(back):
                break
            sel = np.flatnonzero(back)
            start = cam.eye + d[sel] * (total[sel] * (1 + 1e-6))[:, None]
            t2i, t2 = self._trace(start, d[sel])
            tri[sel] = t2i
            total[sel] = np.where(t2i >= 0, total[sel] * (1 + 1e-6) + t2, np.inf)
        pix = np.flatnonzero(tri >= 0)
        return hits_from(self.scene, self.mesh, cam.eye, pix, tri[pix], d[pix], total[pix])

    def shadow_function(
        self, origin: np.ndarray, normal: np.ndarray | None
    ) -> Callable[[np.ndarray, np.ndarray], np.ndarray]:
        def lit(points: np.ndarray, normals: np.ndarray) -> np.ndarray:
            if len(self.shadow_idx) == 0 or len(points) == 0:
                return np.ones(len(points))
            p = points + normals * (1e-5 * self.size)
            w = origin - p
            dist = np.linalg.norm(w, axis=1)
            d = w / np.maximum(dist, 1e-300)[:, None]
            res = self.shadow_scene.run(
                (p - self.centre).astype(np.float32),
                d.astype(np.float32),
                dists=(dist * (1 - 1e-5)).astype(np.float32),
                query="OCCLUDED",
            )
            return np.asarray(np.asarray(res) < 0, dtype=np.float64)

        return lit
