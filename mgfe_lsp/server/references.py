"""textDocument/references and documentHighlight: every word that reads the definition under
the cursor (or the one a reference under the cursor reads), across the include graph; uses of
another definition of the same name are not included."""

from __future__ import annotations

from lsprotocol import types

from mgfe_lsp.server import names
from mgfe_lsp.server.documents import Analysis, path_to_uri


def references(
    analysis: Analysis, path: str, pos: types.Position, include_declaration: bool
) -> list[types.Location] | None:
    found = names.occurrence_at(analysis, path, analysis.offset(path, pos))
    if found is None:
        return None
    ix, occ = found
    out = []
    for p, node, word, is_def in ix.occurrences(occ.site):
        if is_def and not include_declaration:
            continue
        w = node.word_spans()[word]
        out.append(types.Location(uri=path_to_uri(p), range=analysis.range(p, w.start, w.end)))
    return out


def highlights(
    analysis: Analysis, path: str, pos: types.Position
) -> list[types.DocumentHighlight] | None:
    found = names.occurrence_at(analysis, path, analysis.offset(path, pos))
    if found is None:
        return None
    ix, occ = found
    out = []
    for p, node, word, is_def in ix.occurrences(occ.site):
        if p != path:
            continue
        w = node.word_spans()[word]
        kind = types.DocumentHighlightKind.Write if is_def else types.DocumentHighlightKind.Read
        out.append(types.DocumentHighlight(range=analysis.range(p, w.start, w.end), kind=kind))
    return out
