"""Exported files load back with the same geometry."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from geomkit import cyl, prism, sph, torus

from mgfe_lsp.geometry import Tolerance, mesh_scene
from mgfe_lsp.geometry.export import export_primitives, srgb
from mgfe_lsp.semantics.scene import MaterialState

RED = MaterialState(name="red", rd=0.3, rd_xy=(0.6, 0.33))
GREY = MaterialState(name="grey", rd=0.5)


def _scene():
    return [
        sph(1.0, (3, 0, 0), material=RED),
        torus(1.0, 2.0, material=GREY),
        cyl(0.5, (0, 0, 2), (0, 0, 4), closed=True, material=RED),
        prism([(0, 0), (1, 0), (1, 1), (0, 1)], 1.0, material=GREY),
    ]


def _load(path) -> trimesh.Trimesh:
    loaded = trimesh.load(str(path), process=False)
    if isinstance(loaded, trimesh.Scene):
        return loaded.to_mesh()
    return loaded


@pytest.mark.parametrize("suffix", ["glb", "obj", "ply"])
def test_round_trip(tmp_path, suffix):
    tol = Tolerance.relative(1e-2)
    ref = mesh_scene(_scene(), tol)
    out = tmp_path / f"scene.{suffix}"
    written = export_primitives(_scene(), out, tol)
    assert len(written.faces) == len(ref.faces)
    back = _load(out)
    assert len(back.faces) == len(ref.faces)
    np.testing.assert_allclose(back.bounds, [ref.vertices.min(0), ref.vertices.max(0)], atol=1e-6)
    ref_volume = trimesh.Trimesh(ref.vertices, ref.faces, process=False).volume
    assert back.volume == pytest.approx(ref_volume, rel=1e-5)


def test_glb_keeps_materials_and_far_detail(tmp_path):
    far = [sph(1e-3, (1e5, 0, 0), material=RED), sph(1e-3, (1e5, 1, 0), material=GREY)]
    out = tmp_path / "far.glb"
    export_primitives(far, out, Tolerance.absolute(1e-5))
    scene = trimesh.load(str(out), process=False)
    assert isinstance(scene, trimesh.Scene) and len(scene.geometry) == 2
    mesh = scene.to_mesh()
    # Positions are float32 relative to each node, so the 1e-3 spheres keep their shape.
    radii = np.linalg.norm(mesh.vertices - np.round(mesh.vertices), axis=1)
    assert np.allclose(radii, 1e-3, rtol=1e-3)
    colours = sorted(tuple(g.visual.material.baseColorFactor) for g in scene.geometry.values())
    assert colours == sorted([srgb(RED), srgb(GREY)])


def test_srgb_of_grey_and_colour():
    r, g, b, a = srgb(GREY)
    assert r == g == b and 180 < r < 195  # Y = 0.5 encodes to about 188
    red = srgb(RED)
    assert red[0] > red[1] and red[0] > red[2]


def test_unknown_format_is_refused(tmp_path):
    with pytest.raises(ValueError):
        export_primitives(_scene(), tmp_path / "scene.stl")
