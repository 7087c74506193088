"""Every stage costs O(n) along every input dimension (fitted exponents, not timings).

Each case times a stage on a scene of size n and of size 2n (best of a few repeats, sizes large
enough to beat a busy machine's noise) and fits the exponent log2(cost(2n) / cost(n)): about 1
for a linear stage, 2 for a quadratic one. A case that looks superlinear is measured once more
with more repeats before it fails, so a burst of load elsewhere does not fail it, while a real
O(n^2) (exponent 2, every time) still does.
"""

from __future__ import annotations

import gc
import math
import os
import time
from collections.abc import Callable
from pathlib import Path

import grow
import pytest

from mgfe_lsp.geometry import batch, check_primitives
from mgfe_lsp.geometry.confirm import ConfirmCache
from mgfe_lsp.semantics.checker import check_files, check_text
from mgfe_lsp.syntax.grammar import default_grammar
from mgfe_lsp.syntax.parser import Parser

LIMIT = 1.5


def _best(fn: Callable[[], object], reps: int) -> float:
    best = math.inf
    for _ in range(reps):
        gc.collect()
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def exponent(run: Callable[[int], Callable[[], object]], n: int, reps: int = 3) -> float:
    """log2 of cost(2n) / cost(n); `run(n)` prepares the input and returns the timed call."""
    small, big = run(n), run(2 * n)
    small()  # warm-up: imports, the grammar
    # What earlier tests left on the heap is not this stage's: keep the collector off it.
    gc.collect()
    gc.freeze()
    try:
        t_small, t_big = math.inf, math.inf
        for _ in range(reps):  # interleaved, so a slow spell hits both sizes
            t_small = min(t_small, _best(small, 1))
            t_big = min(t_big, _best(big, 1))
    finally:
        gc.unfreeze()
    return math.log2(t_big / t_small)


def assert_linear(run: Callable[[int], Callable[[], object]], n: int) -> None:
    k = exponent(run, n)
    if k >= LIMIT:
        k = min(k, exponent(run, n, reps=7))
    assert k < LIMIT, f"cost grows as n^{k:.2f}"


def _parse(make: Callable[[int], str]) -> Callable[[int], Callable[[], object]]:
    def run(n: int) -> Callable[[], object]:
        text = make(n)
        grammar = default_grammar()

        def parse() -> object:
            grammar.clear_caches()  # the verdicts too: a new line shape is the costly case
            return Parser().parse(text, path="scene.mgf")

        return parse

    return run


def _check(make: Callable[[int], str]) -> Callable[[int], Callable[[], object]]:
    def run(n: int) -> Callable[[], object]:
        text = make(n)
        grammar = default_grammar()

        def check() -> object:
            grammar.clear_caches()
            return check_text(text, "scene.mgf")

        return check

    return run


def numbers_then_name(n: int) -> str:
    """A line of `n` multi-digit numbers ending in a name: not an all-number line, and each
    `400` could split into shorter numbers, which once made the line's fast-path regex
    backtrack exponentially (found by fuzzing)."""
    return "c\n\tcspec 400 " + " ".join(str(100 + i % 900) for i in range(n)) + " white\n"


PARSE = [
    ("words per line (face)", grow.long_face, 4000),
    ("words per line (cspec)", grow.long_spectra, 4000),
    ("words per line (numbers, then a name)", numbers_then_name, 4000),
    ("lines", grow.many_lines, 40_000),
]
CHECK = [
    ("words per line (face)", grow.long_face, 4000),
    ("words per line (cspec)", grow.long_spectra, 3000),
    ("lines", grow.many_lines, 20_000),
    ("entities", grow.many_entities, 2000),
    ("instances", grow.many_instances, 3000),
]


def _geometry(make: Callable[[int], str]) -> Callable[[int], Callable[[], object]]:
    def run(n: int) -> Callable[[], object]:
        prims = check_text(make(n), "scene.mgf").primitives

        def geometry() -> object:
            batch._verdicts.clear()  # cold: the face verdicts too
            return check_primitives(prims, cache=ConfirmCache())

        return geometry

    return run


GEOMETRY = [
    ("words per line (face)", grow.long_face, 2000),
    ("lines", grow.many_lines, 20_000),
    ("entities", grow.many_entities, 500),
    ("instances", grow.many_instances, 1000),
]


@pytest.mark.parametrize(("what", "make", "n"), PARSE, ids=[c[0] for c in PARSE])
def test_parse_is_linear(what, make, n):
    assert_linear(_parse(make), n)


@pytest.mark.parametrize(("what", "make", "n"), CHECK, ids=[c[0] for c in CHECK])
def test_check_is_linear(what, make, n):
    assert_linear(_check(make), n)


def test_check_is_linear_in_includes(tmp_path: Path):
    def run(n: int) -> Callable[[], object]:
        root = tmp_path / str(n)
        root.mkdir(exist_ok=True)  # a retry measures again
        main = grow.write_includes(root, n)
        return lambda: check_files([os.fspath(main)])

    assert_linear(run, 400)


@pytest.mark.parametrize(("what", "make", "n"), GEOMETRY, ids=[c[0] for c in GEOMETRY])
def test_geometry_is_linear(what, make, n):
    assert_linear(_geometry(make), n)
