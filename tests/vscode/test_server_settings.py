"""The server side of the extension's settings: preview tolerance and formatter defaults."""

from __future__ import annotations

from pathlib import Path

import pytest
from pygls.exceptions import JsonRpcInvalidParams

from mgfe_lsp.fmt.config import ConfigCache
from mgfe_lsp.server import formatting, preview
from mgfe_lsp.server.publish import ServerSettings

SCENE = "v a =\n p 0 0 0\n"


def test_preview_tolerance_reaches_the_renderer() -> None:
    uri, kw = preview.parse_params({"textDocument": {"uri": "file:///s.mgf"}, "tolerance": 1.5})
    assert uri == "file:///s.mgf" and kw == {"tolerance_px": 1.5}
    for bad in (0, -1, "0.5", True, 100):
        with pytest.raises(JsonRpcInvalidParams):
            preview.parse_params({"textDocument": {"uri": "file:///s.mgf"}, "tolerance": bad})


def test_settings_carry_formatter_defaults() -> None:
    s = ServerSettings()
    s.update({"format": {"indent": "tab"}, "diagnosticDelay": 200})
    assert s.format == {"indent": "tab"} and s.delay == 0.2


def _formatted(tmp_path: Path, editor: dict[str, object]) -> str:
    path = tmp_path / "s.mgf"
    edits, why = formatting.text_edits(SCENE, str(path), "utf-16", None, ConfigCache(), editor)
    assert edits is not None, why
    # Minimal edits: the one-space indent of `p` is replaced.
    (edit,) = edits
    assert (edit.range.start.line, edit.range.start.character, edit.range.end.character) == (
        1,
        0,
        1,
    )
    return edit.new_text


def test_editor_format_options_apply_without_a_project_table(tmp_path: Path) -> None:
    assert _formatted(tmp_path, {}) == "  "
    assert _formatted(tmp_path, {"indent": "tab"}) == "\t"


def test_the_project_format_table_wins_over_the_editor(tmp_path: Path) -> None:
    (tmp_path / "mgfe.toml").write_text("[format]\nindent = 4\n")
    assert _formatted(tmp_path, {"indent": "tab"}) == "    "
