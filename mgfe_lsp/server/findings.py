"""The linter's view of a check result: configuration and `# mgfe: ignore[...]` applied.

The server checks with its own loader (keeping the parser's per-line cache an editor relies on,
and the check result hover and completion need), then applies the linter's settings and
suppressions with `mgfe_lsp.lint.engine.apply_settings`, the function the CLI uses, so both
report exactly the same. Geometry checks are not run (yet).
"""

from __future__ import annotations

from mgfe_lsp.diagnostics import Diagnostic, Severity
from mgfe_lsp.lint.config import Resolver
from mgfe_lsp.lint.engine import apply_settings
from mgfe_lsp.semantics.checker import CheckResult

Kept = list[tuple[Diagnostic, Severity]]


def lint_view(result: CheckResult, resolver: Resolver) -> dict[str, Kept]:
    """path -> the diagnostics the linter would report there, with their configured severity."""
    out: dict[str, Kept] = {}
    for d, severity in apply_settings(result.diagnostics, result.parses, resolver,
                                      geometry_ran=False):  # fmt: skip
        out.setdefault(d.path, []).append((d, severity))
    for kept in out.values():
        kept.sort(key=lambda pair: pair[0].sort_key())
    return out
