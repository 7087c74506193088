"""Benchmark: the semantic checker's cost on top of parsing (run as a script).

`check_text(text, path)` parses the synthetic scene (a fresh `Loader`, so a cold parse) and
checks it. Each repetition times, side by side: a cold parse alone, the whole `check_text`, and
the checker alone (the same call on a loader that already holds the parse). The checker's
added cost is printed as a percentage of parse time (the target is at most 50%), followed by
a profile of the checker part, so that its hot spots can be acted on.
"""

from __future__ import annotations

import argparse
import cProfile
import io
import pstats
import statistics
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path[:0] = [str(HERE.parents[1]), str(HERE)]

from synth import synthetic_scene, timed  # noqa: E402

from mgfe_lsp.semantics.checker import check_text  # noqa: E402
from mgfe_lsp.syntax.parser import Parser  # noqa: E402
from mgfe_lsp.workspace.loader import Loader, norm  # noqa: E402

PATH = "scene.mgf"


def _parsed_loader(text: str) -> Loader:
    """A loader that already holds the parse of `text` (so `check_text` only checks)."""
    loader = Loader()
    loader.overlays[norm(PATH)] = text  # the key `check_text` uses
    loader.parse(norm(PATH))
    return loader


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--lines", type=int, default=100_000)
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--top", type=int, default=10, help="profile rows to print")
    args = ap.parse_args()

    text = synthetic_scene(args.lines)
    n = text.count("\n")
    result = check_text(text, PATH)  # warm-up: grammar and imports outside the timings
    errors = sum(d.rule.severity.name == "ERROR" for d in result.diagnostics)
    times: dict[str, list[float]] = {"parse": [], "check_text": [], "checker": []}
    for _ in range(args.reps):
        times["parse"].append(timed(lambda: Parser().parse(text, path=PATH)))
        times["check_text"].append(timed(lambda: check_text(text, PATH)))
        loader = _parsed_loader(text)
        times["checker"].append(timed(lambda ld=loader: check_text(text, PATH, loader=ld)))
        del loader

    print(f"synthetic scene: {n:,} lines, {args.reps} repetitions, {errors} errors reported")
    print(f"{'':<30}{'med s':>8}{'min s':>8}{'med l/s':>12}")
    for label, key in (
        ("parse (cold)", "parse"),
        ("check_text (parse + check)", "check_text"),
        ("checker alone", "checker"),
    ):
        med = statistics.median(times[key])
        print(f"{label:<30}{med:8.3f}{min(times[key]):8.3f}{n / med:12,.0f}")
    per_rep = [c / p for c, p in zip(times["checker"], times["parse"], strict=True)]
    whole = [(t - p) / p for t, p in zip(times["check_text"], times["parse"], strict=True)]
    print(
        f"checker's added cost: {100 * statistics.median(per_rep):.0f}% of parse time "
        f"(median of per-repetition ratios; best {100 * min(per_rep):.0f}%; "
        f"from check_text - parse: {100 * statistics.median(whole):.0f}%); target <= 50%"
    )

    loader = _parsed_loader(text)
    prof = cProfile.Profile()
    prof.runcall(check_text, text, PATH, loader=loader)
    out = io.StringIO()
    stats = pstats.Stats(prof, stream=out)
    stats.sort_stats("tottime").print_stats(args.top)
    lines = out.getvalue().splitlines()
    start = next(i for i, ln in enumerate(lines) if ln.lstrip().startswith("ncalls"))
    prefixes = {str(HERE.parents[1]) + "/": "", sys.base_prefix + "/": "<python>/"}
    print(f"\nchecker profile (cProfile, top {args.top} by own time; cProfile inflates calls):")
    for ln in lines[start:]:
        for prefix, short in prefixes.items():
            ln = ln.replace(prefix, short)
        if ln.strip():
            print(ln)
    print("(`contextlib.__exit__`: the young-generation collection gc_paused() defers to its exit)")


if __name__ == "__main__":
    main()
