"""Core diagnostics -> LSP diagnostics (push and pull), the scheduler that batches typing, and
the geometry passes that follow a pause.

A publish carries the document version it was computed for; a result computed for an older
generation is dropped (a newer check is already scheduled), so stale diagnostics never reach
the client.
"""

from __future__ import annotations

import asyncio
import gc
import hashlib
import json
import logging
import threading
import time
from collections.abc import Awaitable, Callable
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from lsprotocol import types

from mgfe_lsp.diagnostics import Diagnostic, Severity
from mgfe_lsp.semantics.checker import CheckResult
from mgfe_lsp.semantics.resume import Cancelled
from mgfe_lsp.server.documents import Analysis, Key, path_to_uri
from mgfe_lsp.server.findings import Kept, geometry_view
from mgfe_lsp.util import printable
from mgfe_lsp.workspace import files

log = logging.getLogger(__name__)

SOURCE = "mgfe"
_START = types.Range(start=types.Position(0, 0), end=types.Position(0, 0))
#: Default pause that ends a burst of typing (the `diagnosticDelay` setting, in ms).
DELAY_S = 0.05
#: Default pause after the last edit before the geometry checks run (`geometryDelay`).
GEOMETRY_DELAY_S = 0.4

_SEVERITY = {
    Severity.ERROR: types.DiagnosticSeverity.Error,
    Severity.WARNING: types.DiagnosticSeverity.Warning,
    Severity.INFO: types.DiagnosticSeverity.Information,
    Severity.HINT: types.DiagnosticSeverity.Hint,
}
_TAGS = {
    "unnecessary": types.DiagnosticTag.Unnecessary,
    "deprecated": types.DiagnosticTag.Deprecated,
}


def default_rules_url() -> str:
    """The rule catalogue next to the package (a source checkout), or "" when not shipped."""
    rules = Path(__file__).resolve().parents[2] / "docs" / "rules.md"
    return rules.as_uri() if rules.is_file() else ""


def _anchor(d: Diagnostic) -> str:
    # GitHub-style heading anchor of "## MG201 `undefined-vertex` (error)".
    return f"{d.code.lower()}-{d.rule.name}-{d.rule.severity.label}"


#: LSP diagnostics already built, by everything they are made of: after a keystroke nearly
#: every finding of a document is published again unchanged (only moved in offsets, or not at
#: all), and building one (the converter's validators) cost 40 us, 8 ms for the office scene.
#: path -> its diagnostics as last published, by what they show: the next publish of the path
#: reuses the unchanged ones and keeps only its own, so the memory is one publish per path
#: (a cache of every diagnostic ever built filled with each edit's shifted positions).
_BUILT: dict[str, dict[tuple[object, ...], types.Diagnostic]] = {}
#: Paths whose last publish is kept (the open documents, and then some).
_BUILT_PATHS = 64


def to_lsp(
    analysis: Analysis,
    d: Diagnostic,
    severity: Severity,
    rules_url: str = "",
    built: dict[tuple[object, ...], types.Diagnostic] | None = None,
) -> types.Diagnostic:
    """The LSP diagnostic of `d`; the one last published for its path when unchanged
    (`built` collects what this publish shows)."""
    if d.related or d.chain:
        return _build(analysis, d, severity, rules_url)
    a, b = analysis.positions(d.path, d.start, d.end)
    key = (a.line, a.character, b.line, b.character, d.rule, d.message, severity, rules_url)
    last = _BUILT.get(d.path)
    hit = last.get(key) if last is not None else None
    if hit is None:
        hit = _build(analysis, d, severity, rules_url, types.Range(start=a, end=b))
    if built is not None:
        built[key] = hit
    return hit


def _build(analysis: Analysis, d: Diagnostic, severity: Severity, rules_url: str,
           rng: types.Range | None = None) -> types.Diagnostic:  # fmt: skip
    related = [
        types.DiagnosticRelatedInformation(
            location=types.Location(
                uri=path_to_uri(r.path), range=analysis.range(r.path, r.start, r.end)
            ),
            message=printable(r.message),
        )
        for r in d.related
    ]
    for includer, offset in d.chain:  # outermost first, as the checker records it
        end = analysis.line_end(includer, offset)
        related.append(
            types.DiagnosticRelatedInformation(
                location=types.Location(
                    uri=path_to_uri(includer), range=analysis.range(includer, offset, end)
                ),
                message="included from here",
            )
        )
    tags = [_TAGS[t] for t in d.rule.tags if t in _TAGS]
    return types.Diagnostic(
        range=rng or analysis.range(d.path, d.start, d.end),
        # As mgfe-lint shows them: scene text quoted in a message has its control characters,
        # bidi overrides and lone surrogates spelled out (a NUL cuts some clients' strings, a
        # surrogate cannot be sent as UTF-8 at all).
        message=printable(d.message),
        severity=_SEVERITY[severity],
        code=d.code,
        code_description=(
            types.CodeDescription(href=f"{rules_url}#{_anchor(d)}") if rules_url else None
        ),
        source=SOURCE,
        tags=tags or None,
        related_information=related or None,
    )


def for_path(analysis: Analysis, path: str, rules_url: str = "") -> list[types.Diagnostic]:
    built: dict[tuple[object, ...], types.Diagnostic] = {}
    out = [to_lsp(analysis, d, sev, rules_url, built) for d, sev in analysis.kept.get(path, ())]
    _BUILT.pop(path, None)
    _BUILT[path] = built  # the newest last: the oldest path is forgotten first
    while len(_BUILT) > _BUILT_PATHS:
        del _BUILT[next(iter(_BUILT))]
    for folder, message in reversed(analysis.config_warnings):
        if folder and not files.inside(path, folder):
            continue
        warning = types.DiagnosticSeverity.Warning
        out.insert(
            0, types.Diagnostic(range=_START, message=message, severity=warning, source=SOURCE)
        )
    if analysis.config_error:
        out.insert(
            0,
            types.Diagnostic(
                range=_START,
                message=f"configuration error (diagnostics are off): {analysis.config_error}",
                severity=types.DiagnosticSeverity.Error,
                source=SOURCE,
            ),
        )
    return out


def result_id(version: int | None, diags: list[types.Diagnostic]) -> str:
    """Per version, and per content: an includer's edit changes a fragment's diagnostics
    without changing the fragment's version."""
    blob = json.dumps([(d.range.start.line, d.range.start.character, d.code, d.message)
                       for d in diags]).encode()  # fmt: skip
    return f"{version}:{hashlib.blake2b(blob, digest_size=8).hexdigest()}"


def _ms(raw: object) -> float | None:
    """A delay setting in ms (0 to 10 s), in seconds; None when not one."""
    if isinstance(raw, (int, float)) and not isinstance(raw, bool) and 0 <= raw <= 10_000:
        return raw / 1000
    return None


class ServerSettings:
    """What the server's own machinery reads from the editor's settings (section `mgfe`, or
    `initializationOptions`): `diagnosticDelay`, the pause in ms that ends a burst of typing;
    `geometry` (on unless false, when the geometry package is installed) and `geometryDelay`,
    the pause in ms after the last edit before the geometry checks run; and `format`,
    formatter options under the project's `[format]` table."""

    def __init__(self) -> None:
        self.delay = DELAY_S
        self.geometry = True
        self.geometry_delay = GEOMETRY_DELAY_S
        self.on_change: Callable[[], object] | None = None
        #: Formatter options (`format`: the FormatOptions field names); the project's `[format]`
        #: table overrides them.
        self.format: dict[str, object] = {}

    def update(self, raw: object) -> None:
        if not isinstance(raw, dict):
            return
        fmt = raw.get("format")
        if isinstance(fmt, dict):
            self.format = {k: v for k, v in fmt.items() if isinstance(k, str)}
        if isinstance(raw.get("geometry"), bool):
            self.geometry = raw["geometry"]
        geometry_delay = _ms(raw.get("geometryDelay"))
        if geometry_delay is not None:
            self.geometry_delay = geometry_delay
        delay = _ms(raw.get("diagnosticDelay"))
        if delay is not None:
            self.delay = delay
            if self.on_change is not None:
                self.on_change()


class Scheduler:
    """When to check: at once after a keystroke that follows a pause, else `delay` seconds after
    the last of a burst; never two checks at a time. A check that a newer edit supersedes stops
    at its next checkpoint (the store cancels it), and the next one starts when the burst
    pauses."""

    def __init__(self, run: Callable[[], Awaitable[object]], delay: float = DELAY_S) -> None:
        self.run = run
        self.delay = delay
        self._last = -1e9
        self._dirty = False
        self._running = False
        self._timer: asyncio.TimerHandle | None = None
        self._task: asyncio.Task[None] | None = None

    @property
    def last_poke(self) -> float:
        """When the last edit (or other change) asked for a check, in the loop's time."""
        return self._last

    def poke(self) -> None:
        loop = asyncio.get_running_loop()
        now = loop.time()
        idle = now - self._last >= self.delay
        self._last = now
        self._dirty = True
        if self._running:
            return
        if self._timer is not None:
            self._timer.cancel()
            self._timer = None
        if idle:
            self._start()
        else:
            self._timer = loop.call_later(self.delay, self._start)

    def _start(self) -> None:
        self._timer = None
        if not self._running:
            self._running = True
            self._task = asyncio.ensure_future(self._loop())

    async def _loop(self) -> None:
        loop = asyncio.get_running_loop()
        try:
            while self._dirty:
                self._dirty = False
                await self.run()
                if self._dirty:  # typing went on during the check: wait for a pause
                    wait = self.delay - (loop.time() - self._last)
                    if wait > 0:
                        await asyncio.sleep(wait)
        finally:
            self._running = False


class GeometryPasses:
    """The geometry checks (MG6xx), run after a check once typing pauses.

    A check publishes its findings at once (`lint_view`: no geometry). `settings.geometry_delay`
    after the last edit, the components that check changed are walked again recording their
    primitives, `check_primitives` runs on them (`geometry_view`), all in one thread of its
    own, and the documents are published again with the geometry findings merged. A pass runs
    only for the current generation, polls `cancel` every few entities and primitives, and
    stops once a newer edit supersedes it; what a superseded pass found is never published, so
    geometry findings of version N never reach a client after version N+1's diagnostics. A
    check's publish drops the previous geometry findings of the components it changed; those of
    components it did not change (the same check result) are kept, being still true.
    """

    def __init__(
        self,
        settings: ServerSettings,
        latest: Callable[[], Analysis | None],
        generation: Callable[[], int],
        pauser: Callable[[], Callable[[], None]],
        publish: Callable[[Analysis], object],
    ) -> None:
        self.settings = settings
        self.latest = latest
        self.generation = generation
        self.pauser = pauser
        self.publish = publish
        self.pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="mgfe-geometry")
        #: False once the geometry package failed to import.
        self.available = True
        self.closed = False
        #: Set by `interrupt` (and `close`): the running pass stops.
        self._stop = False
        #: The last pass's geometry view of each component, with the check it was made from.
        self._views: dict[Key, tuple[CheckResult, dict[str, Kept]]] = {}
        self._timer: asyncio.TimerHandle | None = None
        self._wanted: Analysis | None = None
        self._task: asyncio.Task[None] | None = None
        #: Seconds the last pass took (for logs and benchmarks).
        self.last_s = 0.0
        #: The last cancelled pass's exception, holding what it built until the next pass.
        self._dropped: Cancelled | None = None
        #: A pass turned the cyclic collector off: it is turned on again on the loop.
        self._collector_off = False

    @property
    def on(self) -> bool:
        return self.settings.geometry and self.available and not self.closed

    def reuse(self, analysis: Analysis) -> None:
        """Before a check's publish: components it did not check again keep their geometry."""
        if not self.on:
            self._views = {}
            return
        if analysis.geometry or not self._views or analysis.config_error:
            return
        # Only views still true are kept: the others would hold their old checks alive.
        self._views = {k: hit for k, result, _ in analysis.components
                       if (hit := self._views.get(k)) is not None and hit[0] is result}  # fmt: skip
        if self._views:
            self._merge(analysis)

    def after_check(self, analysis: Analysis, last_edit: float) -> None:
        """After a check's publish: run the pass `geometry_delay` after the last edit."""
        self._collector_on()  # the check's results are frozen by now
        if not self.on or analysis.config_error or analysis.resolver is None:
            return
        if all(key in analysis.geometry for key, _, _ in analysis.components):
            return
        loop = asyncio.get_running_loop()
        if self._timer is not None:
            self._timer.cancel()
        wait = max(0.0, self.settings.geometry_delay - (loop.time() - last_edit))
        self._timer = loop.call_later(wait, self._start, analysis)

    def interrupt(self) -> None:
        """An edit arrived (on the loop, before it is applied): a running pass stops at its
        next poll, before the edit's own work (which it would slow) bumps the generation."""
        self._stop = True

    def close(self) -> None:
        """At exit: a running pass stops at its next poll (the pool's thread is joined)."""
        self.closed = self._stop = True
        self.pool.shutdown(wait=False, cancel_futures=True)

    def _collector_on(self) -> None:
        if self._collector_off:
            self._collector_off = False
            gc.enable()

    def _view(self, key: Key, result: CheckResult) -> dict[str, Kept] | None:
        hit = self._views.get(key)
        return hit[1] if hit is not None and hit[0] is result else None

    def _merge(self, analysis: Analysis) -> None:
        """`analysis.kept` with the geometry views there are for its components (on the loop:
        the dictionary is replaced whole, never changed in place)."""
        kept: dict[str, Kept] = {}
        done = set()
        for key, result, plain in analysis.components:
            view = self._view(key, result)
            if view is not None:
                done.add(key)
            for p, items in (plain if view is None else view).items():
                kept.setdefault(p, []).extend(items)
        analysis.kept = kept
        analysis.geometry = frozenset(done)

    def _start(self, analysis: Analysis) -> None:
        self._timer = None
        self._wanted = analysis
        if self._task is None or self._task.done():
            self._task = asyncio.ensure_future(self._loop())

    async def _loop(self) -> None:
        while self._wanted is not None:
            analysis, self._wanted = self._wanted, None
            if analysis.generation == self.generation() and self.on:
                await self._run(analysis)

    async def _run(self, analysis: Analysis) -> None:
        generation, resolver = analysis.generation, analysis.resolver
        assert resolver is not None
        self._stop = self.closed  # an interrupt was for an earlier pass: this one is current
        pause = self.pauser()  # requests first, as for checks

        def cancel() -> bool:
            pause()
            # Hand the interpreter over at once to a thread that waits for it (the loop, a
            # check): otherwise it waits for the switch interval, which the kernel's timer
            # may stretch to several milliseconds, at each hand-over.
            time.sleep(0)
            return self._stop or self.generation() != generation

        todo = [(k, r) for k, r, _ in analysis.components if k not in analysis.geometry]
        if not todo:
            return  # a pass asked for again (a save, say) while this analysis's ran

        def job() -> dict[Key, dict[str, Kept]] | None:
            # Off for the whole pass, and on again only on the loop, once no check runs: turned
            # on in this thread (as the geometry's own pauses would) while a check runs, the
            # collector's next pass would walk everything both allocated meanwhile.
            if gc.isenabled():
                gc.disable()
                self._collector_off = True
            self._dropped = None  # the last cancelled pass's records: typing has paused
            try:
                return {k: geometry_view(k, r, resolver, analysis.texts, cancel,
                                         analysis.allow_outside) for k, r in todo}  # fmt: skip
            except Cancelled as stop:
                # Freeing what the pass built (its walk's records, through the traceback's
                # frames) takes tens of ms of the interpreter, just when the edit that
                # cancelled it is being checked: it is freed when the next pass starts.
                self._dropped = stop
                return None

        t = time.monotonic()
        try:
            views = await asyncio.get_running_loop().run_in_executor(self.pool, job)
        except ImportError:
            log.warning("the geometry checks are not available", exc_info=True)
            self.available = False
            self._collector_on()
            return
        except Exception:
            # A superseded pass may have read nodes an edit was moving: only a current one's
            # failure is a bug.
            if self.generation() == generation:
                log.exception("the geometry pass failed")
                self._collector_on()
            return
        if views is None:
            return  # superseded: the newer check schedules its own pass
        # Checked on the loop, where edits are applied: nothing can supersede it after this.
        if self.generation() != generation or self.latest() is not analysis or not self.on:
            return  # a check may be running: the collector is turned on after its publish
        self._collector_on()
        self.last_s = time.monotonic() - t
        log.debug("geometry pass: %d component(s) in %.0f ms", len(todo), self.last_s * 1000)
        current = {k for k, _, _ in analysis.components}
        self._views = {k: v for k, v in self._views.items() if k in current}
        for k, r in todo:
            self._views[k] = (r, views[k])
        self._merge(analysis)
        try:
            self.publish(analysis)
        except Exception:
            log.exception("publishing the geometry findings failed")


class RequestGate:
    """Requests before checks: while the event loop answers a request, a running check waits.

    The check is pure Python in a thread of its own, so a request answered meanwhile would wait
    for the interpreter at every hand-over (and, on a loaded machine, for the operating system
    to run the loop's thread again). Instead the check pauses at its next checkpoint while any
    request is being answered, and a check about to start first lets the loop read what has
    arrived and answer it. Requests that wait for a check themselves (pull diagnostics, code
    actions, formatting) leave the gate (`leave`) before they wait. The pauses are bounded, so
    a request that never answers cannot hold diagnostics back for long."""

    #: Longest a check waits at one checkpoint, and in all for one analysis (seconds).
    PAUSE_S = 0.05
    PAUSE_TOTAL_S = 0.2

    def __init__(self) -> None:
        self._answering: set[object] = set()
        self._open = threading.Event()
        self._open.set()

    @property
    def busy(self) -> bool:
        return bool(self._answering)

    def enter(self, msg_id: object) -> None:
        """A request arrived (on the event loop)."""
        self._answering.add(msg_id)
        self._open.clear()

    def leave(self, msg_id: object) -> None:
        """The request was answered, or it now waits for a check (on the event loop)."""
        self._answering.discard(msg_id)
        if not self._answering:
            self._open.set()

    def pauser(self) -> Callable[[], None]:
        """What one analysis calls at each checkpoint (in the check thread): it waits while a
        request is answered, `PAUSE_TOTAL_S` at most in all."""
        left = [self.PAUSE_TOTAL_S]

        def pause() -> None:
            if left[0] > 0 and not self._open.is_set():
                t = time.monotonic()
                self._open.wait(min(self.PAUSE_S, left[0]))
                left[0] -= time.monotonic() - t

        return pause

    async def quiet(self, limit: float = PAUSE_S) -> None:
        """Before a check starts (on the event loop): let the loop read what has arrived, and
        answer the requests in it (`limit` seconds at most)."""
        for _ in range(3):  # the selector, the reader, the handler: one loop turn each
            await asyncio.sleep(0)
        deadline = time.monotonic() + limit
        while self._answering and time.monotonic() < deadline:
            await asyncio.sleep(0.001)
