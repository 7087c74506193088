"""textDocument/definition and declaration: a name to the definition in force where it is read
(the right redefinition, through includes; see `names`), an `i`/`ies`/texture/grid path to its
file."""

from __future__ import annotations

from lsprotocol import types

from mgfe_lsp.server import links, names, query
from mgfe_lsp.server.documents import Analysis, path_to_uri


def site_location(analysis: Analysis, site: names.Site) -> types.Location:
    start, end = site.span
    return types.Location(uri=path_to_uri(site.path), range=analysis.range(site.path, start, end))


def definition(analysis: Analysis, path: str, pos: types.Position) -> types.Location | None:
    parse = analysis.parse(path)
    if parse is None:
        return None
    offset = analysis.offset(path, pos)
    found = names.occurrence_at(analysis, path, offset)
    if found is not None:
        return site_location(analysis, found[1].site)
    cur = query.at(parse, offset)
    if cur.node is None or cur.word is None or cur.arg is None or cur.arg.kind != "path":
        return None
    target = links.target(analysis, path, cur.word.text)
    if target is None:
        return None
    zero = types.Position(line=0, character=0)
    return types.Location(uri=path_to_uri(target), range=types.Range(start=zero, end=zero))
