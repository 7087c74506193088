"""MG8xx suppressions: the linter's own `# mgfe: ignore[...]` comments.

Each rule is declared once, here, followed by its check; its constant is named after the rule.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol

from mgfe_lsp.diagnostics import Diagnostic, Edit, Fix, Rule, Severity


class Code(Protocol):
    """One code of a suppression comment, where it is written."""

    @property
    def code(self) -> str: ...

    @property
    def start(self) -> int: ...

    @property
    def end(self) -> int: ...


class Directive(Protocol):
    """A suppression comment: its kind, the entity it applies to and where its parts are."""

    @property
    def kind(self) -> str: ...

    @property
    def target(self) -> tuple[int, int] | None: ...

    @property
    def node_start(self) -> int: ...

    @property
    def node_end(self) -> int: ...

    @property
    def codes_start(self) -> int: ...

    @property
    def codes_end(self) -> int: ...

    @property
    def tokens(self) -> Sequence[Code]: ...


UNUSED_SUPPRESSION = Rule(
    "MG801", "unused-suppression", Severity.WARNING,
    "A `# mgfe: ignore[...]` or `# mgfe: ignore-file[...]` comment silences nothing.",
    """
    Suppressions that no longer match a finding hide nothing today but will hide a real problem
    tomorrow, so they are reported. Codes of rules that are not enabled for the file (by
    `select`/`ignore`, or geometry with `--no-geometry`) are not reported. An `ignore` comment
    must be its own line directly before the entity (MGF has no end-of-line comments); one
    followed by anything else is reported too. The fix removes the unused codes, or the whole
    comment when none is used.
    """,
    bad="# mgfe: ignore[MG201]\nv a =\n  p 0 0 0\nv b =\n  p 1 0 0\nv c =\n  p 0 1 0\nf a b c\n",
    good="v a =\n  p 0 0 0\nv b =\n  p 1 0 0\nv c =\n  p 0 1 0\nf a b c\n",
    tags=("unnecessary",),
)  # fmt: skip


def unused_suppression(s: Directive, t: Code, keep: bool, path: str) -> Diagnostic:
    """A code `t` of `s` that silenced nothing although its rule ran; `keep`: other codes of
    `s` are still needed (the fix then removes only this one)."""
    if s.kind == "ignore" and s.target is None:
        msg = f"`{t.code}`: this suppression is not directly before an entity"
        fix = Fix("remove the suppression comment", (Edit(s.node_start, s.node_end, ""),),
                  safe=False)  # fmt: skip
    else:
        where = "in this file" if s.kind == "ignore-file" else "on the next entity"
        msg = f"`{t.code}` silences nothing {where}"
        if keep:
            others = [k for k in s.tokens if k is not t]
            fix = Fix(f"remove `{t.code}` from the suppression",
                      (Edit(s.codes_start, s.codes_end,
                            ", ".join(k.code for k in others)),))  # fmt: skip
        else:
            fix = Fix("remove the unused suppression comment",
                      (Edit(s.node_start, s.node_end, ""),))  # fmt: skip
    return Diagnostic(UNUSED_SUPPRESSION, msg, t.start, t.end, path, fix=fix)


UNKNOWN_SUPPRESSION_CODE = Rule(
    "MG802", "unknown-suppression-code", Severity.WARNING,
    "A suppression comment names a code that no rule has.",
    """
    `# mgfe: ignore[MG2O1]` (a letter O) silences nothing and says nothing; codes are matched
    exactly or as prefixes of existing codes (`MG3` for the whole values family).
    """,
    bad="# mgfe: ignore[MG999]\nsph c 1\n", good="# mgfe: ignore[MG201]\nf a b c\n",
)  # fmt: skip


def unknown_suppression_code(word: str, start: int, end: int, path: str, known: bool
                             ) -> Diagnostic | None:  # fmt: skip
    """A code word of a suppression; `known`: some rule code starts with it."""
    if known:
        return None
    return Diagnostic(UNKNOWN_SUPPRESSION_CODE, f"`{word}` is not a rule code or prefix",
                      start, end, path)  # fmt: skip


MALFORMED_SUPPRESSION = Rule(
    "MG803", "malformed-suppression", Severity.WARNING,
    "A comment starts with `mgfe:` but is not a suppression the linter understands.",
    """
    The forms are `# mgfe: ignore[CODE,...]` (the next entity) and `# mgfe: ignore-file[CODE,...]`
    (the whole file); `# mgfe: ignore` without codes, `noqa` or a misspelt directive silence
    nothing, so they are reported instead of being silently ignored.
    """,
    bad="# mgfe: ignore MG201\nf a b c\n", good="# mgfe: ignore[MG201]\nf a b c\n",
)  # fmt: skip


def not_a_suppression(start: int, end: int, path: str) -> Diagnostic:
    """A `# mgfe:` comment (at start:end) that is no suppression directive."""
    return Diagnostic(MALFORMED_SUPPRESSION, "not a suppression: write `# mgfe: ignore[CODE]` "
                      "or `# mgfe: ignore-file[CODE]`", start, end, path)  # fmt: skip


def blanket_suppression(codes: str, start: int, end: int, path: str) -> Diagnostic | None:
    """A suppression directive (at start:end) and the text of its code list."""
    if codes.strip():
        return None
    return Diagnostic(MALFORMED_SUPPRESSION, "a suppression needs at least one code (blanket "
                      "suppressions hide too much)", start, end, path)  # fmt: skip
