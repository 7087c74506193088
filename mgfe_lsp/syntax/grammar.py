"""Load `grammar/mgfe.lark` once and answer "does this word sequence parse?" with memoisation.

Lark's LALR parser sees one logical line at a time; its tokens are the line's words. Each word
gets the first terminal (in `_CANDIDATE_ORDER`) that matches it whole *and* that the parser can
accept at that point, which is what a contextual lexer does, one word at a time. The verdict
depends only on the sequence of terminal sets the words match (the line's *shape*), so it is
memoised on that: `p 1 2 3` and `p 4 5 6` cost one Lark parse between them.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from pathlib import Path

import lark
from lark.lexer import Lexer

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


class _NoLexer(Lexer):
    """Level 2 is fed word tokens by hand; Lark never lexes text there."""

    def __init__(self, conf: object) -> None:
        pass

    def lex(self, data: str):  # pragma: no cover - never called
        raise RuntimeError("the entity parser is fed tokens, not text")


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
#: Words whose class is remembered: a scene names each vertex once and uses it a few lines
#: later, so a short memory catches the repeats without keeping every name of a big file.
_WORD_CACHE = 20_000
#: Parser feeds one line's search may spend (lines are short; this only bounds pathologies).
_SEARCH_BUDGET = 20_000


class Grammar:
    def __init__(self, text: str | None = None) -> None:
        self.text = text if text is not None else grammar_text()
        # Lark's cache (a file in the temp directory, keyed on the grammar text, the options
        # and Lark's version) turns the 50-60 ms table construction into a 5 ms load.
        self.entity_parser = lark.Lark(
            self.text,
            parser="lalr",
            start="entity",
            lexer=_NoLexer,
            maybe_placeholders=False,
            cache=True,
        )
        terminals = {t.name: t for t in self.entity_parser.terminals}
        self.terminals = terminals
        #: literal word -> terminal name (keywords, flags, "=").
        self.literals: dict[str, str] = {
            t.pattern.value: t.name
            for t in terminals.values()
            if t.name not in _LEVEL1 and isinstance(t.pattern, lark.lexer.PatternStr)
        }
        #: Literal terminals are labelled by their text in `Shape.roles` ("-t", "=", "p").
        self._labels = {name: lit for lit, name in self.literals.items()}
        self._patterns = [
            (name, re.compile(terminals[name].pattern.to_regexp()))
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
        self._number = re.compile(terminals["NUMBER"].pattern.to_regexp())
        # One regex call classifies an ordinary word (the three patterns are disjoint but for
        # INT within NUMBER, hence INT first; a whole match is needed, so alternatives back off).
        self._classify = re.compile(
            "|".join(
                f"(?P<{group}>{terminals[name].pattern.to_regexp()})"
                for group, name in (("int", "INT"), ("num", "NUMBER"), ("name", "NAME"))
            )
        ).fullmatch
        blank = r"[ \t\n\r\f\v]"
        self._all_numbers = re.compile(
            rf"{blank}*[^ \t\n\r\f\v]+(?:{blank}+(?:{self._number.pattern}))+{blank}*\Z"
        )
        self._verdicts: dict[tuple[int, ...], Shape] = {}
        self._build_table(self.entity_parser.parser.parser.parser.parse_table)
        #: Entity rule name -> its keyword (the literal its expansions start with).
        self.literals_by_rule: dict[str, str] = {}
        for r in self.entity_parser.rules:
            name = str(r.origin.name)
            if name.startswith("e_") and r.expansion:
                lit = self._labels.get(r.expansion[0].name)
                if lit is not None:
                    self.literals_by_rule[name] = lit
        self.entity_rules = sorted(
            {str(r.origin.name) for r in self.entity_parser.rules if r.origin.name.startswith("e_")}
        )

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
            m = self._classify(word)
            cls = m.lastgroup if m is not None else None
            feature = (cls, word[0] == "-")
            sid = self._feature_sig.get(feature)
            if sid is None:
                sid = self._feature_sig[feature] = self._full_signature(word)
            if cls == "int" or cls == "num":
                return sid
        if len(self._word_sig) > _WORD_CACHE:
            self._word_sig.clear()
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
            key = (words[0], len(words))
            verdict = self._numeric.get(key)
            if verdict is None:
                verdict = self._numeric[key] = self._numeric_shape(words)
            if verdict is not _NOT_GENERIC:
                return verdict
        sig = self.signature
        get = self._word_sig.get
        key = tuple([get(w) or sig(w) for w in words])
        verdict = self._verdicts.get(key)
        if verdict is None:
            verdict = self._parse_shape(key)
            self._verdicts[key] = verdict
        return verdict

    def _numeric_shape(self, words: list[str] | tuple[str, ...]) -> Shape:
        """The verdict for an all-number line, if it cannot depend on which numbers they are.

        That holds when, at every position, exactly one terminal that some number could match
        can really come next: then every number gets that terminal and there is no choice.
        """
        stack: _Stack | None = (self._start, None)
        lit = self.literals.get(words[0])
        if lit is None or lit not in self._viable(stack):
            return _NOT_GENERIC
        stack = self._feed(stack, lit)
        variants = [set(self._sigs[self._full_signature(v)]) for v in ("1", "-1", "1.5", "-1.5")]
        number_terms = set().union(*variants)
        for _ in words[1:]:
            viable = [t for t in self._viable(stack) if t in number_terms]
            if len(viable) > 1 or viable and not all(viable[0] in v for v in variants):
                return _NOT_GENERIC
            if not viable:
                break
            stack = self._feed(stack, viable[0])
        return self._parse_shape(tuple(self.signature(w) for w in words))

    # -- an LALR recogniser over Lark's table
    # Lark's interactive parser copies its value stack (a deep copy) for every trial token,
    # which made a line of N words cost O(N^2). Only the verdict is needed here, so the
    # recogniser keeps just the states, on a persistent stack (a linked list of
    # `(state, parent)` pairs): a trial token shares everything below it and costs O(1).

    def _build_table(self, parse_table: object) -> None:
        from lark.parsers.lalr_analysis import Shift

        rules: dict[object, int] = {}
        reduce: list[tuple[int, str]] = []
        table: dict[int, dict[str, int]] = {}
        for state, row in parse_table.states.items():  # type: ignore[attr-defined]
            out: dict[str, int] = {}
            for sym, (action, arg) in row.items():
                if action is Shift:
                    out[sym] = arg
                else:
                    k = rules.get(id(arg))
                    if k is None:
                        k = rules[id(arg)] = len(reduce)
                        reduce.append((len(arg.expansion), arg.origin.name))
                    out[sym] = ~k
            table[state] = out
        self._table = table
        self._reduce = reduce
        self._start = parse_table.start_states["entity"]  # type: ignore[attr-defined]
        self._end = parse_table.end_states["entity"]  # type: ignore[attr-defined]
        #: Per state, the terminals (and "$END") its row lists.
        self._row_terminals = {
            state: tuple(t for t in row if t == "$END" or t in self.terminals)
            for state, row in table.items()
        }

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
        if t is not None and isinstance(t.pattern, lark.lexer.PatternStr):
            return f"`{t.pattern.value}`"
        return _DESCRIPTIONS.get(terminal, terminal)

    def enum_values(self, terminal: str) -> tuple[str, ...]:
        """The alternatives of an enumeration terminal such as PHF_TYPE."""
        body = self.terminals[terminal].pattern.value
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
    return lark.Lark(grammar_text(), parser="lalr", start="file", lexer="contextual")
