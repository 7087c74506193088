"""textDocument/codeAction: the quick fixes diagnostics carry (`Diagnostic.fix`); safe fixes are
marked preferred, so "fix" shortcuts apply them without a menu."""

from __future__ import annotations

from lsprotocol import types

from mgfe_lsp.server.diagnostics import to_lsp
from mgfe_lsp.server.documents import Analysis


def _overlaps(a: types.Range, b: types.Range) -> bool:
    def key(p: types.Position) -> tuple[int, int]:
        return p.line, p.character

    return key(a.start) <= key(b.end) and key(b.start) <= key(a.end)


def quick_fixes(
    analysis: Analysis, path: str, uri: str, rng: types.Range, rules_url: str = ""
) -> list[types.CodeAction]:
    out = []
    for d, sev in analysis.kept.get(path, ()):
        if d.fix is None or not d.fix.edits:
            continue
        diag = to_lsp(analysis, d, sev, rules_url)
        if not _overlaps(diag.range, rng):
            continue
        edits = [
            types.TextEdit(range=analysis.range(path, e.start, e.end), new_text=e.new_text)
            for e in d.fix.edits
        ]
        out.append(
            types.CodeAction(
                title=f"{d.fix.title} ({d.code})",
                kind=types.CodeActionKind.QuickFix,
                diagnostics=[diag],
                edit=types.WorkspaceEdit(changes={uri: edits}),
                is_preferred=d.fix.safe,
            )
        )
    return out
