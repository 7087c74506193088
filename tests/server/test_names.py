"""Scope-correct navigation over stdio: definition, declaration, references, highlights,
rename (with prepareRename), hover and completion on scenes that reuse names.

`scenes/reuse.mgf` defines `v0` on line 77 and again on line 96 and redefines the material
`wall`; `scenes/hospital/` is a multi-file scene whose fragment (`wing.mgf`) defines and uses
its own `muur` before the includer reads the library's one.
"""

from __future__ import annotations

import asyncio
from pathlib import Path

import pytest
import pytest_lsp
from lsprotocol import types
from pytest_lsp import LanguageClient, client_capabilities
from serverkit import SERVER, accept_registrations, doc_id, open_doc, pos

pytestmark = [
    pytest.mark.asyncio(loop_scope="module"),
    pytest.mark.filterwarnings("error::pytest_lsp.LspSpecificationWarning"),
]

SCENES = Path(__file__).resolve().parent / "scenes"
REUSE = SCENES / "reuse.mgf"
HOSPITAL = SCENES / "hospital"
LINES = REUSE.read_text(encoding="utf-8").splitlines()


def line_of(text: str, after: int = 0) -> int:
    """0-based index of the first line equal to `text` at or after `after`."""
    return LINES.index(text, after)


@pytest_lsp.fixture(scope="module", config=SERVER)
async def client(lsp_client: LanguageClient):
    lsp_client.registrations = accept_registrations(lsp_client)  # type: ignore[attr-defined]
    await lsp_client.initialize_session(
        types.InitializeParams(
            capabilities=client_capabilities("visual_studio_code"),
            workspace_folders=[types.WorkspaceFolder(uri=SCENES.as_uri(), name="scenes")],
        )
    )
    open_doc(lsp_client, REUSE.as_uri(), REUSE.read_text(encoding="utf-8"))
    yield
    await lsp_client.shutdown_session()


async def definition_at(client: LanguageClient, uri: str, line: int, col: int) -> types.Location:
    loc = await client.text_document_definition_async(
        types.DefinitionParams(text_document=doc_id(uri), position=pos(line, col))
    )
    assert isinstance(loc, types.Location), loc
    return loc


async def definition_once_found(
    client: LanguageClient, uri: str, line: int, col: int, want: str
) -> types.Location:
    """Navigation never waits for a check, and a just-opened fragment's includers are found in
    the background: ask again, as a user would, until the answer names `want` (bounded)."""
    for _ in range(100):
        loc = await client.text_document_definition_async(
            types.DefinitionParams(text_document=doc_id(uri), position=pos(line, col))
        )
        if isinstance(loc, types.Location) and loc.uri == want:
            return loc
        await asyncio.sleep(0.1)
    raise AssertionError(f"no definition in {want} after 10 s; last answer {loc}")


async def test_a_reused_vertex_name_goes_to_the_definition_in_force(client: LanguageClient) -> None:
    uri = REUSE.as_uri()
    use = line_of("f v0 v1 v2")
    assert use + 1 == 85 and line_of("v v0 =") + 1 == 77  # the office scene's lines
    loc = await definition_at(client, uri, use, 3)
    assert (loc.uri, loc.range.start) == (uri, pos(76, 2))
    # the same name after its redefinition inside the object reads the later one
    later = line_of("f v0 v1 v2", line_of("o chair"))
    loc = await definition_at(client, uri, later, 3)
    assert loc.range.start.line == line_of("v v0 =", line_of("o chair"))
    # the array body redefines v1: its face reads the body's v1, the earlier face the first one
    body_v1 = line_of("v v1 =", line_of("xf -a 2 -t 0 0 1"))
    loc = await definition_at(client, uri, line_of("f v0 v1 v2", body_v1), 6)
    assert loc.range.start.line == body_v1
    decl = await client.text_document_declaration_async(
        types.DeclarationParams(text_document=doc_id(uri), position=pos(use, 6))
    )
    assert isinstance(decl, types.Location) and decl.range.start.line == line_of("v v1 =")


async def test_a_redefined_material_and_a_template(client: LanguageClient) -> None:
    uri = REUSE.as_uri()
    first, second = line_of("m wall ="), line_of("m wall =", line_of("m wall =") + 1)
    loc = await definition_at(client, uri, line_of("m wall"), 3)
    assert loc.range.start.line == first
    loc = await definition_at(client, uri, line_of("m lamp = wall"), 10)
    assert loc.range.start.line == second


async def test_references_and_highlights_leave_other_definitions_alone(
    client: LanguageClient,
) -> None:
    uri = REUSE.as_uri()
    refs = await client.text_document_references_async(
        types.ReferenceParams(
            text_document=doc_id(uri),
            position=pos(line_of("v v0 ="), 2),
            context=types.ReferenceContext(include_declaration=False),
        )
    )
    in_array = line_of("f v0 v1 v2", line_of("xf -a 2 -t 0 0 1"))
    assert sorted(r.range.start.line for r in refs) == [line_of("f v0 v1 v2"), in_array]
    marks = await client.text_document_document_highlight_async(
        types.DocumentHighlightParams(
            text_document=doc_id(uri), position=pos(line_of("sph v0 .1"), 4)
        )
    )
    chair = line_of("v v0 =", line_of("o chair"))
    assert [(m.range.start.line, m.kind) for m in marks] == [
        (chair, types.DocumentHighlightKind.Write),
        (line_of("sph v0 .1"), types.DocumentHighlightKind.Read),
        (line_of("f v0 v1 v2", chair), types.DocumentHighlightKind.Read),
    ]


async def test_rename_one_definition_and_exactly_its_uses(client: LanguageClient) -> None:
    uri = REUSE.as_uri()
    at = pos(line_of("f v0 v1 v2"), 3)
    prep = await client.text_document_prepare_rename_async(
        types.PrepareRenameParams(text_document=doc_id(uri), position=at)
    )
    assert prep.placeholder == "v0" and prep.range.start == pos(at.line, 2)
    edit = await client.text_document_rename_async(
        types.RenameParams(text_document=doc_id(uri), position=at, new_name="corner")
    )
    lines = sorted(e.range.start.line for e in edit.changes[uri])
    assert lines == [76, line_of("f v0 v1 v2"), line_of("f v0 v1 v2", line_of("xf -a 2 -t 0 0 1"))]
    assert {e.new_text for e in edit.changes[uri]} == {"corner"}
    # not a keyword, not a number: nothing to rename there
    assert (
        await client.text_document_prepare_rename_async(
            types.PrepareRenameParams(
                text_document=doc_id(uri), position=pos(line_of("f v0 v1 v2"), 0)
            )
        )
        is None
    )


@pytest.mark.parametrize(
    ("new", "why"),
    [("1abc", "not a valid MGF name"), ("_x", "reserved"), ("v2", "would read")],
)
async def test_rename_refuses_invalid_and_capturing_names(
    client: LanguageClient, new: str, why: str
) -> None:
    uri = REUSE.as_uri()
    with pytest.raises(Exception, match=why):
        await client.text_document_rename_async(
            types.RenameParams(text_document=doc_id(uri), position=pos(76, 2), new_name=new)
        )


async def test_hover_shows_the_definition_in_force(client: LanguageClient) -> None:
    uri = REUSE.as_uri()
    h = await client.text_document_hover_async(
        types.HoverParams(text_document=doc_id(uri), position=pos(line_of("f v0 v1 v2"), 3))
    )
    assert "defined at line 77" in h.contents.value
    h = await client.text_document_hover_async(
        types.HoverParams(text_document=doc_id(uri), position=pos(76, 2))
    )
    assert "2 uses" in h.contents.value and "also defined at line 96" in h.contents.value


async def test_completion_offers_the_names_in_scope(client: LanguageClient) -> None:
    uri = REUSE.as_uri()
    line = line_of("sph v2 .2")
    got = await client.text_document_completion_async(
        types.CompletionParams(text_document=doc_id(uri), position=pos(line, 4))
    )
    labels = [i.label for i in got.items]
    assert set(labels) == {"v0", "v1", "v2"} and labels[0] == "v0"  # most recent first
    assert "line 96" in got.items[0].detail  # the chair's v0, not line 77
    # materials, the later definition first
    got = await client.text_document_completion_async(
        types.CompletionParams(text_document=doc_id(uri), position=pos(line_of("m wall"), 2))
    )
    assert [i.label for i in got.items] == ["floor", "wall"]


async def test_a_fragment_reads_its_own_earlier_definition(client: LanguageClient) -> None:
    wing, main = HOSPITAL / "wing.mgf", HOSPITAL / "main.mgf"
    open_doc(client, wing.as_uri(), wing.read_text(encoding="utf-8"))
    loc = await definition_once_found(client, wing.as_uri(), 4, 2, wing.as_uri())  # `m muur`
    assert loc.range.start.line == 1
    # `f a b c`: the includer's a
    loc = await definition_once_found(client, wing.as_uri(), 5, 2, main.as_uri())
    assert loc.range.start.line == 1
    open_doc(client, main.as_uri(), main.read_text(encoding="utf-8"))
    lib = (HOSPITAL / "lib.mgf").as_uri()
    await definition_once_found(client, main.as_uri(), 9, 2, lib)  # after `i lib.mgf`
    # renaming the includer's vertex edits the fragment too
    edit = await client.text_document_rename_async(
        types.RenameParams(text_document=doc_id(main.as_uri()), position=pos(1, 2), new_name="aa")
    )
    assert sorted(edit.changes) == sorted([main.as_uri(), wing.as_uri()])
    assert [e.range.start for e in edit.changes[wing.as_uri()]] == [pos(5, 2)]
    link = await client.text_document_definition_async(
        types.DefinitionParams(text_document=doc_id(main.as_uri()), position=pos(7, 4))
    )
    assert link.uri == wing.as_uri()


async def test_navigation_right_after_an_edit_above(client: LanguageClient, tmp_path: Path) -> None:
    """An edit moves every later line; a definition asked for at once (before or after the
    re-check) lands on the moved definition, never on whatever now sits at its old place."""
    uri = (tmp_path / "edited.mgf").as_uri()
    text = REUSE.read_text(encoding="utf-8")
    open_doc(client, uri, text)
    await definition_at(client, uri, line_of("f v0 v1 v2"), 3)  # checked once
    for version in (2, 3):
        client.text_document_did_change(
            types.DidChangeTextDocumentParams(
                text_document=types.VersionedTextDocumentIdentifier(uri=uri, version=version),
                content_changes=[
                    types.TextDocumentContentChangePartial(
                        range=types.Range(start=pos(0, 0), end=pos(0, 0)), text="# added\n"
                    )
                ],
            )
        )
        shift = version - 1
        loc = await definition_at(client, uri, line_of("f v0 v1 v2") + shift, 3)
        assert loc.range.start == pos(76 + shift, 2)
