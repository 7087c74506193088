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


def test_edits_leave_no_futures_behind(tmp_path) -> None:
    uri = (tmp_path / "s.mgf").as_uri()

    async def storm() -> tuple[int, int]:
        server = MgfeServer()
        proto = server.protocol
        proto.set_writer(StdoutWriter(io.BytesIO()))

        def send(method: str, params: dict, rid: int | None = None) -> None:
            msg = {"jsonrpc": "2.0", "method": method, "params": params}
            if rid is not None:
                msg["id"] = rid
            proto.handle_message(proto.structure_message(msg))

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
