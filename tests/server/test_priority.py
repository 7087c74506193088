"""Requests before checks: a check waits while a request is answered, and the loop reads stdin.

* a check holds at a checkpoint while the gate has a request in it, and goes on when the
  request is answered (and nothing else: no answer, no publish, comes from a held check);
* a check also polls between checkpoints, so it is held within a few dozen entities;
* a check about to start first lets the loop answer the requests that came with the edit;
* a document just checked gets its names index once checks pause, without a request;
* stdin that the event loop cannot read itself (a file) still serves the protocol, and a junk
  line longer than the loop's read buffer is skipped.
"""

from __future__ import annotations

import asyncio
import json
import os
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from mgfe_lsp.server import features, names
from mgfe_lsp.server.app import _own_pipe
from mgfe_lsp.server.documents import Analysis, DocumentStore
from mgfe_lsp.server.publish import RequestGate

TRI = "v a =\n  p 0 0 0\nv b =\n  p 1 0 0\nv c =\n  p 0 1 0\n"


def scene(n: int) -> str:
    return "".join(f"v v{k} =\n  p {k} 0 0\n" for k in range(n)) + "f v0 v1 v2\n"


def test_a_check_holds_while_a_request_is_answered(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(RequestGate, "PAUSE_S", 60.0)
    monkeypatch.setattr(RequestGate, "PAUSE_TOTAL_S", 60.0)
    store = DocumentStore()
    uri = (tmp_path / "s.mgf").as_uri()
    store.open(uri, scene(400), 1)
    gate = RequestGate()
    gate.enter(7)  # a request arrived and is being answered
    held = threading.Event()
    pause = gate.pauser()

    def noted() -> None:
        held.set()
        pause()

    done: list[Analysis] = []
    worker = threading.Thread(target=lambda: done.append(store.analyze(pause=noted)))
    worker.start()
    assert held.wait(30), "the check never reached a checkpoint"
    worker.join(0.2)
    assert worker.is_alive() and not done  # held at the checkpoint
    gate.leave(7)  # answered
    worker.join(30)
    assert not worker.is_alive() and done and done[0].kept is not None


def test_a_check_polls_between_checkpoints(tmp_path: Path) -> None:
    store = DocumentStore()
    uri = (tmp_path / "s.mgf").as_uri()
    store.open(uri, scene(3000), 1)
    calls = [0]

    def count() -> None:
        calls[0] += 1

    store.analyze(pause=count)
    run = next(iter(store._runs.values()))[str(tmp_path / "s.mgf")]
    # every 32 entities, more often than the checkpoints (one each `spacing` entities)
    assert run.spacing > 32
    assert calls[0] >= 6001 // 32 > len(run.checkpoints)


def test_a_check_about_to_start_waits_for_the_requests_being_answered() -> None:
    async def session() -> list[str]:
        gate = RequestGate()
        order: list[str] = []

        async def request() -> None:
            gate.enter(1)
            await asyncio.sleep(0.01)  # answering
            order.append("answered")
            gate.leave(1)

        async def check() -> None:
            await gate.quiet(limit=30)
            order.append("checked")

        task = asyncio.ensure_future(check())
        await asyncio.gather(request(), task)
        return order

    assert asyncio.run(session()) == ["answered", "checked"]


def test_a_request_waiting_for_a_check_leaves_the_gate() -> None:
    gate = RequestGate()
    gate.enter(1)
    gate.enter(2)
    gate.leave(1)
    assert gate.busy
    gate.leave(2)
    assert not gate.busy
    gate.pauser()()  # returns at once: nothing is answered


def test_a_document_just_checked_gets_its_names_index_without_a_request(tmp_path: Path) -> None:
    store = DocumentStore()
    path = tmp_path / "s.mgf"
    store.open(path.as_uri(), TRI + "f a b c\n", 1)
    first = store.analyze()
    result = first.check_for(str(path))
    assert result is not None and names.cached(result) is None

    async def session() -> None:
        features.checked(first, store.latest)
        for _ in range(600):
            if names.cached(result) is not None:
                return
            await asyncio.sleep(0.05)

    asyncio.run(session())
    assert names.cached(result) is not None


def frame(message: dict[str, object]) -> bytes:
    body = json.dumps(message).encode()
    return b"Content-Length: %d\r\n\r\n" % len(body) + body


def test_stdin_from_a_file_is_served_by_pygls_reader(tmp_path: Path) -> None:
    requests = tmp_path / "session.jsonrpc"
    requests.write_bytes(
        frame({"jsonrpc": "2.0", "id": 1, "method": "initialize",
               "params": {"capabilities": {}, "processId": None}})
        + frame({"jsonrpc": "2.0", "id": 2, "method": "shutdown"})
        + frame({"jsonrpc": "2.0", "method": "exit"})
    )  # fmt: skip
    with requests.open("rb") as stdin:
        out = subprocess.run([sys.executable, "-m", "mgfe_lsp.server.app"], stdin=stdin,
                             capture_output=True, timeout=120, check=False)  # fmt: skip
    assert b'"id": 1' in out.stdout and b'"capabilities"' in out.stdout
    assert b'"id": 2' in out.stdout


def test_only_a_pipe_of_its_own_is_read_by_the_loop(tmp_path: Path) -> None:
    r, w = os.pipe()
    with open(r, "rb") as rd, open(w, "wb") as wr, (tmp_path / "f").open("wb") as f:
        assert _own_pipe(rd, f)  # a pipe in, a file out
        assert not _own_pipe(f, wr)  # a file in
        assert not _own_pipe(rd, rd)  # the same descriptor both ways


def test_a_junk_line_longer_than_the_read_buffer_is_skipped() -> None:
    junk = b"x" * (3 << 20) + b"\r\n"
    session = (
        junk
        + frame({"jsonrpc": "2.0", "id": 1, "method": "initialize",
                 "params": {"capabilities": {}, "processId": None}})
        + frame({"jsonrpc": "2.0", "id": 2, "method": "shutdown"})
        + frame({"jsonrpc": "2.0", "method": "exit"})
    )  # fmt: skip
    out = subprocess.run([sys.executable, "-m", "mgfe_lsp.server.app"], input=session,
                         capture_output=True, timeout=120, check=False)  # fmt: skip
    assert b'"id": 1' in out.stdout and b'"capabilities"' in out.stdout
    assert b'"id": 2' in out.stdout
