"""Benchmark: parse throughput on the synthetic 100k-line scene (run as a script).

Prints, for `synthetic_scene(N)`:

* cold parse (a fresh `Parser`, so the per-line cache is empty), warm re-parse after a one-line
  edit (every other line comes from the cache), and `str.split` over the same lines, timed side
  by side in every repetition; the ratio to `str.split` is the figure that survives a busy
  machine;
* peak memory of a cold parse (`tracemalloc`, and the peak RSS of a child process that only
  parses);
* Radiance's `mgfilt 2` on the same file, when pyradiance is installed;
* Lark LALR over the whole text with the level-1 `file` grammar, once, on 10k lines.

Parse times include the young-generation collection the parse leaves behind (the parser holds
the cyclic collector off while it runs), so the figures are what the process really pays.
"""

from __future__ import annotations

import argparse
import json
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
#: The repository (for mgfe_lsp), tests/ (for oracle) and this folder (for synth).
PATHS = [str(HERE.parents[1]), str(HERE.parent), str(HERE)]
sys.path[:0] = PATHS

from synth import synthetic_scene, timed  # noqa: E402

from mgfe_lsp.syntax.grammar import file_parser  # noqa: E402
from mgfe_lsp.syntax.parser import Parser  # noqa: E402


def _split(text: str) -> list[list[str]]:
    return [line.split() for line in text.splitlines()]


def _edited(text: str) -> str:
    """The text with one vertex position in the middle changed."""
    lines = text.splitlines(True)
    k = next(i for i in range(len(lines) // 2, len(lines)) if lines[i].lstrip().startswith("p "))
    lines[k] = lines[k].replace("p ", "p 1", 1)
    return "".join(lines)


def measure_speed(text: str, reps: int) -> dict[str, list[float]]:
    Parser().parse("v a =\np 0 0 0\n")  # build the grammar outside the timings
    edited = _edited(text)
    out: dict[str, list[float]] = {"split": [], "cold": [], "warm": []}
    for _ in range(reps):
        out["split"].append(timed(lambda: _split(text)))
        out["cold"].append(timed(lambda: Parser().parse(text, path="scene.mgf")))
        warm = Parser()
        warm.parse(text, path="scene.mgf")
        out["warm"].append(timed(lambda p=warm: p.parse(edited, path="scene.mgf")))
        del warm
    return out


def measure_memory(lines: int) -> dict[str, float]:
    """Peak memory of one cold parse, in child processes that do nothing else (MB).

    One child traces allocations (`tracemalloc`: the parse's own peak and what its result and
    cache keep); another, untraced, reports its peak RSS (interpreter and text included).
    """
    code = (
        "import json, resource, sys, tracemalloc\n"
        f"sys.path[:0] = {PATHS!r}\n"
        "from synth import synthetic_scene\n"
        "from mgfe_lsp.syntax.parser import Parser\n"
        f"text = synthetic_scene({lines})\n"
        "p = Parser(); p.parse('v a =\\n')\n"
        "traced = sys.argv[1] == 'traced'\n"
        "if traced: tracemalloc.start()\n"
        "r = p.parse(text, path='scene.mgf')\n"
        "if traced: kept, peak = tracemalloc.get_traced_memory(); out = {'peak': peak}\n"
        "if traced: out['kept'] = kept\n"
        "else: out = {'rss': resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024}\n"
        "print(json.dumps(out))\n"
    )
    out: dict[str, float] = {}
    for mode in ("traced", "rss"):
        res = subprocess.run(
            [sys.executable, "-c", code, mode], capture_output=True, text=True, check=True
        )
        out.update({k: v / 2**20 for k, v in json.loads(res.stdout).items()})
    return out


def measure_mgfilt(text: str, reps: int) -> float | None:
    """Best wall time of `mgfilt 2 scene.mgf > /dev/null`, or None without pyradiance."""
    from oracle import _radiance_env, radiance_bin

    exe = radiance_bin("mgfilt")
    if exe is None:
        return None
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "scene.mgf"
        path.write_text(text)
        times = []
        for _ in range(reps):
            t = time.perf_counter()
            subprocess.run(
                [str(exe), "2", str(path)], cwd=tmp, env=_radiance_env(),
                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True,
            )  # fmt: skip
            times.append(time.perf_counter() - t)
    return statistics.median(times)


def measure_lark(text: str) -> float:
    fp = file_parser()
    t = time.perf_counter()
    fp.parse(text)
    return time.perf_counter() - t


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--lines", type=int, default=100_000)
    ap.add_argument("--reps", type=int, default=7)
    ap.add_argument("--no-memory", action="store_true", help="skip the child-process measure")
    args = ap.parse_args()

    text = synthetic_scene(args.lines)
    n = text.count("\n")
    speed = measure_speed(text, args.reps)
    split = speed["split"]

    def row(label: str, times: list[float], ratio: bool = True) -> None:
        med, low = statistics.median(times), min(times)
        # Median of the per-repetition ratios, and best time over best time.
        per = [t / s for t, s in zip(times, split, strict=True)]
        r = f"{statistics.median(per):5.2f}x  {low / min(split):5.2f}x" if ratio else ""
        print(f"{label:<28}{med:8.3f}{low:8.3f}{n / med:12,.0f}{n / low:12,.0f}   {r}")

    print(f"synthetic scene: {n:,} lines, {len(text):,} characters, {args.reps} repetitions")
    print(f"{'':<28}{'med s':>8}{'min s':>8}{'med l/s':>12}{'max l/s':>12}   vs str.split")
    print(f"{'':<28}{'':>8}{'':>8}{'':>12}{'':>12}   {'med':>6}  {'best':>6}")
    row("str.split (lines, words)", split, ratio=False)
    row("parse, cold", speed["cold"])
    row("re-parse after 1-line edit", speed["warm"])

    mgfilt = measure_mgfilt(text, 3)
    if mgfilt is None:
        print("mgfilt 2 (Radiance)         not installed (pip install pyradiance)")
    else:
        cold = statistics.median(speed["cold"])
        print(
            f"{'mgfilt 2 (Radiance)':<28}{mgfilt:8.3f}{'':>8}{n / mgfilt:12,.0f}{'':>12}"
            f"   cold parse / mgfilt = {cold / mgfilt:.2f}x"
        )
    small = synthetic_scene(10_000)
    t_lark = measure_lark(small)
    ns = small.count("\n")
    print(f"{'Lark LALR, file grammar':<28}{t_lark:8.3f}{'':>8}{ns / t_lark:12,.0f}"
          f"{'':>12}   (once, {ns:,} lines)")  # fmt: skip

    if not args.no_memory:
        mem = measure_memory(args.lines)
        print(
            f"memory, cold parse: peak {mem['peak']:.0f} MB traced ({mem['kept']:.0f} MB kept by "
            f"the result and cache); peak RSS of a process that only parses: {mem['rss']:.0f} MB"
        )
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"(this process: peak RSS {rss:.0f} MB)")


if __name__ == "__main__":
    main()
