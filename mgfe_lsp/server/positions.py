"""Code-point offsets <-> LSP positions in the negotiated encoding (UTF-16 by default).

The core counts code points; LSP columns count UTF-16 code units unless the client negotiated
UTF-8 or UTF-32. Lines end at LF, CRLF or CR, as in both the parser and the LSP (pygls splits
with `str.splitlines`, which also breaks at form feeds, an MGF blank, so we keep our own).
"""

from __future__ import annotations

import bisect
import re
from operator import attrgetter

from lsprotocol import types

from mgfe_lsp.syntax.tree import ParseResult

_EOL = re.compile(r"\r\n|\r|\n")
UTF8, UTF16, UTF32 = "utf-8", "utf-16", "utf-32"


def line_starts(text: str) -> list[int]:
    return [0, *(m.end() for m in _EOL.finditer(text))]


def _units(s: str, encoding: str) -> int:
    if encoding == UTF32 or s.isascii():
        return len(s)
    if encoding == UTF8:
        return len(s.encode("utf-8", "surrogatepass"))
    return len(s) + sum(1 for ch in s if ord(ch) > 0xFFFF)


_POSITIONS: dict[tuple[int, int], types.Position] = {}


def _position(line: int, col: int) -> types.Position:
    """A shared `Position` (building one runs lsprotocol's validators: publishing a scene's
    diagnostics after every keystroke built thousands). Nothing mutates them."""
    key = (line, col)
    p = _POSITIONS.get(key)
    if p is None:
        if len(_POSITIONS) > 200_000:
            _POSITIONS.clear()
        p = _POSITIONS[key] = types.Position(line=line, character=col)
    return p


class LineIndex:
    """Positions in one text; built once per text version.

    An incremental parse does not compute line starts (a table of them costs a walk of the
    whole document per edit): given one, lines are found on its nodes, which know their first
    line and how many they span. Such a parse is of LF-only text (`reparse` re-parses CR
    text whole)."""

    __slots__ = ("text", "_starts", "nodes", "ascii", "encoding", "_last")

    def __init__(self, text: str, encoding: str = UTF16, starts: list[int] | None = None,
                 parse: ParseResult | None = None) -> None:  # fmt: skip
        self.text = text
        if starts is None and parse is not None:
            starts = parse.starts
        self.nodes = parse.nodes if starts is None and parse is not None else None
        self._starts = starts
        self.ascii = text.isascii()
        self.encoding = encoding
        #: The node index of the last lookup: a document's findings are looked up in order.
        self._last = 0

    @property
    def starts(self) -> list[int]:
        """Every line's start offset (a walk of the text when the index was built on nodes)."""
        if self._starts is None:
            self._starts = line_starts(self.text)
        return self._starts

    @property
    def nlines(self) -> int:
        nodes = self.nodes
        if nodes is None:
            return len(self.starts)
        if not nodes:
            return 1
        last = nodes[-1]
        return last.line + last.nlines + (1 if self.text.endswith("\n") else 0)

    def line_of(self, offset: int) -> tuple[int, int]:
        """The line holding `offset` (in `[0, len(text)]`) and the line's start offset."""
        nodes = self.nodes
        if nodes is None:
            starts = self.starts
            line = bisect.bisect_right(starts, offset) - 1
            return line, starts[line]
        i = self._last
        if not (i < len(nodes) and nodes[i].start <= offset < nodes[i].end):
            i = bisect.bisect_right(nodes, offset, key=_node_start) - 1
            if i < 0:
                return 0, 0
            self._last = i
        node = nodes[i]
        if node.nlines == 1 and offset < node.end:
            return node.line, node.start
        text = self.text
        k = text.count("\n", node.start, offset)
        if not k:
            return node.line, node.start
        return node.line + k, text.rfind("\n", node.start, offset) + 1

    def line_start(self, line: int) -> int | None:
        """The start offset of `line` (None: past the last line)."""
        nodes = self.nodes
        if nodes is None:
            starts = self.starts
            return starts[line] if 0 <= line < len(starts) else None
        if line < 0 or line >= self.nlines:
            return None
        i = bisect.bisect_right(nodes, line, key=_node_line) - 1
        if i < 0:
            return 0
        node = nodes[i]
        pos = node.start
        text = self.text
        for _ in range(line - node.line):  # a continued line or block comment, or the end
            nl = text.find("\n", pos)
            pos = nl + 1 if nl >= 0 else len(text)
        return pos

    def _line_end(self, line: int) -> int:
        """Offset of the line's end, its terminator excluded."""
        start = self.line_start(line)
        if start is None:
            return len(self.text)
        end = self.line_start(line + 1)
        if end is None:
            end = len(self.text)
        while end > start and self.text[end - 1] in "\r\n":
            end -= 1
        return end

    def position(self, offset: int) -> types.Position:
        offset = max(0, min(offset, len(self.text)))
        line, start = self.line_of(offset)
        col = offset - start
        if not self.ascii:
            col = _units(self.text[start:offset], self.encoding)
        return _position(line, col)

    def range(self, start: int, end: int) -> types.Range:
        return types.Range(start=self.position(start), end=self.position(max(start, end)))

    def offset(self, pos: types.Position) -> int:
        """The offset of a client position (clamped to the line, as the LSP asks)."""
        line = max(pos.line, 0)
        start = self.line_start(line)
        if start is None:
            return len(self.text)
        end = self._line_end(line)
        if self.ascii or self.encoding == UTF32:
            return min(start + pos.character, end)
        units = 0
        for i in range(start, end):
            if units >= pos.character:
                return i
            units += _units(self.text[i], self.encoding)
        return end


_node_start = attrgetter("start")
_node_line = attrgetter("line")


def apply_change(text: str, change: object, encoding: str, index: LineIndex | None = None) -> str:
    """The text after one `didChange` content change (whole document or a range); `index`, if
    given, must index `text` (it saves a scan of a large document)."""
    rng = getattr(change, "range", None)
    new: str = change.text  # type: ignore[attr-defined]
    if rng is None:
        return new
    if index is None or index.text is not text or index.encoding != encoding:
        index = LineIndex(text, encoding)
    start, end = index.offset(rng.start), index.offset(rng.end)
    return text[:start] + new + text[max(start, end) :]
