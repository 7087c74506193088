"""Core diagnostics -> LSP diagnostics (push and pull), and the scheduler that batches typing.

A publish carries the document version it was computed for; a result computed for an older
generation is dropped (a newer check is already scheduled), so stale diagnostics never reach
the client.
"""

from __future__ import annotations

import asyncio
import hashlib
import json
import threading
import time
from collections.abc import Awaitable, Callable
from pathlib import Path

from lsprotocol import types

from mgfe_lsp.diagnostics import Diagnostic, Severity
from mgfe_lsp.server.documents import Analysis, path_to_uri
from mgfe_lsp.workspace import files

SOURCE = "mgfe"
_START = types.Range(start=types.Position(0, 0), end=types.Position(0, 0))
#: Default pause that ends a burst of typing (the `diagnosticDelay` setting, in ms).
DELAY_S = 0.05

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
            message=r.message,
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
        message=d.message,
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


class ServerSettings:
    """What the server's own machinery reads from the editor's settings (section `mgfe`, or
    `initializationOptions`): `diagnosticDelay`, the pause in ms that ends a burst of typing,
    and `format`, formatter options under the project's `[format]` table."""

    def __init__(self) -> None:
        self.delay = DELAY_S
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
        ms = raw.get("diagnosticDelay")
        if isinstance(ms, (int, float)) and not isinstance(ms, bool) and 0 <= ms <= 10_000:
            self.delay = ms / 1000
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
