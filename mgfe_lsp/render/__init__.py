"""The CPU reference renderer: thumbnails of MGF/MGFE scenes (a layer above geometry).

`preview(text, path, ...)` is what the language server's `mgfe/preview` request calls: it
parses and checks the scene (cached per text), renders one 256x256 frame by default with the
numpy z-buffer, and returns PNG bytes with the scene's camera names and animation time range.
Nothing heavy is imported here: numpy and the project's own modules only.
"""

from __future__ import annotations

import hashlib
import threading
import time
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass

from mgfe_lsp.render.engine import MAX_SIDE, Options, RenderError, render_frame
from mgfe_lsp.util import to_bytes

__all__ = ["MAX_PREVIEW_SECONDS", "MAX_SIDE", "Preview", "RenderError", "preview"]

#: A preview that would take longer than this stops with a RenderError.
MAX_PREVIEW_SECONDS = 20.0


@dataclass
class Preview:
    png: bytes
    cameras: list[str]
    camera: str | None
    time_range: tuple[float, float] | None
    elapsed: float


_lock = threading.Lock()
_scenes: OrderedDict[tuple[str | None, str], object] = OrderedDict()
_images: OrderedDict[tuple[object, ...], Preview] = OrderedDict()
_MAX_SCENES = 8
_MAX_IMAGES = 32


def _scene_key(text: str, path: str | None) -> tuple[str | None, str]:
    return (path, hashlib.sha1(to_bytes(text)).hexdigest())


def _scene_for(key: tuple[str | None, str], text: str, path: str | None) -> object:
    from mgfe_lsp.render.scene import load_scene

    with _lock:
        hit = _scenes.get(key)
        if hit is not None:
            _scenes.move_to_end(key)
            return hit
    scene = load_scene(text, path)
    with _lock:
        _scenes[key] = scene
        while len(_scenes) > _MAX_SCENES:
            _scenes.popitem(last=False)
    return scene


def preview(
    text: str,
    path: str | None,
    *,
    camera: str | None = None,
    time: float | None = None,
    width: int = 256,
    height: int = 256,
    tolerance_px: float = 0.5,
    cancel: Callable[[], bool] | None = None,
) -> Preview:
    """Render a thumbnail of a scene given as text (its includes are read from disk).

    Cached per scene text and view. `cancel` is polled between stages; when it returns True
    the render stops with InterruptedError. Bad requests (size beyond MAX_SIDE, unknown
    camera, over MAX_PREVIEW_SECONDS) raise RenderError with a message for the user.
    """
    from mgfe_lsp.render.animate import frame_transforms
    from mgfe_lsp.render.png import encode_png
    from mgfe_lsp.render.scene import RenderScene

    start = _now()
    opts = Options(
        width=width,
        height=height,
        tolerance_px=tolerance_px,
        camera=camera,
        time=time,
        cancel=cancel,
        deadline=start + MAX_PREVIEW_SECONDS,
        time_limit=MAX_PREVIEW_SECONDS,
    )
    opts.check()
    skey = _scene_key(text, path)
    key = (skey, camera, time, width, height, tolerance_px)
    with _lock:
        cached = _images.get(key)
        if cached is not None:
            _images.move_to_end(key)
            return Preview(
                cached.png, cached.cameras, cached.camera, cached.time_range, _now() - start
            )
    scene = _scene_for(skey, text, path)
    assert isinstance(scene, RenderScene)
    trange = scene.time_range()
    t = time if time is not None else (trange[0] if trange else None)
    frame = render_frame(scene, opts, frame_transforms(scene, t))
    png = encode_png(frame.display())
    result = Preview(png, scene.camera_names, frame.camera.name, trange, _now() - start)
    with _lock:
        _images[key] = result
        while len(_images) > _MAX_IMAGES:
            _images.popitem(last=False)
    return result


def _now() -> float:
    return time.perf_counter()
