"""Animation: `channel`s evaluated at a time t, as docs/differences.md reads them.

`channel obj type [curve coord] pcurve...`: the pcurves map time to a value (their sum when
there are several). Without a curve the channel takes that value. With a motion-path
`curve` the pcurves are its timing: their keyed output range is mapped linearly onto the
curve's parameter domain (clamped at its ends), and the channel takes the curve's
coordinate `coord` there. (The spec's own example keys outputs 1..30 over a curve whose knots
run 0..6; read this way, its car drives the whole path over the keyed times.)
Translations are in scene units, rotations in degrees (as `xf -rx`), scales are factors.
Each animated object gets T * Rz * Ry * Rx * S applied in world coordinates after its own
transforms; nested animated objects compose outermost first.

pcurve keyframes `pv x y intan ix iy outtan ox oy` give output y at input x (time). Between
two keys the curve is a cubic Hermite with the out-slope of the first key and the in-slope of
the second; the tangent kinds set those slopes:

* TAN_LINEAR, TAN_FAST: towards the neighbouring key (two linear ends make a straight segment);
* TAN_FLAT, TAN_SLOW: zero (ease in and out);
* TAN_FIXED: the stored tangent vector (slope iy/ix or oy/ox; a vertical one counts as flat);
* TAN_SPLINE, TAN_SMOOTH: Catmull-Rom, (y[k+1] - y[k-1]) / (x[k+1] - x[k-1]);
* TAN_CLAMPED: as TAN_SPLINE, but flat where the key is an extremum of its neighbours;
* TAN_STEP (out tangent): the value holds until the next key.

Outside the keys the infinity kinds apply: CONSTANT holds the end value, LINEAR continues
with the end slope, CYCLE repeats the keyed interval, CYCLE_RELATIVE repeats it shifted by
the end-to-end change each cycle, OSCILLATE repeats it back and forth.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from mgfe_lsp.render.scene import RenderScene

Key = tuple[float, float, str, float, float, str, float, float]


def _keys(raw: list[tuple[object, ...]]) -> list[Key]:
    out: list[Key] = []
    for k in raw:
        try:
            f: list[Any] = list(k)
            x, y = float(f[0]), float(f[1])
            key: Key = (
                x,
                y,
                str(f[2]),
                float(f[3]),
                float(f[4]),
                str(f[5]),
                float(f[6]),
                float(f[7]),
            )
        except (TypeError, ValueError, IndexError):
            continue
        if all(math.isfinite(v) for v in (x, y)):
            out.append(key)
    out.sort(key=lambda k: k[0])
    return out


def _slope(keys: list[Key], i: int, side: str) -> float:
    """The slope at key i on its `in` or `out` side."""
    y = keys[i][1]
    kind, tx, ty = (keys[i][2], keys[i][3], keys[i][4]) if side == "in" else keys[i][5:8]
    n = len(keys)
    prev = keys[i - 1] if i > 0 else None
    nxt = keys[i + 1] if i + 1 < n else None
    toward = nxt if side == "out" else prev
    if toward is None:
        toward = prev if side == "out" else nxt

    def chord(a: Key | None, b: Key | None) -> float:
        if a is None or b is None or b[0] == a[0]:
            return 0.0
        return (b[1] - a[1]) / (b[0] - a[0])

    if kind in ("TAN_FLAT", "TAN_SLOW", "TAN_STEP"):
        return 0.0
    if kind == "TAN_FIXED":
        return ty / tx if tx != 0 and math.isfinite(ty / tx) else 0.0
    if kind in ("TAN_SPLINE", "TAN_SMOOTH", "TAN_CLAMPED"):
        if prev is None or nxt is None:
            return chord(keys[i], toward) if toward is not None else 0.0
        if kind == "TAN_CLAMPED" and (y - prev[1]) * (nxt[1] - y) <= 0:
            return 0.0
        return chord(prev, nxt)
    # TAN_LINEAR, TAN_FAST and anything unknown: towards the neighbour
    if toward is None:
        return 0.0
    return chord(keys[i], toward) if side == "out" else chord(toward, keys[i])


def _inside(keys: list[Key], t: float) -> tuple[float, float]:
    """Value and slope within [x0, xn]."""
    xs = [k[0] for k in keys]
    i = max(0, min(len(keys) - 2, int(np.searchsorted(xs, t, side="right")) - 1))
    a, b = keys[i], keys[i + 1]
    h = b[0] - a[0]
    if h <= 0:
        return a[1], 0.0
    if a[5] == "TAN_STEP":
        return (b[1] if t >= b[0] else a[1]), 0.0
    s = (t - a[0]) / h
    m0 = _slope(keys, i, "out") * h
    m1 = _slope(keys, i + 1, "in") * h
    s2, s3 = s * s, s * s * s
    value = (
        (2 * s3 - 3 * s2 + 1) * a[1]
        + (s3 - 2 * s2 + s) * m0
        + (-2 * s3 + 3 * s2) * b[1]
        + (s3 - s2) * m1
    )
    deriv = (
        (6 * s2 - 6 * s) * a[1]
        + (3 * s2 - 4 * s + 1) * m0
        + (-6 * s2 + 6 * s) * b[1]
        + (3 * s2 - 2 * s) * m1
    ) / h
    return value, deriv


def eval_pcurve(pre: str, post: str, raw: list[tuple[object, ...]], t: float) -> float | None:
    """The pcurve's value at time t (None without keyframes)."""
    keys = _keys(raw)
    if not keys:
        return None
    if len(keys) == 1:
        return keys[0][1]
    x0, xn = keys[0][0], keys[-1][0]
    y0, yn = keys[0][1], keys[-1][1]
    span = xn - x0
    if x0 <= t <= xn or span <= 0:
        return _inside(keys, min(max(t, x0), xn))[0]
    before = t < x0
    kind = (pre if before else post).split("_", 1)[-1]  # CONSTANT, LINEAR, CYCLE, ...
    if kind == "LINEAR":
        edge = x0 if before else xn
        value, slope = _inside(keys, edge)
        return value + slope * (t - edge)
    if kind in ("CYCLE", "CYCLE_RELATIVE", "OSCILLATE"):
        cycles = math.floor((t - x0) / span)
        local = t - cycles * span
        if kind == "OSCILLATE" and cycles % 2:
            local = xn - (local - x0)
        value = _inside(keys, min(max(local, x0), xn))[0]
        if kind == "CYCLE_RELATIVE":
            value += cycles * (yn - y0)
        return value
    return y0 if before else yn  # CONSTANT and anything unknown


def eval_nurbs(
    deg: int, knots: list[float], cvs: list[tuple[float, ...]], u: float
) -> np.ndarray | None:
    """Point of a rational B-spline at u (clamped to the domain); None when malformed."""
    n = len(cvs)
    p = deg
    if p < 1 or n < p + 1 or len(knots) != n + p + 1:
        return None
    k = np.asarray(knots, dtype=np.float64)
    lo, hi = k[p], k[n]
    if not hi > lo:
        return None
    u = min(max(u, lo), hi)
    # The span with k[s] <= u < k[s+1]; at the very end, the last non-empty span.
    s = int(np.searchsorted(k, u, side="right")) - 1
    s = min(max(s, p), n - 1)
    while s > p and k[s] == k[s + 1]:
        s -= 1
    pts = np.asarray(cvs, dtype=np.float64)
    w = pts[:, 3:4]
    hom = np.hstack([pts[:, :3] * w, w])
    d = [hom[j].copy() for j in range(s - p, s + 1)]
    # de Boor's algorithm
    for r in range(1, p + 1):
        for j in range(p, r - 1, -1):
            i = s - p + j
            den = k[i + p - r + 1] - k[i]
            a = 0.0 if den == 0 else (u - k[i]) / den
            d[j] = (1 - a) * d[j - 1] + a * d[j]
    h = d[p]
    if h[3] == 0 or not np.all(np.isfinite(h)):
        return None
    return np.asarray(h[:3] / h[3])


def _rot(axis: int, deg: float) -> np.ndarray:
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    m = np.eye(4)
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    m[i, i], m[i, j], m[j, i], m[j, j] = c, -s, s, c
    return m


def object_matrices(scene: RenderScene, t: float) -> dict[str, np.ndarray]:
    """The animation matrix of every animated object at time t."""
    comps: dict[str, dict[str, float]] = {}
    for ch in scene.channels:
        values = []
        lo_y = hi_y = 0.0
        for name in ch.pcurves:
            pc = scene.pcurves.get(name)
            if pc is not None:
                v = eval_pcurve(pc[0], pc[1], pc[2], t)
                if v is not None:
                    values.append(v)
                    ys = [k[1] for k in _keys(pc[2])]
                    lo_y += min(ys)
                    hi_y += max(ys)
        if not values:
            continue
        v = float(sum(values))
        if ch.curve is not None:
            c = scene.curves.get(ch.curve)
            if c is None or ch.coord is None:
                continue
            deg, knots = c[0], c[1]
            if len(knots) < 2 * deg + 2:
                continue
            k0, k1 = knots[deg], knots[len(knots) - deg - 1]
            u = k0 if hi_y == lo_y else k0 + (v - lo_y) / (hi_y - lo_y) * (k1 - k0)
            pt = eval_nurbs(c[0], c[1], c[2], u)
            if pt is None:
                continue
            v = float(pt[ch.coord])
        if math.isfinite(v):
            comps.setdefault(ch.obj, {})[ch.kind] = v
    out: dict[str, np.ndarray] = {}
    for obj, comp in comps.items():
        m = np.eye(4)
        m[:3, :3] = np.diag([comp.get(k, 1.0) for k in ("XScale", "YScale", "ZScale")])
        for axis, name in enumerate(("XRotate", "YRotate", "ZRotate")):
            if name in comp:
                m = _rot(axis, comp[name]) @ m
        m[:3, 3] += [comp.get(k, 0.0) for k in ("XTranslate", "YTranslate", "ZTranslate")]
        out[obj] = m
    return out


def frame_transforms(scene: RenderScene, t: float | None) -> dict[int, np.ndarray]:
    """New world matrices of the items the channels move at time t ({} for a still)."""
    if t is None or not scene.channels:
        return {}
    mats = object_matrices(scene, t)
    if not mats:
        return {}
    out: dict[int, np.ndarray] = {}
    for i, it in enumerate(scene.items):
        m = None
        for name in it.prim.objects:  # outermost first
            a = mats.get(name)
            if a is not None:
                m = a if m is None else m @ a
        if m is not None:
            out[i] = m @ np.asarray(it.prim.transform, dtype=np.float64)
    return out
