"""Reading and parsing files for the checker: open editor buffers win over the disk."""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

from mgfe_lsp.syntax.parser import Parser
from mgfe_lsp.syntax.tree import ParseResult
from mgfe_lsp.util import gc_paused, norm

__all__ = ["Loader", "norm"]


@dataclass
class Loader:
    """Parses each file once per content; `overlays` maps a path to unsaved editor text."""

    overlays: dict[str, str] = field(default_factory=dict)
    dialect: str | None = None
    parser: Parser = field(default_factory=Parser)
    _parsed: dict[str, tuple[object, ParseResult]] = field(default_factory=dict)

    def exists(self, path: str) -> bool:
        return path in self.overlays or os.path.isfile(path)

    def is_dir(self, path: str) -> bool:
        return path not in self.overlays and os.path.isdir(path)

    def read_text(self, path: str) -> str | None:
        if path in self.overlays:
            return self.overlays[path]
        try:
            return Path(path).read_bytes().decode("utf-8", "surrogateescape")
        except OSError:
            return None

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
            try:
                text = Path(path).read_bytes()
            except OSError:
                return None
        cached = self._parsed.get(path)
        if cached is not None and cached[0] == stamp:
            return cached[1]
        with gc_paused():
            result = self.parser.parse(text, path=path, dialect=self.dialect)
        self._parsed[path] = (stamp, result)
        return result
