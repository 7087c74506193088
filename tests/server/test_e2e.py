"""The real server over stdio, driven by pytest-lsp as VS Code 1.65 (push diagnostics, UTF-16).

One server for the module (starting a process per test would dominate the run time); each test
opens documents of its own URI, so tests do not see each other's diagnostics.
"""

from __future__ import annotations

from pathlib import Path

import pytest
import pytest_lsp
from lsprotocol import types
from pytest_lsp import LanguageClient, client_capabilities
from serverkit import (
    CORPUS,
    SERVER,
    accept_registrations,
    diagnostics,
    doc_id,
    open_doc,
    pos,
    wait_until,
)

pytestmark = [
    pytest.mark.asyncio(loop_scope="module"),
    pytest.mark.filterwarnings("error::pytest_lsp.LspSpecificationWarning"),
]

SCENE = "v a =\n\tp 0 0 0\nv b =\n\tp 1 0 0\nv c =\n\tp 0 1 0\n"


@pytest_lsp.fixture(scope="module", config=SERVER)
async def client(lsp_client: LanguageClient, tmp_path_factory: pytest.TempPathFactory):
    lsp_client.tmp = tmp_path_factory.mktemp("docs")  # type: ignore[attr-defined]
    lsp_client.registrations = accept_registrations(lsp_client)  # type: ignore[attr-defined]
    lsp_client.init_result = await lsp_client.initialize_session(  # type: ignore[attr-defined]
        types.InitializeParams(capabilities=client_capabilities("visual_studio_code"))
    )
    yield
    await lsp_client.shutdown_session()


def uri_of(client: LanguageClient, name: str) -> str:
    return (Path(client.tmp) / name).as_uri()  # type: ignore[attr-defined]


async def test_initialize_advertises_features(client: LanguageClient) -> None:
    result = client.init_result  # type: ignore[attr-defined]
    caps = result.capabilities
    assert result.server_info.name == "mgfe-lsp"
    assert caps.text_document_sync.change == types.TextDocumentSyncKind.Incremental
    assert caps.position_encoding == "utf-16"
    for provider in ("hover_provider", "completion_provider", "definition_provider",
                     "document_symbol_provider", "code_action_provider",
                     "document_formatting_provider", "document_range_formatting_provider",
                     "diagnostic_provider"):  # fmt: skip
        assert getattr(caps, provider), provider


async def test_diagnostic_at_exact_range_then_fixed_by_an_edit(client: LanguageClient) -> None:
    path = CORPUS / "invalid" / "undefined_vertex.mgf"
    uri, text = path.as_uri(), path.read_text(encoding="utf-8")
    open_doc(client, uri, text)
    (d,) = [d for d in await diagnostics(client, uri) if d.code == "MG201"]
    line = text.splitlines().index("f a b zz")
    col = text.splitlines()[line].index("zz")
    assert d.range == types.Range(start=pos(line, col), end=pos(line, col + 2))
    assert d.severity == types.DiagnosticSeverity.Error and d.source == "mgfe"
    assert "`zz`" in d.message
    # An incremental edit: replace `zz` by `c`.
    client.text_document_did_change(
        types.DidChangeTextDocumentParams(
            text_document=types.VersionedTextDocumentIdentifier(uri=uri, version=2),
            content_changes=[
                types.TextDocumentContentChangePartial(
                    range=types.Range(start=pos(line, col), end=pos(line, col + 2)), text="c"
                )
            ],
        )
    )
    await wait_until(lambda: len(client.diagnostics[uri]) == 0, "the diagnostics to clear")
    assert list(client.diagnostics[uri]) == []


async def test_utf16_columns_after_a_non_bmp_character(client: LanguageClient) -> None:
    uri = uri_of(client, "emoji.mgf")
    open_doc(client, uri, SCENE + "f a b c \U0001f600 zz\n")
    found = {d.message: d.range for d in await diagnostics(client, uri)}
    # Code points: the emoji is at 8, `zz` at 10; in UTF-16 the emoji takes two units.
    assert found["undefined vertex `zz`"] == types.Range(start=pos(6, 11), end=pos(6, 13))
    assert found["undefined vertex `\U0001f600`"] == types.Range(start=pos(6, 8), end=pos(6, 10))


async def test_related_information_and_unnecessary_tag(client: LanguageClient) -> None:
    uri = uri_of(client, "unused.mgf")
    open_doc(client, uri, SCENE + "f a b b\n")
    (d,) = [d for d in await diagnostics(client, uri) if d.code == "MG211"]
    assert types.DiagnosticTag.Unnecessary in d.tags
    assert d.range.start.line == 4  # `v c =`


async def test_hover_on_a_keyword_and_on_a_name(client: LanguageClient) -> None:
    uri = uri_of(client, "hover.mgf")
    open_doc(client, uri, SCENE + "f a b c\n")
    await diagnostics(client, uri)
    on_f = await client.text_document_hover_async(
        types.HoverParams(text_document=doc_id(uri), position=pos(6, 0))
    )
    assert "f v1 v2 v3 [vn...]" in on_f.contents.value
    on_b = await client.text_document_hover_async(
        types.HoverParams(text_document=doc_id(uri), position=pos(6, 4))
    )
    assert "v b =" in on_b.contents.value and "line 3" in on_b.contents.value
    assert on_b.range == types.Range(start=pos(6, 4), end=pos(6, 5))


async def test_hover_on_a_rule_code_in_a_suppression(client: LanguageClient) -> None:
    uri = uri_of(client, "suppressed.mgf")
    open_doc(client, uri, SCENE + "# mgfe: ignore[MG201]\nf a b zz\n")
    assert not [d for d in await diagnostics(client, uri) if d.code == "MG201"]
    h = await client.text_document_hover_async(
        types.HoverParams(text_document=doc_id(uri), position=pos(6, 17))
    )
    assert h.contents.value.startswith("## MG201 `undefined-vertex`")


async def test_completion_offers_defined_vertices_after_f(client: LanguageClient) -> None:
    uri = uri_of(client, "complete.mgf")
    open_doc(client, uri, SCENE + "m paint =\nf \n")
    await diagnostics(client, uri)
    result = await client.text_document_completion_async(
        types.CompletionParams(text_document=doc_id(uri), position=pos(7, 2))
    )
    assert {i.label for i in result.items} == {"a", "b", "c"}
    keywords = await client.text_document_completion_async(
        types.CompletionParams(text_document=doc_id(uri), position=pos(7, 0))
    )
    labels = {i.label for i in keywords.items}
    assert {"f", "sph", "v"} <= labels and "rectprism" not in labels  # MGFE-only: not in .mgf


async def test_formatting_returns_minimal_edits(client: LanguageClient) -> None:
    uri = uri_of(client, "fmt.mgf")
    open_doc(client, uri, SCENE.replace("\t", "  ") + "f  a b c\n")  # house style but one gap
    edits = await client.text_document_formatting_async(
        types.DocumentFormattingParams(
            text_document=doc_id(uri),
            options=types.FormattingOptions(tab_size=4, insert_spaces=True),
        )
    )
    assert [(e.range, e.new_text) for e in edits] == [
        (types.Range(start=pos(6, 1), end=pos(6, 3)), " ")
    ]


async def test_formatting_refuses_a_file_with_syntax_errors(client: LanguageClient) -> None:
    uri = uri_of(client, "broken.mgf")
    open_doc(client, uri, SCENE + "f  a b c\np 1 2\n")
    edits = await client.text_document_formatting_async(
        types.DocumentFormattingParams(
            text_document=doc_id(uri),
            options=types.FormattingOptions(tab_size=2, insert_spaces=True),
        )
    )
    assert edits is None
    await wait_until(
        lambda: any("broken.mgf: not formatted" in m.message for m in client.log_messages),
        "the refusal to be logged",
    )


async def test_code_action_offers_the_comment_fix(client: LanguageClient) -> None:
    path = CORPUS / "invalid" / "comment_no_blank.mgf"
    uri = path.as_uri()
    open_doc(client, uri, path.read_text(encoding="utf-8"))
    (d,) = [d for d in await diagnostics(client, uri) if d.code == "MG102"]
    actions = await client.text_document_code_action_async(
        types.CodeActionParams(
            text_document=doc_id(uri),
            range=d.range,
            context=types.CodeActionContext(diagnostics=[d]),
        )
    )
    # the fix, the suppression, then the whole document's safe fixes
    assert [a.kind for a in actions] == ["quickfix", "quickfix", "source.fixAll.mgfe"]
    assert actions[1].title.startswith("Suppress MG102 here")
    action = actions[0]
    assert action.is_preferred
    assert list(action.edit.changes[uri]) == [
        types.TextEdit(range=types.Range(start=pos(2, 1), end=pos(2, 1)), new_text=" ")
    ]


async def test_go_to_definition_of_a_vertex(client: LanguageClient) -> None:
    uri = uri_of(client, "definition.mgf")
    open_doc(client, uri, SCENE + "f a b c\n")
    await diagnostics(client, uri)
    loc = await client.text_document_definition_async(
        types.DefinitionParams(text_document=doc_id(uri), position=pos(6, 6))
    )
    assert loc.uri == uri and loc.range == types.Range(start=pos(4, 2), end=pos(4, 3))


async def test_document_symbols_nest_under_objects(client: LanguageClient) -> None:
    uri = uri_of(client, "symbols.mgf")
    open_doc(client, uri, "m paint =\n\trd .5\no box\n" + SCENE + "f a b c\no\n")
    await diagnostics(client, uri)
    syms = await client.text_document_document_symbol_async(
        types.DocumentSymbolParams(text_document=doc_id(uri))
    )
    assert [(s.name, s.detail) for s in syms] == [
        ("paint", "material"),
        ("box", "object, 3 vertices, 1 surface"),
    ]
    box = syms[1]
    assert not box.children
    assert box.range == types.Range(start=pos(2, 0), end=pos(10, 1))


async def test_pull_diagnostics_with_result_ids(client: LanguageClient) -> None:
    uri = uri_of(client, "pull.mgf")
    open_doc(client, uri, SCENE + "f a b zz\n")
    report = await client.text_document_diagnostic_async(
        types.DocumentDiagnosticParams(text_document=doc_id(uri))
    )
    assert report.kind == "full" and sorted(d.code for d in report.items) == ["MG201", "MG211"]
    again = await client.text_document_diagnostic_async(
        types.DocumentDiagnosticParams(
            text_document=doc_id(uri), previous_result_id=report.result_id
        )
    )
    assert again.kind == "unchanged"


async def test_close_clears_and_unknown_documents_answer_nothing(client: LanguageClient) -> None:
    uri = uri_of(client, "closed.mgf")
    open_doc(client, uri, SCENE + "f a b zz\n")
    assert await diagnostics(client, uri)
    client.text_document_did_close(types.DidCloseTextDocumentParams(text_document=doc_id(uri)))
    await wait_until(lambda: len(client.diagnostics[uri]) == 0, "the diagnostics to clear")
    h = await client.text_document_hover_async(
        types.HoverParams(text_document=doc_id(uri), position=pos(0, 0))
    )
    assert h is None
