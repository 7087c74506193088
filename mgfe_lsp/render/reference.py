"""Radiance as the reference renderer for surfaces and fullspace fog (benchmarks and tests).

The scene goes through our MGFE -> MGF flattener, then pyradiance's `mgf2rad`, `oconv` and
`rpict -ab 0` at exactly our camera's view and size; the picture is read back as linear RGB
in Radiance's units, the same units `render_frame` produces. Needs pyradiance (a dev
dependency); nothing here is imported by the preview path.
"""

from __future__ import annotations

import importlib.util
import os
import subprocess
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mgfe_lsp.render.camera import Camera


class RadianceUnavailable(RuntimeError):
    pass


def radiance_dir() -> Path | None:
    spec = importlib.util.find_spec("pyradiance")
    if spec is None or not spec.submodule_search_locations:
        return None
    pkg = Path(next(iter(spec.submodule_search_locations)))
    return pkg if (pkg / "bin" / "rpict").exists() else None


def _env() -> dict[str, str]:
    pkg = radiance_dir()
    if pkg is None:
        raise RadianceUnavailable("pyradiance is not installed")
    env = dict(os.environ)
    env["PATH"] = os.pathsep.join([str(pkg / "bin"), env.get("PATH", "")])
    env["RAYPATH"] = os.pathsep.join([".", str(pkg / "lib")])
    return env


@dataclass
class RadianceResult:
    image: np.ndarray  # (H, W, 3) linear radiance
    seconds: float  # mgf2rad + oconv + rpict wall time
    rpict_seconds: float


def run(
    cmd: list[str], env: dict[str, str], cwd: str, stdin: bytes | None = None, timeout: float = 600
) -> bytes:
    p = subprocess.run(
        cmd, input=stdin, capture_output=True, env=env, cwd=cwd, timeout=timeout, check=False
    )
    if p.returncode != 0:
        raise RuntimeError(f"{cmd[0]} failed ({p.returncode}): {p.stderr.decode()[:400]}")
    return p.stdout


def read_hdr(data: bytes, env: dict[str, str], cwd: str) -> np.ndarray:
    """A Radiance picture to (H, W, 3) float RGB."""
    info = run(["getinfo", "-d"], env, cwd, data).decode().split()
    # "-Y 256 +X 256" (standard orientation)
    h, w = int(info[-3]), int(info[-1])
    raw = run(["pvalue", "-h", "-H", "-df"], env, cwd, data)
    return np.frombuffer(raw, dtype=np.float32).reshape(h, w, 3).astype(np.float64)


def render_radiance(
    mgf_text: str,
    cam: Camera,
    *,
    cwd: str,
    extra: list[str] | None = None,
    rad_extra: str = "",
    supersample: int = 1,
) -> RadianceResult:
    """Render flattened MGF text with rpict -ab 0 at `cam`'s view (times whole pipeline).

    `extra`: more rpict options (media: -me/-ma/-mg); `rad_extra`: Radiance text appended
    to the scene; `supersample`: render s times larger and box-filter down (the reference).
    """
    env = _env()
    with tempfile.TemporaryDirectory() as tmp:
        src = os.path.join(tmp, "scene.mgf")
        Path(src).write_text(_for_mgf2rad(mgf_text, cwd, tmp))
        t0 = time.perf_counter()
        rad = run(["mgf2rad", src], env, tmp)
        # mgf2rad 6.0a defines the smoothing texture of faces with vertex normals as `Phong`
        # but names it `T-nor` where it uses it; oconv then stops. Use the defined name.
        if b"texfunc Phong" in rad:
            rad = rad.replace(b"\nT-nor ", b"\nPhong ")
        if rad_extra:
            rad += rad_extra.encode()
        radf = os.path.join(tmp, "scene.rad")
        Path(radf).write_bytes(rad)
        octf = os.path.join(tmp, "scene.oct")
        Path(octf).write_bytes(run(["oconv", radf], env, tmp))
        s = supersample
        t1 = time.perf_counter()
        view = cam.radiance_view().split()
        hdr = run(
            [
                "rpict",
                *view,
                "-x",
                str(cam.width * s),
                "-y",
                str(cam.height * s),
                "-pa",
                "0",
                "-ab",
                "0",
                "-ps",
                "1",
                "-pj",
                "0",
                *(extra or []),
                octf,
            ],
            env,
            tmp,
        )
        t2 = time.perf_counter()
        img = read_hdr(hdr, env, cwd)
    if s > 1:
        img = img.reshape(cam.height, s, cam.width, s, 3).mean(axis=(1, 3))
    return RadianceResult(img, t2 - t0, t2 - t1)


def _for_mgf2rad(text: str, cwd: str, tmp: str) -> str:
    """`ies` files copied into the temporary folder the scene is written to (ies2rad writes
    its output beside its input), their paths rewritten to the copies."""
    import shutil

    out = []
    copies = 0
    for line in text.splitlines():
        words = line.split()
        if words[:1] == ["ies"] and len(words) > 1:
            copies += 1
            name = f"lum{copies}.ies"
            shutil.copyfile(os.path.join(cwd, words[1]), os.path.join(tmp, name))
            words[1] = name
            line = " ".join(words)
        out.append(line)
    return "\n".join(out) + "\n"


def flattened(path: str, text: str | None = None) -> str:
    from mgfe_lsp.geometry.flatten import flatten
    from mgfe_lsp.semantics.checker import check_files
    from mgfe_lsp.workspace.loader import Loader, norm

    loader = Loader()
    if text is not None:
        loader.overlays[norm(path)] = text
    return flatten(check_files([path], loader=loader))


def ssim(a: np.ndarray, b: np.ndarray) -> float:
    """SSIM of two display images in [0, 1] (H, W, 3): 7x7 uniform windows, data range 1,
    sample covariance, averaged over channels, as scikit-image's defaults compute it."""
    c1, c2 = 0.01**2, 0.03**2
    win = 7
    pad = win // 2
    n = win * win
    cov_norm = n / (n - 1)

    def filt(x: np.ndarray) -> np.ndarray:
        # Box mean via cumulative sums, 'valid' region only (skimage crops the borders).
        c = np.cumsum(np.cumsum(x, axis=0), axis=1)
        c = np.pad(c, ((1, 0), (1, 0)))
        return np.asarray((c[win:, win:] - c[:-win, win:] - c[win:, :-win] + c[:-win, :-win]) / n)

    vals = []
    for ch in range(a.shape[2]):
        x, y = a[:, :, ch].astype(np.float64), b[:, :, ch].astype(np.float64)
        ux, uy = filt(x), filt(y)
        vx = cov_norm * (filt(x * x) - ux * ux)
        vy = cov_norm * (filt(y * y) - uy * uy)
        vxy = cov_norm * (filt(x * y) - ux * uy)
        s = ((2 * ux * uy + c1) * (2 * vxy + c2)) / ((ux * ux + uy * uy + c1) * (vx + vy + c2))
        vals.append(float(s.mean()))
    del pad
    return float(np.mean(vals))


def rel_rmse(test: np.ndarray, ref: np.ndarray, mask: np.ndarray | None = None) -> float:
    """RMS of the difference over the mean of the reference (linear values)."""
    d = test - ref
    if mask is not None:
        d, ref = d[mask], ref[mask]
    m = float(np.mean(ref))
    return float(np.sqrt(np.mean(d * d)) / m) if m > 0 else float("inf")
