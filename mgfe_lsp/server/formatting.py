"""textDocument/formatting and rangeFormatting through `mgfe_lsp.fmt.format_edits` (minimal
edits). The project's `[format]` configuration decides the style, not the editor's tab size:
a scene must format the same in every editor and in CI."""

from __future__ import annotations

import logging
from pathlib import Path

from lsprotocol import types

from mgfe_lsp.fmt import FormatError, format_edits
from mgfe_lsp.fmt.config import ConfigCache, options_with
from mgfe_lsp.server.positions import LineIndex
from mgfe_lsp.workspace.config import ConfigError as FormatConfigError

log = logging.getLogger(__name__)


def text_edits(
    text: str,
    path: str,
    encoding: str,
    rng: types.Range | None = None,
    configs: ConfigCache | None = None,
    editor: dict[str, object] | None = None,
) -> tuple[list[types.TextEdit] | None, str]:
    """(edits or None, why there are none). `text` is the editor's text, offsets included.
    `editor`: formatter options from the editor's settings; the project's `[format]` table
    overrides them, so a project formats the same everywhere."""
    index = LineIndex(text, encoding)
    try:
        _, table = (configs or ConfigCache()).for_file(Path(path))
        options = options_with(editor or {}, table)
    except (FormatConfigError, ValueError) as e:
        return None, f"formatter configuration: {e}"
    span = (index.offset(rng.start), index.offset(rng.end)) if rng is not None else None
    try:
        edits = format_edits(text, options, span, path=path)
    except FormatError as e:
        return None, f"not formatted: {e}"
    if not edits:
        return None, "already formatted"
    return [
        types.TextEdit(range=index.range(e.start, e.end), new_text=e.new_text) for e in edits
    ], ""
