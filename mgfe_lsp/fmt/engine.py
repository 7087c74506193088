"""The formatting engine: lay out and render a parsed document node by node, then check it.

Every node of the lossless tree gets a replacement text (a "piece"); nodes the formatter must
not touch (malformed lines under `force`, `fmt: off` regions, block comments, nodes outside a
requested range) keep their text byte for byte. Joining the pieces gives the result, and the
pieces give minimal edits for free.
"""

from __future__ import annotations

import bisect
import re
from dataclasses import dataclass

from mgfe_lsp.diagnostics import Diagnostic, Severity
from mgfe_lsp.entities import MGFLIB_MAX_LINE_BYTES
from mgfe_lsp.fmt.layout import levels
from mgfe_lsp.fmt.numbers import normalize_number
from mgfe_lsp.fmt.options import FormatOptions
from mgfe_lsp.fmt.safety import SyntaxErrorsFound, assert_equivalent, assert_same_for_mgflib
from mgfe_lsp.rules import portability as portability_rules
from mgfe_lsp.syntax.parser import parse, physical_lines
from mgfe_lsp.syntax.tree import Kind, Node, ParseResult
from mgfe_lsp.util import to_bytes

_BLANKS = " \t\f\v"
#: Leading blanks and blank-only continuation lines before a comment's `#`.
_LEAD = re.compile(r"(?:[ \t\f\v]|\\(?:\r\n|\r|\n))*")
_FMT_OFF = ("#", "mgfe:", "fmt:", "off")
_FMT_ON = ("#", "mgfe:", "fmt:", "on")
_NUMBER_ROLES = frozenset({"NUMBER", "INT"})
_FLAG_GROUPED = frozenset({"xf", "i", "ies"})


def dominant_eol(text: str) -> str:
    """The most frequent line terminator (ties prefer LF, then CRLF); LF for none."""
    crlf = text.count("\r\n")
    cr = text.count("\r") - crlf
    lf = text.count("\n") - crlf
    best = max(lf, crlf, cr)
    if best == 0 or lf == best:
        return "\n"
    return "\r\n" if crlf == best else "\r"


def syntax_errors(result: ParseResult) -> list[Diagnostic]:
    return [d for d in result.diagnostics if d.effective_severity >= Severity.ERROR]


def malformed(result: ParseResult, diagnostics: list[Diagnostic]) -> set[int]:
    """Indices of ERROR nodes and of nodes an error diagnostic points into."""
    bad = {i for i, n in enumerate(result.nodes) if n.kind is Kind.ERROR}
    starts = [n.start for n in result.nodes]
    for d in diagnostics:
        lo = max(bisect.bisect_right(starts, d.start) - 1, 0)
        hi = max(bisect.bisect_right(starts, max(d.start, d.end - 1)) - 1, lo)
        bad.update(range(lo, min(hi + 1, len(starts))))
    return bad


def fmt_off_nodes(nodes: list[Node]) -> set[int]:
    """Nodes from `# mgfe: fmt: off` through the next `# mgfe: fmt: on` (or the end)."""
    out: set[int] = set()
    off = False
    for i, n in enumerate(nodes):
        if n.kind is Kind.COMMENT:
            if not off and n.words == _FMT_OFF:
                off = True
            elif off and n.words == _FMT_ON:
                out.add(i)
                off = False
                continue
        if off:
            out.add(i)
    return out


def strip_comment_lead(text: str) -> str:
    m = _LEAD.match(text)
    return text[m.end() :] if m else text


@dataclass(slots=True)
class Rendered:
    result: ParseResult
    pieces: list[str]
    prefix: str  # the byte order mark, if any

    @property
    def text(self) -> str:
        return self.prefix + "".join(self.pieces)


class _Renderer:
    def __init__(self, options: FormatOptions, eol: str) -> None:
        self.o = options
        self.eol = eol
        self.unit = options.indent_unit
        self.cols = options.indent_columns
        # mgflib joins a line only after `\` + LF: CRLF and CR files never get new ones.
        self.wrap = eol == "\n"

    def comment(self, node: Node, level: int) -> str:
        lines = physical_lines(strip_comment_lead(node.text))
        last = len(lines) - 1
        out = [self.unit * level]
        for j, ln in enumerate(lines):
            body = ln.rstrip("\r\n")
            if j == last:
                body = _guard(body.rstrip(_BLANKS))
            out.append(body + self.eol)
        return "".join(out)

    def entity(self, node: Node, level: int) -> str:
        words = node.words
        if self.o.normalize_numbers:
            words = (
                tuple(
                    normalize_number(w) if r in _NUMBER_ROLES else w
                    for w, r in zip(words, node.roles, strict=False)
                )
                + words[len(node.roles) :]
            )
        indent = self.unit * level
        flat = " ".join(words)
        col0 = level * self.cols
        if not self.wrap or len(words) <= 2 or col0 + len(flat) <= self.o.width:
            piece = indent + _guard(flat) + self.eol
        else:
            piece = self._wrapped(words, node.roles, indent, col0)
        if len(piece) * 4 >= MGFLIB_MAX_LINE_BYTES and _nbytes(piece) >= MGFLIB_MAX_LINE_BYTES:
            # Never push a line over mgflib's limit that was under it: unwrap, else leave it.
            if _nbytes(node.text) < MGFLIB_MAX_LINE_BYTES:
                piece = indent + _guard(flat) + self.eol
                if _nbytes(piece) >= MGFLIB_MAX_LINE_BYTES:
                    piece = node.text
        return piece

    def _wrapped(
        self, words: tuple[str, ...], roles: tuple[str, ...], indent: str, col0: int
    ) -> str:
        kw = words[0]
        groups = _units(words, roles)
        hang = indent + " " * (len(kw) + 1)
        hang_cols = col0 + len(kw) + 1
        width = self.o.width
        lines: list[str] = []
        cur = [kw, groups[0]]
        cur_cols = col0 + len(kw) + 1 + len(groups[0])
        for k in range(1, len(groups)):
            g = groups[k]
            room = 2 if k + 1 < len(groups) else 0  # the " \" of a line that continues
            if cur_cols + 1 + len(g) + room <= width:
                cur.append(g)
                cur_cols += 1 + len(g)
            else:
                lines.append(" ".join(cur))
                cur = [g]
                cur_cols = hang_cols + len(g)
        lines.append(" ".join(cur))
        cont = " \\" + self.eol
        return indent + (cont + hang).join(lines[:-1]) + cont + hang + _guard(lines[-1]) + self.eol

    def blank(self) -> str:
        return self.eol


def _guard(body: str) -> str:
    """A line that must not continue cannot end with a backslash: keep a blank after it."""
    return body + " " if body.endswith("\\") else body


def _nbytes(s: str) -> int:
    return len(to_bytes(s))


def _units(words: tuple[str, ...], roles: tuple[str, ...]) -> list[str]:
    """Arguments that stay together on one line when wrapping (cmix pairs, xf flag groups)."""
    kw, args = words[0], words[1:]
    if kw == "cmix":
        return [" ".join(args[k : k + 2]) for k in range(0, len(args), 2)]
    if kw in _FLAG_GROUPED:
        out: list[list[str]] = []
        flag_open = False
        for w, r in zip(args, roles[1:], strict=False):
            is_flag = r.startswith("-") and r == w
            if is_flag or not flag_open:
                out.append([w])
                flag_open = is_flag
            else:
                out[-1].append(w)
        return [" ".join(g) for g in out]
    return list(args)


def render(
    result: ParseResult, options: FormatOptions, *, span: tuple[int, int] | None = None
) -> Rendered:
    """Pieces for every node. `span` (node indices, end excluded) limits what is touched.

    Raises `SyntaxErrorsFound` when a node to be formatted is malformed and `force` is off.
    """
    nodes = result.nodes
    lo, hi = span if span is not None else (0, len(nodes))
    errors = syntax_errors(result)
    keep = malformed(result, errors) if errors or result.undecodable else set()
    if span is not None:
        errors = [d for d in errors if any(lo <= i < hi for i in malformed(result, [d]))]
        keep_in = {i for i in keep if lo <= i < hi}
    else:
        keep_in = keep
    if (errors or keep_in) and not options.force:
        raise SyntaxErrorsFound(errors, result)
    keep |= fmt_off_nodes(nodes)
    # mgfe joins `\` + CRLF, mgflib does not: rewrapping would decide between the two readings.
    keep |= malformed(result, portability_rules.crlf_continuations(result.diagnostics))
    keep |= two_readings(nodes, result.text)
    for i, n in enumerate(nodes):
        if i and n.text.startswith("\ufeff"):
            # A byte order mark inside the file: the lines before it stay, or dropping a blank
            # line would make it the file's own mark, which both readers then skip.
            keep.update(range(i))
            break
    # A comment that is only `#\` continued into the end of the file: the blank that keeps any
    # other line from continuing would make `#\` one word, which neither reader takes for a
    # comment. Such a line stays as written.
    keep.update(
        i
        for i, n in enumerate(nodes)
        if n.kind is Kind.COMMENT and strip_comment_lead(n.text).rstrip("\r\n" + _BLANKS) == "#\\"
    )
    if result.bom and nodes and not nodes[0].text[:1].strip():
        # mgflib reads the byte order mark as a word of the first line: the blanks after it
        # decide whether it sticks to the keyword, so that line stays as written.
        keep.add(0)
    lv = levels(nodes)
    # The dominant ending among the lines that get formatted: verbatim lines keep theirs, and
    # counting them could flip the choice on the next run.
    sample = "".join(
        n.text for i, n in enumerate(nodes) if i not in keep and n.kind is not Kind.BLOCK_COMMENT
    )
    eol = dominant_eol(sample if "\n" in sample or "\r" in sample else result.text)
    if eol != "\n":  # a `\`+LF continuation in a comment would get this ending
        keep |= {i for i, n in enumerate(nodes) if n.kind is Kind.COMMENT and "\\\n" in n.text}
    r = _Renderer(options, eol)
    pieces: list[str] = []
    formatted: list[bool] = []
    run: list[int] = []  # the current run of formattable blank lines
    cap = options.max_blank_lines

    def flush(at_end: bool) -> None:
        at_start = bool(run) and run[0] == 0
        allowed = 0 if at_start or at_end else cap
        for n_, idx in enumerate(run):
            pieces[idx] = r.blank() if n_ < allowed else ""
        run.clear()

    for i, node in enumerate(nodes):
        text = node.text
        if i < lo or i >= hi or i in keep or node.kind is Kind.BLOCK_COMMENT:
            if run:
                flush(False)
            pieces.append(text)
            formatted.append(False)
            continue
        formatted.append(True)
        kind = node.kind
        if kind is Kind.BLANK:
            run.append(i)
            pieces.append("")
            continue
        if run:
            flush(False)
        if kind is Kind.ENTITY:
            pieces.append(r.entity(node, lv[i]))
        elif kind is Kind.COMMENT:
            pieces.append(r.comment(node, lv[i]))
        else:  # pragma: no cover - ERROR nodes are always kept
            pieces.append(text)
    if run:
        flush(True)
    if _BARE_CR.search(result.text) and "\n" in result.text and not any("\n" in p for p in pieces):
        # Dropping the last LF would turn a mixed file into a CR-only one, which the next run
        # reads differently: keep the blank lines that hold it, so formatting stays idempotent.
        for i, node in enumerate(nodes):
            if node.kind is Kind.BLANK and formatted[i]:
                pieces[i] = node.text
    _unmerge(pieces, formatted)
    return Rendered(result, pieces, "\ufeff" if result.bom else "")


_BARE_CR = re.compile(r"\r(?!\n)")


def two_readings(nodes: list[Node], text: str) -> set[int]:
    r"""Nodes that mgfe and mgflib read differently, whose deciding bytes must stay as they are.

    mgfe ends a line at LF, CRLF or CR; mgflib only at LF, and it continues a line only after
    `\`+LF. A `\`+CR or `\`+CRLF continuation is kept (mgflib reads the backslash as a
    word: `rs\<CR>.6`). In a file that mixes bare CRs with LFs, a line holding a bare CR is
    kept with the next one, which mgflib reads as part of the same line (`f a b c<CR>f a c d`
    is one 7-vertex face to mgflib), and the other lines decide the ending, which then cannot
    be CR. (In a CR-only file mgflib reads one line, whatever the formatter does to blanks.)
    A `\`+LF continuation in a comment is kept in a file whose lines end otherwise (`render`).
    """
    out: set[int] = set()
    mixed = "\n" in text and _BARE_CR.search(text) is not None
    for i, n in enumerate(nodes):
        t = n.text
        if "\\\r" in t:
            out.add(i)
        if mixed and "\r" in t and _BARE_CR.search(t):
            out.add(i)
            if i + 1 < len(nodes):
                out.add(i + 1)
    return out


def _unmerge(pieces: list[str], formatted: list[bool]) -> None:
    """In mixed line endings, a line ending in CR followed by one starting with LF would read
    as a single CRLF: give the formatted side of such a seam a CRLF of its own."""
    prev = -1
    for i, p in enumerate(pieces):
        if not p:
            continue
        if prev >= 0 and p[0] == "\n" and pieces[prev].endswith("\r"):
            if formatted[prev]:
                pieces[prev] += "\n"
            else:
                pieces[i] = "\r" + p
        prev = i


def check(rendered: Rendered, options: FormatOptions) -> str:
    """The new text, after proving it holds the same entities and comments (one extra parse)."""
    result = rendered.result
    new = rendered.text
    old = result.to_text()
    if new != old:
        again = parse(new, path=result.path, dialect=result.dialect)
        assert_equivalent(result, again, numbers=options.normalize_numbers)
        assert_same_for_mgflib(old, new)  # the second reading: Radiance's mgflib
    return new
