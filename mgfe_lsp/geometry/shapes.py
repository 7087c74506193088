"""Canonical shapes: what a valid primitive is, in its own frame.

The analytic checks turn each valid `Primitive` into a `Shape`: parameters in a canonical
frame (centre or base at the origin, axis along +z, all sizes positive, orientation kept
in `sign`) plus the rigid `frame` that puts the canonical shape back into the primitive's
local coordinates. Tessellation happens in the canonical frame, so a sphere at 1e9 is
built around the origin and only the final placement meets the large coordinates.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from mgfe_lsp.geometry.polygon import PolygonAnalysis

#: Kinds of canonical shape, and which keywords produce them.
KINDS = {
    "sph": "sph",
    "cyl": "cone",
    "cone": "cone",
    "torus": "torus",
    "ring": "ring",
    "rectprism": "box",
    "prism": "prism",
    "f": "face",
    "fh": "face",
}


Rows3 = tuple[tuple[float, float, float], tuple[float, float, float], tuple[float, float, float]]


def axes_rows(w: Sequence[float]) -> Rows3:
    """mgflib's `make_axes`: a right-handed frame (u, v, w), the columns of the rows returned.

    v starts as the first coordinate axis with |w_i| < 0.6, u = v x w, v = w x u, so our
    seams sit where mgflib's do.
    """
    # Plain floats, no generators: np.cross and np.linalg.norm cost ~20 us a call on
    # 3-vectors (one per cylinder, cone, ring and torus of a scene); the arithmetic is the same.
    wx, wy, wz = float(w[0]), float(w[1]), float(w[2])
    n = math.sqrt(wx * wx + wy * wy + wz * wz)
    if not 0.0 < n < math.inf:
        # The squares overflow (a normal of 1e200 is a direction too) or underflow: scale by
        # the largest component first. Only then, so that every other frame stays as it was.
        s = max(abs(wx), abs(wy), abs(wz))
        if 0.0 < s < math.inf:
            wx, wy, wz = wx / s, wy / s, wz / s
            n = math.sqrt(wx * wx + wy * wy + wz * wz)
    wx, wy, wz = wx / n, wy / n, wz / n
    if abs(wx) < 0.6:
        vx, vy, vz = 1.0, 0.0, 0.0
    elif abs(wy) < 0.6:
        vx, vy, vz = 0.0, 1.0, 0.0
    elif abs(wz) < 0.6:
        vx, vy, vz = 0.0, 0.0, 1.0
    else:
        raise ValueError(f"no axis of ({wx}, {wy}, {wz}) is below 0.6")
    # The full products, zeros included: they fix the signs of the frame's zeros.
    ux, uy, uz = vy * wz - vz * wy, vz * wx - vx * wz, vx * wy - vy * wx
    n = math.sqrt(ux * ux + uy * uy + uz * uz)
    ux, uy, uz = ux / n, uy / n, uz / n
    vx, vy, vz = wy * uz - wz * uy, wz * ux - wx * uz, wx * uy - wy * ux
    return (ux, vx, wx), (uy, vy, wy), (uz, vz, wz)


def rigid(rotation: np.ndarray, origin: np.ndarray) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3] = rotation
    m[:3, 3] = origin
    return m


#: The identity rotation, for `rigid_rows`.
IDENTITY: Rows3 = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))


def rigid_rows(rotation: Rows3, origin: Sequence[float]) -> np.ndarray:
    """`rigid` from plain floats: one array built from a list (about 2 us) instead of
    np.eye and two slice assignments (about 6 us); the same values."""
    (a, b, c), (d, e, f), (g, h, i) = rotation
    x, y, z = origin
    return np.array([[a, b, c, x], [d, e, f, y], [g, h, i, z], [0.0, 0.0, 0.0, 1.0]])


#: Above this a placed coordinate is left to numpy's corner-by-corner computation, which
#: decides (as it always has) whether it overflows to inf or to nan.
_PLAIN_LIMIT = 1e300


def curved_world_box(
    shape: Shape, transform_rows: Sequence[Sequence[float]]
) -> tuple[list[float], list[float]] | None:
    """Centre and half-extents of the world box of a sph, cone, torus or ring, in floats.

    The box of `shape.bounds()` placed by the transform (its 3x4 `transform_rows`), as
    `plan.world_bounds` computes it from the eight corners, up to rounding: a canonical box
    symmetric about the z axis, centred at (0, 0, mz) with half-extents (hx, hx, hz), lands
    at centre P (0, 0, mz) + p with half-extents |P| (hx, hx, hz). None for the other kinds,
    and when a value passes 1e300 or is not finite (overflow: the caller uses numpy).
    """
    p = shape.params
    kind = shape.kind
    if kind == "sph":
        mz, hx, hz = 0.0, p["r"], p["r"]
    elif kind == "cone":
        mz = hz = 0.5 * p["h"]
        hx = max(p["r1"], p["r2"])
    elif kind == "torus":
        mz, hx, hz = 0.0, p["R"] + p["r"], p["r"]
    elif kind == "ring":
        mz, hx, hz = 0.0, p["rmax"], 0.0
    else:
        return None
    f0, f1, f2 = shape.frame.tolist()[:3]
    centre = []
    half = []
    for t0, t1, t2, t3 in transform_rows:
        # Row i of placement = transform @ frame, then the box through it.
        a = t0 * f0[0] + t1 * f1[0] + t2 * f2[0]
        b = t0 * f0[1] + t1 * f1[1] + t2 * f2[1]
        c = t0 * f0[2] + t1 * f1[2] + t2 * f2[2]
        ci = c * mz + (t0 * f0[3] + t1 * f1[3] + t2 * f2[3] + t3)
        ei = (abs(a) + abs(b)) * hx + abs(c) * hz
        if not abs(ci) + ei <= _PLAIN_LIMIT:  # also false for nan
            return None
        centre.append(ci)
        half.append(ei)
    return centre, half


def _r(x: float) -> float:
    """Round to 9 significant digits: the resolution of the confirmation cache key."""
    return float(f"{x:.9g}")


@dataclass
class Shape:
    """A checked primitive in canonical form.

    params by kind (all lengths positive, canonical units = local units):
      sph: r | cone: r1 (at z=0), r2 (at z=h), h | torus: R, r, horn (0/1)
      ring: rmin, rmax (facing +z) | box: sx, sy, sz (centred) | prism: length (signed,
      extruded towards -z) with `poly` | face: `poly`.
    """

    kind: str
    keyword: str
    frame: np.ndarray  # 4x4, canonical -> primitive-local
    sign: int  # +1 outward normals, -1 inward
    closed: bool
    params: dict[str, float]
    poly: PolygonAnalysis | None = None
    #: Characteristic lengths (canonical units) whose loss would change the shape.
    features: list[float] = field(default_factory=list)
    #: `world_box`'s last answer and the transform object it was for.
    _world: tuple[np.ndarray, tuple[list[float], list[float]] | None] | None = field(
        default=None, init=False, repr=False, compare=False
    )

    def world_box(
        self, transform: np.ndarray, transform_rows: Sequence[Sequence[float]]
    ) -> tuple[list[float], list[float]] | None:
        """`curved_world_box` under `transform` (`transform_rows`: its 3x4 as lists),
        remembered for that matrix object: the precision check computes it and the plan of a
        relative tolerance asks again."""
        cached = self._world
        if cached is not None and cached[0] is transform:
            return cached[1]
        box = curved_world_box(self, transform_rows)
        self._world = (transform, box)
        return box

    @property
    def solid(self) -> bool:
        return self.closed and self.kind in ("sph", "cone", "torus", "box", "prism")

    @property
    def size(self) -> float:
        """Largest extent, the unit of the normalised shape."""
        p = self.params
        # The curved kinds in floats (the confirmation cache keys every solid by its size):
        # the same values as hi - lo of their bounds, which double a radius exactly.
        if self.kind == "sph":
            return 2.0 * p["r"]
        if self.kind == "cone":
            return max(2.0 * max(p["r1"], p["r2"]), p["h"])
        if self.kind == "torus":
            return max(2.0 * (p["R"] + p["r"]), 2.0 * p["r"])
        if self.kind == "ring":
            return 2.0 * p["rmax"]
        lo, hi = self.bounds()
        return float(np.max(hi - lo))

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Axis-aligned bounds in canonical coordinates."""
        p = self.params
        if self.kind == "sph":
            r = p["r"]
            return np.full(3, -r), np.full(3, r)
        if self.kind == "cone":
            m = max(p["r1"], p["r2"])
            return np.array([-m, -m, 0.0]), np.array([m, m, p["h"]])
        if self.kind == "torus":
            a = p["R"] + p["r"]
            return np.array([-a, -a, -p["r"]]), np.array([a, a, p["r"]])
        if self.kind == "ring":
            m = p["rmax"]
            return np.array([-m, -m, 0.0]), np.array([m, m, 0.0])
        if self.kind == "box":
            h = 0.5 * np.array([p["sx"], p["sy"], p["sz"]])
            return -h, h
        assert self.poly is not None
        pts = self.poly.points
        if self.kind == "prism":
            pts = np.vstack([pts, pts - np.array([0.0, 0.0, p["length"]])])
        return pts.min(axis=0), pts.max(axis=0)

    def placement(self, transform: np.ndarray) -> np.ndarray:
        placed: np.ndarray = transform @ self.frame
        return placed

    def key(self) -> tuple[object, ...]:
        """The shape normalised by translation, rotation and scale (cache key)."""
        p = self.params
        s = self.size
        if self.kind == "sph":
            return ("sph", self.sign)
        if self.kind == "cone":
            return (
                "cone",
                self.sign,
                self.closed,
                _r(p["r1"] / s),
                _r(p["r2"] / s),
                _r(p["h"] / s),
            )
        if self.kind == "torus":
            return ("torus", self.sign, int(p["horn"]), _r(p["r"] / p["R"]))
        if self.kind == "ring":
            return ("ring", _r(p["rmin"] / p["rmax"]))
        if self.kind == "box":
            return ("box", _r(p["sx"] / s), _r(p["sy"] / s), _r(p["sz"] / s))
        assert self.poly is not None
        pts = tuple(_r(x / s) for x in self.poly.points.ravel())
        contours = tuple(tuple(int(i) for i in c) for c in self.poly.contours)
        length = _r(p.get("length", 0.0) / s)
        return (self.kind, self.sign, self.closed, length, pts, contours)


def ellipsoid_radius(shape: Shape) -> float:
    """Radius of the canonical bounding sphere about the canonical origin."""
    lo, hi = shape.bounds()
    return float(math.sqrt(max(np.sum(lo * lo), np.sum(hi * hi))))
