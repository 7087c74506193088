"""Against Radiance (pyradiance, a dev dependency): our MGFE -> MGF flattener, mgf2rad,
oconv and rpict -ab 0 at exactly our view, compared at one fixed exposure."""

from __future__ import annotations

import numpy as np
import pytest
from renderkit import SCENES

from mgfe_lsp.render import rgb
from mgfe_lsp.render.engine import Options, render_frame
from mgfe_lsp.render.reference import flattened, radiance_dir, render_radiance, ssim
from mgfe_lsp.render.scene import load_scene

pytestmark = pytest.mark.skipif(radiance_dir() is None, reason="pyradiance is not installed")


def _compare(path: str, extra: list[str] | None = None, text_extra: str = "", q: int = 1):  # type: ignore[no-untyped-def]
    text = open(path).read() + text_extra
    sc = load_scene(text, path)
    ours = render_frame(sc, Options(width=96, height=96, method="raster", quality=q))
    ref = render_radiance(
        flattened(path, text), ours.camera, cwd=str(SCENES), extra=extra, supersample=q
    )
    e = rgb.auto_exposure(ref.image)
    a = rgb.to_display(ours.linear, e) / 255.0
    b = rgb.to_display(ref.image, e) / 255.0
    return ours, ref, ssim(a, b)


def test_lit_scene_matches_rpict():
    ours, ref, s = _compare(str(SCENES / "lit.mgf"))
    assert s >= 0.95, s
    # Same units: the mean radiance agrees closely (shadow-map edges differ a little).
    assert abs(ours.linear.mean() / ref.image.mean() - 1) < 0.05


def _fog(albedo: str) -> tuple[np.ndarray, np.ndarray]:
    path = str(SCENES / "lit.mgf")
    fog = f"\nmpm air =\n  albedo {albedo}\n  kt .08\nmpm air\nfullspace\nmpm\n"
    opts = ["-me", ".08", ".08", ".08", "-ma", albedo, albedo, albedo, "-mg", "0", "-ms", ".05"]
    ours, ref, _ = _compare(path, opts, fog)
    return ours.linear, ref.image


def test_fullspace_fog_matches_rpict_me():
    clear_o, clear_r, _ = (lambda t: (t[0].linear, t[1].image, t[2]))(
        _compare(str(SCENES / "lit.mgf"))
    )
    fog_o, fog_r = _fog("0")
    # Transmittance (fog over clear) where both are well lit, away from shadow edges;
    # Radiance's pictures are RGBE (about 1 % steps), which bounds how close this can get.
    lit = (clear_o[..., 1] > 0.2 * clear_o[..., 1].max()) & (
        clear_r[..., 1] > 0.2 * clear_r[..., 1].max()
    )
    a = fog_o[lit] / clear_o[lit]
    b = fog_r[lit] / clear_r[lit]
    dev = np.abs(a / np.where(b > 0, b, np.inf) - 1)
    assert lit.sum() > 200
    assert np.median(dev) < 0.03 and np.percentile(dev, 90) < 0.10
    # What the albedo adds (albedo .5 minus albedo 0) on surface pixels: light on its way to
    # a surface loses only the absorbed part, and the fog adds no glow of the sources, as in
    # Radiance's global medium.
    sc_o, sc_r = _fog(".5")
    surf = clear_r.sum(axis=-1) > 0
    ratio = (sc_o - fog_o)[surf].mean() / (sc_r - fog_r)[surf].mean()
    assert 0.9 < ratio < 1.1, ratio
