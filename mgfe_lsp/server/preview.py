"""`mgfe/preview`: a PNG thumbnail of an open scene from the renderer (`mgfe_lsp.render`).

Params `{"textDocument": {"uri"}, "camera"?, "time"?, "width"?, "height"?}`; result `{"png":
base64, "mime": "image/png", "cameras", "camera", "timeRange", "version"}`.

Rendering runs in a worker process (started on the first request and kept, with the
renderer's caches, for the next ones), never on the event loop nor in the server's process: a
renderer stage that never polls its `cancel` callback cannot be stopped inside a thread, and
one stuck thread would queue every later preview behind it forever. A request is cancelled by
the client (`$/cancelRequest`) or by a newer preview request for the same document: the worker
is told (SIGUSR1, which the renderer's `cancel` callback reads) and is killed if it has not
answered `GRACE_S` later. A render over the time limit (`preview.timeLimit`) kills the worker
and answers `RequestFailed` saying so; the next request starts a new worker. The worker's
address space is capped (`MEMORY_MB`): a render that needs more answers `RequestFailed` saying
so, and the worker exits to give the memory back. A renderer that
is missing or refuses the request (an unknown camera, a size too large) answers an error
saying why.
"""

from __future__ import annotations

import asyncio
import base64
import functools
import importlib
import json
import os
import resource
import select
import signal
import subprocess
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from typing import IO, Any

from pygls.exceptions import (
    JsonRpcException,
    JsonRpcInternalError,
    JsonRpcInvalidParams,
    JsonRpcRequestCancelled,
)

METHOD = "mgfe/preview"
REQUEST_FAILED = -32803  # LSP ErrorCodes.RequestFailed
#: Seconds a cancelled render may take to notice before its worker is killed.
GRACE_S = 1.0
#: Seconds the worker may take to start (import the renderer) before the request fails.
STARTUP_S = 60.0
#: The worker's address-space limit in MiB (a scene of many curved primitives can be planned
#: up to the renderer's triangle budget: about 1.2 GB of arrays for a 32-pixel preview, with
#: the machine's other work beside). `MGFE_PREVIEW_MEMORY_MB` overrides it.
MEMORY_MB = 1024
_POOL = ThreadPoolExecutor(max_workers=1, thread_name_prefix="mgfe-preview")
#: The cancel flag of the newest request per document (a newer request cancels the older).
_LATEST: dict[str, threading.Event] = {}


class PreviewFailed(JsonRpcException):
    CODE = REQUEST_FAILED


class PreviewSettings:
    """`preview.timeLimit`: seconds a render may take (the renderer stops itself at its own
    bound, `MAX_PREVIEW_SECONDS`; this one holds whatever the renderer does)."""

    def __init__(self) -> None:
        self.time_limit = 30.0

    def update(self, raw: object) -> None:
        if isinstance(raw, dict):
            t = raw.get("timeLimit")
            if isinstance(t, (int, float)) and not isinstance(t, bool) and 0 < t <= 3600:
                self.time_limit = float(t)


SETTINGS = PreviewSettings()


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


class Worker:
    """The render process: one JSON line per job on its stdin, one per answer on its stdout
    (after a first `ready` line: it has imported the renderer and listens for SIGUSR1)."""

    def __init__(self, argv: list[str] | None = None) -> None:
        self.argv = argv or [sys.executable, "-m", "mgfe_lsp.server.preview"]
        self.proc: subprocess.Popen[bytes] | None = None
        self.ready = False

    def _start(self) -> subprocess.Popen[bytes]:
        if self.proc is None or self.proc.poll() is not None:
            self.ready = False
            self.proc = subprocess.Popen(
                self.argv,
                stdin=subprocess.PIPE,
                stdout=subprocess.PIPE,
            )
        return self.proc

    def kill(self, respawn: bool = True) -> None:
        """Kill the worker; with `respawn`, start the next one now (it imports the renderer
        while nobody waits)."""
        proc, self.proc = self.proc, None
        if proc is not None and proc.poll() is None:
            proc.kill()
            proc.wait()
        if respawn:
            self._start()

    def _answer(self, proc: subprocess.Popen[bytes], cancel: threading.Event,
                limit: float) -> dict[str, Any]:  # fmt: skip
        """The next line from the worker: within `limit` seconds, and `GRACE_S` after a cancel."""
        assert proc.stdout is not None
        start = time.monotonic()
        told: float | None = None
        while True:
            if _readable(proc.stdout, 0.05):
                line = proc.stdout.readline()
                if not line:
                    self.kill(respawn=False)
                    if cancel.is_set():
                        raise JsonRpcRequestCancelled("preview cancelled")
                    raise PreviewFailed("the preview process ended during the render")
                answer: dict[str, Any] = json.loads(line)
                return answer
            now = time.monotonic()
            if cancel.is_set():
                if told is None:
                    told = now
                    if self.ready:  # before that, SIGUSR1 would end the process
                        proc.send_signal(signal.SIGUSR1)
                elif now - told > GRACE_S:
                    self.kill()
                    raise JsonRpcRequestCancelled("preview cancelled")
            if now - start > limit:
                self.kill()
                raise PreviewFailed(
                    f"the preview took longer than {limit:g} s and was stopped "
                    "(the preview.timeLimit setting)"
                )

    def call(self, job: dict[str, Any], cancel: threading.Event, limit: float) -> dict[str, Any]:
        """Run one job; the worker's answer, or a refusal when it is cancelled or overruns."""
        proc = self._start()
        assert proc.stdin is not None
        if not self.ready:
            self._answer(proc, cancel, STARTUP_S)
            self.ready = True
        if cancel.is_set():  # superseded while the worker started
            raise JsonRpcRequestCancelled("preview cancelled")
        try:
            proc.stdin.write(json.dumps(job).encode() + b"\n")
            proc.stdin.flush()
        except OSError:
            self.kill(respawn=False)
            raise PreviewFailed("the preview process ended before the request") from None
        answer = self._answer(proc, cancel, limit)
        if answer.get("restart"):
            self.kill()  # it is exiting: wait for it and start the next one now
        return answer


def _readable(stream: IO[bytes], timeout: float) -> bool:
    return bool(select.select([stream], [], [], timeout)[0])


_WORKER = Worker()


def render_in_worker(text: str, path: str, version: int, kw: dict[str, Any],
                     cancel: threading.Event) -> dict[str, Any]:  # fmt: skip
    """`render` in the worker process, in the calling thread's time."""
    job = {"text": text, "path": path, "version": version, "kw": kw}
    answer = _WORKER.call(job, cancel, SETTINGS.time_limit)
    kind = answer.get("kind")
    if kind == "ok":
        result: dict[str, Any] = answer["result"]
        return result
    if kind == "cancelled":
        raise JsonRpcRequestCancelled("preview cancelled")
    if kind == "failed":
        raise PreviewFailed(answer["message"])
    raise JsonRpcInternalError(f"preview failed: {answer.get('message')}")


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
            _POOL, functools.partial(render_in_worker, text, path, version, kw, cancel)
        )
    except asyncio.CancelledError:
        cancel.set()  # the worker is told, or killed, by the thread that waits for it
        raise
    finally:
        if _LATEST.get(uri) is cancel:
            del _LATEST[uri]


def shutdown() -> None:
    """Stop the worker (the server is exiting)."""
    _WORKER.kill(respawn=False)


def memory_limit_mb() -> int:
    raw = os.environ.get("MGFE_PREVIEW_MEMORY_MB", "")
    return int(raw) if raw.isdigit() and int(raw) > 0 else MEMORY_MB


def _limit_memory(mb: int) -> None:
    limit = mb << 20
    _, hard = resource.getrlimit(resource.RLIMIT_AS)
    if hard != resource.RLIM_INFINITY:
        limit = min(limit, hard)
    resource.setrlimit(resource.RLIMIT_AS, (limit, hard))


def _serve(jobs: IO[bytes], out: IO[bytes]) -> None:
    """The worker's loop: jobs in, answers out; SIGUSR1 cancels the current job."""
    cancel = threading.Event()
    signal.signal(signal.SIGUSR1, lambda *_: cancel.set())
    try:
        renderer()  # imported before the first job arrives
    except PreviewFailed:
        pass  # each job answers why
    mb = memory_limit_mb()
    _limit_memory(mb)  # after the imports: the limit is for what a render allocates
    out.write(b'{"kind": "ready"}\n')
    out.flush()
    for line in jobs:
        job = json.loads(line)
        answer: dict[str, Any]
        out_of_memory = False
        try:
            res = render(job["text"], job["path"], job["version"], job["kw"], cancel)
            answer = {"kind": "ok", "result": res}
        except MemoryError:
            out_of_memory = True
            answer = {
                "kind": "failed",
                "restart": True,
                "message": f"the preview needs more than {mb} MB of memory (the scene has "
                "too much to draw at this size); it was stopped",
            }
        except JsonRpcRequestCancelled:
            answer = {"kind": "cancelled"}
        except PreviewFailed as e:
            answer = {"kind": "failed", "message": str(e)}
        except Exception as e:  # reported to the client, not a dead worker
            answer = {"kind": "error", "message": f"{type(e).__name__}: {e}"}
        # Cleared once answered, not when the next job is read: a cancel may arrive before
        # the worker reads the job it is for.
        cancel.clear()
        out.write(json.dumps(answer).encode() + b"\n")
        out.flush()
        if out_of_memory:
            break  # what the failed render held goes back now; the next job starts a worker


if __name__ == "__main__":
    answers = sys.stdout.buffer
    sys.stdout = sys.stderr  # nothing the renderer prints may reach the answers
    _serve(sys.stdin.buffer, answers)
