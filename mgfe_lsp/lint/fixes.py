"""Applying fixes: non-overlapping edits back to front, re-checked until nothing changes.

Fix offsets are code points into the decoded text the parser saw (a byte-order mark is not
part of it), so files are read and written through the parser's own decoding.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

from mgfe_lsp.lint.engine import Finding, FindingFix

#: Rounds of fix -> re-check; a fix may enable another (ruff uses 100, MGF needs few).
MAX_ROUNDS = 10


def applicable(f: Finding, unsafe: bool) -> bool:
    return f.fix is not None and (f.fix.safe or unsafe)


def apply_edits(text: str, fixes: list[FindingFix]) -> tuple[str, int]:
    """Apply whole fixes whose edits do not overlap an earlier accepted one; returns the new
    text and the number of fixes applied. Insertions at the same point keep their order."""
    accepted: list[tuple[int, int, str]] = []
    taken: list[tuple[int, int]] = []
    n = 0
    for fix in sorted(fixes, key=lambda fx: min((e[0], e[1]) for e in fx.edits)):
        edits = sorted(fix.edits)
        if any(_overlaps(e, t) for e in edits for t in taken):
            continue
        if any(e[1] > len(text) or e[0] > e[1] for e in edits):
            continue
        accepted += edits
        taken += [(e[0], e[1]) for e in edits]
        n += 1
    for start, end, new in sorted(accepted, key=lambda e: (e[0], e[1]), reverse=True):
        text = text[:start] + new + text[end:]
    return text, n


def _overlaps(e: tuple[int, int, str], t: tuple[int, int]) -> bool:
    a, b = e[0], e[1]
    c, d = t
    if a == b or c == d:  # an insertion only clashes strictly inside the other range
        return c < a < d or a < c < b or (a == b == c == d)
    return a < d and c < b


@dataclass
class Decoded:
    text: str
    bom: bool

    def encode(self, text: str) -> bytes:
        return (("\ufeff" if self.bom else "") + text).encode("utf-8", "surrogateescape")


def read_decoded(path: str, overlays: dict[str, str]) -> Decoded:
    from mgfe_lsp.syntax.parser import parse  # only when fixing: the parser builds a grammar

    if path in overlays:
        result = parse(overlays[path], path=path)
    else:
        with open(path, "rb") as f:
            result = parse(f.read(), path=path)
    return Decoded(result.text, result.bom)


def write_atomic(path: str, data: bytes) -> None:
    """Write through a temporary file in the same directory, then rename over the original."""
    import tempfile  # with difflib below: only for --fix / --diff, not worth every run's import

    directory = os.path.dirname(path) or "."
    fd, tmp = tempfile.mkstemp(dir=directory, prefix=".mgfe-fix-", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        try:
            os.chmod(tmp, os.stat(path).st_mode & 0o7777)
        except OSError:
            pass
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def unified_diff(path: str, before: str, after: str) -> str:
    import difflib

    lines = difflib.unified_diff(
        before.splitlines(keepends=True), after.splitlines(keepends=True),
        fromfile=f"a/{path}", tofile=f"b/{path}",
    )  # fmt: skip
    out = []
    for line in lines:
        missing_eol = not line.endswith(("\n", "\r"))
        out.append(line + "\n\\ No newline at end of file\n" if missing_eol else line)
    return "".join(out)
