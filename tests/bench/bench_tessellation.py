"""Tessellation error against cost: our tolerance-driven counts versus mgflib's fixed 20.

Run as `python tests/bench/bench_tessellation.py`. For a sphere, a cylinder, a cone and a
torus it sweeps the tolerance, builds each mesh through the public `mesh_scene`, and
measures (not predicts) the maximum surface deviation by sampling every triangle against
the exact surface, the volume error against the exact volume, the tessellation time and
the manifold3d validation time. mgflib's scheme (5 divisions per quarter circle: 20
segments around, 10 sphere bands, 20 x 20 for the torus) is the same construction at a
fixed count, so it is measured with the same code. Prints a table and writes
docs/tess-error-vs-cost.png. Timings are medians; read them as ratios.

It then prints, for every scene of corpus/valid and of the published scenes in corpus/real, our
triangle count at 0.5 px in a 256 x 256 thumbnail against mgflib's fixed count
(`thumbnail_counts`).
"""

from __future__ import annotations

import math
import statistics
import sys
import time
from pathlib import Path

import manifold3d as m3
import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests" / "geometry"))

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from geomkit import cone, cyl, sph, torus  # noqa: E402

from mgfe_lsp.geometry import Tolerance, mesh_scene  # noqa: E402
from mgfe_lsp.geometry.pipeline import _analyse_all  # noqa: E402
from mgfe_lsp.geometry.plan import plan, world_bounds  # noqa: E402
from mgfe_lsp.geometry.tolerance import (  # noqa: E402
    circle_error,
    sphere_error,
    torus_error,
)
from mgfe_lsp.semantics.checker import CheckResult, check_files  # noqa: E402
from mgfe_lsp.semantics.scene import Primitive  # noqa: E402

MGFLIB_N = 20  # 4 * MG_NQCD
REL_TOLS = [3e-2, 1e-2, 3e-3, 1e-3, 3e-4, 1e-4, 3e-5]
RUNS = 5


def _meridian_distance(rho: np.ndarray, z: np.ndarray, segs: list[tuple]) -> np.ndarray:
    """Distance from points of the (rho, z) half-plane to a polyline (exact for solids of
    revolution: the nearest surface point lies in the point's meridian plane)."""
    best = np.full(rho.shape, np.inf)
    for (a0, a1), (b0, b1) in segs:
        d0, d1 = b0 - a0, b1 - a1
        t = np.clip(((rho - a0) * d0 + (z - a1) * d1) / (d0 * d0 + d1 * d1), 0.0, 1.0)
        best = np.minimum(best, np.hypot(rho - (a0 + t * d0), z - (a1 + t * d1)))
    return best


SHAPES = {
    # name: (primitive factory, exact volume, size, distance function, predicted error(n))
    "sphere": (
        lambda: sph(1.0),
        4 / 3 * math.pi,
        2.0,
        lambda p: np.abs(np.linalg.norm(p, axis=1) - 1.0),
        lambda n: sphere_error(1.0, n),
    ),
    "cylinder": (
        lambda: cyl(1.0, (0, 0, 0), (0, 0, 2), closed=True),
        2 * math.pi,
        2.0,
        lambda p: _meridian_distance(
            np.hypot(p[:, 0], p[:, 1]),
            p[:, 2],
            [((0, 0), (1, 0)), ((1, 0), (1, 2)), ((1, 2), (0, 2))],
        ),
        lambda n: circle_error(1.0, n),
    ),
    "cone": (
        lambda: cone(1.0, 0.3, (0, 0, 0), (0, 0, 1.5), closed=True),
        math.pi * 1.5 / 3 * (1 + 0.3 + 0.09),
        2.0,
        lambda p: _meridian_distance(
            np.hypot(p[:, 0], p[:, 1]),
            p[:, 2],
            [((0, 0), (1, 0)), ((1, 0), (0.3, 1.5)), ((0.3, 1.5), (0, 1.5))],
        ),
        lambda n: circle_error(1.0, n),
    ),
    "torus": (
        lambda: torus(1.5, 2.5),  # R = 2, r = 0.5
        2 * math.pi**2 * 2.0 * 0.25,
        5.0,
        lambda p: np.abs(np.hypot(np.hypot(p[:, 0], p[:, 1]) - 2.0, p[:, 2]) - 0.5),
        lambda n: torus_error(2.0, 0.5, n, n),
    ),
}


def _samples(v: np.ndarray, f: np.ndarray, k: int = 6) -> np.ndarray:
    """Barycentric grid per triangle: vertices, edge midpoints and the centroid included."""
    w = np.array([(i, j, k - i - j) for i in range(k + 1) for j in range(k + 1 - i)]) / k
    return np.einsum("bk,mkd->mbd", w, v[f]).reshape(-1, 3)


def _median_ms(fn, runs: int = RUNS) -> float:
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        fn()
        times.append((time.perf_counter() - t0) * 1e3)
    return statistics.median(times)


def measure(name: str, tol: Tolerance) -> dict:
    factory, volume, size, distance, _ = SHAPES[name]
    p = factory()
    m = mesh_scene([p], tol)
    tess_ms = _median_ms(lambda: mesh_scene([p], tol))
    v64 = np.ascontiguousarray(m.vertices)
    f64 = np.ascontiguousarray(m.faces, dtype=np.uint64)

    def validate():
        man = m3.Manifold(m3.Mesh64(v64, f64))
        assert man.status() == m3.Error.NoError and man.num_tri() == len(f64)
        return man

    check_ms = _median_ms(validate, runs=3)
    vol = validate().volume()
    err = float(distance(_samples(m.vertices, m.faces)).max())
    return {
        "triangles": len(m.faces),
        "tess_ms": tess_ms,
        "check_ms": check_ms,
        "err": err / size,
        "vol_err": abs(vol - volume) / volume,
    }


def mixed_scene() -> None:
    """Where adaptivity pays: one scene, sizes over three decades, equal triangle totals."""
    radii = np.logspace(-2, 1, 40)
    prims = [sph(float(r), (30.0 * i, 0, 0)) for i, r in enumerate(radii)]
    fixed = mesh_scene(prims, Tolerance.absolute(1e9, n_min=MGFLIB_N, n_max=MGFLIB_N))
    budget = len(fixed.faces)
    ada = mesh_scene(prims, Tolerance.absolute(1e-9, budget=budget))

    def worst(m) -> float:
        err = 0.0
        for i, r in enumerate(radii):
            mine = m.faces[m.primitive == i]
            pts = _samples(m.vertices, mine) - np.array([30.0 * i, 0, 0])
            err = max(err, float(np.abs(np.linalg.norm(pts, axis=1) - r).max()))
        return err

    e_fixed, e_ada = worst(fixed), worst(ada)
    print(
        f"\nmixed scene, 40 spheres r = 0.01..10: mgflib-20 {budget} tris, max deviation "
        f"{e_fixed:.3e}; adaptive under the same budget {len(ada.faces)} tris, max deviation "
        f"{e_ada:.3e} ({e_fixed / e_ada:.1f}x smaller)"
    )


THUMB_PX = 256
THUMB_ERR_PX = 0.5
DEFAULT_VFOV = 45.0


def mgflib_triangles(p: Primitive) -> int:
    """Triangles mgflib's fallbacks make for one primitive (N = 5, mgflib's default).

    A closed MGFE `cyl`/`cone` counts as its flattened MGF: the tube plus a 20-triangle
    disc `ring` on each end with a non-zero radius; a `rectprism` as its six quads.
    """
    q = MGFLIB_N  # 4N steps around every circle
    kw = p.keyword
    if kw == "sph":
        return 2 * q + (2 * 5 - 2) * 2 * q  # two pole fans, 2N - 2 bands of quads
    if kw in ("cyl", "cone"):
        radii = [p.numbers[0], p.numbers[-1]]
        tube = q if 0.0 in radii else 2 * q
        caps = sum(q for r in radii if r != 0) if p.closed else 0
        return tube + caps
    if kw == "ring":
        return q if p.numbers[0] == 0 else 2 * q
    if kw == "torus":
        return 2 * q * q  # 4N cones of 4N quads
    if kw == "prism":
        k = len(p.vertices)
        return 2 * k + 2 * (k - 2)
    if kw == "rectprism":
        return 12
    if kw == "f":
        return len(p.vertices) - 2
    if kw == "fh":
        return len(p.vertices) + 2 * len(p.holes) - 2
    return 0


def thumbnail_tolerance(result: CheckResult) -> tuple[Tolerance, str] | None:
    """0.5 px in a 256 x 256 thumbnail: the scene's MGFE camera, else a 45 degree view from
    the distance at which the bounding sphere just fills the frame."""
    _, items, _, _ = _analyse_all(result.primitives, None)
    if not items:
        return None
    bounds = [world_bounds(p, s) for _, p, s in items]
    lo = np.min([b[0] for b in bounds], axis=0)
    hi = np.max([b[1] for b in bounds], axis=0)
    centre, radius = 0.5 * (lo + hi), 0.5 * float(np.linalg.norm(hi - lo))
    cams = [c for _, c in sorted(result.cameras.items()) if c.eye is not None]
    if cams:
        cam = cams[0]
        vfov = cam.view[1] if cam.view else DEFAULT_VFOV
        d = max(float(np.linalg.norm(np.asarray(cam.eye) - centre)), 1e-300)
        tol = Tolerance.pixels(
            THUMB_ERR_PX, distance=d, vfov_deg=vfov, image_px=THUMB_PX, eye=tuple(cam.eye)
        )
        return tol, f"cam, vfov {vfov:g}"
    d = max(radius / math.sin(math.radians(DEFAULT_VFOV) / 2), 1e-300)
    return Tolerance.pixels(THUMB_ERR_PX, distance=d, vfov_deg=DEFAULT_VFOV, image_px=THUMB_PX), (
        f"45 deg at {d:.3g}"
    )


def thumbnail_counts() -> None:
    folders = [ROOT / "corpus" / "valid", ROOT / "corpus" / "real"]
    paths = [p for f in folders if f.is_dir() for p in sorted(f.rglob("*"))]
    paths = [p for p in paths if p.suffix in (".mgf", ".mgfe")]
    fragments = check_files([str(p) for p in paths]).fragments
    print(f"\nthumbnail {THUMB_PX}x{THUMB_PX} at {THUMB_ERR_PX} px: our triangles vs mgflib's 20")
    print(f"{'scene':28} {'prims':>6} {'camera':>22} {'ours':>9} {'mgflib':>9} {'ratio':>6}")
    for path in paths:
        result = check_files([str(path)])
        if str(path) in fragments or not result.primitives:
            continue
        found = thumbnail_tolerance(result)
        if found is None:
            continue
        tol, how = found
        _, items, _, _ = _analyse_all(result.primitives, None)
        ours = sum(p.triangles for p in plan(items, tol)[0])
        theirs = sum(mgflib_triangles(p) for _, p, _ in items)
        print(
            f"{path.name:28} {len(result.primitives):6d} {how:>22} {ours:9d} {theirs:9d} "
            f"{ours / theirs:6.2f}"
        )


def main() -> None:
    t_start = time.perf_counter()
    results: dict[str, dict[str, list[dict]]] = {}
    rows = []
    header = (
        f"{'shape':9} {'scheme':9} {'tol/size':>9} {'tris':>8} {'tess ms':>8} {'m3 ms':>8} "
        f"{'max err/size':>13} {'err/tol':>8} {'vol err':>10}"
    )
    for name, (_, _, size, _, predicted) in SHAPES.items():
        results[name] = {"adaptive": [], "mgflib": []}
        for rel in REL_TOLS:
            tol = Tolerance.absolute(rel * size, n_max=8192)
            r = measure(name, tol) | {"tol": rel}
            results[name]["adaptive"].append(r)
            rows.append((name, "adaptive", r))
        fixed = Tolerance.absolute(1e9, n_min=MGFLIB_N, n_max=MGFLIB_N)
        fixed_row = measure(name, fixed) | {"tol": predicted(MGFLIB_N) / size}
        results[name]["mgflib"].append(fixed_row)
        rows.append((name, "mgflib-20", fixed_row))

    print(header)
    for name, scheme, r in rows:
        ratio = r["err"] / r["tol"] if scheme == "adaptive" else float("nan")
        tol_text = f"{r['tol']:9.1e}" if scheme == "adaptive" else f"{'fixed':>9}"
        print(
            f"{name:9} {scheme:9} {tol_text} {r['triangles']:8d} {r['tess_ms']:8.2f} "
            f"{r['check_ms']:8.2f} {r['err']:13.3e} {ratio:8.3f} {r['vol_err']:10.3e}"
        )

    print("\nratios (timing targets: read as orders of magnitude)")
    for name in SHAPES:
        fixed = results[name]["mgflib"][0]
        ada = results[name]["adaptive"]
        # The adaptive row with the closest error to mgflib's: what a tolerance costs.
        near = min(ada, key=lambda r: abs(math.log(r["err"] / fixed["err"])))
        fine = next(r for r in ada if r["tol"] == 1e-3)
        big = max(ada, key=lambda r: r["triangles"])
        us_tri = 1e3 * big["tess_ms"] / big["triangles"]
        us_chk = 1e3 * big["check_ms"] / big["triangles"]
        print(
            f"{name:9} mgflib-20 err/size {fixed['err']:.2e} ({fixed['triangles']} tris); "
            f"adaptive at tol 1e-3: {fine['err'] / fixed['err']:.3f}x the error for "
            f"{fine['triangles'] / fixed['triangles']:.1f}x the triangles; "
            f"err*tris adaptive {near['err'] * near['triangles']:.3g} vs fixed "
            f"{fixed['err'] * fixed['triangles']:.3g}; at {big['triangles']} tris "
            f"{us_tri:.2f} us/tri tessellate, {us_chk:.2f} us/tri manifold3d "
            f"(check/tess {big['check_ms'] / big['tess_ms']:.1f}x)"
        )

    mixed_scene()

    fig, axes = plt.subplots(2, 2, figsize=(12, 9))
    colours = dict(zip(SHAPES, ["C0", "C1", "C2", "C3"], strict=True))
    for name in SHAPES:
        ada = results[name]["adaptive"]
        fixed = results[name]["mgflib"][0]
        for row, key in enumerate(("err", "vol_err")):
            for col, xkey in enumerate(("tess_ms", "triangles")):
                ax = axes[row][col]
                ax.loglog(
                    [r[xkey] for r in ada],
                    [r[key] for r in ada],
                    "o-",
                    color=colours[name],
                    label=f"{name} (adaptive)",
                )
                ax.loglog(
                    [fixed[xkey]],
                    [fixed[key]],
                    "*",
                    ms=16,
                    color=colours[name],
                    mec="k",
                    label=f"{name} (mgflib 20)",
                )
    for col, xlabel in enumerate(("tessellation time per primitive [ms]", "triangles")):
        axes[1][col].set_xlabel(xlabel)
    axes[0][0].set_ylabel("max surface deviation / size (measured)")
    axes[1][0].set_ylabel("relative volume error")
    for ax in axes.ravel():
        ax.grid(True, which="both", alpha=0.3)
    axes[0][1].legend(fontsize=8, ncol=2)
    fig.suptitle(
        "Tessellation error vs cost: tolerance-driven counts (lines, tol 3e-2 to 3e-5 of size) "
        "vs mgflib's fixed 20 segments (stars)"
    )
    fig.tight_layout()
    out = ROOT / "docs" / "tess-error-vs-cost.png"
    out.parent.mkdir(exist_ok=True)
    fig.savefig(out, dpi=110)
    print(f"\nwrote {out.relative_to(ROOT)} in {time.perf_counter() - t_start:.1f} s")
    thumbnail_counts()


if __name__ == "__main__":
    main()
