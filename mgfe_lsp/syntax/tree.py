"""The lossless syntax tree: a flat list of nodes that partition the text exactly.

Every byte of the input belongs to exactly one node (`Node.text`), so `ParseResult.to_text()`
is the input, byte for byte. A node is one logical line (an entity, a comment, a blank line)
or one block comment; entities keep their words, and word offsets are computed on demand.
"""

from __future__ import annotations

import bisect
import re
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from enum import IntEnum
from operator import attrgetter

from mgfe_lsp.diagnostics import Diagnostic
from mgfe_lsp.syntax.grammar import Shape
from mgfe_lsp.util import to_bytes

_node_start = attrgetter("start")


class Kind(IntEnum):
    BLANK = 0
    COMMENT = 1
    BLOCK_COMMENT = 2
    ENTITY = 3
    #: An entity line that does not parse (unknown keyword or bad arguments).
    ERROR = 4


_WORD_RE = re.compile(r"[^ \t\n\r\f\v]+")
_CONT_RE = re.compile(r"\\(?:\r\n|\r|\n)")
_EOL_RE = re.compile(r"\r\n|\r|\n")


def blank_continuations(text: str) -> str:
    """Replace each backslash-newline by blanks of the same length (offsets stay valid)."""
    return _CONT_RE.sub(lambda m: " " * len(m.group()), text) if "\\" in text else text


@dataclass(frozen=True, slots=True)
class Word:
    text: str
    start: int
    end: int


#: Characters that Python's `str.split` treats as blanks but mgflib does not (or NUL, or
#: undecodable bytes): a line with one is split on mgflib's blanks only.
_ODD = re.compile(
    "[\x00\x1c-\x1f\x85\xa0\u1680\u2000-\u200a\u2028\u2029\u202f\u205f\u3000\ud800-\udfff]"
)


def split_words(logical: str) -> list[str]:
    """mgflib's word split of one logical line (continuations count as blanks)."""
    body = blank_continuations(logical)
    if _ODD.search(body):
        return _WORD_RE.findall(body)
    return body.split()


#: `Node._words` of a line whose words are its text's `str.split()`: the parser saw one physical
#: line without backslashes or odd characters, so a read needs neither check (and stores nothing).
PLAIN_WORDS: tuple[str, ...] = tuple(["<plain>"])

#: The node whose words were asked for last, and its words. A check reads one entity's
#: words several times in a row, and one entry is enough to split each line once (nothing is
#: kept per node: a document's words would cost more memory than its text).
_NO_WORDS: tuple[object, tuple[str, ...]] = (None, ())
_last_words = _NO_WORDS


class _Spans(list[Word]):
    """A node's word spans, kept in `Node._words`, as computed when the node started at `base`:
    a node moved in place since (the lines after an edit) has other offsets, and the list is
    then stale without anyone visiting the node to say so."""

    __slots__ = ("base",)

    def __init__(self, words: Iterable[Word], base: int) -> None:
        super().__init__(words)
        self.base = base


class Node:
    """One logical line (or block comment) of a document: a compact view of its source.

    A node keeps its kind, offsets and verdict, and a reference to the document text it is a
    slice of; its text and words are computed when asked for, not stored, so a parsed file
    costs a small record per line instead of a copy of every line and word. Word offsets
    (`word_spans`) are computed once, on demand.
    """

    # One node per line of every document: each slot costs 8 bytes a line. `_words` is None
    # (the words are the text's), `PLAIN_WORDS`, a tuple (words given explicitly: block
    # comments keep their first line's) or `_Spans` (the text's word spans, once computed).
    __slots__ = ("kind", "start", "line", "nlines", "shape", "_src", "_lo", "_hi", "_words")

    def __init__(
        self,
        kind: Kind,
        start: int,
        text: str,
        line: int,
        nlines: int,
        words: tuple[str, ...] | None = None,
        shape: Shape | None = None,
    ) -> None:
        self.kind = kind
        #: Offset of the node's first character in the document text.
        self.start = start
        #: First physical line (0-based) and the number of physical lines it spans.
        self.line = line
        self.nlines = nlines
        self.shape = shape
        self._src = text
        self._lo = 0
        self._hi = len(text)
        self._words: tuple[str, ...] | _Spans | None = words

    @classmethod
    def view(
        cls, kind: Kind, start: int, end: int, source: str, line: int, nlines: int,
        shape: Shape | None = None, plain: bool = False,
    ) -> Node:  # fmt: skip
        """The node for `source[start:end]` (the document text itself, not a copy); `plain`:
        its words are the text's `str.split()` (see `PLAIN_WORDS`)."""
        node = cls.__new__(cls)
        node.kind, node.start, node.line, node.nlines, node.shape = kind, start, line, nlines, shape
        node._src, node._lo, node._hi = source, start, end
        node._words = PLAIN_WORDS if plain else None
        return node

    def __repr__(self) -> str:
        return (
            f"Node(kind={self.kind!r}, start={self.start}, text={self.text!r}, "
            f"line={self.line}, nlines={self.nlines}, words={self.words!r})"
        )

    @property
    def text(self) -> str:
        """The node's exact text, line terminators included."""
        return self._src[self._lo : self._hi]

    @text.setter
    def text(self, value: str) -> None:
        self._src, self._lo, self._hi = value, 0, len(value)
        if self._words is PLAIN_WORDS:
            self._words = None  # the new text may need the careful split
        self._forget()

    def _extend(self, n: int) -> None:
        """Take in the next `n` characters of the source (a block comment's next line)."""
        self._hi += n
        self._forget()

    def _forget(self) -> None:
        global _last_words
        if type(self._words) is _Spans:
            self._words = None
        if _last_words[0] is self:
            _last_words = _NO_WORDS

    @property
    def words(self) -> tuple[str, ...]:
        """Words of the logical line (keyword first), continuation backslashes removed."""
        global _last_words
        given = self._words
        if given is not PLAIN_WORDS and type(given) is tuple:  # (most lines are plain)
            return given
        last = _last_words
        if last[0] is self:
            return last[1]
        if given is PLAIN_WORDS:
            words = tuple(self._src[self._lo : self._hi].split())
        elif self.kind is Kind.BLANK:
            return ()
        else:
            words = tuple(split_words(self.text))
        _last_words = (self, words)
        return words

    @property
    def end(self) -> int:
        return self.start + (self._hi - self._lo)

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
        """Words with absolute offsets (computed on demand, once: most nodes never need them;
        a node with words given explicitly, a rare one, computes them each time)."""
        kept = self._words
        base = self.start
        if type(kept) is _Spans:
            if kept.base == base:
                return kept
        elif kept is not None and kept is not PLAIN_WORDS:
            return self._spans()  # words given: no room to keep the spans
        spans = self._words = self._spans()  # the words: then the careful split's, the same
        return spans

    def _spans(self) -> _Spans:
        base = self.start
        return _Spans(
            (
                Word(m.group(), base + m.start(), base + m.end())
                for m in _WORD_RE.finditer(blank_continuations(self.text))
            ),
            base,
        )

    def word_span(self, index: int) -> Word:
        """Word `index` with absolute offsets, without keeping the others: a scene of a million
        vertex names asks for one word of each, and the full lists cost more than the nodes."""
        kept = self._words
        if type(kept) is _Spans and kept.base == self.start:
            return kept[index]
        base = self.start
        for i, m in enumerate(_WORD_RE.finditer(blank_continuations(self.text))):
            if i == index:
                return Word(m.group(), base + m.start(), base + m.end())
        raise IndexError(index)

    def content_end(self) -> int:
        """Offset just past the last non-terminator character."""
        # Without a copy of the text (every primitive asks for its entity's).
        src, lo, hi = self._src, self._lo, self._hi
        while hi > lo and src[hi - 1] in "\r\n":
            hi -= 1
        return self.start + (hi - lo)


@dataclass(slots=True)
class ParseResult:
    """A parsed document: nodes, syntax diagnostics and a position index."""

    text: str
    nodes: list[Node]
    diagnostics: list[Diagnostic]
    #: Start offset of every physical line, or None until `line_starts` is first read (an
    #: incremental parse leaves it: moving every later line's start costs more than the edit).
    starts: list[int] | None
    path: str = ""
    dialect: str = "mgf"
    #: A UTF-8 byte order mark was present (it is not part of `text`; offsets exclude it).
    bom: bool = False
    #: The input was bytes that were not all valid UTF-8 (kept as surrogate escapes).
    undecodable: bool = False

    @property
    def line_starts(self) -> list[int]:
        starts = self.starts
        if starts is None:
            starts = self.starts = [0, *(m.end() for m in _EOL_RE.finditer(self.text))]
        return starts

    def to_text(self) -> str:
        return ("\ufeff" if self.bom else "") + "".join(n.text for n in self.nodes)

    def to_bytes(self) -> bytes:
        return to_bytes(self.to_text())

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
        # On the nodes themselves: an incremental parse is new after every keystroke, and a
        # table of starts would cost a walk of all its nodes each time.
        i = bisect.bisect_right(self.nodes, offset, key=_node_start) - 1
        return self.nodes[i] if 0 <= i < len(self.nodes) else None
