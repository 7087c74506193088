"""A fragment is checked in its includer's context once the workspace folder is known."""

from __future__ import annotations

from pathlib import Path

import pytest
import pytest_lsp
from lsprotocol import types
from pytest_lsp import LanguageClient, client_capabilities
from serverkit import SERVER, accept_registrations, diagnostics, doc_id, open_doc, pos

pytestmark = [
    pytest.mark.asyncio(loop_scope="module"),
    pytest.mark.filterwarnings("error::pytest_lsp.LspSpecificationWarning"),
]

MAIN = "m paint =\n  rd .5\nv a =\n  p 0 0 0\nv b =\n  p 1 0 0\nv c =\n  p 0 1 0\ni sub/part.mgf\n"
PART = "m paint\nf a b c\n"


@pytest.fixture(scope="module")
def workspace(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("ws")
    (root / "sub").mkdir()
    (root / "main.mgf").write_text(MAIN, encoding="utf-8")
    (root / "sub" / "part.mgf").write_text(PART, encoding="utf-8")
    (root / "unrelated.mgf").write_text("v z =\n  p 0 0 0\n", encoding="utf-8")
    return root


@pytest_lsp.fixture(scope="module", params=["alone", "in workspace"], config=SERVER)
async def client(request: pytest.FixtureRequest, lsp_client: LanguageClient, workspace: Path):
    folders = None
    if request.param == "in workspace":
        folders = [types.WorkspaceFolder(uri=workspace.as_uri(), name="ws")]
    lsp_client.mode = request.param  # type: ignore[attr-defined]
    lsp_client.registrations = accept_registrations(lsp_client)  # type: ignore[attr-defined]
    await lsp_client.initialize_session(
        types.InitializeParams(
            capabilities=client_capabilities("visual_studio_code"), workspace_folders=folders
        )
    )
    yield
    await lsp_client.shutdown_session()


async def test_fragment_undefined_only_without_its_includer(
    client: LanguageClient, workspace: Path
) -> None:
    uri = (workspace / "sub" / "part.mgf").as_uri()
    open_doc(client, uri, PART)
    codes = sorted(d.code for d in await diagnostics(client, uri))
    if client.mode == "alone":  # type: ignore[attr-defined]
        assert codes == ["MG201", "MG201", "MG201", "MG203"]  # three vertices, one material
    else:
        assert codes == []
        # and the includer's names resolve: go to definition lands in main.mgf
        loc = await client.text_document_definition_async(
            types.DefinitionParams(text_document=doc_id(uri), position=pos(1, 2))
        )
        assert loc.uri == (workspace / "main.mgf").as_uri()
        assert loc.range.start == pos(2, 2)
