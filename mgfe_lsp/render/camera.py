"""Pinhole cameras: an MGFE `cam`, or one fitted to the scene's bounds.

Camera space has x to the right, y up and z along the view direction; the image plane is
z = 1, spanning [-tan_h, tan_h] x [-tan_v, tan_v]. Pixel (i, j) (column, row from the top)
covers [i, i+1] x [j, j+1] of the screen, which maps to that window.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mgfe_lsp.render.linalg import linear

DEFAULT_APERTURE = 45.0
#: Fitted view direction (from the scene towards the eye), z up as in Radiance practice.
FIT_DIRECTION = (1.0, -1.4, 0.9)


class CameraError(ValueError):
    """A camera that cannot be used (degenerate vectors, apertures out of range)."""


def _unit(v: np.ndarray) -> np.ndarray:
    n = float(np.linalg.norm(v))
    unit: np.ndarray = v / n
    return unit


@dataclass(frozen=True)
class Camera:
    eye: np.ndarray
    forward: np.ndarray
    right: np.ndarray
    up: np.ndarray
    tan_h: float
    tan_v: float
    width: int
    height: int
    name: str | None = None
    #: Distance to the near clipping plane (world units, along forward).
    near: float = 1e-9

    @classmethod
    def look_at(
        cls,
        eye: tuple[float, float, float] | np.ndarray,
        center: tuple[float, float, float] | np.ndarray,
        up: tuple[float, float, float] | np.ndarray | None = None,
        view: tuple[float, float] | None = None,
        width: int = 256,
        height: int = 256,
        name: str | None = None,
    ) -> Camera:
        """Camera at `eye` looking at `center`; `view` is (horizontal, vertical) aperture in
        degrees. The image is `width` x `height`; when its aspect differs from the apertures'
        the window grows in one direction so both apertures stay inside it."""
        e = np.asarray(eye, dtype=np.float64)
        c = np.asarray(center, dtype=np.float64)
        d = c - e
        if not (np.all(np.isfinite(d)) and float(np.linalg.norm(d)) > 0):
            raise CameraError("the eye and the centre of interest coincide")
        f = _unit(d)
        candidates = [np.asarray(up, dtype=np.float64)] if up is not None else []
        candidates += [np.array([0.0, 0.0, 1.0]), np.array([0.0, 1.0, 0.0]), np.eye(3)[0]]
        r = None
        for u in candidates:
            if not np.all(np.isfinite(u)) or float(np.linalg.norm(u)) == 0:
                continue
            x = np.cross(f, _unit(u))
            if float(np.linalg.norm(x)) > 1e-9:
                r = _unit(x)
                break
        assert r is not None  # one of three axes is never parallel to f
        upv = np.cross(r, f)
        h, v = view if view is not None else (DEFAULT_APERTURE, DEFAULT_APERTURE)
        for a in (h, v):
            if not (0.0 < a < 180.0):
                raise CameraError(f"aperture {a:g}° must be within (0°, 180°)")
        th, tv = math.tan(math.radians(h) / 2), math.tan(math.radians(v) / 2)
        aspect = width / height
        th, tv = max(th, tv * aspect), max(tv, th / aspect)
        return cls(e, f, r, upv, th, tv, int(width), int(height), name)

    @property
    def vfov_deg(self) -> float:
        return math.degrees(2.0 * math.atan(self.tan_v))

    @property
    def hfov_deg(self) -> float:
        return math.degrees(2.0 * math.atan(self.tan_h))

    def with_near(self, near: float) -> Camera:
        return Camera(
            self.eye,
            self.forward,
            self.right,
            self.up,
            self.tan_h,
            self.tan_v,
            self.width,
            self.height,
            self.name,
            near,
        )

    def resized(self, width: int, height: int) -> Camera:
        return Camera(
            self.eye,
            self.forward,
            self.right,
            self.up,
            self.tan_h,
            self.tan_v,
            width,
            height,
            self.name,
            self.near,
        )

    def to_camera(self, points: np.ndarray) -> np.ndarray:
        """World points (n, 3) to camera coordinates (x right, y up, z forward)."""
        basis = np.stack([self.right, self.up, self.forward])
        return linear(points - self.eye, basis)

    def directions(self, supersample: int = 1) -> np.ndarray:
        """Unit ray directions through pixel centres (or an s x s grid per pixel), shape
        (H*s, W*s, 3) in row-major image order."""
        s = supersample
        w, h = self.width * s, self.height * s
        u = ((np.arange(w) + 0.5) / w * 2.0 - 1.0) * self.tan_h
        v = (1.0 - (np.arange(h) + 0.5) / h * 2.0) * self.tan_v
        d = (
            self.forward[None, None, :]
            + u[None, :, None] * self.right[None, None, :]
            + v[:, None, None] * self.up[None, None, :]
        )
        return np.asarray(d / np.linalg.norm(d, axis=-1, keepdims=True))

    def radiance_view(self) -> str:
        """The same view as rpict options (-vtv ...)."""

        def fmt(v: np.ndarray) -> str:
            return " ".join(f"{x:.12g}" for x in v)

        return (
            f"-vtv -vp {fmt(self.eye)} -vd {fmt(self.forward)} -vu {fmt(self.up)} "
            f"-vh {self.hfov_deg:.12g} -vv {self.vfov_deg:.12g}"
        )


#: Largest coordinate a fitted camera frames: beyond it distances and their squares overflow
#: (the checker refuses coordinates beyond 1e150 long before).
MAX_FRAMED = 1e150


def box_corners(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """The 8 corners of the axis-aligned box [lo, hi]."""
    return np.array(
        [[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
    )


#: Directions a fitted camera may look from (all from -y, the front by Radiance habit); the
#: one whose view the scene fills best wins, the first on near ties.
FIT_CANDIDATES = (FIT_DIRECTION, (0.0, -1.7, 0.9), (-1.0, -1.4, 0.9))


def fit(
    lo: np.ndarray,
    hi: np.ndarray,
    width: int,
    height: int,
    aperture: float = DEFAULT_APERTURE,
    below: bool = False,
    direction: tuple[float, float, float] | None = None,
) -> Camera:
    """A camera looking at the box [lo, hi] from `direction` (mirrored in z when `below`),
    framing it with a margin; without a direction, from the candidate whose view the box
    fills best."""
    if direction is None:
        best: tuple[float, Camera] | None = None
        for d in FIT_CANDIDATES:
            cam = fit(lo, hi, width, height, aperture, below, direction=d)
            q = cam.to_camera(box_corners(np.asarray(lo, float), np.asarray(hi, float)))
            z = np.maximum(q[:, 2], 1e-300)
            u, v = q[:, 0] / z / cam.tan_h, q[:, 1] / z / cam.tan_v
            fill = float((u.max() - u.min()) * (v.max() - v.min()))
            if best is None or fill > best[0] * 1.05:
                best = (fill, cam)
        assert best is not None
        return best[1]
    lo = np.asarray(lo, dtype=np.float64)
    hi = np.asarray(hi, dtype=np.float64)
    centre = 0.5 * (lo + hi)
    scale = float(np.max(np.abs(np.concatenate([lo, hi]))))
    if not scale <= MAX_FRAMED:
        raise CameraError(f"a scene reaching {scale:g} cannot be framed (at most {MAX_FRAMED:g})")
    radius = 0.5 * float(np.linalg.norm(hi - lo))
    if radius == 0:
        radius = max(1.0, scale) * 1e-3
    # Far from the origin a box smaller than the spacing of floats there would put the eye
    # on the centre: the camera stands back at least a few thousand spacings.
    radius = max(radius, scale * 2.0**-40)
    towards = _unit(np.array(direction) * (1, 1, -1 if below else 1))
    # At the box's own scale: a unit step from a centre at 1e16 is lost in rounding.
    probe = Camera.look_at(
        centre + towards * radius, centre, (0, 0, 1), (aperture, aperture), width, height
    )
    half = min(probe.tan_h, probe.tan_v)
    corners = box_corners(lo, hi)

    def fits(dist: float) -> bool:
        try:
            cam = Camera.look_at(
                centre + towards * dist, centre, (0, 0, 1), (aperture, aperture), width, height
            )
        except CameraError:  # so close that the eye rounds onto the centre: too close
            return False
        q = cam.to_camera(corners)
        if np.any(q[:, 2] <= 0):
            return False
        return bool(
            np.all(np.abs(q[:, 0] / q[:, 2]) <= 0.98 * cam.tan_h)
            and np.all(np.abs(q[:, 1] / q[:, 2]) <= 0.98 * cam.tan_v)
        )

    near_d = radius * 1e-3
    far_d = radius / math.sin(math.atan(half)) * 1.05
    for _ in range(64):  # the box's corners fit long before 2**64 times its radius
        if fits(far_d):
            break
        far_d *= 2.0
    else:
        raise CameraError("no camera distance frames the scene")
    for _ in range(40):
        mid = math.sqrt(near_d * far_d)
        if fits(mid):
            far_d = mid
        else:
            near_d = mid
    return Camera.look_at(
        centre + towards * far_d, centre, (0, 0, 1), (aperture, aperture), width, height
    )
