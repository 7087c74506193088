"""Colour for the renderer: CIE xy (as the checker resolves cxy/cspec/cct/cmix) to linear RGB,
and the sRGB display transform with automatic exposure.

MGF's neutral colour is equal-energy white (x = y = 1/3), as in Radiance, so the RGB space
uses the sRGB primaries with that white point: a grey material renders grey, not pink.
"""

from __future__ import annotations

import numpy as np

_PRIMARIES = ((0.64, 0.33), (0.30, 0.60), (0.15, 0.06))


def _xyz_of(x: float, y: float) -> np.ndarray:
    return np.array([x / y, 1.0, (1.0 - x - y) / y])


def _rgb_matrix() -> np.ndarray:
    p = np.column_stack([_xyz_of(x, y) for x, y in _PRIMARIES])
    s = np.linalg.solve(p, np.ones(3))  # equal-energy white XYZ = (1, 1, 1)
    return np.asarray(np.linalg.inv(p * s), dtype=np.float64)


XYZ_TO_RGB = _rgb_matrix()
#: Luminance of each RGB primary (the Y row of the inverse matrix).
LUMA = np.linalg.inv(XYZ_TO_RGB)[1]


def xy_to_rgb(xy: tuple[float, float], luminance: float = 1.0) -> np.ndarray:
    """Linear RGB of chromaticity `xy` at luminance Y; out-of-gamut parts clipped at zero."""
    x, y = xy
    if not (y > 0):
        return np.zeros(3)
    rgb: np.ndarray = np.maximum(XYZ_TO_RGB @ (_xyz_of(x, y) * luminance), 0.0)
    lum = float(LUMA @ rgb)
    if lum > 0:
        rgb *= luminance / lum  # keep the photometric value the scene wrote
    return rgb


def luminance(rgb: np.ndarray) -> np.ndarray:
    return np.asarray(rgb @ LUMA)


def auto_exposure(rgb: np.ndarray, mask: np.ndarray | None = None) -> float:
    """Scale that puts the 97th percentile of the (masked) luminance at 0.85."""
    lum = luminance(rgb.reshape(-1, 3))
    if mask is not None:
        lum = lum[mask.reshape(-1)]
    lum = lum[np.isfinite(lum) & (lum > 0)]
    if lum.size == 0:
        return 1.0
    top = float(np.percentile(lum, 97.0))
    return 0.85 / top if top > 0 else 1.0


def srgb_encode(linear: np.ndarray) -> np.ndarray:
    """The sRGB transfer function on [0, 1] (values clipped first)."""
    c = np.clip(np.nan_to_num(linear, nan=0.0, posinf=1.0, neginf=0.0), 0.0, 1.0)
    return np.asarray(np.where(c <= 0.0031308, 12.92 * c, 1.055 * np.power(c, 1 / 2.4) - 0.055))


def to_display(linear: np.ndarray, exposure: float) -> np.ndarray:
    """Linear radiance (H, W, 3) to 8-bit sRGB."""
    out = srgb_encode(linear * exposure)
    return np.asarray(np.round(out * 255.0), dtype=np.uint8)
