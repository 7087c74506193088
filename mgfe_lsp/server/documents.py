"""Open documents, the workspace's include graph, and one analysis per edit generation.

Every open document is checked together with the others and with the workspace files that
include them (found by `IncluderIndex`), so a fragment is checked in its includer's context, as
`check_files` does for the CLI. One `check_files` call serves every open document, so the result
is cached per *generation* (bumped by every open, change and close) rather than per document:
an edit to an includer changes its fragments' diagnostics too.
"""

from __future__ import annotations

import logging
import os
import threading
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import PurePosixPath
from typing import Any
from urllib.parse import quote

from lsprotocol import types
from pygls.uris import from_fs_path, to_fs_path

from mgfe_lsp.lint.config import Resolver
from mgfe_lsp.semantics.checker import CheckResult
from mgfe_lsp.semantics.contexts import Definition
from mgfe_lsp.semantics.resume import Cancelled, Changes, LiveLoader, Run, check_component
from mgfe_lsp.server.findings import Kept, lint_view
from mgfe_lsp.server.includers import SCENE_SUFFIXES, IncluderIndex
from mgfe_lsp.server.positions import UTF16, LineIndex
from mgfe_lsp.syntax.incremental import NodeEdit, reparse
from mgfe_lsp.syntax.parser import Parser
from mgfe_lsp.syntax.tree import ParseResult
from mgfe_lsp.workspace import files as safe_files
from mgfe_lsp.workspace.config import ConfigError
from mgfe_lsp.workspace.includes import components
from mgfe_lsp.workspace.loader import norm

log = logging.getLogger(__name__)
#: A component (its files) and the editor texts it was checked with.
Key = tuple[str, ...]
Stamp = tuple[str | None, ...]


def uri_to_path(uri: str, language_id: str = "") -> str:
    """The path the core knows a document by; unsaved buffers get a stable pseudo-path."""
    fs = to_fs_path(uri) if uri.startswith("file:") else None
    if fs:
        return norm(fs)
    suffix = ".mgfe" if language_id == "mgfe" or uri.endswith(".mgfe") else ".mgf"
    name = quote(uri, safe="")
    return norm(os.path.join(os.getcwd(), f".{name}{'' if name.endswith(suffix) else suffix}"))


def path_to_uri(path: str) -> str:
    return from_fs_path(path) or path


@dataclass
class Document:
    uri: str
    path: str
    version: int
    text: str
    #: The parse of `text`, kept current edit by edit (only the edited lines are re-parsed).
    parse: ParseResult | None = None
    _index: LineIndex | None = field(default=None, repr=False)

    @property
    def shift(self) -> int:
        """How far editor offsets are ahead of the parse's (a byte order mark the parser
        strips)."""
        return 1 if self.text.startswith("\ufeff") else 0

    def line_index(self, encoding: str) -> LineIndex:
        idx = self._index
        if idx is None or idx.text is not self.text or idx.encoding != encoding:
            parse = self.parse if not self.shift else None
            idx = self._index = LineIndex(self.text, encoding, parse=parse)
        return idx


class _ServerLoader(LiveLoader):
    """The checker's loader: open documents' live parses, one long-lived parser (its line
    cache serves the included files too) and each file's configured dialect."""

    def __init__(self, parser: Parser, resolver: Resolver, allow_outside: bool = False) -> None:
        scopes = safe_files.Scopes(allow_outside=allow_outside, settings=resolver.scope_settings)
        super().__init__(parser=parser, scope_for=scopes)
        self.resolver = resolver

    def parse(self, path: str) -> ParseResult | None:
        live = self.live.get(path)
        if live is not None:
            return live
        try:
            self.dialect = self.resolver.for_file(path).dialect()
        except ConfigError:
            self.dialect = None
        return super().parse(path)


@dataclass
class Analysis:
    """One check of every open document (plus their includers), at one generation.

    Features answer from the latest analysis even while a newer check runs: names and nodes
    come from the analysis, positions and the parse from the document as it is now (nodes
    after an edit move with it), so nothing waits for a check.
    """

    generation: int
    #: Every file checked -> the check of its include-connected component.
    results: dict[str, CheckResult]
    #: path -> diagnostics after configuration and suppressions.
    kept: dict[str, Kept]
    #: Editor text of every open document, by path (as checked).
    texts: dict[str, str]
    versions: dict[str, int]
    encoding: str = UTF16
    config_error: str = ""
    #: (folder, message): what a project's configuration tried and was refused (the
    #: outside-workspace opt-in), shown on the scenes under that folder as mgfe-lint prints it.
    config_warnings: tuple[tuple[str, str], ...] = ()
    #: The open document of a path as it is now (None: not open).
    current: Callable[[str], Document | None] | None = field(default=None, repr=False)
    #: Each include-connected component checked (its files, its check, its share of `kept`
    #: without geometry), in checking order, and what checked them: what the geometry pass of
    #: this analysis needs.
    components: tuple[tuple[Key, CheckResult, dict[str, Kept]], ...] = ()
    resolver: Resolver | None = field(default=None, repr=False)
    allow_outside: bool = False
    #: Components (by their files) whose findings in `kept` include the geometry checks'.
    geometry: frozenset[Key] = frozenset()
    _indexes: dict[str, tuple[LineIndex, int]] = field(default_factory=dict, repr=False)

    def _doc(self, path: str) -> Document | None:
        return self.current(path) if self.current is not None else None

    def check_for(self, path: str) -> CheckResult | None:
        return self.results.get(path)

    def parse(self, path: str) -> ParseResult | None:
        doc = self._doc(path)
        if doc is not None and doc.parse is not None:
            return doc.parse
        result = self.results.get(path)
        return result.parses.get(path) if result is not None else None

    def definitions(self, path: str, space: str) -> dict[str, Definition[Any]]:
        """Names of a space as the check of `path`'s component saw them."""
        result = self.results.get(path)
        return result.definitions.get(space, {}) if result is not None else {}

    def _index(self, path: str) -> tuple[LineIndex, int]:
        """Positions in `path`, and how far the editor's text is ahead of the parse's offsets
        (1 when the editor kept a byte order mark that the parser strips)."""
        doc = self._doc(path)
        if doc is not None:
            return doc.line_index(self.encoding), doc.shift
        hit = self._indexes.get(path)
        if hit is None:
            parse = self.parse(path)
            text = parse.text if parse is not None else ""
            hit = (LineIndex(text, self.encoding, parse=parse), 0)
            self._indexes[path] = hit
        return hit

    def line_index(self, path: str) -> LineIndex:
        return self._index(path)[0]

    def range(self, path: str, start: int, end: int) -> types.Range:
        index, shift = self._index(path)
        return index.range(start + shift, end + shift)

    def positions(self, path: str, start: int, end: int) -> tuple[types.Position, types.Position]:
        """`range`'s two ends, without building the range."""
        index, shift = self._index(path)
        return index.position(start + shift), index.position(max(start, end) + shift)

    def offset(self, path: str, pos: types.Position) -> int:
        index, shift = self._index(path)
        return max(index.offset(pos) - shift, 0)

    def line_end(self, path: str, offset: int) -> int:
        """The end of the physical line holding `offset` (terminator excluded)."""
        index, shift = self._index(path)
        line = index.position(offset + shift).line
        return index._line_end(line) - shift


class DocumentStore:
    """Open documents and the workspace.

    Text sync (`open`, `change`, `close`) runs on the event loop and keeps each document's
    parse current; `analyze()` runs in the one check thread and resumes every component's
    previous check (`mgfe_lsp.semantics.resume`). An analysis started before the latest edit
    is superseded: `analyze(cancel=...)` stops it at its next checkpoint, and whatever it
    computed is dropped (it may have read nodes an edit was moving).
    """

    def __init__(self) -> None:
        self.docs: dict[str, Document] = {}
        self._by_path: dict[str, Document] = {}
        self.roots: list[str] = []
        #: The `allowOutsideWorkspace` setting: includes may reach outside the workspace root.
        self.allow_outside = False
        self.encoding = UTF16
        self.generation = 0
        self.includers = IncluderIndex()
        self.parser = Parser()
        self._lock = threading.Lock()
        self._resolver: Resolver | None = None
        self._loader: _ServerLoader | None = None
        self._analysis: Analysis | None = None
        self._components: dict[Key, tuple[Stamp, CheckResult, dict[str, Kept]]] = {}
        self._runs: dict[Key, dict[str, Run]] = {}
        #: Edits since the stored runs, per path, and paths whose parse was replaced.
        self._edits: dict[str, list[NodeEdit]] = {}
        self._replaced: set[str] = set()
        #: (walked, reused) entities of the last check (what incremental checking saved).
        self.last_work: tuple[int, int] = (0, 0)

    # ---------------------------------------------------------------- text sync
    def _parse(self, doc: Document) -> None:
        doc.parse = self.parser.parse(doc.text, path=doc.path)
        self._replaced.add(doc.path)

    def open(self, uri: str, text: str, version: int, language_id: str = "") -> Document:
        with self._lock:
            doc = Document(uri, uri_to_path(uri, language_id), version, text)
            old = self.docs.get(uri)
            if old is not None:
                self._by_path.pop(old.path, None)
            self.docs[uri] = doc
            self._by_path[doc.path] = doc
            self._parse(doc)
            self.generation += 1
        return doc

    def change(self, uri: str, version: int, changes: Sequence[Any]) -> Document | None:
        with self._lock:
            doc = self.docs.get(uri)
            if doc is None:
                return None
            for ch in changes:
                self._apply(doc, ch)
            doc.version = version
            self.generation += 1
        return doc

    def _apply(self, doc: Document, change: object) -> None:
        rng = getattr(change, "range", None)
        new = change.text  # type: ignore[attr-defined]
        if rng is None or doc.parse is None:
            doc.text = new
            self._parse(doc)
            return
        index = doc.line_index(self.encoding)
        start, end = index.offset(rng.start), index.offset(rng.end)
        end = max(start, end)
        doc.text = doc.text[:start] + new + doc.text[end:]
        shift = doc.shift
        got = None
        if not shift and start >= 0:
            got = reparse(self.parser, doc.parse, doc.text, start, end, len(new))
        if got is None:
            self._parse(doc)
            return
        doc.parse = got[0]
        self._edits.setdefault(doc.path, []).append(got[1])

    def close(self, uri: str) -> None:
        with self._lock:
            doc = self.docs.pop(uri, None)
            if doc is not None:
                self._by_path.pop(doc.path, None)
                self._replaced.add(doc.path)  # read from the disk from now on
                self.generation += 1

    def invalidate(self) -> None:
        """Files or configuration changed on disk: read everything afresh."""
        with self._lock:
            self._resolver = None
            self._loader = None
            self._components = {}
            self._runs = {}
            self._edits = {}
            self._replaced = set()
            self.generation += 1

    def bump(self) -> None:
        """Something outside the documents changed (includers found): analyse again."""
        with self._lock:
            self.generation += 1

    def get(self, uri: str) -> Document | None:
        return self.docs.get(uri)

    def by_path(self, path: str) -> Document | None:
        return self._by_path.get(path)

    def latest(self) -> Analysis | None:
        """The latest finished analysis (possibly of an older generation)."""
        return self._analysis

    # ---------------------------------------------------------------- analysis
    def analyze(self, cancel: Callable[[], bool] | None = None,
                pause: Callable[[], object] | None = None) -> Analysis:  # fmt: skip
        """Check what changed since the last analysis; `Cancelled` when superseded. `pause` is
        called at each checkpoint (the server holds the check there while it answers a
        request)."""
        with self._lock:
            cached = self._analysis
            if cached is not None and cached.generation == self.generation:
                return cached
            generation = self.generation
            texts = {d.path: d.text for d in self.docs.values()}
            versions = {d.path: d.version for d in self.docs.values()}
            live = {d.path: d.parse for d in self.docs.values() if d.parse is not None}
            edits = {p: list(es) for p, es in self._edits.items()}
            replaced = set(self._replaced)
            if self._resolver is None or self._loader is None:
                self._resolver = Resolver()
                self._loader = _ServerLoader(self.parser, self._resolver, self.allow_outside)
            resolver, loader = self._resolver, self._loader
        done = cancel or (lambda: self.generation != generation)

        def superseded() -> bool:
            if pause is not None:
                pause()
            return done()

        loader.live = live
        loader.overlays = texts
        paths = set(texts)
        if self.roots:
            paths |= self.includers.includers(set(texts), texts)
        config_error = ""
        results: dict[str, CheckResult] = {}
        kept: dict[str, Kept] = {}
        cache: dict[Key, tuple[Stamp, CheckResult, dict[str, Kept]]] = {}
        runs: dict[Key, dict[str, Run]] = {}
        walked = reused = 0
        # One check per include-connected component: names of unrelated scenes must not mix,
        # and a component without an edited document is not checked again.
        for comp in components(sorted(paths), texts):
            key = tuple(comp)
            stamp = tuple(texts.get(p) for p in comp)
            hit = self._components.get(key)
            touched = any(p in edits or p in replaced for p in comp)
            if hit is not None and hit[0] == stamp and not touched:
                runs[key] = self._runs.get(key, {})
            else:
                changes = Changes({p: edits[p] for p in comp if p in edits}, replaced & set(comp))
                check, runs[key] = check_component(comp, loader, self._runs.get(key, {}),
                                                   changes, superseded)  # fmt: skip
                for r in runs[key].values():
                    walked, reused = walked + r.walked, reused + r.reused
                if pause is not None:
                    pause()
                try:
                    hit = (stamp, check, lint_view(check, resolver))
                except ConfigError as e:
                    # A broken configuration is reported, never replaced by the defaults.
                    config_error = str(e)
                    hit = (stamp, check, {})
            cache[key] = hit
            for p in hit[1].parses:
                results.setdefault(p, hit[1])
            for p, items in hit[2].items():
                kept.setdefault(p, []).extend(items)
        refused = tuple((resolver.warning_dirs.get(k, ""), m) for k, m in
                        sorted(resolver.warnings.items()))  # fmt: skip
        analysis = Analysis(generation, results, kept, texts, versions, self.encoding,
                            config_error, refused, self.by_path,
                            tuple((k, hit[1], hit[2]) for k, hit in cache.items()), resolver,
                            self.allow_outside)  # fmt: skip
        with self._lock:
            if generation != self.generation:
                raise Cancelled  # an edit arrived meanwhile: nothing here can be trusted
            if not config_error:
                self._components = cache
            self._runs = runs
            self._edits = {}
            self._replaced = set()
            self._analysis = analysis
            self.last_work = (walked, reused)
        return analysis


def is_scene(path: str) -> bool:
    return PurePosixPath(path).suffix in SCENE_SUFFIXES
