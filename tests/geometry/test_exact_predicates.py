"""The polygon predicates' shortcuts give exactly what the full computations give."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from mgfe_lsp.geometry import batch
from mgfe_lsp.geometry.polygon import TOUCH_REL, _exact_orient_sign, _split_t_junctions

# Few distinct values, so that points often share a coordinate (the shortcut's case), with
# neighbours one ulp apart and magnitudes far apart (the cases rounding gets wrong).
_base = st.sampled_from([0.0, 1.0, -1.0, 0.1, 0.3, 1e-300, 5e-324, 1e300, 3.0, -7.5])
coord = st.one_of(
    _base,
    _base.map(lambda x: math.nextafter(x, math.inf)),
    st.floats(-1e6, 1e6, allow_nan=False),
)


def _sign(x: Fraction) -> int:
    return (x > 0) - (x < 0)


@settings(max_examples=2000, deadline=None)
@given(coord, coord, coord, coord, coord, coord)
def test_orientation_sign_is_the_rational_one(ax, ay, bx, by, cx, cy):
    fax, fay, fbx, fby, fcx, fcy = map(Fraction, (ax, ay, bx, by, cx, cy))
    exact = (fbx - fax) * (fcy - fay) - (fby - fay) * (fcx - fax)
    assert _exact_orient_sign(ax, ay, bx, by, cx, cy) == _sign(exact)


def _on_edge(xy: np.ndarray, a: int, b: int, k: int) -> bool:
    """Vertex k lies inside edge a-b (the definition, in numpy's arithmetic)."""
    d, rel = xy[b] - xy[a], xy[k] - xy[a]
    dd, t = float(d @ d), float(rel @ d)
    cross = float(d[0] * rel[1] - d[1] * rel[0])
    return k not in (a, b) and 0 < t < dd and abs(cross) <= TOUCH_REL * dd


def _t_junctions_reference(seq: list[int], xy: np.ndarray) -> list[int]:
    """Every vertex tested against every edge, the inner ones sorted along it."""
    out: list[int] = []
    for a, b in zip(seq, seq[1:] + seq[:1], strict=True):
        d = xy[b] - xy[a]
        inner = [k for k in sorted(set(seq)) if _on_edge(xy, a, b, k)]
        out += [a, *sorted(inner, key=lambda k: float((xy[k] - xy[a]) @ d))]
    return out


# Exactly on an edge, or off it by about the touch distance (1e-9 of the edge), either side.
grid = st.sampled_from([0.0, 0.25, 0.5, 1.0, -0.5, 1 / 3, 4e-10, 8e-10, 1.2e-9, 0.5 + 6e-10])


@settings(max_examples=500, deadline=None)
@given(st.lists(st.tuples(grid, grid), min_size=3, max_size=12), st.data())
def test_t_junction_split_is_the_full_test(points, data):
    xy = np.array(points, dtype=np.float64)
    seq = data.draw(st.lists(st.integers(0, len(points) - 1), min_size=3, max_size=16))
    assert _split_t_junctions(seq, xy) == _t_junctions_reference(seq, xy)


def test_face_verdicts_cached_or_not_are_the_arrays():
    unit = ((0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (1.0, 1.0, 0.0), (0.0, 1.0, 0.0))
    keys = [
        unit,
        unit[:3],
        ((0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (2.0, 0.0, 0.0)),  # collinear: undecided
        unit,  # a repeat within one call
        tuple((x + 5, y, z) for x, y, z in unit),
    ]
    expected = [float(batch._decide([k])[0]) for k in keys]
    assert expected[2] == -1.0 and expected[0] > 0
    batch._verdicts.clear()
    assert batch._verdicts_for(keys) == expected
    assert batch._verdicts_for(keys[1:] + [((9.0, 0, 0), (9, 1, 0), (8, 1, 0))]) == [
        *expected[1:],
        float(batch._decide([((9.0, 0, 0), (9, 1, 0), (8, 1, 0))])[0]),
    ]
