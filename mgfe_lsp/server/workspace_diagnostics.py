"""workspace/diagnostic: the diagnostics of every file the server checks (the open documents,
the files they include and the workspace files that include them), each with a result id, so
a client that pulls them learns about a fragment's problems before opening it."""

from __future__ import annotations

from lsprotocol import types

from mgfe_lsp.server import publish as diag
from mgfe_lsp.server.documents import Analysis, path_to_uri


def report(
    analysis: Analysis, previous: dict[str, str], rules_url: str, published: dict[str, str]
) -> types.WorkspaceDiagnosticReport:
    items: list[types.WorkspaceFullDocumentDiagnosticReport
                | types.WorkspaceUnchangedDocumentDiagnosticReport] = []  # fmt: skip
    for path in sorted(analysis.results):
        uri = path_to_uri(path)
        found = diag.for_path(analysis, path, rules_url)
        version = analysis.versions.get(path)
        rid = diag.result_id(version, found)
        if uri in published:
            published[uri] = rid  # an open document: its pull and this report agree
        if previous.get(uri) == rid:
            items.append(types.WorkspaceUnchangedDocumentDiagnosticReport(
                uri=uri, version=version, result_id=rid))  # fmt: skip
        else:
            items.append(types.WorkspaceFullDocumentDiagnosticReport(
                uri=uri, version=version, items=found, result_id=rid))  # fmt: skip
    return types.WorkspaceDiagnosticReport(items=items)
