"""Grid files for the MGFE entities ``ktgridfile`` and ``albedogridfile``.

MGFE 1.0 names these files but does not define their contents, so mgfe defines the format:

* The file is text. Lines end in LF, CR LF or CR.
* A comment line is a line whose first non-blank character is ``#`` followed by a blank or by the
  end of the line (as for MGF comments). Comment lines and blank lines may appear anywhere and are
  ignored. There are no comments at the end of data lines.
* The first other line holds exactly three positive integers ``nx ny nz``: the number of grid
  cells along x, y and z of the medium's bounding box.
* Then come exactly ``nx*ny*nz`` values, separated by blanks in any line layout. The value of
  cell (i, j, k) is number ``i + nx*(j + ny*k)`` (0-based): x varies fastest, then y, then z.
* Values are finite decimal numbers (``1``, ``0.25``, ``2.5e-3``) and not negative. They multiply
  the material's ``kt`` (any such value) or ``albedo`` (then each value must be at most 1).

`parse_grid` never raises on any text. It returns a `Grid` when there is no error, or the list of
problems (1-based line and column, columns counting characters).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

__all__ = ["Grid", "GridProblem", "parse_grid"]

GridKind = Literal["kt", "albedo"]
Severity = Literal["error", "warning"]

_KINDS = {"kt": "kt", "ktgridfile": "kt", "albedo": "albedo", "albedogridfile": "albedo"}
_LINE_BREAK = re.compile(r"\r\n|\r|\n")
_WORD = re.compile(r"\S+")
_COMMENT = re.compile(r"\s*#(?:\s.*)?")
_POSITIVE_INT = re.compile(r"\+?0*[1-9]\d*")
_NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")
_MAX_ERRORS = 100  # keep a broken file from flooding the editor


@dataclass(frozen=True, slots=True)
class GridProblem:
    message: str
    line: int
    column: int | None = None
    severity: Severity = "error"


@dataclass(frozen=True, slots=True, eq=False)
class Grid:
    kind: GridKind
    nx: int
    ny: int
    nz: int
    #: Shape (nz, ny, nx), so ``values[k, j, i]`` is cell (i, j, k) and C order matches the file.
    values: np.ndarray
    problems: tuple[GridProblem, ...] = field(default=())

    def at(self, i: int, j: int, k: int) -> float:
        return float(self.values[k, j, i])


def parse_grid(text: str, kind: str) -> Grid | list[GridProblem]:
    """Parse a grid file for ``kind`` "kt" or "albedo" (or the entity names).

    Raises ValueError only for an unknown ``kind``, which is a programming error.
    """
    if kind not in _KINDS:
        raise ValueError(f"unknown grid kind {kind!r}")
    gkind: GridKind = "kt" if _KINDS[kind] == "kt" else "albedo"
    if not isinstance(text, str):
        return [GridProblem("grid data must be text", 1)]
    problems: list[GridProblem] = []
    errors = 0

    def error(message: str, line: int, column: int | None) -> None:
        nonlocal errors
        errors += 1
        if errors < _MAX_ERRORS:
            problems.append(GridProblem(message, line, column))
        elif errors == _MAX_ERRORS:
            problems.append(GridProblem(f"{message} (further errors not shown)", line, column))

    lines = _LINE_BREAK.split(text.removeprefix("\ufeff"))
    dims: tuple[int, int, int] | None = None
    dims_line = 0
    total = 0
    values: list[float] = []
    count = 0
    first_extra: tuple[int, int] | None = None
    for n, line in enumerate(lines, 1):
        if not line.strip() or _COMMENT.fullmatch(line):
            continue
        words = list(_WORD.finditer(line))
        if dims is None:
            dims_line = n
            if words[0].group().startswith("#"):
                error("'#' starts a comment only when a blank follows it", n, words[0].start() + 1)
                return problems
            if len(words) != 3:
                error(
                    f"the first data line must hold 'nx ny nz', found {len(words)} value(s)",
                    n,
                    1,
                )
                return problems
            sizes = []
            for w, axis in zip(words, "xyz", strict=True):
                if not _POSITIVE_INT.fullmatch(w.group()):
                    error(
                        f"n{axis} must be a positive integer, not '{w.group()[:40]}'",
                        n,
                        w.start() + 1,
                    )
                else:
                    sizes.append(int(w.group()))
            if len(sizes) != 3:
                return problems
            dims = (sizes[0], sizes[1], sizes[2])
            total = dims[0] * dims[1] * dims[2]
            continue
        for w in words:
            word = w.group()
            col = w.start() + 1
            if word.startswith("#"):
                # Most likely a trailing comment: report it once and skip the rest of the line.
                error("'#' comments must be on their own line", n, col)
                break
            count += 1
            if count > total:
                if first_extra is None:
                    first_extra = (n, col)
                continue
            if not _NUMBER.fullmatch(word):
                error(f"value {count} is not a number: '{word[:40]}'", n, col)
                values.append(math.nan)
                continue
            value = float(word)
            if not math.isfinite(value):
                error(f"value {count} is too large: '{word[:40]}'", n, col)
            elif value < 0:
                error(f"value {count} is negative: {value:g}", n, col)
            elif gkind == "albedo" and value > 1:
                error(f"albedo value {count} is above 1: {value:g}", n, col)
            values.append(value)
    if dims is None:
        error("no 'nx ny nz' line: the grid file holds no data", max(len(lines), 1), None)
        return problems
    if count < total:
        last = len(lines)
        while last > 1 and not lines[last - 1].strip():
            last -= 1
        error(
            f"expected {total} values ({dims[0]} x {dims[1]} x {dims[2]}), found {count}",
            last if count else dims_line,
            None,
        )
    elif first_extra is not None:
        error(
            f"expected {total} values ({dims[0]} x {dims[1]} x {dims[2]}), found {count}",
            first_extra[0],
            first_extra[1],
        )
    if errors:
        return problems
    grid = np.asarray(values, dtype=float).reshape(dims[2], dims[1], dims[0])
    if not grid.any():
        problems.append(
            GridProblem(
                f"every value is 0: the {gkind} of this medium vanishes", dims_line, 1, "warning"
            )
        )
    return Grid(gkind, dims[0], dims[1], dims[2], grid, tuple(problems))
