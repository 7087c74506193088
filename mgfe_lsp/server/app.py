"""The `mgfe-lsp` server: the LanguageServer instance, every feature's registration, `main()`.

Handlers are thin: they find the document, get the current analysis and call one plain function
of a feature module. Checks run in one worker thread of our own and never overlap, so the
parser's line cache is used by one thread at a time. Stdin is read by the event loop itself
when it is a pipe (see `serve_stdio`). No handler raises to the client: a failure is logged and
answers None.
"""

from __future__ import annotations

import argparse
import asyncio
import functools
import gc
import inspect
import logging
import os
import stat
import sys
import threading
from collections.abc import Callable, Generator
from concurrent.futures import ThreadPoolExecutor
from pathlib import PurePosixPath
from typing import Any, TypeVar

from lsprotocol import types
from pygls.io_ import StdoutWriter, run_async
from pygls.protocol.language_server import LanguageServerProtocol, lsp_method

import mgfe_lsp._blas  # noqa: F401  (first: before numpy is imported)
from mgfe_lsp.fmt.config import ConfigCache
from mgfe_lsp.semantics.resume import Cancelled
from mgfe_lsp.server import features, formatting, preview, symbols
from mgfe_lsp.server import publish as diag
from mgfe_lsp.server.base import ServerBase
from mgfe_lsp.server.documents import Analysis, Document, DocumentStore, uri_to_path
from mgfe_lsp.util import package_version
from mgfe_lsp.workspace.config import CONFIG_NAMES

log = logging.getLogger("mgfe_lsp.server")
F = TypeVar("F", bound=Callable[..., Any])


class _Protocol(LanguageServerProtocol):
    """pygls' protocol without its own copy of each edit: the store applies changes to its
    documents (pygls would rebuild its copy line by line in Python, on every keystroke, and
    nothing reads it)."""

    #: Ids of notifications whose handlers are done, dropped at the next handler's start.
    _done_notifications: list[Any]

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self._done_notifications = []

    def _handle_request(self, msg_id: Any, method_name: str, params: Any) -> None:
        gate: diag.RequestGate | None = getattr(self._server, "gate", None)
        if gate is not None:
            gate.enter(msg_id)
        super()._handle_request(msg_id, method_name, params)

    def _execute_handler(
        self,
        msg_id: Any,
        handler: Any,
        callback: Callable[[Any], None],
        args: Any = None,
        kwargs: Any = None,
    ) -> None:
        # pygls keeps the future of an asynchronous or generator handler by message id until
        # its response is sent; a notification has no response, so each one (every didChange)
        # stayed there for good: it is dropped once done. Not in the done callback itself:
        # that runs inside `future.cancel()` too, while `shutdown` iterates over the futures.
        done = self._done_notifications
        while done:
            self._request_futures.pop(done.pop(), None)
        if callback == self._check_handler_result:
            notified = callback

            def callback(future: Any) -> None:
                done.append(msg_id)
                notified(future)

        super()._execute_handler(msg_id, handler, callback, args, kwargs)

    def _send_response(self, msg_id: Any, result: Any | None = None, error: Any = None) -> None:
        super()._send_response(msg_id, result, error)
        gate: diag.RequestGate | None = getattr(self._server, "gate", None)
        if gate is not None:
            gate.leave(msg_id)

    @lsp_method(types.TEXT_DOCUMENT_DID_CHANGE)
    def lsp_text_document__did_change(
        self, params: types.DidChangeTextDocumentParams
    ) -> Generator[Any, Any, None]:
        if (user_handler := self.fm.features.get(types.TEXT_DOCUMENT_DID_CHANGE)) is not None:
            yield user_handler, (params,), None


class MgfeServer(ServerBase):
    def __init__(self) -> None:
        super().__init__("mgfe-lsp", package_version(), protocol_cls=_Protocol)
        self.store = DocumentStore()
        self.check_pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="mgfe-check")
        self.rules_url = diag.default_rules_url()
        self.format_configs = ConfigCache()
        #: Push diagnostics unless the client pulls them (both would show every one twice).
        self.push = True
        self.published: dict[str, str] = {}
        #: Settings the server itself reads (`initializationOptions`, `didChangeConfiguration`).
        self.settings = diag.ServerSettings()
        self.scheduler = diag.Scheduler(self.publish, self.settings.delay)
        self.settings.on_change = self._settings_changed
        self.debouncer = self.scheduler  # the name the feature modules poke
        self.gate = diag.RequestGate()
        self.geometry = diag.GeometryPasses(self.settings, self.store.latest,
                                            lambda: self.store.generation, self.gate.pauser,
                                            self._send)  # fmt: skip
        self._scan: threading.Thread | None = None
        self._frozen_live = 0

    def _settings_changed(self) -> None:
        self.scheduler.delay = self.settings.delay

    def waits(self) -> None:
        """The request being answered waits for a check: the check must not wait for it."""
        self.gate.leave(self.protocol.msg_id)

    async def analysis(self) -> Analysis:
        """A fresh analysis (what pull diagnostics answer with): waits for the check."""
        loop = asyncio.get_running_loop()
        self.waits()
        while True:
            try:
                run = functools.partial(self.store.analyze, pause=self.gate.pauser())
                return await loop.run_in_executor(self.check_pool, run)
            except Cancelled:
                await asyncio.sleep(0)  # an edit arrived meanwhile: check that one

    async def latest(self, path: str) -> Analysis:
        """The latest finished analysis, without waiting for a running check (features map it
        through the edits since: see `Analysis`); waits only when none has checked `path` yet
        (a document just opened)."""
        got = self.store.latest()
        if got is not None and path in got.results:
            return got
        return await self.analysis()

    def scan_includers(self) -> None:
        """Find the workspace's includers in the background; check again when found."""
        roots = list(self.store.roots)
        if not roots or (self._scan is not None and self._scan.is_alive()):
            return
        loop = asyncio.get_running_loop()

        def run() -> None:
            try:
                self.store.includers.scan(roots)
            except Exception:
                log.exception("includer scan failed")
                return
            if self.store.includers.truncated:
                log.warning("includer scan stopped early: %s", self.store.includers.truncated)
            loop.call_soon_threadsafe(self._includers_found)

        self._scan = threading.Thread(target=run, name="mgfe-includers", daemon=True)
        self._scan.start()

    def _includers_found(self) -> None:
        self.store.bump()
        self.scheduler.poke()

    def log_info(self, message: str) -> None:
        log.info(message)
        self.window_log_message(
            types.LogMessageParams(type=types.MessageType.Info, message=message)
        )

    async def publish(self) -> None:
        loop = asyncio.get_running_loop()
        try:
            await self.gate.quiet()  # a request sent with the edit is answered first
            try:
                run = functools.partial(self.store.analyze, pause=self.gate.pauser())
                analysis = await loop.run_in_executor(self.check_pool, run)
            except Cancelled:
                return  # a newer edit superseded it; the scheduler checks that one next
            if analysis.generation != self.store.generation:
                return  # a newer edit arrived; its own check will publish
            self.geometry.reuse(analysis)
            self._send(analysis)
            self._freeze()
            features.checked(analysis, self.store.latest)
            self.geometry.after_check(analysis, self.scheduler.last_poke)
        except Exception:
            log.exception("publishing diagnostics failed")

    def _send(self, analysis: Analysis) -> None:
        """Publish each open document's diagnostics that changed (`analysis` is current)."""
        refresh = False
        for doc in list(self.store.docs.values()):
            items = diag.for_path(analysis, doc.path, self.rules_url)
            version = analysis.versions.get(doc.path)
            rid = diag.result_id(version, items)
            old = self.published.get(doc.uri)
            if old == rid:
                continue
            self.published[doc.uri] = rid
            if self.push:
                self.text_document_publish_diagnostics(
                    types.PublishDiagnosticsParams(uri=doc.uri, version=version, diagnostics=items)
                )
            elif old is not None and old.split(":")[0] == rid.split(":")[0]:
                refresh = True  # changed without an edit of its own: the client must re-pull
        if refresh and _refresh_supported(self):
            self.workspace_diagnostic_refresh(None)

    def _freeze(self) -> None:
        """Keep the cyclic collector off the long-lived results (parses, checkpoints): it
        would walk them all again after every check. Frozen objects in reference cycles are
        never collected, so once the frozen heap has doubled since the last full collection
        it is thawed and collected: cyclic garbage never outgrows what is alive, at a cost
        amortised over the checks that made it."""
        if gc.get_freeze_count() > 2 * self._frozen_live + 20_000:
            gc.unfreeze()
            gc.collect()
            gc.freeze()
            self._frozen_live = gc.get_freeze_count()
        else:
            gc.freeze()


def _refresh_supported(ls: MgfeServer) -> bool:
    ws = ls.client_capabilities.workspace
    return bool(ws and ws.diagnostics and ws.diagnostics.refresh_support)


def guarded(fn: F) -> F:
    """Log a handler's failure and answer None: a crash must never reach the editor."""
    if inspect.iscoroutinefunction(fn):

        @functools.wraps(fn)
        async def run_async(*args: Any) -> Any:
            try:
                return await fn(*args)
            except Exception:
                log.exception("%s failed", fn.__name__)
                return None

        return run_async  # type: ignore[return-value]

    @functools.wraps(fn)
    def run(*args: Any) -> Any:
        try:
            return fn(*args)
        except Exception:
            log.exception("%s failed", fn.__name__)
            return None

    return run  # type: ignore[return-value]


server = MgfeServer()


async def _doc_and_analysis(
    ls: MgfeServer, uri: str, fresh: bool = False
) -> tuple[Document, Analysis] | None:
    """The document and the latest analysis (never waiting for a running check), or with
    `fresh` the analysis of the document as it is now (diagnostics, their fixes)."""
    doc = ls.store.get(uri)
    if doc is None:
        log.debug("request for %s, which is not open", uri)
        return None
    return doc, await (ls.analysis() if fresh else ls.latest(doc.path))


# ------------------------------------------------------------------ lifecycle and text sync


@server.feature(types.INITIALIZE)
@guarded
def initialize(ls: MgfeServer, params: types.InitializeParams) -> None:
    enc = ls.workspace.position_encoding
    ls.store.encoding = str(getattr(enc, "value", enc) or "utf-16")
    folders = params.workspace_folders or []
    uris = [f.uri for f in folders] or ([params.root_uri] if params.root_uri else [])
    ls.store.roots = [uri_to_path(u) for u in uris]
    opts = params.initialization_options if isinstance(params.initialization_options, dict) else {}
    td = params.capabilities.text_document
    pulls = bool(td and td.diagnostic)
    mode = opts.get("diagnosticMode", "auto")
    ls.push = mode == "push" or (mode != "pull" and not pulls)
    ls.store.allow_outside = opts.get("allowOutsideWorkspace") is True
    if isinstance(opts.get("rulesUrl"), str):
        ls.rules_url = opts["rulesUrl"]
    ls.settings.update(opts)
    features.SETTINGS.update(opts)
    ls.scan_includers()


@server.feature(types.WORKSPACE_DID_CHANGE_WORKSPACE_FOLDERS)
@guarded
def folders_changed(ls: MgfeServer, params: types.DidChangeWorkspaceFoldersParams) -> None:
    removed = {uri_to_path(f.uri) for f in params.event.removed}
    added = [uri_to_path(f.uri) for f in params.event.added]
    ls.store.roots = [r for r in ls.store.roots if r not in removed] + added
    ls.store.invalidate()
    ls.scan_includers()
    ls.scheduler.poke()


@server.feature(types.TEXT_DOCUMENT_DID_OPEN)
@guarded
def did_open(ls: MgfeServer, params: types.DidOpenTextDocumentParams) -> None:
    td = params.text_document
    ls.geometry.interrupt()
    ls.store.open(td.uri, td.text, td.version, td.language_id)
    ls.scheduler.poke()


@server.feature(types.TEXT_DOCUMENT_DID_CHANGE)
@guarded
def did_change(ls: MgfeServer, params: types.DidChangeTextDocumentParams) -> None:
    ls.geometry.interrupt()  # first: a running pass would slow applying the edit
    # Applied to our own copy (pygls' copy splits lines at form feeds, an MGF blank).
    ls.store.change(params.text_document.uri, params.text_document.version, params.content_changes)
    ls.scheduler.poke()


@server.feature(types.TEXT_DOCUMENT_DID_SAVE)
@guarded
def did_save(ls: MgfeServer, params: types.DidSaveTextDocumentParams) -> None:
    if PurePosixPath(uri_to_path(params.text_document.uri)).name in CONFIG_NAMES:
        _config_changed(ls)
    ls.scheduler.poke()


@server.feature(types.TEXT_DOCUMENT_DID_CLOSE)
@guarded
def did_close(ls: MgfeServer, params: types.DidCloseTextDocumentParams) -> None:
    uri = params.text_document.uri
    ls.geometry.interrupt()
    ls.store.close(uri)
    ls.published.pop(uri, None)
    if ls.push:  # the server owns pushed diagnostics: clear them, or they stay forever
        ls.text_document_publish_diagnostics(
            types.PublishDiagnosticsParams(uri=uri, diagnostics=[])
        )
    ls.scheduler.poke()  # the other documents may have been checked in its context


@server.feature(types.WORKSPACE_DID_CHANGE_WATCHED_FILES)
@guarded
def watched_files(ls: MgfeServer, params: types.DidChangeWatchedFilesParams) -> None:
    if any(PurePosixPath(uri_to_path(c.uri)).name in CONFIG_NAMES for c in params.changes):
        _config_changed(ls)
    ls.store.invalidate()  # an include or configuration changed on disk
    ls.scheduler.poke()


def _config_changed(ls: MgfeServer) -> None:
    ls.store.invalidate()
    ls.format_configs = ConfigCache()


# ------------------------------------------------------------------ features


@server.feature(
    types.TEXT_DOCUMENT_DIAGNOSTIC,
    types.DiagnosticOptions(identifier="mgfe", inter_file_dependencies=True,
                            workspace_diagnostics=True),
)  # fmt: skip
@guarded
async def pull_diagnostics(ls: MgfeServer, params: types.DocumentDiagnosticParams) -> Any:
    found = await _doc_and_analysis(ls, params.text_document.uri, fresh=True)
    if found is None:
        return types.FullDocumentDiagnosticReport(items=[])
    doc, analysis = found
    items = diag.for_path(analysis, doc.path, ls.rules_url)
    rid = diag.result_id(analysis.versions.get(doc.path), items)
    ls.published[doc.uri] = rid
    if params.previous_result_id == rid:
        return types.UnchangedDocumentDiagnosticReport(result_id=rid)
    return types.FullDocumentDiagnosticReport(items=items, result_id=rid)


@server.feature(types.TEXT_DOCUMENT_DOCUMENT_SYMBOL)
@guarded
async def on_document_symbol(ls: MgfeServer, params: types.DocumentSymbolParams) -> Any:
    found = await _doc_and_analysis(ls, params.text_document.uri)
    if found is None:
        return None
    syms = symbols.document_symbols(found[1], found[0].path)
    td = ls.client_capabilities.text_document
    ds = td.document_symbol if td else None
    if syms is not None and not (ds and ds.hierarchical_document_symbol_support):
        return symbols.flatten(syms, params.text_document.uri)
    return syms


async def _format(ls: MgfeServer, uri: str, rng: types.Range | None) -> Any:
    doc = ls.store.get(uri)
    if doc is None:
        return None
    loop = asyncio.get_running_loop()
    run = functools.partial(
        formatting.text_edits,
        doc.text,
        doc.path,
        ls.store.encoding,
        rng,
        ls.format_configs,
        ls.settings.format,
    )
    ls.waits()  # behind a running check
    edits, why = await loop.run_in_executor(ls.check_pool, run)
    if edits is None and why != "already formatted":
        ls.log_info(f"{PurePosixPath(doc.path).name}: {why}")
    return edits


@server.feature(types.TEXT_DOCUMENT_FORMATTING)
@guarded
async def on_formatting(ls: MgfeServer, params: types.DocumentFormattingParams) -> Any:
    return await _format(ls, params.text_document.uri, None)


@server.feature(types.TEXT_DOCUMENT_RANGE_FORMATTING)
@guarded
async def on_range_formatting(ls: MgfeServer, params: types.DocumentRangeFormattingParams) -> Any:
    return await _format(ls, params.text_document.uri, params.range)


features.register(server, _doc_and_analysis, guarded)

# ------------------------------------------------------------------ entry point


class _StreamReader:
    """pygls' reader interface over an asyncio stream (EOF reads as b"", as pygls expects)."""

    def __init__(self, stream: asyncio.StreamReader) -> None:
        self.stream = stream

    async def readline(self) -> bytes:
        try:
            return await self.stream.readuntil(b"\n")
        except asyncio.IncompleteReadError as e:
            return e.partial  # the end of the input
        except asyncio.LimitOverrunError as e:
            # A junk line longer than the buffer: handed on in pieces (no header reads so).
            return await self.stream.read(max(e.consumed, 1))

    async def readexactly(self, n: int) -> bytes:
        try:
            return await self.stream.readexactly(n)
        except asyncio.IncompleteReadError:
            return b""


def _own_pipe(stdin: Any, stdout: Any) -> bool:
    """Can the event loop read `stdin` itself? It must be a pipe or socket that is not also
    `stdout` (the loop makes it non-blocking, and writes to a shared descriptor would fail)."""
    try:
        st_in, st_out = os.fstat(stdin.fileno()), os.fstat(stdout.fileno())
    except (OSError, AttributeError, ValueError):
        return False
    if not (stat.S_ISFIFO(st_in.st_mode) or stat.S_ISSOCK(st_in.st_mode)):
        return False
    return (st_in.st_dev, st_in.st_ino) != (st_out.st_dev, st_out.st_ino)


def serve_stdio(ls: MgfeServer, stdin: Any, stdout: Any) -> None:
    """Serve JSON-RPC over stdio. pygls reads stdin in its thread pool, one header line and one
    body per round trip between that thread and the event loop, and while a check runs each
    round trip waits for the interpreter; read by the loop itself, a request that comes with
    (or during) an edit is parsed at once. Other kinds of stdin go through pygls' reader."""
    if not _own_pipe(stdin, stdout):
        ls.start_io(stdin=stdin, stdout=stdout)
        return

    async def run() -> None:
        loop = asyncio.get_running_loop()
        stream = asyncio.StreamReader(limit=1 << 20, loop=loop)
        await loop.connect_read_pipe(lambda: asyncio.StreamReaderProtocol(stream), stdin)
        assert ls._stop_event is not None
        await run_async(ls._stop_event, _StreamReader(stream), ls.protocol, log,
                        ls.report_server_error)  # fmt: skip

    ls._stop_event = threading.Event()
    ls.protocol.set_writer(StdoutWriter(stdout))
    try:
        asyncio.run(run())
    except BrokenPipeError:
        log.error("the client closed the connection")
    except (KeyboardInterrupt, SystemExit):
        pass
    finally:
        ls.shutdown()  # type: ignore[no-untyped-call]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="mgfe-lsp", description="MGF / MGFE language server (stdio)")
    ap.add_argument("--version", action="version", version=f"mgfe-lsp {package_version()}")
    ap.add_argument("--stdio", action="store_true", help="talk over stdin/stdout (the default)")
    ap.add_argument("--log-level", default="WARNING", help="stderr log level (default WARNING)")
    args = ap.parse_args(argv)
    # INFO would make pygls log every JSON message it sends.
    logging.basicConfig(level=args.log_level.upper(), stream=sys.stderr)
    # Checks and names indexes run in threads: a request waits for the interpreter at most
    # this long (the default, 5 ms, is paid several times by each request under a check).
    sys.setswitchinterval(0.001)
    rpc_out = sys.stdout.buffer  # keep the real stdout for JSON-RPC only ...
    sys.stdout = sys.stderr  # ... so a stray print() cannot corrupt the stream
    try:
        serve_stdio(server, sys.stdin.buffer, rpc_out)
    finally:
        server.geometry.close()
        preview.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
