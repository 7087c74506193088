"""Benchmark: the server's feature functions on a real-shaped 60k-line scene.

    python tests/bench/bench_server_features.py [--lines 60000] [--repeat 5]

Each figure is the median (and minimum) of --repeat runs of the plain feature function on the
server's own analysis of the scene (the functions the handlers call), printed beside a fresh
full check of the same scene measured in the same run, as a ratio. Sizes are of the JSON the
server would send. Issue 12's targets are printed beside them: documentSymbol in <= 100 ms
and < 1 MB; hover, completion and definition p95 <= 20 ms once the analysis is there (the
names index is built once per analysis, off the event loop, and shown on its own row).
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path[:0] = [str(HERE), str(HERE.parents[1])]

from lsprotocol import types  # noqa: E402
from lsprotocol.converters import get_converter  # noqa: E402
from realistic import write_real_shaped  # noqa: E402

from mgfe_lsp.semantics.checker import check_files  # noqa: E402
from mgfe_lsp.server import (  # noqa: E402
    completion,
    definition,
    folding,
    hover,
    names,
    references,
    symbols,
    tokens,
)
from mgfe_lsp.server.documents import DocumentStore  # noqa: E402

CONVERTER = get_converter()


def runs(fn: Callable[[], object], repeat: int) -> tuple[list[float], object]:
    times, out = [], None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return times, out


def size(obj: object) -> int:
    return len(json.dumps(CONVERTER.unstructure(obj)).encode())


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--lines", type=int, default=60_000)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        path = write_real_shaped(tmp, args.lines)
        text = Path(path).read_text()
        store = DocumentStore()
        store.roots = [tmp]
        store.open(Path(path).as_uri(), text, 1)
        analysis = store.analyze()
        ref_times, _ = runs(lambda: check_files([path], collect=False), args.repeat)
        ref = statistics.median(ref_times)
        lines = text.splitlines()
        face = next(i for i, ln in enumerate(lines) if ln.startswith("f ") and i > len(lines) // 2)
        at = types.Position(line=face, character=2)
        # right after `f name `: the next vertex is being typed, nothing of it yet
        after = types.Position(line=face, character=lines[face].index(" ", 2) + 1)
        result = analysis.check_for(path)
        assert result is not None
        rows: list[tuple[str, Callable[[], object], str]] = [
            ("names index (once per analysis)", lambda: names.build(result), ""),
            ("documentSymbol", lambda: symbols.document_symbols(analysis, path),
             "<= 100 ms, < 1 MB"),
            ("semanticTokens/full", lambda: tokens.full(analysis, path, "u"), ""),
            ("foldingRange", lambda: folding.folding_ranges(analysis, path), ""),
            ("definition (index built)", lambda: definition.definition(analysis, path, at),
             "p95 <= 20 ms"),
            ("hover (index built)", lambda: hover.hover(analysis, path, at), "p95 <= 20 ms"),
            ("completion after `f v ` (index built)",
             lambda: completion.complete(analysis, path, after), "p95 <= 20 ms"),
            ("references (index built)",
             lambda: references.references(analysis, path, at, True), ""),
        ]  # fmt: skip
        names.index_for(result)
        print(f"real-shaped scene: {len(lines)} lines, {len(text) / 1e6:.1f} MB")
        print(f"reference: fresh full check {ref * 1000:.0f} ms (median of {args.repeat})\n")
        print(
            f"{'feature':42} {'median':>8} {'min':>8} {'max':>8} {'/check':>7} {'JSON':>9}  target"
        )
        for label, fn, target in rows:
            times, out = runs(fn, args.repeat)
            med = statistics.median(times)
            sent = out is not None and not isinstance(out, names.NameIndex)
            nbytes = size(out) if sent else 0
            js = "-" if not sent else f"{nbytes / 1e3:.0f} kB" if nbytes > 9999 else f"{nbytes} B"
            print(f"{label:42} {med * 1000:6.1f}ms {min(times) * 1000:6.1f}ms "
                  f"{max(times) * 1000:6.1f}ms {med / ref:7.3f} {js:>9}  {target}")  # fmt: skip


if __name__ == "__main__":
    main()
