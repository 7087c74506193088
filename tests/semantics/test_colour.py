"""Tests for mgfe_lsp.semantics.colour against independent colour-science computations."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mgfe_lsp.semantics import colour as ours
from mgfe_lsp.semantics.colour import (
    GRID_WAVELENGTHS,
    cct_to_xy,
    cmix_xy,
    cspec_problems,
    cspec_to_xy,
    in_spectrum_locus,
    mgflib_cspec_bug,
    xy_is_grey,
)

with warnings.catch_warnings():
    warnings.simplefilter("ignore")  # colour-science warns about optional SciPy features
    import colour
    from colour.colorimetry import planck_law

CMFS = colour.MSDS_CMFS["CIE 1931 2 Degree Standard Observer"]


# mgflib normalises X, Y and Z by their own observer sums; that moves xy by up to ~1e-4.
NORM_TOL = 2e-4


def monochromatic_xy(nm: float) -> tuple[float, float]:
    xyz = CMFS[nm]
    return float(xyz[0] / xyz.sum()), float(xyz[1] / xyz.sum())


# ---------------------------------------------------------------------------------------------
# verdicts: (lmin, lmax, values, mgflib accepts, a correct checker accepts)
VERDICTS = [
    (380, 780, [0, 0], False, False),
    (380, 780, [-1, 2], True, True),
    (380, 780, [-1, -1], False, False),
    (550, 560, [1, 0], False, True),  # rejected by mgflib only through the ybar pairing bug
    (550, 560, [0, 1], True, True),
    (300, 400, [1, 1], False, False),
    (780, 380, [1, 1], False, False),
    (200, 300, [1, 1], False, False),
    (800, 900, [1, 1], False, False),
    (380, 780, [1, 1], True, True),
    (400, 700, [1, 2, 3], True, True),
    (380, 390, [1, 1], True, True),
    (380, 780, [1] * 81, True, True),
]


@pytest.mark.parametrize(("lmin", "lmax", "values", "mgflib_ok", "ok"), VERDICTS)
def test_cspec_verdicts(lmin, lmax, values, mgflib_ok, ok):
    problems = cspec_problems(lmin, lmax, values)
    assert (problems == []) == ok, problems
    bug = mgflib_cspec_bug(lmin, lmax, values)
    # A portability note exactly when mgflib's verdict differs from the correct one.
    assert (bug is not None) == (mgflib_ok != ok), bug


def test_pairing_bug_message_names_the_cause():
    msg = mgflib_cspec_bug(550, 560, [1, 0])
    assert msg is not None and "rejects" in msg and "380 + 10 i" in msg


def test_mgflib_accepts_a_spectrum_without_luminance():
    # -ybar(700) + ybar(710) < 0, but mgflib weights the samples with ybar(380) = 0 and ybar(390).
    assert cspec_problems(700, 710, [-1, 1]) != []
    msg = mgflib_cspec_bug(700, 710, [-1, 1])
    assert msg is not None and "accepts" in msg


def test_rejection_messages_are_specific():
    assert "two values" in cspec_problems(380, 780, [1])[0]
    assert "zero" in cspec_problems(380, 780, [0, 0])[0]
    assert "luminance" in cspec_problems(380, 780, [-1, -1])[0]
    assert "inside 380..780" in cspec_problems(300, 400, [1, 1])[0]
    assert "finite" in cspec_problems(380, 780, [1, float("nan")])[0]


def _flat_fine(start: float) -> tuple[float, float, list[float]]:
    n = int(round((780 - start) / 5)) + 1
    return start, 780.0, [1.0] * n


def test_fine_step_shift_reported_when_not_starting_at_380():
    assert mgflib_cspec_bug(*_flat_fine(380)) is None
    msg = mgflib_cspec_bug(*_flat_fine(570))
    assert msg is not None and "shifts" in msg and "190 nm" in msg
    # The reference's boundary: 575..780 in 5 nm steps becomes all zeros in mgflib.
    assert cspec_problems(*_flat_fine(575)) == []
    msg = mgflib_cspec_bug(*_flat_fine(575))
    assert msg is not None and "rejects" in msg


def test_fine_step_spike_is_placed_correctly_whatever_the_start():
    expected = monochromatic_xy(550)
    for start in (380, 400, 420):
        n = int((780 - start) / 5) + 1
        values = [1.0 if start + 5 * i == 550 else 0.0 for i in range(n)]
        assert cspec_to_xy(start, 780, values) == pytest.approx(expected, abs=NORM_TOL)
    # mgflib would read the 400-nm list 20 nm too red: the note quotes a redder x.
    n = int((780 - 400) / 5) + 1
    msg = mgflib_cspec_bug(400, 780, [1.0 if 400 + 5 * i == 550 else 0.0 for i in range(n)])
    assert msg is not None
    shifted_x = float(msg.split("xy (")[1].split(",")[0])
    assert shifted_x > expected[0] + 0.05


def test_equal_energy_is_exactly_white():
    assert cspec_to_xy(380, 780, [1, 1]) == pytest.approx((1 / 3, 1 / 3), abs=1e-12)
    assert cspec_to_xy(380, 780, [5.0] * 41) == pytest.approx((1 / 3, 1 / 3), abs=1e-12)


def test_coarse_spike_matches_monochromatic_locus_point():
    assert cspec_to_xy(540, 560, [0, 1, 0]) == pytest.approx(monochromatic_xy(550), abs=NORM_TOL)


def test_cspec_to_xy_rejects_illegal_spectrum():
    with pytest.raises(ValueError):
        cspec_to_xy(380, 780, [0, 0])


def _planck_xy_1nm(t: float) -> tuple[float, float]:
    wl = np.asarray(CMFS.wavelengths, dtype=float)
    spectrum = planck_law(wl * 1e-9, t)
    xyz = spectrum @ np.asarray(CMFS.values)
    return float(xyz[0] / xyz.sum()), float(xyz[1] / xyz.sum())


@pytest.mark.parametrize("t", [1000, 2856, 4000, 6500, 10000, 100000])
def test_cct_matches_planck_integrated_at_1nm(t):
    assert cct_to_xy(t) == pytest.approx(_planck_xy_1nm(t), abs=2e-3)


def test_cct_known_values():
    # mgflib's own cxy fallback for cct 3000.
    assert cct_to_xy(3000) == pytest.approx((0.4370, 0.4041), abs=1e-3)
    d65 = colour.CCS_ILLUMINANTS["CIE 1931 2 Degree Standard Observer"]["D65"]
    assert cct_to_xy(6500) == pytest.approx(tuple(d65), abs=0.01)


def test_cct_equals_cspec_of_the_same_black_body():
    wl = GRID_WAVELENGTHS * 1e-9
    values = planck_law(wl, 4500.0)
    assert cct_to_xy(4500) == pytest.approx(cspec_to_xy(380, 780, list(values)), abs=1e-12)


@pytest.mark.parametrize("t", [999, 0, -5, float("nan")])
def test_cct_below_1000_is_illegal(t):
    with pytest.raises(ValueError):
        cct_to_xy(t)


def _xyz_mix(pairs):
    total = np.zeros(3)
    for w, xy, _ in pairs:
        xyz = colour.xy_to_XYZ(np.asarray(xy))  # Y = 1
        total += w * xyz
    return tuple(colour.XYZ_to_xy(total))


def test_cmix_is_additive_in_xyz():
    pairs = [
        (0.265, (0.64, 0.33), False),
        (0.67, (0.29, 0.60), False),
        (0.065, (0.15, 0.06), False),
    ]
    assert cmix_xy(pairs) == pytest.approx(_xyz_mix(pairs), abs=1e-12)
    # The RGB recipe of mgfdoc gives (close to) white.
    assert cmix_xy(pairs) == pytest.approx((1 / 3, 1 / 3), abs=3e-3)


def test_cmix_negative_weight_and_zero_weight():
    r, g = (0.64, 0.33), (0.29, 0.60)
    pairs = [(-1.0, r, False), (3.0, g, False)]
    assert cmix_xy(pairs) == pytest.approx(_xyz_mix(pairs), abs=1e-12)
    # A zero weight takes the other colour unchanged.
    assert cmix_xy([(0.0, r, False), (1.0, g, False)]) == g
    assert cmix_xy([(1.0, r, False), (0.0, g, True)]) == r


@pytest.mark.parametrize("pairs", [[], [(1.0, (0.3, 0.3), False), (-1.0, (0.4, 0.4), False)]])
def test_cmix_illegal(pairs):
    with pytest.raises(ValueError):
        cmix_xy(pairs)


def test_grey():
    assert xy_is_grey(0.323, 0.343)
    assert xy_is_grey(*cspec_to_xy(380, 780, [1, 1]))
    assert not xy_is_grey(0.3229, 0.33)
    assert not xy_is_grey(*cct_to_xy(3000))


@pytest.mark.parametrize(
    ("x", "y", "inside"),
    [(0.3, 0.3, True), (0.0, 0.38, False), (0.6, 0.5, False), (1.0, 0.0, False), (0.5, 0.5, False)],
)
def test_locus_cases(x, y, inside):
    assert in_spectrum_locus(x, y) is inside


@pytest.mark.parametrize("nm", [400, 460, 500, 520, 560, 620, 700])
def test_locus_edge_is_inside_and_just_outside_is_not(nm):
    x, y = monochromatic_xy(nm)
    assert in_spectrum_locus(x, y)
    # Step away from the white point, past the monochromatic point.
    dx, dy = x - 1 / 3, y - 1 / 3
    k = 1e-3 / float(np.hypot(dx, dy))
    assert not in_spectrum_locus(x + k * dx, y + k * dy)
    assert in_spectrum_locus(x - k * dx, y - k * dy)


def test_purple_line_is_included():
    blue, red = monochromatic_xy(380), monochromatic_xy(700)
    mid = ((blue[0] + red[0]) / 2, (blue[1] + red[1]) / 2)
    assert in_spectrum_locus(mid[0], mid[1] + 1e-3)
    assert not in_spectrum_locus(mid[0], mid[1] - 2e-3)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(0, 1e6), min_size=2, max_size=41))
def test_non_negative_spectra_land_inside_the_locus(values):
    if cspec_problems(380, 780, values):
        return
    x, y = cspec_to_xy(380, 780, values)
    # mgflib's per-channel normalisation moves the edge by well under 1e-3; pull towards white.
    assert in_spectrum_locus(x + (1 / 3 - x) * 1e-2, y + (1 / 3 - y) * 1e-2)


finite = st.floats(-1e4, 1e4, allow_nan=False)


@settings(max_examples=150, deadline=None)
@given(finite, finite, st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=50))
def test_cspec_functions_never_fail_unexpectedly(lmin, lmax, values):
    problems = cspec_problems(lmin, lmax, values)
    assert isinstance(problems, list)
    bug = mgflib_cspec_bug(lmin, lmax, values)
    assert bug is None or isinstance(bug, str)
    if not problems:
        x, y = cspec_to_xy(lmin, lmax, values)
        assert np.isfinite([x, y]).all()


def test_each_cspec_is_analysed_once_and_a_changed_list_afresh():
    # The checker asks three questions of one spectrum in a row; the analysis is kept for the
    # same list with the same contents, and only then.
    vals = [0.5] * 41
    assert cspec_problems(380, 780, vals) == []
    first = ours._analyse(380, 780, vals)
    again = ours._analyse(380, 780, vals)
    assert again[0] == first[0] and np.array_equal(again[2], first[2])
    again[2][:] = 7.0  # the caller's copy, not the kept one
    assert np.array_equal(ours._analyse(380, 780, vals)[2], first[2])
    vals[:] = [0.0] * 41  # the same list, changed: analysed again
    assert cspec_problems(380, 780, vals) == ["cspec values are all zero"]
    assert cspec_problems(380, 780, [0.5] * 41) == []  # an equal list, a new object
