"""Include paths and the include graph: the one place a path word becomes a file.

A scene names files (`i`, `ies`, `texture`, grid files) relative to its own directory, with
`/` as the separator (a `\\` is read as `/`, and reported as non-portable by the checker). A
word that is absolute on any system (`/x`, `C:\\x`) names no file: the checker reports it and
nothing follows it.

`components` groups files that includes link (through any file), so a fragment is always
checked with its includers. It scans `i` lines with a regular expression that may
over-approximate (a commented `i` line joins two components, which only costs parallelism)
but never misses an include.
"""

from __future__ import annotations

import os
import re
from collections.abc import Callable, Iterable
from typing import TYPE_CHECKING

from mgfe_lsp.util import norm
from mgfe_lsp.workspace import files
from mgfe_lsp.workspace.files import Scope

if TYPE_CHECKING:
    from mgfe_lsp.syntax.tree import ParseResult

__all__ = ["components", "include_refs", "include_targets", "is_absolute", "resolve"]

_DRIVE = re.compile(r"[A-Za-z]:[\\/]")
#: `i file` at the start of a logical line; continuations are joined before matching.
_INCLUDE = re.compile(r"^[ \t\f\v]*i[ \t\f\v]+([^ \t\f\v\r\n]+)", re.M)
_CONTINUATION = re.compile(r"\\(?:\r\n|\r|\n)")


def is_absolute(word: str) -> bool:
    """An absolute path on POSIX or Windows (MGF paths must be relative)."""
    return word.startswith("/") or _DRIVE.match(word) is not None


def resolve(from_path: str, word: str) -> str:
    """The file a path word written in `from_path` names (relative to its directory)."""
    return norm(os.path.join(os.path.dirname(from_path), word.replace("\\", "/")))


def include_targets(parse: ParseResult) -> list[str]:
    """Files the `i` entities of a parsed file name (resolved, existing or not)."""
    path = parse.path
    return [resolve(path, n.words[1]) for n in parse.entities()
            if n.words[0] == "i" and len(n.words) > 1 and not is_absolute(n.words[1])]  # fmt: skip


def include_refs(path: str, text: str) -> list[str]:
    """Files the `i` lines of a text name, from a scan without parsing."""
    joined = _CONTINUATION.sub(" ", text) if "\\" in text else text
    return [resolve(path, m.group(1)) for m in _INCLUDE.finditer(joined)
            if not is_absolute(m.group(1))]  # fmt: skip


def _read(path: str, overlays: dict[str, str]) -> str | None:
    if path in overlays:
        return overlays[path]
    data = files.read_bytes(path)  # regular files only, size-capped
    return files.decode(data) if isinstance(data, bytes) else None


def components(
    inputs: Iterable[str],
    overlays: dict[str, str],
    scope_for: Callable[[str], Scope] | None = None,
) -> list[list[str]]:
    """Group the inputs so that files linked by includes (through any file) stay together.

    Includes are followed only where the checker may follow them: inside the workspace scope
    of the input that reaches them.
    """
    inputs = list(inputs)
    if len(inputs) <= 1:  # nothing to group: skip reading and scanning the file once more
        return [inputs] if inputs else []
    scope_for = scope_for or files.Scopes()
    parent: dict[str, str] = {}

    def find(x: str) -> str:
        while parent.setdefault(x, x) != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    seen: set[str] = set()
    queue = [(f, scope_for(f)) for f in inputs]
    while queue:
        f, scope = queue.pop()
        if f in seen:
            continue
        seen.add(f)
        find(f)
        text = _read(f, overlays)
        if text is None:
            continue
        for t in include_refs(f, text):
            parent[find(t)] = find(f)
            if t not in seen and (t in overlays or files.refusal(t, scope) is None):
                queue.append((t, scope))
    groups: dict[str, list[str]] = {}
    for f in inputs:
        groups.setdefault(find(f), []).append(f)
    return sorted((sorted(g) for g in groups.values()), key=lambda g: g[0])
