"""Diagnostics and the rule catalogue: plain data shared by every stage.

A `Rule` is declared next to the code that checks it (ruff style), with a stable code, a
kebab-case name, a default severity and its documentation. Declaring a rule registers it in
`RULES`; `docs/rules.md` is generated from that registry (`python -m mgfe_lsp.lint.catalogue`).
"""

from __future__ import annotations

import enum
import textwrap
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any


class Severity(enum.IntEnum):
    """Ordered so that `a >= b` means "a is at least as bad as b"."""

    HINT = 1
    INFO = 2
    WARNING = 3
    ERROR = 4

    @property
    def label(self) -> str:
        return self.name.lower()

    @classmethod
    def parse(cls, text: str) -> Severity:
        return cls[text.strip().upper()]


#: What each default severity means; every rule's default follows it (docs/rules.md).
SEVERITY_POLICY: dict[Severity, str] = {
    Severity.ERROR: "a conforming reader rejects the line or reads a different scene than the "
    "one written, or the spec forbids it in so many words",
    Severity.WARNING: "readers accept it, but it is almost certainly a mistake or the spec "
    "discourages it",
    Severity.INFO: "a portability or quality note",
    Severity.HINT: "something unused or redundant",
}


@dataclass(frozen=True, slots=True)
class Rule:
    code: str
    name: str
    severity: Severity
    summary: str
    explanation: str = ""
    bad: str = ""
    good: str = ""
    #: Tags for editors: "unnecessary" (fade) or "deprecated".
    tags: tuple[str, ...] = ()
    #: mgflib's verdict for the same input, when it has one ("EARGC", "accepts", ...).
    mgflib: str = ""

    def __post_init__(self) -> None:
        if self.code in RULES and RULES[self.code] != self:
            raise ValueError(f"rule code {self.code} declared twice")
        RULES[self.code] = self

    def doc(self) -> str:
        """The catalogue entry as Markdown (used by `--explain`, hover and docs/rules.md)."""
        parts = [f"## {self.code} `{self.name}` ({self.severity.label})", "", self.summary, ""]
        parts += [f"Default severity: {self.severity.label}, {SEVERITY_POLICY[self.severity]}.",
                  ""]  # fmt: skip
        if self.explanation:
            parts += [textwrap.dedent(self.explanation).strip(), ""]
        if self.mgflib:
            parts += [f"mgflib: {self.mgflib}.", ""]
        if self.bad:
            parts += ["Bad:", "```mgf", self.bad.rstrip("\n"), "```", ""]
        if self.good:
            parts += ["Good:", "```mgf", self.good.rstrip("\n"), "```", ""]
        return "\n".join(parts)


RULES: dict[str, Rule] = {}


@dataclass(frozen=True, slots=True)
class Related:
    """A secondary location: the definition, the includer, the template involved."""

    path: str
    start: int
    end: int
    message: str


@dataclass(frozen=True, slots=True)
class Edit:
    """Replace text[start:end] of `path` with `new_text` (offsets in code points)."""

    start: int
    end: int
    new_text: str


@dataclass(frozen=True, slots=True)
class Fix:
    title: str
    edits: tuple[Edit, ...]
    safe: bool = True


_NO_EXTRA: Mapping[str, Any] = MappingProxyType({})


@dataclass(slots=True)
class Diagnostic:
    """One finding. Positions are code-point offsets into the file's decoded text."""

    rule: Rule
    message: str
    start: int
    end: int
    path: str = ""
    severity: Severity | None = None
    related: tuple[Related, ...] = ()
    fix: Fix | None = None
    #: Include chain, outermost first: (includer path, offset of its `i` line).
    chain: tuple[tuple[str, int], ...] = ()
    # Read-only and shared when empty: an empty dict per finding was a tenth of a lint's memory
    # on a scene of a million unused vertices.
    extra: Mapping[str, Any] = field(default_factory=lambda: _NO_EXTRA)

    @property
    def code(self) -> str:
        return self.rule.code

    @property
    def effective_severity(self) -> Severity:
        return self.severity if self.severity is not None else self.rule.severity

    def sort_key(self) -> tuple[str, int, int, str, str]:
        return (self.path, self.start, self.end, self.rule.code, self.message)
