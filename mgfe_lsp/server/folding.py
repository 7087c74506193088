"""textDocument/foldingRange: `o` objects, `xf` blocks, block comments (MGFE `{ }`) and runs of
comment lines, context bodies (`m name =` and the field lines under it; not a vertex's one or
two) and entities continued over several lines."""

from __future__ import annotations

from lsprotocol import types

from mgfe_lsp.entities import ENTITIES
from mgfe_lsp.server.documents import Analysis
from mgfe_lsp.syntax.tree import Kind, Node

#: Field keywords of each context keyword (`p`, `n` for `v`; `rd`, `c`, ... for `m`).
_FIELDS: dict[str, frozenset[str]] = {}
for _kw, _e in ENTITIES.items():
    for _of in _e.field_of:
        _FIELDS.setdefault(_of, frozenset())
        _FIELDS[_of] = _FIELDS[_of] | {_kw}
# A material's body also sets the colour its components take (`c`, `cxy`, ...).
_FIELDS["m"] = _FIELDS.get("m", frozenset()) | {"c"} | _FIELDS.get("c", frozenset())

_COMMENT = types.FoldingRangeKind.Comment
_REGION = types.FoldingRangeKind.Region


def _last_line(node: Node) -> int:
    return node.line + node.nlines - 1


def folding_ranges(analysis: Analysis, path: str) -> list[types.FoldingRange] | None:
    parse = analysis.parse(path)
    if parse is None:
        return None
    out: list[types.FoldingRange] = []

    def fold(start: int, end: int, kind: str | None = None) -> None:
        if end > start:
            out.append(types.FoldingRange(start_line=start, end_line=end, kind=kind))

    stack: list[tuple[str, int]] = []  # open blocks: (keyword, first line)
    body: tuple[str, int, int] | None = None  # open context body: (keyword, first, last line)
    comments: tuple[int, int] | None = None  # a run of comment lines
    for node in parse.nodes:
        kind = node.kind
        if kind is Kind.COMMENT:
            comments = (comments[0] if comments else node.line, _last_line(node))
            continue
        if kind is Kind.BLANK:
            continue
        if comments is not None:
            fold(*comments, _COMMENT)
            comments = None
        if kind is Kind.BLOCK_COMMENT:
            fold(node.line, _last_line(node), _COMMENT)
            continue
        if kind is not Kind.ENTITY:
            continue
        if node.nlines > 1:
            fold(node.line, _last_line(node))
        words = node.roles or node.words  # the keyword and `=` without splitting the line
        kw = words[0]
        defines = len(words) >= 3 and words[2] == "="
        if body is not None and not defines and kw in _FIELDS.get(body[0], ()):
            body = (body[0], body[1], _last_line(node))
            continue
        if body is not None:
            fold(body[1], body[2])
            body = None
        if kw in ("o", "xf"):
            if len(words) > 1:
                stack.append((kw, node.line))
            elif stack and stack[-1][0] == kw:
                fold(stack.pop()[1], node.line - 1, _REGION)  # the closing line stays in view
        if kw in _FIELDS and kw != "v" and defines:
            body = (kw, node.line, _last_line(node))
    if comments is not None:
        fold(*comments, _COMMENT)
    if body is not None:
        fold(body[1], body[2])
    last = len(parse.line_starts) - 1
    for _, first in stack:  # left open: to the end of the file
        fold(first, last, _REGION)
    return out
