"""Helpers for driving the real server over stdio with pytest-lsp."""

from __future__ import annotations

import asyncio
import sys
from collections.abc import Callable
from pathlib import Path

from lsprotocol import types
from pytest_lsp import ClientServerConfig, LanguageClient

ROOT = Path(__file__).resolve().parents[2]
CORPUS = ROOT / "corpus"
SERVER = ClientServerConfig(server_command=[sys.executable, "-m", "mgfe_lsp.server.app"])
#: Generous: a loaded CI machine may be slow to start a process; the wait ends as soon as the
#: condition holds, so a fast run never waits this long.
WAIT_S = 20.0


async def wait_until(cond: Callable[[], object], what: str) -> None:
    """Poll recorded client state (a notification may arrive before we start waiting)."""

    async def poll() -> None:
        while not cond():
            await asyncio.sleep(0.02)

    try:
        await asyncio.wait_for(poll(), WAIT_S)
    except TimeoutError:
        raise AssertionError(f"timed out waiting for {what}") from None


def open_doc(client: LanguageClient, uri: str, text: str, language: str = "mgf") -> None:
    client.text_document_did_open(
        types.DidOpenTextDocumentParams(
            text_document=types.TextDocumentItem(
                uri=uri, language_id=language, version=1, text=text
            )
        )
    )


async def diagnostics(client: LanguageClient, uri: str) -> list[types.Diagnostic]:
    await wait_until(lambda: uri in client.diagnostics, f"diagnostics for {uri}")
    return list(client.diagnostics[uri])


def pos(line: int, character: int) -> types.Position:
    return types.Position(line=line, character=character)


def doc_id(uri: str) -> types.TextDocumentIdentifier:
    return types.TextDocumentIdentifier(uri=uri)


def accept_registrations(client: LanguageClient) -> list[types.Registration]:
    """Answer `client/registerCapability` as an editor does (pytest-lsp has no handler for it);
    the registrations are recorded in the returned list."""
    got: list[types.Registration] = []

    @client.feature(types.CLIENT_REGISTER_CAPABILITY)
    def _register(params: types.RegistrationParams) -> None:
        got.extend(params.registrations)

    return got


def record_publishes(
    client: LanguageClient, note: Callable[[types.PublishDiagnosticsParams], object]
) -> None:
    """Call `note` on every publishDiagnostics, in order, keeping pytest-lsp's own handler."""
    features = client.protocol.fm.features
    recorded = features[types.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS]

    def _record(params: types.PublishDiagnosticsParams) -> None:
        note(params)
        recorded(params)

    features[types.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS] = _record


async def start_session(
    client: LanguageClient,
    tmp: Path,
    note: Callable[[types.PublishDiagnosticsParams], object],
    options: dict[str, object],
) -> None:
    """Initialize as VS Code does, with `options`, `note` called on every publish (see
    `record_publishes`); `client.tmp` is `tmp`."""
    from pytest_lsp import client_capabilities

    client.tmp = tmp  # type: ignore[attr-defined]
    accept_registrations(client)
    record_publishes(client, note)
    await client.initialize_session(
        types.InitializeParams(
            capabilities=client_capabilities("visual_studio_code"),
            initialization_options=options,
        )
    )
