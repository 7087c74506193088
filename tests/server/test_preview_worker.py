"""The preview's worker process: a render that never stops is killed at the time limit or
after a cancel, and the next request is answered (the ten-minute soak once waited forever
for a preview queued behind a render that polled no cancel flag)."""

from __future__ import annotations

import sys
import threading
import time

import pytest

from mgfe_lsp.server import preview

TRI = "v a =\n  p 0 0 0\nv b =\n  p 1 0 0\nv c =\n  p 0 1 0\nf a b c\n"
#: A worker that says it is ready and then never answers (a renderer stage stuck in a loop).
STUCK = [
    sys.executable,
    "-c",
    "import signal, time; signal.signal(signal.SIGUSR1, signal.SIG_IGN); "
    'print(\'{"kind": "ready"}\', flush=True); time.sleep(600)',
]
JOB = {"text": TRI, "path": "/x/s.mgf", "version": 1, "kw": {"width": 8, "height": 8}}


def test_a_render_over_the_time_limit_is_stopped_and_says_so() -> None:
    w = preview.Worker(STUCK)
    t0 = time.monotonic()
    with pytest.raises(preview.PreviewFailed, match="longer than 0.5 s"):
        w.call(JOB, threading.Event(), 0.5)
    assert time.monotonic() - t0 < 30
    assert w.proc is not None and w.proc.poll() is None  # the next worker, already starting
    stuck = w.proc
    w.kill(respawn=False)
    assert stuck.poll() is not None and w.proc is None


def test_a_cancelled_render_that_does_not_stop_is_killed() -> None:
    w = preview.Worker(STUCK)
    cancel = threading.Event()
    threading.Timer(0.2, cancel.set).start()
    first = None
    try:
        with pytest.raises(preview.JsonRpcRequestCancelled):
            w.call(JOB, cancel, 600)
        first = w.proc
    finally:
        w.kill(respawn=False)
    assert first is not None


def test_the_real_worker_answers_after_a_killed_one() -> None:
    w = preview.Worker()
    try:
        cancel = threading.Event()
        cancel.set()  # cancelled before it is sent
        with pytest.raises(preview.JsonRpcRequestCancelled):
            w.call(JOB, cancel, 600)
        # Cancelled while it renders: the renderer polls its cancel callback between stages.
        cancel = threading.Event()
        big = {**JOB, "text": TRI + "sph a 1\n" * 2000, "kw": {"width": 256, "height": 256}}
        threading.Timer(0.05, cancel.set).start()
        with pytest.raises(preview.JsonRpcRequestCancelled):
            w.call(big, cancel, 600)
        w.kill()  # as after an overrun
        got = w.call(JOB, threading.Event(), 600)
        assert got["kind"] == "ok" and got["result"]["mime"] == "image/png"
        assert got["result"]["png"].startswith("iVBORw0KGgo")  # base64 of the PNG signature
        bad = w.call({**JOB, "kw": {"camera": "nowhere"}}, threading.Event(), 600)
        assert bad["kind"] == "failed" and "nowhere" in bad["message"]
    finally:
        w.kill(respawn=False)


def test_a_render_over_the_memory_limit_answers_why_and_the_next_worker_renders(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # Below what the worker holds once the renderer is imported: the render's first large
    # allocation fails, as a scene planned up to the triangle budget does under the real limit.
    monkeypatch.setenv("MGFE_PREVIEW_MEMORY_MB", "64")
    monkeypatch.setenv("OPENBLAS_NUM_THREADS", "1")  # as the server starts it
    big = {**JOB, "text": TRI + "sph a 1\n" * 200, "kw": {"width": 256, "height": 256}}
    w = preview.Worker()
    try:
        got = w.call(big, threading.Event(), 600)
        assert got["kind"] == "failed"
        assert "needs more than 64 MB of memory" in got["message"]
        first = w.proc  # already the next worker: the one that failed has exited
        got = w.call(big, threading.Event(), 600)
        assert got["kind"] == "failed" and "64 MB" in got["message"]
        assert first is not None and first.poll() is not None
        monkeypatch.delenv("MGFE_PREVIEW_MEMORY_MB")
        w.kill()  # the next worker has the default limit
        ok = w.call(big, threading.Event(), 600)
        assert ok["kind"] == "ok" and ok["result"]["png"].startswith("iVBORw0KGgo")
    finally:
        w.kill(respawn=False)


def test_the_memory_limit_setting_is_read_from_the_environment(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.delenv("MGFE_PREVIEW_MEMORY_MB", raising=False)
    assert preview.memory_limit_mb() == preview.MEMORY_MB
    for bad in ("", "0", "-5", "lots"):
        monkeypatch.setenv("MGFE_PREVIEW_MEMORY_MB", bad)
        assert preview.memory_limit_mb() == preview.MEMORY_MB
    monkeypatch.setenv("MGFE_PREVIEW_MEMORY_MB", "300")
    assert preview.memory_limit_mb() == 300
