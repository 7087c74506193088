"""One frame: choose the camera, tessellate for it, find visible surfaces, light, shade,
add media, and map to display sRGB."""

from __future__ import annotations

import math
import time as _time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from mgfe_lsp.render import rgb
from mgfe_lsp.render.camera import Camera, CameraError, box_corners, fit
from mgfe_lsp.render.scene import RenderScene, SceneMesh, build_mesh
from mgfe_lsp.render.shade import (
    Hits,
    Lighting,
    ShadowMap,
    culled_back,
    emitter_samples,
    raster_hits,
    shade,
)

#: Largest image side and pixel count accepted (a request beyond is a clear error).
MAX_SIDE = 4096
MAX_PIXELS = 4096 * 4096
MAX_QUALITY = 4


class RenderError(ValueError):
    """A request the renderer refuses (bad size, unknown camera, time limit...)."""


@dataclass
class Options:
    width: int = 256
    height: int = 256
    tolerance_px: float = 0.5
    quality: int = 1  # supersampling per side, light samples and shadow resolution
    camera: str | None = None
    time: float | None = None
    method: str = "auto"  # auto (embree when installed, else raster) | raster | embree | analytic
    cancel: Callable[[], bool] | None = None
    deadline: float | None = None  # perf_counter() value after which the render stops
    time_limit: float | None = None  # the limit the deadline came from (for the message)
    media: bool = True
    #: Supersample (quality > 1) only at edges and sharp bends; False shades every subpixel.
    adaptive: bool = True

    def check(self) -> None:
        for what, v in (("width", self.width), ("height", self.height)):
            if not isinstance(v, int) or v < 1 or v > MAX_SIDE:
                raise RenderError(f"image {what} {v!r} must be an integer within 1..{MAX_SIDE}")
        if self.width * self.height > MAX_PIXELS:
            raise RenderError(f"{self.width}x{self.height} exceeds {MAX_PIXELS} pixels")
        if not (isinstance(self.quality, int) and 1 <= self.quality <= MAX_QUALITY):
            raise RenderError(
                f"quality {self.quality!r} must be an integer within 1..{MAX_QUALITY}"
            )
        t = self.tolerance_px
        if not (isinstance(t, (int, float)) and math.isfinite(t) and 0.01 <= t <= 100):
            raise RenderError(f"tolerance {t!r} px must be within 0.01..100")
        if self.time is not None and not math.isfinite(self.time):
            raise RenderError(f"time {self.time!r} must be a finite number")
        if self.method not in ("auto", "raster", "embree", "analytic"):
            raise RenderError(f"unknown method {self.method!r}")
        if self.method == "embree":
            from mgfe_lsp.render.embree import available

            if not available():
                raise RenderError("method embree needs embreex (pip install 'mgfe[embree]')")


@dataclass
class Frame:
    linear: np.ndarray  # (H, W, 3) radiance
    surface: np.ndarray  # (H, W) bool: a non-emitting surface (what exposure looks at)
    camera: Camera
    exposure: float
    stats: dict[str, float] = field(default_factory=dict)

    def display(self, exposure: float | None = None) -> np.ndarray:
        return rgb.to_display(self.linear, self.exposure if exposure is None else exposure)


def choose_camera(
    scene: RenderScene,
    name: str | None,
    width: int,
    height: int,
    items_bounds: tuple[np.ndarray, np.ndarray] | None = None,
) -> Camera:
    """The named camera, else the first complete one, else a fit to the scene's bounds."""
    cams = scene.cameras
    if name is not None and name not in cams:
        known = ", ".join(scene.camera_names) or "none"
        raise RenderError(f"no camera `{name}` in the scene (cameras: {known})")
    order = [name] if name is not None else list(cams)
    for n in order:
        c = cams[n]
        if c.get("eye") is None or c.get("center") is None:
            if name is not None:
                raise RenderError(f"camera `{name}` needs both `eye` and `center`")
            continue
        try:
            eye, center, up, view = c["eye"], c["center"], c.get("up"), c.get("view")
            assert eye is not None and center is not None
            cam = Camera.look_at(
                np.asarray(eye, dtype=np.float64),
                np.asarray(center, dtype=np.float64),
                None if up is None else np.asarray(up, dtype=np.float64),
                None if view is None or len(view) != 2 else (float(view[0]), float(view[1])),
                width,
                height,
                n or None,
            )
        except CameraError as e:
            if name is not None:
                raise RenderError(f"camera `{name}`: {e}") from None
            continue
        return cam
    lo, hi = items_bounds if items_bounds is not None else scene.bounds()
    # The fit searches a few directions and distances: kept per scene, size and bounds.
    key = ("__fit__", width, height, np.asarray(lo).tobytes(), np.asarray(hi).tobytes())
    cached = scene.grids.get(key)
    if cached is None:
        try:
            cached = fit(lo, hi, width, height, below=_lights_below(scene, 0.5 * (lo[2] + hi[2])))
        except CameraError as e:
            raise RenderError(f"no view of the scene: {e}") from None
        fits = [k for k in scene.grids if isinstance(k, tuple) and k[:1] == ("__fit__",)]
        for k in fits[: max(0, len(fits) - 15)]:  # a few views (animation frames) at most
            del scene.grids[k]
        scene.grids[key] = cached
    assert isinstance(cached, Camera)
    return cached


def _lights_below(scene: RenderScene, z: float) -> bool:
    """Whether the scene's light comes from below its middle (then a fitted camera looks
    from below too, to see the lit side)."""
    zs = [pl.position[2] for pl in scene.point_lights]
    emitting = {k for k, m in enumerate(scene.materials) if m.emitter}
    for it in scene.items:
        if it.material in emitting:
            zs.append(
                float(np.asarray(it.prim.transform)[2, 3])
                if not it.prim.vertices
                else float(
                    np.mean(
                        [
                            (np.asarray(it.prim.transform) @ [*v.point, 1.0])[2]
                            for v in it.prim.vertices
                        ]
                    )
                )
            )
    return bool(zs) and float(np.mean(zs)) < z


def _near_for(cam: Camera, lo: np.ndarray, hi: np.ndarray) -> float:
    far = float(np.max(np.linalg.norm(box_corners(lo, hi) - cam.eye, axis=1)))
    return max(far * 1e-7, 1e-300)


def _check_time(opts: Options) -> bool:
    """Raise when the render is cancelled or past its deadline (polled between stages and
    between raster batches, so a long stage stops too); False otherwise."""
    if opts.cancel is not None and opts.cancel():
        raise InterruptedError("render cancelled")
    if opts.deadline is not None and _time.perf_counter() > opts.deadline:
        limit = f" of {opts.time_limit:g} s" if opts.time_limit is not None else ""
        raise RenderError(
            f"the render exceeded its time limit{limit}: try a smaller size, a larger "
            "tolerance or a lower quality"
        )
    return False


def render_frame(
    scene: RenderScene, opts: Options, transforms: dict[int, np.ndarray] | None = None
) -> Frame:
    """Render one frame of `scene` (item transforms replaced by `transforms`)."""
    opts.check()
    t0 = _time.perf_counter()
    s = opts.quality
    w, h = opts.width * s, opts.height * s
    if transforms:
        from mgfe_lsp.render.scene import item_sphere

        spheres = [
            item_sphere(it, transforms.get(i, np.asarray(it.prim.transform, float)))
            for i, it in enumerate(scene.items)
        ]
        lo = np.min([c - r for c, r in spheres], axis=0) if spheres else np.full(3, -1.0)
        hi = np.max([c + r for c, r in spheres], axis=0) if spheres else np.full(3, 1.0)
    else:
        lo, hi = scene.bounds()
    cam = choose_camera(scene, opts.camera, w, h, (lo, hi))
    cam = cam.with_near(_near_for(cam, lo, hi))
    emitters = any(m.emitter for m in scene.materials)
    lights_exist = emitters or bool(scene.point_lights)
    mesh = build_mesh(
        scene, cam, opts.tolerance_px * s, transforms=transforms, need_hidden=lights_exist
    )
    _check_time(opts)
    t1 = _time.perf_counter()
    hits, caster = primary(scene, mesh, cam, opts)
    _check_time(opts)
    rays: np.ndarray | None = None  # the subpixels shaded (all when s == 1)
    edge: np.ndarray | None = None
    all_hits = hits
    if s > 1:
        chosen, edge = _subpixels(scene, hits, cam, opts.height, opts.width, s)
        if not opts.adaptive:
            edge[:] = True
            chosen[:] = True
        hits = hits.subset(chosen[hits.pixel])
        rays = np.flatnonzero(chosen)
    t2 = _time.perf_counter()
    lighting = make_lighting(scene, mesh, cam, opts, caster)
    has_media = opts.media and scene.has_media
    if has_media:
        from mgfe_lsp.render.media import wrap_lighting

        lighting = wrap_lighting(scene, lighting)  # type: ignore[assignment]
    t3 = _time.perf_counter()
    bounce: dict[str, float] = {}
    stats_refined = 0.0
    img, surface = _radiance(scene, mesh, cam, opts, hits, lighting, caster, bounce, rays)
    if s > 1 and edge is not None:
        # Then pixels where the shaded centres bend sharply (shadow edges, reflections,
        # media in front of the background, at about rpict's default contrast -pt .05):
        # they are shaded at every subpixel too.
        centre = rgb.luminance(img).reshape(opts.height, s, opts.width, s)[:, s // 2, :, s // 2]
        more = _contrasty(centre) & ~edge
        stats_refined = float(np.count_nonzero(more))
        if np.any(more):
            extra = np.zeros((opts.height, s, opts.width, s), dtype=bool)
            extra |= more[:, None, :, None]
            extra[:, s // 2, :, s // 2] = False  # shaded already
            flat_extra = extra.reshape(-1)
            img2, surface2 = _radiance(
                scene,
                mesh,
                cam,
                opts,
                all_hits.subset(flat_extra[all_hits.pixel]),
                lighting,
                caster,
                bounce,
                np.flatnonzero(flat_extra),
            )
            img += img2
            surface |= surface2
            edge |= more
            rays = np.concatenate([rays, np.flatnonzero(flat_extra)])
    _check_time(opts)
    image: np.ndarray = img.reshape(h, w, 3)
    seen: np.ndarray = surface.reshape(h, w)
    if s > 1 and edge is not None:
        # Edge pixels average their s x s subpixels; the others take their one shaded sample.
        sub = image.reshape(opts.height, s, opts.width, s, 3)
        image = np.where(edge[..., None], sub.mean(axis=(1, 3)), sub[:, s // 2, :, s // 2])
        sub_seen = seen.reshape(opts.height, s, opts.width, s)
        seen = np.where(edge, sub_seen.any(axis=(1, 3)), sub_seen[:, s // 2, :, s // 2])
        cam = cam.resized(opts.width, opts.height)
    exposure = rgb.auto_exposure(image, seen if seen.any() else None)
    t4 = _time.perf_counter()
    stats = {
        "triangles": float(len(mesh.tris)),
        "mesh": t1 - t0,
        "visibility": t2 - t1,
        "lights": t3 - t2,
        "shade": t4 - t3,
        "total": t4 - t0,
        "light_samples": float(len(lighting.samples)),
        **bounce,
    }
    if rays is not None:
        stats["shaded_subpixels"] = float(len(rays)) / (w * h)
        stats["refined_pixels"] = stats_refined
    return Frame(image, seen, cam, exposure, stats)


def _radiance(
    scene: RenderScene,
    mesh: SceneMesh,
    cam: Camera,
    opts: Options,
    hits: Hits,
    lighting: Lighting,
    caster: object,
    bounce: dict[str, float],
    rays: np.ndarray | None,
) -> tuple[np.ndarray, np.ndarray]:
    """Radiance (H*W, 3) along the view rays `rays` (all when None) whose first hits are
    `hits`, and which of them show a surface that does not emit (what exposure reads);
    zero elsewhere."""
    w, h = cam.width, cam.height
    img = np.zeros((w * h, 3))
    img[hits.pixel] = shade(scene, hits, lighting, cam.eye)
    special = np.array([m.mirror or m.transmits for m in scene.materials], dtype=bool)
    if np.any(special[hits.material]):
        from mgfe_lsp.render.specular import specular_bounce

        added, see_w = specular_bounce(scene, mesh, hits, lighting, caster, bounce)
        img[hits.pixel] += added
        shows = np.any(see_w > 1e-3, axis=1)
        back_rays = None
        if np.any(shows):
            # One layer of see-through: what lies behind the transmitting surfaces, by
            # secondary rays (or the z-buffer without the transmitting triangles when those
            # would exceed their budget).
            from mgfe_lsp.render.specular import see_through

            sub = np.flatnonzero(shows)
            back_rays = see_through(scene, mesh, hits.subset(sub), lighting, caster)
            if back_rays is not None:
                img[hits.pixel[sub]] += see_w[sub] * back_rays
        if back_rays is None and np.any(shows) and resolved_method(opts.method) != "analytic":
            transmit = np.array([m.transmits for m in scene.materials], dtype=bool)
            behind = raster_hits(
                scene, mesh, cam, exclude=transmit[mesh.material], cancel=lambda: _check_time(opts)
            )
            see = np.zeros(w * h, dtype=bool)
            see[hits.pixel[shows]] = True
            behind = behind.subset(see[behind.pixel])  # shade only what shows through
            back = np.zeros((w * h, 3))
            back[behind.pixel] = shade(scene, behind, lighting, cam.eye)
            img[hits.pixel] += see_w * back[hits.pixel]
        _check_time(opts)
    surface = np.zeros(w * h, dtype=bool)
    emit = np.array([m.emitter for m in scene.materials], dtype=bool)
    surface[hits.pixel] = ~emit[hits.material]
    if opts.media and scene.has_media:
        from mgfe_lsp.render.media import apply_media

        dist = np.full(w * h, np.inf)
        dist[hits.pixel] = hits.distance
        img = apply_media(
            scene, cam, img, dist, lighting, 16 * opts.quality, rays, lambda: _check_time(opts)
        )
        lit = rgb.luminance(img) > 0
        if rays is not None:
            keep = np.zeros(w * h, dtype=bool)
            keep[rays] = True
            lit &= keep
        surface |= lit
    return img, surface


def _contrasty(lum: np.ndarray, threshold: float = 0.05) -> np.ndarray:
    """Pixels where the image bends sharply: the second difference across a pixel, along a
    row or a column, exceeds `threshold` of the three values' sum. A step (a shadow edge, a
    reflection's outline) trips it; a smooth gradient, which one centre sample already
    averages right, does not."""
    out = np.zeros(lum.shape, dtype=bool)
    a, b, c = lum[:, :-2], lum[:, 1:-1], lum[:, 2:]
    out[:, 1:-1] |= np.abs(a + c - 2 * b) > threshold * (a + b + c + 1e-300)
    a, b, c = lum[:-2, :], lum[1:-1, :], lum[2:, :]
    out[1:-1, :] |= np.abs(a + c - 2 * b) > threshold * (a + b + c + 1e-300)
    return out


def _subpixels(
    scene: RenderScene, hits: Hits, cam: Camera, height: int, width: int, s: int
) -> tuple[np.ndarray, np.ndarray]:
    """Which of the (height s) x (width s) subpixels to shade, and which pixels are edges.

    A pixel is an edge where its subpixels do not all see the same item (silhouettes,
    creases between items) or do not all cross the same bounded media (a medium's outline):
    those get every subpixel shaded and averaged. Any other pixel is one surface or one
    medium at half-pixel accuracy, so its centre subpixel stands for it."""
    key = np.full(cam.width * cam.height, -1, dtype=np.int64)
    key[hits.pixel] = hits.item
    k4 = key.reshape(height, s, width, s)
    edge = np.asarray(k4.max(axis=(1, 3)) != k4.min(axis=(1, 3)))
    if scene.has_media:
        from mgfe_lsp.render.media import media_mask

        for inside in media_mask(scene, cam):
            m4 = inside.reshape(height, s, width, s)
            edge |= m4.any(axis=(1, 3)) & ~m4.all(axis=(1, 3))
    chosen = np.zeros((height, s, width, s), dtype=bool)
    chosen[:, s // 2, :, s // 2] = True
    chosen |= edge[:, None, :, None]
    return chosen.reshape(-1), edge


def resolved_method(method: str) -> str:
    if method != "auto":
        return method
    from mgfe_lsp.render.embree import available

    return "embree" if available() else "raster"


def primary(scene: RenderScene, mesh: SceneMesh, cam: Camera, opts: Options) -> tuple[Hits, object]:
    """First hits by the chosen method, and the object that answers shadow queries."""
    method = resolved_method(opts.method)
    if method == "analytic":
        from mgfe_lsp.render.analytic import AnalyticCaster

        caster = AnalyticCaster(scene)
        return caster.primary(cam), caster
    if method == "embree":
        from mgfe_lsp.render.embree import EmbreeCaster

        # Kept on the mesh: a scene's flat mesh is reused from frame to frame, and so is
        # its acceleration structure.
        ec = mesh.caches.get("embree")
        if not isinstance(ec, EmbreeCaster):
            ec = EmbreeCaster(scene, mesh)
            mesh.caches["embree"] = ec
        return ec.primary(cam), ec
    return raster_hits(scene, mesh, cam, cancel=lambda: _check_time(opts)), None


def make_lighting(
    scene: RenderScene, mesh: SceneMesh, cam: Camera, opts: Options, caster: object
) -> Lighting:
    q = opts.quality
    samples = emitter_samples(scene, mesh, min(64, 4 * q * q))
    from mgfe_lsp.render.shade import LightSample

    for pl in scene.point_lights:
        samples.append(LightSample(pl.position, None, pl.intensity, 0.0))
    if not samples:
        return Lighting([], [], True)
    if caster is not None:
        occl = caster.shadow_function  # type: ignore[attr-defined]
        shadows = [occl(s.position, s.normal) for s in samples]
        return Lighting(samples, shadows, False)
    # The final image size (not the supersampled one): shadow detail finer than a pixel is
    # averaged away by the 2x2 filter anyway.
    res = int(min(1024, max(128, max(opts.width, opts.height))))
    one_sided = culled_back(scene)
    emit = np.array([m.emitter for m in scene.materials], dtype=bool)
    lo, hi = scene.bounds()
    size = float(np.linalg.norm(hi - lo)) or 1.0
    shadows = []
    for smp in samples:
        _check_time(opts)
        # Emitting triangles cast no shadow of their own light (they are the light).
        origin = smp.position + (smp.normal * 1e-6 * size if smp.normal is not None else 0.0)
        smap = ShadowMap(
            mesh, one_sided, origin, smp.normal, res, 1e-7 * size, skip=emit[mesh.material]
        )
        shadows.append(smap.lit)
    return Lighting(samples, shadows, False)
