"""The `xf` transform grammar turned into matrices, with its rules.

mgflib composes flags in order with row vectors (`p' = p·M1·M2…`); we use column vectors, so a
line's matrix is `Mk···M2·M1`. Nested transforms: the enclosed one applies first
(`world = outer @ inner`). `-i N` repeats the flags after it N times; `-a N` makes N instances,
instance k applying its group k times; the last `-a` on a line varies fastest.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from mgfe_lsp.diagnostics import Rule
from mgfe_lsp.rules import values as value_rules

#: Magnitudes above this are refused: their squares and products overflow or lose all
#: precision in tolerances, normals and areas (a scene in metres never needs them).
MAX_MAGNITUDE = 1e30
#: `-i N` repeats above this are refused (the matrix power would only overflow).
MAX_REPEAT = 1_000_000


@dataclass(slots=True)
class XfIssue:
    rule: Rule
    message: str
    word: int  # index of the offending word on the line


@dataclass(slots=True)
class Xform:
    """The transform of one `xf` line (or an include's transform words)."""

    #: One (matrix, instance index, mirrored) per array instance (one entry without arrays).
    instances: list[tuple[np.ndarray, tuple[int, ...], bool]]
    #: Product of the scale factors, with −1 per mirror (mgflib's `sca` before abs()).
    scale: float
    is_array: bool
    issues: list[XfIssue]

    @property
    def mirrored(self) -> bool:
        return self.scale < 0


def _rot(axis: int, degrees: float) -> np.ndarray:
    c, s = math.cos(math.radians(degrees)), math.sin(math.radians(degrees))
    m = np.eye(4)
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    m[i, i], m[i, j], m[j, i], m[j, j] = c, -s, s, c
    return m


def _flag_matrix(flag: str, nums: list[float]) -> tuple[np.ndarray, float]:
    m = np.eye(4)
    if flag == "-t":
        m[:3, 3] = nums
        return m, 1.0
    if flag in ("-rx", "-ry", "-rz"):
        return _rot("xyz".index(flag[2]), nums[0]), 1.0
    if flag == "-s":
        m[:3, :3] *= nums[0]
        return m, nums[0]
    axis = "xyz".index(flag[2])  # -mx -my -mz
    m[axis, axis] = -1.0
    return m, -1.0


def parse_xform(words: list[str] | tuple[str, ...], roles: tuple[str, ...], max_instances: int
                ) -> Xform:  # fmt: skip
    """Matrices for transform words (already accepted by the grammar; `roles` from the parse)."""
    with np.errstate(over="ignore", invalid="ignore"):  # overflow is reported as MG306
        return _parse_xform(words, roles, max_instances)


def _parse_xform(words: list[str] | tuple[str, ...], roles: tuple[str, ...], max_instances: int
                 ) -> Xform:  # fmt: skip
    issues: list[XfIssue] = []
    # Split into groups: (count kind, count, word index, [(flag, nums)]).
    groups: list[list[Any]] = [["once", 1, -1, []]]
    i = 0
    n = len(words)
    while i < n:
        flag = roles[i]
        if flag in ("-i", "-a"):
            count = int(words[i + 1])
            if flag == "-i":
                issue = value_rules.repeat_too_large(words[i + 1], count, MAX_REPEAT)
                if issue is not None:
                    issues.append(XfIssue(*issue, i + 1))
                    count = 1
                issue = value_rules.non_positive_repeat(words[i + 1], count)
            else:
                issue = value_rules.bad_array_count(words[i + 1], count)
                if issue is not None:
                    count = 1
            if issue is not None:
                issues.append(XfIssue(*issue, i + 1))
            groups.append([flag, count, i, []])
            i += 2
            continue
        arity = {"-t": 3, "-mx": 0, "-my": 0, "-mz": 0}.get(flag, 1)
        nums = [float(w) for w in words[i + 1 : i + 1 + arity]]
        issue = value_rules.zero_scale(flag, nums)
        if issue is not None:
            issues.append(XfIssue(*issue, i + 1))
            nums = [1.0]
        groups[-1][3].append((flag, nums))
        i += 1 + arity
    arrays = [g for g in groups if g[0] == "-a"]
    issue = value_rules.too_many_array_dimensions(len(arrays))
    if issue is not None:
        issues.append(XfIssue(*issue, arrays[8][2]))
    # Matrix and scale of each group applied once.
    scale = 1.0
    gm: list[np.ndarray] = []
    for g in groups:
        m = np.eye(4)
        s = 1.0
        for flag, nums in g[3]:
            fm, fs = _flag_matrix(flag, nums)
            m = fm @ m
            s *= fs
        gm.append(m)
        reps = g[1] if g[0] != "-a" else 1
        try:
            scale *= s ** max(reps, 0) if g[0] == "-i" else s
        except OverflowError:
            scale = math.inf
    total = 1
    for g in arrays:
        total *= g[1]
    issue = value_rules.array_too_large(total, max_instances)
    if issue is not None:
        issues.append(XfIssue(*issue, arrays[0][2] if arrays else 0))
    instances: list[tuple[np.ndarray, tuple[int, ...], bool]] = []
    overflow = not math.isfinite(scale)
    # Powers of each array group's matrix, built incrementally (an index never exceeds the cap).
    powers: dict[int, list[np.ndarray]] = {}
    for index in _indices([g[1] for g in arrays], max_instances):
        m = np.eye(4)
        ai = 0
        for gi, (g, g_m) in enumerate(zip(groups, gm, strict=True)):
            if g[0] == "once":
                m = g_m @ m
                continue
            if g[0] == "-i":
                k = max(g[1], 0)
                if k:
                    m = np.linalg.matrix_power(g_m, k) @ m
                continue
            k = index[ai]
            ai += 1
            pw = powers.setdefault(gi, [np.eye(4)])
            while len(pw) <= k:
                pw.append(g_m @ pw[-1])
            if k:
                m = pw[k] @ m
        if not np.abs(m).max() <= MAX_MAGNITUDE:  # also inf and NaN
            overflow = True
            m = np.eye(4)
        instances.append((m, index, is_mirroring(m)))
    if overflow:
        issues.append(XfIssue(*value_rules.transform_overflows(MAX_MAGNITUDE), 0))
        scale = 1.0
    # Mirroring per instance depends on k only through -s/-m powers; mgflib uses the k=0 sign
    # for arrays too, because `sca` is computed from the instance's own flags. Keep the first.
    return Xform(instances, scale, bool(arrays), issues)


def _indices(counts: list[int], cap: int) -> list[tuple[int, ...]]:
    """Instance indices, last array fastest, never more than `cap`.

    Only the first `cap` indices are wanted, and none of them has a coordinate past `cap`:
    clipping each count first keeps `product`, which materialises its ranges, from allocating
    `-a 100000000` (or failing on `-a 10**21`) before `islice` stops it.
    """
    clipped = [range(min(c, cap)) for c in counts]
    return list(itertools.islice(itertools.product(*clipped), cap))


def is_mirroring(m: np.ndarray) -> bool:
    return bool(np.linalg.det(m[:3, :3]) < 0)
