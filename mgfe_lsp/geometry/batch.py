"""The lint path's small-face checks at array speed, with the scalar checks as the fallback.

Real scenes are mostly triangles and quads. `checks.lint_small_face` decides one of them in
plain Python (about 70 us); here all of them are decided at once with numpy, by arity:

* the verdict that depends on the face alone (finite, not degenerate, strictly convex about
  its Newell normal) is cached by the face's vertex values, so repeated faces (instances,
  includes, a re-lint of an edited scene) are looked up, not recomputed;
* what depends on the instance (its transform, the precision of its world coordinates) is
  computed for every face, vectorised over the faces that share a transform.

A face the arrays cannot decide with a clear margin (near a threshold, non-finite, reflex,
under a singular transform, or with a finding to report) is left to the scalar path, which
gives the exact verdict and message: the batch only ever says "nothing to report".
"""

from __future__ import annotations

from collections import defaultdict
from itertools import chain

import numpy as np

from mgfe_lsp.geometry.checks import FLOAT32_INFO, TransformInfo, normals_finite
from mgfe_lsp.rules.geometry import MIN_SCALE
from mgfe_lsp.semantics.scene import Primitive

#: The scalar thresholds (`lint_small_face`) times this margin: closer calls go scalar.
_MARGIN = 4.0
#: Face verdicts kept between calls (vertex values -> smallest edge, or -1: undecided).
_CACHE_LIMIT = 200_000
_verdicts: dict[tuple[tuple[float, float, float], ...], float] = {}

Key = tuple[tuple[float, float, float], ...]


def _points(keys: list[Key]) -> np.ndarray:
    """(n, k, 3) array of n faces of k corners: from one flat run of floats, twice as fast as
    numpy's conversion of nested tuples."""
    k = len(keys[0])
    flat = chain.from_iterable(chain.from_iterable(keys))
    return np.fromiter(flat, np.float64, len(keys) * k * 3).reshape(len(keys), k, 3)


def _decide(keys: list[Key]) -> np.ndarray:
    """Smallest edge length of each face (all of one arity) that is clearly fine, else -1."""
    p = _points(keys)
    q = np.roll(p, -1, axis=1)
    with np.errstate(all="ignore"):  # non-finite faces become NaN and fail every test
        e = q - p  # edge i runs from corner i to corner i + 1
        nrm = np.stack(
            [
                ((p[..., 1] - q[..., 1]) * (p[..., 2] + q[..., 2])).sum(axis=1),
                ((p[..., 2] - q[..., 2]) * (p[..., 0] + q[..., 0])).sum(axis=1),
                ((p[..., 0] - q[..., 0]) * (p[..., 1] + q[..., 1])).sum(axis=1),
            ],
            axis=1,
        )
        lengths = np.sqrt((e * e).sum(axis=2))
        size = lengths.max(axis=1)
        nlen = np.sqrt((nrm * nrm).sum(axis=1))
        turn = (np.cross(np.roll(e, 1, axis=1), e) * nrm[:, None, :]).sum(axis=2)
        ok = np.isfinite(p).all(axis=(1, 2)) & (size > 0)
        ok &= nlen > _MARGIN * 1e-9 * size * size
        ok &= (turn > (_MARGIN * 1e-9 * nlen * size * size)[:, None]).all(axis=1)
    return np.where(ok, lengths.min(axis=1), -1.0)


#: Not a verdict (those are an edge length or -1): the key is not cached.
_UNKNOWN = -2.0


def _verdicts_for(keys: list[Key]) -> list[float]:
    # A tuple does not keep its hash, and hashing twelve floats is most of the cost here:
    # each key is hashed once when it is cached, four times when it is not.
    get = _verdicts.get
    found = [get(key, _UNKNOWN) for key in keys]
    groups: dict[int, dict[Key, int]] = defaultdict(dict)  # arity -> key -> its slot
    for key, v in zip(keys, found, strict=True):
        if v == _UNKNOWN:
            group = groups[len(key)]
            group.setdefault(key, len(group))
    if not groups:
        return found
    if len(_verdicts) + sum(map(len, groups.values())) > _CACHE_LIMIT:
        _verdicts.clear()
    decided: dict[int, list[float]] = {}
    for arity, group in groups.items():
        decided[arity] = _decide(list(group)).tolist()
        _verdicts.update(zip(group, decided[arity], strict=True))
    for i, v in enumerate(found):
        if v == _UNKNOWN:
            key = keys[i]
            found[i] = decided[len(key)][groups[len(key)][key]]
    return found


def small_faces(prims: list[Primitive], transforms: TransformInfo) -> tuple[set[int], int]:
    """Indices of the checked triangles and quads with nothing to report, and their triangles.

    Every other primitive is left to `checks.lint_small_face` and `checks.analyse`.
    """
    index: list[int] = []
    keys: list[Key] = []
    for i, prim in enumerate(prims):
        vs = prim.vertices
        if prim.keyword != "f" or prim.holes or not 3 <= len(vs) <= 4:
            continue
        if not normals_finite(vs):
            continue  # the general path reports a non-finite normal
        index.append(i)
        keys.append(tuple([v.point for v in vs]))
    handled: set[int] = set()
    if not index:
        return handled, 0
    # Per transform (one object per `xf` context): usable, its 3x4 rows, its smallest stretch.
    slot: dict[int, int] = {}
    rows: list[list[list[float]]] = []
    stretch: list[float] = []
    by_arity: dict[int, list[tuple[int, Key, float, int]]] = defaultdict(list)
    for i, key, smallest in zip(index, keys, _verdicts_for(keys), strict=True):
        if smallest <= 0:
            continue
        t = prims[i].transform
        j = slot.get(id(t))
        if j is None:
            sv, finite, m = transforms.get(t)
            usable = finite and sv[0] != 0 and sv[-1] > _MARGIN * 1e-12 * sv[0]
            usable = usable and sv[-1] >= MIN_SCALE
            j = slot[id(t)] = len(rows) if usable else -1
            if usable:
                rows.append(m)
                stretch.append(float(sv[-1]))
        if j >= 0:
            by_arity[len(key)].append((i, key, smallest, j))
    triangles = 0
    mats = np.array(rows, dtype=np.float64).reshape(-1, 3, 4)
    lo = np.array(stretch, dtype=np.float64)
    for arity, members in by_arity.items():
        pts = _points([g[1] for g in members])
        which = np.array([g[3] for g in members], dtype=np.intp)
        mat = mats[which]
        world = np.einsum("nij,nkj->nki", mat[:, :, :3], pts) + mat[:, None, :, 3]
        coord = np.abs(world).max(axis=(1, 2))
        feature = np.array([g[2] for g in members]) * lo[which]
        coord = np.maximum(coord, feature)
        # Well clear of every precision threshold (the smallest is float32's): no finding.
        clear = (feature > _MARGIN * FLOAT32_INFO * coord).tolist()
        for g, c in zip(members, clear, strict=True):
            if c:
                handled.add(g[0])
                triangles += arity - 2
    return handled, triangles
