"""Suppression comments: `# mgfe: ignore[CODES]` (next entity) and `# mgfe: ignore-file[CODES]`.

MGF has no end-of-line comments, so an `ignore` comment is its own line directly before the
entity it silences; it covers the whole logical entity, every physical line of a `\\`-continued
one (a suppression anchored on one physical line only is a classic linter trap). Several
suppression comments may be stacked before one entity.
"""

from __future__ import annotations

import bisect
import re
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

from mgfe_lsp.diagnostics import Diagnostic
from mgfe_lsp.rules import suppressions as suppression_rules
from mgfe_lsp.syntax.tree import Kind, ParseResult

_DIRECTIVE = re.compile(r"#[ \t]+mgfe:[ \t]*")
#: Every directive contains this; a file without it has no suppression to scan for.
_MARK = "mgfe:"
_FORM = re.compile(r"(?P<kind>ignore-file|ignore)\[(?P<codes>[^\]\r\n]*)\]")
_TOKEN = re.compile(r"[^\s,]+")
#: Directives other tools own (the formatter's `# mgfe: fmt: off`).
_FOREIGN = ("fmt:",)


@dataclass
class Token:
    code: str
    start: int
    end: int
    used: bool = False


@dataclass
class Suppression:
    kind: str  # "ignore" or "ignore-file"
    node_start: int
    node_end: int
    codes_start: int  # the text between the brackets
    codes_end: int
    tokens: list[Token]
    #: The entity an `ignore` covers (None: not directly before an entity).
    target: tuple[int, int] | None = None


@dataclass
class FileSuppressions:
    path: str
    items: list[Suppression] = field(default_factory=list)
    problems: list[Diagnostic] = field(default_factory=list)
    #: Built on the first `silences` call: file-wide items, and `ignore` items by target.
    _whole: list[Suppression] | None = field(default=None, repr=False)
    _starts: list[int] = field(default_factory=list, repr=False)
    _targets: list[tuple[int, list[Suppression]]] = field(default_factory=list, repr=False)

    def _index(self) -> list[Suppression]:
        by_target: dict[tuple[int, int], list[Suppression]] = {}
        whole = []
        for s in self.items:
            if s.kind != "ignore":
                whole.append(s)
            elif s.target is not None:
                by_target.setdefault(s.target, []).append(s)
        for (start, end), group in sorted(by_target.items()):
            self._starts.append(start)
            self._targets.append((end, group))
        self._whole = whole
        return whole

    def silences(self, d: Diagnostic) -> bool:
        """True (and marks the matching codes used) when a suppression covers `d`."""
        whole = self._whole if self._whole is not None else self._index()
        # Targets are disjoint entities, so at most one group covers the finding's start.
        i = bisect.bisect_right(self._starts, d.start) - 1
        covering = self._targets[i][1] if i >= 0 and d.start < self._targets[i][0] else []
        hit = False
        code = d.code
        for s in (*whole, *covering):
            for t in s.tokens:
                if code.startswith(t.code):
                    t.used = True
                    hit = True
        return hit


def scan(parse: ParseResult, path: str) -> FileSuppressions:
    """Find the suppression comments of one file (and report malformed ones)."""
    out = FileSuppressions(path)
    if _MARK not in parse.text:  # one C-speed search instead of a walk over every node
        return out
    from mgfe_lsp.lint.catalogue import RETIRED, load_rules

    known = [*load_rules(), *RETIRED]  # a retired code is known (it silences nothing now)
    nodes = parse.nodes
    pending: list[Suppression] = []
    for node in nodes:
        if node.kind is Kind.COMMENT:
            m = _DIRECTIVE.match(node.text)
            if m is None:
                pending = []  # another comment in between: no longer "directly before"
                continue
            rest_at = m.end()
            rest = node.text[rest_at:]
            if rest.startswith(_FOREIGN):
                continue
            f = _FORM.match(rest)
            if f is None:
                end = node.start + len(node.text.rstrip("\r\n"))
                out.problems.append(suppression_rules.not_a_suppression(node.start, end, path))
                continue
            cs = node.start + rest_at + f.start("codes")
            tokens = []
            for t in _TOKEN.finditer(f.group("codes")):
                code = t.group().upper()
                start, end = cs + t.start(), cs + t.end()
                problem = suppression_rules.unknown_suppression_code(
                    t.group(), start, end, path, any(c.startswith(code) for c in known)
                )
                if problem is not None:
                    out.problems.append(problem)
                    continue
                tokens.append(Token(code, start, end))
            blanket = suppression_rules.blanket_suppression(
                f.group("codes"), node.start + rest_at, node.start + rest_at + f.end(), path
            )
            if blanket is not None:
                out.problems.append(blanket)
            s = Suppression(f.group("kind"), node.start, node.end, cs, cs + len(f.group("codes")),
                            tokens)  # fmt: skip
            out.items.append(s)
            if s.kind == "ignore":
                pending.append(s)
        elif node.kind in (Kind.ENTITY, Kind.ERROR):
            for s in pending:
                s.target = (node.start, node.end)
            pending = []
        elif pending:  # a blank line or block comment breaks "directly before"
            pending = []
    return out


def unused(fs: FileSuppressions, active: Callable[[str], bool]) -> Iterable[Diagnostic]:
    """MG801 for every code that silenced nothing although its rule ran on this file."""
    for s in fs.items:
        idle = [t for t in s.tokens if not t.used and active(t.code)]
        if not idle:
            continue
        keep = any(t.used or not active(t.code) for t in s.tokens)
        for t in idle:
            yield suppression_rules.unused_suppression(s, t, keep, fs.path)
