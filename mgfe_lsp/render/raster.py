"""A numpy z-buffer: triangles in camera coordinates to a nearest-triangle id per pixel.

Triangles are clipped against the near plane (so a camera inside a room or a solid works),
culled against the four side planes and projected; per triangle and pixel row the edge
functions bound the span of covered pixel centres (in float64, batches of spans), depth is
interpolated as 1/z (perspective-correct) and the nearest candidate wins.
"""

from __future__ import annotations

import numpy as np

#: Candidate pixels evaluated per batch (bounds the memory of one step to ~100 MB).
BATCH = 1 << 21


def _clip_near(tris: np.ndarray, ids: np.ndarray, near: float) -> tuple[np.ndarray, np.ndarray]:
    """Clip (T, 3, 3) camera-space triangles to z >= near; returns triangles and source ids."""
    z = tris[:, :, 2]
    behind = z < near
    nb = behind.sum(axis=1)
    keep = [tris[nb == 0]]
    keep_ids = [ids[nb == 0]]

    def cut(p: np.ndarray, q: np.ndarray) -> np.ndarray:
        # Point on segment p->q at z = near (p and q on opposite sides).
        t = (near - p[:, 2]) / (q[:, 2] - p[:, 2])
        out = p + t[:, None] * (q - p)
        out[:, 2] = near
        return np.asarray(out)

    one = nb == 1
    if np.any(one):
        t1 = tris[one]
        # Rotate cyclically (orientation kept) so the vertex behind comes first.
        first = np.argmax(behind[one], axis=1)
        order = (first[:, None] + np.arange(3)[None, :]) % 3
        t1 = np.take_along_axis(t1, order[:, :, None], axis=1)
        a, b, c = t1[:, 0], t1[:, 1], t1[:, 2]
        pab, pca = cut(a, b), cut(c, a)
        keep.append(np.stack([pab, b, c], axis=1))
        keep.append(np.stack([pab, c, pca], axis=1))
        keep_ids += [ids[one], ids[one]]
    two = nb == 2
    if np.any(two):
        t2 = tris[two]
        first = np.argmin(behind[two], axis=1)  # the one vertex in front
        order = (first[:, None] + np.arange(3)[None, :]) % 3
        t2 = np.take_along_axis(t2, order[:, :, None], axis=1)
        a, b, c = t2[:, 0], t2[:, 1], t2[:, 2]
        keep.append(np.stack([a, cut(a, b), cut(a, c)], axis=1))
        keep_ids.append(ids[two])
    return np.concatenate(keep), np.concatenate(keep_ids)


def rasterize(
    c: np.ndarray,
    tan_h: float,
    tan_v: float,
    width: int,
    height: int,
    near: float,
    cull_back: np.ndarray | None = None,
    cancel: object = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Nearest triangle per pixel.

    `c`: camera-space triangles (x right, y up, z forward) as (3 coordinates, 3 corners, T)
    float64 arrays: every setup step then runs on contiguous rows, a fraction of the cost of
    the (T, 3, 3) layout's strided reductions on large meshes. `cull_back`: per-triangle
    flags; those triangles are dropped when seen from behind (one-sided materials). Returns
    (ids, depth), both (H*W,) in row-major order: the index of the nearest triangle (-1 where
    nothing) and its camera-space z (inf where nothing). `cancel`: a callable polled between
    batches."""
    npix = width * height
    ids_buf = np.full(npix, -1, dtype=np.int64)
    z_buf = np.full(npix, np.inf)
    n_tris = c.shape[2]
    if n_tris == 0:
        return ids_buf, z_buf
    x, y, z = c[0], c[1], c[2]
    zh, zv = z * tan_h, z * tan_v
    # Side planes through the eye: every corner outside the same one means out of view.
    out = (
        ((x[0] > zh[0]) & (x[1] > zh[1]) & (x[2] > zh[2]))
        | ((x[0] < -zh[0]) & (x[1] < -zh[1]) & (x[2] < -zh[2]))
        | ((y[0] > zv[0]) & (y[1] > zv[1]) & (y[2] > zv[2]))
        | ((y[0] < -zv[0]) & (y[1] < -zv[1]) & (y[2] < -zv[2]))
        | ((z[0] < near) & (z[1] < near) & (z[2] < near))
        | ~np.isfinite(x.sum(axis=0) + y.sum(axis=0) + z.sum(axis=0))
    )
    if cull_back is not None:
        # Camera space (x right, y up, z forward) is left-handed, so the cross product of a
        # front face's edges points away from the eye there.
        ax, ay, az = x[1] - x[0], y[1] - y[0], z[1] - z[0]
        bx, by, bz = x[2] - x[0], y[2] - y[0], z[2] - z[0]
        facing = (
            (ay * bz - az * by) * x[0] + (az * bx - ax * bz) * y[0] + (ax * by - ay * bx) * z[0]
        )
        out |= (facing < 0) & cull_back
    keep = np.flatnonzero(~out)
    if len(keep) == 0:
        return ids_buf, z_buf
    ids = keep
    if len(keep) < n_tris:
        c = c[:, :, keep]
    if np.any(c[2] < near):
        tris, ids = _clip_near(np.ascontiguousarray(c.transpose(2, 1, 0)), ids, near)
        c = np.ascontiguousarray(tris.transpose(2, 1, 0))
    zc = c[2]
    sx = (c[0] / zc / tan_h + 1.0) * (0.5 * width)
    sy = (1.0 - c[1] / zc / tan_v) * (0.5 * height)
    ex1, ey1 = sx[1] - sx[0], sy[1] - sy[0]
    ex2, ey2 = sx[2] - sx[0], sy[2] - sy[0]
    area = ex1 * ey2 - ex2 * ey1
    y0 = np.maximum(0, np.ceil(np.minimum(np.minimum(sy[0], sy[1]), sy[2]) - 0.5))
    y1 = np.minimum(height - 1, np.floor(np.maximum(np.maximum(sy[0], sy[1]), sy[2]) - 0.5))
    xmin = np.minimum(np.minimum(sx[0], sx[1]), sx[2])
    xmax = np.maximum(np.maximum(sx[0], sx[1]), sx[2])
    ok = (area != 0) & np.isfinite(area) & (y1 >= y0) & (xmax >= 0.5) & (xmin <= width - 0.5)
    sel = np.flatnonzero(ok)
    if len(sel) == 0:
        return ids_buf, z_buf
    if len(sel) < len(ok):
        sx, sy, zc = sx[:, sel], sy[:, sel], zc[:, sel]
        area, ids, xmin, xmax = area[sel], ids[sel], xmin[sel], xmax[sel]
        y0, y1 = y0[sel], y1[sel]
        ex1, ey1, ex2, ey2 = ex1[sel], ey1[sel], ex2[sel], ey2[sel]
    y0, y1 = y0.astype(np.int64), y1.astype(np.int64)
    sgn = np.sign(area)
    # 1/z is affine in screen space: 1/z = A x + B y + C.
    iz = 1.0 / zc
    d1, d2 = iz[1] - iz[0], iz[2] - iz[0]
    pa = (d1 * ey2 - d2 * ey1) / area
    pb = (d2 * ex1 - d1 * ex2) / area
    pc = iz[0] - pa * sx[0] - pb * sy[0]
    rows = y1 - y0 + 1
    # Process (triangle, row) spans in batches of about BATCH pixels.
    est = rows * np.minimum(np.ceil(xmax - xmin) + 1, width)
    cum = np.cumsum(est)
    start = 0
    sxt, syt = np.ascontiguousarray(sx.T), np.ascontiguousarray(sy.T)
    while start < len(rows):
        if callable(cancel) and cancel():
            raise InterruptedError("render cancelled")
        base = cum[start - 1] if start else 0.0
        stop = int(np.searchsorted(cum, base + BATCH, side="right"))
        stop = max(stop, start + 1)
        _spans(slice(start, stop), sxt, syt, sgn, rows, y0, pa, pb, pc, ids, width, z_buf, ids_buf)
        start = stop
    return ids_buf, z_buf


def _spans(
    sl: slice,
    sx: np.ndarray,
    sy: np.ndarray,
    sgn: np.ndarray,
    rows: np.ndarray,
    y0: np.ndarray,
    pa: np.ndarray,
    pb: np.ndarray,
    pc: np.ndarray,
    ids: np.ndarray,
    width: int,
    z_buf: np.ndarray,
    ids_buf: np.ndarray,
) -> None:
    """Rasterise the rows of triangles `sl`: per row the edge functions bound an x-span."""
    r = rows[sl]
    t = np.repeat(np.arange(sl.start, sl.stop), r)
    first = np.repeat(np.cumsum(r) - r, r)
    py = y0[t] + (np.arange(len(t)) - first)
    cy = py + 0.5
    lo = np.full(len(t), -np.inf)
    hi = np.full(len(t), np.inf)
    for a, b in ((0, 1), (1, 2), (2, 0)):
        xa, ya = sx[t, a], sy[t, a]
        dx, dy = sx[t, b] - xa, sy[t, b] - ya
        s = sgn[t]
        # Inside when s * (dx * (cy - ya) - dy * (x - xa)) >= 0, i.e. beta * x <= alpha.
        beta = s * dy
        alpha = s * (dx * (cy - ya) + dy * xa)
        with np.errstate(divide="ignore", invalid="ignore"):
            bound = alpha / beta
        pos = beta > 0
        neg = beta < 0
        hi = np.where(pos, np.minimum(hi, bound), hi)
        lo = np.where(neg, np.maximum(lo, bound), lo)
        flat_out = (beta == 0) & (alpha < 0)
        hi = np.where(flat_out, -np.inf, hi)
    # Pixel centres i + 0.5 within [lo, hi] (inclusive, a hair of slack for shared edges).
    slack = 1e-9 * (1.0 + np.abs(hi) + np.abs(lo))
    i0 = np.maximum(0, np.ceil(np.nan_to_num(lo - slack, neginf=-1.0) - 0.5)).astype(np.int64)
    i1 = np.minimum(width - 1, np.floor(np.nan_to_num(hi + slack, posinf=2.0 * width) - 0.5))
    i1 = i1.astype(np.int64)
    n = np.maximum(i1 - i0 + 1, 0)
    total = int(n.sum())
    if total == 0:
        return
    keep = n > 0
    t, py, i0, n = t[keep], py[keep], i0[keep], n[keep]
    tt = np.repeat(t, n)
    off = np.repeat(np.cumsum(n) - n, n)
    px = np.repeat(i0, n) + (np.arange(total) - off)
    pyy = np.repeat(py, n)
    inv = pa[tt] * (px + 0.5) + pb[tt] * (pyy + 0.5) + pc[tt]
    good = inv > 0
    if not np.all(good):
        tt, px, pyy, inv = tt[good], px[good], pyy[good], inv[good]
    dz = 1.0 / inv
    pix = pyy * width + px
    np.minimum.at(z_buf, pix, dz)
    win = dz == z_buf[pix]
    ids_buf[pix[win]] = ids[tt[win]]
