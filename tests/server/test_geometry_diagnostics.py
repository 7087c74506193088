"""The geometry checks (MG6xx) in the real stdio server: published after the check's own
diagnostics once typing pauses, as `mgfe-lint` reports them, never for a superseded version."""

from __future__ import annotations

import asyncio
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
import pytest_lsp
from lsprotocol import types
from pytest_lsp import LanguageClient, client_capabilities
from serverkit import (
    ROOT,
    SERVER,
    accept_registrations,
    doc_id,
    open_doc,
    pos,
    start_session,
    wait_until,
)

from mgfe_lsp.lint.engine import geometry_available
from mgfe_lsp.semantics.resume import Cancelled
from mgfe_lsp.server.documents import DocumentStore
from mgfe_lsp.server.findings import Kept, geometry_view

pytestmark = [
    pytest.mark.asyncio(loop_scope="module"),
    pytest.mark.filterwarnings("error::pytest_lsp.LspSpecificationWarning"),
    pytest.mark.skipif(not geometry_available(), reason="the geometry package is not installed"),
]

GEOMETRY_MS = 150
#: A negative radius turns the sphere inside out: only the geometry checks report it (MG617).
INWARD = "v c =\n\tp 0 0 0\nsph c -1\n"
TRI = "v a =\n\tp 0 0 0\nv b =\n\tp 1 0 0\nv d =\n\tp 0 1 0\nf a b d\n"


@pytest_lsp.fixture(scope="module", config=SERVER)
async def client(lsp_client: LanguageClient, tmp_path_factory: pytest.TempPathFactory):
    log = lsp_client.log = []  # type: ignore[attr-defined]
    await start_session(lsp_client, tmp_path_factory.mktemp("geometry"),
                        lambda p: log.append((p.uri, p.version, list(p.diagnostics))),
                        {"geometryDelay": GEOMETRY_MS})  # fmt: skip
    yield
    await lsp_client.shutdown_session()


def write(client: LanguageClient, name: str, text: str) -> tuple[Path, str]:
    path = Path(client.tmp) / name  # type: ignore[attr-defined]
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text, encoding="utf-8")
    return path, path.as_uri()


def publishes(client: LanguageClient, uri: str) -> list[tuple[int | None, list[types.Diagnostic]]]:
    return [(v, ds) for u, v, ds in client.log if u == uri]  # type: ignore[attr-defined]


def codes(diags: list[types.Diagnostic]) -> list[str]:
    return sorted(str(d.code) for d in diags)


def lint(path: Path) -> list[tuple[str, types.Range]]:
    """mgfe-lint's findings for `path` (with geometry): code and LSP range, sorted."""
    run = subprocess.run([sys.executable, "-m", "mgfe_lsp.lint.cli", "--format", "json",
                          "--no-cache", str(path)], capture_output=True, text=True,
                         cwd=path.parent, env={**os.environ, "PYTHONPATH": str(ROOT)},
                         check=False)  # fmt: skip
    out = []
    for d in json.loads(run.stdout)["diagnostics"]:
        if d["file"] != str(path) and Path(path.parent, d["file"]) != path:
            continue
        start = pos(d["line"] - 1, d["column"] - 1)
        out.append((d["code"], types.Range(start=start, end=pos(d["end_line"] - 1,
                                                                d["end_column"] - 1))))  # fmt: skip
    return sorted(out, key=lambda x: (x[0], x[1].start.line, x[1].start.character))


def shown(diags: list[types.Diagnostic]) -> list[tuple[str, types.Range]]:
    return sorted(((str(d.code), d.range) for d in diags),
                  key=lambda x: (x[0], x[1].start.line, x[1].start.character))  # fmt: skip


def change(client: LanguageClient, uri: str, version: int, start: tuple[int, int],
           end: tuple[int, int], text: str) -> None:  # fmt: skip
    client.text_document_did_change(
        types.DidChangeTextDocumentParams(
            text_document=types.VersionedTextDocumentIdentifier(uri=uri, version=version),
            content_changes=[types.TextDocumentContentChangePartial(
                range=types.Range(start=pos(*start), end=pos(*end)), text=text)],
        )
    )  # fmt: skip


async def geometry_shown(client: LanguageClient, uri: str, code: str, version: int) -> None:
    def found() -> bool:
        got = publishes(client, uri)
        return bool(got) and got[-1][0] == version and code in codes(got[-1][1])

    await wait_until(found, f"{code} at version {version}")


async def test_a_geometry_finding_follows_the_check_and_equals_the_linter(
    client: LanguageClient,
) -> None:
    text = TRI + INWARD + "f a b\n"  # MG202 (two vertices) from the checker, MG617 from geometry
    path, uri = write(client, "inward.mgf", text)
    open_doc(client, uri, text)
    await geometry_shown(client, uri, "MG617", 1)
    got = publishes(client, uri)
    # The check's own diagnostics came first, without waiting for geometry.
    assert "MG617" not in codes(got[0][1]) and codes(got[0][1])
    assert shown(got[-1][1]) == lint(path)
    (d,) = [d for d in got[-1][1] if d.code == "MG617"]
    assert d.range == types.Range(start=pos(9, 0), end=pos(9, 8))
    # Pull diagnostics answer the same, geometry included.
    report = await client.text_document_diagnostic_async(
        types.DocumentDiagnosticParams(text_document=doc_id(uri))
    )
    assert shown(report.items) == lint(path)


async def test_a_fragment_gets_its_includers_chain_and_the_linters_range(
    client: LanguageClient,
) -> None:
    write(client, "frag/top.mgf", "# top\ni part.mgf\n")
    path, uri = write(client, "frag/part.mgf", INWARD)
    open_doc(client, (Path(client.tmp) / "frag/top.mgf").as_uri(), "# top\ni part.mgf\n")  # type: ignore[attr-defined]
    open_doc(client, uri, INWARD)
    await geometry_shown(client, uri, "MG617", 1)
    (d,) = publishes(client, uri)[-1][1]
    assert d.range == types.Range(start=pos(2, 0), end=pos(2, 8))
    assert d.related_information and d.related_information[-1].message == "included from here"
    assert d.related_information[-1].location.range.start == pos(1, 0)


async def test_a_suppression_silences_a_geometry_finding_and_is_then_used(
    client: LanguageClient,
) -> None:
    text = ("v a =\n\tp 0 0 0\nv b =\n\tp 1 0 0\nv d =\n\tp 0 1 0\nv c =\n\tp 0 0 0\n"
            "# mgfe: ignore[MG617]\nsph c -1\n# mgfe: ignore[MG611]\nf a b d\n")  # fmt: skip
    path, uri = write(client, "suppressed.mgf", text)
    open_doc(client, uri, text)
    # The MG611 suppression silences nothing, which only a geometry pass can tell (MG801, as
    # mgfe-lint reports it); the MG617 one is used.
    await geometry_shown(client, uri, "MG801", 1)
    assert codes(publishes(client, uri)[0][1]) == []
    (d,) = publishes(client, uri)[-1][1]
    assert "`MG611`" in d.message
    assert shown(publishes(client, uri)[-1][1]) == lint(path)


async def test_an_edit_that_fixes_the_geometry_removes_the_finding(client: LanguageClient) -> None:
    _, uri = write(client, "fixed.mgf", INWARD)
    open_doc(client, uri, INWARD)
    await geometry_shown(client, uri, "MG617", 1)
    change(client, uri, 2, (2, 6), (2, 7), "")  # `sph c -1` -> `sph c 1`
    await wait_until(lambda: publishes(client, uri)[-1][0] == 2, "version 2")
    await wait_until(lambda: not publishes(client, uri)[-1][1], "the finding to go")
    assert all(not ds for v, ds in publishes(client, uri) if v == 2)


async def test_a_burst_of_edits_never_shows_a_stale_geometry_finding(
    client: LanguageClient,
) -> None:
    # Each edit inserts a line above the sphere: a stale geometry finding would sit one line
    # too high, on a version it does not belong to.
    _, uri = write(client, "burst.mgf", INWARD)
    open_doc(client, uri, INWARD)
    await geometry_shown(client, uri, "MG617", 1)
    version = 1
    # Pauses shorter and longer than the geometry delay: some passes start, most are
    # superseded before they publish.
    for pause in [0.02, 0.05, 0.16, 0.01, 0.3, 0.14, 0.0, 0.2, 0.05, 0.15, 0.16, 0.0]:
        version += 1
        change(client, uri, version, (0, 0), (0, 0), "# a comment\n")
        await asyncio.sleep(pause)
    await geometry_shown(client, uri, "MG617", version)
    seen = publishes(client, uri)
    versions = [v for v, _ in seen]
    assert versions == sorted(versions), versions  # never an older version after a newer one
    for v, ds in seen:
        for d in ds:
            if d.code == "MG617":  # on the sphere's line of that very version
                assert d.range.start.line == 2 + (v or 1) - 1, (v, d.range)


async def test_an_edit_keeps_the_geometry_findings_of_an_untouched_scene(
    client: LanguageClient,
) -> None:
    _, edited = write(client, "apart/edited.mgf", INWARD)
    _, other = write(client, "apart/other.mgf", INWARD)
    open_doc(client, edited, INWARD)
    open_doc(client, other, INWARD)
    await geometry_shown(client, edited, "MG617", 1)
    await geometry_shown(client, other, "MG617", 1)
    before = len(publishes(client, other))
    change(client, edited, 2, (0, 0), (0, 0), "# a comment\n")
    await geometry_shown(client, edited, "MG617", 2)
    # The other scene was not checked again: its findings, geometry included, still hold.
    assert publishes(client, other)[before:] == []


async def test_geometry_off_by_setting(client: LanguageClient) -> None:
    client.workspace_did_change_configuration(
        types.DidChangeConfigurationParams(settings={"mgfe": {"geometry": False}})
    )
    _, uri = write(client, "off.mgf", INWARD + "f c\n")
    open_doc(client, uri, INWARD + "f c\n")
    await wait_until(lambda: publishes(client, uri), "the check's diagnostics")
    await asyncio.sleep(GEOMETRY_MS / 1000 + 1.0)
    assert all("MG617" not in codes(ds) for _, ds in publishes(client, uri))
    client.workspace_did_change_configuration(
        types.DidChangeConfigurationParams(settings={"mgfe": {"geometry": True}})
    )
    await geometry_shown(client, uri, "MG617", 1)


@pytest_lsp.fixture(scope="module", config=SERVER)
async def puller(lsp_client: LanguageClient, tmp_path_factory: pytest.TempPathFactory):
    """A client that pulls diagnostics and takes `workspace/diagnostic/refresh` (pytest-lsp
    counts them)."""
    lsp_client.tmp = tmp_path_factory.mktemp("geometry-pull")  # type: ignore[attr-defined]
    lsp_client.refreshes = 0  # type: ignore[attr-defined]
    accept_registrations(lsp_client)

    features = lsp_client.protocol.fm.features
    answer = features[types.WORKSPACE_DIAGNOSTIC_REFRESH]  # pytest-lsp's own, kept

    def _refresh(params: None) -> object:
        lsp_client.refreshes += 1  # type: ignore[attr-defined]
        return answer(params)

    features[types.WORKSPACE_DIAGNOSTIC_REFRESH] = _refresh

    caps = client_capabilities("visual_studio_code")
    caps.text_document.diagnostic = types.DiagnosticClientCapabilities()  # type: ignore[union-attr]
    caps.workspace.diagnostics = types.DiagnosticWorkspaceClientCapabilities(  # type: ignore[union-attr]
        refresh_support=True
    )
    await lsp_client.initialize_session(
        types.InitializeParams(
            capabilities=caps,
            initialization_options={"diagnosticMode": "pull", "geometryDelay": GEOMETRY_MS},
        )
    )
    yield
    await lsp_client.shutdown_session()


async def test_pulled_diagnostics_get_the_geometry_findings_after_a_refresh(
    puller: LanguageClient,
) -> None:
    path, uri = write(puller, "pulled.mgf", INWARD)
    open_doc(puller, uri, INWARD)
    first = await puller.text_document_diagnostic_async(
        types.DocumentDiagnosticParams(text_document=doc_id(uri))
    )
    await wait_until(lambda: puller.diagnostic_refresh_count, "a refresh")
    again = await puller.text_document_diagnostic_async(
        types.DocumentDiagnosticParams(
            text_document=doc_id(uri), previous_result_id=first.result_id
        )
    )
    assert shown(again.items) == lint(path) and codes(again.items) == ["MG617"]
    everything = await puller.workspace_diagnostic_async(
        types.WorkspaceDiagnosticParams(previous_result_ids=[])
    )
    (mine,) = [r for r in everything.items if r.uri == uri]
    assert codes(mine.items) == ["MG617"]


async def test_a_pass_stops_at_its_next_poll(tmp_path: Path) -> None:
    """In process: the pass polls `cancel` while it walks and while it analyses primitives,
    and raises `Cancelled` at the first poll that answers True (nothing is returned)."""
    text = "".join(f"v c{k} =\n\tp {k} 0 0\nsph c{k} -1\n" for k in range(300))
    store = DocumentStore()
    store.open((tmp_path / "many.mgf").as_uri(), text, 1)
    analysis = store.analyze()
    ((key, result, _),) = analysis.components
    assert analysis.resolver is not None

    def run(stop_at: int | None) -> tuple[int, dict[str, Kept] | None]:
        polls = 0

        def cancel() -> bool:
            nonlocal polls
            polls += 1
            return polls == stop_at

        try:
            view = geometry_view(key, result, analysis.resolver, analysis.texts, cancel)  # type: ignore[arg-type]
        except Cancelled:
            return polls, None
        return polls, view

    polls, view = run(None)
    assert view is not None and polls >= 20  # 900 entities and 300 primitives, every 64
    assert [d.code for d, _ in next(iter(view.values()))].count("MG617") == 300
    for stop_at in (1, polls // 2, polls):  # in the walk, in the analysis, at the last poll
        assert run(stop_at) == (stop_at, None)
