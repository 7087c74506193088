"""One small comparison with Mitsuba 3 (a dev dependency): a bounded HG medium under a lamp,
against volpath limited to single scattering. The benchmark runs the larger set."""

from __future__ import annotations

import numpy as np
import pytest
from renderkit import SCENES

from mgfe_lsp.render.engine import Options, render_frame
from mgfe_lsp.render.scene import load_scene

mitsuba_ref = pytest.importorskip("mitsuba_ref")


@pytest.mark.skipif(not mitsuba_ref.mitsuba_available(), reason="mitsuba is not installed")
def test_bounded_medium_matches_mitsuba_single_scattering():
    path = SCENES / "mediabox.mgfe"
    sc = load_scene(None, str(path))
    # 4x4 samples per pixel: Mitsuba integrates over each pixel, so edges must match too.
    ours = render_frame(sc, Options(width=32, height=32, quality=4, method="raster"))
    a = mitsuba_ref.render_mitsuba(sc, ours.camera, 64, seed=1)
    b = mitsuba_ref.render_mitsuba(sc, ours.camera, 64, seed=2)
    ref = 0.5 * (a + b)
    noise = np.sqrt(np.mean((a - b) ** 2)) / 2  # RMS noise of the averaged reference
    err = np.sqrt(np.mean((ours.linear - ref) ** 2))
    assert abs(ours.linear.mean() / ref.mean() - 1) < 0.08
    # Our error is the reference's own noise plus a small model difference.
    assert err <= 1.5 * noise + 0.06 * ref.mean(), (err, noise, ref.mean())
