"""Load `grammar/mgfe.lark` once and answer "does this word sequence parse?" with memoisation.

Lark's LALR parser sees one logical line at a time; its tokens are the line's words. Each word
gets the first terminal (in `_CANDIDATE_ORDER`) that matches it whole *and* that the parser can
accept at that point, which is what a contextual lexer does, one word at a time. The verdict
depends only on the sequence of terminal sets the words match (the line's *shape*), so it is
memoised on that: `p 1 2 3` and `p 4 5 6` cost one Lark parse between them.
"""

from __future__ import annotations

import hashlib
import re
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from itertools import islice
from pathlib import Path
from typing import TYPE_CHECKING, Any, NamedTuple

if TYPE_CHECKING:
    import lark

_GRAMMAR_NAME = "mgfe.lark"

# Level-1 terminals (whole-file lexing) are not word classes.
_LEVEL1 = {"_EOL", "_CONT", "_BLANK", "COMMENT", "BLOCK_COMMENT", "LINE_WORD"}
# Pattern terminals tried after the literal strings, most specific first.
_CANDIDATE_ORDER = (
    "PHF_TYPE", "TANGENT", "PRE_INFINITY", "POST_INFINITY", "CHANNEL_TYPE", "COORD",
    "INT", "NUMBER", "NAME", "HOLE", "VREF", "WORD",
)  # fmt: skip


def grammar_text() -> str:
    """The grammar as shipped in the wheel, or from the source checkout."""
    packaged = resources.files("mgfe_lsp").joinpath("grammar", _GRAMMAR_NAME)
    if packaged.is_file():
        return packaged.read_text(encoding="utf-8")
    return (Path(__file__).resolve().parents[2] / "grammar" / _GRAMMAR_NAME).read_text("utf-8")


class Terminal(NamedTuple):
    """What the recogniser needs of a Lark terminal."""

    #: The literal text (a string terminal) or the regular expression's body.
    value: str
    #: The whole-word regular expression.
    regexp: str
    #: True for a string terminal (a keyword, flag or "=").
    literal: bool


class Tables(NamedTuple):
    """Everything the recogniser takes from Lark, as plain data (see `grammar_tables`)."""

    terminals: dict[str, Terminal]
    #: state -> {symbol: next state, or ~k for a reduction by `reduce[k]`}.
    table: dict[int, dict[str, int]]
    #: (length of the expansion, the rule's origin) per reduction.
    reduce: list[tuple[int, str]]
    start: int
    end: int
    #: Entity rule name -> its keyword (the literal its expansions start with).
    rule_literals: dict[str, str]
    #: Every entity rule's name, sorted.
    entity_rules: list[str]


def grammar_sha256(text: str) -> str:
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def lark_tables(text: str) -> Tables:
    """Build the tables with Lark (50-60 ms, plus Lark's 100 ms import; a cold lint of a small
    scene loads the precomputed `grammar_tables` instead). States are renumbered in
    breadth-first order from the start state, so the result does not depend on the order in
    which Lark happened to build them (it varies with string hashing)."""
    import lark
    from lark.lexer import Lexer, LexerState, Token
    from lark.parsers.lalr_analysis import Shift

    class _NoLexer(Lexer):
        """Level 2 is fed word tokens by hand; Lark never lexes text there."""

        def __init__(self, conf: object) -> None:
            pass

        def lex(self, lexer_state: LexerState, parser_state: Any) -> Iterator[Token]:
            raise RuntimeError("the entity parser is fed tokens, not text")  # pragma: no cover

    parser = lark.Lark(
        text, parser="lalr", start="entity", lexer=_NoLexer, maybe_placeholders=False
    )
    terminals = {
        t.name: Terminal(
            str(t.pattern.value),
            t.pattern.to_regexp(),
            isinstance(t.pattern, lark.lexer.PatternStr),
        )
        for t in sorted(parser.terminals, key=lambda t: t.name)
    }
    parse_table = parser.parser.parser.parser.parse_table
    states = parse_table.states
    start, end = parse_table.start_states["entity"], parse_table.end_states["entity"]
    number = {start: 0}
    order = [start]
    for state in order:  # breadth-first; `order` grows as states are found
        for sym in sorted(states[state]):
            action, arg = states[state][sym]
            if action is Shift and arg not in number:
                number[arg] = len(order)
                order.append(arg)
    for state in sorted(set(states) - set(number)):  # not reachable by shifts (gotos only)
        number[state] = len(order)
        order.append(state)
    reduce_ids: dict[tuple[int, str], int] = {}
    table: dict[int, dict[str, int]] = {}
    for state in order:
        row: dict[str, int] = {}
        for sym in sorted(states[state]):
            action, arg = states[state][sym]
            if action is Shift:
                row[sym] = number[arg]
            else:
                k = reduce_ids.setdefault(
                    (len(arg.expansion), str(arg.origin.name)), len(reduce_ids)
                )
                row[sym] = ~k
        table[number[state]] = row
    labels = {name: t.value for name, t in terminals.items() if name not in _LEVEL1 and t.literal}
    rule_literals: dict[str, str] = {}
    for r in parser.rules:
        name = str(r.origin.name)
        if name.startswith("e_") and r.expansion:
            lit = labels.get(r.expansion[0].name)
            if lit is not None:
                rule_literals[name] = lit
    rules = sorted({str(r.origin.name) for r in parser.rules if r.origin.name.startswith("e_")})
    return Tables(
        terminals, table, list(reduce_ids), number[start], number[end], rule_literals, rules
    )


def tables_source(text: str) -> str:
    """The text of `grammar_tables.py` for the grammar `text`."""
    t = lark_tables(text)
    return (
        '"""The entity grammar\'s LALR tables, generated from `grammar/mgfe.lark` by Lark.\n\n'
        "Loading these saves a cold lint Lark's import and table construction. Regenerate with\n"
        "`python3 -m mgfe_lsp.syntax.grammar`; a test regenerates them and compares.\n"
        '"""\n\n'
        "# ruff: noqa: E501\n"
        "# fmt: off\n"
        f"GRAMMAR_SHA256 = {grammar_sha256(text)!r}\n"
        "# name: (value, regexp, literal), as in `grammar.Terminal`\n"
        f"TERMINALS = {dict((k, tuple(v)) for k, v in t.terminals.items())!r}\n"
        f"TABLE = {t.table!r}\n"
        f"REDUCE = {t.reduce!r}\n"
        f"START = {t.start!r}\n"
        f"END = {t.end!r}\n"
        f"RULE_LITERALS = {t.rule_literals!r}\n"
        f"ENTITY_RULES = {t.entity_rules!r}\n"
    )


def load_tables(text: str) -> Tables:
    """The precomputed tables when they match `text`, else Lark's."""
    from mgfe_lsp.syntax import grammar_tables as g

    if g.GRAMMAR_SHA256 == grammar_sha256(text):
        terminals = {name: Terminal(*t) for name, t in g.TERMINALS.items()}
        return Tables(terminals, g.TABLE, g.REDUCE, g.START, g.END, g.RULE_LITERALS, g.ENTITY_RULES)
    return lark_tables(text)


@dataclass(frozen=True, slots=True)
class Shape:
    """Lark's verdict on one logical line's shape."""

    ok: bool
    #: Terminal name chosen for each word (up to the error, when there is one).
    roles: tuple[str, ...]
    #: Index of the first word that cannot be accepted, or the word count if more were needed.
    error_index: int = -1
    #: Terminal names the parser would have accepted there ("$END" = end of line).
    expected: tuple[str, ...] = ()


_NOT_GENERIC = Shape(False, (), -2)
#: A persistent LALR state stack: (state, rest of the stack), None at the bottom.
_Stack = tuple[int, "_Stack | None"]
#: Words whose class is remembered. A mesh exporter writes every vertex before the faces
#: that name them, so the memory must span a large mesh; past the bound the older half goes.
_WORD_CACHE = 200_000
#: Distinct line shapes (word signature tuples) whose verdicts are kept.
_VERDICT_CACHE = 100_000
#: Parser feeds one line's search may spend (lines are short; this only bounds pathologies).
_SEARCH_BUDGET = 20_000


class Grammar:
    def __init__(self, text: str | None = None) -> None:
        self.text = text if text is not None else grammar_text()
        tables = load_tables(self.text)
        terminals = tables.terminals
        self.terminals = terminals
        #: literal word -> terminal name (keywords, flags, "=").
        self.literals: dict[str, str] = {
            t.value: name for name, t in terminals.items() if name not in _LEVEL1 and t.literal
        }
        #: Literal terminals are labelled by their text in `Shape.roles` ("-t", "=", "p").
        self._labels = {name: lit for lit, name in self.literals.items()}
        self._patterns = [
            (name, re.compile(terminals[name].regexp))
            for name in _CANDIDATE_ORDER
            if name in terminals
        ]
        self._sig_ids: dict[tuple[str, ...], int] = {}
        # Id 0 is never used, so `cache.get(word) or ...` works in the hot loop.
        self._sigs: list[tuple[str, ...]] = [()]
        self._word_sig: dict[str, int] = {}
        self._numeric: dict[tuple[str, int], Shape] = {}
        self._feature_sig: dict[tuple[str | None, bool], int] = {}
        #: Words whose terminal set is not fixed by the features used in `signature`.
        self._special = set(self.literals) | {
            v for name in _CANDIDATE_ORDER[:6] if name in terminals for v in self.enum_values(name)
        }
        self._number = re.compile(terminals["NUMBER"].regexp)
        # One regex call classifies an ordinary word (the three patterns are disjoint but for
        # INT within NUMBER, hence INT first; a whole match is needed, so alternatives back off).
        self._classify = re.compile(
            "|".join(
                f"(?P<{group}>{terminals[name].regexp})"
                for group, name in (("int", "INT"), ("num", "NUMBER"), ("name", "NAME"))
            )
        ).fullmatch
        blank = r"[ \t\n\r\f\v]"
        # Each number must end at a blank (the lookahead) and the run is atomic: otherwise a
        # word such as `400` splits three ways (`4|00`, `40|0`, ...) and a line of numbers
        # ending in a name backtracks exponentially.
        self._all_numbers = re.compile(
            rf"{blank}*[^ \t\n\r\f\v]+"
            rf"(?>(?:{blank}+(?:{self._number.pattern})(?![^ \t\n\r\f\v]))+){blank}*\Z"
        )
        self._verdicts: dict[tuple[int, ...], Shape] = {}
        self._table = tables.table
        self._reduce = tables.reduce
        self._start = tables.start
        self._end = tables.end
        #: Per state, the terminals (and "$END") its row lists.
        self._row_terminals = {
            state: tuple(t for t in row if t == "$END" or t in terminals)
            for state, row in self._table.items()
        }
        #: Entity rule name -> its keyword (the literal its expansions start with).
        self.literals_by_rule: dict[str, str] = dict(tables.rule_literals)
        self.entity_rules = list(tables.entity_rules)

    def clear_caches(self) -> None:
        """Forget every memoised word class and line verdict (for measurements)."""
        self._word_sig.clear()
        self._numeric.clear()
        self._verdicts.clear()

    # -- words
    def signature(self, word: str) -> int:
        """Id of the set of terminals that match `word` whole (cached per word)."""
        sid = self._word_sig.get(word)
        if sid is not None:
            return sid
        if word in self._special:
            sid = self._full_signature(word)
        else:
            # An ordinary word (not a keyword, flag or enumeration value) matches a terminal set
            # fixed by its class (integer, other number, name, other) and its leading `-`;
            # numbers are endless, so they are not cached one by one.
            # A property test checks this shortcut against the full computation.
            c = word[0]
            if ("a" <= c <= "z" or "A" <= c <= "Z") and word.isascii() and word.isprintable():
                # What the regex says of a word led by a letter, all of it in `!`..`~` (names
                # are most new words: every vertex and face line brings some).
                cls: str | None = "name" if " " not in word else None
            else:
                m = self._classify(word)
                cls = m.lastgroup if m is not None else None
            feature = (cls, word[0] == "-")
            sid = self._feature_sig.get(feature)
            if sid is None:
                sid = self._feature_sig[feature] = self._full_signature(word)
            if cls == "int" or cls == "num":
                return sid
        if len(self._word_sig) > _WORD_CACHE:
            # The older half, in insertion order (every word of a mesh's faces came later).
            for gone in list(islice(self._word_sig, _WORD_CACHE // 2)):
                del self._word_sig[gone]
        self._word_sig[word] = sid
        return sid

    def _full_signature(self, word: str) -> int:
        cands: list[str] = []
        lit = self.literals.get(word)
        if lit is not None:
            cands.append(lit)
        for name, rx in self._patterns:
            if rx.fullmatch(word):
                cands.append(name)
        key = tuple(cands)
        sid = self._sig_ids.get(key)
        if sid is None:
            sid = len(self._sigs)
            self._sig_ids[key] = sid
            self._sigs.append(key)
        return sid

    def candidates(self, word: str) -> tuple[str, ...]:
        return self._sigs[self.signature(word)]

    # -- lines
    def shape(self, words: list[str] | tuple[str, ...], body: str | None = None) -> Shape:
        """The verdict for one logical line's words (`body`: its text, for the fast path)."""
        if body is not None and len(words) > 1 and self._all_numbers.match(body):
            # `p 1 2 3`: every argument is a number. When the grammar would pick the same
            # terminal for any number at each position, the verdict depends only on the keyword
            # and the count, and no word needs classifying.
            nkey = (words[0], len(words))
            verdict = self._numeric.get(nkey)
            if verdict is None:
                verdict = self._numeric[nkey] = self._numeric_shape(words)
            if verdict is not _NOT_GENERIC:
                return verdict
        sig = self.signature
        get = self._word_sig.get
        key = tuple([get(w) or sig(w) for w in words])
        verdict = self._verdicts.get(key)
        if verdict is None:
            verdict = self._parse_shape(key)
            if len(self._verdicts) > _VERDICT_CACHE:
                self._verdicts.clear()  # a server parses for days: edits make new shapes
            self._verdicts[key] = verdict
        return verdict

    def _numeric_shape(self, words: list[str] | tuple[str, ...]) -> Shape:
        """The verdict for an all-number line, if it cannot depend on which numbers they are.

        That holds when, at every position, exactly one terminal that some number could match
        can really come next: then every number gets that terminal and there is no choice.
        """
        stack: _Stack = (self._start, None)
        lit = self.literals.get(words[0])
        if lit is None or lit not in self._viable(stack):
            return _NOT_GENERIC
        stack = self._shift_viable(stack, lit)
        variants = [set(self._sigs[self._full_signature(v)]) for v in ("1", "-1", "1.5", "-1.5")]
        number_terms = set().union(*variants)
        for _ in words[1:]:
            viable = [t for t in self._viable(stack) if t in number_terms]
            if len(viable) > 1 or viable and not all(viable[0] in v for v in variants):
                return _NOT_GENERIC
            if not viable:
                break
            stack = self._shift_viable(stack, viable[0])
        return self._parse_shape(tuple(self.signature(w) for w in words))

    def _shift_viable(self, stack: _Stack, terminal: str) -> _Stack:
        """`_feed` for a terminal `_viable` listed (other than the end), which always shifts."""
        fed = self._feed(stack, terminal)
        assert fed is not None, terminal
        return fed

    # -- an LALR recogniser over Lark's table
    # Lark's interactive parser copies its value stack (a deep copy) for every trial token,
    # which made a line of N words cost O(N^2). Only the verdict is needed here, so the
    # recogniser keeps just the states, on a persistent stack (a linked list of
    # `(state, parent)` pairs): a trial token shares everything below it and costs O(1).

    def _feed(self, stack: _Stack, terminal: str) -> _Stack | None:
        """The stack after shifting `terminal` (and the reductions before it), or None."""
        table, reduce = self._table, self._reduce
        while True:
            code = table[stack[0]].get(terminal)
            if code is None:
                return None
            if code >= 0:
                return (code, stack)
            size, origin = reduce[~code]
            for _ in range(size):
                stack = stack[1]  # type: ignore[assignment]
            stack = (table[stack[0]][origin], stack)

    def _accepts_end(self, stack: _Stack) -> bool:
        """True when the line may end here."""
        table, reduce, end = self._table, self._reduce, self._end
        while True:
            code = table[stack[0]].get("$END")
            if code is None or code >= 0:
                return False
            size, origin = reduce[~code]
            for _ in range(size):
                stack = stack[1]  # type: ignore[assignment]
            state = table[stack[0]][origin]
            if state == end:
                return True
            stack = (state, stack)

    def _parse_shape(self, key: tuple[int, ...]) -> Shape:
        """Depth-first over the words' candidate terminals, in priority order.

        A word gets the first terminal that lets the whole line parse (so in `prism a b 1.5 2`
        the `1.5` is a vertex and `2` the length, as mgflib reads it). When nothing parses, the
        error is reported where the furthest attempt stopped.
        """
        start: _Stack = (self._start, None)
        n = len(key)
        if n == 0:
            if self._accepts_end(start):
                return Shape(True, ())
            return Shape(False, (), 0, self._expected(self._viable(start)))
        best_i = -1
        best_roles: tuple[str, ...] = ()
        best_stack: _Stack = start
        budget = _SEARCH_BUDGET
        roles: list[str] = [""] * n
        sigs, labels, feed = self._sigs, self._labels, self._feed
        # An explicit stack (lines may have a thousand words): (word index, parser, choices).
        todo: list[tuple[int, _Stack, Iterator[str]]] = [(0, start, iter(sigs[key[0]]))]
        while todo:
            i, cur, choices = todo[-1]
            pushed = False
            for cand in choices:
                if budget <= 0:
                    break
                budget -= 1
                # LALR merges lookaheads: a terminal the state lists may still fail after the
                # reductions it triggers, so each choice is really fed.
                trial = feed(cur, cand)
                if trial is None:
                    continue
                roles[i] = labels.get(cand, cand)
                if i + 1 == n:
                    if self._accepts_end(trial):
                        return Shape(True, tuple(roles))
                    if n > best_i:
                        best_i, best_roles, best_stack = n, tuple(roles), trial
                    continue
                todo.append((i + 1, trial, iter(sigs[key[i + 1]])))
                pushed = True
                break
            if not pushed:
                if i > best_i:
                    best_i, best_roles, best_stack = i, tuple(roles[:i]), cur
                todo.pop()
        return Shape(False, best_roles, best_i, self._expected(self._viable(best_stack)))

    def _viable(self, stack: _Stack) -> list[str]:
        """Terminals that really can come next (the state's list, minus LALR's spurious ones)."""
        out = []
        for t in self._row_terminals[stack[0]]:
            if self._accepts_end(stack) if t == "$END" else self._feed(stack, t) is not None:
                out.append(t)
        return out

    def _expected(self, acceptable: Iterable[str]) -> tuple[str, ...]:
        return tuple(sorted(t for t in acceptable if t == "$END" or t in self.terminals))

    def describe(self, terminal: str) -> str:
        """Human words for a terminal, for messages."""
        if terminal == "$END":
            return "the end of the line"
        t = self.terminals.get(terminal)
        if t is not None and t.literal:
            return f"`{t.value}`"
        return _DESCRIPTIONS.get(terminal, terminal)

    def enum_values(self, terminal: str) -> tuple[str, ...]:
        """The alternatives of an enumeration terminal such as PHF_TYPE."""
        body = self.terminals[terminal].value
        inner = body[3:-1] if body.startswith("(?:") else body
        return tuple(re.sub(r"\\(.)", r"\1", alt) for alt in inner.split("|"))


_DESCRIPTIONS = {
    "INT": "an integer",
    "NUMBER": "a number",
    "NAME": "a name (a letter, then visible ASCII characters)",
    "HOLE": "a hole separator `-`",
    "VREF": "a vertex name",
    "WORD": "a name or path",
    "PHF_TYPE": "a phase-function type (Isotropic, Schlick, Schlick2, Henyey-Greenstein)",
    "TANGENT": "a tangent kind (TAN_LINEAR, TAN_FLAT, ...)",
    "PRE_INFINITY": "a pre-infinity kind (PRE_CONSTANT, PRE_LINEAR, ...)",
    "POST_INFINITY": "a post-infinity kind (POST_CONSTANT, POST_LINEAR, ...)",
    "CHANNEL_TYPE": "a channel type (XTranslate ... ZScale)",
    "COORD": "a curve coordinate ([X], [Y] or [Z])",
}


@lru_cache(maxsize=1)
def default_grammar() -> Grammar:
    return Grammar()


@lru_cache(maxsize=1)
def file_parser() -> lark.Lark:
    """Lark over a whole file (level 1), used to cross-check the hand-written lexer."""
    import lark

    return lark.Lark(grammar_text(), parser="lalr", start="file", lexer="contextual")


if __name__ == "__main__":
    Path(__file__).with_name("grammar_tables.py").write_text(tables_source(grammar_text()))
