"""Where methods fail: finite pixels everywhere, and convergence to the exact caster as the
tessellation tolerance tightens (docs/render.md charts these errors per method)."""

from __future__ import annotations

import numpy as np
import pytest
from renderkit import camera, coverage, render, scene

from mgfe_lsp.render.engine import Options, render_frame

TOLERANCES = (2.0, 1.0, 0.5, 0.25)

SOLIDS = """
m white =
  c
  rd .7
v a =
  p -1.2 0 0
sph a 1
v b0 =
  p 1.3 0 -1
v b1 =
  p 1.3 0 1
cyl b0 .6 b1
"""


def errors(text: str, size: int = 64) -> list[float]:
    """Mean absolute difference of the raster image from the exact one, per tolerance,
    relative to the exact image's mean (both in linear radiance)."""
    sc = scene(text)
    exact = render_frame(sc, Options(method="analytic", width=size, height=size)).linear
    out = []
    for tol in TOLERANCES:
        img = render_frame(sc, Options(width=size, height=size, tolerance_px=tol)).linear
        assert np.all(np.isfinite(img))
        out.append(float(np.abs(img - exact).mean() / max(exact.mean(), 1e-300)))
    return out


def converges(errs: list[float], floor: float = 0.01) -> bool:
    return errs[-1] <= max(errs[0], floor) and errs[-1] <= 0.05


def scaled(text: str, s: float) -> str:
    return f"xf -s {s:g}\n{text}xf\n"


@pytest.mark.parametrize(
    "eye,center",
    [
        ((0, -6, 0.999), (0, 0, 0.999)),  # grazing the sphere's top and the cylinder's end
        ((-1.2, 0, 0), (1, 0, 0)),  # inside the sphere
        ((-1.2, -1.0, 0), (-1.2, 5, 0)),  # exactly on the sphere's surface
        ((1.3, -0.6, 0.3), (1.3, 5, 0.3)),  # on the cylinder's wall
    ],
)
def test_grazing_and_cameras_inside_or_on_surfaces(eye, center):
    errs = errors(SOLIDS + camera(eye, center, (70, 70)))
    assert converges(errs), errs


def test_grazing_plane():
    plane = """
m g =
  c
  rd .5
v p1 =
  p -10 -10 0
v p2 =
  p 10 -10 0
v p3 =
  p 10 10 0
v p4 =
  p -10 10 0
f p1 p2 p3 p4
"""
    # Half a degree above the plane: it covers a few rows just under the horizon.
    f = render(plane + camera((0, -20, 0.2), (0, 0, 0.2), (40, 40)), width=64, height=64)
    assert np.all(np.isfinite(f.linear)) and coverage(f).any()
    # Exactly in the plane: an edge-on face covers nothing, and nothing blows up.
    f = render(plane + camera((0, -20, 0), (0, 0, 0), (40, 40)), width=64, height=64)
    assert np.all(np.isfinite(f.linear)) and coverage(f).sum() <= 64


@pytest.mark.parametrize("s", [1e-6, 1e-3, 1.0, 1e3, 1e6])
def test_scenes_from_micrometres_to_megametres(s):
    view = camera((0, -6 * s, 1 * s), (0, 0, 0), (50, 50))
    errs = errors(scaled(SOLIDS, s) + view)
    assert converges(errs), errs
    ref = errors(SOLIDS + camera((0, -6, 1), (0, 0, 0), (50, 50)))
    # The same picture at every scale (float64 all the way).
    assert np.allclose(errs, ref, rtol=1e-3, atol=1e-6)


def test_far_from_the_origin():
    far = "xf -t 1e6 -2e6 5e5\n" + SOLIDS + "xf\n"
    view = camera((1e6, -2e6 - 6, 5e5 + 1), (1e6, -2e6, 5e5), (50, 50))
    errs = errors(far + view)
    assert converges(errs), errs


def test_degenerate_and_sliver_triangles():
    text = """
m w =
  c
  rd .6
v a =
  p 0 0 0
v b =
  p 1 0 0
v c =
  p 2 0 0
v d =
  p 1 1e-9 0
v e =
  p 0 1 0
v f =
  p 5 1e-7 0
# a face with a collinear vertex, a sliver 1e-9 high and one 5 long and 1e-7 high
f a b c e
f a c d
f a f e
"""
    for view in (
        camera((1, 0.5, 4), (1, 0.5, 0), (60, 60), up="0 1 0"),
        camera((1, -4, 0), (1, 0, 0), (60, 60)),
    ):
        f = render(text + view, width=48, height=48)
        assert np.all(np.isfinite(f.linear))
    exact = render_frame(
        scene(text + camera((1, 0.5, 4), (1, 0.5, 0), (60, 60), up="0 1 0")),
        Options(method="analytic", width=48, height=48),
    )
    ras = render(text + camera((1, 0.5, 4), (1, 0.5, 0), (60, 60), up="0 1 0"), width=48, height=48)
    assert (coverage(ras) != coverage(exact)).sum() <= 48  # slivers cover at most a line


TORUS_CONE = """
m w =
  c
  rd .6
v t =
  p 0 0 0
  n .2 -1 .4
torus t .2 1
v k0 =
  p 0 0 -1.5
v k1 =
  p 0 0 -.5
cone k0 .8 k1 .1
"""


def test_torus_and_cone_converge():
    errs = errors(TORUS_CONE + camera((0.3, -5, 1), (0, 0, -0.3), (50, 50)))
    assert converges(errs), errs
