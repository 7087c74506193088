"""Closed-form ray intersections with the canonical shapes of the geometry layer.

sph, cone/cyl (with caps when closed), ring, box and torus (a quartic solved through its
companion matrix and polished by a Newton step). Rays are given in the shape's canonical
frame and are not renormalised there, so t keeps its world meaning.
"""

from __future__ import annotations

import numpy as np

INF = np.inf


def _quadratic(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Both roots of a t^2 + b t + c (nan where none), smaller first; stable form."""
    disc = b * b - 4 * a * c
    ok = (disc >= 0) & (a != 0)
    sq = np.sqrt(np.where(ok, disc, 0.0))
    q = -0.5 * (b + np.copysign(sq, b))
    with np.errstate(divide="ignore", invalid="ignore"):
        t1 = q / a
        t2 = c / q
    lo = np.where(ok, np.minimum(t1, t2), np.nan)
    hi = np.where(ok, np.maximum(t1, t2), np.nan)
    return lo, hi


def _disc(o: np.ndarray, d: np.ndarray, z: float, rmin: float, rmax: float) -> np.ndarray:
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (z - o[:, 2]) / d[:, 2]
    p = o + t[:, None] * d
    rho2 = p[:, 0] ** 2 + p[:, 1] ** 2
    ok = np.isfinite(t) & (rho2 <= rmax * rmax) & (rho2 >= rmin * rmin)
    return np.where(ok, t, np.nan)


def canonical_hits(
    kind: str, p: dict[str, float], closed: bool, o: np.ndarray, d: np.ndarray
) -> list[np.ndarray]:
    """Candidate ray parameters (nan where none) of every surface of a canonical shape."""
    if kind == "sph":
        a = np.einsum("ij,ij->i", d, d)
        b = 2 * np.einsum("ij,ij->i", o, d)
        c = np.einsum("ij,ij->i", o, o) - p["r"] ** 2
        return list(_quadratic(a, b, c))
    if kind == "cone":
        r1, r2, h = p["r1"], p["r2"], p["h"]
        k = (r2 - r1) / h
        rz = r1 + k * o[:, 2]
        a = d[:, 0] ** 2 + d[:, 1] ** 2 - (k * d[:, 2]) ** 2
        b = 2 * (o[:, 0] * d[:, 0] + o[:, 1] * d[:, 1] - k * rz * d[:, 2])
        c = o[:, 0] ** 2 + o[:, 1] ** 2 - rz * rz
        out = []
        for t in _quadratic(a, b, c):
            z = o[:, 2] + t * d[:, 2]
            ok = (z >= 0) & (z <= h) & (r1 + k * z >= 0)
            out.append(np.where(ok, t, np.nan))
        if closed:
            if r1 > 0:
                out.append(_disc(o, d, 0.0, 0.0, r1))
            if r2 > 0:
                out.append(_disc(o, d, h, 0.0, r2))
        return out
    if kind == "ring":
        return [_disc(o, d, 0.0, p["rmin"], p["rmax"])]
    if kind == "box":
        half = 0.5 * np.array([p["sx"], p["sy"], p["sz"]])
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = 1.0 / d
            t1 = (-half - o) * inv
            t2 = (half - o) * inv
        tmin = np.nanmax(np.minimum(t1, t2), axis=1)
        tmax = np.nanmin(np.maximum(t1, t2), axis=1)
        ok = tmax >= tmin
        return [np.where(ok, tmin, np.nan), np.where(ok, tmax, np.nan)]
    if kind == "torus":
        return _torus(p["R"], p["r"], o, d)
    raise ValueError(kind)


def _torus(R: float, r: float, o: np.ndarray, d: np.ndarray) -> list[np.ndarray]:  # noqa: N803
    """Real roots of the torus quartic (|p|^2 + R^2 - r^2)^2 = 4 R^2 (x^2 + y^2)."""
    n = len(o)
    # Shift the origin along the ray to the point nearest the centre: better conditioning.
    dd = np.einsum("ij,ij->i", d, d)
    s0 = -np.einsum("ij,ij->i", o, d) / dd
    o2 = o + s0[:, None] * d
    od = np.einsum("ij,ij->i", o2, d)
    oo = np.einsum("ij,ij->i", o2, o2)
    k = oo + R * R - r * r
    c4 = dd * dd
    c3 = 4 * dd * od
    c2 = 2 * dd * k + 4 * od * od - 4 * R * R * (d[:, 0] ** 2 + d[:, 1] ** 2)
    c1 = 4 * k * od - 8 * R * R * (o2[:, 0] * d[:, 0] + o2[:, 1] * d[:, 1])
    c0 = k * k - 4 * R * R * (o2[:, 0] ** 2 + o2[:, 1] ** 2)
    comp = np.zeros((n, 4, 4))
    comp[:, 0, :] = -np.stack([c3, c2, c1, c0], axis=1) / c4[:, None]
    comp[:, 1, 0] = comp[:, 2, 1] = comp[:, 3, 2] = 1.0
    roots = np.linalg.eigvals(comp)
    real = np.abs(roots.imag) <= 1e-7 * (1 + np.abs(roots.real))
    t = np.where(real, roots.real, np.nan)
    # One Newton step on the quartic polishes the eigenvalue roots.
    f = (((c4[:, None] * t + c3[:, None]) * t + c2[:, None]) * t + c1[:, None]) * t + c0[:, None]
    fp = ((4 * c4[:, None] * t + 3 * c3[:, None]) * t + 2 * c2[:, None]) * t + c1[:, None]
    with np.errstate(divide="ignore", invalid="ignore"):
        step = np.where(fp != 0, f / fp, 0.0)
    t = t - step + s0[:, None]
    return [t[:, i] for i in range(4)]


def triangle_roots(o: np.ndarray, d: np.ndarray, tris: np.ndarray) -> list[np.ndarray]:
    """Möller-Trumbore ray parameter of each triangle (nan where the ray misses it), for
    rays o + t d of any sign of t."""
    out = []
    for a, b, c in tris:
        e1, e2 = b - a, c - a
        pv = np.cross(d, e2)
        det = pv @ e1
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = 1.0 / det
            s = o - a
            u = np.einsum("ij,ij->i", s, pv) * inv
            qv = np.cross(s, e1)
            v = np.einsum("ij,ij->i", d, qv) * inv
            t = (qv @ e2) * inv
        ok = (det != 0) & (u >= 0) & (v >= 0) & (u + v <= 1)
        out.append(np.where(ok, t, np.nan))
    return out
