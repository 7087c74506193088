"""textDocument/completion: keywords of the file's dialect at a line start, and names defined so
far where an argument references a name space (vertices after `f`, materials after `m`, ...)."""

from __future__ import annotations

import os
import re

from lsprotocol import types

from mgfe_lsp.entities import ENTITIES
from mgfe_lsp.server import hover, names, query
from mgfe_lsp.server.documents import Analysis
from mgfe_lsp.server.positions import UTF32, LineIndex
from mgfe_lsp.syntax.tree import Kind, ParseResult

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


def line_words(parse: ParseResult, offset: int) -> list[str]:
    """Words of the logical line up to the cursor (`\\` continuations followed back), the
    word being typed last ("" right after a blank)."""
    index = LineIndex(parse.text, UTF32, parse=parse)
    text = parse.text
    line, start = index.line_of(offset)
    head = text[start:offset]
    while line > 0:
        before = index.line_start(line - 1) or 0
        prev = text[before:start].rstrip("\r\n")
        if not prev.endswith("\\"):
            break
        head = prev[:-1] + " " + head
        line, start = line - 1, before
    return _BLANKS.split(head.lstrip(" \t\f\v"))


#: Name items offered at once; the client asks again as the user types (`isIncomplete`).
MAX_ITEMS = 200


def name_items(analysis: Analysis, space: str, path: str, offset: int, prefix: str
               ) -> tuple[list[types.CompletionItem], bool]:  # fmt: skip
    """Names of `space` in force at the cursor, the most recently defined first."""
    result = analysis.check_for(path)
    if result is None:
        return [], False
    ix = names.best(analysis, result, path)
    if space == names.OBJECT:  # a channel may name an object opened anywhere in the scene
        sites = [ix.sites[i] for i in ix.by_space.get(space, ())]
    else:
        parse = names.query_parse(analysis, path)
        node = parse.node_at(offset) if parse is not None else None
        # The line being typed does not count: `m a = |` must not offer `a` as its template.
        # One more than is shown: it says whether the list is complete.
        sites = (ix.in_scope(space, parse, node.start, MAX_ITEMS + 1, prefix)
                 if parse and node else [])  # fmt: skip
    sites = [s for s in sites if s.name.startswith(prefix)]
    kind = _KIND.get(space, types.CompletionItemKind.Reference)
    items = [
        types.CompletionItem(
            label=s.name,
            kind=kind,
            detail=f"{space}, {hover.where(s.path, s.node.line, path)}",
            sort_text=f"{rank:06d}",
        )
        for rank, s in enumerate(sites[:MAX_ITEMS])
    ]
    return items, len(sites) > MAX_ITEMS


#: File kinds each path argument names.
_SUFFIXES = {
    "i": (".mgf", ".mgfe"),
    "ies": (".ies",),
    "ktgridfile": (".grd",),
    "albedogridfile": (".grd",),
}
_NOT_TEXTURE = (".mgf", ".mgfe", ".ies", ".grd", ".toml")
MAX_FILES = 500


def path_items(analysis: Analysis, path: str, keyword: str, typed: str, offset: int
               ) -> list[types.CompletionItem]:  # fmt: skip
    """Files and folders next to `path` (or in the folder typed so far) for a path argument."""
    folder, _, segment = typed.replace("\\", "/").rpartition("/")
    base = os.path.join(os.path.dirname(path), folder)
    rng = analysis.range(path, offset - len(segment), offset)
    want = _SUFFIXES.get(keyword)
    items: list[types.CompletionItem] = []
    try:
        with os.scandir(base) as it:
            for e in it:
                if len(items) >= MAX_FILES:
                    break
                if e.name.startswith(".") or not e.name.startswith(segment):
                    continue
                if e.is_dir():
                    label, kind = e.name + "/", types.CompletionItemKind.Folder
                elif e.name.endswith(want) if want else not e.name.endswith(_NOT_TEXTURE):
                    if os.path.join(base, e.name) == path:
                        continue  # a file does not include itself
                    label, kind = e.name, types.CompletionItemKind.File
                else:
                    continue
                edit = types.TextEdit(range=rng, new_text=label)
                items.append(types.CompletionItem(label=label, kind=kind, text_edit=edit))
    except OSError:
        return []
    items.sort(key=lambda i: (i.kind != types.CompletionItemKind.File, i.label))
    return items


def _cvs_space(parse: ParseResult, offset: int) -> str:
    """`cvs` lists pv keyframes in a pcurve and cv points in a curve: the closer one above."""
    node = parse.node_at(offset)
    i = parse.nodes.index(node) if node is not None else len(parse.nodes)
    for n in reversed(parse.nodes[max(0, i - 5_000) : i]):
        if n.kind is Kind.ENTITY and n.words[0] in ("curve", "pcurve"):
            return "pv" if n.words[0] == "pcurve" else "cv"
    return "cv"


def complete(analysis: Analysis, path: str, pos: types.Position) -> types.CompletionList | None:
    parse = analysis.parse(path)
    if parse is None:
        return None
    offset = analysis.offset(path, pos)
    words = line_words(parse, offset)
    if len(words) <= 1:
        if words and words[0].startswith("#"):
            return None
        return types.CompletionList(is_incomplete=False, items=keyword_items(parse.dialect))
    entity = ENTITIES.get(words[0])
    if entity is None or entity.keyword in ("#", "{", "}"):
        return None
    i = len(words) - 2  # the argument being typed
    arg = query.arg_slot(entity, i + 1, i)
    if arg is not None and arg.kind == "path":
        items = path_items(analysis, path, entity.keyword, words[-1], offset)
        return types.CompletionList(is_incomplete=False, items=items)
    space = query.slot_space(entity, arg, i)
    if entity.keyword == "cvs":
        space = _cvs_space(parse, offset)
    if not space:
        return None
    items, incomplete = name_items(analysis, space, path, offset, words[-1])
    return types.CompletionList(is_incomplete=incomplete, items=items)
