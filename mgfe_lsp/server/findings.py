"""The linter's view of a check result: configuration and `# mgfe: ignore[...]` applied.

`mgfe_lsp.lint.engine.lint_component` does the same for the CLI, but it builds its own loader
(and so a fresh parser, losing the per-line cache an editor relies on) and returns findings
without the check result that hover and completion need. So the server checks with its own
loader and applies the linter's own pieces here: `Resolver` settings, `suppress.scan`,
`FileSuppressions.silences` and `suppress.unused`. Geometry checks are not run (yet).
"""

from __future__ import annotations

from collections.abc import Callable

from mgfe_lsp.diagnostics import Diagnostic, Severity
from mgfe_lsp.lint import suppress
from mgfe_lsp.lint.catalogue import geometry_codes, load_rules
from mgfe_lsp.lint.config import Resolver, Settings
from mgfe_lsp.semantics.checker import CheckResult

Kept = list[tuple[Diagnostic, Severity]]


def _active(settings: Settings) -> Callable[[str], bool]:
    """Does a suppression code name a rule that ran (so that an unused one is worth a word)?"""
    codes = sorted(load_rules())
    geo = geometry_codes()

    def is_active(sel: str) -> bool:
        return any(c.startswith(sel) and settings.enabled(c) and c not in geo for c in codes)

    return is_active


def lint_view(result: CheckResult, resolver: Resolver) -> dict[str, Kept]:
    """path -> the diagnostics the linter would report there, with their configured severity."""
    sups = {path: suppress.scan(parse, path) for path, parse in result.parses.items()}
    out: dict[str, Kept] = {}

    def consider(d: Diagnostic, settings: Settings) -> None:
        if not settings.enabled(d.code):
            return
        fs = sups.get(d.path)
        if fs is not None and fs.items and fs.silences(d):
            return
        out.setdefault(d.path, []).append((d, settings.severity_for(d.code, d.effective_severity)))

    for d in result.diagnostics:
        consider(d, resolver.for_file(d.path))
    for path, fs in sups.items():
        if fs.items or fs.problems:
            settings = resolver.for_file(path)
            for d in [*fs.problems, *suppress.unused(fs, _active(settings))]:
                consider(d, settings)
    for kept in out.values():
        kept.sort(key=lambda pair: pair[0].sort_key())
    return out
