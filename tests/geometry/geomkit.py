"""Builders for `Primitive` records in tests (no parser involved)."""

from __future__ import annotations

import itertools
import math

import numpy as np

from mgfe_lsp.semantics.scene import MaterialState, Primitive, Vertex

_ids = itertools.count()

Vec = tuple[float, float, float]


def vertex(point, normal=None, name: str | None = None) -> Vertex:
    p = tuple(float(x) for x in point)
    n = None if normal is None else tuple(float(x) for x in normal)
    return Vertex(name or f"v{next(_ids)}", p, n)  # type: ignore[arg-type]


def prim(
    keyword: str,
    vertices: list[Vertex],
    numbers: list[float],
    *,
    transform: np.ndarray | None = None,
    closed: bool = True,
    holes: list[int] | None = None,
    material: MaterialState | None = None,
    start: int = 0,
) -> Primitive:
    t = np.eye(4) if transform is None else np.asarray(transform, dtype=np.float64)
    mirrored = bool(np.linalg.det(t[:3, :3]) < 0)
    return Primitive(
        keyword=keyword,
        vertices=vertices,
        numbers=[float(x) for x in numbers],
        transform=t,
        mirrored=mirrored,
        closed=closed,
        path="scene.mgfe",
        start=start,
        end=start + 10,
        material=material,
        holes=list(holes or []),
    )


def sph(r: float, c=(0, 0, 0), **kw) -> Primitive:
    return prim("sph", [vertex(c)], [r], **kw)


def cyl(r: float, a=(0, 0, 0), b=(0, 0, 1), **kw) -> Primitive:
    return prim("cyl", [vertex(a), vertex(b)], [r], **kw)


def cone(r1: float, r2: float, a=(0, 0, 0), b=(0, 0, 1), **kw) -> Primitive:
    return prim("cone", [vertex(a), vertex(b)], [r1, r2], **kw)


def torus(rmin: float, rmax: float, c=(0, 0, 0), n=(0, 0, 1), **kw) -> Primitive:
    return prim("torus", [vertex(c, n)], [rmin, rmax], **kw)


def ring(rmin: float, rmax: float, c=(0, 0, 0), n=(0, 0, 1), **kw) -> Primitive:
    return prim("ring", [vertex(c, n)], [rmin, rmax], **kw)


def rectprism(lo, hi, **kw) -> Primitive:
    return prim("rectprism", [vertex(lo), vertex(hi)], [], **kw)


def polygon_vertices(points, names=None) -> list[Vertex]:
    pts = [tuple(p) + (0.0,) * (3 - len(p)) for p in points]
    names = names or [None] * len(pts)
    return [vertex(p, name=n) for p, n in zip(pts, names, strict=True)]


def prism(points, length: float, names=None, **kw) -> Primitive:
    return prim("prism", polygon_vertices(points, names), [length], **kw)


def face(points, names=None, **kw) -> Primitive:
    return prim("f", polygon_vertices(points, names), [], **kw)


def face_holes(outline, *holes, **kw) -> Primitive:
    pts = list(outline)
    starts = []
    for h in holes:
        starts.append(len(pts))
        pts.extend(h)
    return prim("fh", polygon_vertices(pts), [], holes=starts, **kw)


def rotation(axis: Vec, angle: float) -> np.ndarray:
    a = np.asarray(axis, dtype=np.float64)
    a = a / np.linalg.norm(a)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    r = np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * (k @ k)
    m = np.eye(4)
    m[:3, :3] = r
    return m


def translation(t: Vec) -> np.ndarray:
    m = np.eye(4)
    m[:3, 3] = t
    return m


def scaling(s: float | Vec) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3] = np.diag(np.broadcast_to(np.asarray(s, dtype=np.float64), 3))
    return m


def codes(diags) -> list[str]:
    return sorted(d.code for d in diags)
