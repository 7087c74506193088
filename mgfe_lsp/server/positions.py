"""Code-point offsets <-> LSP positions in the negotiated encoding (UTF-16 by default).

The core counts code points; LSP columns count UTF-16 code units unless the client negotiated
UTF-8 or UTF-32. Lines end at LF, CRLF or CR, as in both the parser and the LSP (pygls splits
with `str.splitlines`, which also breaks at form feeds, an MGF blank, so we keep our own).
"""

from __future__ import annotations

import bisect
import re

from lsprotocol import types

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
    """Positions in one text; built once per text version (cheap for ASCII text)."""

    __slots__ = ("text", "starts", "ascii", "encoding")

    def __init__(self, text: str, encoding: str = UTF16, starts: list[int] | None = None) -> None:
        self.text = text
        self.starts = starts if starts is not None else line_starts(text)
        self.ascii = text.isascii()
        self.encoding = encoding

    def _line_end(self, line: int) -> int:
        """Offset of the line's end, its terminator excluded."""
        end = self.starts[line + 1] if line + 1 < len(self.starts) else len(self.text)
        while end > self.starts[line] and self.text[end - 1] in "\r\n":
            end -= 1
        return end

    def position(self, offset: int) -> types.Position:
        offset = max(0, min(offset, len(self.text)))
        line = bisect.bisect_right(self.starts, offset) - 1
        start = self.starts[line]
        col = offset - start
        if not self.ascii:
            col = _units(self.text[start:offset], self.encoding)
        return _position(line, col)

    def range(self, start: int, end: int) -> types.Range:
        return types.Range(start=self.position(start), end=self.position(max(start, end)))

    def offset(self, pos: types.Position) -> int:
        """The offset of a client position (clamped to the line, as the LSP asks)."""
        if pos.line >= len(self.starts):
            return len(self.text)
        start = self.starts[max(pos.line, 0)]
        end = self._line_end(max(pos.line, 0))
        if self.ascii or self.encoding == UTF32:
            return min(start + pos.character, end)
        units = 0
        for i in range(start, end):
            if units >= pos.character:
                return i
            units += _units(self.text[i], self.encoding)
        return end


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
