"""textDocument/completion: keywords of the file's dialect at a line start, and names defined so
far where an argument references a name space (vertices after `f`, materials after `m`, ...)."""

from __future__ import annotations

import re

from lsprotocol import types

from mgfe_lsp.entities import ENTITIES
from mgfe_lsp.server import query
from mgfe_lsp.server.documents import Analysis
from mgfe_lsp.syntax.tree import ParseResult

_BLANKS = re.compile(r"[ \t\f\v]+")
#: Completion kind per name space.
_KIND = {
    "vertex": types.CompletionItemKind.Variable,
    "material": types.CompletionItemKind.Class,
    "colour": types.CompletionItemKind.Color,
    "object": types.CompletionItemKind.Module,
}


def keyword_items(dialect: str) -> list[types.CompletionItem]:
    return [
        types.CompletionItem(
            label=kw,
            kind=types.CompletionItemKind.Keyword,
            detail=e.usage(),
            documentation=e.summary,
        )
        for kw, e in ENTITIES.items()
        if dialect == "mgfe" or e.dialect == "mgf"
    ]


def _line_words(parse: ParseResult, offset: int) -> list[str]:
    """Words of the logical line up to the cursor (`\\` continuations followed back), the
    word being typed last ("" right after a blank)."""
    line, _ = parse.position(offset)
    starts, text = parse.line_starts, parse.text
    head = text[starts[line] : offset]
    while line > 0:
        prev = text[starts[line - 1] : starts[line]].rstrip("\r\n")
        if not prev.endswith("\\"):
            break
        head = prev[:-1] + " " + head
        line -= 1
    return _BLANKS.split(head.lstrip(" \t\f\v"))


def names_before(analysis: Analysis, space: str, path: str, offset: int) -> list[str]:
    """Names of `space` defined in other files, or earlier in this one."""
    if space == "object":
        result = analysis.check_for(path)
        return sorted(result.object_names) if result is not None else []
    defs = analysis.definitions(path, space)
    return sorted(n for n, d in defs.items() if d.path != path or d.node.start < offset)


def complete(analysis: Analysis, path: str, pos: types.Position) -> types.CompletionList | None:
    parse = analysis.parse(path)
    if parse is None:
        return None
    offset = analysis.offset(path, pos)
    words = _line_words(parse, offset)
    if len(words) <= 1:
        if words and words[0].startswith("#"):
            return None
        return types.CompletionList(is_incomplete=False, items=keyword_items(parse.dialect))
    entity = ENTITIES.get(words[0])
    if entity is None or entity.keyword in ("#", "{", "}"):
        return None
    i = len(words) - 2  # the argument being typed
    arg = query.arg_slot(entity, i + 1, i)
    space = query.slot_space(entity, arg, i)
    if not space:
        return None
    kind = _KIND.get(space, types.CompletionItemKind.Reference)
    items = [
        types.CompletionItem(label=n, kind=kind, detail=f"{space} name")
        for n in names_before(analysis, space, path, offset)
    ]
    return types.CompletionList(is_incomplete=False, items=items)
