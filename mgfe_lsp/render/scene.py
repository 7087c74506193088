"""What the renderer needs from a checked scene: shapes, materials in linear RGB, emitters,
media, cameras and animation channels, read in one pass of the semantic checker.

`load_scene(text, path)` runs the checker (with a listener for the entities the checker does
not record as primitives: `ies`, `channel`), analyses every primitive through the geometry
layer into canonical `Shape`s, and keeps the result; `build_mesh` then tessellates it at a
pixel tolerance for one camera, with the out-of-view shapes left coarse or out.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from mgfe_lsp.geometry.checks import TransformInfo, analyse
from mgfe_lsp.geometry.pipeline import mesh_planned
from mgfe_lsp.geometry.plan import Planned, plan, world_bounds
from mgfe_lsp.geometry.shapes import Shape, ellipsoid_radius
from mgfe_lsp.geometry.tessellate import Mesh, build, place
from mgfe_lsp.geometry.tolerance import Tolerance
from mgfe_lsp.render.camera import Camera
from mgfe_lsp.render.linalg import affine
from mgfe_lsp.render.rgb import xy_to_rgb
from mgfe_lsp.semantics.checker import Checker, Event
from mgfe_lsp.semantics.scene import MaterialState, MediumState, Primitive
from mgfe_lsp.semantics.transforms import parse_xform
from mgfe_lsp.workspace.includes import resolve
from mgfe_lsp.workspace.loader import Loader, norm

#: Specular reflectance above which a rough surface reflects a traced ray (rpict's -st).
SPECULAR_RAY_MIN = 0.15

#: Radiance's luminous efficacy of its RGB white (lm/W): mgf2rad writes ed / (pi * 179).
EFFICACY = 179.0


@dataclass
class Material:
    """A surface material in linear RGB (reflectances) and radiance (emission)."""

    rd: np.ndarray
    td: np.ndarray
    rs: float
    rs_a: float
    ts: np.ndarray
    ts_a: float
    emit: np.ndarray  # emitted radiance (W/sr/m2 in Radiance's units)
    sides: int
    #: Specular reflectance with its colour (a metal's tint), and the index of refraction.
    rs_rgb: np.ndarray = field(default_factory=lambda: np.zeros(3))
    ts_rgb: np.ndarray = field(default_factory=lambda: np.zeros(3))
    nr: float = 1.0

    @property
    def emitter(self) -> bool:
        return bool(np.any(self.emit > 0))

    @property
    def dielectric(self) -> bool:
        """Clear glass, as mgf2rad tells it from the other transmitters (its `glass` and
        `dielectric`): refracting, nearly all specular transmission, smooth."""
        return (
            self.nr > 1.1
            and float(np.max(self.ts)) > 0.25
            and self.rs <= 0.125
            and float(np.max(self.td)) <= 0.01
            and float(np.max(self.rd)) <= 0.01
            and self.rs_a <= 0.01
            and self.ts_a <= 0.01
        )

    @property
    def mirror(self) -> bool:
        """Reflects a traced ray: a perfectly smooth specular surface, a specular part that
        dominates (above rpict's default specular threshold, -st .15), or glass."""
        return self.rs > 0 and (self.rs_a <= 1e-6 or self.rs >= SPECULAR_RAY_MIN or self.dielectric)

    @property
    def transmits(self) -> bool:
        return bool(np.any(self.ts > 0))


def material_of(m: MaterialState | None) -> Material:
    if m is None:
        m = MaterialState()
    grey = np.ones(3)
    base = xy_to_rgb(m.rd_xy)
    return Material(
        rd=base * m.rd,
        td=base * m.td,
        rs=m.rs,
        rs_a=m.rs_a,
        ts=grey * m.ts,
        ts_a=m.ts_a,
        emit=xy_to_rgb(m.ed_xy) * (m.ed / (math.pi * EFFICACY)) if m.ed > 0 else np.zeros(3),
        sides=m.sides,
        rs_rgb=xy_to_rgb(m.rs_xy) * m.rs,
        ts_rgb=xy_to_rgb(m.ts_xy) * m.ts,
        nr=m.nr,
    )


@dataclass
class Item:
    """One renderable primitive: its checker record, canonical shape and material index."""

    prim: Primitive
    shape: Shape
    material: int
    medium: MediumState | None


@dataclass
class PointLight:
    """An isotropic point source (an `ies` luminaire read as its mean intensity)."""

    position: np.ndarray
    intensity: np.ndarray  # W/sr per RGB channel


@dataclass
class Channel:
    obj: str
    kind: str  # XTranslate ... ZScale
    curve: str | None
    coord: int | None  # 0, 1, 2 for [X] [Y] [Z]
    pcurves: list[str]


@dataclass
class RenderScene:
    items: list[Item]
    materials: list[Material]
    fullspace: list[MediumState]
    cameras: dict[str, dict[str, tuple[float, ...] | None]]
    point_lights: list[PointLight]
    channels: list[Channel]
    curves: dict[str, tuple[int, list[float], list[tuple[float, ...]]]]
    pcurves: dict[str, tuple[str, str, list[tuple[object, ...]]]]
    #: Per-scene caches (volumes, the flat mesh, bounds): derived data, never scene input.
    grids: dict[str | tuple[object, ...], Any]
    root: str
    errors: int = 0
    skipped: int = 0  # primitives the geometry layer could not mesh

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """World bounds of every item (computed once)."""
        cached = self.grids.get("__bounds__")
        if cached is None:
            if not self.items:
                cached = (np.full(3, -1.0), np.full(3, 1.0))
            else:
                bs = np.array([world_bounds(it.prim, it.shape) for it in self.items])
                cached = (bs[:, 0].min(axis=0), bs[:, 1].max(axis=0))
            self.grids["__bounds__"] = cached
        return cached

    @property
    def has_media(self) -> bool:
        """Fullspace fog or a medium in some item (computed once)."""
        cached = self.grids.get("__has_media__")
        if cached is None:
            cached = bool(self.fullspace) or any(it.medium is not None for it in self.items)
            self.grids["__has_media__"] = cached
        return bool(cached)

    @property
    def camera_names(self) -> list[str]:
        return [n for n in self.cameras if n]

    def time_range(self) -> tuple[float, float] | None:
        xs: list[float] = []
        for ch in self.channels:
            for name in ch.pcurves:
                pc = self.pcurves.get(name)
                if pc is not None:
                    xs += [float(k[0]) for k in pc[2] if k and isinstance(k[0], float)]
        return (min(xs), max(xs)) if xs else None


def _ies_intensity(loader: Loader, target: str, multiplier: float) -> float:
    """Mean candela of an IES file (times -m), or 0 when it cannot be read."""
    from mgfe_lsp.semantics.ies import parse_ies

    text = loader.read_text(target)
    if text is None:
        return 0.0
    f = parse_ies(text)
    if isinstance(f, list) or not f.candela:
        return 0.0
    cd = np.asarray(f.candela, dtype=np.float64)
    return float(cd.mean()) * f.candela_multiplier * multiplier


def load_scene(text: str | None, path: str | None, *, loader: Loader | None = None) -> RenderScene:
    """Check and analyse a scene (given as text, or read from `path`)."""
    name = norm(path if path is not None else "untitled.mgfe")
    loader = loader or Loader()
    if text is not None:
        loader.overlays[name] = text
    lights: list[PointLight] = []
    channels: list[Channel] = []

    def listen(e: Event) -> None:
        words = e.node.words
        ch = e.checker
        if e.keyword == "ies" and len(words) > 1:
            target = resolve(e.path, words[1])
            mult = 1.0
            first = 2
            if len(words) > 3 and words[2] == "-m":
                try:
                    mult = float(words[3])
                except ValueError:
                    mult = 1.0
                first = 4
            cd = _ies_intensity(loader, target, mult)
            if cd <= 0:
                return
            own = [np.eye(4)]
            if len(words) > first:
                try:
                    xf = parse_xform(words[first:], e.node.roles[first:], 64)
                    own = [m for m, _, _ in xf.instances]
                except (ValueError, IndexError):
                    return
            for world, _inst, _mir in ch.world:
                for m in own:
                    pos = (world @ m)[:3, 3]
                    lights.append(PointLight(pos.copy(), np.full(3, cd / EFFICACY)))
        elif e.keyword == "channel" and len(words) >= 4:
            roles = e.node.roles
            curve = coord = None
            rest = list(words[3:])
            if len(words) > 4 and roles[4] == "COORD":
                curve = words[3]
                coord = "XYZ".index(words[4][1]) if words[4] in ("[X]", "[Y]", "[Z]") else None
                rest = list(words[5:])
            pcs = [w for w in rest if w not in ("[X]", "[Y]", "[Z]")]
            channels.append(Channel(words[1], words[2], curve, coord, pcs))

    checker = Checker(loader, listener=listen)
    checker.check_root(name)
    errors = sum(1 for d in checker.diags if d.effective_severity.name == "ERROR")
    materials: list[Material] = []
    mat_index: dict[tuple[object, ...], int] = {}
    items: list[Item] = []
    fullspace: list[MediumState] = []
    transforms = TransformInfo()
    skipped = 0
    for prim in checker.prims:
        if prim.keyword == "fullspace":
            if prim.medium is not None:
                fullspace.append(prim.medium)
            continue
        try:
            shape, _ = analyse(prim, None, checked=True, transforms=transforms)
        except (ValueError, ZeroDivisionError, FloatingPointError):
            shape = None
        if shape is None:
            skipped += 1
            continue
        key = dataclasses.astuple(prim.material) if prim.material is not None else ()
        if key not in mat_index:
            mat_index[key] = len(materials)
            materials.append(material_of(prim.material))
        items.append(Item(prim, shape, mat_index[key], prim.medium))
    cameras = {
        n: {"eye": c.eye, "center": c.center, "up": c.up, "view": c.view}
        for n, c in checker.cameras.items()
    }
    defs = checker.definitions()
    curves: dict[str, tuple[int, list[float], list[tuple[float, ...]]]] = {}
    for cname, d in defs.get("curve", {}).items():
        v = d.value
        cvs = []
        for p in v.cvs or []:
            pd = defs["cv"].get(p)
            if pd is not None and len(pd.value.values) == 4:
                cvs.append(tuple(float(x) for x in pd.value.values))
        if v.deg and v.knots:
            curves[cname] = (v.deg, list(v.knots), cvs)
    pcurves: dict[str, tuple[str, str, list[tuple[object, ...]]]] = {}
    for pname, d in defs.get("pcurve", {}).items():
        pv = d.value
        keys = []
        for k in pv.cvs or []:
            kd = defs["pv"].get(k)
            if kd is not None and len(kd.value.values) == 8:
                keys.append(tuple(kd.value.values))
        pcurves[pname] = (pv.pre, pv.post, keys)
    return RenderScene(
        items,
        materials,
        fullspace,
        cameras,
        lights,
        channels,
        curves,
        pcurves,
        {},
        name,
        errors,
        skipped,
    )


@dataclass
class SceneMesh:
    """World-space triangles of the items for one view, with what shading needs per triangle."""

    tris: np.ndarray  # (T, 3, 3)
    item: np.ndarray  # (T,) index into RenderScene.items
    material: np.ndarray  # (T,) index into RenderScene.materials
    normal: np.ndarray  # (T, 3) unit geometric normal (right-hand winding)
    smooth: np.ndarray  # (T,) use the analytic normal of the item (curved surfaces)
    visible: np.ndarray  # (T,) inside the primary view (others only cast shadows)
    placements: dict[int, np.ndarray] = field(default_factory=dict)  # item -> canonical->world
    _soa: np.ndarray | None = None
    #: Derived per-mesh structures (the Embree scene), built on first use.
    caches: dict[str, object] = field(default_factory=dict)

    def world_soa(self) -> np.ndarray:
        """The triangles as (3 coordinates, 3 corners, T) contiguous arrays (kept)."""
        if self._soa is None:
            self._soa = np.ascontiguousarray(self.tris.transpose(2, 1, 0))
        return self._soa


def item_sphere(it: Item, transform: np.ndarray) -> tuple[np.ndarray, float]:
    """Bounding sphere (centre, radius) of an item in world coordinates."""
    lo, hi = it.shape.bounds()
    if it.shape.kind in ("face", "prism"):
        pts = it.shape.poly.local_points if it.shape.poly is not None else np.zeros((1, 3))
        if it.shape.kind == "prism":
            length = it.shape.params["length"]
            assert it.shape.poly is not None
            pts = np.vstack([pts, pts - length * it.shape.poly.axes[2]])
        w = affine(pts, transform)
        c = 0.5 * (w.min(axis=0) + w.max(axis=0))
        return c, float(np.max(np.linalg.norm(w - c, axis=1)))
    place = transform @ it.shape.frame
    c = place[:3, :3] @ (0.5 * (lo + hi)) + place[:3, 3]
    smax = float(np.linalg.svd(place[:3, :3], compute_uv=False)[0])
    return c, ellipsoid_radius(it.shape) * smax


def in_view(cam: Camera, centre: np.ndarray, radius: float) -> bool:
    """Conservative: False only when the bounding sphere lies wholly outside the frustum."""
    q = cam.to_camera(centre[None, :])[0]
    if q[2] < -radius:
        return False
    for t, a in ((cam.tan_h, q[0]), (cam.tan_v, q[1])):
        k = 1.0 / math.sqrt(1.0 + t * t)  # plane normal scale
        if (abs(a) - t * q[2]) * k > radius:
            return False
    return True


def build_mesh(
    scene: RenderScene,
    cam: Camera,
    tolerance_px: float,
    *,
    transforms: dict[int, np.ndarray] | None = None,
    need_hidden: bool = True,
    budget: int = 2_000_000,
) -> SceneMesh:
    """Tessellate the scene for `cam` at `tolerance_px` pixels.

    `transforms` replaces the world matrix of some items (animation). Items outside the
    view are tessellated at the coarsest count when `need_hidden` (they cast shadows), and
    left out otherwise.
    """
    transforms = transforms or {}
    chosen: list[tuple[int, Primitive, Shape]] = []
    coarse: list[tuple[int, Primitive, Shape]] = []
    flat = _flat_part(scene)
    curved = scene.grids.get("__curved__")
    if curved is None:
        curved = [
            i
            for i, it in enumerate(scene.items)
            if it.shape.kind not in FLAT_KINDS and not (it.medium is not None and it.shape.solid)
        ]
        scene.grids["__curved__"] = curved
    moved = [i for i in transforms if scene.items[i].shape.kind in FLAT_KINDS]
    if not curved and not moved:
        return flat  # flat shapes do not depend on the view: one mesh per scene
    if moved and len(flat.item):
        keep = ~np.isin(flat.item, np.asarray(moved, dtype=np.int64))
        flat = SceneMesh(
            flat.tris[keep],
            flat.item[keep],
            flat.material[keep],
            flat.normal[keep],
            flat.smooth[keep],
            flat.visible[keep],
        )
    for i in sorted(set(curved) | set(moved)):
        it = scene.items[i]
        prim = it.prim
        if it.medium is not None and it.shape.solid:
            continue  # a medium's boundary is no surface (see media.py)
        if i in transforms:
            prim = dataclasses.replace(prim, transform=transforms[i])
            prim.mirrored = bool(np.linalg.det(transforms[i][:3, :3]) < 0)
        c, r = item_sphere(it, np.asarray(prim.transform, dtype=np.float64))
        if in_view(cam, c, r):
            chosen.append((i, prim, it.shape))
        elif need_hidden:
            coarse.append((i, prim, it.shape))
    tol = Tolerance.pixels(
        tolerance_px,
        distance=1.0,
        vfov_deg=min(179.0, cam.vfov_deg),
        image_px=cam.height,
        eye=tuple(float(x) for x in cam.eye),
        n_max=512,
        budget=budget,
    )
    planned, _ = plan(chosen, tol)
    if coarse:
        far, _ = plan(coarse, Tolerance.relative(0.5, n_max=8))
        planned += far
    n_visible = len(planned) - (len(far) if coarse else 0)
    tris: list[np.ndarray] = []
    item_ids: list[np.ndarray] = []
    smooth: list[np.ndarray] = []
    vis: list[np.ndarray] = []
    placements: dict[int, np.ndarray] = {}
    for k, p in enumerate(planned):
        mesh = _render_mesh(p)
        if len(mesh.faces) == 0:
            continue
        t = mesh.vertices[mesh.faces]
        tris.append(t)
        item_ids.append(np.full(len(t), p.index, dtype=np.int64))
        vis.append(np.full(len(t), k < n_visible))
        kind = p.shape.kind
        if kind in ("sph", "torus"):
            smooth.append(np.ones(len(t), dtype=bool))
        elif kind == "cone":
            # Caps have all three canonical z equal; walls span both ends.
            zc = _canonical_z(p)
            smooth.append(~np.all(zc == zc[:, :1], axis=1))
        else:
            smooth.append(np.zeros(len(t), dtype=bool))
        if kind in ("sph", "torus", "cone"):
            placements[p.index] = np.asarray(p.prim.transform, dtype=np.float64) @ p.shape.frame
    if not tris:
        return SceneMesh(
            flat.tris, flat.item, flat.material, flat.normal, flat.smooth, flat.visible, placements
        )
    curved_t = np.concatenate(tris)
    curved_items = np.concatenate(item_ids)
    return SceneMesh(
        np.concatenate([curved_t, flat.tris]),
        np.concatenate([curved_items, flat.item]),
        np.concatenate([_materials(scene)[curved_items], flat.material]),
        np.concatenate([_normals(curved_t), flat.normal]),
        np.concatenate([*smooth, flat.smooth]),
        np.concatenate([*vis, flat.visible]),
        placements,
    )


def _materials(scene: RenderScene) -> np.ndarray:
    return np.array([it.material for it in scene.items], dtype=np.int64)


def _normals(t: np.ndarray) -> np.ndarray:
    """Unit geometric normals (right-hand winding) of (T, 3, 3) triangles, zero if degenerate."""
    n = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
    ln = np.linalg.norm(n, axis=1, keepdims=True)
    return np.asarray(np.divide(n, ln, out=np.zeros_like(n), where=ln > 0))


#: Shapes whose mesh does not depend on the tolerance: tessellated once per scene.
FLAT_KINDS = ("face", "prism", "box")


def _flat_part(scene: RenderScene) -> SceneMesh:
    """The world triangles of every flat item (cached on the scene). They stay in whatever
    the view: the z-buffer and Embree cull out-of-view triangles in their own setup."""
    cached = scene.grids.get("__flat__")
    if cached is None:
        items = [
            (i, it.prim, it.shape)
            for i, it in enumerate(scene.items)
            if it.shape.kind in FLAT_KINDS and not (it.medium is not None and it.shape.solid)
        ]
        planned, _ = plan(items, Tolerance.relative(1e-3))
        parts = [(mesh_planned(p), p.index) for p in planned]
        parts = [(m, i) for m, i in parts if len(m.faces)]
        if parts:
            tris = np.concatenate([m.vertices[m.faces] for m, _ in parts])
            ids = np.concatenate([np.full(len(m.faces), i, dtype=np.int64) for m, i in parts])
        else:
            tris, ids = np.zeros((0, 3, 3)), np.zeros(0, dtype=np.int64)
        cached = SceneMesh(
            tris,
            ids,
            _materials(scene)[ids] if len(ids) else ids,
            _normals(tris),
            np.zeros(len(ids), dtype=bool),
            np.ones(len(ids), dtype=bool),
        )
        scene.grids["__flat__"] = cached
    assert isinstance(cached, SceneMesh)
    return cached


def _area_scale(n: int) -> float:
    """Radial scale that gives an inscribed n-gon the perimeter (so the mean width over all
    directions) of its circle: silhouettes seen from any side are then unbiased."""
    x = math.pi / n
    return x / math.sin(x)


def _render_mesh(p: Planned) -> Mesh:
    """The planned mesh, with curved shapes scaled radially so that their facets lie as much
    outside the true surface as inside: an inscribed mesh loses area on every silhouette,
    which the unbiased one does not (the deviation stays within the planned tolerance)."""
    kind = p.shape.kind
    if kind not in ("sph", "cone", "torus", "ring"):
        return mesh_planned(p)
    mesh = build(p.shape, p.segments)
    v = mesh.vertices.copy()
    if kind == "sph":
        v *= _area_scale(p.segments.n)
    elif kind in ("cone", "ring"):
        v[:, :2] *= _area_scale(p.segments.n)
    else:
        R = p.shape.params["R"]  # noqa: N806
        rho = np.hypot(v[:, 0], v[:, 1])
        # Tube section about its centre circle, then the sweep about the axis.
        tube = (rho - R) * _area_scale(p.segments.nv)
        scale = np.where(rho > 0, (R + tube) / np.where(rho > 0, rho, 1.0), 0.0)
        v[:, 0] *= scale * _area_scale(p.segments.n)
        v[:, 1] *= scale * _area_scale(p.segments.n)
        v[:, 2] *= _area_scale(p.segments.nv)
    placement = np.asarray(p.prim.transform, dtype=np.float64) @ p.shape.frame
    return place(Mesh(v, mesh.faces), placement, p.prim.mirrored)


def _canonical_z(p: Planned) -> np.ndarray:
    """Canonical z of each triangle corner of a planned cone (to tell caps from walls)."""
    m = build(p.shape, p.segments)
    return np.asarray(m.vertices[m.faces][:, :, 2])
