"""Text -> lossless tree: the level-1 lexer by hand, level 2 through the Lark grammar.

`parse` never raises. It splits the text into physical lines (LF, CRLF and CR all end a line),
joins backslash continuations into logical lines, splits each logical line into words exactly as
mgflib does (blanks are ASCII space, tab, CR, LF, VT and FF) and asks the grammar for a verdict.
Per-line results are cached on the logical line's text, so re-parsing an edited document only
analyses the lines that changed.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from itertools import accumulate, repeat
from typing import cast

from mgfe_lsp.diagnostics import Diagnostic, Edit, Fix
from mgfe_lsp.entities import (
    ENTITIES,
    MGFLIB_MAX_LINE_BYTES,
    MGFLIB_MAX_WORDS,
    Arg,
    is_int,
    is_name,
    is_number,
)
from mgfe_lsp.rules import portability as portability_rules
from mgfe_lsp.rules import syntax as syntax_rules
from mgfe_lsp.rules.syntax import LineIssue
from mgfe_lsp.syntax.grammar import Grammar, Shape, default_grammar
from mgfe_lsp.syntax.tree import (
    _ODD,
    Kind,
    Node,
    ParseResult,
    Word,
    blank_continuations,
    split_words,
)
from mgfe_lsp.util import gc_paused, to_bytes

# ------------------------------------------------------------------ rules (syntax family)


# ------------------------------------------------------------------ lexing helpers

_WORD_RE = re.compile(r"[^ \t\n\r\f\v]+")
_PHYS_RE = re.compile(r"[^\r\n]*(?:\r\n|\r|\n)|[^\r\n]+\Z")
_CONT_ENDS = ("\\\n", "\\\r\n", "\\\r")
_BLANK_BACKSLASH = re.compile(r"(?:^|[ \t\f\v])(\\)[ \t\f\v]+(?:\r\n|\r|\n)?\Z")
#: Line breaks to `str.splitlines` that are not MGF line ends.
_OTHER_BREAKS = re.compile("[\v\f\x1c-\x1e\x85\u2028\u2029]")
# The ASCII members of those two sets: in an ASCII text (the usual case, and `str.isascii` is
# nearly free) a few substring scans answer faster than a regex search over the whole text.
_ODD_ASCII = ("\x00", "\x1c", "\x1d", "\x1e", "\x1f")
_OTHER_BREAKS_ASCII = ("\v", "\f", "\x1c", "\x1d", "\x1e")


def _has_any(text: str, ascii_chars: tuple[str, ...], rx: re.Pattern[str]) -> bool:
    """`rx.search(text)`, where `ascii_chars` are the ASCII characters `rx` matches."""
    if text.isascii():
        return any(c in text for c in ascii_chars)
    return rx.search(text) is not None


def physical_lines(text: str) -> list[str]:
    """Physical lines with their terminators; LF, CRLF and CR all end a line."""
    if not _has_any(text, _OTHER_BREAKS_ASCII, _OTHER_BREAKS):
        # Without the other characters `str.splitlines` breaks on, it splits exactly here, in C.
        return text.splitlines(True)
    if "\r" not in text:
        parts = text.split("\n")
        lines = [p + "\n" for p in parts[:-1]]
        if parts[-1]:
            lines.append(parts[-1])
        return lines
    return _PHYS_RE.findall(text)


# ------------------------------------------------------------------ per-line analysis

# A local diagnostic: (rule, message, start, end, fix edits) with offsets relative to the line.
_Local = LineIssue


#: What the careful path (`Parser._analyse`) finds on one logical line: kind, words, shape and
#: the line's own diagnostics (offsets relative to the line).
_LineInfo = tuple[Kind, tuple[str, ...], Shape | None, tuple[_Local, ...]]

#: What the per-line cache keeps of an ordinary line: its kind, verdict and keyword.
_Cached = tuple[Kind, Shape | None, str]

_BLOCK_OPEN = "{"
_BLOCK_CLOSE = "}"
#: Keywords that are not entities for the grammar (comments; block comments are MGFE).
_NOT_GRAMMAR = frozenset(("#", _BLOCK_OPEN, _BLOCK_CLOSE))
_MGFE_ONLY = frozenset(k for k, e in ENTITIES.items() if e.dialect == "mgfe")
#: A line shorter than this cannot reach mgflib's byte limit (the check counts characters
#: first) nor its word limit (n words take at least 2n - 1 characters).
_SHORT = min(MGFLIB_MAX_LINE_BYTES, 2 * MGFLIB_MAX_WORDS + 1)
_NO_LOCAL: tuple[_Local, ...] = ()
#: Distinct logical lines the per-line cache holds before it starts afresh.
_CACHE_LINES = 500_000


class Parser:
    """Holds the grammar and the per-line cache (one per process is plenty)."""

    def __init__(self, grammar: Grammar | None = None, *, line_cache: bool = True) -> None:
        self.grammar = grammar or default_grammar()
        # Per-line caches, on the logical line's text, for re-parsing edited documents: most
        # lines are cached as their (kind, shape, keyword), one shared tuple per verdict;
        # lines with line-level diagnostics or braces are rare and are cached as `_LineInfo`
        # tuples. A one-shot parse (`line_cache=False`, the linter's) keeps no line text.
        self.line_cache = line_cache
        self._cache: dict[str, _Cached] = {}
        self._cache_info: dict[str, _LineInfo] = {}
        self._verdict_keys: dict[_Cached, _Cached] = {}

    def parse(
        self, source: str | bytes, *, path: str = "", dialect: str | None = None
    ) -> ParseResult:
        undecodable = False
        if isinstance(source, bytes):
            text = source.decode("utf-8", "surrogateescape")
            undecodable = _has_surrogates(text)
        else:
            text = source
        bom = text.startswith("\ufeff")
        if bom:
            text = text[1:]
        if dialect is None:
            dialect = "mgfe" if path.lower().endswith(".mgfe") else "mgf"
        lines = physical_lines(text)
        line_starts = [0, *accumulate(map(len, lines))]
        if _ends_open(lines):
            line_starts.pop()  # the last line has no terminator: no empty line after it
        diags: list[Diagnostic] = []
        # A parse allocates a few objects per line and frees none of them, the worst case for
        # the cyclic collector: it would traverse the growing heap again and again (more than
        # half the time of a 100k-line parse). Nothing built here forms a cycle.
        with gc_paused():
            nodes = self._assemble(text, lines, path, dialect, diags, line_starts)
        if bom:
            diags.append(portability_rules.byte_order_mark(path))
        if "\r" in text:
            first_cr = next(
                (i for i, ln in enumerate(lines) if ln.endswith("\r") and not ln.endswith("\r\n")),
                None,
            )
            if first_cr is not None:
                cr = line_starts[first_cr] + len(lines[first_cr]) - 1
                diags.append(portability_rules.cr_line_endings(cr, path))
        diags.sort(key=Diagnostic.sort_key)
        return ParseResult(text, nodes, diags, line_starts, path, dialect, bom, undecodable)

    # -- assembly: logical lines -> nodes (block comments and context-aware fixes live here)
    def _assemble(
        self, text: str, lines: list[str], path: str, dialect: str, diags: list[Diagnostic],
        line_starts: list[int],
    ) -> list[Node]:  # fmt: skip
        # This loop runs once per line of every file, so the common lines (blank, comment,
        # `v name =`, `p x y z`, `f a b c d`) are handled inline, without per-line calls or
        # intermediate objects; anything unusual goes through `_analyse`.
        cache = self._cache
        cache_get = cache.get
        cache_info = self._cache_info
        info_get = cache_info.get
        analyse = self._analyse
        grammar = self.grammar
        shape_of = grammar.shape
        sig_get = grammar._word_sig.get
        # A word without a cached signature maps to None, and the lookup then misses.
        verdict_get = cast(
            "Callable[[tuple[int | None, ...]], Shape | None]", grammar._verdicts.get
        )
        numeric_get = grammar._numeric.get
        all_numbers = grammar._all_numbers.match
        odd_search = _ODD.search
        logicals, spans = _logical_lines(text, lines)
        if len(cache) + len(cache_info) + len(logicals) > _CACHE_LINES:
            cache.clear()  # bounds memory; a document's own lines always fit
            cache_info.clear()
            self._verdict_keys.clear()
        # Lines of a text without odd characters need no per-line search for them, and those
        # of a text without backslashes not even the test for one.
        no_odd = not _has_any(text, _ODD_ASCII, _ODD)
        plain = no_odd and "\\" not in text
        BLANK, COMMENT, ENTITY, ERROR = Kind.BLANK, Kind.COMMENT, Kind.ENTITY, Kind.ERROR
        short, no_local, not_grammar = _SHORT, _NO_LOCAL, _NOT_GRAMMAR
        mgfe_only = _MGFE_ONLY if dialect == "mgf" else frozenset()
        nodes: list[Node] = []
        append = nodes.append
        i = 0  # first physical line of the logical line
        off = 0
        block: Node | None = None  # the open block comment, if any
        prev_entity: Node | None = None
        mgf = dialect == "mgf"
        remember = self.line_cache
        nstarts = len(line_starts)
        shared = self._verdict_keys
        words: list[str] | tuple[str, ...]
        for logical, k in zip(logicals, spans, strict=False):
            seen = cache_get(logical)
            local = no_local
            plain_words = False  # the words are `logical.split()` (see tree.PLAIN_WORDS)
            # The line index's own int objects serve as the nodes' offsets (one int less each).
            end = line_starts[i + k] if i + k < nstarts else off + len(logical)
            if seen is not None:
                kind, shape, kw = seen
            elif (info := info_get(logical)) is not None:
                kind, words, shape, local = info
                kw = words[0] if words else ""
            elif (
                k == 1
                and len(logical) < short
                and (plain or ("\\" not in logical and (no_odd or odd_search(logical) is None)))
            ):
                # One physical line, short, no backslash, no odd character: none of the
                # line-level diagnostics can apply, and the text is its own word body.
                words = logical.split()
                shape = None
                if not words:
                    kind, kw = BLANK, ""
                elif (kw := words[0]) == "#":
                    kind = COMMENT
                    plain_words = True
                elif kw in not_grammar:
                    kind, words, shape, local = analyse(logical, 1)
                else:
                    # `p x y z`: the verdict for the keyword and the word count, when every
                    # argument is a number (see `Grammar.shape`); otherwise, with every word's
                    # signature known, one lookup; else the full path.
                    shape = numeric_get((kw, len(words)))
                    if shape is None or not shape.ok or all_numbers(logical) is None:
                        shape = verdict_get(tuple(map(sig_get, words)))
                        if shape is None:
                            shape = shape_of(words, logical)
                    if shape.ok:
                        kind = ENTITY
                        plain_words = True
                    else:
                        kind, words, shape, local = analyse(logical, 1)  # builds the message
            else:
                kind, words, shape, local = analyse(logical, k)
                kw = words[0] if words else ""
            if seen is None and remember and not local and logical not in cache_info:
                # One shared (kind, shape, keyword) tuple per verdict; the keyword interned.
                key = (kind, shape, kw)
                cache[logical] = shared.setdefault(key, key)
            if block is None and kind is ENTITY:
                node = Node.view(ENTITY, off, end, text, i, k, shape, plain_words)
                append(node)
                if local:
                    self._add_local(local, off, path, diags)
                if kw in mgfe_only:
                    diags.append(self._mgfe_in_mgf(off, logical, path))
                prev_entity = node
            elif block is not None:
                # Inside a block comment every line is comment text until a `}` line.
                block._extend(len(logical))
                block.nlines += k
                if kw == _BLOCK_CLOSE:
                    block = None
            elif kind is COMMENT and kw == _BLOCK_OPEN:
                block = Node.view(Kind.BLOCK_COMMENT, off, end, text, i, k)
                block._words = tuple(split_words(logical))
                append(block)
                if mgf:
                    diags.append(self._mgfe_in_mgf(off, logical, path))
            else:
                node = Node.view(kind, off, end, text, i, k, shape, plain_words)
                append(node)
                if local:
                    self._add_local(local, off, path, diags)
                if kind is ERROR:
                    self._missing_keyword(node, prev_entity, path, diags)
                    prev_entity = node
            off = end
            i += k
        if block is not None:
            ws = block.word_spans()
            diags.append(syntax_rules.unterminated_block_comment(ws[0].start, ws[0].end, path))
        if lines and lines[-1].endswith(_CONT_ENDS):
            last = nodes[-1]
            ws = last.word_spans()
            if ws:
                diags.append(syntax_rules.continuation_at_end_of_file(last.content_end() - 1, path))
        return nodes

    @staticmethod
    def _add_local(local: tuple[_Local, ...], off: int, path: str, diags: list[Diagnostic]) -> None:
        """A cached line's diagnostics, moved to where the line is now."""
        for rule, msg, s, e, edits in local:
            fix = (
                Fix(syntax_rules.fix_title(rule), tuple(Edit(e.start + off, e.end + off, e.new_text)
                                            for e in edits))
                if edits
                else None
            )  # fmt: skip
            diags.append(Diagnostic(rule, msg, off + s, off + e, path, fix=fix))

    def _mgfe_in_mgf(self, off: int, logical: str, path: str) -> Diagnostic:
        kw = split_words(logical)[0]
        s = off + len(logical) - len(logical.lstrip(" \t\f\v"))
        return syntax_rules.mgfe_entity_in_mgf(kw, s, path)

    def _missing_keyword(
        self, node: Node, prev: Node | None, path: str, diags: list[Diagnostic]
    ) -> None:
        """`0 0 0` after `v name =`: a position without its `p` (a certain, safe fix)."""
        words = node.words
        if len(words) != 3 or not all(is_number(w) for w in words):
            return
        ws = node.word_spans()
        for d in diags[::-1]:
            if syntax_rules.replaces_unknown_entity(d, ws[0].start):
                diags.remove(d)
                break
        in_vertex = prev is not None and prev.keyword == "v" and len(prev.words) >= 3
        diags.append(syntax_rules.missing_keyword(words, ws[0].start, ws[-1].end, path, in_vertex))

    # -- one logical line
    def _analyse(self, logical: str, nphys: int) -> _LineInfo:
        """The careful path for one logical line; lines it finds diagnostics on (or braces)
        are cached here, all others by `_assemble` as their node."""
        info = self._analyse_line(logical, nphys)
        kind, words, _, local = info
        if local or (kind is Kind.COMMENT and words[0] in (_BLOCK_OPEN, _BLOCK_CLOSE)):
            self._cache_info[logical] = info
        return info

    def _analyse_line(self, logical: str, nphys: int) -> _LineInfo:
        local: list[_Local] = []
        body = blank_continuations(logical)
        odd = _ODD.search(logical) is not None
        if odd:
            self._odd_chars(logical, local)
            words = _WORD_RE.findall(body)
        else:
            words = body.split()
        if len(logical) >= MGFLIB_MAX_LINE_BYTES:
            too_long = portability_rules.line_too_long_for_mgflib(
                len(to_bytes(logical)), len(logical.rstrip("\r\n"))
            )
            if too_long is not None:
                local.append(too_long)
        if nphys > 1 and "\\\r\n" in logical:
            local.append(portability_rules.crlf_continuation(logical.index("\\\r\n")))
        if words and words[-1] == "\\" and _BLANK_BACKSLASH.search(logical):
            k = logical.rstrip("\r\n").rstrip(" \t\f\v").rindex("\\")
            local.append(syntax_rules.backslash_not_continuation(k, len(logical.rstrip("\r\n"))))
        if not words:
            return (Kind.BLANK, (), None, tuple(local))
        kw = words[0]
        if kw == "#":
            if nphys > 1:
                first = logical.split("\n", 1)[0].split("\r", 1)[0]
                local.append(syntax_rules.continued_comment(len(first) - 1))
            return (Kind.COMMENT, tuple(words), None, tuple(local))
        if kw in (_BLOCK_OPEN, _BLOCK_CLOSE):
            if kw == _BLOCK_CLOSE:
                s = len(logical) - len(logical.lstrip(" \t\f\v"))
                local.append(syntax_rules.unmatched_block_comment_end(s))
            return (Kind.COMMENT, tuple(words), None, tuple(local))
        too_many = portability_rules.too_many_words_for_mgflib(
            len(words), len(logical.rstrip("\r\n"))
        )
        if too_many is not None:
            local.append(too_many)
        shape = self.grammar.shape(words, None if odd else body)
        if shape.ok:
            return (Kind.ENTITY, tuple(words), shape, tuple(local))
        local.append(self._syntax_error(logical, words, shape))
        return (Kind.ERROR, tuple(words), shape, tuple(local))

    def _odd_chars(self, logical: str, local: list[_Local]) -> None:
        nul = logical.find("\x00")
        if nul >= 0:
            local.append(syntax_rules.nul_byte(nul))
        m = re.search("[\ud800-\udfff]+", logical)
        if m:
            local.append(syntax_rules.undecodable_bytes(m.start(), m.end()))

    def _syntax_error(self, logical: str, words: list[str], shape: Shape) -> _Local:
        ws = [
            Word(m.group(), m.start(), m.end())
            for m in _WORD_RE.finditer(blank_continuations(logical))
        ]
        g = self.grammar
        k = shape.error_index
        if k == 0:
            return syntax_rules.unknown_entity(ws[0].text, ws[0].start, ws[0].end)
        kw = words[0]
        ent = ENTITIES[kw]
        usage = f"usage: {ent.usage()}"
        expected = [e for e in shape.expected if e != "$END"]
        if k >= len(words):
            what = _one_of(g, expected)
            arg = _arg_name(kw, k)
            what = f"{arg} ({what})" if arg else what
            return syntax_rules.missing_argument(kw, what, usage, ws[-1].start, ws[-1].end)
        word = ws[k]
        if not expected:
            # The count may be right for another form, and one word of the wrong kind made the
            # parser take a shorter one (`pv k = t0 0 TAN_LINEAR ...` read as `pv k = template`).
            misfit = _misfit(g, kw, [w.text for w in ws])
            if misfit is not None:
                i, what, arg = misfit
                return syntax_rules.misfit_argument(
                    what, arg, ws[i].text, usage, ws[i].start, ws[i].end
                )
            return syntax_rules.too_many_arguments(word.text, usage, word.start, ws[-1].end)
        if (
            "NAME" in expected
            and not is_name(word.text)
            and not any(e in g.candidates(word.text) for e in expected)
        ):
            return syntax_rules.invalid_name(word.text, word.start, word.end)
        return syntax_rules.wrong_argument_type(
            kw, _one_of(g, expected), _arg_name(kw, k), word.text, usage, word.start, word.end
        )


def _logical_lines(text: str, lines: list[str]) -> tuple[list[str], list[int] | repeat[int]]:
    """Physical lines joined at continuations, with how many physical lines each spans."""
    if "\\\n" not in text and "\\\r" not in text:
        return lines, repeat(1)
    # The continued lines are few: find them in one pass, copy the runs of lines between.
    ends = _CONT_ENDS
    continued = [i for i, ln in enumerate(lines) if ln.endswith(ends)]
    logicals: list[str] = []
    spans: list[int] = []
    n = len(lines)
    prev = 0  # the first line not yet taken
    k, m = 0, len(continued)
    while k < m:
        i = continued[k]
        j = i + 1  # the first line of the run that is not continued
        while k + 1 < m and continued[k + 1] == j:
            k += 1
            j += 1
        end = min(j + 1, n)
        logicals += lines[prev:i]
        spans += [1] * (i - prev)
        logicals.append("".join(lines[i:end]))
        spans.append(end - i)
        prev = end
        k += 1
    logicals += lines[prev:]
    spans += [1] * (n - prev)
    return logicals, spans


def _has_surrogates(text: str) -> bool:
    return not text.isascii() and re.search("[\udc80-\udcff]", text) is not None


def _ends_open(lines: list[str]) -> bool:
    """True when the text does not end with a line terminator (the last line is open)."""
    return bool(lines) and not lines[-1].endswith(("\n", "\r"))


def _one_of(g: Grammar, expected: list[str]) -> str:
    names = [g.describe(e) for e in expected]
    if len(names) > 4:
        return f"one of {', '.join(names[:4])}, ..."
    return " or ".join(names)


def _fits(g: Grammar, arg: Arg, word: str) -> bool:
    kind = arg.kind
    if kind == "number":
        return is_number(word)
    if kind == "int":
        return is_int(word)
    if kind == "=":
        return word == "="
    if kind == "name":
        return is_name(word)
    if kind.startswith("enum:"):
        return kind[5:] in g.candidates(word)
    return True


def _describe(g: Grammar, arg: Arg) -> str:
    kind = arg.kind
    if kind.startswith("enum:"):
        return _one_of(g, [kind[5:]])
    return {"number": "a number", "int": "an integer", "=": "`=`", "name": "a name"}.get(kind, kind)


def _misfit(g: Grammar, keyword: str, words: list[str]) -> tuple[int, str, str] | None:
    """For a line with as many words as a fixed form of `keyword` takes: the first word that
    does not fit that form (its index, what was expected, the argument's name). When several
    forms have the count, the one that fits longest wins."""
    best: tuple[int, str, str] | None = None
    for form in ENTITIES[keyword].forms:
        if len(form) != len(words) - 1 or any(a.repeat != "1" for a in form):
            continue
        for i, (arg, word) in enumerate(zip(form, words[1:], strict=True), 1):
            if not _fits(g, arg, word):
                if best is None or i > best[0]:
                    best = (i, _describe(g, arg), arg.name)
                break
    return best


def _arg_name(keyword: str, index: int) -> str:
    """The argument name at word `index` when every form agrees on it."""
    names = set()
    for form in ENTITIES[keyword].forms:
        pos = 1
        for a in form:
            if a.repeat != "1":
                break
            if pos == index:
                names.add(a.name)
            pos += 1
    return names.pop() if len(names) == 1 else ""


_default: Parser | None = None


def parse(source: str | bytes, *, path: str = "", dialect: str | None = None) -> ParseResult:
    """Parse MGF/MGFE text (or bytes) into a lossless tree with syntax diagnostics."""
    global _default
    if _default is None:
        _default = Parser()
    return _default.parse(source, path=path, dialect=dialect)
