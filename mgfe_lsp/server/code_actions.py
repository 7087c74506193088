"""textDocument/codeAction: the quick fixes diagnostics carry (`Diagnostic.fix`; safe ones are
marked preferred, so "fix" shortcuts apply them without a menu), a "suppress this rule here"
action per diagnostic (`# mgfe: ignore[CODE]` on its own line directly above the entity, as
docs/lint.md describes), and `source.fixAll.mgfe`: every safe fix of the document at once
(fixes whose edits overlap an earlier one wait for the next run, as in `mgfe-lint --fix`)."""

from __future__ import annotations

from lsprotocol import types

from mgfe_lsp.diagnostics import Diagnostic
from mgfe_lsp.server.documents import Analysis
from mgfe_lsp.server.publish import to_lsp
from mgfe_lsp.syntax.tree import Kind

FIX_ALL = "source.fixAll.mgfe"
KINDS = [types.CodeActionKind.QuickFix, types.CodeActionKind.SourceFixAll, FIX_ALL]


def _overlaps(a: types.Range, b: types.Range) -> bool:
    def key(p: types.Position) -> tuple[int, int]:
        return p.line, p.character

    return key(a.start) <= key(b.end) and key(b.start) <= key(a.end)


def _edits(analysis: Analysis, path: str, d: Diagnostic) -> list[types.TextEdit]:
    assert d.fix is not None
    return [
        types.TextEdit(range=analysis.range(path, e.start, e.end), new_text=e.new_text)
        for e in d.fix.edits
    ]


def _wanted(only: list[str] | None, kind: str) -> bool:
    return only is None or any(kind == k or kind.startswith(k + ".") for k in only)


def suppression(analysis: Analysis, path: str, uri: str, d: Diagnostic,
                diag: types.Diagnostic) -> types.CodeAction | None:  # fmt: skip
    parse = analysis.parse(path)
    node = parse.node_at(d.start) if parse is not None else None
    if node is None or node.kind not in (Kind.ENTITY, Kind.ERROR):
        return None  # a comment or a blank line: nothing to put a suppression above
    text = node.text
    indent = text[: len(text) - len(text.lstrip(" \t"))]
    eol = "\r\n" if text.endswith("\r\n") else "\r" if text.endswith("\r") else "\n"
    at = analysis.range(path, node.start, node.start)
    edit = types.TextEdit(range=at, new_text=f"{indent}# mgfe: ignore[{d.code}]{eol}")
    return types.CodeAction(
        title=f"Suppress {d.code} here (# mgfe: ignore[{d.code}])",
        kind=types.CodeActionKind.QuickFix,
        diagnostics=[diag],
        edit=types.WorkspaceEdit(changes={uri: [edit]}),
    )


def fix_all(analysis: Analysis, path: str, uri: str) -> types.CodeAction | None:
    taken: list[tuple[int, int]] = []
    edits: list[types.TextEdit] = []
    count = 0
    fixes = [d for d, _ in analysis.kept.get(path, ()) if d.fix and d.fix.safe and d.fix.edits]
    for d in sorted(fixes, key=lambda d: min(e.start for e in d.fix.edits)):  # type: ignore[union-attr]
        spans = [(e.start, e.end) for e in d.fix.edits]  # type: ignore[union-attr]
        if any(a < t1 and t0 < b or (a == b == t0) for a, b in spans for t0, t1 in taken):
            continue
        taken += spans
        edits += _edits(analysis, path, d)
        count += 1
    if not edits:
        return None
    return types.CodeAction(
        title=f"Fix all safely fixable mgfe problems ({count})",
        kind=FIX_ALL,
        edit=types.WorkspaceEdit(changes={uri: edits}),
    )


def code_actions(
    analysis: Analysis,
    path: str,
    uri: str,
    rng: types.Range,
    only: list[str] | None = None,
    rules_url: str = "",
) -> list[types.CodeAction]:
    out = []
    quick = _wanted(only, types.CodeActionKind.QuickFix)
    for d, sev in analysis.kept.get(path, ()) if quick else ():
        diag = to_lsp(analysis, d, sev, rules_url)
        if not _overlaps(diag.range, rng):
            continue
        if d.fix is not None and d.fix.edits:
            out.append(
                types.CodeAction(
                    title=f"{d.fix.title} ({d.code})",
                    kind=types.CodeActionKind.QuickFix,
                    diagnostics=[diag],
                    edit=types.WorkspaceEdit(changes={uri: _edits(analysis, path, d)}),
                    is_preferred=d.fix.safe,
                )
            )
        action = suppression(analysis, path, uri, d, diag)
        if action is not None:
            out.append(action)
    if _wanted(only, FIX_ALL):
        action = fix_all(analysis, path, uri)
        if action is not None:
            out.append(action)
    return out
