"""textDocument/selectionRange: word -> entity line -> the `o`/`xf` blocks around it, innermost
first -> the whole document."""

from __future__ import annotations

from lsprotocol import types

from mgfe_lsp.server.documents import Analysis
from mgfe_lsp.syntax.tree import Kind, ParseResult


def _blocks(parse: ParseResult, offset: int) -> list[tuple[int, int]]:
    """(start, end) of each `o`/`xf` block holding `offset`, innermost first."""
    stack: list[tuple[str, int]] = []
    out: list[tuple[int, int]] = []
    for node in parse.nodes:
        if node.kind is not Kind.ENTITY or node.words[0] not in ("o", "xf"):
            continue
        kw = node.words[0]
        if len(node.words) > 1:
            stack.append((kw, node.start))
        elif stack and stack[-1][0] == kw:
            _, start = stack.pop()
            if start <= offset < node.end:
                out.append((start, node.content_end()))
    out.extend((start, len(parse.text)) for _, start in reversed(stack) if start <= offset)
    out.sort(key=lambda se: se[1] - se[0])
    return out


def selection_ranges(
    analysis: Analysis, path: str, positions: list[types.Position]
) -> list[types.SelectionRange] | None:
    parse = analysis.parse(path)
    if parse is None:
        return None
    out = []
    for pos in positions:
        offset = analysis.offset(path, pos)
        spans: list[tuple[int, int]] = []
        node = parse.node_at(offset)
        if node is not None and node.kind in (Kind.ENTITY, Kind.ERROR):
            for w in node.word_spans():
                if w.start <= offset <= w.end:
                    spans.append((w.start, w.end))
                    break
        if node is not None and node.kind is not Kind.BLANK:
            spans.append((node.start, node.content_end()))
        spans.extend(_blocks(parse, offset))
        spans.append((0, len(parse.text)))
        sel: types.SelectionRange | None = None
        last: tuple[int, int] | None = None
        for start, end in reversed(spans):  # outermost first, each the parent of the next
            if (start, end) == last:
                continue
            sel = types.SelectionRange(range=analysis.range(path, start, end), parent=sel)
            last = (start, end)
        if sel is None:
            sel = types.SelectionRange(range=analysis.range(path, offset, offset))
        out.append(sel)
    return out
