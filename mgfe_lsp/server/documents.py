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
from dataclasses import dataclass, field
from pathlib import PurePosixPath
from urllib.parse import quote

from lsprotocol import types
from pygls.uris import from_fs_path, to_fs_path

from mgfe_lsp.lint.config import DEFAULT_EXCLUDE, Resolver
from mgfe_lsp.semantics.checker import CheckResult, check_files
from mgfe_lsp.semantics.contexts import Definition
from mgfe_lsp.server.findings import Kept, lint_view
from mgfe_lsp.server.positions import UTF16, LineIndex, apply_change
from mgfe_lsp.syntax.parser import Parser
from mgfe_lsp.syntax.tree import ParseResult
from mgfe_lsp.workspace import files as safe_files
from mgfe_lsp.workspace.config import ConfigError
from mgfe_lsp.workspace.includes import components, include_refs
from mgfe_lsp.workspace.loader import Loader, norm

log = logging.getLogger(__name__)

SCENE_SUFFIXES = (".mgf", ".mgfe")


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
    #: Positions in `text`, when known (reused by the next incremental change).
    index: LineIndex | None = None


class IncluderIndex:
    """Which workspace scene files include which: re-read only files whose mtime changed.

    The directory listing is kept per directory and re-listed when the directory's mtime
    changes, so a check after a keystroke costs a `stat` per directory and per scene file.
    """

    def __init__(self) -> None:
        self._refs: dict[str, tuple[tuple[int, int], list[str]]] = {}
        self._dirs: dict[str, tuple[int, list[str], list[str]]] = {}

    def _listing(self, directory: str) -> tuple[list[str], list[str]]:
        """(subdirectories, scene files) of one directory."""
        try:
            mtime = os.stat(directory).st_mtime_ns
        except OSError:
            return [], []
        hit = self._dirs.get(directory)
        if hit is not None and hit[0] == mtime:
            return hit[1], hit[2]
        subdirs, files = [], []
        try:
            with os.scandir(directory) as it:
                for e in it:
                    if e.is_dir(follow_symlinks=False):
                        if e.name not in DEFAULT_EXCLUDE and not e.name.startswith("."):
                            subdirs.append(e.path)
                    elif e.name.endswith(SCENE_SUFFIXES):
                        files.append(norm(e.path))
        except OSError:
            pass
        self._dirs[directory] = (mtime, subdirs, files)
        return subdirs, files

    def scene_files(self, root: str) -> list[str]:
        out: list[str] = []
        stack = [root]
        while stack:
            subdirs, files = self._listing(stack.pop())
            out.extend(files)
            stack.extend(subdirs)
        return out

    def refs(self, path: str, overlays: dict[str, str]) -> list[str]:
        """Files a scene file's `i` lines name (editor text wins over the disk)."""
        if path in overlays:
            return include_refs(path, overlays[path])
        try:
            st = os.stat(path)
        except OSError:
            return []
        stamp = (st.st_mtime_ns, st.st_size)
        hit = self._refs.get(path)
        if hit is not None and hit[0] == stamp:
            return hit[1]
        data = safe_files.read_bytes(path)  # regular files only, size-capped: a FIFO cannot block
        if isinstance(data, safe_files.Refusal):
            return []
        text = safe_files.decode(data)
        refs = include_refs(path, text) if "i" in text else []
        self._refs[path] = (stamp, refs)
        return refs

    def includers(self, targets: set[str], roots: list[str], overlays: dict[str, str]) -> set[str]:
        """Every workspace file that includes one of `targets`, directly or not."""
        graph: dict[str, set[str]] = {}  # included -> includers
        files = {f for r in roots for f in self.scene_files(r)} | set(overlays)
        for f in files:
            for t in self.refs(f, overlays):
                graph.setdefault(t, set()).add(f)
        found: set[str] = set()
        todo = list(targets)
        while todo:
            for inc in graph.get(todo.pop(), ()):
                if inc not in found:
                    found.add(inc)
                    todo.append(inc)
        return found - targets


class _ServerLoader(Loader):
    """The checker's loader with one long-lived parser (its line cache makes a re-parse after
    an edit cost only the changed lines) and each file's configured dialect."""

    def __init__(self, parser: Parser, resolver: Resolver, allow_outside: bool = False) -> None:
        scopes = safe_files.Scopes(allow_outside=allow_outside, settings=resolver.scope_settings)
        super().__init__(parser=parser, scope_for=scopes)
        self.resolver = resolver

    def parse(self, path: str) -> ParseResult | None:
        try:
            self.dialect = self.resolver.for_file(path).dialect()
        except ConfigError:
            self.dialect = None
        return super().parse(path)


@dataclass
class Analysis:
    """One check of every open document (plus their includers), at one generation."""

    generation: int
    #: Every file checked -> the check of its include-connected component.
    results: dict[str, CheckResult]
    #: path -> diagnostics after configuration and suppressions.
    kept: dict[str, Kept]
    #: Editor text of every open document, by path.
    texts: dict[str, str]
    versions: dict[str, int]
    encoding: str = UTF16
    config_error: str = ""
    _indexes: dict[str, tuple[LineIndex, int]] = field(default_factory=dict, repr=False)

    def check_for(self, path: str) -> CheckResult | None:
        return self.results.get(path)

    def parse(self, path: str) -> ParseResult | None:
        result = self.results.get(path)
        return result.parses.get(path) if result is not None else None

    def definitions(self, path: str, space: str) -> dict[str, Definition]:
        """Names of a space as the check of `path`'s component saw them."""
        result = self.results.get(path)
        return result.definitions.get(space, {}) if result is not None else {}

    def _index(self, path: str) -> tuple[LineIndex, int]:
        """Positions in `path`, and how far the editor's text is ahead of the parse's offsets
        (1 when the editor kept a byte order mark that the parser strips)."""
        hit = self._indexes.get(path)
        if hit is None:
            parse = self.parse(path)
            text = self.texts.get(path)
            if text is None:
                text = parse.text if parse is not None else ""
                hit = (LineIndex(text, self.encoding, parse.line_starts if parse else None), 0)
            elif parse is not None and not parse.bom and parse.text == text:
                hit = (LineIndex(text, self.encoding, parse.line_starts), 0)  # the parser's own
            else:
                shift = 1 if parse is not None and parse.bom and text.startswith("\ufeff") else 0
                hit = (LineIndex(text, self.encoding), shift)
            self._indexes[path] = hit
        return hit

    def line_index(self, path: str) -> LineIndex:
        return self._index(path)[0]

    def range(self, path: str, start: int, end: int) -> types.Range:
        index, shift = self._index(path)
        return index.range(start + shift, end + shift)

    def offset(self, path: str, pos: types.Position) -> int:
        index, shift = self._index(path)
        return max(index.offset(pos) - shift, 0)

    def line_end(self, path: str, offset: int) -> int:
        """The end of the physical line holding `offset` (terminator excluded)."""
        index, shift = self._index(path)
        line = index.position(offset + shift).line
        return index._line_end(line) - shift


class DocumentStore:
    """Open documents and the workspace; `analyze()` is safe to call from a worker thread."""

    def __init__(self) -> None:
        self.docs: dict[str, Document] = {}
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
        self._components: dict[tuple, tuple[CheckResult, dict[str, Kept]]] = {}

    # ---------------------------------------------------------------- text sync
    def open(self, uri: str, text: str, version: int, language_id: str = "") -> Document:
        with self._lock:
            doc = Document(uri, uri_to_path(uri, language_id), version, text)
            self.docs[uri] = doc
            self.generation += 1
        return doc

    def change(self, uri: str, version: int, changes: list) -> Document | None:
        with self._lock:
            doc = self.docs.get(uri)
            if doc is None:
                return None
            for ch in changes:
                doc.text = apply_change(doc.text, ch, self.encoding, doc.index)
                doc.index = None
            doc.version = version
            self.generation += 1
        return doc

    def close(self, uri: str) -> None:
        with self._lock:
            if self.docs.pop(uri, None) is not None:
                self.generation += 1

    def invalidate(self) -> None:
        """Files or configuration changed on disk: read everything afresh."""
        with self._lock:
            self._resolver = None
            self._loader = None
            self._components = {}
            self.generation += 1

    def get(self, uri: str) -> Document | None:
        return self.docs.get(uri)

    # ---------------------------------------------------------------- analysis
    def analyze(self) -> Analysis:
        with self._lock:
            cached = self._analysis
            if cached is not None and cached.generation == self.generation:
                return cached
            generation = self.generation
            texts = {d.path: d.text for d in self.docs.values()}
            versions = {d.path: d.version for d in self.docs.values()}
            if self._resolver is None or self._loader is None:
                self._resolver = Resolver()
                self._loader = _ServerLoader(self.parser, self._resolver, self.allow_outside)
            resolver, loader = self._resolver, self._loader
        loader.overlays = dict(texts)
        paths = set(texts)
        if self.roots:
            paths |= self.includers.includers(set(texts), self.roots, loader.overlays)
        config_error = ""
        results: dict[str, CheckResult] = {}
        kept: dict[str, Kept] = {}
        cache: dict[tuple, tuple[CheckResult, dict[str, Kept]]] = {}
        # One check per include-connected component: names of unrelated scenes must not mix,
        # and a component without an edited document is not checked again.
        for comp in components(sorted(paths), loader.overlays):
            key = (tuple(comp), tuple(texts.get(p) for p in comp))
            hit = self._components.get(key)
            if hit is None:
                check = check_files(comp, loader=loader, collect=False)
                try:
                    hit = (check, lint_view(check, resolver))
                except ConfigError as e:
                    # A broken configuration is reported, never replaced by the defaults.
                    config_error = str(e)
                    hit = (check, {})
            cache[key] = hit
            for p in hit[0].parses:
                results.setdefault(p, hit[0])
            for p, items in hit[1].items():
                kept.setdefault(p, []).extend(items)
        if not config_error:
            self._components = cache
        analysis = Analysis(generation, results, kept, texts, versions, self.encoding, config_error)
        with self._lock:
            if generation >= (self._analysis.generation if self._analysis else -1):
                self._analysis = analysis
        return analysis


def is_scene(path: str) -> bool:
    return PurePosixPath(path).suffix in SCENE_SUFFIXES
