"""Registration of the navigation and editing features (one plain-function module each).

`register` is called by `app` with the server and its two helpers (finding a document and its
analysis, and the guard that turns a handler's failure into a logged `None`), so this module
never imports `app` (which also runs as `__main__`). The names index a request needs is built
in a thread of its own, never on the event loop and never behind a running check.
"""

from __future__ import annotations

import asyncio
from collections.abc import Awaitable, Callable
from concurrent.futures import Future, ThreadPoolExecutor
from typing import Any, Protocol, TypeVar

from lsprotocol import types
from pygls.exceptions import JsonRpcInvalidParams
from pygls.lsp.server import LanguageServer

from mgfe_lsp.semantics.checker import CheckResult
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
from mgfe_lsp.server.base import ServerBase as MgfeServer
from mgfe_lsp.server.documents import Analysis, Document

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
            preview.SETTINGS.update(raw.get("preview"))


SETTINGS = FeatureSettings()
SYMBOLS = workspace_symbols.WorkspaceSymbols()


_BUILDS: dict[int, Future[names.NameIndex]] = {}
#: Seconds without a new check before the names index of the latest one is built for the
#: documents whose requests an older index answered. A build (about a third of a full check)
#: during typing would take the interpreter from the check and from the requests themselves.
NAMES_IDLE_S = 0.4
#: Open documents a recent-index request read since their index was last built.
_WANTED: set[str] = set()
_IDLE: asyncio.TimerHandle | None = None


def _build(result: CheckResult) -> Future[names.NameIndex]:
    fut = _BUILDS.get(id(result))
    if fut is None:
        for key in [k for k, f in _BUILDS.items() if f.done()]:
            del _BUILDS[key]
        fut = _BUILDS[id(result)] = _POOL.submit(names.index_for, result)
    return fut


async def warm_names(analysis: Analysis, path: str, exact: bool = False,
                     ls: MgfeServer | None = None) -> None:  # fmt: skip
    """Have `path`'s names index ready. Wait for this analysis' own only when it must be this
    one (`exact`: rename, references) or no index knows the document yet; otherwise the newest
    one answers (see `names.usable`) and this analysis' is built once checks pause
    (`checked`), not now."""
    result = analysis.check_for(path)
    if result is None or names.cached(result) is not None:
        return
    older = names.usable(result, path)
    if exact or older is None or not names.covers(older, names.query_parse(analysis, path)):
        if ls is not None:
            ls.waits()
        await asyncio.wrap_future(_build(result))
    else:
        _WANTED.add(path)


def checked(analysis: Analysis, latest: Callable[[], Analysis | None]) -> None:
    """A check finished: once no newer one has come for `NAMES_IDLE_S`, build the names
    index of this one for the documents an older index answered for, and for those no index
    knows yet (just opened: their first hover must not wait for a build; `latest`: the newest
    finished analysis then)."""
    global _IDLE
    if _IDLE is not None:
        _IDLE.cancel()
        _IDLE = None
    for path in analysis.versions:
        result = analysis.check_for(path)
        if result is None or names.cached(result) is not None:
            continue
        older = names.usable(result, path)
        if older is None or not names.covers(older, names.query_parse(analysis, path)):
            _WANTED.add(path)
    if not _WANTED:
        return

    def idle() -> None:
        global _IDLE
        _IDLE = None
        if latest() is not analysis:
            return
        for path in sorted(_WANTED):
            result = analysis.check_for(path)
            if result is not None and names.cached(result) is None:
                _build(result)
        _WANTED.clear()

    _IDLE = asyncio.get_running_loop().call_later(NAMES_IDLE_S, idle)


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


def warm_messages(ls: MgfeServer) -> None:
    """Have the converter build its code for the messages of hover, completion and definition
    now: it is generated on first use (16 ms for the three), which the first request after a
    keystroke would wait for."""
    proto = ls.protocol
    where = {"textDocument": {"uri": "file:///warm.mgf"}, "position": {"line": 0, "character": 0}}
    for method in (types.TEXT_DOCUMENT_HOVER, types.TEXT_DOCUMENT_COMPLETION,
                   types.TEXT_DOCUMENT_DEFINITION):  # fmt: skip
        proto.structure_message({"jsonrpc": "2.0", "id": 0, "method": method, "params": where})
    zero = types.Position(line=0, character=0)
    span = types.Range(start=zero, end=zero)
    item = types.CompletionItem(label="a", kind=types.CompletionItemKind.Variable, detail="a")
    for message in (
        types.HoverResponse(id=0, result=types.Hover(contents=types.MarkupContent(
            kind=types.MarkupKind.Markdown, value="a"), range=span)),
        types.CompletionResponse(id=0, result=types.CompletionList(is_incomplete=True,
                                                                   items=[item])),
        types.DefinitionResponse(id=0, result=types.Location(uri="file:///warm.mgf", range=span)),
    ):  # fmt: skip
        proto._converter.unstructure(message)


#: A document feature: (analysis, document, params) -> the answer.
Answer = Callable[[Analysis, Document, Any], Any]


def _none() -> str:
    return ""


def _recent() -> str:
    return "recent"  # a recent names index will do (hover, definition, completion)


def _exact() -> str:
    return "exact"  # this analysis' own index (references, rename)


def _world_positions() -> str:
    return "recent" if SETTINGS.inlay.world_positions else ""


_TOKENS = types.SemanticTokensRegistrationOptions(
    legend=tokens.LEGEND,
    full=types.SemanticTokensFullDelta(delta=True),
    range=True,
    document_selector=[types.TextDocumentFilterLanguage(language="mgf"),
                       types.TextDocumentFilterLanguage(language="mgfe")],
)  # fmt: skip

#: The features that answer from one document's latest analysis: (method, options, which names
#: index the answer needs: none, a recent one or this analysis' own, the plain function).
DOCUMENT_FEATURES: list[tuple[str, object | None, Callable[[], str], Answer]] = [
    (types.TEXT_DOCUMENT_HOVER, None, _recent,
     lambda a, d, p: hover.hover(a, d.path, p.position)),
    (types.TEXT_DOCUMENT_COMPLETION, types.CompletionOptions(trigger_characters=[" ", "/"]),
     _recent, lambda a, d, p: completion.complete(a, d.path, p.position)),
    (types.TEXT_DOCUMENT_DEFINITION, None, _recent,
     lambda a, d, p: definition.definition(a, d.path, p.position)),
    (types.TEXT_DOCUMENT_DECLARATION, None, _recent,
     lambda a, d, p: definition.definition(a, d.path, p.position)),
    (types.TEXT_DOCUMENT_REFERENCES, None, _exact,
     lambda a, d, p: references.references(a, d.path, p.position,
                                           p.context.include_declaration)),
    (types.TEXT_DOCUMENT_DOCUMENT_HIGHLIGHT, None, _recent,
     lambda a, d, p: references.highlights(a, d.path, p.position)),
    (types.TEXT_DOCUMENT_PREPARE_RENAME, None, _exact,
     lambda a, d, p: rename.prepare(a, d.path, p.position)),
    (types.TEXT_DOCUMENT_SIGNATURE_HELP,
     types.SignatureHelpOptions(trigger_characters=[" "], retrigger_characters=[" "]), _none,
     lambda a, d, p: signature.signature_help(a, d.path, p.position)),
    (types.TEXT_DOCUMENT_SEMANTIC_TOKENS_FULL, _TOKENS, _none,
     lambda a, d, p: tokens.full(a, d.path, d.uri)),
    (types.TEXT_DOCUMENT_SEMANTIC_TOKENS_FULL_DELTA, None, _none,
     lambda a, d, p: tokens.delta(a, d.path, d.uri, p.previous_result_id)),
    (types.TEXT_DOCUMENT_SEMANTIC_TOKENS_RANGE, None, _none,
     lambda a, d, p: tokens.in_range(a, d.path, p.range)),
    (types.TEXT_DOCUMENT_FOLDING_RANGE, None, _none,
     lambda a, d, p: folding.folding_ranges(a, d.path)),
    (types.TEXT_DOCUMENT_SELECTION_RANGE, None, _none,
     lambda a, d, p: selection.selection_ranges(a, d.path, list(p.positions))),
    (types.TEXT_DOCUMENT_DOCUMENT_LINK, None, _none,
     lambda a, d, p: links.document_links(a, d.path)),
    (types.TEXT_DOCUMENT_DOCUMENT_COLOR, None, _none,
     lambda a, d, p: colours.document_colours(a, d.path)),
    (types.TEXT_DOCUMENT_COLOR_PRESENTATION, None, _none,
     lambda a, d, p: colours.presentations(a, d.path, p.color, p.range)),
    (types.TEXT_DOCUMENT_INLAY_HINT, None, _world_positions,
     lambda a, d, p: inlay.inlay_hints(a, d.path, p.range, SETTINGS.inlay)),
]  # fmt: skip


def _document_handler(
    find: Callable[..., Awaitable[Found]],
    found: Callable[[MgfeServer, str, bool], Awaitable[Found]],
    method: str,
    with_names: Callable[[], str],
    answer: Answer,
) -> Callable[[MgfeServer, Any], Awaitable[Any]]:
    async def handler(ls: MgfeServer, params: Any) -> Any:
        mode = with_names()
        uri = params.text_document.uri
        hit = await (found(ls, uri, mode == "exact") if mode else find(ls, uri))
        return answer(hit[1], hit[0], params) if hit is not None else None

    handler.__name__ = handler.__qualname__ = "on_" + method.replace("/", "_")
    return handler


def register(
    server: LanguageServer,
    find: Callable[..., Awaitable[Found]],
    guarded: Guard,
) -> None:
    async def found(ls: MgfeServer, uri: str, exact: bool = False) -> Found:
        hit = await find(ls, uri)
        if hit is not None:
            await warm_names(hit[1], hit[0].path, exact, ls)
        return hit

    for method, options, with_names, answer in DOCUMENT_FEATURES:
        handler = _document_handler(find, found, method, with_names, answer)
        server.feature(method, options)(guarded(handler))

    # Not guarded: a refused rename must reach the client as an error with its reason.
    @server.feature(types.TEXT_DOCUMENT_RENAME, types.RenameOptions(prepare_provider=True))
    async def on_rename(ls: MgfeServer, params: types.RenameParams) -> Any:
        hit = await find(ls, params.text_document.uri, True)  # edits of the text as it is now
        if hit is None:
            return None
        await warm_names(hit[1], hit[0].path, True, ls)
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

    @server.feature(types.WORKSPACE_SYMBOL)
    @guarded
    async def on_workspace_symbol(ls: MgfeServer, params: types.WorkspaceSymbolParams) -> Any:
        texts = {d.path: d.text for d in ls.store.docs.values()}
        roots = list(ls.store.roots)

        def query() -> list[types.WorkspaceSymbol]:
            files = [f for r in roots for f in ls.store.includers.scene_files(r)]
            return SYMBOLS.query(params.query, files, texts)

        ls.waits()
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
        warm_messages(ls)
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
        ls.waits()  # a render takes seconds: checks go on meanwhile
        return await preview.run(doc.text, doc.path, uri, doc.version, kw)
