"""workspace/symbol: named contexts and objects across the workspace's scene files.

Files are scanned with one regular expression (no parse) and the result is kept per file until
its modification time or size changes; open documents use the editor's text. Vertices, cv
points and pv keyframes are not listed (a scene has thousands). The scan is bounded.
"""

from __future__ import annotations

import os
import re
from collections.abc import Iterable

from lsprotocol import types

from mgfe_lsp.server.documents import path_to_uri
from mgfe_lsp.server.symbols import KINDS

MAX_FILES = 5_000
MAX_BYTES = 16 * 1024 * 1024
MAX_RESULTS = 500
_SPACE = {"m": "material", "c": "colour", "cam": "cam", "phf": "phf", "mpm": "mpm",
          "curve": "curve", "pcurve": "pcurve", "texture": "texture", "o": "object"}  # fmt: skip
_DEF = re.compile(
    r"^[ \t]*(m|c|cam|phf|mpm|curve|pcurve|texture)[ \t]+(\S+)[ \t]+=(?=[ \t\r\n]|$)"
    r"|^[ \t]*(o)[ \t]+(\S+)[ \t\r]*$",
    re.M,
)
#: (kind, name, line, column) per definition.
Entry = tuple[str, str, int, int]


def scan(text: str) -> list[Entry]:
    out: list[Entry] = []
    line, last = 0, 0
    for m in _DEF.finditer(text):
        line += text.count("\n", last, m.start())
        last = m.start()
        kw, name = (m.group(1), m.group(2)) if m.group(1) else (m.group(3), m.group(4))
        col = m.start(2 if m.group(1) else 4) - (text.rfind("\n", 0, m.start()) + 1)
        out.append((_SPACE[kw], name, line, col))
    return out


class WorkspaceSymbols:
    def __init__(self) -> None:
        self._files: dict[str, tuple[tuple[int, int], list[Entry]]] = {}

    def entries(self, path: str, overlays: dict[str, str]) -> list[Entry]:
        if path in overlays:
            return scan(overlays[path])
        try:
            st = os.stat(path)
        except OSError:
            return []
        stamp = (st.st_mtime_ns, st.st_size)
        hit = self._files.get(path)
        if hit is not None and hit[0] == stamp:
            return hit[1]
        if st.st_size > MAX_BYTES:
            return []
        try:
            with open(path, "rb") as f:
                text = f.read().decode("utf-8", "surrogateescape")
        except OSError:
            return []
        found = scan(text)
        self._files[path] = (stamp, found)
        return found

    def query(
        self, query: str, files: Iterable[str], overlays: dict[str, str]
    ) -> list[types.WorkspaceSymbol]:
        q = query.lower()
        out: list[types.WorkspaceSymbol] = []
        seen = 0
        for path in sorted(set(files) | set(overlays)):
            seen += 1
            if seen > MAX_FILES or len(out) >= MAX_RESULTS:
                break
            for space, name, line, col in self.entries(path, overlays):
                if not _matches(q, name.lower()):
                    continue
                pos = types.Position(line=line, character=col)
                end = types.Position(line=line, character=col + len(name))
                out.append(
                    types.WorkspaceSymbol(
                        name=name,
                        kind=types.SymbolKind.Namespace if space == "object" else
                        KINDS.get(space, types.SymbolKind.Object),
                        location=types.Location(uri=path_to_uri(path),
                                                range=types.Range(start=pos, end=end)),
                        container_name=os.path.basename(path),
                    )
                )  # fmt: skip
                if len(out) >= MAX_RESULTS:
                    break
        return out


def _matches(query: str, name: str) -> bool:
    """Fuzzy: the query's characters appear in order in the name."""
    it = iter(name)
    return all(ch in it for ch in query)
