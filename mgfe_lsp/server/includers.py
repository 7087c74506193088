"""Which workspace files include which: a bounded background scan, updated from file events.

A workspace folder can be a home or temp directory with tens of thousands of files, so the
scan never stands between an open document and its diagnostics: the open file is checked at
once, `IncluderIndex.scan` runs in a background thread, and only once it is done are the
includers it found checked too. The scan skips the excluded directories (the linter's default
list, hidden directories, the project configuration's `exclude` globs and `.gitignore`
patterns) and stops at `MAX_ENTRIES` directory entries, `MAX_FILES` scene files or
`MAX_SECONDS`, saying so in `truncated`. Watched-file events keep it current (`update`).
"""

from __future__ import annotations

import fnmatch
import os
import threading
import time
from collections.abc import Callable, Iterable

from mgfe_lsp.lint.config import DEFAULT_EXCLUDE, Resolver, glob_match
from mgfe_lsp.workspace import files as safe_files
from mgfe_lsp.workspace.config import ConfigError
from mgfe_lsp.workspace.includes import include_refs
from mgfe_lsp.workspace.loader import norm

SCENE_SUFFIXES = (".mgf", ".mgfe")
MAX_ENTRIES = 200_000
MAX_FILES = 20_000
MAX_SECONDS = 20.0


def _gitignore(directory: str) -> list[str]:
    try:
        with open(os.path.join(directory, ".gitignore"), encoding="utf-8", errors="replace") as f:
            lines = f.read().splitlines()
    except OSError:
        return []
    out = []
    for ln in lines:
        ln = ln.strip()
        if ln and not ln.startswith(("#", "!")):
            out.append(ln.rstrip("/"))
    return out


def _ignored(name: str, rel: str, patterns: Iterable[tuple[str, str]]) -> bool:
    """`.gitignore` semantics for the common cases: a pattern without `/` matches a name at
    any depth below its file; one with `/` matches the path relative to its file."""
    for base, pat in patterns:
        if "/" in pat.strip("/"):
            sub = os.path.relpath(rel, base) if base else rel
            if fnmatch.fnmatchcase(sub, pat.lstrip("/")):
                return True
        elif fnmatch.fnmatchcase(name, pat.lstrip("/")):
            return True
    return False


def read_refs(path: str) -> list[str]:
    """The files a scene file's `i` lines name ([] when unreadable or too large)."""
    data = safe_files.read_bytes(path)  # regular files only, size-capped: a FIFO cannot block
    if isinstance(data, safe_files.Refusal):
        return []
    text = safe_files.decode(data)
    return include_refs(path, text) if "i" in text else []


class IncluderIndex:
    """Scene file -> the files it includes, for every scene file the scan reached."""

    def __init__(self) -> None:
        self._refs: dict[str, list[str]] = {}
        self._rev: dict[str, set[str]] | None = None
        self._lock = threading.Lock()
        #: Why the last scan stopped early ("" when it saw everything).
        self.truncated = ""
        self.scanned = False
        self.files_seen = 0
        self._open: dict[str, tuple[str, set[str]]] = {}

    # ---------------------------------------------------------------- building
    def scan(self, roots: list[str], resolver: Resolver | None = None,
             stop: Callable[[], bool] | None = None) -> None:  # fmt: skip
        """Walk the roots (bounded) and replace the index; meant for a background thread."""
        resolver = resolver or Resolver()
        refs: dict[str, list[str]] = {}
        entries = 0
        truncated = ""
        t0 = time.monotonic()
        stack: list[tuple[str, str, tuple[tuple[str, str], ...]]] = [
            (norm(r), "", ()) for r in roots
        ]
        while stack and not truncated:
            directory, rel, ignores = stack.pop()
            own = tuple((rel, p) for p in _gitignore(directory))
            ignores = ignores + own
            try:
                with os.scandir(directory) as it:
                    listing = list(it)
            except OSError:
                continue
            for e in listing:
                entries += 1
                if entries > MAX_ENTRIES:
                    truncated = f"more than {MAX_ENTRIES} directory entries"
                    break
                if stop is not None and entries % 512 == 0 and stop():
                    return
                if entries % 512 == 0 and time.monotonic() - t0 > MAX_SECONDS:
                    truncated = f"the scan took longer than {MAX_SECONDS:g} s"
                    break
                name = e.name
                sub = f"{rel}/{name}" if rel else name
                if ignores and _ignored(name, sub, ignores):
                    continue
                try:
                    is_dir = e.is_dir(follow_symlinks=False)
                except OSError:
                    continue
                if is_dir:
                    if (
                        name in DEFAULT_EXCLUDE
                        or name.startswith(".")
                        or self._excluded(norm(e.path), resolver)
                    ):
                        continue
                    stack.append((e.path, sub, ignores))
                elif name.endswith(SCENE_SUFFIXES):
                    if len(refs) >= MAX_FILES:
                        truncated = f"more than {MAX_FILES} scene files"
                        break
                    path = norm(e.path)
                    if not self._excluded(path, resolver):
                        refs[path] = read_refs(path)
        with self._lock:
            self._refs = refs
            self._rev = None
            self.truncated = truncated
            self.scanned = True
            self.files_seen = len(refs)

    @staticmethod
    def _excluded(path: str, resolver: Resolver) -> bool:
        try:
            settings = resolver.for_file(path)
        except ConfigError:
            return False
        return any(glob_match(p, settings.rel) for p in settings.file.exclude)

    def update(self, path: str, exists: bool) -> None:
        """A watched-file event: `path` was created or changed (`exists`) or deleted."""
        path = norm(path)
        if not path.endswith(SCENE_SUFFIXES):
            return
        refs = read_refs(path) if exists else None
        with self._lock:
            if refs is None:
                self._refs.pop(path, None)
            else:
                self._refs[path] = refs
            self._rev = None

    # ---------------------------------------------------------------- queries
    def scene_files(self, root: str) -> list[str]:
        """The scene files under `root` the index knows (a bounded scan first, if none ran;
        call it off the event loop)."""
        if not self.scanned:
            self.scan([root])
        prefix = norm(root).rstrip("/") + "/"
        with self._lock:
            return sorted(p for p in self._refs if p.startswith(prefix))

    def _reverse(self) -> dict[str, set[str]]:
        with self._lock:
            if self._rev is None:
                rev: dict[str, set[str]] = {}
                for f, targets in self._refs.items():
                    for t in targets:
                        rev.setdefault(t, set()).add(f)
                self._rev = rev
            return self._rev

    def _open_refs(self, path: str, text: str) -> set[str]:
        hit = self._open.get(path)
        if hit is None or hit[0] is not text:
            hit = (text, set(include_refs(path, text)) if "i" in text else set())
            self._open[path] = hit
        return hit[1]

    def includers(self, targets: set[str], overlays: dict[str, str]) -> set[str]:
        """Every indexed file that includes one of `targets`, directly or not (the editor's
        text of an open file wins over what the scan read from the disk)."""
        rev = self._reverse()
        open_refs = {p: self._open_refs(p, t) for p, t in overlays.items()}
        found: set[str] = set()
        todo = list(targets)
        while todo:
            t = todo.pop()
            incs = {f for f in rev.get(t, ()) if f not in open_refs}
            incs |= {p for p, r in open_refs.items() if t in r}
            for inc in incs:
                if inc not in found:
                    found.add(inc)
                    todo.append(inc)
        return found - targets
