"""Tests for mgfe_lsp.semantics.ies."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mgfe_lsp.semantics.ies import IesFile, IesProblem, parse_ies

REAL = Path(__file__).resolve().parents[2] / "corpus" / "real"


def build(
    header: str | None = "IESNA:LM-63-2002",
    keywords: tuple[str, ...] = (
        "[TEST] 123",
        "[TESTLAB] lab",
        "[ISSUEDATE] 2024-01-01",
        "[MANUFAC] maker",
    ),
    tilt: str = "NONE",
    tilt_block: str = "",
    counts: str | None = None,
    vert: tuple[float, ...] = (0, 45, 90),
    horiz: tuple[float, ...] = (0, 90),
    ptype: int = 1,
    candela: list[list[float]] | None = None,
    extra: str = "",
) -> str:
    if candela is None:
        candela = [[100.0 + 10 * h + v for v in range(len(vert))] for h in range(len(horiz))]
    if counts is None:
        counts = f"1 1000 1.0 {len(vert)} {len(horiz)} {ptype} 2 0.5 0.6 0.1"
    lines = [header] if header is not None else []
    lines += list(keywords)
    lines.append(f"TILT={tilt}")
    if tilt_block:
        lines.append(tilt_block)
    lines += [counts, "1.0 1.0 50"]
    lines.append(" ".join(f"{a:g}" for a in vert))
    lines.append(" ".join(f"{a:g}" for a in horiz))
    lines += [" ".join(f"{c:g}" for c in row) for row in candela]
    if extra:
        lines.append(extra)
    return "\n".join(lines) + "\n"


def errors(result) -> list[IesProblem]:
    assert isinstance(result, list), "expected problems, got a parsed file"
    return [p for p in result if p.severity == "error"]


def ok(result) -> IesFile:
    assert isinstance(result, IesFile), [p for p in result if p.severity == "error"]
    return result


def line_of(text: str, needle: str) -> int:
    return next(i for i, s in enumerate(text.splitlines(), 1) if needle in s)


def test_real_file():
    real = REAL / "radiance-examp1.ies"
    text = real.read_text()
    f = ok(parse_ies(text))
    assert f.version == "LM-63-1995"
    assert f.tilt == "NONE" and f.tilt_data is None
    assert (f.n_lamps, f.lumens_per_lamp, f.candela_multiplier) == (2, 2900, 1.0)
    assert (f.photometric_type, f.units_type) == (1, 1)
    assert (
        len(f.vertical_angles) == 73 and f.vertical_angles[0] == 0 and f.vertical_angles[-1] == 180
    )
    assert f.horizontal_angles == (0, 22.5, 45, 67.5, 90)
    assert len(f.candela) == 5 and all(len(row) == 73 for row in f.candela)
    # The table starts and ends with the numbers printed in the file.
    data_tokens = text.split("TILT=NONE", 1)[1].split()
    assert f.candela[0][0] == float(data_tokens[13 + 73 + 5])
    assert f.candela[-1][-1] == float(data_tokens[-1])
    assert f.keyword("LUMINOUSGEOMETRY") == "examp1.mgf"
    assert f.input_watts == 63.7
    # The short header and the SCCSid line are portability warnings, not errors.
    assert {p.line for p in f.problems if p.severity == "warning"} == {1, 2}


@pytest.mark.parametrize(
    ("header", "version"),
    [
        ("IESNA:LM-63-2002", "LM-63-2002"),
        ("IESNA:LM-63-1995", "LM-63-1995"),
        ("IESNA91", "LM-63-1991"),
        ("IES:LM-63-2019", "LM-63-2019"),
    ],
)
def test_versions(header, version):
    keywords = ("[TEST] 1", "[TESTLAB] l", "[ISSUEDATE] d", "[MANUFAC] m")
    f = ok(parse_ies(build(header=header, keywords=keywords)))
    assert f.version == version
    assert f.header == header
    assert not f.problems


def test_1986_free_form_labels():
    f = ok(parse_ies(build(header=None, keywords=("Some luminaire", "made by someone"))))
    assert f.version == "LM-63-1986"
    assert f.labels == ("Some luminaire", "made by someone")
    assert f.keywords == ()


def test_missing_required_keyword_is_a_warning():
    f = ok(parse_ies(build(keywords=("[TEST] 1", "[MANUFAC] m"))))
    missing = {p.message.split("[")[1].rstrip("]") for p in f.problems}
    assert missing == {"TESTLAB", "ISSUEDATE"}


def test_more_continues_a_keyword():
    keywords = ("[TEST] 1", "[TESTLAB] l", "[ISSUEDATE] d", "[MANUFAC] first", "[MORE] second")
    assert ok(parse_ies(build(keywords=keywords))).keyword("MANUFAC") == "first\nsecond"


def test_numbers_may_wrap_anywhere():
    text = build()
    head, data = text.split("TILT=NONE\n")
    tokens = data.split()
    # One number per line, and everything on one line, give the same photometry.
    for layout in (
        "\n".join(tokens),
        " ".join(tokens),
        "\n\n".join(" ".join(tokens[i : i + 3]) for i in range(0, len(tokens), 3)),
    ):
        f = ok(parse_ies(head + "TILT=NONE\n" + layout + "\n"))
        assert f.candela == ok(parse_ies(text)).candela
        assert f.vertical_angles == (0, 45, 90)


def test_tilt_include():
    block = "1 3\n0 45 90\n1.0 0.9 0.8"
    f = ok(parse_ies(build(tilt="INCLUDE", tilt_block=block)))
    assert f.tilt_data is not None
    assert f.tilt_data.geometry == 1
    assert f.tilt_data.angles == (0, 45, 90)
    assert f.tilt_data.factors == (1.0, 0.9, 0.8)
    assert f.n_lamps == 1


def test_tilt_include_bad_geometry():
    text = build(tilt="INCLUDE", tilt_block="4 2\n0 90\n1 1")
    errs = errors(parse_ies(text))
    assert len(errs) == 1 and "geometry" in errs[0].message
    assert errs[0].line == line_of(text, "TILT=") + 1


def test_tilt_file_name_is_kept():
    assert ok(parse_ies(build(tilt="lamp.tlt"))).tilt == "lamp.tlt"


def test_no_tilt_line():
    errs = errors(parse_ies("IESNA:LM-63-2002\n[TEST] x\n1 2 3\n"))
    assert "TILT" in errs[0].message


def test_too_few_candela_values():
    text = build(candela=[[1, 2, 3], [4, 5]])
    errs = errors(parse_ies(text))
    assert len(errs) == 1
    assert "file ends" in errs[0].message and "horizontal angle 2" in errs[0].message
    assert errs[0].line == len(text.splitlines())


def test_too_many_values_is_a_warning():
    text = build(extra="7 8")
    (warning,) = ok(parse_ies(text)).problems
    assert "2 value(s)" in warning.message
    assert (warning.line, warning.column) == (line_of(text, "7 8"), 1)


def test_decreasing_angles():
    text = build(vert=(0, 60, 45, 90))
    errs = errors(parse_ies(text))
    assert [e.message for e in errs] == ["vertical angles decrease: 45 after 60"]
    assert errs[0].line == line_of(text, "0 60 45 90")
    assert errs[0].column == len("0 60 ") + 1


def test_repeated_angle_is_a_warning():
    f = ok(parse_ies(build(vert=(0, 45, 45, 90))))
    assert any("repeat" in p.message for p in f.problems)


@pytest.mark.parametrize(
    ("ptype", "vert", "horiz", "bad"),
    [
        (1, (0, 90, 190), (0,), "outside 0..180"),
        (1, (0, 90), (0, 400), "outside 0..360"),
        (2, (-90, 0, 95), (0, 90), "outside -90..90"),
        (3, (-90, 0, 90), (-100, 90), "outside -90..90"),
    ],
)
def test_angle_ranges_by_photometric_type(ptype, vert, horiz, bad):
    errs = errors(parse_ies(build(ptype=ptype, vert=vert, horiz=horiz)))
    assert any(bad in e.message for e in errs), errs


@pytest.mark.parametrize(
    ("ptype", "vert", "horiz"),
    [
        (1, (0, 90, 180), (0,)),
        (1, (90, 180), (0, 90, 180, 270, 360)),
        (1, (0, 90), (90, 180, 270)),
        (2, (-90, 0, 90), (-90, 0, 90)),
        (3, (0, 45, 90), (0, 90)),
    ],
)
def test_conventional_angle_sets_are_clean(ptype, vert, horiz):
    assert not ok(parse_ies(build(ptype=ptype, vert=vert, horiz=horiz))).problems


def test_unconventional_last_angle_is_a_warning():
    f = ok(parse_ies(build(vert=(0, 45, 80), horiz=(0, 45))))
    messages = " ".join(p.message for p in f.problems)
    assert "last vertical angle" in messages and "last horizontal angle" in messages


@pytest.mark.parametrize(
    ("counts", "needle"),
    [
        ("0 1000 1 3 2 1 2 0 0 0", "number of lamps"),
        ("1 0 1 3 2 1 2 0 0 0", "lumens per lamp"),
        ("1 1000 -1 3 2 1 2 0 0 0", "multiplier"),
        ("1 1000 1 3 2 4 2 0 0 0", "photometric type"),
        ("1 1000 1 3 2 1 3 0 0 0", "units type"),
        ("1.5 1000 1 3 2 1 2 0 0 0", "whole number"),
        ("1 1000 1 x 2 1 2 0 0 0", "expected a number"),
        ("1 1000 1 3 2 1 2 0 0 1e999", "too large"),
    ],
)
def test_bad_counts_line(counts, needle):
    text = build(counts=counts)
    errs = errors(parse_ies(text))
    assert any(needle in e.message for e in errs), errs
    assert all(e.line == line_of(text, counts) for e in errs if needle in e.message)


def test_absolute_photometry_and_1986_integers():
    f = ok(parse_ies(build(counts="1.0 -1 1 3 2 1 2 0 0 0")))
    assert f.n_lamps == 1 and f.lumens_per_lamp == -1


def test_negative_candela():
    text = build(candela=[[1, -2, 3], [4, 5, 6]])
    errs = errors(parse_ies(text))
    assert [e.message for e in errs] == ["candela value -2 is negative"]


def test_crlf_line_numbers():
    text = build(vert=(0, 60, 45, 90)).replace("\n", "\r\n")
    errs = errors(parse_ies(text))
    assert errs[0].line == line_of(text, "0 60 45 90")


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.text(max_size=400))
def test_never_raises_on_arbitrary_text(text):
    result = parse_ies(text)
    assert isinstance(result, (IesFile, list))


VALID = build(tilt="INCLUDE", tilt_block="2 2\n0 90\n1 1")
VALID_TOKENS = VALID.split()
# Tokens that stress the number reader: huge counts, non-integers, odd spellings.
NASTY = [
    "0",
    "-1",
    "1e9",
    "1e400",
    "nan",
    "inf",
    "3.5",
    ".",
    "-",
    "1,2",
    "[X]",
    "TILT=NONE",
    "999999999999",
]


@settings(max_examples=200, deadline=None)
@given(
    st.lists(
        st.tuples(
            st.integers(0, len(VALID_TOKENS) - 1),
            st.sampled_from(NASTY),
            st.sampled_from([" ", "\n", "\r\n", "\t"]),
        ),
        max_size=6,
    )
)
def test_never_raises_on_mutated_files(edits):
    tokens = list(VALID_TOKENS)
    seps = [" "] * len(tokens)
    for index, replacement, sep in edits:
        tokens[index] = replacement
        seps[index] = sep
    text = "".join(t + s for t, s in zip(tokens, seps, strict=True))
    # Keep the header on its own lines so that mutations reach the data part too.
    text = text.replace("TILT=INCLUDE", "\nTILT=INCLUDE\n", 1)
    result = parse_ies(text)
    if isinstance(result, list):
        assert all(1 <= p.line <= len(text.splitlines()) + 1 for p in result)
    else:
        assert len(result.candela) == len(result.horizontal_angles)


def test_problem_flood_is_capped():
    # 300 vertical angles all equal: one "repeat" warning each, capped; the file still parses.
    data = "1 1 1 300 1 1 1 0 0 0\n1 1 0\n" + "0 " * 300 + "\n0\n" + "1 " * 300
    f = ok(parse_ies("TILT=NONE\n" + data))
    repeats = [p for p in f.problems if "repeat" in p.message]
    assert len(repeats) == 100 and "not shown" in repeats[-1].message
