"""Canonical shapes: what a valid primitive is, in its own frame.

The analytic checks turn each valid `Primitive` into a `Shape`: parameters in a canonical
frame (centre or base at the origin, axis along +z, all sizes positive, orientation kept
in `sign`) plus the rigid `frame` that puts the canonical shape back into the primitive's
local coordinates. Tessellation happens in the canonical frame, so a sphere at 1e9 is
built around the origin and only the final placement meets the large coordinates.
"""

from __future__ import annotations

import math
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


def make_axes(w: np.ndarray) -> np.ndarray:
    """mgflib's `make_axes`: a right-handed frame (u, v, w) as the columns of a 3x3 matrix.

    v starts as the first coordinate axis with |w_i| < 0.6, u = v x w, v = w x u, so our
    seams sit where mgflib's do.
    """
    # Plain floats: np.cross and np.linalg.norm cost ~20 us a call on 3-vectors (one per
    # cylinder, cone and ring of a scene); the arithmetic is the same.
    wx, wy, wz = (float(c) for c in w)
    n = math.sqrt(wx * wx + wy * wy + wz * wz)
    wx, wy, wz = wx / n, wy / n, wz / n
    i = next(i for i, c in enumerate((wx, wy, wz)) if abs(c) < 0.6)
    vx, vy, vz = (1.0 if i == 0 else 0.0), (1.0 if i == 1 else 0.0), (1.0 if i == 2 else 0.0)
    ux, uy, uz = vy * wz - vz * wy, vz * wx - vx * wz, vx * wy - vy * wx
    n = math.sqrt(ux * ux + uy * uy + uz * uz)
    ux, uy, uz = ux / n, uy / n, uz / n
    vx, vy, vz = wy * uz - wz * uy, wz * ux - wx * uz, wx * uy - wy * ux
    return np.array([[ux, vx, wx], [uy, vy, wy], [uz, vz, wz]])


def rigid(rotation: np.ndarray, origin: np.ndarray) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3] = rotation
    m[:3, 3] = origin
    return m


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

    @property
    def solid(self) -> bool:
        return self.closed and self.kind in ("sph", "cone", "torus", "box", "prism")

    @property
    def size(self) -> float:
        """Largest extent, the unit of the normalised shape."""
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
