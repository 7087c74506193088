"""Translators: mesh export (glTF/GLB, OBJ, PLY through trimesh) and MGFE -> MGF 2.0.

Exports are loaded back with trimesh and compared with the tessellation they came from and
with the scene's analytic bounds. Flattened MGF must satisfy our checker and Radiance's
`mgf2rad` (the oracle; skipped only when pyradiance is missing).
"""

from __future__ import annotations

import math
import re
import shutil
from pathlib import Path

import numpy as np
import pytest
import trimesh
from oracle import mgf2rad_verdict, radiance_bin

from mgfe_lsp.diagnostics import Severity
from mgfe_lsp.entities import ENTITIES
from mgfe_lsp.geometry import Tolerance, mesh_scene
from mgfe_lsp.geometry.export import export_primitives, srgb
from mgfe_lsp.geometry.flatten import flatten
from mgfe_lsp.geometry.pipeline import _analyse_all
from mgfe_lsp.geometry.plan import world_bounds
from mgfe_lsp.semantics.checker import CheckResult, check_files, check_text
from mgfe_lsp.semantics.scene import MaterialState
from mgfe_lsp.syntax.parser import parse

ROOT = Path(__file__).resolve().parents[1]
VALID = ROOT / "corpus" / "valid"
REAL = ROOT / "corpus" / "real"
REL = 1e-3  # export tolerance, a fraction of the scene diagonal


def _scenes() -> list[Path]:
    files = sorted(p for p in VALID.rglob("*") if p.suffix in (".mgf", ".mgfe"))
    fragments = check_files([str(p) for p in files]).fragments
    roots = [p for p in files if str(p) not in fragments]
    roots += sorted(REAL.glob("*.mgf"))
    return roots


SCENES = [p for p in _scenes() if check_files([str(p)]).primitives]
MGFE_FILES = sorted(VALID.glob("*.mgfe"))


def analytic_bounds(result: CheckResult) -> tuple[np.ndarray, np.ndarray]:
    _, items, _, _ = _analyse_all(result.primitives, None)
    bounds = [world_bounds(p, s) for _, p, s in items]
    return np.min([b[0] for b in bounds], axis=0), np.max([b[1] for b in bounds], axis=0)


def _loaded_mesh(path: Path) -> trimesh.Trimesh:
    loaded = trimesh.load(str(path), process=False)
    if isinstance(loaded, trimesh.Scene):
        return loaded.to_mesh()  # applies the node transforms (the float32 offsets)
    return loaded


@pytest.mark.parametrize("fmt", ["glb", "gltf", "obj", "ply"])
@pytest.mark.parametrize("scene", SCENES, ids=lambda p: p.name)
def test_export_loads_back(scene: Path, fmt: str, tmp_path: Path):
    result = check_files([str(scene)])
    out = tmp_path / f"scene.{fmt}"
    mesh = export_primitives(result, out, Tolerance.relative(REL))
    assert len(mesh.faces) > 0
    loaded = _loaded_mesh(out)
    assert len(loaded.faces) == len(mesh.faces)
    assert 0 < len(loaded.vertices) <= 3 * len(mesh.faces)
    # The file holds the mesh (float32 positions for glTF, relative to each node's centre).
    lo, hi = mesh.vertices.min(axis=0), mesh.vertices.max(axis=0)
    size = float(np.linalg.norm(hi - lo))
    assert np.allclose(loaded.bounds, [lo, hi], atol=1e-6 * size)
    # ... inside the scene's analytic bounds (the mesh is inscribed) and, within the
    # tolerance, as large as the scene sampled a hundred times more finely.
    alo, ahi = analytic_bounds(result)
    diag = float(np.linalg.norm(ahi - alo))
    assert np.all(lo >= alo - 1e-9 * diag) and np.all(hi <= ahi + 1e-9 * diag)
    fine = mesh_scene(result.primitives, Tolerance.relative(REL / 100))
    assert np.allclose(fine.vertices.min(axis=0), lo, atol=2 * REL * diag)
    assert np.allclose(fine.vertices.max(axis=0), hi, atol=2 * REL * diag)


def test_export_takes_primitives_or_a_check_result(tmp_path: Path):
    result = check_files([str(VALID / "primitives.mgf")])
    a = export_primitives(result, tmp_path / "a.ply")
    b = export_primitives(result.primitives, tmp_path / "b.ply")
    assert a.faces.shape == b.faces.shape and len(a.faces) > 0


def test_export_applies_array_and_include_transforms(tmp_path: Path):
    # cornell.mgf includes sub/lamp.mgf with -t 2.75 2.75 5.5; transforms.mgf has arrays.
    for name in ("cornell.mgf", "transforms.mgf"):
        result = check_files([str(VALID / name)])
        mesh = export_primitives(result, tmp_path / f"{name}.glb")
        owners = {int(i) for i in np.unique(mesh.primitive)}
        for i in owners:
            prim = result.primitives[i]
            verts = mesh.vertices[np.unique(mesh.faces[mesh.primitive == i])]
            local = np.array([v.point for v in prim.vertices]).mean(axis=0)
            world = prim.transform[:3, :3] @ local + prim.transform[:3, 3]
            extent = np.ptp(verts, axis=0).max()
            # The placed mesh sits around the transformed defining points.
            assert np.all(np.abs(verts.mean(axis=0) - world) <= extent + 1e-9)
        placed = [p for p in result.primitives if not np.allclose(p.transform, np.eye(4))]
        assert placed


def test_material_colours_come_through(tmp_path: Path):
    text = (
        "c red =\n\tcxy .64 .33\nm paint =\n\tc red\n\trd .4\n"
        "v a =\n\tp 0 0 0\nsph a 1\n"
        "m grey =\n\tc\n\trd .5\nv b =\n\tp 3 0 0\nsph b 1\n"
    )
    result = check_text(text, str(tmp_path / "paint.mgf"))
    out = tmp_path / "paint.glb"
    export_primitives(result, out)
    scene = trimesh.load(str(out))
    colours = {
        name: tuple(int(c) for c in g.visual.material.baseColorFactor)
        for name, g in scene.geometry.items()
    }
    red, grey = colours["paint"], colours["grey"]
    assert red[0] > 2 * red[1] and red[0] > 2 * red[2]  # red stays red
    assert grey[0] == grey[1] == grey[2]  # MGF's neutral (illuminant E) stays neutral
    assert grey == srgb(MaterialState(rd=0.5))
    # sRGB encoding of Y = 0.5 (the IEC 61966-2-1 formula).
    assert grey[0] == round(255 * (1.055 * 0.5 ** (1 / 2.4) - 0.055))


# ------------------------------------------------------------------ MGFE -> MGF 2.0

_MGFE_ONLY = {kw for kw, e in ENTITIES.items() if e.dialect == "mgfe"}


def _keywords(text: str) -> list[str]:
    # Read as MGFE, so that MGFE keywords are entities here rather than syntax errors.
    return [n.words[0] for n in parse(text, dialect="mgfe").entities()]


def _flatten_into(tree: Path, source: Path) -> tuple[Path, list[str]]:
    result = check_files([str(tree / source.relative_to(VALID))])
    warnings: list[str] = []
    text = flatten(result, warnings=warnings)
    out = tree / f"{source.stem}-flat.mgf"
    out.write_text(text)
    return out, warnings


@pytest.fixture
def tree(tmp_path: Path) -> Path:
    """A copy of corpus/valid: the flattened file is written next to its root, where its
    relative paths (`ies`) resolve."""
    copy = tmp_path / "valid"
    shutil.copytree(VALID, copy)
    return copy


@pytest.mark.parametrize("source", MGFE_FILES, ids=lambda p: p.name)
def test_flattened_mgfe_is_plain_mgf(source: Path, tree: Path):
    out, warnings = _flatten_into(tree, source)
    text = out.read_text()
    kws = _keywords(text)
    assert not set(kws) & _MGFE_ONLY
    original = set(_keywords(source.read_text()))
    for gone in original & (_MGFE_ONLY - {"{", "}", "rectprism"}):
        assert any(f"`{gone}`" in w for w in warnings)
    # Generated vertex names: fresh, defined once, not mgflib's `_` names.
    defined = re.findall(r"^v (\S+) =", text, flags=re.M)
    assert not [n for n in defined if n.startswith("_")]
    generated = [n for n in defined if re.fullmatch(r"fl\d+", n)]
    assert len(generated) == len(set(generated))
    flat = check_files([str(out)])
    errors = [
        (d.code, d.message) for d in flat.diagnostics if d.effective_severity >= Severity.ERROR
    ]
    assert errors == []
    # Same geometry: the MGF reading of the flat file covers the MGFE reading of the source.
    orig = check_files([str(tree / source.relative_to(VALID))])
    if orig.primitives:
        a = mesh_scene(orig.primitives, Tolerance.relative(REL))
        b = mesh_scene(flat.primitives, Tolerance.relative(REL))
        size = float(np.linalg.norm(np.ptp(a.vertices, axis=0)))
        assert np.allclose(a.vertices.min(axis=0), b.vertices.min(axis=0), atol=2e-3 * size)
        assert np.allclose(a.vertices.max(axis=0), b.vertices.max(axis=0), atol=2e-3 * size)


@pytest.mark.skipif(radiance_bin("mgf2rad") is None, reason="pyradiance is not installed")
@pytest.mark.parametrize("source", MGFE_FILES, ids=lambda p: p.name)
def test_flattened_mgfe_passes_mgf2rad(source: Path, tree: Path):
    out, _ = _flatten_into(tree, source)
    verdict = mgf2rad_verdict(out, root=tree)
    assert verdict.ok, verdict.stderr


def _flat_text(body: str, tmp_path: Path) -> tuple[str, CheckResult]:
    result = check_text(body, str(tmp_path / "s.mgfe"))
    text = flatten(result)
    return text, check_text(text, str(tmp_path / "flat.mgf"))


def _rings(flat: CheckResult) -> list[tuple[np.ndarray, np.ndarray, float]]:
    return [
        (np.array(p.vertices[0].point), np.array(p.vertices[0].normal), p.numbers[1])
        for p in flat.primitives
        if p.keyword == "ring"
    ]


@pytest.mark.parametrize(("r", "sign"), [(0.5, 1.0), (-0.5, -1.0)])
def test_closed_cylinder_gets_capping_rings(r: float, sign: float, tmp_path: Path):
    body = f"v a =\n\tp 1 2 3\nv b =\n\tp 1 2 7\ncyl a {r} b\n"
    text, flat = _flat_text(body, tmp_path)
    rings = _rings(flat)
    assert len(rings) == 2
    a, b = np.array([1, 2, 3.0]), np.array([1, 2, 7.0])
    for centre, normal, rmax in rings:
        other = b if np.allclose(centre, a) else a
        assert np.allclose(centre, a) or np.allclose(centre, b)
        assert rmax == abs(r)
        # Out of the solid for a positive radius, into it for a negative one.
        assert sign * float(np.dot(normal, centre - other)) > 0
        assert math.isclose(float(np.linalg.norm(normal)), 1.0)
    assert "cyl a" in text


def test_cone_apex_gets_no_ring_and_mgf_cylinders_stay_open(tmp_path: Path):
    _, flat = _flat_text("v a =\n\tp 0 0 0\nv b =\n\tp 0 0 1\ncone a 0 b 1\n", tmp_path)
    rings = _rings(flat)
    assert len(rings) == 1 and np.allclose(rings[0][0], [0, 0, 1])
    mgf = check_text("v a =\n\tp 0 0 0\nv b =\n\tp 0 0 1\ncyl a 1 b\n", str(tmp_path / "o.mgf"))
    assert "ring" not in _keywords(flatten(mgf))


def test_rectprism_becomes_an_outward_box(tmp_path: Path):
    body = "v lo =\n\tp -1 0 2\nv hi =\n\tp 2 1 4\nrectprism lo hi\n"
    text, flat = _flat_text(body, tmp_path)
    faces = [p for p in flat.primitives if p.keyword == "f"]
    assert len(faces) == 6 and "rectprism" not in _keywords(text)
    m = mesh_scene(flat.primitives)
    box = trimesh.Trimesh(m.vertices, m.faces)
    box.merge_vertices()
    assert box.is_watertight
    assert box.volume == pytest.approx(3 * 1 * 2)  # positive: every face points outward


def test_generated_names_avoid_the_scene_names(tmp_path: Path):
    body = "v fl1 =\n\tp 0 0 0\nv fl2 =\n\tp 0 0 1\ncyl fl1 1 fl2\n"
    text, flat = _flat_text(body, tmp_path)
    defined = re.findall(r"^v (\S+) =", text, flags=re.M)
    assert len(defined) == len(set(defined)) == 4
    assert not [d for d in flat.diagnostics if d.effective_severity >= Severity.ERROR]


def test_current_vertex_survives_generated_vertices(tmp_path: Path):
    # `p` after the cylinder still edits `c`, as in the source.
    body = "v a =\n\tp 0 0 0\nv b =\n\tp 0 0 1\nv c =\ncyl a 1 b\n\tp 5 0 0\nsph c 1\n"
    _, flat = _flat_text(body, tmp_path)
    sph = next(p for p in flat.primitives if p.keyword == "sph")
    assert sph.vertices[0].point == (5.0, 0.0, 0.0)


def test_flatten_accepts_parse_results(tmp_path: Path):
    text = (VALID / "haze.mgfe").read_text()
    out = flatten(parse(text, path=str(tmp_path / "haze.mgfe")))
    assert "ring" in _keywords(out) and not set(_keywords(out)) & _MGFE_ONLY
