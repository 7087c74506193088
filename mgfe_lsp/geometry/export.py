"""Export tessellated primitives to glTF/GLB, OBJ and PLY through trimesh.

One mesh per material (glTF and OBJ keep the materials, with the diffuse colour, `rd_xy`
and `rd` converted to sRGB, as the base colour). glTF stores float32
positions, so each mesh is written relative to the centre of its bounds, and the node's
(double-precision) transform carries the offset: a millimetre detail a kilometre away
survives the round trip.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from mgfe_lsp.geometry.pipeline import SceneMesh, mesh_scene
from mgfe_lsp.geometry.tolerance import Tolerance
from mgfe_lsp.semantics.checker import CheckResult
from mgfe_lsp.semantics.colour import xyy_to_srgb8
from mgfe_lsp.semantics.scene import MaterialState, Primitive

if TYPE_CHECKING:
    import trimesh

FORMATS = ("glb", "gltf", "obj", "ply")


def srgb(material: MaterialState | None) -> tuple[int, int, int, int]:
    """8-bit sRGB of the diffuse colour: CIE xyY with x, y = `rd_xy` and Y = `rd`.

    MGF colours are relative to the equal-energy white (x = y = 1/3), so they are adapted
    from illuminant E to sRGB's D65 (Bradford): a neutral MGF grey stays neutral. Colours
    outside the sRGB gamut are clipped.
    """
    if material is None:
        return (200, 200, 200, 255)
    x, y = material.rd_xy
    return (*xyy_to_srgb8(x, y, material.rd), 255)


def to_trimesh_scene(mesh: SceneMesh) -> trimesh.Scene:
    import trimesh  # imported here: it costs 0.2 s, and linting never needs it

    """One geometry per material, positions relative to their centre, offset in the node."""
    scene = trimesh.Scene()
    for k, material in enumerate(mesh.materials):
        faces = mesh.faces[mesh.material == k]
        if len(faces) == 0:
            continue
        used, local = np.unique(faces, return_inverse=True)
        verts = mesh.vertices[used]
        lo, hi = verts.min(axis=0), verts.max(axis=0)
        centre = 0.5 * (lo + hi)
        colour = srgb(material)
        visual = trimesh.visual.TextureVisuals(
            material=trimesh.visual.material.PBRMaterial(
                name=(material.name if material and material.name else f"material{k}"),
                baseColorFactor=colour,
                doubleSided=material is None or material.sides == 2,
            )
        )
        geom = trimesh.Trimesh(verts - centre, local.reshape(-1, 3), process=False, visual=visual)
        node = np.eye(4)
        node[:3, 3] = centre
        name = material.name if material and material.name else f"mesh{k}"
        scene.add_geometry(geom, geom_name=name, transform=node)
    return scene


def export_primitives(
    prims: CheckResult | Iterable[Primitive],
    path: str | Path,
    tolerance: Tolerance | float | None = None,
    *,
    dialect_closed: bool | None = None,
    file_type: str | None = None,
) -> SceneMesh:
    """Tessellate a scene and write it to `path`; returns the mesh (with diagnostics).

    `prims` is a `check_files` result or its primitives: includes and arrays are already
    expanded there (one primitive per instance) and every primitive carries its world
    transform, which the mesh applies. The format comes from `file_type` or the file
    suffix: glb, gltf, obj or ply. PLY has no materials: the faces carry their colour.
    """
    import trimesh

    if isinstance(prims, CheckResult):
        prims = prims.primitives
    path = Path(path)
    kind = (file_type or path.suffix.lstrip(".")).lower()
    if kind not in FORMATS:
        raise ValueError(f"unknown export format {kind!r}; expected one of {FORMATS}")
    mesh = mesh_scene(prims, tolerance, dialect_closed=dialect_closed)
    if kind == "ply":
        colours = np.array([srgb(m) for m in mesh.materials] or [(0, 0, 0, 255)], dtype=np.uint8)
        flat = trimesh.Trimesh(
            mesh.vertices,
            mesh.faces,
            process=False,
            face_colors=colours[mesh.material] if len(mesh.faces) else None,
        )
        path.write_bytes(trimesh.exchange.ply.export_ply(flat, encoding="binary"))
        return mesh
    scene = to_trimesh_scene(mesh)
    if kind == "obj":
        # OBJ has no node transforms: bake them, with enough digits for float64 positions.
        text = trimesh.exchange.obj.export_obj(
            scene.to_mesh() if len(scene.geometry) else trimesh.Trimesh(),
            include_texture=False,
            digits=15,
        )
        path.write_text(text)
        return mesh
    scene.export(str(path), file_type=kind)
    return mesh
