"""The linter's view of a check result: configuration and `# mgfe: ignore[...]` applied.

The server checks with its own loader (keeping the parser's per-line cache an editor relies on,
and the check result hover and completion need), then applies the linter's settings and
suppressions with `mgfe_lsp.lint.engine.apply_settings`, the function the CLI uses, so both
report exactly the same.

`lint_view` is what a check publishes at once: the checker's findings, as `mgfe-lint
--no-geometry` reports them. `geometry_view` is what the server publishes after its geometry
pass (in a thread of its own, once typing pauses): the same plus the geometry checks (MG6xx),
as `mgfe-lint` reports them, unused-suppression findings for geometry codes included. The
server's checks record no primitives (they resume from checkpoints, which primitives would not
follow), so the pass first walks the component once more, recording them, over the parses
that check read.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from typing import TYPE_CHECKING

from mgfe_lsp.diagnostics import Diagnostic, Severity
from mgfe_lsp.lint.config import Resolver
from mgfe_lsp.lint.engine import apply_settings, with_include_chains
from mgfe_lsp.semantics.checker import Checker, CheckResult, check_files
from mgfe_lsp.semantics.resume import Cancelled, LiveLoader
from mgfe_lsp.syntax.parser import Parser
from mgfe_lsp.workspace import files

if TYPE_CHECKING:
    from mgfe_lsp.semantics.scene import Primitive
    from mgfe_lsp.syntax.tree import Node

Kept = list[tuple[Diagnostic, Severity]]
#: The collecting walk polls `cancel` every _POLL_MASK + 1 entities.
_POLL_MASK = 31


def _by_path(pairs: Iterable[tuple[Diagnostic, Severity]]) -> dict[str, Kept]:
    out: dict[str, Kept] = {}
    for d, severity in pairs:
        out.setdefault(d.path, []).append((d, severity))
    for kept in out.values():
        kept.sort(key=lambda pair: pair[0].sort_key())
    return out


def lint_view(result: CheckResult, resolver: Resolver) -> dict[str, Kept]:
    """path -> the diagnostics the linter would report there without geometry, with their
    configured severity."""
    return _by_path(apply_settings(result.diagnostics, result.parses, resolver,
                                   geometry_ran=False))  # fmt: skip


def geometry_view(
    paths: Sequence[str],
    result: CheckResult,
    resolver: Resolver,
    texts: dict[str, str],
    cancel: Callable[[], bool],
    allow_outside: bool = False,
) -> dict[str, Kept]:
    """`lint_view` with the geometry checks of the component `paths` (checked as `result`):
    path -> what `mgfe-lint` reports there. Raises `Cancelled` once `cancel()` is true."""
    from mgfe_lsp.geometry import check_primitives

    prims = _primitives(paths, result, resolver, texts, cancel, allow_outside)
    found = with_include_chains(check_primitives(prims, cancel=cancel), result) if prims else []
    return _by_path(apply_settings([*result.diagnostics, *found], result.parses, resolver,
                                   geometry_ran=True))  # fmt: skip


class _Collecting(Checker):
    """A plain checker that records primitives and stops (`Cancelled`) once `cancel()` is
    true, polled every few entities."""

    def __init__(self, loader: LiveLoader, cancel: Callable[[], bool]) -> None:
        super().__init__(loader, collect=True)
        count = 0

        def polled(
            handler: Callable[[Node, tuple[str, ...]], None],
        ) -> Callable[[Node, tuple[str, ...]], None]:
            def run(node: Node, words: tuple[str, ...]) -> None:
                nonlocal count
                count += 1
                if not count & _POLL_MASK and cancel():
                    raise Cancelled
                handler(node, words)

            return run

        self._handlers = {k: polled(h) for k, h in self._handlers.items()}


def _primitives(
    paths: Sequence[str],
    result: CheckResult,
    resolver: Resolver,
    texts: dict[str, str],
    cancel: Callable[[], bool],
    allow_outside: bool,
) -> list[Primitive]:
    """The component's primitives, from a walk over the parses `result` read: nothing is parsed
    again, and the parser (whose line cache the check thread owns) is not touched."""
    scopes = files.Scopes(allow_outside=allow_outside, settings=resolver.scope_settings)
    loader = LiveLoader(overlays=dict(texts), parser=Parser(line_cache=False), scope_for=scopes)
    loader.live = dict(result.parses)
    return check_files(paths, loader=loader, make=lambda: _Collecting(loader, cancel)).primitives
