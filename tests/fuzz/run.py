"""Fuzz the parser, checker, geometry and formatter for a given number of executions.

    python3 tests/fuzz/run.py --execs 1000000 --seed 1 --out fuzz-findings/

Inputs come from `scenes.any_input` (grammar-aware scenes from the entity table, damaged ones
and byte mutations of the corpus); `--atheris` lets atheris's coverage-guided mutator drive
the byte-level half instead, when it is installed. Every finding (see `targets.execute`) is
saved once per distinct signature under `--out` with the input that caused it; the summary
(executions, rate, findings, peak memory) is printed as JSON at the end. Exit status 1 when
something was found.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import resource
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parents[1]))

import scenes  # noqa: E402
import targets  # noqa: E402


def _signature(p: targets.Problem) -> str:
    last = [ln for ln in p.detail.strip().splitlines() if ln.strip()][-1:] or [""]
    return f"{p.target}:{p.kind}:{last[0][:120]}"


class Recorder:
    def __init__(self, out: Path | None) -> None:
        self.out = out
        self.seen: dict[str, int] = {}

    def add(self, problems: list[targets.Problem], data: bytes, i: int) -> None:
        for p in problems:
            sig = _signature(p)
            self.seen[sig] = self.seen.get(sig, 0) + 1
            if self.seen[sig] == 1:
                print(f"[{i}] {sig}", file=sys.stderr, flush=True)
                if self.out is not None:
                    self.out.mkdir(parents=True, exist_ok=True)
                    n = len(self.seen)
                    (self.out / f"{n:04d}-{p.target}-{p.kind}.bin").write_bytes(data)
                    (self.out / f"{n:04d}-{p.target}-{p.kind}.txt").write_text(p.detail)


def run(execs: int, seed: int, out: Path | None, geometry_every: int, report_every: int,
        small: bool = False, check_every: int = 1) -> dict:  # fmt: skip
    rng = random.Random(seed)
    rec = Recorder(out)
    t0 = time.perf_counter()
    slowest = (0.0, 0)
    with tempfile.TemporaryDirectory(prefix="mgfe-fuzz-") as tmp:
        ws = targets.Workspace(Path(tmp))
        for i in range(execs):
            data = scenes.any_input(rng, small)
            suffix = ".mgfe" if rng.random() < 0.5 else ".mgf"
            geometry = geometry_every > 0 and i % geometry_every == 0
            check = check_every > 0 and i % check_every == 0
            problems, dt = targets.timed_execute(data, ws, geometry=geometry, suffix=suffix,
                                                 check=check, again=check)  # fmt: skip
            if dt > slowest[0]:
                slowest = (dt, len(data))
            if problems:
                rec.add(problems, data, i)
            if report_every and (i + 1) % report_every == 0:
                rate = (i + 1) / (time.perf_counter() - t0)
                print(f"{i + 1} execs, {rate:.0f}/s, {len(rec.seen)} distinct findings",
                      file=sys.stderr, flush=True)  # fmt: skip
    elapsed = time.perf_counter() - t0
    return {
        "execs": execs,
        "seed": seed,
        "seconds": round(elapsed, 1),
        "execs_per_second": round(execs / elapsed, 1) if elapsed else None,
        "check_every": check_every,
        "geometry_every": geometry_every,
        "small": small,
        "slowest_seconds": round(slowest[0], 3),
        "slowest_input_bytes": slowest[1],
        "peak_rss_mb": round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1),
        "findings": rec.seen,
    }


def run_atheris(execs: int, out: Path | None) -> None:  # pragma: no cover - optional
    import atheris

    rec = Recorder(out)
    tmp = tempfile.mkdtemp(prefix="mgfe-fuzz-")
    ws = targets.Workspace(Path(tmp))
    count = [0]

    def one(data: bytes) -> None:
        count[0] += 1
        problems = targets.execute(data, ws, geometry=count[0] % 20 == 0)
        if problems:
            rec.add(problems, data, count[0])

    corpus = str(HERE / ".atheris-corpus")
    os.makedirs(corpus, exist_ok=True)
    for i, p in enumerate(scenes.CORPUS):
        (Path(corpus) / f"seed{i}").write_bytes(p.read_bytes())
    atheris.Setup([sys.argv[0], f"-runs={execs}", corpus], one)
    atheris.Fuzz()


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--execs", type=int, default=10_000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, help="folder for the inputs of new findings")
    ap.add_argument("--geometry-every", type=int, default=10,
                    help="run the geometry checks on every Nth input (0: never)")  # fmt: skip
    ap.add_argument("--check-every", type=int, default=1,
                    help="run the checker on every Nth input (geometry inputs always)")  # fmt: skip
    ap.add_argument("--report-every", type=int, default=10_000)
    ap.add_argument("--small", action="store_true", help="inputs of a few hundred bytes")
    ap.add_argument("--atheris", action="store_true", help="coverage-guided byte mutation")
    args = ap.parse_args(argv)
    if args.atheris:
        run_atheris(args.execs, args.out)
        return 0
    summary = run(args.execs, args.seed, args.out, args.geometry_every, args.report_every,
                  args.small, args.check_every)  # fmt: skip
    print(json.dumps(summary, indent=2))
    return 1 if summary["findings"] else 0


if __name__ == "__main__":
    sys.exit(main())
