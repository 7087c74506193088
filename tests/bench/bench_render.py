"""Renderer accuracy against speed, beside the reference renderers measured in the same run.

    python tests/bench/bench_render.py            # full run, charts into docs/
    python tests/bench/bench_render.py --quick    # smaller images, fewer samples

1. Lit surface scenes against Radiance (our flattener, mgf2rad, oconv, rpict -ab 0 at our
   exact view): time, SSIM (sRGB in [0, 1], data_range 1, 7x7 windows, per channel; checked
   against scikit-image when installed) and relative RMSE, for each tolerance, quality and
   visibility method, against a 4x4-supersampled rpict reference; Radiance at one sample per
   pixel is in the same table.
2. The warm preview (scene parsed, as in the server) against Radiance's whole pipeline for
   the same scene and view, and a 100k-triangle scene.
3. Media: fullspace fog against rpict -me/-ma/-mg; bounded and grid media against Mitsuba 3
   scalar_rgb volpath limited to single scattering (max_depth 2), with Mitsuba's own noise
   (pair difference of two seeds) beside it.
4. The stability cases of tests/render/test_stability.py: error against the exact caster as
   the tolerance tightens, per method.
Charts: docs/render-quality.png (quality against time), docs/render-stability.png.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
sys.path[:0] = [str(REPO), str(HERE), str(REPO / "tests" / "render")]

from mgfe_lsp.render import rgb  # noqa: E402
from mgfe_lsp.render.embree import available as embree_available  # noqa: E402
from mgfe_lsp.render.engine import Options, render_frame  # noqa: E402
from mgfe_lsp.render.reference import (  # noqa: E402
    flattened,
    rel_rmse,
    render_radiance,
    ssim,
)
from mgfe_lsp.render.scene import load_scene  # noqa: E402

SCENES = REPO / "tests" / "render" / "scenes"
CORPUS = REPO / "corpus" / "valid"
DOCS = REPO / "docs"


def best_of(fn, n: int = 3) -> tuple[float, object]:  # type: ignore[no-untyped-def]
    times, out = [], None
    for _ in range(n):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return min(times), out


def load() -> str:
    """The machine's load average (figures from a shared machine need it beside them)."""
    one, five, _ = os.getloadavg()
    return f"load {one:.1f} / {five:.1f} (1 / 5 min)"


def display(img: np.ndarray, exposure: float) -> np.ndarray:
    return rgb.to_display(img, exposure) / 255.0


def check_ssim_implementation() -> str:
    try:
        from skimage.metrics import structural_similarity
    except ImportError:
        return "scikit-image not installed: own SSIM not cross-checked"
    rng = np.random.default_rng(1)
    a = rng.random((64, 64, 3))
    b = np.clip(a + rng.normal(0, 0.1, a.shape), 0, 1)
    ref = structural_similarity(a, b, data_range=1, channel_axis=-1)
    ours = ssim(a, b)
    return f"own SSIM {ours:.6f} vs scikit-image {ref:.6f}"


# ------------------------------------------------------------------ 1. surfaces


def surfaces(size: int, rows: list[dict]) -> None:
    print(f"\n## 1. Lit surfaces against rpict -ab 0 ({size}x{size}); {load()}")
    print(f"{'scene':14} {'method':9} {'tol px':>6} {'q':>2} {'ms':>8} {'SSIM':>7} {'relRMSE':>8}")
    methods = ["raster"] + (["embree"] if embree_available() else [])
    for name, path in (("lit.mgf", SCENES / "lit.mgf"), ("cornell.mgf", CORPUS / "cornell.mgf")):
        sc = load_scene(None, str(path))
        base = render_frame(sc, Options(width=size, height=size, method="raster"))
        cam = base.camera
        text = flattened(str(path))
        ref = render_radiance(text, cam, cwd=str(path.parent), supersample=4).image
        e = rgb.auto_exposure(ref)
        rad_t, rad1 = best_of(
            lambda text=text, cam=cam, path=path: render_radiance(text, cam, cwd=str(path.parent))
        )
        r1 = rad1.image  # type: ignore[attr-defined]
        row = {
            "scene": name,
            "method": "rpict",
            "tol": 0,
            "q": 1,
            "ms": rad_t * 1e3,
            "ssim": ssim(display(r1, e), display(ref, e)),
            "rmse": rel_rmse(r1, ref),
        }
        rows.append(row)
        print(
            f"{name:14} {'rpict':9} {'-':>6} {1:>2} {row['ms']:8.1f} {row['ssim']:7.4f} "
            f"{row['rmse']:8.4f}   (whole pipeline, -ps 1)"
        )
        for method in methods:
            for tol in (2.0, 1.0, 0.5, 0.25):
                for q in (1, 2, 3):
                    if tol != 0.5 and q != 1:
                        continue  # the tolerance sweep at one sample, the quality sweep at 0.5
                    opts = Options(
                        width=size, height=size, method=method, tolerance_px=tol, quality=q
                    )
                    t, f = best_of(lambda o=opts, sc=sc: render_frame(sc, o))
                    img = f.linear  # type: ignore[attr-defined]
                    row = {
                        "scene": name,
                        "method": method,
                        "tol": tol,
                        "q": q,
                        "ms": t * 1e3,
                        "ssim": ssim(display(img, e), display(ref, e)),
                        "rmse": rel_rmse(img, ref),
                    }
                    rows.append(row)
                    print(
                        f"{name:14} {method:9} {tol:6.2f} {q:>2} {row['ms']:8.1f} "
                        f"{row['ssim']:7.4f} {row['rmse']:8.4f}"
                    )


# ------------------------------------------------------------------ 2. preview speed


def heightfield(n: int) -> str:
    """An n x n vertex grid of quads: 2 (n-1)^2 triangles, lit by the default headlight."""
    out = ["m ground =", "  c", "  rd .6"]
    for j in range(n):
        for i in range(n):
            z = 0.3 * np.sin(i * 0.2) * np.cos(j * 0.15)
            out.append(f"v g{i}.{j} =\n  p {i * 0.1:.3f} {j * 0.1:.3f} {z:.4f}")
    for j in range(n - 1):
        for i in range(n - 1):
            out.append(f"f g{i}.{j} g{i + 1}.{j} g{i + 1}.{j + 1} g{i}.{j + 1}")
    return "\n".join(out) + "\n"


def preview_speed(size: int) -> list[str]:
    """What `preview` does once the scene is parsed and cached (as in the server): one
    frame, tone mapping and the PNG, for each method."""
    from mgfe_lsp.render.png import encode_png

    print(f"\n## 2. Warm {size}x{size} preview against Radiance's whole pipeline; {load()}")
    notes = []
    methods = ["raster"] + (["embree"] if embree_available() else [])
    heights = SCENES / "heightfield.mgf"
    cases = [
        (p, p.read_text())
        for p in (SCENES / "lit.mgf", CORPUS / "cornell.mgf", CORPUS / "primitives.mgf")
    ]
    cases.append((heights, heightfield(225)))  # 2 * 224^2 = 100,352 triangles
    for path, text in cases:
        sc = load_scene(text, str(path))
        cam = render_frame(sc, Options(width=size, height=size)).camera
        t_rad = None
        if path != heights:
            flat = flattened(str(path), text)
            t_rad, _ = best_of(
                lambda flat=flat, cam=cam, path=path: render_radiance(
                    flat, cam, cwd=str(path.parent)
                ),
                5,
            )
        for method in methods:
            opts = Options(width=size, height=size, method=method)
            t, f = best_of(lambda sc=sc, opts=opts: encode_png(render_frame(sc, opts).display()), 5)
            tri = int(render_frame(sc, opts).stats["triangles"])
            if t_rad is not None:
                line = (
                    f"{path.name:16} {method:7} {t * 1e3:7.1f} ms ({tri:,} triangles); "
                    f"Radiance mgf2rad+oconv+rpict {t_rad * 1e3:6.1f} ms; ratio "
                    f"{t / t_rad:5.2f} (target <= 2)"
                )
            else:
                line = (
                    f"{path.name:16} {method:7} {t * 1e3:7.1f} ms for {tri:,} triangles "
                    "(target < 150 ms)"
                )
            print(line)
            notes.append(line)
    return notes


# ------------------------------------------------------------------ 3. media


def media(size: int, spp: int, rows: list[dict]) -> None:
    print(f"\n## 3. Media ({size}x{size}); {load()}")
    path = SCENES / "lit.mgf"
    base = path.read_text()
    for albedo, g in (("0", "0"), (".5", "0"), (".5", ".6"), (".9", "0")):
        fog = f"\nmpm air =\n  albedo {albedo}\n  kt .08\nmpm air\n"
        if g != "0":
            fog += f"phf h =\n  type Henyey-Greenstein\n  k {g}\nphf h\n"
        fog += "fullspace\nmpm\n"
        sc = load_scene(base + fog, str(path))
        t, f = best_of(
            lambda sc=sc: render_frame(sc, Options(width=size, height=size, quality=3)), 1
        )
        extra = ["-me", ".08", ".08", ".08", "-ma", albedo, albedo, albedo, "-mg", g, "-ms", ".05"]
        ref = render_radiance(
            flattened(str(path), base + fog),
            f.camera,
            cwd=str(SCENES),  # type: ignore[attr-defined]
            extra=extra,
            supersample=3,
        )
        surf = ref.image.sum(axis=-1) > 0
        err = rel_rmse(f.linear, ref.image, surf)  # type: ignore[attr-defined]
        rows.append(
            {
                "case": f"fullspace a={albedo} g={g}",
                "ref": "rpict -me",
                "ms": t * 1e3,
                "rmse": err,
                "noise": float("nan"),
            }
        )
        print(
            f"fullspace albedo {albedo} g {g}: {t * 1e3:7.0f} ms, rel. RMSE vs rpict "
            f"(surface pixels) {err:.3f}"
        )
    try:
        from mitsuba_ref import render_mitsuba
    except ImportError:
        print("mitsuba not installed: bounded and grid media not compared")
        return
    box = (SCENES / "mediabox.mgfe").read_text()
    cases = {
        "box HG g=.5": box,
        "box Schlick k=.7": box.replace("type Henyey-Greenstein\n  k .5", "type Schlick\n  k .7"),
        "box Schlick2": box.replace(
            "type Henyey-Greenstein\n  k .5", "type Schlick2\n  k .7\n  l -.4\n  r .6"
        ),
        "box isotropic, dense": box.replace("kt .6", "kt 3").replace(
            "type Henyey-Greenstein\n  k .5", "type Isotropic"
        ),
        "grid kt+albedo": box.replace(
            "  kt .6", "  kt .6\n  ktgridfile grid_kt.grd\n  albedogridfile grid_al.grd"
        ),
    }
    for name, text in cases.items():
        sc = load_scene(text, str(SCENES / "mediabox.mgfe"))
        # Quality 4: 4x4 subpixels where a pixel straddles an outline (Mitsuba's pixels
        # integrate their area), one sample elsewhere.
        t, f = best_of(
            lambda sc=sc: render_frame(sc, Options(width=size, height=size, quality=4)), 1
        )
        cam = f.camera  # type: ignore[attr-defined]
        t0 = time.perf_counter()
        m1 = render_mitsuba(sc, cam, spp, seed=1)
        t_mi = time.perf_counter() - t0
        m2 = render_mitsuba(sc, cam, spp, seed=2)
        ref = 0.5 * (m1 + m2)
        noise = float(np.sqrt(np.mean((m1 - m2) ** 2)) / 2 / np.mean(ref))  # of the average
        err = rel_rmse(f.linear, ref)  # type: ignore[attr-defined]
        rows.append({"case": name, "ref": "mitsuba", "ms": t * 1e3, "rmse": err, "noise": noise})
        print(
            f"{name:22}: ours {t * 1e3:7.0f} ms, Mitsuba {t_mi:6.1f} s/{spp} spp; rel. RMSE "
            f"{err:.3f} (Mitsuba's own noise {noise:.3f})"
        )


# ------------------------------------------------------------------ 4. stability


def stability() -> dict[str, dict[str, list[float]]]:
    import test_stability as st
    from renderkit import camera

    print("\n## 4. Stability: error against the exact caster as the tolerance tightens")
    cases = {
        "grazing": st.SOLIDS + camera((0, -6, 0.999), (0, 0, 0.999), (70, 70)),
        "eye inside sphere": st.SOLIDS + camera((-1.2, 0, 0), (1, 0, 0), (70, 70)),
        "eye on surface": st.SOLIDS + camera((-1.2, -1.0, 0), (-1.2, 5, 0), (70, 70)),
        "scale 1e-6": st.scaled(st.SOLIDS, 1e-6) + camera((0, -6e-6, 1e-6), (0, 0, 0), (50, 50)),
        "scale 1e6": st.scaled(st.SOLIDS, 1e6) + camera((0, -6e6, 1e6), (0, 0, 0), (50, 50)),
        "torus+cone": st.TORUS_CONE + camera((0.3, -5, 1), (0, 0, -0.3), (50, 50)),
    }
    out: dict[str, dict[str, list[float]]] = {}
    methods = ["raster"] + (["embree"] if embree_available() else [])
    for name, text in cases.items():
        sc = st.scene(text)
        exact = render_frame(sc, Options(method="analytic", width=64, height=64)).linear
        out[name] = {}
        for method in methods:
            errs = []
            for tol in st.TOLERANCES:
                img = render_frame(
                    sc, Options(width=64, height=64, tolerance_px=tol, method=method)
                ).linear
                assert np.all(np.isfinite(img))
                errs.append(float(np.abs(img - exact).mean() / max(exact.mean(), 1e-300)))
            out[name][method] = errs
            print(
                f"{name:18} {method:7} "
                + "  ".join(f"{e:.4f}" for e in errs)
                + f"   (tolerances {st.TOLERANCES})"
            )
    return out


# ------------------------------------------------------------------ charts, thumbnails


def charts(rows: list[dict], stab: dict[str, dict[str, list[float]]]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from test_stability import TOLERANCES

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for ax, scene in zip(axes, ("lit.mgf", "cornell.mgf"), strict=True):
        for method, marker in (("raster", "o"), ("embree", "s"), ("rpict", "*")):
            pts = [r for r in rows if r.get("scene") == scene and r["method"] == method]
            if not pts:
                continue
            ax.scatter(
                [p["ms"] for p in pts],
                [p["ssim"] for p in pts],
                marker=marker,
                s=80 if method == "rpict" else 30,
                label=method,
            )
            for p in pts:
                if method != "rpict":
                    ax.annotate(
                        f"{p['tol']:g}px q{p['q']}",
                        (p["ms"], p["ssim"]),
                        fontsize=6,
                        xytext=(3, 2),
                        textcoords="offset points",
                    )
        ax.axhline(0.95, color="grey", lw=0.8, ls="--")
        ax.set_xscale("log")
        ax.set_xlabel("time per image (ms, log)")
        ax.set_ylabel("SSIM vs 4x4-supersampled rpict -ab 0")
        ax.set_title(scene)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(DOCS / "render-quality.png", dpi=110)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    for name, per in stab.items():
        for method, errs in per.items():
            ax.plot(
                TOLERANCES,
                [max(e, 1e-6) for e in errs],
                "o-" if method == "raster" else "s--",
                label=f"{name} ({method})",
                lw=1,
            )
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.invert_xaxis()
    ax.set_xlabel("tessellation tolerance (px), tightening to the right")
    ax.set_ylabel("mean |error| / mean, vs exact caster")
    ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(DOCS / "render-stability.png", dpi=110)
    plt.close(fig)
    print("\ncharts: docs/render-quality.png, docs/render-stability.png")


def thumbnails() -> None:
    from mgfe_lsp.render.cli import main

    out = DOCS / "thumbs"
    out.mkdir(exist_ok=True)
    for scene, args in (
        ("cornell.mgf", []),
        ("primitives.mgf", []),
        ("haze.mgfe", []),
        ("cloud.mgfe", []),
        ("car.mgfe", ["--frames", "12", "--size", "160"]),
    ):
        target = out / (scene.split(".")[0] + (".gif" if "--frames" in args else ".png"))
        main(
            [
                str(CORPUS / scene),
                "-o",
                str(target),
                "--size",
                "160",
                "--quality",
                "2",
                "--no-progress",
                *args,
            ]
        )
    print("thumbnails: docs/thumbs/")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="128 px, fewer Mitsuba samples")
    ap.add_argument("--no-charts", action="store_true")
    args = ap.parse_args()
    size = 128 if args.quick else 256
    print(check_ssim_implementation())
    rows: list[dict] = []
    surfaces(size, rows)
    notes = preview_speed(256)
    media_rows: list[dict] = []
    media(64, 64 if args.quick else 256, media_rows)
    stab = stability()
    if not args.no_charts:
        charts(rows, stab)
        thumbnails()
    print(f"\n## Summary ({load()} at the end)")
    for scene in ("lit.mgf", "cornell.mgf"):
        best = [
            r
            for r in rows
            if r.get("scene") == scene
            and r["method"] != "rpict"
            and r["tol"] == 0.5
            and r["q"] == 1
        ]
        for r in best:
            print(f"{scene}: {r['method']} 0.5 px q1 SSIM {r['ssim']:.4f} in {r['ms']:.0f} ms")
    for n in notes:
        print(n)
    for r in media_rows:
        print(f"{r['case']}: rel. RMSE {r['rmse']:.3f} vs {r['ref']} (target <= 0.10)")


if __name__ == "__main__":
    main()
