"""Benchmark: mgfe-lint against Radiance's mgf2rad (C, mgflib) on the same files.

    python tests/bench/bench_lint.py [--lines 60000] [--repeat 3]

1. Cold lint of one synthetic scene (`synthetic_scene(60_000)`): a fresh `mgfe-lint` process
   without cache (interpreter start and imports included), and the lint alone in-process, each
   beside one mgf2rad run on the same file.
2. Warm re-lint of a directory (the corpus plus a few synthetic scenes) through the cache, beside
   mgf2rad over the same files one by one (files on which mgflib hangs or crashes are left out
   of its total and counted).

Prints wall times (the median of --repeat runs: the machines it runs on are shared and noisy)
and ratios; it asserts nothing. The in-process rows lint this checkout, not an installed copy.
"""

from __future__ import annotations

import argparse
import os
import shutil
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
from synth import synthetic_scene  # noqa: E402

from mgfe_lsp.lint.cli import main as lint_main  # noqa: E402

MGF2RAD_TIMEOUT = 5.0


def best(fn, repeat: int) -> float:
    """The median wall time of `repeat` runs."""
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def mgf2rad(path: Path) -> tuple[float, bool]:
    """Wall time of one mgf2rad run in the file's directory; False if it hung or crashed."""
    exe = radiance_bin("mgf2rad")
    assert exe is not None
    t = time.perf_counter()
    try:
        p = subprocess.run([str(exe), path.name], cwd=path.parent, env=_radiance_env(),
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                           timeout=MGF2RAD_TIMEOUT)  # fmt: skip
    except subprocess.TimeoutExpired:
        return time.perf_counter() - t, False
    return time.perf_counter() - t, p.returncode >= 0


def lint_process(args: list[str], cwd: Path) -> None:
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    subprocess.run([sys.executable, "-m", "mgfe_lsp.lint.cli", *args], cwd=cwd, env=env,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=False)  # fmt: skip


def lint_in_process(args: list[str], cwd: Path) -> None:
    old = os.getcwd()
    os.chdir(cwd)
    try:
        lint_main([*args, "--output-file", os.devnull])
    finally:
        os.chdir(old)


def row(label: str, ours: float, theirs: float) -> None:
    print(f"{label:<44} {ours * 1000:9.1f} ms  mgf2rad {theirs * 1000:8.1f} ms  "
          f"ratio {ours / theirs:6.1f}x")  # fmt: skip


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--lines", type=int, default=60_000)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--jobs", type=int, default=1, help="--jobs for the directory run")
    args = ap.parse_args()
    if radiance_bin("mgf2rad") is None:
        print("mgf2rad not found (install pyradiance); nothing to compare with")
        return 1
    with tempfile.TemporaryDirectory(prefix="mgfe-bench-") as tmp:
        root = Path(tmp)
        scene = root / "one" / "synthetic.mgf"
        scene.parent.mkdir()
        scene.write_text(synthetic_scene(args.lines))
        c_time = best(lambda: mgf2rad(scene), args.repeat)
        print(f"scene: {args.lines} lines, {scene.stat().st_size / 1e6:.1f} MB")
        base = ["--no-cache", "--exit-zero", "--format", "json"]
        row(
            "cold lint, new process",
            best(
                lambda: lint_process(
                    [*base, "--output-file", os.devnull, scene.name], scene.parent
                ),
                args.repeat,
            ),
            c_time,
        )
        row(
            "cold lint, in-process (checker + geometry)",
            best(lambda: lint_in_process([*base, scene.name], scene.parent), args.repeat),
            c_time,
        )
        row(
            "cold lint, in-process, --no-geometry",
            best(
                lambda: lint_in_process([*base, "--no-geometry", scene.name], scene.parent),
                args.repeat,
            ),
            c_time,
        )

        tree = root / "tree"
        shutil.copytree(REPO / "corpus", tree / "corpus")
        for i, n in enumerate((20_000, 10_000, 5_000)):
            (tree / f"synthetic{i}.mgf").write_text(synthetic_scene(n, seed=i + 2))
        files = sorted(p for p in tree.rglob("*") if p.suffix in (".mgf", ".mgfe"))
        total, skipped = 0.0, 0
        for f in files:
            t, ok = mgf2rad(f)
            if ok:
                total += t
            else:
                skipped += 1
        cache = root / "cache"
        dir_args = ["--exit-zero", "--format", "json", "--cache-dir", str(cache),
                    "--jobs", str(args.jobs), "."]  # fmt: skip
        cold = best(lambda: (shutil.rmtree(cache, ignore_errors=True),
                             lint_in_process(dir_args, tree)), 1)  # fmt: skip
        warm_in = best(lambda: lint_in_process(dir_args, tree), args.repeat)
        warm_proc = best(lambda: lint_process([*dir_args, "--output-file", os.devnull], tree),
                         args.repeat)  # fmt: skip
        print(f"directory: {len(files)} scene files; mgf2rad total over {len(files) - skipped} "
              f"({skipped} left out: mgflib hangs or crashes on them)")  # fmt: skip
        row("directory, first run (fills the cache)", cold, total)
        row("directory, warm re-lint, in-process", warm_in, total)
        row("directory, warm re-lint, new process", warm_proc, total)
        print(f"warm/cold: {warm_in / cold:.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
