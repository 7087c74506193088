"""Float64 tessellators for canonical shapes, and their placement.

All builders work in the canonical frame of `shapes.Shape` with positive sizes and outward
(counter-clockwise seen from outside) triangles; `sign < 0` flips the winding afterwards,
and so does a mirroring placement. Vertices are shared wherever the surface is continuous
(seams around an axis, polygon vertices identified by MGF name), so a closed shape is a
closed 2-manifold and nothing needs welding.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mgfe_lsp.geometry.polygon import triangulate
from mgfe_lsp.geometry.shapes import Shape


@dataclass
class Mesh:
    vertices: np.ndarray  # (n, 3) float64
    faces: np.ndarray  # (m, 3) int64

    def flipped(self) -> Mesh:
        return Mesh(self.vertices, self.faces[:, ::-1].copy())

    def signed_volume(self) -> float:
        """Divergence-theorem volume about the centroid (robust far from the origin)."""
        v = self.vertices - self.vertices.mean(axis=0)
        a, b, c = v[self.faces[:, 0]], v[self.faces[:, 1]], v[self.faces[:, 2]]
        return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)

    def area(self) -> float:
        v = self.vertices
        a, b, c = v[self.faces[:, 0]], v[self.faces[:, 1]], v[self.faces[:, 2]]
        return float(0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1).sum())


def _ring(radius: float, z: float, n: int) -> np.ndarray:
    t = np.arange(n) * (2.0 * math.pi / n)
    return np.column_stack([radius * np.cos(t), radius * np.sin(t), np.full(n, z)])


def _band(a0: int, b0: int, n: int) -> np.ndarray:
    """Two triangles per quad between ring a (start index a0) and ring b, both CCW about +z.

    Outward when ring a lies above ring b on a surface whose outside is away from the axis.
    """
    j = np.arange(n)
    k = (j + 1) % n
    t1 = np.column_stack([a0 + j, b0 + j, b0 + k])
    t2 = np.column_stack([a0 + j, b0 + k, a0 + k])
    return np.vstack([t1, t2])


def _fan(apex: int, r0: int, n: int, up: bool) -> np.ndarray:
    """Triangles from an apex to a CCW ring; `up` makes them face +z when the ring is flat."""
    j = np.arange(n)
    k = (j + 1) % n
    a = np.full(n, apex)
    return np.column_stack([a, r0 + j, r0 + k] if up else [a, r0 + k, r0 + j])


def sphere(r: float, n: int) -> Mesh:
    """UV sphere: n segments around +z, n/2 bands pole to pole (n even)."""
    bands = n // 2
    theta = np.arange(1, bands) * (math.pi / bands)
    rings = [_ring(r * math.sin(t), r * math.cos(t), n) for t in theta]
    v = np.vstack([[[0.0, 0.0, r]], *rings, [[0.0, 0.0, -r]]])
    south = len(v) - 1
    faces = [_fan(0, 1, n, up=True)]
    for b in range(bands - 2):
        faces.append(_band(1 + b * n, 1 + (b + 1) * n, n))
    faces.append(_fan(south, 1 + (bands - 2) * n, n, up=False))
    return Mesh(v, np.vstack(faces).astype(np.int64))


def frustum(r1: float, r2: float, h: float, n: int, closed: bool) -> Mesh:
    """Cone or cylinder from z=0 (radius r1) to z=h (radius r2); a zero radius is an apex."""
    parts: list[np.ndarray] = []
    faces: list[np.ndarray] = []
    count = 0

    def add(points: np.ndarray) -> int:
        nonlocal count
        parts.append(points)
        start = count
        count += len(points)
        return start

    bottom = add(_ring(r1, 0.0, n)) if r1 > 0 else add(np.zeros((1, 3)))
    top = add(_ring(r2, h, n)) if r2 > 0 else add(np.array([[0.0, 0.0, h]]))
    if r1 > 0 and r2 > 0:
        faces.append(_band(top, bottom, n))
    elif r2 > 0:  # apex at the bottom
        faces.append(_fan(bottom, top, n, up=False))
    else:  # apex at the top
        faces.append(_fan(top, bottom, n, up=True))
    if closed:
        if r1 > 0:
            faces.append(_fan(add(np.zeros((1, 3))), bottom, n, up=False))
        if r2 > 0:
            faces.append(_fan(add(np.array([[0.0, 0.0, h]])), top, n, up=True))
    return Mesh(np.vstack(parts), np.vstack(faces).astype(np.int64))


def torus(major: float, minor: float, nu: int, nv: int, horn: bool) -> Mesh:
    """nu segments around +z, nv around the tube (starting at the outer equator).

    For a horn torus (R = r) nv is made even so one tube vertex sits on the axis; that
    ring collapses into two apex vertices at the origin (one closing the upper half, one the
    lower), which keeps every vertex manifold: the surface is a sphere pinched at a point.
    """
    if horn and nv % 2:
        nv += 1
    u = np.arange(nu) * (2.0 * math.pi / nu)
    v = np.arange(nv) * (2.0 * math.pi / nv)
    rho = major + minor * np.cos(v)
    z = minor * np.sin(v)
    grid = np.stack(
        [np.outer(np.cos(u), rho), np.outer(np.sin(u), rho), np.broadcast_to(z, (nu, nv))], -1
    )  # (nu, nv, 3)
    i = np.arange(nu)[:, None]
    j = np.arange(nv)[None, :]
    a = i * nv + j
    b = ((i + 1) % nu) * nv + j
    c = ((i + 1) % nu) * nv + (j + 1) % nv
    d = i * nv + (j + 1) % nv
    t1 = np.stack([a, b, c], -1).reshape(-1, 3)
    t2 = np.stack([a, c, d], -1).reshape(-1, 3)
    verts = grid.reshape(-1, 3)
    if not horn:
        return Mesh(verts.copy(), np.vstack([t1, t2]).astype(np.int64))
    jh = nv // 2
    upper, lower = nu * nv, nu * nv + 1
    f = np.vstack([t1, t2])
    # The quad row a triangle came from decides which apex its axis vertex becomes.
    row = np.concatenate([np.broadcast_to(j, (nu, nv)).ravel()] * 2)[:, None]
    on_axis = (f % nv) == jh
    f = np.where(on_axis & (row == jh - 1), upper, f)
    f = np.where(on_axis & (row == jh), lower, f)
    keep = (f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 0] != f[:, 2])
    f = f[keep]
    verts = np.vstack([verts, np.zeros((2, 3))])
    # Drop the unused axis ring and compact the indices.
    used = np.unique(f)
    new_index = np.full(len(verts), -1, dtype=np.int64)
    new_index[used] = np.arange(len(used))
    return Mesh(verts[used], new_index[f])


def ring(rmin: float, rmax: float, n: int) -> Mesh:
    """Disc (rmin = 0) or annulus in z=0, facing +z."""
    outer = _ring(rmax, 0.0, n)
    if rmin == 0:
        v = np.vstack([np.zeros((1, 3)), outer])
        return Mesh(v, _fan(0, 1, n, up=True).astype(np.int64))
    v = np.vstack([outer, _ring(rmin, 0.0, n)])
    j = np.arange(n)
    k = (j + 1) % n
    t1 = np.column_stack([n + j, j, k])
    t2 = np.column_stack([n + j, k, n + k])
    return Mesh(v, np.vstack([t1, t2]).astype(np.int64))


_BOX_FACES = np.array(
    [
        [0, 2, 1],
        [0, 3, 2],
        [4, 5, 6],
        [4, 6, 7],
        [0, 1, 5],
        [0, 5, 4],
        [1, 2, 6],
        [1, 6, 5],
        [2, 3, 7],
        [2, 7, 6],
        [3, 0, 4],
        [3, 4, 7],
    ],
    dtype=np.int64,
)


def box(sx: float, sy: float, sz: float) -> Mesh:
    """Axis-aligned box centred on the origin, outward."""
    h = 0.5 * np.array([sx, sy, sz])
    corners = np.array(
        [
            [-1, -1, -1],
            [1, -1, -1],
            [1, 1, -1],
            [-1, 1, -1],
            [-1, -1, 1],
            [1, -1, 1],
            [1, 1, 1],
            [-1, 1, 1],
        ],
        dtype=np.float64,
    )
    return Mesh(corners * h, _BOX_FACES.copy())


def _cap(shape: Shape) -> np.ndarray:
    poly = shape.poly
    assert poly is not None
    xy = poly.points[:, :2] / (poly.extent if poly.extent > 0 else 1.0)
    return triangulate(xy, poly.contours, poly.convex)


def face(shape: Shape, local: bool = False) -> Mesh:
    """A planar polygon with holes, facing +z (its right-hand normal).

    `local` gives the vertices exactly as written (primitive-local coordinates) instead of
    in the canonical frame, so faces sharing MGF vertices share exact positions.
    """
    poly = shape.poly
    assert poly is not None
    pts = poly.local_points if local else poly.points
    return Mesh(pts.copy(), _cap(shape))


def prism(shape: Shape, local: bool = False) -> Mesh:
    """The written face faces +z (outward); the solid extends to z - length.

    Walls are built only on contour edges, so the seam edges of a seamed base carry no
    wall and a base with a hole gives a genus-1 solid. A negative length extrudes upwards
    with the same construction, which comes out inside-out: inward normals, as MGF says.
    """
    poly = shape.poly
    assert poly is not None
    length = shape.params["length"]
    if local:
        base = poly.local_points
        top = base - length * poly.axes[2]
    else:
        base = poly.points
        top = base - np.array([0.0, 0.0, length])
    p = len(base)
    cap = _cap(shape)
    walls = []
    for c in poly.contours:
        a = c
        b = np.roll(c, -1)
        walls.append(np.column_stack([b, a, a + p]))
        walls.append(np.column_stack([b, a + p, b + p]))
    faces = np.vstack([cap, cap[:, ::-1] + p, *walls]).astype(np.int64)
    return Mesh(np.vstack([base, top]), faces)


@dataclass(frozen=True)
class Segments:
    """Segment counts for one shape: `n` around (sph/cone/ring; nu for torus) and `nv`."""

    n: int = 0
    nv: int = 0


def predicted_triangles(shape: Shape, seg: Segments) -> int:
    """Triangle count of `build(shape, seg)`, computed without building anything."""
    p = shape.params
    n = seg.n
    if shape.kind == "sph":
        return n * n - 2 * n
    if shape.kind == "cone":
        nonzero = (p["r1"] > 0) + (p["r2"] > 0)
        walls = 2 * n if nonzero == 2 else n
        return walls + (nonzero * n if shape.closed else 0)
    if shape.kind == "torus":
        nv = seg.nv + (seg.nv % 2 if p["horn"] else 0)
        return 2 * n * nv - (2 * n if p["horn"] else 0)
    if shape.kind == "ring":
        return n if p["rmin"] == 0 else 2 * n
    if shape.kind == "box":
        return 12
    assert shape.poly is not None
    cap = shape.poly.cap_triangles
    verts = sum(len(c) for c in shape.poly.contours)
    return cap if shape.kind == "face" else 2 * cap + 2 * verts


def build(shape: Shape, seg: Segments) -> Mesh:
    """The canonical mesh of `shape` with its orientation sign applied."""
    p = shape.params
    if shape.kind == "sph":
        mesh = sphere(p["r"], seg.n)
    elif shape.kind == "cone":
        mesh = frustum(p["r1"], p["r2"], p["h"], seg.n, shape.closed)
    elif shape.kind == "torus":
        mesh = torus(p["R"], p["r"], seg.n, seg.nv, bool(p["horn"]))
    elif shape.kind == "ring":
        mesh = ring(p["rmin"], p["rmax"], seg.n)
    elif shape.kind == "box":
        mesh = box(p["sx"], p["sy"], p["sz"])
    elif shape.kind == "prism":
        return prism(shape)  # the sign lives in the length already
    else:
        return face(shape)
    return mesh.flipped() if shape.sign < 0 else mesh


def build_local(shape: Shape, seg: Segments) -> Mesh:
    """The mesh in primitive-local coordinates (polygons keep their written vertices)."""
    if shape.kind == "prism":
        return prism(shape, local=True)
    if shape.kind == "face":
        return face(shape, local=True)
    return place(build(shape, seg), shape.frame, mirrored=False)


def place(mesh: Mesh, placement: np.ndarray, mirrored: bool) -> Mesh:
    """Apply the 4x4 placement (column vectors); a mirroring placement reverses winding."""
    v = mesh.vertices @ placement[:3, :3].T + placement[:3, 3]
    f = mesh.faces[:, ::-1].copy() if mirrored else mesh.faces
    return Mesh(v, f)
