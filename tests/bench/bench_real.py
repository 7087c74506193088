"""Benchmark: cold `mgfe-lint` on real and real-shaped scenes, beside `mgf2rad` and `str.split`.

    python tests/bench/bench_real.py [--repeat 5] [--extra DIR ...] [--big] [--huge]
                                     [--before CHECKOUT]

Every row is a new process (interpreter start, imports and all, as a user runs it), timed
beside two references measured in the same run on the same file: Radiance's `mgf2rad` (C,
mgflib; pyradiance ships it) and a Python process that only reads the file and splits its lines
into words (`str.split`, the floor for any Python reader). Figures are the median of --repeat
runs (the minimum in brackets), with the median CPU time (user + system) and the peak RSS of
the lint process: on a shared machine under load the wall time also waits for a free core, the
CPU time much less so. The load average is printed first and last. Nothing is asserted; the
targets of issue 10 are printed beside the figures. `--before` lints each file with the code of
another checkout too (say a `git worktree` of the last release), run by run interleaved with
this one's, and prints its figures and the CPU ratio above the row.

Rows:
1. every real scene in corpus/real/ (and in each --extra directory);
2. a real-shaped 59k-line office scene (`realistic.real_shaped_scene`), a smoothed mesh
   whose vertices carry normals and a floor plan of concave rooms and walls with holes
   (`realistic.smooth_mesh_scene`, `realistic.floor_plan_scene`, about 60k lines each);
3. the whole pipeline on a 100k-line synthetic scene with primitives, in lines per second;
4. in-process, one face of 2,000 vertices: parse, check and geometry, beside `str.split`;
5. with --big, 1e6 vertices (24 MB): time and peak RSS against 15x the file plus the
   interpreter's baseline; with --huge, a 100 MB scene as well (takes minutes).
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
sys.path[:0] = [str(HERE), str(HERE.parent), str(REPO)]

from oracle import _radiance_env, radiance_bin  # noqa: E402
from realistic import (  # noqa: E402
    floor_plan_scene,
    primitive_scene,
    smooth_mesh_scene,
    write_real_shaped,
)
from synth import synthetic_scene  # noqa: E402

SPLIT = (
    "import sys\nfor line in open(sys.argv[1], encoding='utf-8', errors='replace'):\n line.split()"
)


def run(
    cmd: list[str], cwd: Path, env: dict[str, str] | None = None
) -> tuple[float, float, int, int]:
    """(wall seconds, CPU seconds, peak RSS in bytes, exit status) of one child process."""
    t = time.perf_counter()
    p = subprocess.Popen(cmd, cwd=cwd, env=env, stdout=subprocess.DEVNULL,
                         stderr=subprocess.DEVNULL)  # fmt: skip
    _, status, usage = os.wait4(p.pid, 0)
    p.returncode = os.waitstatus_to_exitcode(status)
    cpu = usage.ru_utime + usage.ru_stime
    return time.perf_counter() - t, cpu, usage.ru_maxrss * 1024, p.returncode


class Row:
    def __init__(self, times: list[float], cpus: list[float], rss: int, status: int) -> None:
        self.times, self.cpus = times, cpus
        self.med, self.min, self.rss, self.status = (
            statistics.median(times),
            min(times),
            rss,
            status,
        )
        #: CPU time (user + system): on a loaded machine the wall time waits for a core too.
        self.cpu = statistics.median(cpus)


def measure(cmd: list[str], cwd: Path, repeat: int, env: dict[str, str] | None = None) -> Row:
    times, cpus, rss, status = [], [], 0, 0
    for _ in range(repeat):
        t, c, r, status = run(cmd, cwd, env)
        times.append(t)
        cpus.append(c)
        rss = max(rss, r)
    return Row(times, cpus, rss, status)


def _merged(rows: list[Row]) -> Row:
    """One row from single runs: the medians of their times, the largest peak RSS."""
    times = [t for r in rows for t in r.times]
    cpus = [c for r in rows for c in r.cpus]
    return Row(times, cpus, max(r.rss for r in rows), rows[-1].status)


def lint_cmd(path: Path) -> list[str]:
    return [sys.executable, "-m", "mgfe_lsp.lint.cli", "--no-cache", "--exit-zero",
            "--format", "json", "--output-file", os.devnull, path.name]  # fmt: skip


#: With --before: a checkout of the code to compare with, linted beside in every row.
BEFORE: Path | None = None


def lint_env(repo: Path = REPO) -> dict[str, str]:
    env = {**os.environ, "PYTHONPATH": str(repo)}
    # An installed package has its bytecode compiled; a checkout run with this set would
    # compile every module from source on every run (0.1-0.2 s).
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    return env


def compare(label: str, path: Path, repeat: int, target: str = "") -> Row:
    """One file: lint, mgf2rad and str.split, each a new process, interleaved."""
    exe = radiance_bin("mgf2rad")
    old: Row | None = None
    if BEFORE is None:
        ours = measure(lint_cmd(path), path.parent, repeat, lint_env())
    else:  # interleaved, run by run, so that both see the same load
        both = [measure(lint_cmd(path), path.parent, 1, lint_env(r))
                for _ in range(repeat) for r in (BEFORE, REPO)]  # fmt: skip
        old, ours = (_merged(both[k::2]) for k in (0, 1))
    split = measure([sys.executable, "-c", SPLIT, path.name], path.parent, repeat)
    c = measure([str(exe), path.name], path.parent, repeat, _radiance_env()) if exe else None
    size = path.stat().st_size
    nlines = path.read_bytes().count(b"\n")
    ref = "mgf2rad not installed"
    if c is not None:
        failed = "" if c.status == 0 else ", mgf2rad failed"
        ref = (
            f"mgf2rad {c.med * 1000:7.1f} ms cpu {c.cpu * 1000:6.1f} "
            f"({ours.med / c.med:5.1f}x{failed})"
        )
    if old is not None:
        print(
            f"{'':<34} before: lint {old.med * 1000:7.1f} ms [{old.min * 1000:6.1f}] cpu "
            f"{old.cpu * 1000:7.1f} {old.rss / 2**20:5.0f} MB; now cpu {ours.cpu / old.cpu:.2f}x"
        )
    print(
        f"{label:<32} {nlines:>8,} lines {size / 1e6:6.2f} MB  lint {ours.med * 1000:7.1f} ms "
        f"[{ours.min * 1000:6.1f}] cpu {ours.cpu * 1000:7.1f} {ours.rss / 2**20:5.0f} MB | "
        f"split {split.med * 1000:6.1f} ms ({ours.med / split.med:4.1f}x) | {ref}"
        f"{'  target ' + target if target else ''}"
    )
    return ours


def long_face_row(repeat: int) -> None:
    """A 2,000-vertex face: parse + check and geometry in-process, beside `str.split`."""
    from grow import long_face

    from mgfe_lsp.geometry import batch, check_primitives
    from mgfe_lsp.semantics.checker import check_text
    from mgfe_lsp.syntax.grammar import default_grammar

    text = long_face(2000)
    check_text("v a =\n  p 0 0 0\n", "warm.mgf")
    checks, geo, split = [], [], []
    for _ in range(repeat):
        default_grammar().clear_caches()  # a face shape never seen before
        t = time.perf_counter()
        r = check_text(text, "face.mgf")
        checks.append(time.perf_counter() - t)
        batch._verdicts.clear()
        t = time.perf_counter()
        check_primitives(r.primitives)
        geo.append(time.perf_counter() - t)
        t = time.perf_counter()
        for line in text.splitlines():
            line.split()
        split.append(time.perf_counter() - t)
    c, g, s = (statistics.median(x) for x in (checks, geo, split))
    print(
        f"{'one face of 2,000 vertices':<32} parse + check {c * 1000:6.1f} ms ({c / s:5.1f}x "
        f"str.split {s * 1000:.2f} ms), geometry {g * 1000:6.1f} ms; target <= 50 ms"
    )


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--extra", action="append", default=[], help="another folder of real scenes")
    ap.add_argument("--big", action="store_true", help="also 1e6 vertices (24 MB)")
    ap.add_argument("--huge", action="store_true", help="also a 100 MB scene (minutes)")
    ap.add_argument("--before", type=Path, help="a checkout of older code, linted beside")
    args = ap.parse_args()
    global BEFORE
    BEFORE = args.before.resolve() if args.before else None

    print(f"load average {' '.join(f'{x:.1f}' for x in os.getloadavg())}")
    print("cold mgfe-lint --no-cache, new process each run; median [min] wall, median CPU, "
          "peak RSS")  # fmt: skip
    warm_up = Path(tempfile.mkdtemp(prefix="mgfe-bench-")) / "a.mgf"
    warm_up.write_text("v a =\n  p 0 0 0\n")
    for repo in (REPO, BEFORE) if BEFORE else (REPO,):
        run(lint_cmd(warm_up), warm_up.parent, lint_env(repo))  # writes the bytecode once
    real = sorted((REPO / "corpus" / "real").glob("*.mgf"))
    for d in args.extra:
        real += sorted(Path(d).glob("*.mgf"))
    for f in real:
        small = f.stat().st_size < 1000
        compare(f.name, f, args.repeat, "<= 300 ms" if small else "")

    with tempfile.TemporaryDirectory(prefix="mgfe-bench-") as tmp:
        root = Path(tmp)
        office = Path(write_real_shaped(tmp))
        compare("real-shaped office (59k lines)", office, args.repeat, "<= 500 ms")

        for label, make in (
            ("smoothed mesh, vertex normals", smooth_mesh_scene),
            ("floor plan: concave, holes", floor_plan_scene),
        ):
            shaped = root / f"{make.__name__}.mgf"
            shaped.write_text(make())
            compare(label, shaped, args.repeat)

        prims = root / "primitives.mgf"
        prims.write_text(primitive_scene(100_000))
        row = compare("synthetic + primitives (100k)", prims, args.repeat)
        n = prims.read_bytes().count(b"\n")
        print(
            f"{'':<34} pipeline: {n / row.med:,.0f} lines/s (best {n / row.min:,.0f}; "
            f"{n / row.cpu:,.0f} per CPU second); target >= 167,000 lines/s"
        )

        long_face_row(args.repeat)

        if args.big or args.huge:
            tiny = root / "tiny.mgf"
            tiny.write_text("v a =\n  p 0 0 0\n")
            base = measure(lint_cmd(tiny), root, 1, lint_env()).rss
            print(f"interpreter baseline (lint of a 2-line file): {base / 2**20:.0f} MB RSS")
            sizes = [("1e6 vertices", 2_250_000, "<= 15 s and <= 500 MB")]
            if args.huge:
                sizes.append(("100 MB scene", 9_400_000, "within 2 GB"))
            for label, lines, target in sizes:
                big = root / "big.mgf"
                big.write_text(synthetic_scene(lines))
                size = big.stat().st_size
                row = compare(label, big, 1, target)
                bound = 15 * size + base
                print(
                    f"{'':<34} peak RSS {row.rss / 2**20:.0f} MB = {row.rss / size:.1f}x the "
                    f"file; bound 15x file + baseline = {bound / 2**20:.0f} MB; "
                    f"exit status {row.status}"
                )
                big.unlink()
    print(f"load average {' '.join(f'{x:.1f}' for x in os.getloadavg())}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
