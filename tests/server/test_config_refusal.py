"""A project's own mgfe.toml cannot open its workspace; the editor says so, as mgfe-lint does."""

from __future__ import annotations

from pathlib import Path

import pytest
import pytest_lsp
from lsprotocol import types
from pytest_lsp import LanguageClient, client_capabilities
from serverkit import SERVER, accept_registrations, diagnostics, open_doc

pytestmark = [
    pytest.mark.asyncio(loop_scope="module"),
    pytest.mark.filterwarnings("error::pytest_lsp.LspSpecificationWarning"),
]

SCENE = "i ../../lib/lamp.mgf\nv b =\n  p 1 0 0\nv c =\n  p 0 1 0\n"


@pytest.fixture(scope="module")
def workspace(tmp_path_factory: pytest.TempPathFactory) -> Path:
    top = tmp_path_factory.mktemp("refusal")
    (top / "lib").mkdir()
    (top / "lib" / "lamp.mgf").write_text("v a =\n  p 0 0 0\n")
    ws = top / "ws"
    (ws / ".git").mkdir(parents=True)
    (ws / "scenes").mkdir()
    (ws / "mgfe.toml").write_text("allow-outside-workspace = true\n")
    (ws / "scenes" / "a.mgf").write_text(SCENE)
    return ws


@pytest_lsp.fixture(scope="module", config=SERVER)
async def client(lsp_client: LanguageClient, workspace: Path):
    lsp_client.registrations = accept_registrations(lsp_client)  # type: ignore[attr-defined]
    await lsp_client.initialize_session(
        types.InitializeParams(
            capabilities=client_capabilities("visual_studio_code"),
            workspace_folders=[types.WorkspaceFolder(uri=workspace.as_uri(), name="ws")],
        )
    )
    yield
    await lsp_client.shutdown_session()


async def test_refused_opt_in_is_a_warning_and_the_include_stays_unread(
    client: LanguageClient, workspace: Path
) -> None:
    uri = (workspace / "scenes" / "a.mgf").as_uri()
    open_doc(client, uri, SCENE)
    got = await diagnostics(client, uri)
    assert "MG410" in [d.code for d in got]  # the include is refused, not read
    (warning,) = [d for d in got if not d.code]
    assert warning.severity == types.DiagnosticSeverity.Warning
    assert "mgfe.toml: `allow-outside-workspace` is ignored" in warning.message
    assert "--allow-outside-workspace" in warning.message
