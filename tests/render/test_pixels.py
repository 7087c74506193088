"""Real pixels: colours, silhouettes, the raster against the exact caster, cameras."""

from __future__ import annotations

import math

import numpy as np
import pytest
from renderkit import camera, coverage, render, scene

from mgfe_lsp.render.engine import Options, render_frame
from mgfe_lsp.render.rgb import LUMA, xy_to_rgb

SPHERE = """
m ball =
  c
    cxy .5 .35
  rd .6
v c =
  p 0 0 0
sph c 1
"""


def test_grey_is_neutral_and_luminance_is_kept():
    grey = xy_to_rgb((1 / 3, 1 / 3), 0.5)
    assert np.allclose(grey, 0.5)
    red = xy_to_rgb((0.5, 0.35), 0.6)
    assert red[0] > red[1] > 0 and math.isclose(float(LUMA @ red), 0.6, rel_tol=1e-9)


def test_known_sphere_centre_colour():
    # Headlight (no emitters): radiance rd/pi * (0.25 + 0.75 cos), cos = 1 at the centre.
    f = render(SPHERE + camera((0, -5, 0), (0, 0, 0)), width=65, height=65)
    centre = f.linear[32, 32]
    expected = xy_to_rgb((0.5, 0.35), 0.6) / math.pi
    assert np.allclose(centre, expected, rtol=2e-3), (centre, expected)
    # Exactly centre-on, the displayed pixel is the sRGB of that value at the exposure.
    disp = f.display()[32, 32].astype(float) / 255
    assert disp[0] > disp[1] > disp[2]


def test_sphere_under_a_lamp_matches_lambert():
    # A point on top of the sphere, straight under a small lamp: E = L A cos cos / d^2.
    lamp = """
m lamp =
  c
  ed 5000
v l1 =
  p -.05 -.05 4
v l2 =
  p -.05 .05 4
v l3 =
  p .05 .05 4
v l4 =
  p .05 -.05 4
f l1 l2 l3 l4
"""
    text = SPHERE + lamp + camera((0, 0, 3), (0, 0, 0), (10, 10), up="0 1 0")
    f = render(text, width=33, height=33)
    L = 5000 / (math.pi * 179)
    d = 3.0
    area = 0.01
    e = L * area / (d * d + area / math.pi)
    expected = xy_to_rgb((0.5, 0.35), 0.6) / math.pi * e
    assert np.allclose(f.linear[16, 16], expected, rtol=0.02), (f.linear[16, 16], expected)


PRIMS = """
m white =
  c
  rd .7
v a =
  p -2 0 0
sph a .8
v b0 =
  p 0 0 -.8
v b1 =
  p 0 0 .8
cyl b0 .5 b1
v t =
  p 2.2 0 0
  n 0 -1 .3
torus t .3 .8
v k0 =
  p 0 0 1.2
v k1 =
  p 0 0 2.2
cone k0 .6 k1 0
v r =
  p 0 0 -1.5
  n 0 -1 .5
ring r .4 1
v lo =
  p -2.8 -.5 -2.4
v hi =
  p 2.8 .5 -2.0
rectprism lo hi
"""


def test_silhouette_within_one_percent_of_analytic():
    # A generic view: no silhouette edge runs along a pixel column.
    text = PRIMS + camera((0.37, -9, 0.41), (0, 0, 0), (45, 45))
    sc = scene(text)
    ana = coverage(render_frame(sc, Options(method="analytic", width=96, height=96)))
    assert ana.sum() > 1500
    errors = []
    for tol in (1.0, 0.5, 0.25, 0.1):
        ras = coverage(render_frame(sc, Options(width=96, height=96, tolerance_px=tol)))
        errors.append(abs(int(ras.sum()) - int(ana.sum())) / ana.sum())
        # Pixel by pixel, only silhouette pixels may differ.
        assert (ras != ana).sum() <= 0.04 * ana.sum()
    assert errors[1] <= 0.01  # the default half pixel
    assert errors[3] <= errors[0] and errors[3] <= 0.005  # converges as the tolerance tightens


def test_raster_and_analytic_agree_on_shading():
    text = PRIMS + camera((1, -8, 2), (0, 0, 0), (50, 50))
    sc = scene(text)
    ras = render_frame(sc, Options(method="raster", width=80, height=80))
    ana = render_frame(sc, Options(method="analytic", width=80, height=80))
    both = coverage(ras) & coverage(ana)
    diff = np.abs(ras.linear[both] - ana.linear[both]).max(axis=-1)
    scale = ana.linear[both].max()
    # Analytic normals on the raster path: away from silhouettes the shading is the same.
    assert np.median(diff) <= 1e-3 * scale
    assert np.mean(diff <= 0.02 * scale) >= 0.97


ROOM = """
m wall =
  c
  rd .6
m lamp =
  c
  ed 2000
v r0 =
  p -5 -5 -5
v r1 =
  p 5 5 5
m wall
xf -s -1
rectprism r0 r1
xf
v l0 =
  p -1 -1 4.9
v l1 =
  p 1 -1 4.9
v l2 =
  p 1 1 4.9
v l3 =
  p -1 1 4.9
m lamp
f l3 l2 l1 l0
"""


@pytest.mark.parametrize(
    "eye,center",
    [((0, 0, 0), (1, 0.3, -0.5)), ((4.9, 4.9, -4.9), (0, 0, 0)), ((0, 0, -5), (0, 1, 0))],
)
def test_camera_inside_a_room_or_on_its_wall(eye, center):
    f = render(ROOM + camera(eye, center, (90, 70)), width=64, height=48)
    assert np.all(np.isfinite(f.linear))
    assert f.linear.shape == (48, 64, 3)
    assert coverage(f).mean() > 0.4  # the room is all around: most pixels see a wall


def test_camera_inside_a_solid_sees_its_inside():
    text = SPHERE + camera((0, 0, 0), (1, 0, 0), (60, 60))
    f = render(text, width=32, height=32)
    assert np.all(np.isfinite(f.linear)) and coverage(f).all()


def test_fitted_camera_frames_the_scene():
    f = render(PRIMS, width=64, height=64)
    cov = coverage(f)
    rows, cols = np.nonzero(cov)
    assert cov.sum() > 300
    # Nothing touches the border: the fit keeps a margin.
    assert rows.min() > 0 and cols.min() > 0 and rows.max() < 63 and cols.max() < 63


def test_one_sided_faces_are_invisible_from_behind():
    face = """
m one =
  sides 1
  c
  rd .5
v a =
  p -1 -1 0
v b =
  p 1 -1 0
v c =
  p 1 1 0
v d =
  p -1 1 0
f a b c d
"""
    above = render(face + camera((0, 0, 3), (0, 0, 0), up="0 1 0"), width=16, height=16)
    below = render(face + camera((0, 0, -3), (0, 0, 0), up="0 1 0"), width=16, height=16)
    assert coverage(above).sum() > 50 and coverage(below).sum() == 0
    both = render(
        face.replace("sides 1", "sides 2") + camera((0, 0, -3), (0, 0, 0), up="0 1 0"),
        width=16,
        height=16,
    )
    assert coverage(both).sum() > 50


def test_named_camera_and_errors():
    from mgfe_lsp.render.engine import RenderError

    text = (
        SPHERE
        + camera((0, -5, 0), (0, 0, 0))
        + camera((5, 0, 0), (0, 0, 0)).replace("view1", "side")
    )
    sc = scene(text)
    f = render_frame(sc, Options(camera="side", width=16, height=16))
    assert f.camera.name == "side" and np.allclose(f.camera.eye, (5, 0, 0))
    assert render_frame(sc, Options(width=16, height=16)).camera.name == "view1"
    with pytest.raises(RenderError, match="no camera `nope`"):
        render_frame(sc, Options(camera="nope", width=16, height=16))


def test_embree_and_raster_see_the_same_surfaces():
    from mgfe_lsp.render.embree import EmbreeCaster, available
    from mgfe_lsp.render.engine import choose_camera
    from mgfe_lsp.render.scene import build_mesh
    from mgfe_lsp.render.shade import raster_hits

    if not available():
        pytest.skip("embreex is not installed (optional extra `embree`)")
    sc = scene(PRIMS + camera((1, -8, 2), (0, 0, 0), (50, 50)))
    cam = choose_camera(sc, None, 96, 96).with_near(1e-6)
    mesh = build_mesh(sc, cam, 0.5)
    a = raster_hits(sc, mesh, cam)
    b = EmbreeCaster(sc, mesh).primary(cam)
    ia = np.full(96 * 96, -1)
    ib = np.full(96 * 96, -1)
    ia[a.pixel], ib[b.pixel] = a.item, b.item
    assert (ia != ib).sum() <= 3  # ties on shared edges only
    common = np.intersect1d(a.pixel, b.pixel)
    da = dict(zip(a.pixel, a.distance, strict=True))
    db = dict(zip(b.pixel, b.distance, strict=True))
    assert max(abs(da[p] - db[p]) / da[p] for p in common) < 1e-6


def test_supersampling_only_at_edges_matches_full_supersampling():
    """Quality s shades all s x s subpixels only where a pixel's subpixels see different
    items or media outlines; elsewhere the centre sample stands for the pixel. On a lit ball
    the result matches shading every subpixel, for a fraction of the shading."""
    text = SPHERE + camera((0, -5, 0), (0, 0, 0), (30, 30))
    sc = scene(text)
    adaptive = render_frame(sc, Options(width=40, height=40, quality=4, method="raster"))
    full = render_frame(sc, Options(width=160, height=160, quality=1, method="raster"))
    boxed = full.linear.reshape(40, 4, 40, 4, 3).mean(axis=(1, 3))
    edge = (boxed.sum(axis=-1) > 0) & (boxed.sum(axis=-1) < 0.99 * boxed.max(axis=(0, 1)).sum())
    err = np.abs(adaptive.linear - boxed)
    assert err.max() < 0.05 * boxed.max()  # half-pixel accuracy inside: 1/8 px off centre
    # Silhouette coverage (the edge pixels' mean) as the full supersampling gives it.
    assert adaptive.linear[edge].sum() == pytest.approx(boxed[edge].sum(), rel=0.02)
    assert adaptive.stats["shaded_subpixels"] < 0.3


def test_media_outlines_are_edges():
    box = """
mpm smoke =
  kt 2
  albedo 0
mpm smoke
v a =
  p -1 -1 -1
v b =
  p 1 1 1
rectprism a b
mpm
m white =
  c
  rd .8
v f1 =
  p -5 5 -5
v f2 =
  p 5 5 -5
v f3 =
  p 5 5 5
v f4 =
  p -5 5 5
f f1 f2 f3 f4
"""
    sc = scene(box + camera((0.3, -6, 0.2), (0, 0, 0), (40, 40)))
    adaptive = render_frame(sc, Options(width=32, height=32, quality=3, method="raster"))
    full = render_frame(sc, Options(width=96, height=96, quality=1, method="raster"))
    boxed = full.linear.reshape(32, 3, 32, 3, 3).mean(axis=(1, 3))
    assert boxed[16, 16].sum() < 0.1 * boxed[2, 2].sum()  # the medium darkens its middle
    rel = np.abs(adaptive.linear - boxed).mean() / boxed.mean()
    assert rel < 0.01, rel
    assert adaptive.stats["shaded_subpixels"] < 0.5


def test_shadow_edges_are_refined_like_full_supersampling():
    """Inside one surface, pixels where the shaded image bends sharply (a shadow's edge) get
    all their subpixels too: the lit scene at quality 3 matches shading every subpixel."""
    from renderkit import SCENES

    sc = scene((SCENES / "lit.mgf").read_text(), "lit.mgf")
    fast = render_frame(sc, Options(width=48, height=48, quality=3, method="raster"))
    full = render_frame(
        sc, Options(width=48, height=48, quality=3, method="raster", adaptive=False)
    )
    assert fast.stats["refined_pixels"] > 20  # the shadows' outlines
    assert fast.stats["shaded_subpixels"] < 0.6 * full.stats["shaded_subpixels"]
    err = np.abs(fast.linear - full.linear).mean() / full.linear.mean()
    assert err < 0.01, err
