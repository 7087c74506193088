"""Re-parse only the lines an edit touched, and splice the result into the previous parse.

`reparse` parses a window of whole logical lines around the edit with the ordinary parser and
reuses every other node. The window starts at the entity before the edit (the parser reads a
line in the light of the entity before it: `0 0 0` after `v name =` is a missing `p`) and grows
forwards until it ends at a line boundary outside any block comment or continuation, so the
spliced result equals a fresh parse of the whole text.

Nodes after the window are the previous parse's own objects with their offsets and line
numbers moved in place: whatever holds a node (a definition, a checkpoint) follows the edit
without being rebuilt. The previous `ParseResult` must not be used afterwards.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass, field
from itertools import islice
from operator import attrgetter

from mgfe_lsp.diagnostics import Diagnostic, Edit, Fix
from mgfe_lsp.syntax.parser import Parser
from mgfe_lsp.syntax.tree import _WORD_RE, Kind, Node, ParseResult, blank_continuations

_START = attrgetter("start")
_CONT_ENDS = ("\\\n", "\\\r\n", "\\\r")


@dataclass(frozen=True, slots=True)
class TextEdit:
    """One edit in the coordinates of the text before it (code points, parse offsets)."""

    start: int
    end: int
    new_len: int
    #: Old offsets inside `[start, end)` that are still there: the edges of the words of
    #: re-parsed lines that kept their words (the edit only changed the blanks around them).
    inner: dict[int, int] | None = field(default=None, compare=False)

    @property
    def delta(self) -> int:
        return self.new_len - (self.end - self.start)

    def map(self, offset: int) -> int:
        """Where an offset of the old text is in the new one (inside the edit: its start)."""
        if offset < self.start:
            return offset
        if offset >= self.end:
            return offset + self.delta
        if self.inner is not None:
            return self.inner.get(offset, self.start)
        return self.start


@dataclass(frozen=True, slots=True)
class NodeEdit:
    """Old nodes `[first, stop)` were replaced by `count` new ones."""

    first: int
    stop: int
    count: int
    text: TextEdit

    def map(self, index: int) -> int | None:
        """The new index of old node boundary `index` (None: inside the replaced nodes)."""
        if index <= self.first:
            return index
        if index >= self.stop:
            return index + self.count - (self.stop - self.first)
        return None


def _node_index(nodes: list[Node], offset: int) -> int:
    return max(bisect.bisect_right(nodes, offset, key=_START) - 1, 0)


def _shift(d: Diagnostic, delta: int) -> Diagnostic:
    fix = d.fix
    if fix is not None:
        fix = Fix(fix.title, tuple(Edit(e.start + delta, e.end + delta, e.new_text)
                                   for e in fix.edits), fix.safe)  # fmt: skip
    return Diagnostic(d.rule, d.message, d.start + delta, d.end + delta, d.path, d.severity,
                      d.related, fix, d.chain, d.extra)  # fmt: skip


def reparse(
    parser: Parser, old: ParseResult, text: str, start: int, end: int, new_len: int
) -> tuple[ParseResult, NodeEdit] | None:
    """The parse of `text`, which is `old.text` with `[start, end)` replaced by `new_len`
    characters. None when the edit needs a whole parse (a byte order mark, CR line ends)."""
    nodes = old.nodes
    if old.bom or not nodes or "\r" in old.text or "\r" in text[start : start + new_len]:
        return None
    edit = TextEdit(start, end, new_len, {})
    inner = edit.inner
    assert inner is not None
    delta = edit.delta
    i = _node_index(nodes, start)
    # Context: the entity (or broken entity) before the edited line; it is re-read, not kept.
    ctx = i - 1
    while ctx >= 0 and nodes[ctx].kind not in (Kind.ENTITY, Kind.ERROR):
        ctx -= 1
    first = ctx + 1  # the first node that may change
    win_start = nodes[ctx].start if ctx >= 0 else 0
    keep_from = nodes[first].start if first < len(nodes) else len(old.text)
    # Through the first entity wholly after the edit: its text is unchanged, but it reads the
    # entity before it (which the edit may have changed) as its context.
    stop = _node_index(nodes, end) + 1
    n = len(nodes)
    while stop < n and nodes[stop - 1].start <= end or (
            stop < n and nodes[stop - 1].kind not in (Kind.ENTITY, Kind.ERROR)):  # fmt: skip
        stop += 1
    while True:
        old_end = nodes[stop - 1].end if stop > 0 else 0
        new_end = old_end + delta if stop < n else len(text)
        window = text[win_start:new_end]
        at_eof = stop >= n
        if at_eof or (window.endswith("\n") and not window.endswith(_CONT_ENDS)):
            part = parser.parse(window, path=old.path, dialect=old.dialect)
            last = part.nodes[-1] if part.nodes else None
            if at_eof or last is None or last.kind is not Kind.BLOCK_COMMENT or _closed(last):
                break
        stop = min(n, stop + max(stop - first, 8))  # grow the window geometrically
    # Window nodes from `first` on (the context entity keeps its old node).
    skip = keep_from - win_start
    base_line = nodes[ctx].line if ctx >= 0 else 0
    new_nodes = [nd for nd in part.nodes if nd.start >= skip]
    old_lines = sum(nd.nlines for nd in nodes[first:stop])
    # A replaced node that reads the same (same words where the new one starts, or where it
    # moved to) stays the same object, updated in place: whatever holds it (a definition in a
    # checkpoint) must not hold a node the document no longer has but that compares equal.
    moved: dict[tuple[int, tuple[str, ...]], Node] = {}
    stayed: dict[tuple[int, tuple[str, ...]], Node] = {}
    for od in nodes[first:stop]:
        # A line the edit removed whole did not move: its start maps to the edit's start,
        # where the line after it now begins, which must keep its own node.
        if not (start <= od.start and od.end <= end):
            moved.setdefault((edit.map(od.start), od.words), od)
        stayed.setdefault((od.start, od.words), od)
    for nd in new_nodes:
        nd.start += win_start
        nd.line += base_line
    reused: set[int] = set()
    # A line that moved is the same line first; a new line where an old one was, second.
    for table in (moved, stayed):
        for k, nd in enumerate(new_nodes):
            if id(nd) in reused:
                continue  # the first table gave this line its node
            found = table.get((nd.start, nd.words))
            if found is None or found.kind is not nd.kind or id(found) in reused or nd is found:
                continue
            od = found
            if any(x is od for x in new_nodes):
                continue
            reused.add(id(od))
            for (a, b), w in zip(_spans(od.start, od.text), nd.word_spans(), strict=False):
                inner[a], inner[b] = w.start, w.end
            inner[od.start], inner[od.end] = nd.start, nd.end
            od.start, od.text, od.line, od.nlines, od.shape = (nd.start, nd.text, nd.line,
                                                              nd.nlines, nd.shape)  # fmt: skip
            new_nodes[k] = od
    new_lines = sum(nd.nlines for nd in new_nodes)
    dline = new_lines - old_lines
    tail = islice(nodes, stop, None)  # moved in place, not copied
    # (Word spans a moved node keeps are at its old offsets: `Node.word_spans` knows.)
    if dline:
        for nd in tail:
            nd.start += delta
            nd.line += dline
    elif delta:
        for nd in tail:
            nd.start += delta
    # Syntax diagnostics: before the window kept, the window's own, after it moved.
    kept = [d for d in old.diagnostics if d.start < keep_from]
    kept += [_shift(d, win_start) for d in part.diagnostics if d.start >= skip]
    kept += [_shift(d, delta) if delta else d for d in old.diagnostics if d.start >= old_end]
    kept.sort(key=Diagnostic.sort_key)
    # Line starts are left to be computed when asked for (positions come from the nodes).
    spliced = nodes[:]  # one copy (two slices and a join copied the list twice)
    spliced[first:stop] = new_nodes
    result = ParseResult(text, spliced, kept, None, old.path,
                         old.dialect, False, old.undecodable or part.undecodable)  # fmt: skip
    return result, NodeEdit(first, stop, len(new_nodes), edit)


def _spans(start: int, text: str) -> list[tuple[int, int]]:
    return [(start + m.start(), start + m.end())
            for m in _WORD_RE.finditer(blank_continuations(text))]  # fmt: skip


def _closed(block: Node) -> bool:
    """A block comment node that ends with its `}` line (a `}` continuing the line before
    it, after a backslash, closes nothing)."""
    lines = blank_continuations(block.text).splitlines()
    while lines and not lines[-1].strip():
        lines.pop()
    return len(lines) > 1 and lines[-1].split()[:1] == ["}"]
