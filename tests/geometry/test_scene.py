"""Placement, orientation, vertex sharing, confirmation caching and the public entries."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
import trimesh
from geomkit import (
    codes,
    cone,
    cyl,
    face,
    face_holes,
    polygon_vertices,
    prim,
    prism,
    rectprism,
    ring,
    rotation,
    scaling,
    sph,
    torus,
    translation,
)

from mgfe_lsp.diagnostics import RULES, Severity
from mgfe_lsp.geometry import ConfirmCache, Tolerance, check_primitives, mesh_scene
from mgfe_lsp.geometry.checks import analyse
from mgfe_lsp.geometry.confirm import confirm_mesh
from mgfe_lsp.geometry.tessellate import Mesh
from mgfe_lsp.rules.geometry import INSIDE_OUT, unconfirmed_solid
from mgfe_lsp.semantics.scene import MaterialState

SOLIDS = [
    sph(1.0, (0.3, -0.2, 0.1)),
    cyl(0.5, (0, 0, 0), (0.3, 0.4, 1.2)),
    cone(0.6, 0.1, (1, 1, 1), (1, 2, 1)),
    cone(0.0, 0.4, (0, 0, 0), (1, 0, 0)),
    torus(1.0, 2.0, (0, 0, 0), (1, 1, 0)),
    torus(0.0, 1.0, (2, 0, 0), (0, 1, 0)),
    rectprism((0, 0, 0), (1, 2, 0.5)),
    prism([(0, 0), (2, 0), (1, 1), (2, 2), (0, 2)], 0.7),
]


def _trimesh(m) -> trimesh.Trimesh:
    return trimesh.Trimesh(m.vertices, m.faces, process=False)


@pytest.mark.parametrize("p", SOLIDS, ids=lambda p: p.keyword)
def test_every_solid_is_a_positive_volume_when_placed(p):
    transform = translation((5, -3, 2)) @ rotation((1, 2, 3), 0.7) @ scaling(1.7)
    p.transform = transform
    t = _trimesh(mesh_scene([p], Tolerance.relative(1e-2)))
    assert t.is_volume  # watertight, consistent winding, outward


@pytest.mark.parametrize("p", SOLIDS, ids=lambda p: p.keyword)
def test_mirroring_reverses_winding(p):
    p.transform = scaling((-1.0, 1.0, 1.0)) @ rotation((0, 0, 1), 0.3)
    p.mirrored = True
    t = _trimesh(mesh_scene([p], Tolerance.relative(1e-2)))
    assert t.is_volume and t.volume > 0


def test_mirrored_face_keeps_its_front():
    # xf -mx on f a b c with a,b,c = (0,0,0),(1,0,0),(0,1,0): front stays +z (section 4.3).
    p = face([(0, 0), (1, 0), (0, 1)], transform=scaling((-1.0, 1.0, 1.0)))
    assert p.mirrored
    m = mesh_scene([p])
    a, b, c = m.vertices[m.faces[0]]
    assert np.cross(b - a, c - a)[2] > 0


def test_ring_faces_along_its_normal():
    m = mesh_scene([ring(0.5, 1.0, n=(0, 1, 0))])
    v = m.vertices[m.faces]
    normals = np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0])
    assert np.all(normals[:, 1] > 0) and np.allclose(normals[:, [0, 2]], 0, atol=1e-12)


def test_prism_extrudes_opposite_the_right_hand_normal():
    m = mesh_scene([prism([(0, 0), (1, 0), (1, 1), (0, 1)], 2.0)])
    assert m.vertices[:, 2].min() == pytest.approx(-2.0) and m.vertices[:, 2].max() == 0.0
    inward = mesh_scene([prism([(0, 0), (1, 0), (1, 1), (0, 1)], -2.0)])
    assert inward.vertices[:, 2].max() == pytest.approx(2.0)
    assert _trimesh(inward).volume == pytest.approx(-2.0)


def test_open_cylinder_in_mgf_closed_in_mgfe():
    p = cyl(1.0)
    assert not _trimesh(mesh_scene([p], dialect_closed=False)).is_watertight
    assert _trimesh(mesh_scene([p], dialect_closed=True)).is_volume
    p.closed = False
    assert not _trimesh(mesh_scene([p])).is_watertight


def test_polygon_vertices_are_shared_by_name():
    # A unit cube as six faces over eight named vertices: connected and closed.
    c = {
        n: tuple(float(x) for x in n)
        for n in ("000", "100", "110", "010", "001", "101", "111", "011")
    }
    quads = [
        ["000", "010", "110", "100"],
        ["001", "101", "111", "011"],
        ["000", "100", "101", "001"],
        ["100", "110", "111", "101"],
        ["110", "010", "011", "111"],
        ["010", "000", "001", "011"],
    ]
    faces = [prim("f", polygon_vertices([c[n] for n in q], q), []) for q in quads]
    m = mesh_scene(faces)
    assert len(m.vertices) == 8
    assert _trimesh(m).is_volume


def test_face_with_holes_area():
    outline = [(0, 0), (4, 0), (4, 4), (0, 4)]
    hole = [(1, 1), (1, 2), (2, 2), (2, 1)]
    hole2 = [(3, 3), (3, 3.5), (3.5, 3.5), (3.5, 3)]
    m = mesh_scene([face_holes(outline, hole, hole2)])
    assert _trimesh(m).area == pytest.approx(16 - 1 - 0.25)
    assert codes(check_primitives([face_holes(outline, hole, hole2)])) == []


def test_face_hole_written_the_wrong_way_is_reversed():
    outline = [(0, 0), (4, 0), (4, 4), (0, 4)]
    ccw_hole = [(1, 1), (2, 1), (2, 2), (1, 2)]
    diags = check_primitives([face_holes(outline, ccw_hole)])
    assert codes(diags) == ["MG619"] and diags[0].effective_severity is Severity.INFO
    assert _trimesh(mesh_scene([face_holes(outline, ccw_hole)])).area == pytest.approx(15.0)


def test_hole_outside_the_outline_is_reported():
    outline = [(0, 0), (1, 0), (1, 1), (0, 1)]
    far = [(5, 5), (5, 6), (6, 6)]
    diags = check_primitives([face_holes(outline, far)])
    assert "MG619" in codes(diags)


def test_confirmation_is_cached_per_normalised_shape():
    cache = ConfirmCache()
    rng = np.random.default_rng(7)
    prims = []
    for _ in range(500):
        t = translation(tuple(rng.uniform(-100, 100, 3))) @ rotation(
            tuple(rng.normal(size=3)), float(rng.uniform(0, 6))
        )
        s = float(rng.uniform(0.1, 10))
        prims.append(cyl(0.5 * s, (0, 0, 0), (0, 0, 2 * s), transform=t))
    assert check_primitives(prims, cache=cache) == []
    assert cache.misses == 1 and cache.hits == 499
    # A different proportion is a different shape.
    check_primitives([cyl(1.0, (0, 0, 0), (0, 0, 1))], cache=cache)
    assert cache.misses == 2


def test_confirmation_rejects_broken_meshes():
    good = Mesh(
        np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float),
        np.array([[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]]),
    )
    assert confirm_mesh(good, 1, 0).ok
    flipped = confirm_mesh(good.flipped(), 1, 0)
    assert not flipped.ok and flipped.fault == INSIDE_OUT
    assert unconfirmed_solid("sph", flipped.fault, flipped.reason)[0].code == "MG632"
    missing = confirm_mesh(Mesh(good.vertices, good.faces[:3]), 1, 0)
    assert not missing.ok and "NotManifold" in missing.reason
    assert "genus" in confirm_mesh(good, 1, 1).reason


def test_materials_and_owners_per_face():
    red = MaterialState(name="red", rd=0.5)
    blue = MaterialState(name="blue", rd=0.2)
    prims = [sph(1.0, material=red), cyl(1.0, material=blue), sph(2.0, (5, 0, 0), material=red)]
    prims.append(sph(0.0))  # invalid: left out, explained
    m = mesh_scene(prims, Tolerance.relative(1e-2))
    V, F, M = m
    assert [x.name for x in m.materials if x is not None] == ["red", "blue"]
    for i, p in enumerate(prims[:3]):
        mine = m.primitive == i
        assert mine.any()
        assert [m.materials[k] for k in np.unique(M[mine])] == [p.material]
    assert codes(m.diagnostics) == ["MG317"]
    assert F.max() < len(V)


def test_tessellation_lives_in_local_coordinates():
    # A 1e-3 sphere at 1e6 keeps all its triangles and its volume (manifold3d would have
    # collapsed part of it had it been built around the large coordinates in float32).
    p = sph(1e-3, (1e6, 1e6, 1e6))
    m = mesh_scene([p], Tolerance.absolute(1e-5))
    t = _trimesh(m)
    assert t.is_watertight and t.volume == pytest.approx(4 / 3 * math.pi * 1e-9, rel=0.05)


def test_relative_tolerance_follows_scene_size():
    small = mesh_scene([sph(1.0)], Tolerance.relative(1e-3))
    with_far = mesh_scene([sph(1.0), sph(1.0, (1000, 0, 0))], Tolerance.relative(1e-3))
    assert len(with_far.faces) < 2 * len(small.faces)


def test_nonuniform_scale_uses_the_largest_stretch():
    t = Tolerance.absolute(1e-3)
    plain = mesh_scene([cyl(1.0)], t)
    stretched = mesh_scene([cyl(1.0, transform=scaling((10.0, 1.0, 1.0)))], t)
    assert len(stretched.faces) > len(plain.faces)


def test_rules_are_declared_in_the_geometry_family():
    ours = {c: r for c, r in RULES.items() if c.startswith("MG6")}
    assert len(ours) >= 18  # seven more were merged into the checker's rules (RETIRED)
    for code, rule in ours.items():
        assert re.fullmatch(r"MG6\d\d", code)
        assert re.fullmatch(r"[a-z0-9]+(-[a-z0-9]+)*", rule.name)
        assert rule.summary and rule.explanation
    assert len({r.name for r in ours.values()}) == len(ours)


def test_diagnostics_carry_the_entity_location():
    p = sph(0.0)
    p.path, p.start, p.end = "a/b.mgf", 120, 131
    d = check_primitives([p])[0]
    assert (d.path, d.start, d.end) == ("a/b.mgf", 120, 131)


def test_fullspace_and_wrong_arity_are_ignored():
    assert check_primitives([prim("fullspace", [], [])]) == []
    shape, diags = analyse(prim("sph", [], [1.0]))
    assert shape is None and diags == []
