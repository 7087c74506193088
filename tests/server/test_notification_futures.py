"""Notifications leave nothing behind in the protocol (found by the soak's memory bound).

pygls keeps the future of each asynchronous or generator handler by message id until its
response is sent; a notification has no response, so every didChange's future stayed for the
server's lifetime (1,540 of them after four minutes of the edit storm).
"""

from __future__ import annotations

import asyncio
import io

from pygls.io_ import StdoutWriter

from mgfe_lsp.server.app import MgfeServer


def _sender(proto):
    def send(method: str, params: dict | None, rid: int | None = None) -> None:
        msg = {"jsonrpc": "2.0", "method": method, "params": params}
        if rid is not None:
            msg["id"] = rid
        proto.handle_message(proto.structure_message(msg))

    return send


def test_edits_leave_no_futures_behind(tmp_path) -> None:
    uri = (tmp_path / "s.mgf").as_uri()

    async def storm() -> tuple[int, int]:
        server = MgfeServer()
        proto = server.protocol
        proto.set_writer(StdoutWriter(io.BytesIO()))

        send = _sender(proto)

        send("initialize", {"processId": None, "rootUri": None, "capabilities": {}}, rid=1)
        send("initialized", {})
        doc = {"uri": uri, "languageId": "mgf", "version": 1, "text": "v a =\n\tp 0 0 0\n"}
        send("textDocument/didOpen", {"textDocument": doc})
        await asyncio.sleep(0.05)
        before = len(proto._request_futures)
        for v in range(2, 202):
            change = {"range": {"start": {"line": 0, "character": 0},
                                "end": {"line": 0, "character": 0}}, "text": "#\n"}  # fmt: skip
            send("textDocument/didChange", {"textDocument": {"uri": uri, "version": v},
                                            "contentChanges": [change]})  # fmt: skip
            await asyncio.sleep(0)
        await asyncio.sleep(0.2)
        after = len(proto._request_futures)
        server.check_pool.shutdown(wait=True)
        return before, after

    before, after = asyncio.run(storm())
    assert after <= before + 2, (before, after)  # not one per edit


def test_shutdown_cancels_a_running_notification_and_answers() -> None:
    # Cancelling a generator handler's future (a `concurrent.futures.Future`) runs its done
    # callbacks at once, inside pygls' loop over the futures in `shutdown`: dropping the
    # notification's entry there raised "dictionary changed size during iteration", and
    # shutdown answered an internal error.
    async def run() -> bytes:
        server = MgfeServer()
        proto = server.protocol
        out = io.BytesIO()
        proto.set_writer(StdoutWriter(out))

        send = _sender(proto)

        send("initialize", {"processId": None, "rootUri": None, "capabilities": {}}, rid=1)
        send("initialized", {})

        async def slow() -> None:
            await asyncio.sleep(30)

        def note():  # as pygls runs didChange: a generator that yields to the server's handler
            yield slow, (), None

        for n in range(3):  # notifications still running when shutdown comes
            proto._execute_handler(f"note-{n}", note, proto._check_handler_result)
        await asyncio.sleep(0)
        out.seek(0)
        out.truncate()
        send("shutdown", None, rid=2)
        await asyncio.sleep(0.1)
        server.check_pool.shutdown(wait=True)
        return out.getvalue()

    reply = asyncio.run(run())
    assert b'"id": 2' in reply or b'"id":2' in reply, reply
    assert b'"error"' not in reply, reply
