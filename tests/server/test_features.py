"""The rest of the feature table over stdio (pytest-lsp as VS Code 1.65 plus the capabilities a
current client adds): signature help, semantic tokens, folding, selection ranges, links,
colours, inlay hints, workspace symbols and diagnostics, configuration, watched-file
registration, path and object completion, fix-all, suppression and the preview request."""

from __future__ import annotations

import base64
import struct
import zlib
from pathlib import Path

import pytest
import pytest_lsp
from lsprotocol import types
from pytest_lsp import LanguageClient, client_capabilities
from serverkit import (
    CORPUS,
    SERVER,
    accept_registrations,
    doc_id,
    open_doc,
    pos,
    wait_until,
)

pytestmark = [
    pytest.mark.asyncio(loop_scope="module"),
    pytest.mark.filterwarnings("error::pytest_lsp.LspSpecificationWarning"),
]

SCENE = """# a scene for the feature tests
m red =
\tc
\t\tcxy .64 .33
\trd .5
c warm =
\tcct 2700
v a =
\tp 0 0 0
v b =
\tp 1 0 0
v c =
\tp 0 1 0
o lamp
xf -t 0 0 2 -a 3 -t 1 0 0
sph a 0.25
f a b c
xf
o
cyl a 0.1 b
i sub/lamp.mgf
"""


@pytest.fixture(scope="module")
def workspace(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("feat")
    (root / "sub").mkdir()
    (root / "sub" / "lamp.mgf").write_text("# a fragment\nm red\nf a b c\n", encoding="utf-8")
    (root / "sub" / "shade.mgf").write_text("m shade =\n\trd .1\n", encoding="utf-8")
    (root / "lum.ies").write_text("IESNA:LM-63-1995\n", encoding="utf-8")
    (root / "scene.mgf").write_text(SCENE, encoding="utf-8")
    return root


@pytest_lsp.fixture(scope="module", config=SERVER)
async def client(lsp_client: LanguageClient, workspace: Path):
    caps = client_capabilities("visual_studio_code")
    caps.text_document.diagnostic = types.DiagnosticClientCapabilities(dynamic_registration=False)
    lsp_client.registrations = accept_registrations(lsp_client)  # type: ignore[attr-defined]
    lsp_client.set_configuration({"inlayHints": {"worldPositions": False}}, section="mgfe")
    lsp_client.init_result = await lsp_client.initialize_session(  # type: ignore[attr-defined]
        types.InitializeParams(
            capabilities=caps,
            workspace_folders=[types.WorkspaceFolder(uri=workspace.as_uri(), name="feat")],
        )
    )
    open_doc(lsp_client, (workspace / "scene.mgf").as_uri(), SCENE)
    yield
    await lsp_client.shutdown_session()


def scene_uri(workspace: Path) -> str:
    return (workspace / "scene.mgf").as_uri()


LINES = SCENE.splitlines()


def ln(text: str) -> int:
    return LINES.index(text)


async def test_capabilities_and_watched_file_registration(client: LanguageClient) -> None:
    caps = client.init_result.capabilities  # type: ignore[attr-defined]
    for provider in ("references_provider", "document_highlight_provider", "rename_provider",
                     "signature_help_provider", "semantic_tokens_provider",
                     "folding_range_provider", "selection_range_provider",
                     "document_link_provider", "color_provider", "inlay_hint_provider",
                     "workspace_symbol_provider", "declaration_provider"):  # fmt: skip
        assert getattr(caps, provider), provider
    assert caps.diagnostic_provider.workspace_diagnostics
    assert "source.fixAll.mgfe" in caps.code_action_provider.code_action_kinds
    await wait_until(lambda: client.registrations, "the watcher registration")  # type: ignore[attr-defined]
    (reg,) = client.registrations  # type: ignore[attr-defined]
    assert reg.method == "workspace/didChangeWatchedFiles"
    globs = [w["globPattern"] for w in reg.register_options["watchers"]]
    assert "**/*.mgf" in globs and "**/mgfe.toml" in globs


async def test_signature_help_marks_the_argument_being_typed(
    client: LanguageClient, workspace: Path
) -> None:
    uri = scene_uri(workspace)
    got = await client.text_document_signature_help_async(
        types.SignatureHelpParams(text_document=doc_id(uri), position=pos(ln("cyl a 0.1 b"), 6))
    )
    sig = got.signatures[got.active_signature]
    assert sig.label == "cyl v1 radius v2" and got.active_parameter == 1
    start, end = sig.parameters[got.active_parameter].label
    assert sig.label[start:end] == "radius"


async def test_semantic_tokens_full_delta_and_range(
    client: LanguageClient, workspace: Path
) -> None:
    uri = scene_uri(workspace)
    legend = client.init_result.capabilities.semantic_tokens_provider.legend  # type: ignore[attr-defined]
    full = await client.text_document_semantic_tokens_full_async(
        types.SemanticTokensParams(text_document=doc_id(uri))
    )
    data = full.data
    assert len(data) % 5 == 0
    toks, line, col = [], 0, 0
    for i in range(0, len(data), 5):
        dl, dc, length, ttype, mods = data[i : i + 5]
        line, col = line + dl, (col + dc if dl == 0 else dc)
        toks.append((line, LINES[line][col : col + length], legend.token_types[ttype], mods))
    assert (0, "# a scene for the feature tests", "comment", 0) in toks
    assert (ln("v a ="), "a", "variable", 1) in toks  # a definition
    assert (ln("sph a 0.25"), "a", "variable", 0) in toks
    assert (ln("sph a 0.25"), "0.25", "number", 0) in toks
    assert (ln("m red ="), "red", "type", 1) in toks
    assert (ln("i sub/lamp.mgf"), "sub/lamp.mgf", "string", 0) in toks
    assert (ln("xf -t 0 0 2 -a 3 -t 1 0 0"), "-a", "parameter", 0) in toks
    same = await client.text_document_semantic_tokens_full_delta_async(
        types.SemanticTokensDeltaParams(
            text_document=doc_id(uri), previous_result_id=full.result_id
        )
    )
    assert list(same.edits) == [] and same.result_id == full.result_id
    part = await client.text_document_semantic_tokens_range_async(
        types.SemanticTokensRangeParams(
            text_document=doc_id(uri),
            range=types.Range(start=pos(ln("v a ="), 0), end=pos(ln("v a ="), 5)),
        )
    )
    assert list(part.data[:5]) == [ln("v a ="), 0, 1, legend.token_types.index("keyword"), 0]


async def test_folding_and_selection_ranges(client: LanguageClient, workspace: Path) -> None:
    uri = scene_uri(workspace)
    folds = await client.text_document_folding_range_async(
        types.FoldingRangeParams(text_document=doc_id(uri))
    )
    spans = {(f.start_line, f.end_line) for f in folds}
    assert (ln("o lamp"), ln("o") - 1) in spans  # the object; its closing line stays visible
    assert (ln("xf -t 0 0 2 -a 3 -t 1 0 0"), ln("xf") - 1) in spans
    assert (ln("m red ="), ln("\trd .5")) in spans  # a material's body
    sel = await client.text_document_selection_range_async(
        types.SelectionRangeParams(text_document=doc_id(uri), positions=[pos(ln("sph a 0.25"), 4)])
    )
    chain, s = [], sel[0]
    while s is not None:
        chain.append((s.range.start.line, s.range.start.character, s.range.end.line))
        s = s.parent
    sph, xf, o = ln("sph a 0.25"), ln("xf -t 0 0 2 -a 3 -t 1 0 0"), ln("o lamp")
    assert chain == [(sph, 4, sph), (sph, 0, sph), (xf, 0, ln("xf")), (o, 0, ln("o")),
                     (0, 0, len(LINES))]  # fmt: skip


async def test_links_colours_and_the_picker(client: LanguageClient, workspace: Path) -> None:
    uri = scene_uri(workspace)
    links = await client.text_document_document_link_async(
        types.DocumentLinkParams(text_document=doc_id(uri))
    )
    assert [(lk.range.start.line, lk.target) for lk in links] == [
        (ln("i sub/lamp.mgf"), (workspace / "sub" / "lamp.mgf").as_uri())
    ]
    found = await client.text_document_document_color_async(
        types.DocumentColorParams(text_document=doc_id(uri))
    )
    by_line = {c.range.start.line: c.color for c in found}
    red, warm = by_line[ln("\t\tcxy .64 .33")], by_line[ln("\tcct 2700")]
    assert red.red > 0.99 and red.green < 0.05 and red.blue < 0.05
    assert warm.red > warm.green > warm.blue  # a warm white
    picked = await client.text_document_color_presentation_async(
        types.ColorPresentationParams(
            text_document=doc_id(uri),
            color=types.Color(red=0.0, green=0.0, blue=1.0, alpha=1.0),
            range=types.Range(start=pos(ln("\tcct 2700"), 1), end=pos(ln("\tcct 2700"), 9)),
        )
    )
    assert picked[0].text_edit.new_text == "cxy 0.1500 0.0600"  # the sRGB blue primary


async def test_inlay_hints_and_world_positions_on_demand(
    client: LanguageClient, workspace: Path
) -> None:
    uri = scene_uri(workspace)
    whole = types.Range(start=pos(0, 0), end=pos(len(LINES), 0))
    params = types.InlayHintParams(text_document=doc_id(uri), range=whole)
    hints = await client.text_document_inlay_hint_async(params)
    labels = {(h.position.line, h.label) for h in hints}
    assert (ln("sph a 0.25"), "radius:") in labels
    assert (ln("xf -t 0 0 2 -a 3 -t 1 0 0"), "× 3 instances") in labels
    assert not any(str(h.label).startswith("(") for h in hints)
    client.workspace_did_change_configuration(
        types.DidChangeConfigurationParams(
            settings={"mgfe": {"inlayHints": {"worldPositions": True}}}
        )
    )
    hints = await client.text_document_inlay_hint_async(params)
    labels = {(h.position.line, h.label) for h in hints}
    assert (ln("sph a 0.25"), "(0, 0, 2)") in labels  # a at the origin, moved by -t 0 0 2
    assert (ln("f a b c"), "(1, 0, 2)") in labels
    assert (ln("cyl a 0.1 b"), "(1, 0, 0)") not in labels  # outside any xf: no hint


async def test_workspace_symbols_and_workspace_diagnostics(
    client: LanguageClient, workspace: Path
) -> None:
    got = await client.workspace_symbol_async(types.WorkspaceSymbolParams(query="shd"))
    assert [(s.name, s.location.uri) for s in got] == [
        ("shade", (workspace / "sub" / "shade.mgf").as_uri())
    ]
    report = await client.workspace_diagnostic_async(
        types.WorkspaceDiagnosticParams(previous_result_ids=[])
    )
    by_uri = {r.uri: r for r in report.items}
    lamp = (workspace / "sub" / "lamp.mgf").as_uri()
    assert lamp in by_uri and by_uri[lamp].kind == "full"  # a fragment the editor never opened
    again = await client.workspace_diagnostic_async(
        types.WorkspaceDiagnosticParams(
            previous_result_ids=[types.PreviousResultId(uri=lamp, value=by_uri[lamp].result_id)]
        )
    )
    assert {r.uri: r.kind for r in again.items}[lamp] == "unchanged"


async def test_path_and_object_completion(client: LanguageClient, workspace: Path) -> None:
    uri = (workspace / "edit.mgfe").as_uri()
    text = "o car\no\ni sub/\nies \nchannel \n"
    open_doc(client, uri, text, "mgfe")
    got = await client.text_document_completion_async(
        types.CompletionParams(text_document=doc_id(uri), position=pos(2, 6))
    )
    assert [i.label for i in got.items] == ["lamp.mgf", "shade.mgf"]
    assert got.items[0].text_edit.range == types.Range(start=pos(2, 6), end=pos(2, 6))
    got = await client.text_document_completion_async(
        types.CompletionParams(text_document=doc_id(uri), position=pos(3, 4))
    )
    assert [i.label for i in got.items] == ["lum.ies", "sub/"]
    got = await client.text_document_completion_async(
        types.CompletionParams(text_document=doc_id(uri), position=pos(4, 8))
    )
    assert [i.label for i in got.items] == ["car"]


async def pulled(client: LanguageClient, uri: str) -> list[types.Diagnostic]:
    """The client pulls diagnostics (it said so at initialisation)."""
    report = await client.text_document_diagnostic_async(
        types.DocumentDiagnosticParams(text_document=doc_id(uri))
    )
    return list(report.items)


async def test_fix_all_and_suppression_round_trip(client: LanguageClient) -> None:
    path = CORPUS / "invalid" / "comment_no_blank.mgf"
    uri = path.as_uri()
    text = path.read_text(encoding="utf-8")
    open_doc(client, uri, text)
    (d,) = [d for d in await pulled(client, uri) if d.code == "MG102"]
    only = await client.text_document_code_action_async(
        types.CodeActionParams(
            text_document=doc_id(uri), range=d.range,
            context=types.CodeActionContext(diagnostics=[], only=["source.fixAll"]),
        )
    )  # fmt: skip
    assert [a.kind for a in only] == ["source.fixAll.mgfe"]
    actions = await client.text_document_code_action_async(
        types.CodeActionParams(
            text_document=doc_id(uri), range=d.range,
            context=types.CodeActionContext(diagnostics=[d], only=["quickfix"]),
        )
    )  # fmt: skip
    (suppress,) = [a for a in actions if a.title.startswith("Suppress")]
    (edit,) = suppress.edit.changes[uri]
    assert edit.new_text == "# mgfe: ignore[MG102]\n" and edit.range.start == pos(
        d.range.start.line, 0
    )
    client.text_document_did_change(
        types.DidChangeTextDocumentParams(
            text_document=types.VersionedTextDocumentIdentifier(uri=uri, version=2),
            content_changes=[
                types.TextDocumentContentChangePartial(range=edit.range, text=edit.new_text)
            ],
        )
    )
    assert not any(d.code == "MG102" for d in await pulled(client, uri))


async def test_preview_answers_a_png(client: LanguageClient, workspace: Path) -> None:
    uri = scene_uri(workspace)
    params = {"textDocument": {"uri": uri}, "width": 32, "height": 24}
    got = await client.protocol.send_request_async("mgfe/preview", params)
    png = base64.b64decode(got.png)
    assert got.mime == "image/png" and png[:8] == b"\x89PNG\r\n\x1a\n"
    width, height = struct.unpack(">II", png[16:24])
    assert (width, height) == (32, 24)
    assert zlib.decompress(png[png.index(b"IDAT") + 4 : png.index(b"IEND") - 8])
    assert got.version == 1
    with pytest.raises(Exception, match="not open"):
        await client.protocol.send_request_async(
            "mgfe/preview", {"textDocument": {"uri": (workspace / "none.mgf").as_uri()}}
        )
    with pytest.raises(Exception, match="width must be a positive integer"):
        await client.protocol.send_request_async("mgfe/preview", {**params, "width": 0})
