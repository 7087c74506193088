"""textDocument/references and documentHighlight: every word that reads the definition under
the cursor (or the one a reference under the cursor reads), across the include graph; uses of
another definition of the same name are not included."""

from __future__ import annotations

from lsprotocol import types

from mgfe_lsp.server import names
from mgfe_lsp.server.documents import Analysis, path_to_uri


def _occurrences(
    analysis: Analysis, path: str, pos: types.Position
) -> list[tuple[str, types.Range, bool]] | None:
    """(file, range, is a definition) of the definition at `pos` and of its every use."""
    found = names.occurrence_at(analysis, path, analysis.offset(path, pos))
    if found is None:
        return None
    ix, occ = found
    out = []
    for p, node, word, is_def in ix.occurrences(occ.site):
        w = node.word_spans()[word]
        out.append((p, analysis.range(p, w.start, w.end), is_def))
    return out


def references(
    analysis: Analysis, path: str, pos: types.Position, include_declaration: bool
) -> list[types.Location] | None:
    found = _occurrences(analysis, path, pos)
    if found is None:
        return None
    return [types.Location(uri=path_to_uri(p), range=r) for p, r, is_def in found
            if include_declaration or not is_def]  # fmt: skip


def highlights(
    analysis: Analysis, path: str, pos: types.Position
) -> list[types.DocumentHighlight] | None:
    found = _occurrences(analysis, path, pos)
    if found is None:
        return None
    write, read = types.DocumentHighlightKind.Write, types.DocumentHighlightKind.Read
    return [types.DocumentHighlight(range=r, kind=write if is_def else read)
            for p, r, is_def in found if p == path]  # fmt: skip
