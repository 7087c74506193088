"""mgfe-fmt: a formatter that never changes what a scene means.

`format_text` formats a whole document, `format_range` only the logical lines a range touches,
and `format_edits` returns the same result as minimal edits for the language server. All three
refuse text with syntax errors (`SyntaxErrorsFound`) unless `force` is set, and verify the result
against the input (`UnsafeFormatError`); catch `FormatError` to handle both.
"""

from __future__ import annotations

import bisect
import re

from mgfe_lsp.diagnostics import Edit
from mgfe_lsp.fmt.engine import Rendered, check, render
from mgfe_lsp.fmt.options import FormatOptions
from mgfe_lsp.fmt.safety import FormatError, SyntaxErrorsFound, UnsafeFormatError
from mgfe_lsp.syntax.parser import parse
from mgfe_lsp.syntax.tree import ParseResult

__all__ = [
    "Edit",
    "FormatError",
    "FormatOptions",
    "SyntaxErrorsFound",
    "UnsafeFormatError",
    "format_edits",
    "format_range",
    "format_text",
    "node_span",
]


def _parse(text: str, path: str, dialect: str | None) -> ParseResult:
    return parse(text, path=path, dialect=dialect)


def format_text(
    text: str, options: FormatOptions | None = None, *, path: str = "", dialect: str | None = None
) -> str:
    """The formatted document. `path` (or `dialect`) decides MGF or MGFE as for the parser."""
    options = options or FormatOptions()
    rendered = render(_parse(text, path, dialect), options)
    return check(rendered, options)


def node_span(result: ParseResult, start: int, end: int) -> tuple[int, int]:
    """Node indices (end excluded) of the logical lines that offsets [start, end) touch."""
    starts = [n.start for n in result.nodes]
    if not starts:
        return 0, 0
    lo = max(bisect.bisect_right(starts, start) - 1, 0)
    hi = max(bisect.bisect_left(starts, end), lo + 1)
    return lo, min(hi, len(starts))


def _range_render(
    text: str, start: int, end: int, options: FormatOptions, path: str, dialect: str | None
) -> Rendered:
    result = _parse(text, path, dialect)
    b = 1 if result.bom else 0  # offsets below count the BOM; the tree's do not
    start, end = max(start - b, 0), max(end - b, 0)
    if end < start:
        start, end = end, start
    return render(result, options, span=node_span(result, start, end))


def format_range(
    text: str,
    start_offset: int,
    end_offset: int,
    options: FormatOptions | None = None,
    *,
    path: str = "",
    dialect: str | None = None,
) -> str:
    """The document with only the logical lines touching [start_offset, end_offset) formatted.

    Syntax errors outside those lines do not block range formatting.
    """
    options = options or FormatOptions()
    rendered = _range_render(text, start_offset, end_offset, options, path, dialect)
    return check(rendered, options)


def format_edits(
    text: str,
    options: FormatOptions | None = None,
    range: tuple[int, int] | None = None,  # noqa: A002 - the LSP's name for it
    *,
    path: str = "",
    dialect: str | None = None,
) -> list[Edit]:
    """Minimal, non-overlapping edits (code-point offsets into `text`, in order)."""
    options = options or FormatOptions()
    if range is None:
        rendered = render(_parse(text, path, dialect), options)
    else:
        rendered = _range_render(text, range[0], range[1], options, path, dialect)
    check(rendered, options)
    base = len(rendered.prefix)
    edits: list[Edit] = []
    for node, piece in zip(rendered.result.nodes, rendered.pieces, strict=True):
        if piece != node.text:
            edits.extend(_line_edits(node.text, piece, base + node.start))
    return edits


# Blanks, line ends and continuations: all the formatter changes besides respelled numbers.
_GAP = re.compile(r"(?:[ \t\f\v\r\n]|\\(?:\r\n|\r|\n))+")


def _tokens(s: str) -> list[str]:
    """Blank runs and words, alternating: blanks, word, blanks, ..., blanks (the first and
    last blank run may be empty)."""
    out: list[str] = []
    pos = 0
    for m in _GAP.finditer(s):
        if m.start() > 0:
            if not out:
                out.append("")
            out.append(s[pos : m.start()])
        out.append(m.group())
        pos = m.end()
    if pos < len(s):
        if not out:
            out.append("")
        out += [s[pos:], ""]
    return out or [""]


def _line_edits(old: str, new: str, offset: int) -> list[Edit]:
    """Edits turning one node's text into its piece: per blank run or word when both split
    alike (so cursors and markers on unchanged words stay put), else one trimmed edit."""
    a, b = _tokens(old), _tokens(new)
    if len(a) == len(b):
        edits = []
        pos = offset
        for x, y in zip(a, b, strict=True):
            if x != y:
                edits.append(Edit(pos, pos + len(x), y))
            pos += len(x)
        return edits
    p = 0
    m = min(len(old), len(new))
    while p < m and old[p] == new[p]:
        p += 1
    s = 0
    while s < m - p and old[-1 - s] == new[-1 - s]:
        s += 1
    return [Edit(offset + p, offset + len(old) - s, new[p : len(new) - s])]
