"""Every row of the degenerate-case table (docs/geometry.md) with our verdict."""

from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh
from geomkit import (
    codes,
    cone,
    cyl,
    face,
    prism,
    ring,
    sph,
    torus,
)

from mgfe_lsp.diagnostics import Severity
from mgfe_lsp.geometry import ConfirmCache, Tolerance, check_primitives, mesh_scene
from mgfe_lsp.geometry.checks import analyse
from mgfe_lsp.geometry.confirm import confirm_shape
from mgfe_lsp.geometry.tolerance import HARD_TRIANGLE_LIMIT

SQUARE = [(0, 0), (1, 0), (1, 1), (0, 1)]


def check(*prims, **kw):
    # Hand-built primitives: the full analysis, not the lint path.
    return check_primitives(list(prims), cache=ConfirmCache(), checked=False, **kw)


def errors(diags) -> list[str]:
    return sorted(d.code for d in diags if d.effective_severity is Severity.ERROR)


def solid_mesh(p, tol=None):
    m = mesh_scene([p], tol)
    return trimesh.Trimesh(m.vertices, m.faces, process=False)


def test_sphere_zero_radius_is_an_error():
    assert codes(check(sph(0.0))) == ["MG317"]
    assert len(mesh_scene([sph(0.0)]).faces) == 0


def test_sphere_negative_radius_is_inward_and_confirmed():
    diags = check(sph(-1.0))
    assert codes(diags) == ["MG617"]  # info only: legal in MGF
    t = solid_mesh(sph(-1.0))
    assert t.is_watertight and t.is_winding_consistent and t.volume < 0


def test_sphere_radius_1e300_warns_but_meshes():
    diags = check(sph(1e-300))
    assert codes(diags) == ["MG613", "MG615"]
    assert errors(diags) == []
    m = mesh_scene([sph(1e-300)])
    assert len(m.faces) > 0 and np.all(np.isfinite(m.vertices))


@pytest.mark.parametrize(
    "p", [cyl(1.0, (1, 2, 3), (1, 2, 3)), cone(1.0, 0.5, (0, 0, 0), (0, 0, 0))]
)
def test_zero_length_cyl_or_cone_is_an_error(p):
    assert codes(check(p)) == ["MG317"]


@pytest.mark.parametrize("closed", [True, False])
def test_cone_apex_is_a_fan_without_a_cap(closed):
    p = cone(0.0, 1.0, closed=closed)
    assert errors(check(p)) == []
    m = mesh_scene([p], Tolerance.absolute(0.05))
    n = int(round(math.pi / math.acos(1 - 0.05)))  # about the planned count
    assert len(m.faces) in {k * (2 if closed else 1) for k in range(n - 4, n + 8)}
    apex = np.all(np.abs(m.vertices) < 1e-15, axis=1)
    assert apex.sum() == 1  # one apex vertex, no degenerate ring
    t = trimesh.Trimesh(m.vertices, m.faces, process=False)
    assert t.is_watertight == closed


def test_cone_apex_with_negative_radius_is_inward():
    p = cone(0.0, -1.0)
    assert codes(check(p)) == ["MG617"]
    assert solid_mesh(p).volume < 0


def test_cone_mixed_signs_is_an_error():
    assert codes(check(cone(1.0, -1.0))) == ["MG317"]


def test_cone_both_radii_zero_is_an_error():
    assert codes(check(cone(0.0, 0.0))) == ["MG317"]


@pytest.mark.parametrize(("rmin", "rmax"), [(2.0, 1.0), (1.0, 1.0), (-2.0, -1.0)])
def test_torus_rmin_not_below_rmax_is_an_error(rmin, rmax):
    assert codes(check(torus(rmin, rmax))) == ["MG317"]


def test_spindle_torus_cannot_be_written():
    diags = check(torus(-1.0, 2.0))
    assert codes(diags) == ["MG317"]
    assert "opposite signs" in diags[0].message


def test_horn_torus_is_valid_with_genus_zero():
    p = torus(0.0, 2.0)
    assert codes(check(p)) == ["MG616"]
    shape, _ = analyse(p)
    assert shape is not None
    result = confirm_shape(shape)
    assert result.ok and result.genus == (0,)
    t = solid_mesh(p)
    assert t.is_volume


def test_horn_torus_has_no_degenerate_triangles():
    # Our construction always merges the collapsed ring: no zero-area triangle is emitted.
    m = mesh_scene([torus(0.0, 2.0)], Tolerance.absolute(0.01))
    v = m.vertices[m.faces]
    area = 0.5 * np.linalg.norm(np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0]), axis=1)
    assert area.min() > 0


def test_ring_disc_is_a_surface_not_a_solid():
    p = ring(0.0, 1.0)
    assert codes(check(p)) == []  # no solid confirmation is attempted
    t = solid_mesh(p)
    assert not t.is_watertight and t.area > 3.0


@pytest.mark.parametrize(("rmin", "rmax"), [(1.0, 1.0), (2.0, 1.0), (-1.0, 1.0), (0.0, 0.0)])
def test_ring_bad_radii_are_errors(rmin, rmax):
    assert codes(check(ring(rmin, rmax))) == ["MG317"]


def test_ring_without_normal_is_an_error():
    assert codes(check(ring(0.0, 1.0, n=(0, 0, 0)))) == ["MG318"]


def test_prism_non_planar_base_warns_and_is_still_closed():
    p = prism([(0, 0, 0), (1, 0, 0), (1, 1, 0.07), (0, 1, 0)], 1.0)
    diags = check(p)
    assert codes(diags) == ["MG611"]
    assert solid_mesh(p).is_volume


def test_prism_bow_tie_base_is_an_error():
    p = prism([(0, 0), (3, 0), (1, 1), (2, 1)], 1.0)
    assert codes(check(p)) == ["MG610"]
    assert len(mesh_scene([p]).faces) == 0


def test_prism_symmetric_bow_tie_has_zero_area():
    assert codes(check(prism([(0, 0), (1, 0), (0, 1), (1, 1)], 1.0))) == ["MG609"]


def test_prism_collinear_vertex_on_an_edge_is_valid():
    p = prism([(0, 0), (0.5, 0), (1, 0), (1, 1), (0, 1)], 1.0)
    assert codes(check(p)) == []
    t = solid_mesh(p)
    assert len(t.faces) == 16 and t.is_volume and t.volume == pytest.approx(1.0)


def test_prism_all_collinear_base_is_an_error():
    assert codes(check(prism([(0, 0), (1, 0), (2, 0)], 1.0))) == ["MG609"]


def test_prism_repeated_consecutive_vertex_is_dropped():
    p = prism([(0, 0), (1, 0), (1, 0), (1, 1), (0, 1)], 1.0)
    assert codes(check(p)) == ["MG612"]
    t = solid_mesh(p)
    assert t.is_volume and len(t.faces) == 12


def test_prism_zero_length_is_an_error():
    assert codes(check(prism(SQUARE, 0.0))) == ["MG317"]


def test_prism_length_1e12_warns_and_stays_closed():
    diags = check(prism(SQUARE, 1e-12))
    assert codes(diags) == ["MG613", "MG614"]
    assert errors(diags) == []
    assert solid_mesh(prism(SQUARE, 1e-12)).volume == pytest.approx(1e-12)


def _seam_prism(seam_names):
    outer = [(0, 0), (4, 0), (4, 4), (0, 4)]
    hole = [(1, 1), (1, 3), (3, 3), (3, 1)]
    pts = outer + hole + [hole[0], outer[3]]
    names = ["a", "b", "c", "d", "e", "f", "g", "h", *seam_names]
    return prism(pts, 1.0, names=names)


@pytest.mark.parametrize("seam", [("e", "d"), ("e2", "d2")], ids=["by-name", "by-position"])
def test_seam_hole_prism_has_genus_one(seam):
    p = _seam_prism(seam)
    assert codes(check(p)) == []
    shape, _ = analyse(p)
    assert shape is not None and confirm_shape(shape).genus == (1,)
    t = solid_mesh(p)
    assert t.is_volume and t.volume == pytest.approx(12.0)


def test_tiny_feature_at_1e9_is_an_error_and_not_meshed():
    p = sph(1e-6, (1e9, 0, 0))
    diags = check(p)
    assert "MG614" in errors(diags)
    assert len(mesh_scene([p]).faces) == 0


def test_small_sphere_at_1e9_warns_and_keeps_every_triangle():
    p = sph(1e-3, (1e9, 0, 0))
    diags = check(p)
    assert codes(diags) == ["MG614"] and errors(diags) == []
    m = mesh_scene([p], Tolerance.absolute(1e-5))
    t = trimesh.Trimesh(m.vertices, m.faces, process=False)
    assert t.is_watertight
    assert t.volume == pytest.approx(4 / 3 * math.pi * 1e-9, rel=0.05)


@pytest.mark.parametrize(
    "p",
    [sph(math.nan), sph(math.inf), sph(1.0, (math.nan, 0, 0)), cone(1.0, math.inf)],
)
def test_non_finite_numbers_are_errors(p):
    assert codes(check(p)) == ["MG601"]


def test_three_segments_are_never_chosen_below_four():
    # Counts are multiples of 4 (symmetric about the axes): n_min=3 still gives 4.
    m = mesh_scene([cyl(1.0, closed=True)], Tolerance.absolute(10.0, n_min=3, n_max=3))
    assert len(m.faces) == 16
    assert trimesh.Trimesh(m.vertices, m.faces, process=False).is_volume


@pytest.mark.parametrize("n_min", [2, 0, -5])
def test_counts_below_three_are_refused(n_min):
    with pytest.raises(ValueError):
        Tolerance.absolute(0.1, n_min=n_min)


def test_huge_counts_are_capped_by_the_budget():
    tol = Tolerance.absolute(1e-12, n_max=10**6, budget=100_000)
    diags = check(cyl(1.0, closed=True), tolerance=tol)
    assert codes(diags) == ["MG642"]
    m = mesh_scene([cyl(1.0, closed=True)], tol)
    assert 0 < len(m.faces) <= 100_000


def test_unbounded_counts_are_refused_without_allocating():
    tol = Tolerance.absolute(1e-9, n_min=100_000, n_max=100_000)
    diags = check(sph(1.0), tolerance=tol)
    assert "MG643" in errors(diags)
    m = mesh_scene([sph(1.0)], tol)
    assert len(m.faces) == 0
    assert any(d.code == "MG643" and f"{HARD_TRIANGLE_LIMIT:,}" in d.message for d in m.diagnostics)


def test_degenerate_face_is_only_a_warning():
    diags = check(face([(0, 0), (1, 0), (2, 0)]))
    assert codes(diags) == ["MG609"]
    assert diags[0].effective_severity is Severity.WARNING
