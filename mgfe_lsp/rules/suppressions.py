"""MG8xx suppressions: the linter's own `# mgfe: ignore[...]` comments.

Each rule is declared once, here; its constant is named after the rule.
"""

from __future__ import annotations

from mgfe_lsp.diagnostics import Rule, Severity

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
UNKNOWN_SUPPRESSION_CODE = Rule(
    "MG802", "unknown-suppression-code", Severity.WARNING,
    "A suppression comment names a code that no rule has.",
    """
    `# mgfe: ignore[MG2O1]` (a letter O) silences nothing and says nothing; codes are matched
    exactly or as prefixes of existing codes (`MG3` for the whole values family).
    """,
    bad="# mgfe: ignore[MG999]\nsph c 1\n", good="# mgfe: ignore[MG201]\nf a b c\n",
)  # fmt: skip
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
