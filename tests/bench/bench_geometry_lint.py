"""What the geometry checks add to a lint: `check_files` alone vs `check_files` +
`check_primitives`, on the largest scene of the corpus (corpus/real included), and
on a 60k-line synthetic scene (quads written as faces).

Run as `python tests/bench/bench_geometry_lint.py`. The target is at most 0.5 s added on
the largest scene. Timings are medians of a few runs, each with a fresh confirmation cache
(a lint run starts cold); read them on a quiet machine.
"""

from __future__ import annotations

import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests" / "bench"))

from synth import synthetic_scene  # noqa: E402

from mgfe_lsp.geometry import ConfirmCache, check_primitives  # noqa: E402
from mgfe_lsp.semantics.checker import check_files  # noqa: E402

RUNS = 5
TARGET_S = 0.5


def _scenes() -> list[Path]:
    return [p for p in (ROOT / "corpus").rglob("*") if p.suffix in (".mgf", ".mgfe")]


def measure(label: str, path: Path) -> float:
    """Each run times `check_files`, then `check_primitives` on its result (interleaved, so
    a busy machine slows both alike); the added time is the median of the second."""
    base, added, findings, prims = [], [], 0, 0
    for _ in range(RUNS):
        t0 = time.perf_counter()
        r = check_files([str(path)])
        t1 = time.perf_counter()
        geo = check_primitives(r.primitives, cache=ConfirmCache())
        t2 = time.perf_counter()
        base.append(t1 - t0)
        added.append(t2 - t1)
        findings, prims = len(geo), len(r.primitives)
    b, a = statistics.median(base), statistics.median(added)
    print(
        f"{label:34} {path.stat().st_size / 1e3:8.1f} kB {prims:7d} prims  "
        f"check_files {b:6.3f} s  + check_primitives {a:6.3f} s  (added {100 * a / b:4.0f} %, "
        f"{findings} geometry findings){'  OVER TARGET' if a > TARGET_S else ''}"
    )
    return a


def main() -> None:
    scenes = _scenes()
    largest = max(scenes, key=lambda p: p.stat().st_size)
    print(f"target: geometry adds at most {TARGET_S} s to the lint of the largest scene\n")
    measure(f"largest: {largest.name}", largest)
    with tempfile.TemporaryDirectory() as tmp:
        synth = Path(tmp) / "synth.mgf"
        synth.write_text(synthetic_scene(60_000))
        measure("synthetic 60k lines", synth)


if __name__ == "__main__":
    main()
