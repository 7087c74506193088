"""The lossless syntax tree: a flat list of nodes that partition the text exactly.

Every byte of the input belongs to exactly one node (`Node.text`), so `ParseResult.to_text()`
is the input, byte for byte. A node is one logical line (an entity, a comment, a blank line)
or one block comment; entities keep their words, and word offsets are computed on demand.
"""

from __future__ import annotations

import bisect
import re
from collections.abc import Iterator
from dataclasses import dataclass, field
from enum import IntEnum

from mgfe_lsp.diagnostics import Diagnostic
from mgfe_lsp.syntax.grammar import Shape


class Kind(IntEnum):
    BLANK = 0
    COMMENT = 1
    BLOCK_COMMENT = 2
    ENTITY = 3
    #: An entity line that does not parse (unknown keyword or bad arguments).
    ERROR = 4


_WORD_RE = re.compile(r"[^ \t\n\r\f\v]+")
_CONT_RE = re.compile(r"\\(?:\r\n|\r|\n)")


def blank_continuations(text: str) -> str:
    """Replace each backslash-newline by blanks of the same length (offsets stay valid)."""
    return _CONT_RE.sub(lambda m: " " * len(m.group()), text) if "\\" in text else text


@dataclass(frozen=True, slots=True)
class Word:
    text: str
    start: int
    end: int


@dataclass(slots=True, eq=False)
class Node:
    kind: Kind
    #: Offset of the node's first character in the document text.
    start: int
    #: The node's exact text, line terminators included.
    text: str
    #: First physical line (0-based) and the number of physical lines it spans.
    line: int
    nlines: int
    #: Words of the logical line (keyword first), continuation backslashes removed.
    words: tuple[str, ...] = ()
    shape: Shape | None = None
    _spans: list[Word] | None = field(default=None, repr=False)

    @property
    def end(self) -> int:
        return self.start + len(self.text)

    @property
    def keyword(self) -> str:
        return self.words[0] if self.words else ""

    @property
    def args(self) -> tuple[str, ...]:
        return self.words[1:]

    @property
    def roles(self) -> tuple[str, ...]:
        return self.shape.roles if self.shape is not None else ()

    def word_spans(self) -> list[Word]:
        """Words with absolute offsets (computed on demand, once: most nodes never need them)."""
        if self._spans is None:
            base = self.start
            self._spans = [
                Word(m.group(), base + m.start(), base + m.end())
                for m in _WORD_RE.finditer(blank_continuations(self.text))
            ]
        return self._spans

    def content_end(self) -> int:
        """Offset just past the last non-terminator character."""
        return self.start + len(self.text.rstrip("\r\n"))


@dataclass(slots=True)
class ParseResult:
    """A parsed document: nodes, syntax diagnostics and a position index."""

    text: str
    nodes: list[Node]
    diagnostics: list[Diagnostic]
    line_starts: list[int]
    path: str = ""
    dialect: str = "mgf"
    #: A UTF-8 byte order mark was present (it is not part of `text`; offsets exclude it).
    bom: bool = False
    #: The input was bytes that were not all valid UTF-8 (kept as surrogate escapes).
    undecodable: bool = False
    _by_start: list[int] = field(default_factory=list, repr=False)

    def to_text(self) -> str:
        return ("\ufeff" if self.bom else "") + "".join(n.text for n in self.nodes)

    def to_bytes(self) -> bytes:
        return self.to_text().encode("utf-8", "surrogateescape")

    def entities(self) -> Iterator[Node]:
        # A list comprehension filters 100k nodes about twice as fast as a generator.
        entity = Kind.ENTITY
        return iter([n for n in self.nodes if n.kind is entity])

    def position(self, offset: int) -> tuple[int, int]:
        """0-based (line, column in code points) of an offset."""
        line = bisect.bisect_right(self.line_starts, offset) - 1
        return line, offset - self.line_starts[line]

    def offset(self, line: int, column: int) -> int:
        if line >= len(self.line_starts):
            return len(self.text)
        start = self.line_starts[line]
        end = self.line_starts[line + 1] if line + 1 < len(self.line_starts) else len(self.text)
        return min(start + column, end)

    def node_at(self, offset: int) -> Node | None:
        if not self._by_start:
            self._by_start = [n.start for n in self.nodes]
        i = bisect.bisect_right(self._by_start, offset) - 1
        return self.nodes[i] if 0 <= i < len(self.nodes) else None
