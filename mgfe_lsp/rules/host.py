"""What a rule's check may ask of the stage that runs it.

A stage (parser, checker, geometry, linter) reads the scene and works out facts; the rule's
check, beside its declaration, decides whether the facts are a finding and words the message.
Checks that report as they go take a `Reporter` (the checker is one, through `values.Host`);
checks of stages that collect findings return an `Issue` for the stage to place.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any, Protocol, TypeVar

from mgfe_lsp.diagnostics import Related, Rule, Severity

#: A finding without its place: the rule and the message.
Issue = tuple[Rule, str]

N = TypeVar("N")
_N_contra = TypeVar("_N_contra", contravariant=True)


class Reporter(Protocol[_N_contra]):
    """Reports findings at an offset range, at one word of an entity or at a whole entity
    (`_N_contra`: the stage's node type; the rules never look inside it)."""

    def report(self, rule: Rule, message: str, start: int, end: int, *,
               related: Iterable[Related] = (), severity: Severity | None = None,
               path: str | None = None) -> None: ...  # fmt: skip

    def at_word(self, node: _N_contra, index: int, rule: Rule, message: str, **kw: Any) -> None: ...

    def at_node(self, node: _N_contra, rule: Rule, message: str, **kw: Any) -> None: ...
