"""Segment counts from tolerances, and the closed-form errors against measured meshes."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mgfe_lsp.geometry import tessellate as T
from mgfe_lsp.geometry.tolerance import (
    Tolerance,
    circle_error,
    cone_error,
    polygon_area_ratio,
    segments_for,
    sphere_error,
    sphere_mesh_volume,
    sphere_segments_for,
    torus_error,
    torus_mesh_volume,
    torus_segments_for,
)


def _samples(mesh: T.Mesh, k: int = 12) -> np.ndarray:
    """Barycentric grid points on every triangle (vertices, edges and interior)."""
    w = np.array([(i, j, k - i - j) for i in range(k + 1) for j in range(k + 1 - i)]) / k
    v = mesh.vertices[mesh.faces]  # (m, 3, 3)
    return np.einsum("bk,mkd->mbd", w, v).reshape(-1, 3)


def _max_dev_sphere(mesh: T.Mesh, r: float) -> float:
    return float(np.max(np.abs(np.linalg.norm(_samples(mesh), axis=1) - r)))


def _max_dev_cyl_wall(mesh: T.Mesh, r: float) -> float:
    p = _samples(mesh)
    rho = np.hypot(p[:, 0], p[:, 1])
    wall = (p[:, 2] > 1e-9) & (p[:, 2] < p[:, 2].max() - 1e-9)
    return float(np.max(r - rho[wall]))


def _max_dev_torus(mesh: T.Mesh, big: float, small: float) -> float:
    p = _samples(mesh)
    rho = np.hypot(p[:, 0], p[:, 1])
    return float(np.max(np.abs(np.hypot(rho - big, p[:, 2]) - small)))


@pytest.mark.parametrize("n", [8, 20, 64])
def test_cylinder_sagitta_is_exact(n: int) -> None:
    mesh = T.frustum(1.0, 1.0, 2.0, n, closed=False)
    measured = _max_dev_cyl_wall(mesh, 1.0)
    assert measured == pytest.approx(circle_error(1.0, n), rel=1e-3)


@pytest.mark.parametrize("n", [8, 20, 64])
def test_sphere_bound_holds_and_is_tight(n: int) -> None:
    measured = _max_dev_sphere(T.sphere(1.0, n), 1.0)
    bound = sphere_error(1.0, n)
    assert measured <= bound * (1 + 1e-9)
    assert measured >= 0.9 * bound  # tight to within 10 % (n/2 even puts no band on the equator)


@pytest.mark.parametrize(("nu", "nv"), [(8, 8), (20, 20), (48, 24)])
def test_torus_bound_holds(nu: int, nv: int) -> None:
    measured = _max_dev_torus(T.torus(2.0, 0.5, nu, nv, horn=False), 2.0, 0.5)
    bound = torus_error(2.0, 0.5, nu, nv)
    assert measured <= bound * (1 + 1e-9)
    assert measured >= 0.5 * bound


def test_cone_facet_distance_formula() -> None:
    # Facet normal distance r_max(1-cos(pi/n))cos(alpha): measure on the lateral surface.
    n, r1, r2, h = 16, 1.0, 0.25, 1.5
    mesh = T.frustum(r1, r2, h, n, closed=False)
    p = _samples(mesh)
    rho = np.hypot(p[:, 0], p[:, 1])
    # Distance from (rho, z) to the generating line through (r1, 0) and (r2, h), in its normal.
    normal = np.array([h, r1 - r2]) / math.hypot(h, r1 - r2)
    dist = (r1 - rho) * normal[0] - p[:, 2] * normal[1]
    assert float(dist.max()) == pytest.approx(cone_error(r1, r2, h, n), rel=2e-2)


@pytest.mark.parametrize("ratio", [1e-1, 1e-2, 1e-3, 1e-4, 1e-7])
def test_segments_for_is_the_smallest_count_meeting_the_tolerance(ratio: float) -> None:
    r = 3.0
    n = segments_for(r, ratio * r, n_min=4, n_max=1 << 30)
    assert circle_error(r, n) <= ratio * r
    assert circle_error(r, n - 4) > ratio * r  # one step coarser would miss it
    ns = sphere_segments_for(r, ratio * r, n_min=4, n_max=1 << 30)
    assert sphere_error(r, ns) <= ratio * r
    assert ns - 4 < 4 or sphere_error(r, ns - 4) > ratio * r


def test_torus_split_meets_tolerance() -> None:
    nu, nv = torus_segments_for(2.0, 0.5, 1e-3)
    assert torus_error(2.0, 0.5, nu, nv) <= 1e-3


def test_clamps_and_multiples() -> None:
    assert segments_for(1.0, 10.0) == 8  # coarse tolerance: n_min
    assert segments_for(1.0, 1e-12) == 1024  # fine tolerance: n_max
    assert segments_for(1.0, 1e-300, n_max=1 << 62) % 4 == 0  # no overflow, no division by 0
    assert all(segments_for(1.0, 10.0**-k) % 4 == 0 for k in range(1, 8))
    with pytest.raises(ValueError):
        segments_for(1.0, 0.0)
    with pytest.raises(ValueError):
        segments_for(1.0, math.nan)


def test_tolerance_validation() -> None:
    for bad in (
        {"value": 0.0},
        {"value": -1.0},
        {"value": math.inf},
        {"n_min": 2},
        {"n_min": 64, "n_max": 8},
        {"budget": 0},
        {"mode": "pixels", "distance": 0.0},
        {"mode": "pixels", "vfov_deg": 180.0},
    ):
        with pytest.raises(ValueError):
            Tolerance(**bad)


def test_tolerance_modes() -> None:
    assert Tolerance.absolute(0.01).world_eps(123.0) == 0.01
    assert Tolerance.relative(1e-3).world_eps(50.0) == pytest.approx(0.05)
    px = Tolerance.pixels(0.5, distance=10.0, vfov_deg=90.0, image_px=200)
    # Half a pixel of a 200-px image spanning 2*10*tan(45 deg) = 20 units.
    assert px.world_eps(0.0) == pytest.approx(0.05)
    near = Tolerance.pixels(0.5, distance=10.0, vfov_deg=90.0, image_px=200, eye=(0, 0, 0))
    far_eps = near.world_eps(0.0, np.array([0.0, 0.0, 101.0]), 1.0)
    assert far_eps == pytest.approx(0.5)  # 100 units to the nearest point: 10x coarser


def test_pixel_rule_matches_projected_radius_rule() -> None:
    # n ~ pi*sqrt(rho/(2f)) for a circle of rho pixels at f pixels of error.
    for rho in (20, 128, 1024):
        n = segments_for(rho, 0.5, n_min=4, n_max=1 << 20, multiple=1)
        assert abs(n - math.pi * math.sqrt(rho)) <= 2


def test_closed_form_volumes_match_meshes() -> None:
    for n in (8, 20, 64):
        sph = T.sphere(1.5, n)
        assert sph.signed_volume() == pytest.approx(sphere_mesh_volume(1.5, n), rel=1e-12)
        cyl = T.frustum(0.7, 0.7, 2.0, n, closed=True)
        expect = polygon_area_ratio(n) * math.pi * 0.49 * 2.0
        assert cyl.signed_volume() == pytest.approx(expect, rel=1e-12)
        cone = T.frustum(0.7, 0.2, 2.0, n, closed=True)
        frustum = math.pi * 2.0 / 3 * (0.49 + 0.14 + 0.04)
        assert cone.signed_volume() == pytest.approx(polygon_area_ratio(n) * frustum, rel=1e-12)
        tor = T.torus(2.0, 0.5, n, n // 2 + 4, horn=False)
        assert tor.signed_volume() == pytest.approx(
            torus_mesh_volume(2.0, 0.5, n, n // 2 + 4), rel=1e-12
        )
