"""Closed-form tessellation error and the choice of segment counts from a tolerance.

Every curved primitive is tessellated with its vertices ON the true surface (inscribed), so
the error of an n-gon approximation of a circle of radius r is the chord sagitta
r(1 - cos(pi/n)). The functions below give, for each primitive, the maximum distance from a
point of the mesh to the true surface and the relative volume error, and invert the distance
formula to pick the smallest n that meets a tolerance. docs/geometry.md derives them.

A `Tolerance` says how the allowed deviation is set: in scene units (absolute), as a
fraction of the scene's bounding-box diagonal (relative), or in pixels for a camera
(distance, vertical field of view, image height). Counts are clamped to [n_min, n_max] and
the whole scene is held to a triangle budget by scaling the tolerance up.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any, Literal

import numpy as np

#: No single request may allocate more than this many triangles (about 0.7 GB of V and F).
HARD_TRIANGLE_LIMIT = 20_000_000


def _ceil_to(n: float, multiple: int) -> int:
    return int(multiple * math.ceil(n / multiple))


def circle_error(r: float, n: int) -> float:
    """Sagitta of an inscribed n-gon: the exact max distance of a chord to the circle."""
    return abs(r) * (1.0 - math.cos(math.pi / n))


def sphere_error(r: float, n: int) -> float:
    """Upper bound for a UV sphere with n segments around and n/2 bands: r*sin^2(pi/n).

    Every facet plane lies at least r*cos^2(pi/n) from the centre (equality for a band that
    straddles the equator), so no facet point is deeper than r*sin^2(pi/n).
    """
    return abs(r) * math.sin(math.pi / n) ** 2


def cone_error(r1: float, r2: float, length: float, n: int) -> float:
    """Planar trapezoid facets: normal distance r_max(1 - cos(pi/n))cos(alpha)."""
    rmax = max(abs(r1), abs(r2))
    cos_alpha = abs(length) / math.hypot(length, abs(r1) - abs(r2))
    return rmax * (1.0 - math.cos(math.pi / n)) * cos_alpha


def torus_error(major: float, minor: float, nu: int, nv: int) -> float:
    """Tube polygon sagitta plus the sweep sagitta at the outer equator (a strict bound)."""
    return circle_error(minor, nv) + circle_error(major + minor, nu)


def polygon_area_ratio(n: int) -> float:
    """Area of the inscribed regular n-gon over the circle's: sin(2pi/n) / (2pi/n)."""
    return math.sin(2.0 * math.pi / n) / (2.0 * math.pi / n)


def sphere_mesh_volume(r: float, n: int) -> float:
    """Exact volume of our UV sphere: a stack of n/2 regular n-gon frusta."""
    bands = n // 2
    theta = np.linspace(0.0, math.pi, bands + 1)
    rho = abs(r) * np.sin(theta)
    z = abs(r) * np.cos(theta)
    k = 0.5 * n * math.sin(2.0 * math.pi / n)  # n-gon area per unit circumradius squared
    a1, a2 = k * rho[:-1] ** 2, k * rho[1:] ** 2
    h = z[:-1] - z[1:]
    return float(np.sum(h / 3.0 * (a1 + a2 + np.sqrt(a1 * a2))))


def torus_mesh_volume(major: float, minor: float, nu: int, nv: int) -> float:
    """Exact volume of our torus mesh: k_u * k_v * 2 pi^2 R r^2.

    Every horizontal section is a regular nu-gon annulus (area ratio k_u) of the section of
    the solid of revolution of the tube nv-gon, whose volume is Pappus' 2 pi R * area.
    """
    return polygon_area_ratio(nu) * polygon_area_ratio(nv) * 2.0 * math.pi**2 * major * minor**2


#: Counts are computed in floats and capped here before becoming integers.
_N_CAP = 1e18


def _need_circle(r: float, tol: float) -> float:
    """n with r(1 - cos(pi/n)) = tol, via 1 - cos x = 2 sin^2(x/2) (stable for tiny tol)."""
    ratio = tol / r
    if ratio >= 1.0:
        return 3.0
    s = math.sqrt(ratio / 2.0)
    return _N_CAP if s == 0 else min(_N_CAP, math.pi / (2.0 * math.asin(s)))


def _need_sphere(r: float, tol: float) -> float:
    """n with r sin^2(pi/n) = tol."""
    ratio = tol / r
    if ratio >= 1.0:
        return 4.0
    s = math.sqrt(ratio)
    return _N_CAP if s == 0 else min(_N_CAP, math.pi / math.asin(s))


def _check_tol(tol: float) -> None:
    if not (tol > 0 and math.isfinite(tol)):
        raise ValueError(f"tolerance must be positive and finite, got {tol!r}")


def segments_for(
    radius: float, tol: float, *, n_min: int = 8, n_max: int = 1024, multiple: int = 4
) -> int:
    """Smallest n (a multiple of `multiple`, within the clamps) with sagitta <= tol."""
    _check_tol(tol)
    r = abs(radius)
    if r == 0 or not math.isfinite(r):
        return _clamp(n_min, n_min, n_max, multiple)
    return _clamp(_ceil_to(max(_need_circle(r, tol), 3.0), multiple), n_min, n_max, multiple)


def sphere_segments_for(
    radius: float, tol: float, *, n_min: int = 8, n_max: int = 1024, multiple: int = 4
) -> int:
    """Smallest n (around; n/2 bands) with r*sin^2(pi/n) <= tol."""
    _check_tol(tol)
    r = abs(radius)
    if r == 0 or not math.isfinite(r):
        return _clamp(n_min, n_min, n_max, multiple)
    multiple = max(2, multiple + multiple % 2)  # n/2 bands need an even n
    return _clamp(_ceil_to(max(_need_sphere(r, tol), 4.0), multiple), n_min, n_max, multiple)


def torus_segments_for(
    major: float, minor: float, tol: float, *, n_min: int = 8, n_max: int = 1024, multiple: int = 4
) -> tuple[int, int]:
    """(nu around the axis, nv around the tube), splitting the tolerance evenly."""
    nu = segments_for(major + minor, tol / 2, n_min=n_min, n_max=n_max, multiple=multiple)
    nv = segments_for(minor, tol / 2, n_min=n_min, n_max=n_max, multiple=multiple)
    return nu, nv


def _clamp(n: int, n_min: int, n_max: int, multiple: int) -> int:
    lo = _ceil_to(n_min, multiple)
    hi = max(lo, multiple * (n_max // multiple))
    return max(lo, min(hi, n))


Mode = Literal["absolute", "relative", "pixels"]


@dataclass(frozen=True)
class Tolerance:
    """How fine to tessellate.

    * absolute: `value` is the max surface deviation in scene (world) units;
    * relative: `value` times the scene's bounding-box diagonal;
    * pixels: `value` pixels at `distance` from the eye with vertical field of view
      `vfov_deg` over `image_px` pixels; when `eye` is given, the distance is measured
      per primitive (eye to its bounding sphere) instead.
    """

    mode: Mode = "relative"
    value: float = 1e-3
    distance: float = 1.0
    vfov_deg: float = 45.0
    image_px: int = 256
    eye: tuple[float, float, float] | None = None
    n_min: int = 8
    n_max: int = 1024
    #: Scene triangle budget: above it every tolerance is scaled up until it fits.
    budget: int = 2_000_000

    def __post_init__(self) -> None:
        # A tolerance is configuration, not scene content: nonsense is a usage error.
        if self.mode not in ("absolute", "relative", "pixels"):
            raise ValueError(f"unknown tolerance mode {self.mode!r}")
        if not (self.value > 0 and math.isfinite(self.value)):
            raise ValueError(f"tolerance must be positive and finite, got {self.value!r}")
        if self.mode == "pixels":
            if not (self.distance > 0 and math.isfinite(self.distance)):
                raise ValueError("pixel tolerance needs a positive camera distance")
            if not (0 < self.vfov_deg < 180):
                raise ValueError("vertical field of view must be in (0, 180) degrees")
            if self.image_px < 1:
                raise ValueError("image height must be at least one pixel")
        if not (3 <= self.n_min <= self.n_max):
            raise ValueError(f"need 3 <= n_min <= n_max, got {self.n_min}, {self.n_max}")
        if self.budget < 1:
            raise ValueError("triangle budget must be positive")

    @classmethod
    def absolute(cls, eps: float, **kw: Any) -> Tolerance:
        return cls(mode="absolute", value=eps, **kw)

    @classmethod
    def relative(cls, fraction: float = 1e-3, **kw: Any) -> Tolerance:
        return cls(mode="relative", value=fraction, **kw)

    @classmethod
    def pixels(
        cls, px: float = 0.5, *, distance: float, vfov_deg: float, image_px: int, **kw: Any
    ) -> Tolerance:
        return cls(
            mode="pixels", value=px, distance=distance, vfov_deg=vfov_deg, image_px=image_px, **kw
        )

    def with_budget(self, budget: int) -> Tolerance:
        return replace(self, budget=budget)

    def world_eps(
        self,
        scene_diagonal: float,
        centre: np.ndarray | None = None,
        radius: float = 0.0,
    ) -> float:
        """The allowed deviation in world units for one primitive."""
        if self.mode == "absolute":
            return self.value
        if self.mode == "relative":
            return self.value * (scene_diagonal if scene_diagonal > 0 else 1.0)
        d = self.distance
        if self.eye is not None and centre is not None:
            # Nearest point of the bounding sphere, but never closer than a hundredth of
            # its radius (the eye inside an object would otherwise ask for infinity).
            gap = float(np.linalg.norm(np.asarray(self.eye, float) - centre)) - radius
            d = max(gap, 1e-2 * radius, 1e-300)
        pixel = 2.0 * d * math.tan(math.radians(self.vfov_deg) / 2.0) / self.image_px
        return self.value * pixel


def as_tolerance(tolerance: Tolerance | float | None) -> Tolerance:
    """A float is an absolute tolerance; None is 1e-3 of the scene diagonal."""
    if tolerance is None:
        return Tolerance.relative(1e-3)
    if isinstance(tolerance, Tolerance):
        return tolerance
    return Tolerance.absolute(float(tolerance))
