"""Media against Beer-Lambert and the phase functions' moments; animation channels."""

from __future__ import annotations

import math

import numpy as np
import pytest
from renderkit import camera, coverage, render, scene

from mgfe_lsp.render.animate import eval_nurbs, eval_pcurve, frame_transforms
from mgfe_lsp.render.engine import Options, render_frame
from mgfe_lsp.render.media import (
    AMBIENT,
    mean_cosine_schlick,
    phase_hg,
    phase_schlick,
    sample_hg,
    sample_schlick,
)

WALL = """
m wall =
  c
  rd .8
v w1 =
  p -3 2 -3
v w2 =
  p 3 2 -3
v w3 =
  p 3 2 3
v w4 =
  p -3 2 3
f w1 w2 w3 w4
"""


def slab(kt: float, albedo: float = 0.0, phf: str = "") -> str:
    return f"""
mpm fog =
  albedo {albedo}
  kt {kt}
{phf}
v s0 =
  p -2 -1 -2
v s1 =
  p 2 1 2
mpm fog
rectprism s0 s1
mpm
"""


VIEW = camera((0, -6, 0), (0, 0, 0), (30, 30))


@pytest.mark.parametrize("kt", [1e-12, 0.05, 0.5, 3.0, 1e6])
def test_bounded_medium_darkens_as_beer_lambert_says(kt):
    clear = render(WALL + VIEW, width=25, height=25)
    foggy = render(WALL + slab(kt) + VIEW, width=25, height=25)
    # The central ray crosses the 2-unit slab along y.
    ratio = foggy.linear[12, 12] / clear.linear[12, 12]
    assert np.all(np.isfinite(foggy.linear))
    assert np.allclose(ratio, math.exp(-kt * 2.0), rtol=1e-9, atol=1e-300)


def test_fullspace_fog_is_closed_form():
    clear = render(WALL + VIEW, width=17, height=17)
    fog = "mpm air =\n  albedo 0\n  kt .2\nmpm air\nfullspace\nmpm\n"
    foggy = render(WALL + fog + VIEW, width=17, height=17)
    ratio = foggy.linear / np.maximum(clear.linear, 1e-300)
    d = 8.0 / foggy.camera.directions()[:, :, 1]  # eye to wall along each ray
    assert np.allclose(ratio[..., 0], np.exp(-0.2 * d), rtol=1e-9)


def test_albedo_one_scatters_at_most_the_ambient_light():
    clear = render(WALL + VIEW, width=17, height=17)
    for kt in (0.1, 1.0, 1e4):
        f = render(WALL + slab(kt, albedo=1.0) + VIEW, width=17, height=17)
        t = math.exp(-2 * kt)
        expect = clear.linear[8, 8] * t + AMBIENT * (1 - t)
        assert np.allclose(f.linear[8, 8], expect, rtol=1e-6)
        assert np.all(f.linear <= max(clear.linear.max(), AMBIENT) * (1 + 1e-9))


LAMP = """
m lamp =
  c
  ed 20000
v l1 =
  p -.02 -.02 6
v l2 =
  p -.02 .02 6
v l3 =
  p .02 .02 6
v l4 =
  p .02 -.02 6
f l1 l2 l3 l4
m floor =
  c
  rd .5
v f1 =
  p -5 -5 0
v f2 =
  p 5 -5 0
v f3 =
  p 5 5 0
v f4 =
  p -5 5 0
f f1 f2 f3 f4
"""


def test_light_through_a_medium_follows_beer_lambert():
    # A layer between the lamp and the floor; the eye looks past it from the side.
    layer = """
mpm dark =
  albedo 0
  kt .7
v m0 =
  p -1 -1 3
v m1 =
  p 1 1 4.5
mpm dark
rectprism m0 m1
mpm
"""
    view = camera((0, -8, 1), (0, 0, 0), (20, 20))
    clear = render(LAMP + view, width=41, height=41)
    shaded = render(LAMP + layer + view, width=41, height=41)
    centre = clear.linear[20, 20]
    assert centre.sum() > 0
    assert np.allclose(shaded.linear[20, 20] / centre, math.exp(-0.7 * 1.5), rtol=1e-3)


def test_single_scattering_depends_on_the_phase_function():
    # Light from behind the slab: forward scattering sends more of it to the eye.
    behind = """
m lamp =
  c
  ed 5000
v b1 =
  p -.5 5 -.5
v b2 =
  p .5 5 -.5
v b3 =
  p .5 5 .5
v b4 =
  p -.5 5 .5
f b1 b2 b3 b4
"""
    iso = render(behind + slab(0.3, 0.9) + VIEW, width=16, height=16)
    fwd = render(
        behind + slab(0.3, 0.9, "phf p =\n  type Henyey-Greenstein\n  k .8\nphf p") + VIEW,
        width=16,
        height=16,
    )
    back = render(
        behind + slab(0.3, 0.9, "phf p =\n  type Schlick\n  k -.8\nphf p") + VIEW,
        width=16,
        height=16,
    )
    c = (8, 8)
    assert fwd.linear[c].sum() > iso.linear[c].sum() > back.linear[c].sum() > 0


@pytest.mark.parametrize("g", [-0.9, -0.3, 0.0, 0.5, 0.95, 0.9999])
def test_hg_sampled_mean_is_g(g):
    u = (np.arange(200_000) + 0.5) / 200_000
    c = sample_hg(g, u)
    assert np.all(np.abs(c) <= 1 + 1e-12)
    assert abs(c.mean() - g) < 2e-3


@pytest.mark.parametrize("k", [-0.9999, -0.7, -0.2, 0.3, 0.8963, 0.9999])
def test_schlick_sampled_mean_matches_its_analytic_mean_cosine(k):
    u = (np.arange(200_000) + 0.5) / 200_000
    c = sample_schlick(k, u)
    assert np.all(np.abs(c) <= 1 + 1e-12)
    assert abs(c.mean() - mean_cosine_schlick(k)) < 2e-3
    # Schlick with k(g) = 1.55g - 0.55g^3 is not HG: g = 0.7 gives a mean cosine of 0.76.
    if k == 0.8963:
        assert abs(mean_cosine_schlick(k) - 0.7601) < 1e-3


@pytest.mark.parametrize(
    "p",
    [
        lambda c: phase_hg(c, 0.7),
        lambda c: phase_hg(c, -0.99),
        lambda c: phase_schlick(c, 0.9),
        lambda c: phase_schlick(c, -0.99),
    ],
)
def test_phase_functions_are_normalised(p):
    # Integral over the sphere = 2 pi * integral over cos; fine midpoint rule in cos.
    n = 2_000_000
    c = -1 + (np.arange(n) + 0.5) * (2 / n)
    assert abs(2 * math.pi * p(c).sum() * (2 / n) - 1) < 1e-3


@pytest.mark.parametrize(
    "phf",
    [
        "type Henyey-Greenstein\n  k .99999",
        "type Henyey-Greenstein\n  k -.99999",
        "type Schlick\n  k .99999",
        "type Schlick\n  k -.99999",
        "type Schlick2\n  k .9999\n  l -.9999\n  r .5",
    ],
)
def test_extreme_lobes_render_finite(phf):
    text = LAMP + slab(0.5, 1.0, "phf p =\n  " + phf + "\nphf p") + camera((0, -8, 1), (0, 0, 0))
    f = render(text, width=24, height=24)
    assert np.all(np.isfinite(f.linear)) and f.linear.max() > 0


def test_grid_medium_modulates_extinction(tmp_path):
    grid = tmp_path / "g.grd"
    grid.write_text("2 1 1\n0 4\n")  # left half clear, right half dense
    text = (
        WALL
        + f"""
mpm fog =
  albedo 0
  kt 1
  ktgridfile {grid.name}
v s0 =
  p -2 -1 -2
v s1 =
  p 2 1 2
mpm fog
rectprism s0 s1
mpm
"""
        + VIEW
    )
    # The scene lives in tmp_path for the grid file to resolve.
    from mgfe_lsp.render.scene import load_scene

    sc = load_scene(text, str(tmp_path / "g.mgfe"))
    clear = render(WALL + VIEW, width=33, height=33)
    f = render_frame(sc, Options(width=33, height=33))
    left = f.linear[16, 10] / clear.linear[16, 10]
    right = f.linear[16, 22] / clear.linear[16, 22]
    length = 2.0 / f.camera.directions()[16, 22, 1]  # through the slab along that ray
    assert np.allclose(left, 1.0) and np.allclose(right, math.exp(-4 * length), rtol=1e-6)


# ------------------------------------------------------------------ animation

BALL = """
m ball =
  c
  rd .7
o ball
  v c =
    p 0 0 0
  sph c .5
o
pv k0 = 0 0 TAN_LINEAR -1 0 TAN_LINEAR 1 0
pv k1 = 2 6 TAN_LINEAR -1 0 TAN_LINEAR 1 0
pcurve move =
  in PRE_CONSTANT
  out POST_CONSTANT
  cvs k0 k1
channel ball XTranslate move
"""
TOP = camera((0, 0, 20), (0, 0, 0), (60, 60), up="0 1 0")


def _centroid_x(f):  # type: ignore[no-untyped-def]
    rows, cols = np.nonzero(coverage(f))
    return cols.mean()


@pytest.mark.parametrize("t,x", [(0.0, 0.0), (1.0, 3.0), (2.0, 6.0), (-5.0, 0.0), (9.0, 6.0)])
def test_animated_object_at_the_keyed_position(t, x):
    sc = scene(BALL + TOP)
    f = render_frame(sc, Options(width=101, height=101, time=t), frame_transforms(sc, t))
    # 101 px span 2 * 20 * tan(30 deg) units; the ball centre maps to column 50 + x * scale.
    scale = 101 / (2 * 20 * math.tan(math.radians(30)))
    assert abs(_centroid_x(f) - (50 + x * scale)) < 0.3
    assert sc.time_range() == (0.0, 2.0)


def test_motion_path_with_timing_curve():
    text = BALL.replace(
        "channel ball XTranslate move",
        """
cv p0 = 0 0 0 1
cv p1 = 4 0 0 1
cv p2 = 4 4 0 1
curve path =
  deg 1
  knt 0 0 1 2 2
  cvs p0 p1 p2
channel ball XTranslate path [X] move
channel ball YTranslate path [Y] move
""",
    )
    sc = scene(text + TOP)
    # Keyed outputs 0..6 map onto the knot domain 0..2: t = 1 is the corner (4, 0).
    m = frame_transforms(sc, 1.0)
    pos = next(iter(m.values()))[:3, 3]
    assert np.allclose(pos, (4, 0, 0))
    end = next(iter(frame_transforms(sc, 2.0).values()))[:3, 3]
    assert np.allclose(end, (4, 4, 0))


def test_nurbs_with_knots_of_full_multiplicity():
    cvs = [(0, 0, 0, 1), (1, 2, 0, 1), (2, 0, 0, 1), (3, 2, 0, 2), (4, 0, 0, 1), (5, 1, 0, 1)]
    # Degree 2; the interior knot 1 has multiplicity 3 = degree + 1: the curve breaks there.
    knots = [0, 0, 0, 1, 1, 1, 2, 2, 2]
    assert np.allclose(eval_nurbs(2, knots, cvs, 0.0), (0, 0, 0))
    assert np.allclose(eval_nurbs(2, knots, cvs, 2.0), (5, 1, 0))
    left = eval_nurbs(2, knots, cvs, 1.0 - 1e-12)
    right = eval_nurbs(2, knots, cvs, 1.0)
    assert np.allclose(left, (2, 0, 0), atol=1e-9) and np.allclose(right, (3, 2, 0))
    for u in np.linspace(-1, 3, 41):
        assert np.all(np.isfinite(eval_nurbs(2, knots, cvs, float(u))))
    # A rational quarter circle: weights 1, sqrt(2)/2, 1 on the corner control point.
    w = math.sqrt(0.5)
    arc = [(1, 0, 0, 1), (1, 1, 0, w), (0, 1, 0, 1)]
    for u in np.linspace(0, 1, 9):
        p = eval_nurbs(2, [0, 0, 0, 1, 1, 1], arc, float(u))
        assert abs(np.hypot(p[0], p[1]) - 1) < 1e-12


KEYS = [
    (0.0, 1.0, "TAN_LINEAR", 1, 0, "TAN_LINEAR", 1, 0),
    (2.0, 3.0, "TAN_LINEAR", 1, 0, "TAN_LINEAR", 1, 0),
    (4.0, 2.0, "TAN_LINEAR", 1, 0, "TAN_LINEAR", 1, 0),
]


@pytest.mark.parametrize(
    "kind,t,expect",
    [
        ("CONSTANT", -1e6, 1.0),
        ("CONSTANT", 1e6, 2.0),
        ("LINEAR", -2.0, -1.0),
        ("LINEAR", 6.0, 1.0),
        ("LINEAR", 1e6, 2.0 - 0.5 * (1e6 - 4)),
        ("CYCLE", 5.0, 2.0),
        ("CYCLE", -3.0, 2.0),
        ("CYCLE", 4e6 + 1, 2.0),
        ("CYCLE_RELATIVE", 6.0, 4.0),
        ("CYCLE_RELATIVE", -2.0, 2.0),
        ("OSCILLATE", 6.0, 3.0),
        ("OSCILLATE", 5.0, 2.5),
        ("OSCILLATE", -1.0, 2.0),
    ],
)
def test_pcurve_infinity_ends(kind, t, expect):
    v = eval_pcurve("PRE_" + kind, "POST_" + kind, KEYS, t)  # type: ignore[arg-type]
    assert v is not None and math.isfinite(v)
    assert math.isclose(v, expect, rel_tol=1e-9, abs_tol=1e-9), v


def test_pcurve_tangent_kinds():
    flat = [
        (0.0, 0.0, "TAN_FLAT", 1, 0, "TAN_FLAT", 1, 0),
        (1.0, 1.0, "TAN_FLAT", 1, 0, "TAN_FLAT", 1, 0),
    ]
    assert math.isclose(eval_pcurve("", "", flat, 0.5), 0.5)  # symmetric ease
    assert eval_pcurve("", "", flat, 0.25) < 0.25  # slow start
    step = [
        (0.0, 0.0, "TAN_STEP", 1, 0, "TAN_STEP", 1, 0),
        (1.0, 1.0, "TAN_STEP", 1, 0, "TAN_STEP", 1, 0),
    ]
    assert eval_pcurve("", "", step, 0.99) == 0.0 and eval_pcurve("", "", step, 1.0) == 1.0
    fixed = [
        (0.0, 0.0, "TAN_FIXED", 1, 2, "TAN_FIXED", 1, 2),
        (1.0, 2.0, "TAN_FIXED", 1, 2, "TAN_FIXED", 1, 2),
    ]
    assert math.isclose(eval_pcurve("", "", fixed, 0.3), 0.6)  # slope 2 both ends: a line


def test_grid_medium_shadows_only_what_lies_behind_it(tmp_path):
    (tmp_path / "g.grd").write_text("2 1 1\n1 3\n")
    side = """
mpm fog =
  albedo 0
  kt 2
  ktgridfile g.grd
v m0 =
  p 3 3 1
v m1 =
  p 4 4 2
mpm fog
rectprism m0 m1
mpm
"""
    from mgfe_lsp.render.scene import load_scene

    view = camera((0, -8, 1), (0, 0, 0), (20, 20))
    clear = render(LAMP + view, width=21, height=21)
    sc = load_scene(LAMP + side + view, str(tmp_path / "s.mgfe"))
    f = render_frame(sc, Options(width=21, height=21))
    # The floor under the lamp: its light does not cross the box off to the side.
    assert np.allclose(f.linear[10, 10], clear.linear[10, 10], rtol=1e-9)
