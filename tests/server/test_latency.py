"""The latency policy over the real stdio server: what a client sees while checks run.

* diagnostics are never published for a version older than one already published, and the
  last publish is for the last version (checks a newer edit supersedes are dropped);
* the `diagnosticDelay` setting coalesces a burst: a keystroke right after another waits for
  the pause, while the first keystroke after a pause is checked at once;
* hover is answered from the latest finished analysis while a long check runs;
* a whole-document change during a long check cancels it: its diagnostics never arrive.
"""

from __future__ import annotations

import asyncio
import sys
import time
from pathlib import Path

import pytest
import pytest_lsp
from lsprotocol import types
from pytest_lsp import LanguageClient
from serverkit import (
    SERVER,
    doc_id,
    open_doc,
    pos,
    start_session,
    wait_until,
)

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))
from synth import synthetic_scene  # noqa: E402

pytestmark = [
    pytest.mark.asyncio(loop_scope="module"),
    pytest.mark.filterwarnings("error::pytest_lsp.LspSpecificationWarning"),
]

DELAY_MS = 3000
TRI = "v a =\n\tp 0 0 0\nv b =\n\tp 1 0 0\nv c =\n\tp 0 1 0\nf a b c\n"


@pytest_lsp.fixture(scope="module", config=SERVER)
async def client(lsp_client: LanguageClient, tmp_path_factory: pytest.TempPathFactory):
    log = lsp_client.log = []  # type: ignore[attr-defined]
    await start_session(lsp_client, tmp_path_factory.mktemp("latency"),
                        lambda params: log.append((params.uri, params.version, time.monotonic())),
                        {"diagnosticDelay": DELAY_MS})  # fmt: skip
    yield
    await lsp_client.shutdown_session()


def uri_of(client: LanguageClient, name: str) -> str:
    return (Path(client.tmp) / name).as_uri()  # type: ignore[attr-defined]


def versions(client: LanguageClient, uri: str) -> list[int | None]:
    return [v for u, v, _ in client.log if u == uri]  # type: ignore[attr-defined]


def change(client: LanguageClient, uri: str, version: int, line: int, col: int, text: str,
           end: tuple[int, int] | None = None) -> None:  # fmt: skip
    end_pos = pos(*end) if end else pos(line, col)
    client.text_document_did_change(
        types.DidChangeTextDocumentParams(
            text_document=types.VersionedTextDocumentIdentifier(uri=uri, version=version),
            content_changes=[types.TextDocumentContentChangePartial(
                range=types.Range(start=pos(line, col), end=end_pos), text=text)],
        )
    )  # fmt: skip


def replace_all(client: LanguageClient, uri: str, version: int, text: str) -> None:
    client.text_document_did_change(
        types.DidChangeTextDocumentParams(
            text_document=types.VersionedTextDocumentIdentifier(uri=uri, version=version),
            content_changes=[types.TextDocumentContentChangeWholeDocument(text=text)],
        )
    )


async def test_a_burst_is_coalesced_by_the_delay_setting(client: LanguageClient) -> None:
    uri = uri_of(client, "burst.mgf")
    open_doc(client, uri, TRI)
    await wait_until(lambda: 1 in versions(client, uri), "the diagnostics of the open")
    await asyncio.sleep(DELAY_MS / 1000 + 0.2)  # a pause: the next keystroke finds it idle
    change(client, uri, 2, 6, 7, " zz")  # `f a b c zz`: an undefined vertex
    await wait_until(lambda: 2 in versions(client, uri), "the first keystroke's check")
    sent = time.monotonic()
    for v in range(3, 8):  # a burst: each keystroke comes before the pause ends
        change(client, uri, v, 6, 10, "z")
    await asyncio.sleep(1.0)
    assert not [v for v in versions(client, uri) if v and v > 2], "checked before the pause"
    await wait_until(lambda: 7 in versions(client, uri), "the burst's check")
    (_, _, at), *_ = [e for e in client.log if e[0] == uri and e[1] == 7]  # type: ignore[attr-defined]
    assert at - sent >= DELAY_MS / 1000 - 0.1
    assert [v for v in versions(client, uri) if v and v > 2] == [7]  # one check for the burst
    (d,) = client.diagnostics[uri]
    assert d.code == "MG201" and "`zzzzzzz`" in d.message


async def test_versions_only_grow_and_the_last_one_wins(client: LanguageClient) -> None:
    uri = uri_of(client, "order.mgf")
    open_doc(client, uri, TRI)
    await wait_until(lambda: 1 in versions(client, uri), "the diagnostics of the open")
    for v in range(2, 30):  # an edit a version, some checked, most superseded
        change(client, uri, v, 6, 7 + (v - 2), "x" if v % 2 else " ")
        await asyncio.sleep(0.01)
    await wait_until(lambda: 29 in versions(client, uri), "the last version's diagnostics")
    seen = [v for v in versions(client, uri) if v is not None]
    assert seen == sorted(seen), f"an older version was published after a newer one: {seen}"
    await asyncio.sleep(0.3)
    assert versions(client, uri)[-1] == 29
    # The text is `f a b c` followed by the typed characters: one word `x x x ...`.
    assert {d.code for d in client.diagnostics[uri]} == {"MG201"}


async def test_hover_is_answered_while_a_long_check_runs(client: LanguageClient) -> None:
    uri = uri_of(client, "big.mgf")
    text = synthetic_scene(40_000)
    open_doc(client, uri, text)
    await wait_until(lambda: 1 in versions(client, uri), "the big scene's diagnostics")
    # A whole-document change: everything is parsed and checked again (a long check).
    replace_all(client, uri, 2, text + "f v0.0 v0.1 zz\n")
    started = time.monotonic()
    got = await client.text_document_hover_async(
        types.HoverParams(text_document=doc_id(uri), position=pos(7, 0))  # the keyword `v`
    )
    answered = time.monotonic()
    assert got is not None and "vertex" in got.contents.value.lower()
    await wait_until(lambda: 2 in versions(client, uri), "the long check's diagnostics")
    published = next(t for u, v, t in client.log if u == uri and v == 2)  # type: ignore[attr-defined]
    assert answered < published, "the hover waited for the check"
    assert answered - started < published - started
    assert any(d.code == "MG201" and "`zz`" in d.message for d in client.diagnostics[uri])


async def test_a_superseded_long_check_never_publishes(client: LanguageClient) -> None:
    uri = uri_of(client, "cancel.mgf")
    text = synthetic_scene(40_000)
    open_doc(client, uri, text)
    await wait_until(lambda: 1 in versions(client, uri), "the big scene's diagnostics")
    await asyncio.sleep(DELAY_MS / 1000 + 0.2)
    replace_all(client, uri, 2, text + "f v0.0 v0.1 yy\n")  # idle: its long check starts now
    await asyncio.sleep(0.05)
    replace_all(client, uri, 3, TRI)  # supersedes it
    await wait_until(lambda: 3 in versions(client, uri), "the newest version's diagnostics")
    await asyncio.sleep(0.3)
    assert 2 not in versions(client, uri)
    assert list(client.diagnostics[uri]) == []
