"""Registration of the navigation and editing features (one plain-function module each).

`register` is called by `app` with the server and its two helpers (finding a document and its
analysis, and the guard that turns a handler's failure into a logged `None`), so this module
never imports `app` (which also runs as `__main__`). The names index a request needs is built
in a thread of its own, never on the event loop and never behind a running check.
"""

from __future__ import annotations

import asyncio
from collections.abc import Awaitable, Callable
from concurrent.futures import ThreadPoolExecutor
from typing import Any, Protocol, TypeVar

from lsprotocol import types
from pygls.exceptions import JsonRpcInvalidParams
from pygls.lsp.server import LanguageServer

from mgfe_lsp.server import (
    code_actions,
    colours,
    completion,
    definition,
    folding,
    hover,
    inlay,
    links,
    names,
    preview,
    references,
    rename,
    selection,
    signature,
    tokens,
    workspace_diagnostics,
    workspace_symbols,
)
from mgfe_lsp.server.documents import Analysis, Document

#: `app.MgfeServer` in handlers: not imported (`app` imports this module, and an import cycle,
#: even for type checking only, is what the layer test forbids); registration uses pygls' type.
MgfeServer = Any

F = TypeVar("F", bound=Callable[..., Any])


class Guard(Protocol):
    """`app.guarded`: a decorator that keeps the handler's type."""

    def __call__(self, fn: F, /) -> F: ...


Found = tuple[Document, Analysis] | None
_POOL = ThreadPoolExecutor(max_workers=1, thread_name_prefix="mgfe-names")
#: Files whose changes the server wants to hear of (scenes, data files, configuration).
WATCHED = ("**/*.mgf", "**/*.mgfe", "**/*.ies", "**/*.grd", "**/mgfe.toml", "**/pyproject.toml")
SECTION = "mgfe"


class FeatureSettings:
    """Editor settings the feature modules read (section `mgfe`; also `initializationOptions`)."""

    def __init__(self) -> None:
        self.inlay = inlay.InlaySettings()

    def update(self, raw: object) -> None:
        if isinstance(raw, dict):
            self.inlay.update(raw.get("inlayHints"))


SETTINGS = FeatureSettings()
SYMBOLS = workspace_symbols.WorkspaceSymbols()


async def warm_names(analysis: Analysis, path: str) -> None:
    """Build `path`'s names index off the event loop (a no-op when it is cached)."""
    result = analysis.check_for(path)
    if result is not None:
        await asyncio.get_running_loop().run_in_executor(_POOL, names.index_for, result)


async def pull_settings(ls: MgfeServer) -> None:
    """Ask the client for the `mgfe` section, when it answers `workspace/configuration`."""
    ws = ls.client_capabilities.workspace
    if not (ws and ws.configuration):
        return
    got = await ls.workspace_configuration_async(
        types.ConfigurationParams(items=[types.ConfigurationItem(section=SECTION)])
    )
    if got:
        SETTINGS.update(got[0])
        ls.settings.update(got[0])


def register(
    server: LanguageServer,
    find: Callable[..., Awaitable[Found]],
    guarded: Guard,
) -> None:
    async def found(ls: MgfeServer, uri: str) -> Found:
        hit = await find(ls, uri)
        if hit is not None:
            await warm_names(hit[1], hit[0].path)
        return hit

    @server.feature(types.TEXT_DOCUMENT_HOVER)
    @guarded
    async def on_hover(ls: MgfeServer, params: types.HoverParams) -> types.Hover | None:
        hit = await found(ls, params.text_document.uri)
        return hover.hover(hit[1], hit[0].path, params.position) if hit else None

    @server.feature(
        types.TEXT_DOCUMENT_COMPLETION, types.CompletionOptions(trigger_characters=[" ", "/"])
    )
    @guarded
    async def on_completion(ls: MgfeServer, params: types.CompletionParams) -> Any:
        hit = await found(ls, params.text_document.uri)
        return completion.complete(hit[1], hit[0].path, params.position) if hit else None

    @server.feature(types.TEXT_DOCUMENT_DEFINITION)
    @guarded
    async def on_definition(ls: MgfeServer, params: types.DefinitionParams) -> Any:
        hit = await found(ls, params.text_document.uri)
        return definition.definition(hit[1], hit[0].path, params.position) if hit else None

    @server.feature(types.TEXT_DOCUMENT_DECLARATION)
    @guarded
    async def on_declaration(ls: MgfeServer, params: types.DeclarationParams) -> Any:
        hit = await found(ls, params.text_document.uri)
        return definition.definition(hit[1], hit[0].path, params.position) if hit else None

    @server.feature(types.TEXT_DOCUMENT_REFERENCES)
    @guarded
    async def on_references(ls: MgfeServer, params: types.ReferenceParams) -> Any:
        hit = await found(ls, params.text_document.uri)
        if hit is None:
            return None
        decl = params.context.include_declaration
        return references.references(hit[1], hit[0].path, params.position, decl)

    @server.feature(types.TEXT_DOCUMENT_DOCUMENT_HIGHLIGHT)
    @guarded
    async def on_highlight(ls: MgfeServer, params: types.DocumentHighlightParams) -> Any:
        hit = await found(ls, params.text_document.uri)
        return references.highlights(hit[1], hit[0].path, params.position) if hit else None

    @server.feature(types.TEXT_DOCUMENT_PREPARE_RENAME)
    @guarded
    async def on_prepare_rename(ls: MgfeServer, params: types.PrepareRenameParams) -> Any:
        hit = await found(ls, params.text_document.uri)
        return rename.prepare(hit[1], hit[0].path, params.position) if hit else None

    # Not guarded: a refused rename must reach the client as an error with its reason.
    @server.feature(types.TEXT_DOCUMENT_RENAME, types.RenameOptions(prepare_provider=True))
    async def on_rename(ls: MgfeServer, params: types.RenameParams) -> Any:
        hit = await found(ls, params.text_document.uri)
        if hit is None:
            return None
        try:
            return rename.rename(hit[1], hit[0].path, params.position, params.new_name)
        except rename.RenameError as e:
            raise JsonRpcInvalidParams(str(e)) from None

    @server.feature(
        types.TEXT_DOCUMENT_CODE_ACTION,
        types.CodeActionOptions(code_action_kinds=code_actions.KINDS),
    )
    @guarded
    async def on_code_action(ls: MgfeServer, params: types.CodeActionParams) -> Any:
        hit = await find(ls, params.text_document.uri, True)  # fixes of the current text
        if hit is None:
            return None
        doc, analysis = hit
        only = list(params.context.only) if params.context.only else None
        return code_actions.code_actions(analysis, doc.path, doc.uri, params.range, only,
                                         ls.rules_url)  # fmt: skip

    @server.feature(
        types.TEXT_DOCUMENT_SIGNATURE_HELP,
        types.SignatureHelpOptions(trigger_characters=[" "], retrigger_characters=[" "]),
    )
    @guarded
    async def on_signature_help(ls: MgfeServer, params: types.SignatureHelpParams) -> Any:
        hit = await find(ls, params.text_document.uri)
        return signature.signature_help(hit[1], hit[0].path, params.position) if hit else None

    @server.feature(
        types.TEXT_DOCUMENT_SEMANTIC_TOKENS_FULL,
        types.SemanticTokensRegistrationOptions(
            legend=tokens.LEGEND,
            full=types.SemanticTokensFullDelta(delta=True),
            range=True,
            document_selector=[types.TextDocumentFilterLanguage(language="mgf"),
                               types.TextDocumentFilterLanguage(language="mgfe")],
        ),
    )  # fmt: skip
    @guarded
    async def on_tokens_full(ls: MgfeServer, params: types.SemanticTokensParams) -> Any:
        hit = await find(ls, params.text_document.uri)
        return tokens.full(hit[1], hit[0].path, hit[0].uri) if hit else None

    @server.feature(types.TEXT_DOCUMENT_SEMANTIC_TOKENS_FULL_DELTA)
    @guarded
    async def on_tokens_delta(ls: MgfeServer, params: types.SemanticTokensDeltaParams) -> Any:
        hit = await find(ls, params.text_document.uri)
        if hit is None:
            return None
        return tokens.delta(hit[1], hit[0].path, hit[0].uri, params.previous_result_id)

    @server.feature(types.TEXT_DOCUMENT_SEMANTIC_TOKENS_RANGE)
    @guarded
    async def on_tokens_range(ls: MgfeServer, params: types.SemanticTokensRangeParams) -> Any:
        hit = await find(ls, params.text_document.uri)
        return tokens.in_range(hit[1], hit[0].path, params.range) if hit else None

    @server.feature(types.TEXT_DOCUMENT_FOLDING_RANGE)
    @guarded
    async def on_folding(ls: MgfeServer, params: types.FoldingRangeParams) -> Any:
        hit = await find(ls, params.text_document.uri)
        return folding.folding_ranges(hit[1], hit[0].path) if hit else None

    @server.feature(types.TEXT_DOCUMENT_SELECTION_RANGE)
    @guarded
    async def on_selection(ls: MgfeServer, params: types.SelectionRangeParams) -> Any:
        hit = await find(ls, params.text_document.uri)
        positions = list(params.positions)
        return selection.selection_ranges(hit[1], hit[0].path, positions) if hit else None

    @server.feature(types.TEXT_DOCUMENT_DOCUMENT_COLOR)
    @guarded
    async def on_colours(ls: MgfeServer, params: types.DocumentColorParams) -> Any:
        hit = await find(ls, params.text_document.uri)
        return colours.document_colours(hit[1], hit[0].path) if hit else None

    @server.feature(types.TEXT_DOCUMENT_COLOR_PRESENTATION)
    @guarded
    async def on_colour_presentation(ls: MgfeServer, params: types.ColorPresentationParams) -> Any:
        hit = await find(ls, params.text_document.uri)
        if hit is None:
            return None
        return colours.presentations(hit[1], hit[0].path, params.color, params.range)

    @server.feature(types.TEXT_DOCUMENT_INLAY_HINT)
    @guarded
    async def on_inlay(ls: MgfeServer, params: types.InlayHintParams) -> Any:
        hit = await (found if SETTINGS.inlay.world_positions else find)(
            ls, params.text_document.uri
        )
        return inlay.inlay_hints(hit[1], hit[0].path, params.range, SETTINGS.inlay) if hit else None

    @server.feature(types.WORKSPACE_SYMBOL)
    @guarded
    async def on_workspace_symbol(ls: MgfeServer, params: types.WorkspaceSymbolParams) -> Any:
        texts = {d.path: d.text for d in ls.store.docs.values()}
        roots = list(ls.store.roots)

        def query() -> list[types.WorkspaceSymbol]:
            files = [f for r in roots for f in ls.store.includers.scene_files(r)]
            return SYMBOLS.query(params.query, files, texts)

        return await asyncio.get_running_loop().run_in_executor(_POOL, query)

    @server.feature(types.WORKSPACE_DIAGNOSTIC)
    @guarded
    async def on_workspace_diagnostic(
        ls: MgfeServer, params: types.WorkspaceDiagnosticParams
    ) -> Any:
        analysis = await ls.analysis()
        previous = {p.uri: p.value for p in params.previous_result_ids}
        return workspace_diagnostics.report(analysis, previous, ls.rules_url, ls.published)

    @server.feature(types.INITIALIZED)
    @guarded
    async def on_initialized(ls: MgfeServer, params: types.InitializedParams) -> None:
        ws = ls.client_capabilities.workspace
        watch = ws.did_change_watched_files if ws else None
        if watch and watch.dynamic_registration:
            watchers = [types.FileSystemWatcher(glob_pattern=g) for g in WATCHED]
            await ls.client_register_capability_async(
                types.RegistrationParams(registrations=[types.Registration(
                    id="mgfe-watched-files", method=types.WORKSPACE_DID_CHANGE_WATCHED_FILES,
                    register_options=types.DidChangeWatchedFilesRegistrationOptions(
                        watchers=watchers))]))  # fmt: skip
        await pull_settings(ls)

    @server.feature(types.WORKSPACE_DID_CHANGE_CONFIGURATION)
    @guarded
    async def on_configuration(ls: MgfeServer, params: types.DidChangeConfigurationParams) -> None:
        pushed = params.settings.get(SECTION) if isinstance(params.settings, dict) else None
        if pushed is not None:
            SETTINGS.update(pushed)
            ls.settings.update(pushed)
        else:
            await pull_settings(ls)
        ls.store.invalidate()  # the project configuration may have changed with the settings
        ls.scheduler.poke()

    @server.feature(preview.METHOD)
    async def on_preview(ls: MgfeServer, params: Any) -> Any:
        uri, kw = preview.parse_params(params)
        doc = ls.store.get(uri)
        if doc is None:
            raise JsonRpcInvalidParams(f"{uri} is not open")
        return await preview.run(doc.text, doc.path, uri, doc.version, kw)

    @server.feature(types.TEXT_DOCUMENT_DOCUMENT_LINK)
    @guarded
    async def on_links(ls: MgfeServer, params: types.DocumentLinkParams) -> Any:
        hit = await find(ls, params.text_document.uri)
        return links.document_links(hit[1], hit[0].path) if hit else None
