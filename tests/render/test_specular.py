"""One bounce of specular light: mirrors, metals and glass (real pixels)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from renderkit import camera, render, scene

from mgfe_lsp.render.embree import available as embree_available
from mgfe_lsp.render.engine import Options, render_frame
from mgfe_lsp.render.rgb import xy_to_rgb
from mgfe_lsp.render.scene import build_mesh
from mgfe_lsp.render.specular import fresnel, nearest_triangles

METHODS = ["raster", "analytic"] + (["embree"] if embree_available() else [])

# A red ball above a floor that is a perfect mirror (or a gold-tinted metal), seen from the
# side and a little above, so the ball's reflection shows in the floor below it.
MIRROR = """
m ball =
  c
    cxy .6 .33
  rd .6
v c =
  p 0 0 1.5
sph c 1
m floor =
  c
    cxy {xy}
  rs {rs} {rough}
v f1 =
  p -20 -20 0
v f2 =
  p 20 -20 0
v f3 =
  p 20 20 0
v f4 =
  p -20 20 0
f f1 f2 f3 f4
"""


def _mirror(rs: str = "1", rough: str = "0", xy: str = ".3333 .3333") -> str:
    return MIRROR.format(rs=rs, rough=rough, xy=xy) + camera((0, -8, 1.5), (0, 0, 0.2), (50, 50))


@pytest.mark.parametrize("method", METHODS)
def test_mirror_floor_reflects_the_ball(method):
    f = render(_mirror(), width=64, height=64, method=method)
    img = f.linear
    top = img[:32][img[:32].sum(axis=-1) > 0]  # the ball itself (headlight)
    bottom = img[40:][img[40:].sum(axis=-1) > 0]  # the floor: only the ball's reflection
    assert len(top) and len(bottom)
    # The reflection of a red ball is red, and as bright as the ball (rs 1, no Fresnel).
    assert np.all(bottom[:, 0] >= bottom[:, 1])
    assert bottom[:, 0].max() == pytest.approx(top[:, 0].max(), rel=0.15)


def test_mirror_reflection_is_the_ball_seen_from_the_mirrored_eye():
    """A flat mirror shows what a camera mirrored in its plane sees: the floor's pixels
    equal those of the ball rendered from the eye below the floor (flipped)."""
    f = render(_mirror(), width=48, height=48, method="raster")
    ball = MIRROR.split("m floor")[0]
    text = ball + camera((0, -8, -1.5), (0, 0, -0.2), (50, 50), up="0 0 -1")
    g = render(text, width=48, height=48, method="raster")
    # Rows match and columns flip (a reflected camera is left-handed); the headlight shades
    # by the ray direction, the same for the reflected rays and the mirrored camera's.
    seen = f.linear[28:].sum(axis=-1) > 0
    ref = g.linear[28:, ::-1]
    both = seen & (ref.sum(axis=-1) > 0)
    assert both.sum() > 20
    err = np.abs(f.linear[28:][both] - ref[both]).mean() / ref[both].mean()
    assert err < 0.1, err


def test_metal_tints_its_reflection():
    f = render(_mirror(rs=".8", rough=".05", xy=".45 .41"), width=48, height=48)
    grey = render(_mirror(rs=".8", rough=".05"), width=48, height=48)
    floor = f.linear[36:].sum(axis=-1) > 0
    tint = f.linear[36:][floor].sum(axis=0) / grey.linear[36:][floor].sum(axis=0)
    gold = xy_to_rgb((0.45, 0.41))
    assert np.allclose(tint / tint[1], gold / gold[1], rtol=0.02)


def test_rough_weak_specular_traces_no_ray():
    # Below rpict's specular threshold a rough surface shows only highlights of lights.
    f = render(_mirror(rs=".05", rough=".05"), width=32, height=32)
    assert f.linear[24:].sum() == 0 and "specular_rays" not in f.stats


def test_fresnel_reflectance():
    assert fresnel(np.array([1.0]), 1.5)[0] == pytest.approx(0.04, abs=1e-12)
    assert fresnel(np.array([0.0]), 1.5)[0] == pytest.approx(1.0)
    c = np.linspace(0.01, 1, 50)
    assert np.all(np.diff(fresnel(c, 1.52)) < 0)  # falls towards normal incidence


GLASS = """
m env =
  c
    cxy .3 .6
  rd .5
  sides 2
v b1 =
  p -10 10 -10
v b2 =
  p 10 10 -10
v b3 =
  p 10 10 10
v b4 =
  p -10 10 10
f b1 b2 b3 b4
m glass =
  sides {sides}
  c
  rs .04 0
  ts .9 0
  ir 1.5 0
v c =
  p 0 0 0
sph c 1
"""


def test_solid_glass_reflects_by_fresnel_and_absorbs_along_its_chord():
    """One-sided glass is a solid whose ts is that of a 5 mm pane: through a 2 m ball the
    green wall behind is gone (0.94^400), and the centre shows only the Fresnel reflection
    (4 %) of what faces it, here nothing (the scene is dark behind the eye)."""
    text = GLASS.format(sides=1) + camera((0, -5, 0), (0, 0, 0), (30, 30))
    f = render(text, width=33, height=33, method="raster")
    wall = f.linear[2, 2]
    assert wall[1] > 0
    assert f.linear[16, 16].sum() < 1e-6 * wall.sum()
    # Two-sided glass is a pane: it transmits its ts straight through.
    view = camera((0, -5, 0), (0, 0, 0), (30, 30))
    g = render(GLASS.format(sides=2) + view, width=33, height=33)
    bare = render(GLASS.format(sides=2).split("m glass")[0] + view, width=33, height=33)
    through = g.linear[16, 16] / bare.linear[16, 16]
    assert through[1] == pytest.approx(0.9, rel=1e-6)


@pytest.mark.skipif(not embree_available(), reason="embreex is not installed")
def test_numpy_secondary_rays_agree_with_embree():
    from mgfe_lsp.render.embree import EmbreeCaster

    sc = scene(_mirror())
    cam = render_frame(sc, Options(width=16, height=16)).camera
    mesh = build_mesh(sc, cam, 0.5)
    rng = np.random.default_rng(3)
    o = rng.uniform(-3, 3, (500, 3)) + [0, 0, 2]
    d = rng.normal(size=(500, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    skip = np.full(500, -1)
    found = nearest_triangles(mesh, o, d, skip, 1e-9)
    assert found is not None
    tri, t = found
    etri, et = EmbreeCaster(sc, mesh).nearest_any(o, d, 1e-9)
    hit = (tri >= 0) & (etri >= 0)
    assert np.mean((tri >= 0) == (etri >= 0)) > 0.99
    assert np.allclose(t[hit], et[hit], rtol=1e-4)
    assert math.isfinite(float(t[hit].sum()))
