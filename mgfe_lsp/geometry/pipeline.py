"""Public entry points: `check_primitives` for the linter, `mesh_scene` for export/render.

Both run the same pipeline: analytic checks per primitive (no mesh), then planning of the
segment counts for the whole scene from the tolerance (no mesh either), then either the
cached watertight confirmation of every solid (check) or the actual tessellation (mesh).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field

import numpy as np

from mgfe_lsp.diagnostics import Diagnostic
from mgfe_lsp.geometry.batch import small_faces
from mgfe_lsp.geometry.checks import TransformInfo, add, analyse, lint_small_face
from mgfe_lsp.geometry.confirm import DEFAULT_CACHE, ConfirmCache
from mgfe_lsp.geometry.plan import Planned, plan
from mgfe_lsp.geometry.shapes import Shape
from mgfe_lsp.geometry.tessellate import Mesh, build_local, place
from mgfe_lsp.geometry.tolerance import Tolerance, as_tolerance
from mgfe_lsp.rules import geometry as geometry_rules
from mgfe_lsp.semantics.scene import MaterialState, Primitive
from mgfe_lsp.util import gc_paused

#: `cancel` is polled every _POLL_MASK + 1 primitives (about a millisecond of analysis), and
#: between slices of _CANCEL_BATCH faces decided in arrays (a 60k-line scene's took 160 ms).
_POLL_MASK = 15
_CANCEL_BATCH = 512


def _poll(cancel: Callable[[], bool]) -> None:
    if cancel():
        from mgfe_lsp.semantics.resume import Cancelled

        raise Cancelled


def _analyse_all(
    prims: Iterable[Primitive],
    dialect_closed: bool | None,
    *,
    checked: bool = False,
    transforms: TransformInfo | None = None,
    cancel: Callable[[], bool] | None = None,
) -> tuple[list[Primitive], list[tuple[int, Primitive, Shape]], list[Diagnostic], int]:
    """Analyse every primitive; with `checked`, small convex faces skip the polygon analysis.

    Returns the primitives, the (index, primitive, shape) of the meshable ones, the
    diagnostics and the triangle count of the faces handled by the lint fast path.
    """
    prim_list = list(prims)
    transforms = transforms or TransformInfo()
    items: list[tuple[int, Primitive, Shape]] = []
    out: list[Diagnostic] = []
    fast_triangles = 0
    # Triangles and quads with nothing to report are decided in arrays; the rest one by one.
    batched: set[int] = set()
    if checked and cancel is not None:  # in slices, polled between them: each face is
        for lo in range(0, len(prim_list), _CANCEL_BATCH):  # decided on its own
            _poll(cancel)
            got, made = small_faces(prim_list[lo : lo + _CANCEL_BATCH], transforms)
            batched.update(i + lo for i in got)
            fast_triangles += made
    elif checked:
        batched, fast_triangles = small_faces(prim_list, transforms)
    for i, prim in enumerate(prim_list):
        if cancel is not None and not i & _POLL_MASK:
            _poll(cancel)
        if i in batched:
            continue
        if checked and prim.keyword in ("f", "fh"):
            tris = lint_small_face(prim, transforms, out)
            if tris is not None:
                fast_triangles += tris
                continue
        shape, found = analyse(prim, dialect_closed, checked=checked, transforms=transforms)
        out.extend(found)
        if shape is not None:
            items.append((i, prim, shape))
    return prim_list, items, out, fast_triangles


def _once_per_entity(diags: list[Diagnostic]) -> list[Diagnostic]:
    """One diagnostic per entity and rule: array instances and repeated includes of one
    entity share its range, and the same finding on each would only be noise."""
    best: dict[tuple[object, ...], Diagnostic] = {}
    for d in diags:
        key = (d.path, d.start, d.end, d.rule.code)
        prev = best.get(key)
        if prev is None or d.effective_severity > prev.effective_severity:
            best[key] = d
    return list(best.values())


def check_primitives(
    prims: Iterable[Primitive],
    *,
    dialect_closed: bool | None = None,
    tolerance: Tolerance | float | None = None,
    cache: ConfirmCache | None = None,
    checked: bool = True,
    cancel: Callable[[], bool] | None = None,
) -> list[Diagnostic]:
    """Geometry diagnostics for a scene's primitives (analytic checks, plan, confirmation).

    `dialect_closed`: None trusts each `Primitive.closed`; True reads cyl/cone as closed
    solids (MGFE), False as open tubes (MGF). `tolerance`: a `Tolerance`, a float (absolute
    deviation in world units) or None (1e-3 of the scene diagonal); it decides the planned
    resolution, which is checked against clamps, the triangle budget and the hard limit.
    Solids are confirmed watertight once per normalised shape through `cache`.

    `checked` (the default, the lint path): the primitives come from the semantic checker,
    which has already reported its own findings (see `rules.geometry.CHECKER_FACE_KINDS`); those
    are left out, small convex faces skip the polygon analysis, and each finding is given
    once per entity. `checked=False` runs every check (primitives built by hand).

    `cancel` (the language server's, whose pass a newer edit supersedes) is polled every few
    primitives and between phases: once it answers True the pass stops and raises
    `mgfe_lsp.semantics.resume.Cancelled` (there is no partial result).
    """
    # The analysis allocates a few short-lived objects per primitive and forms no cycles:
    # the collector would only rescan the scene's records (7% of a lint's time).
    with gc_paused():
        return _check_primitives(prims, dialect_closed, tolerance, cache, checked, cancel)


def _check_primitives(
    prims: Iterable[Primitive],
    dialect_closed: bool | None,
    tolerance: Tolerance | float | None,
    cache: ConfirmCache | None,
    checked: bool,
    cancel: Callable[[], bool] | None = None,
) -> list[Diagnostic]:
    tol = as_tolerance(tolerance)
    cache = DEFAULT_CACHE if cache is None else cache
    transforms = TransformInfo()
    _, items, out, fixed = _analyse_all(
        prims, dialect_closed, checked=checked, transforms=transforms, cancel=cancel
    )
    if cancel is not None:
        _poll(cancel)
    _, planned_diags = plan(items, tol, fixed_triangles=fixed, transforms=transforms)
    out.extend(planned_diags)
    for k, (_, prim, shape) in enumerate(items):
        if cancel is not None and not k & _POLL_MASK:
            _poll(cancel)
        if not shape.solid:
            continue
        result = cache.confirm(shape)
        if not result.ok:
            add(
                out,
                prim,
                geometry_rules.unconfirmed_solid(prim.keyword, result.fault, result.reason),
            )
    if checked:
        out = _once_per_entity(out)
    out.sort(key=Diagnostic.sort_key)
    return out


@dataclass
class SceneMesh:
    """A tessellated scene in world coordinates.

    Unpacks as `V, F, material = mesh_scene(...)`. `material[i]` indexes `materials`
    (distinct `MaterialState`s in order of first use; None for primitives without one);
    `primitive[i]` is the index of face i's source primitive in the input order (for
    analytic normals and picking).
    """

    vertices: np.ndarray
    faces: np.ndarray
    material: np.ndarray
    materials: list[MaterialState | None] = field(default_factory=list)
    primitive: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    diagnostics: list[Diagnostic] = field(default_factory=list)

    def __iter__(self) -> Iterator[np.ndarray]:
        return iter((self.vertices, self.faces, self.material))


def _material_key(m: MaterialState | None) -> tuple[object, ...] | None:
    return None if m is None else dataclasses.astuple(m)


def mesh_planned(p: Planned) -> Mesh:
    """World-space mesh of one planned primitive."""
    local = build_local(p.shape, p.segments)
    return place(local, np.asarray(p.prim.transform, dtype=np.float64), p.prim.mirrored)


def mesh_scene(
    prims: Iterable[Primitive],
    tolerance: Tolerance | float | None = None,
    *,
    dialect_closed: bool | None = None,
) -> SceneMesh:
    """Tessellate every valid primitive and concatenate them in world coordinates.

    Invalid primitives are left out and explained in `.diagnostics`. Faces (`f`, `fh`)
    that use the same MGF vertex at the same world position share a mesh vertex, so a
    polyhedron written as faces comes out connected.
    """
    tol = as_tolerance(tolerance)
    _, items, out, _ = _analyse_all(prims, dialect_closed)
    planned, plan_diags = plan(items, tol)
    out.extend(plan_diags)

    verts: list[np.ndarray] = []
    faces: list[np.ndarray] = []
    mats: list[np.ndarray] = []
    owners: list[np.ndarray] = []
    materials: list[MaterialState | None] = []
    mat_index: dict[tuple[object, ...] | None, int] = {}
    shared: dict[tuple[str, bytes], int] = {}
    count = 0
    for p in planned:
        mesh = mesh_planned(p)
        if p.shape.kind == "face":
            assert p.shape.poly is not None
            # Weld by (name, exact world position) across faces.
            remap = np.empty(len(mesh.vertices), dtype=np.int64)
            fresh: list[np.ndarray] = []
            for k, (name, pt) in enumerate(zip(p.shape.poly.names, mesh.vertices, strict=True)):
                key = (name, pt.tobytes())
                idx = shared.get(key)
                if idx is None:
                    idx = count + len(fresh)
                    shared[key] = idx
                    fresh.append(pt)
                remap[k] = idx
            new_v = np.array(fresh).reshape(-1, 3)
            new_f = remap[mesh.faces]
        else:
            new_v = mesh.vertices
            new_f = mesh.faces + count
        mkey = _material_key(p.prim.material)
        if mkey not in mat_index:
            mat_index[mkey] = len(materials)
            materials.append(p.prim.material)
        verts.append(new_v)
        faces.append(new_f)
        mats.append(np.full(len(new_f), mat_index[mkey], dtype=np.int64))
        owners.append(np.full(len(new_f), p.index, dtype=np.int64))
        count += len(new_v)
    if not faces:
        empty_i = np.zeros(0, dtype=np.int64)
        return SceneMesh(
            np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64), empty_i, [], empty_i, out
        )
    out.sort(key=Diagnostic.sort_key)
    return SceneMesh(
        np.vstack(verts),
        np.vstack(faces).astype(np.int64),
        np.concatenate(mats),
        materials,
        np.concatenate(owners),
        out,
    )
