"""Benchmark: the lint's speed against what it finds, with geometry off and at each tolerance.

    python tests/bench/bench_lint_tradeoff.py [--repeat 3]

For every scene of corpus/real, the scenes of corpus/valid and of corpus/invalid (each set as
one point) and five generated ones (a real-shaped office, a smoothed mesh, a floor plan, a
scene full of primitives, and one of geometry defects only the geometry checks see), it
times the lint's work in-process (the checker, then the geometry checks at a tessellation
tolerance of 1e-2 ... 1e-5 of the scene diagonal, or none) and counts the findings. The time
of `str.split` over the same files is measured beside each, so the chart's x axis is
comparable between machines. Prints a table and writes docs/lint-speed-vs-findings.png: each
point is one scene (or set) at one setting, so a user can read off what a finer tolerance
costs and what it buys.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
sys.path[:0] = [str(HERE), str(HERE.parent), str(REPO)]

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from realistic import (  # noqa: E402
    defect_scene,
    floor_plan_scene,
    primitive_scene,
    smooth_mesh_scene,
    write_real_shaped,
)

from mgfe_lsp.geometry import Tolerance, batch, check_primitives  # noqa: E402
from mgfe_lsp.geometry.confirm import ConfirmCache  # noqa: E402
from mgfe_lsp.semantics.checker import check_files  # noqa: E402

SETTINGS: list[tuple[str, float | None]] = [
    ("no geometry", None),
    ("tolerance 1e-2", 1e-2),
    ("tolerance 1e-3 (default)", 1e-3),
    ("tolerance 1e-4", 1e-4),
    ("tolerance 1e-5", 1e-5),
]
CHART = REPO / "docs" / "lint-speed-vs-findings.png"


def lint_once(paths: list[Path], tol: float | None) -> tuple[float, int]:
    """(seconds, findings) of a cold in-process lint of some files, one by one."""
    batch._verdicts.clear()  # cold: no verdict remembered from the previous run
    found = 0
    t = time.perf_counter()
    for path in paths:
        result = check_files([str(path)])
        found += len(result.diagnostics)
        if tol is not None and result.primitives:
            found += len(check_primitives(result.primitives, tolerance=Tolerance.relative(tol),
                                          cache=ConfirmCache()))  # fmt: skip
    return time.perf_counter() - t, found


def split_time(paths: list[Path], repeat: int) -> float:
    texts = [p.read_text(encoding="utf-8", errors="replace") for p in paths]
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        for text in texts:
            for line in text.splitlines():
                line.split()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def _scene_files(folder: Path) -> list[Path]:
    return sorted(p for p in folder.rglob("*") if p.is_file() and p.suffix in (".mgf", ".mgfe"))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="mgfe-bench-") as tmp:
        scenes = [(p.name, [p]) for p in sorted((REPO / "corpus" / "real").glob("*.mgf"))]
        for group in ("valid", "invalid"):
            files = _scene_files(REPO / "corpus" / group)
            scenes.append((f"corpus/{group} ({len(files)} files)", files))
        scenes.append(("real-shaped office, 20k lines", [Path(write_real_shaped(tmp, 20_000))]))
        prims = Path(tmp) / "primitives.mgf"
        prims.write_text(primitive_scene(20_000))
        scenes.append(("primitives, 20k lines", [prims]))
        for label, make in (("smoothed mesh, 20k lines", smooth_mesh_scene),
                            ("floor plan, 20k lines", floor_plan_scene)):  # fmt: skip
            shaped = Path(tmp) / f"{make.__name__}.mgf"
            shaped.write_text(make(20_000))
            scenes.append((label, [shaped]))
        defects = Path(tmp) / "defects.mgf"
        defects.write_text(defect_scene())
        scenes.append(("geometry defects", [defects]))
        lint_once(scenes[0][1], 1e-3)  # imports and the grammar outside the timings
        rows: dict[str, list[tuple[str, float, int, float]]] = {s: [] for s, _ in SETTINGS}
        print(f"{'scene':<32}{'setting':<26}{'ms':>9}{'x split':>9}{'findings':>10}")
        for name, paths in scenes:
            ref = split_time(paths, args.repeat)
            for label, tol in SETTINGS:
                runs = [lint_once(paths, tol) for _ in range(args.repeat)]
                t = statistics.median(r[0] for r in runs)
                found = runs[0][1]
                rows[label].append((name, t, found, ref))
                print(f"{name:<32}{label:<26}{t * 1000:9.1f}{t / ref:9.1f}{found:>10}")
        print()
        print(f"{'all scenes':<32}{'setting':<26}{'ms':>9}{'':>9}{'findings':>10}")
        for label, _ in SETTINGS:
            total = sum(r[1] for r in rows[label])
            print(f"{'':<32}{label:<26}{total * 1000:9.1f}{'':>9}"
                  f"{sum(r[2] for r in rows[label]):>10}")  # fmt: skip

    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(12, 4.8))
    for (label, _), marker in zip(SETTINGS, "os^Dv", strict=True):
        pts = rows[label]
        ax.scatter([r[1] * 1000 for r in pts], [r[2] for r in pts], label=label, marker=marker,
                   alpha=0.7)  # fmt: skip
    ax.set_xscale("log")
    ax.set_yscale("symlog")
    ax.set_ylim(bottom=0)  # counts: no negative half of the symmetric log scale
    ax.set_xlabel("lint time per scene, in-process (ms, log)")
    ax.set_ylabel("findings per scene (or set)")
    ax.set_title("each scene at each setting")
    ax.legend(fontsize=8)
    totals = [(sum(r[1] for r in rows[s]) * 1000, sum(r[2] for r in rows[s])) for s, _ in SETTINGS]
    # Markers only: the settings are not an ordered series in time (a finer tolerance only
    # changes the plan's counts), and a line between them suggested a trend.
    for (label, _), (t, f), marker in zip(SETTINGS, totals, "os^Dv", strict=True):
        ax2.scatter([t], [f], marker=marker, label=label, alpha=0.8)
    ax2.legend(fontsize=8, loc="center right")
    ax2.margins(x=0.15, y=0.15)
    ax2.set_xlabel("lint time over all scenes (ms)")
    ax2.set_ylabel("findings over all scenes")
    ax2.set_title("totals: what a finer tolerance costs and finds")
    fig.suptitle("mgfe-lint: speed against findings (checker, geometry off / on at tolerances)")
    fig.tight_layout()
    fig.savefig(CHART, dpi=110)
    print(f"wrote {CHART.relative_to(REPO)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
