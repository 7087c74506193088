"""Reading and parsing the files of a workspace: open editor buffers win over the disk."""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass, field

from mgfe_lsp.syntax.parser import Parser
from mgfe_lsp.syntax.tree import ParseResult
from mgfe_lsp.util import gc_paused, norm
from mgfe_lsp.workspace import files
from mgfe_lsp.workspace.files import Refusal, Scope

__all__ = ["Loader", "norm"]


@dataclass
class Loader:
    """Parses each file once per content; `overlays` maps a path to unsaved editor text.

    Every read goes through `mgfe_lsp.workspace.files`: regular files only, with a size cap.
    `scope_for` gives the workspace scope of a top-level file; the files it names must lie in
    it (`refusal`). `refused` keeps the last reason a file could not be read.
    """

    overlays: dict[str, str] = field(default_factory=dict)
    dialect: str | None = None
    parser: Parser = field(default_factory=Parser)
    scope_for: Callable[[str], Scope] = field(default_factory=files.Scopes)
    refused: dict[str, Refusal] = field(default_factory=dict)
    _parsed: dict[str, tuple[object, ParseResult]] = field(default_factory=dict)

    def refusal(self, path: str, scope: Scope | None, word: str | None = None) -> Refusal | None:
        """Why a file a scene names may not be read (None: it may; editor buffers always)."""
        if path in self.overlays:
            return None
        return files.refusal(path, scope, word=word)

    def _read(self, path: str) -> bytes | None:
        data = files.read_bytes(path)
        if isinstance(data, Refusal):
            self.refused[path] = data
            return None
        return data

    def exists(self, path: str) -> bool:
        return path in self.overlays or os.path.isfile(path)

    def is_dir(self, path: str) -> bool:
        return path not in self.overlays and os.path.isdir(path)

    def read_text(self, path: str) -> str | None:
        if path in self.overlays:
            return self.overlays[path]
        data = self._read(path)
        return None if data is None else files.decode(data)

    def parse(self, path: str) -> ParseResult | None:
        if path in self.overlays:
            text: str | bytes = self.overlays[path]
            stamp: object = ("overlay", hash(text))
        else:
            try:
                st = os.stat(path)
            except OSError:
                return None
            stamp = (st.st_mtime_ns, st.st_size)
            cached = self._parsed.get(path)
            if cached is not None and cached[0] == stamp:
                return cached[1]
            data = self._read(path)
            if data is None:
                return None
            text = data
        cached = self._parsed.get(path)
        if cached is not None and cached[0] == stamp:
            return cached[1]
        with gc_paused():
            result = self.parser.parse(text, path=path, dialect=self.dialect)
        self._parsed[path] = (stamp, result)
        return result
