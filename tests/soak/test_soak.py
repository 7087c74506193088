"""The edit storm at CI's short budget, and server regressions it found.

The ten-minute version: `python3 tests/soak/soak.py --minutes 10` (its result is in the README).
"""

from __future__ import annotations

import os
import time
from pathlib import Path

import soak


def test_short_edit_storm(tmp_path: Path) -> None:
    (tmp_path / ".git").mkdir()
    summary = soak.storm(steps=250, minutes=0, seed=2, cwd=tmp_path)
    assert summary["problems"] == [], summary
    assert summary["final_findings"] >= 100 and summary["steps"] == 250


def test_server_survives_numbers_too_large(tmp_path: Path) -> None:
    """The server's resumable walk crashed on `xf -rz 1e309` (math domain error), leaving the
    document without diagnostics; it reports MG306 as the linter does."""
    doc = tmp_path / "big.mgf"
    text = "xf -rz 1e309\nxf\nv a =\n\tp 0 0 0\nsph a 1e300\n"
    doc.write_text(text)
    c = soak.Client(tmp_path)
    try:
        c.call("initialize", {"processId": os.getpid(), "rootUri": tmp_path.as_uri(),
                              "capabilities": {}, "initializationOptions":
                              {"diagnosticMode": "push"}}, timeout=180)  # fmt: skip
        c.notify("initialized", {})
        c.notify("textDocument/didOpen", {"textDocument": {
            "uri": doc.as_uri(), "languageId": "mgf", "version": 1, "text": text}})  # fmt: skip
        end = time.monotonic() + 180
        while doc.as_uri() not in c.diagnostics and time.monotonic() < end:
            time.sleep(0.05)
        got = c.diagnostics[doc.as_uri()]["diagnostics"]
        assert [d["code"] for d in got].count("MG306") == 2
    finally:
        c.close()
