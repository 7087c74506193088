"""Colour arithmetic for the MGF colour entities (`cxy`, `cspec`, `cct`, `cmix`).

Follows the model of mgflib's ccolor.c (Radiance, src/cv/mgflib): an internal spectrum of 41
samples at 380, 390, ... 780 nm, chromaticity from the CIE 1931 2 degree observer with each of
X, Y and Z normalised by the sum of its own observer curve (so an equal-energy spectrum is exactly
(1/3, 1/3)), and a black body sampled on the same grid.

The observer data comes from colour-science, through the tables `cie_data` holds (extracted by
tools/gen_cie_data.py, and compared with colour-science by a test): importing colour-science
costs about a second (it pulls in matplotlib and SciPy), more than a whole lint of most scenes.
mgflib's own tables are the same curves at 10 nm,
rounded to integers after scaling by 10000; `_mgflib_ybar` rebuilds that rounded table because
mgflib's rejection of some spectra depends on the rounding (ybar(380 nm) becomes exactly 0).

All functions are pure; nothing here knows about diagnostics or source positions.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from functools import cache, lru_cache

import numpy as np

from mgfe_lsp.semantics import cie_data

__all__ = [
    "GRID_WAVELENGTHS",
    "cct_to_xy",
    "cmix_xy",
    "cspec_problems",
    "cspec_to_xy",
    "in_spectrum_locus",
    "mgflib_cspec_bug",
    "xy_is_grey",
    "xyy_to_srgb8",
]

MIN_WL = 380.0
MAX_WL = 780.0
STEP_WL = 10.0
#: The 41 wavelengths (nm) of mgflib's internal spectrum.
GRID_WAVELENGTHS = np.arange(MIN_WL, MAX_WL + 1.0, STEP_WL)

FTINY = 1e-6  # mgflib's threshold on the Y weight returned by c_sset
_SCALE_TINY = 1e-7  # c_sset's threshold on the largest |value|
_WL_EPS = 1e-7  # c_sset's tolerance when matching wavelengths to grid points

# Planck constants exactly as in ccolor.c, so cct results match mgflib.
_C1 = 3.741832e-16  # W m^2
_C2 = 1.4388e-2  # m K


@cache
def _cmfs_full() -> tuple[np.ndarray, np.ndarray]:
    """(wavelengths, xbar/ybar/zbar rows) of the 1931 observer at 1 nm, 360..830 nm."""
    values = np.array(cie_data.CMFS_1931, dtype=float)
    wl = cie_data.CMFS_START + cie_data.CMFS_STEP * np.arange(len(values), dtype=float)
    return wl, values


@cache
def _cmfs_grid() -> np.ndarray:
    """The observer on the 41-sample grid, shape (41, 3)."""
    wl, values = _cmfs_full()
    idx = np.searchsorted(wl, GRID_WAVELENGTHS)
    return values[idx]


@cache
def _mgflib_ybar() -> np.ndarray:
    """mgflib's integer ybar table (c_y31.ssamp): the 10 nm curve scaled by 10000 and rounded."""
    table: np.ndarray = np.rint(_cmfs_grid()[:, 1] * 10000.0)
    return table


@cache
def _locus() -> np.ndarray:
    """Closed spectrum-locus polygon in xy; the closing edge is the purple line."""
    _, values = _cmfs_full()
    total = values.sum(axis=1)
    keep = total > 0
    xy: np.ndarray = values[keep, :2] / total[keep, None]
    return xy


def _point_segment_distance(px: float, py: float, a: np.ndarray, b: np.ndarray) -> float:
    d = b - a
    len2 = (d * d).sum(axis=1)
    safe = np.where(len2 > 0, len2, 1.0)
    t = np.clip(((px - a[:, 0]) * d[:, 0] + (py - a[:, 1]) * d[:, 1]) / safe, 0.0, 1.0)
    cx = a[:, 0] + t * d[:, 0]
    cy = a[:, 1] + t * d[:, 1]
    return float(np.sqrt(((cx - px) ** 2 + (cy - py) ** 2).min()))


@lru_cache(maxsize=4096)
def in_spectrum_locus(x: float, y: float) -> bool:
    """True when (x, y) lies inside the CIE 1931 horseshoe or on its edge.

    The edge includes the purple line; monochromatic points lie on it and count as inside, hence
    the small tolerance.
    """
    if not (math.isfinite(x) and math.isfinite(y)):
        return False
    poly = _locus()
    a = poly
    b = np.roll(poly, -1, axis=0)
    if _point_segment_distance(x, y, a, b) <= 1e-9:
        return True
    # Even-odd ray casting towards +x.
    ay, by = a[:, 1], b[:, 1]
    crosses = (ay > y) != (by > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        xint = a[:, 0] + (y - ay) * (b[:, 0] - a[:, 0]) / (by - ay)
    return bool(np.count_nonzero(crosses & (xint > x)) % 2 == 1)


def xy_is_grey(x: float, y: float) -> bool:
    """mgflib's c_isgrey: both coordinates in [0.323, 0.343]."""
    return 0.323 <= x <= 0.343 and 0.323 <= y <= 0.343


# --------------------------------------------------------------------------------------------
# cspec


def _trim(lmin: float, lmax: float, n: int) -> tuple[float, float, int, int, float]:
    """c_sset rule 2: drop whole samples below 380 and above 780.

    Returns (lmin, lmax, first index kept, count kept, step).
    """
    step = (lmax - lmin) / (n - 1)
    first = 0
    while lmin < MIN_WL:
        lmin += step
        n -= 1
        first += 1
    while lmax > MAX_WL:
        lmax -= step
        n -= 1
    return lmin, lmax, first, n, step


def _rule1(lmin: float, lmax: float, n: int) -> str | None:
    if n <= 1:
        return "cspec needs at least two values"
    if lmin >= MAX_WL:
        return f"cspec lower wavelength {lmin:g} nm is not below 780 nm"
    if lmax <= MIN_WL:
        return f"cspec upper wavelength {lmax:g} nm is not above 380 nm"
    if lmin >= lmax:
        return f"cspec lower wavelength {lmin:g} nm is not below the upper one {lmax:g} nm"
    return None


def _correct_grid(lmin: float, lmax: float, vals: np.ndarray, step: float) -> np.ndarray:
    """Resample trimmed samples onto the 41-sample grid the way c_sset means to.

    Fine steps (< 10 nm) average the samples in 10 nm bins centred on the grid wavelengths;
    coarser steps interpolate linearly. Grid points outside [lmin, lmax] are 0.
    """
    grid = np.zeros(len(GRID_WAVELENGTHS))
    inside = (GRID_WAVELENGTHS >= lmin - _WL_EPS) & (GRID_WAVELENGTHS <= lmax + _WL_EPS)
    sample_wl = lmin + step * np.arange(len(vals))
    if step < STEP_WL:
        for i in np.flatnonzero(inside):
            d = sample_wl - GRID_WAVELENGTHS[i]
            sel = (d >= -STEP_WL / 2 - _WL_EPS) & (d < STEP_WL / 2 - _WL_EPS)
            if sel.any():
                grid[i] = vals[sel].mean()
    else:
        grid[inside] = np.interp(GRID_WAVELENGTHS[inside], sample_wl, vals)
    return grid


# Which c_sset rule rejected a spectrum (0: accepted); rule 0 also covers non-finite input.
_OK, _BAD_INPUT, _RULE1, _RULE2, _RULE4, _RULE5 = 0, -1, 1, 2, 4, 5


_Analysis = tuple[int, str, np.ndarray]
#: The last spectrum analysed (its values object, a copy of them, the result): the checker
#: asks three questions of each `cspec` in a row, with the same list.
_last: tuple[float, float, Sequence[float], tuple[float, ...], _Analysis] | None = None


def _analyse(lmin: float, lmax: float, values: Sequence[float]) -> _Analysis:
    """Rules 1-5 done correctly: (rule that failed or _OK, message, resampled 41-sample grid)."""
    global _last
    copy = tuple(values)
    last = _last
    # The same object with the same contents (== alone would take -0.0 for 0.0).
    if last is not None and last[2] is values and last[:2] == (lmin, lmax) and last[3] == copy:
        rule, msg, grid = last[4]
        return rule, msg, grid.copy()  # a caller may change its grid
    found = _analyse_uncached(lmin, lmax, values)
    _last = (lmin, lmax, values, copy, (found[0], found[1], found[2].copy()))
    return found


def _analyse_uncached(lmin: float, lmax: float, values: Sequence[float]) -> _Analysis:
    empty = np.zeros(0)
    vals_all = np.asarray(values, dtype=float)
    if not (math.isfinite(lmin) and math.isfinite(lmax)) or not np.isfinite(vals_all).all():
        return _BAD_INPUT, "cspec wavelengths and values must be finite numbers", empty
    msg = _rule1(lmin, lmax, len(vals_all))
    if msg:
        return _RULE1, msg, empty
    tmin, tmax, first, n, step = _trim(lmin, lmax, len(vals_all))
    if n <= 1 or tmin >= tmax:
        return (
            _RULE2,
            "cspec has fewer than two samples left inside 380..780 nm "
            f"(samples are {step:g} nm apart)",
            empty,
        )
    vals = vals_all[first : first + n]
    grid = _correct_grid(tmin, tmax, vals, step)
    if step < STEP_WL:
        inside = (GRID_WAVELENGTHS >= tmin - _WL_EPS) & (GRID_WAVELENGTHS <= tmax + _WL_EPS)
        peak = float(np.abs(grid[inside]).max()) if inside.any() else 0.0
    else:
        peak = float(np.abs(vals).max())
    if peak <= _SCALE_TINY:
        return _RULE4, "cspec values are all zero", grid
    ybar = _cmfs_grid()[:, 1]
    yval = float(grid @ ybar / ybar.sum())
    if yval <= FTINY:
        return (
            _RULE5,
            "cspec spectrum has no positive luminance",
            grid,
        )
    return _OK, "", grid


def cspec_problems(lmin: float, lmax: float, values: Sequence[float]) -> list[str]:
    """Why mgflib's c_sset must reject `cspec lmin lmax values...` (empty list: accepted).

    The five checks of mgflib's c_sset (ccolor.c), with the luminance (the fifth) computed from the
    spectrum at its true wavelengths, i.e. without mgflib's ybar pairing bug. The luminance is on
    the scale of the given values (a flat spectrum of value v has Y weight v), as in mgflib.
    Non-finite input is reported too (mgflib's number check would not let it through).
    """
    rule, msg, _ = _analyse(lmin, lmax, values)
    return [msg] if rule != _OK else []


def _mgflib_sset(
    lmin: float, lmax: float, values: Sequence[float]
) -> tuple[float, np.ndarray] | None:
    """Bug-for-bug c_sset without dither: (Y weight, 41 samples), or None for rules 1-4.

    Reads past the filled box values (uninitialised memory in C) are taken as 0.
    """
    vals_all = np.asarray(values, dtype=float)
    if _rule1(lmin, lmax, len(vals_all)):
        return None
    wlmin, wlmax, first, nwl, wlstep = _trim(lmin, lmax, len(vals_all))
    if nwl <= 1 or wlmin >= wlmax:
        return None
    # Python floats in the loops (numpy scalars cost ten times as much per operation); the
    # arithmetic is the same IEEE doubles in the same order.
    spec = vals_all[first : first + nwl].tolist()
    imax, boxpos, boxstep = nwl, 0.0, 1.0
    if wlstep < STEP_WL:
        imax = int((wlmax - wlmin) / STEP_WL + 1e-7)
        boxpos = (wlmin - MIN_WL) / STEP_WL
        boxstep = wlstep / STEP_WL
        wlstep = STEP_WL
    ybar_arr = _mgflib_ybar()
    ybar = ybar_arr.tolist()
    grid_wl = GRID_WAVELENGTHS.tolist()
    va = [0.0] * (len(grid_wl) + 2)
    scale = yval = 0.0
    pos = 0
    for i in range(min(imax, len(grid_wl))):
        total, n = 0.0, 0
        while boxpos < i + 0.5 and pos < nwl:
            total += spec[pos]
            pos += 1
            n += 1
            boxpos += boxstep
        va[i] = total / n if n > 1 else total
        scale = max(scale, abs(va[i]))
        yval += va[i] * ybar[i]  # the bug: box i is always paired with ybar(380 + 10 i)
    if scale <= _SCALE_TINY:
        return None
    yval /= float(ybar_arr.sum())
    out = [0.0] * len(grid_wl)
    wl0, pos = wlmin, 0
    for i, wl in enumerate(grid_wl):
        if wl < wlmin or wl > wlmax:
            continue
        while wl0 + wlstep < wl + 1e-7:
            wl0 += wlstep
            pos += 1
        a = va[pos] if pos < len(va) else 0.0
        b = va[pos + 1] if pos + 1 < len(va) else 0.0
        if wl0 - 1e-7 <= wl <= wl0 + 1e-7:
            out[i] = a
        else:
            out[i] = (a * (wl0 + wlstep - wl) + b * (wl - wl0)) / wlstep
    return yval, np.array(out)


def _xy_of_grid(grid: np.ndarray) -> tuple[float, float]:
    """mgflib's spectrum -> xy: each of X, Y, Z normalised by its own observer sum."""
    peak = float(np.abs(grid).max()) if grid.size else 0.0
    if peak == 0.0:
        return 1.0 / 3.0, 1.0 / 3.0
    cmfs = _cmfs_grid()
    # Scale like mgflib's samples (largest |sample| = 10000) so its 1e-6 cut-off means the same.
    xyz = (grid * (10000.0 / peak) @ cmfs) / cmfs.sum(axis=0)
    total = float(xyz.sum())
    if total <= 1e-6:
        return 1.0 / 3.0, 1.0 / 3.0
    return float(xyz[0] / total), float(xyz[1] / total)


def mgflib_cspec_bug(lmin: float, lmax: float, values: Sequence[float]) -> str | None:
    """Say when mgflib's c_sset gets this `cspec` wrong, or None when it agrees with us.

    Two bugs: without box filtering, the Y weight pairs sample i with ybar(380 + 10 i), so some
    good spectra are rejected (and some bad ones accepted); with a step below 10 nm the averaged
    bins are read back from l_min, so the spectrum is shifted towards the red by (l_min - 380) nm,
    cut off at l_max, and possibly rejected as all zero.
    """
    rule, _, grid = _analyse(lmin, lmax, values)
    if rule in (_BAD_INPUT, _RULE1, _RULE2):
        return None  # mgflib rejects these for the same reason
    tmin, tmax, _, _, step = _trim(lmin, lmax, len(values))
    fine = step < STEP_WL
    shift = tmin - MIN_WL
    mg = _mgflib_sset(lmin, lmax, values)
    mg_ok = mg is not None and mg[0] > FTINY
    if rule == _OK and not mg_ok:
        if fine and shift > _WL_EPS:
            return (
                f"mgflib rejects this fine-step spectrum: it shifts the data {shift:g} nm towards "
                f"the red and cuts it off at {tmax:g} nm, which leaves nothing (start the list "
                "at 380 nm to be portable)"
            )
        return (
            "mgflib rejects this spectrum: it weights sample i with ybar at 380 + 10 i nm instead "
            "of at the sample's own wavelength, which leaves no luminance"
        )
    if rule != _OK and mg_ok:
        return (
            "mgflib accepts this spectrum although it has no positive luminance: it weights "
            "sample i with ybar at 380 + 10 i nm instead of at the sample's own wavelength"
        )
    if rule == _OK and fine and shift > _WL_EPS and mg is not None:
        x0, y0 = _xy_of_grid(grid)
        x1, y1 = _xy_of_grid(mg[1])
        return (
            f"mgflib shifts this fine-step spectrum {shift:g} nm towards the red and cuts it off "
            f"at {tmax:g} nm: it reads as xy ({x1:.3f}, {y1:.3f}) instead of ({x0:.3f}, "
            f"{y0:.3f}) (start the list at 380 nm to be portable)"
        )
    return None


def cspec_to_xy(lmin: float, lmax: float, values: Sequence[float]) -> tuple[float, float]:
    """Chromaticity of `cspec lmin lmax values...`, resampled correctly onto the 41-sample grid.

    Raises ValueError when `cspec_problems` reports the spectrum as illegal.
    """
    rule, msg, grid = _analyse(lmin, lmax, values)
    if rule != _OK:
        raise ValueError(msg)
    return _xy_of_grid(grid)


def cct_to_xy(temperature: float) -> tuple[float, float]:
    """Chromaticity of `cct temperature`: mgflib's Planck spectrum on the 41-sample grid.

    Raises ValueError below 1000 K (mgflib's MG_EILL) or for a non-finite temperature.
    """
    if not math.isfinite(temperature) or temperature < 1000.0:
        raise ValueError("cct temperature must be at least 1000 K")
    wl = GRID_WAVELENGTHS * 1e-9
    with np.errstate(over="ignore"):
        # exp overflows to inf for very short wavelengths at low T, giving an exact 0 sample.
        spectrum = _C1 / (wl**5 * np.expm1(_C2 / (wl * temperature)))
    return _xy_of_grid(spectrum)


def cmix_xy(pairs: Sequence[tuple[float, tuple[float, float], bool]]) -> tuple[float, float]:
    """Chromaticity of `cmix w1 c1 w2 c2 ...`, given (weight, (x, y), is_spectral) per component.

    Replays mgflib's pairwise c_cmix: c = c1, then c = mix(W, c, w_k, c_k) with W the running
    weight sum; a zero weight takes the other colour unchanged, and a zero combined weight gives
    neutral grey. The weights are luminances, so this is exact additive mixing in XYZ. When any
    component is spectral, mgflib mixes spectra instead, which gives the same chromaticity except
    that it first turns xy-defined components into clipped spectra; we keep their exact
    chromaticity, so a mix of spectral and out-of-gamut xy colours is approximate.

    Raises ValueError for no components or a weight sum that is not positive (MG_EILL).
    """
    if not pairs:
        raise ValueError("cmix needs at least one component")
    if sum(w for w, _, _ in pairs) <= 0:
        raise ValueError("cmix weights must have a positive sum")
    weight, (cx, cy), _ = pairs[0]
    for w2, (x2, y2), _ in pairs[1:]:
        if weight == 0:
            cx, cy = x2, y2
        elif w2 != 0:
            # c_cmix multiplies each weight by the other colour's y instead of dividing by its own.
            a = weight * y2
            b = w2 * cy
            if a + b == 0:
                cx, cy = 1.0 / 3.0, 1.0 / 3.0
            else:
                cx, cy = (a * cx + b * x2) / (a + b), (a * cy + b * y2) / (a + b)
        weight += w2
    return float(cx), float(cy)


def _srgb_encode(v: float) -> float:
    """The sRGB transfer function (IEC 61966-2-1) of a linear value in [0, 1]."""
    return 12.92 * v if v <= 0.0031308 else 1.055 * v ** (1 / 2.4) - 0.055


def xyy_to_srgb8(x: float, y: float, big_y: float) -> tuple[int, int, int]:
    """8-bit sRGB of CIE xyY, a colour relative to the equal-energy white (as MGF's are).

    Adapted from illuminant E to sRGB's D65 (Bradford), so a neutral MGF grey stays neutral;
    colours outside the gamut are clipped. Y is clipped to [0, 1]; y <= 0 gives black.
    """
    big_y = min(max(big_y, 0.0), 1.0)
    if y <= 0:
        return (0, 0, 0)
    xyz = (x * big_y / y, big_y, (1.0 - x - y) * big_y / y)
    out = []
    for row in cie_data.XYZ_E_TO_LINEAR_SRGB:
        lin = min(max(row[0] * xyz[0] + row[1] * xyz[1] + row[2] * xyz[2], 0.0), 1.0)
        out.append(int(round(255 * _srgb_encode(lin))))
    return (out[0], out[1], out[2])
