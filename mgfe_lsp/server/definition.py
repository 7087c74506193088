"""textDocument/definition: a referenced name to where it is defined (across includes, since the
check walks them), an `i` line's path to the included file."""

from __future__ import annotations

import os

from lsprotocol import types

from mgfe_lsp.semantics.loader import norm
from mgfe_lsp.server import query
from mgfe_lsp.server.documents import Analysis, path_to_uri


def definition(analysis: Analysis, path: str, pos: types.Position) -> types.Location | None:
    parse = analysis.parse(path)
    if parse is None:
        return None
    cur = query.at(parse, analysis.offset(path, pos))
    if cur.word is None or cur.entity is None or cur.index <= 0:
        return None
    if cur.entity.keyword in ("i", "ies") and cur.index == 1:
        target = norm(os.path.join(os.path.dirname(path), cur.word.text.replace("\\", "/")))
        if not os.path.isfile(target) and target not in analysis.texts:
            return None
        zero = types.Position(line=0, character=0)
        return types.Location(uri=path_to_uri(target), range=types.Range(start=zero, end=zero))
    d = analysis.definitions(path, cur.space).get(cur.word.text)
    if d is None:
        return None
    return types.Location(uri=path_to_uri(d.path), range=analysis.range(d.path, d.start, d.end))
