"""Tests for mgfe_lsp.semantics.gridfile."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mgfe_lsp.semantics.gridfile import Grid, GridProblem, parse_grid


def ok(result) -> Grid:
    assert isinstance(result, Grid), result
    return result


def errors(result) -> list[GridProblem]:
    assert isinstance(result, list), "expected problems, got a grid"
    return result


def test_order_is_x_fastest_then_y_then_z():
    nx, ny, nz = 3, 2, 4
    # Value = its own linear index, written one z-slab per line.
    flat = list(range(nx * ny * nz))
    slabs = [" ".join(str(v) for v in flat[k * nx * ny : (k + 1) * nx * ny]) for k in range(nz)]
    grid = ok(parse_grid(f"# a comment\n{nx} {ny} {nz}\n" + "\n".join(slabs), "kt"))
    assert (grid.nx, grid.ny, grid.nz) == (nx, ny, nz)
    for k in range(nz):
        for j in range(ny):
            for i in range(nx):
                assert grid.at(i, j, k) == i + nx * (j + ny * k)
    assert grid.values.shape == (nz, ny, nx)


@settings(max_examples=50, deadline=None)
@given(
    st.integers(1, 4),
    st.integers(1, 4),
    st.integers(1, 4),
    st.data(),
)
def test_any_line_layout_gives_the_same_grid(nx, ny, nz, data):
    n = nx * ny * nz
    values = data.draw(st.lists(st.floats(0, 1), min_size=n, max_size=n))
    seps = data.draw(
        st.lists(
            st.sampled_from([" ", "\t", "\n", "\r\n", "\n# note\n", "\n\n"]), min_size=n, max_size=n
        )
    )
    body = "".join(repr(v) + s for v, s in zip(values, seps, strict=True))
    for kind in ("kt", "albedo"):
        grid = ok(parse_grid(f"{nx} {ny} {nz}\n{body}", kind))
        assert np.array_equal(grid.values.ravel(), np.asarray(values))


def test_albedo_must_be_at_most_one_but_kt_need_not():
    text = "2 1 1\n0.5 1.5\n"
    assert ok(parse_grid(text, "ktgridfile")).at(1, 0, 0) == 1.5
    (err,) = errors(parse_grid(text, "albedogridfile"))
    assert "above 1" in err.message and (err.line, err.column) == (2, 5)


def test_negative_and_non_numbers_are_located():
    text = "# c\n\n3 1 1\n1 -2\n  x\n"
    errs = errors(parse_grid(text, "kt"))
    assert [(e.line, e.column) for e in errs] == [(4, 3), (5, 3)]
    assert "negative" in errs[0].message and "not a number" in errs[1].message


@pytest.mark.parametrize("bad", ["nan", "inf", "1e999", "0x10", "1,5"])
def test_non_finite_or_odd_spellings_are_rejected(bad):
    errs = errors(parse_grid(f"1 1 1\n{bad}\n", "kt"))
    assert errs[0].line == 2


def test_too_few_values():
    (err,) = errors(parse_grid("2 2 2\n1 2 3\n4\n\n", "kt"))
    assert "expected 8" in err.message and "found 4" in err.message and err.line == 3


def test_too_many_values_points_at_the_first_extra():
    (err,) = errors(parse_grid("1 1 2\n1 2\n 3 4\n", "kt"))
    assert "expected 2" in err.message and (err.line, err.column) == (3, 2)


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("", "no 'nx ny nz'"),
        ("# only a comment\n", "no 'nx ny nz'"),
        ("2 2\n1 1 1 1\n", "'nx ny nz'"),
        ("2 2 2 2\n", "'nx ny nz'"),
        ("0 1 1\n", "nx must be a positive integer"),
        ("1 1.5 1\n1\n", "ny must be a positive integer"),
        ("1 1 -1\n", "nz must be a positive integer"),
        ("#nocomment\n1 1 1\n1\n", "'#' starts a comment"),
    ],
)
def test_bad_headers(text, needle):
    errs = errors(parse_grid(text, "kt"))
    assert any(needle in e.message for e in errs), errs


def test_inline_comment_is_an_error_with_a_hint():
    (err,) = errors(parse_grid("1 1 1\n0.5 # half\n", "kt"))
    assert "own line" in err.message and err.column == 5


def test_huge_header_does_not_allocate():
    (err,) = errors(parse_grid("100000 100000 100000\n1\n", "kt"))
    assert "found 1" in err.message


def test_all_zero_is_a_warning():
    grid = ok(parse_grid("2 1 1\n0 0\n", "kt"))
    assert [p.severity for p in grid.problems] == ["warning"]


def test_unknown_kind_is_a_programming_error():
    with pytest.raises(ValueError):
        parse_grid("1 1 1\n1\n", "density")


@settings(max_examples=300, deadline=None)
@given(
    st.text(alphabet=st.sampled_from(list("0123456789 .-+eE#\n\r\tx,")), max_size=120)
    | st.text(max_size=120),
    st.sampled_from(["kt", "albedo"]),
)
def test_never_raises(text, kind):
    result = parse_grid(text, kind)
    if isinstance(result, Grid):
        assert result.values.size == result.nx * result.ny * result.nz
        assert (result.values >= 0).all()
        if kind == "albedo":
            assert (result.values <= 1).all()
    else:
        assert result and all(p.line >= 1 for p in result)
