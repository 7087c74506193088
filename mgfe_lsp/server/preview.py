"""`mgfe/preview`: a PNG thumbnail of an open scene from the renderer (`mgfe_lsp.render`).

Params `{"textDocument": {"uri"}, "camera"?, "time"?, "width"?, "height"?}`; result `{"png":
base64, "mime": "image/png", "cameras", "camera", "timeRange", "version"}`. Rendering runs in a
thread of its own, never on the event loop. It stops when the client cancels the request
(`$/cancelRequest`) or sends a newer preview request for the same document, through the
renderer's `cancel` callback. A renderer that is missing or refuses the request (an unknown
camera, a size too large) answers an error saying why.
"""

from __future__ import annotations

import asyncio
import base64
import functools
import importlib
import threading
from concurrent.futures import ThreadPoolExecutor
from typing import Any

from pygls.exceptions import JsonRpcException, JsonRpcInvalidParams, JsonRpcRequestCancelled

METHOD = "mgfe/preview"
REQUEST_FAILED = -32803  # LSP ErrorCodes.RequestFailed
_POOL = ThreadPoolExecutor(max_workers=1, thread_name_prefix="mgfe-preview")
#: The cancel flag of the newest request per document (a newer request cancels the older).
_LATEST: dict[str, threading.Event] = {}


class PreviewFailed(JsonRpcException):
    CODE = REQUEST_FAILED


def _field(params: Any, name: str) -> Any:
    if isinstance(params, dict):
        return params.get(name)
    return getattr(params, name, None)


def parse_params(params: Any) -> tuple[str, dict[str, Any]]:
    """(uri, keyword arguments for `render.preview`), or JsonRpcInvalidParams."""
    td = _field(params, "textDocument")
    uri = _field(td, "uri") if td is not None else None
    if not isinstance(uri, str):
        raise JsonRpcInvalidParams("mgfe/preview needs textDocument.uri")
    kw: dict[str, Any] = {}
    camera = _field(params, "camera")
    if camera is not None:
        if not isinstance(camera, str):
            raise JsonRpcInvalidParams("camera must be a string")
        kw["camera"] = camera
    t = _field(params, "time")
    if t is not None:
        if not isinstance(t, (int, float)) or isinstance(t, bool):
            raise JsonRpcInvalidParams("time must be a number")
        kw["time"] = float(t)
    tol = _field(params, "tolerance")
    if tol is not None:
        if not isinstance(tol, (int, float)) or isinstance(tol, bool) or not 0 < tol <= 64:
            raise JsonRpcInvalidParams("tolerance must be a number of pixels in (0, 64]")
        kw["tolerance_px"] = float(tol)
    for key in ("width", "height"):
        v = _field(params, key)
        if v is not None:
            if not isinstance(v, int) or isinstance(v, bool) or v < 1:
                raise JsonRpcInvalidParams(f"{key} must be a positive integer")
            kw[key] = v
    return uri, kw


def renderer() -> Any:
    try:
        return importlib.import_module("mgfe_lsp.render")
    except ImportError as e:
        raise PreviewFailed(f"preview unavailable: the renderer is not installed ({e})") from None


def render(text: str, path: str, version: int, kw: dict[str, Any],
           cancel: threading.Event) -> dict[str, Any]:  # fmt: skip
    """Render in the calling thread; the result in the request's JSON shape."""
    mod = renderer()
    fn = getattr(mod, "preview", None)
    if fn is None:
        raise PreviewFailed("preview unavailable: the renderer has no preview()")
    refusal = getattr(mod, "RenderError", ())
    try:
        p = fn(text, path, cancel=cancel.is_set, **kw)
    except InterruptedError:
        raise JsonRpcRequestCancelled("preview cancelled") from None
    except Exception as e:
        if refusal and isinstance(e, refusal):
            raise PreviewFailed(str(e)) from None
        raise
    return {
        "png": base64.b64encode(p.png).decode("ascii"),
        "mime": "image/png",
        "cameras": list(p.cameras),
        "camera": p.camera,
        "timeRange": list(p.time_range) if p.time_range is not None else None,
        "version": version,
    }


async def run(text: str, path: str, uri: str, version: int, kw: dict[str, Any]) -> dict[str, Any]:
    """Render off the event loop; cancelled with the request or by a newer one."""
    cancel = threading.Event()
    older = _LATEST.get(uri)
    if older is not None:
        older.set()
    _LATEST[uri] = cancel
    loop = asyncio.get_running_loop()
    try:
        return await loop.run_in_executor(
            _POOL, functools.partial(render, text, path, version, kw, cancel)
        )
    except asyncio.CancelledError:
        cancel.set()  # the thread sees it at the renderer's next check
        raise
    finally:
        if _LATEST.get(uri) is cancel:
            del _LATEST[uri]
