"""D8: where mgfe and mgflib read a line differently, the formatter keeps the deciding bytes.

Each case is checked with the formatter's own second reading (`mgflib_reading`) and, where
pyradiance is installed, with Radiance's real `mgf2rad`: its output must not change.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from oracle import _run_on_file, radiance_bin

from mgfe_lsp.fmt import FormatOptions, UnsafeFormatError, format_text
from mgfe_lsp.fmt.safety import assert_same_for_mgflib, mgflib_reading

VERTS = "v a =\n\tp 0 0 0\nv b =\n\tp 1 0 0\nv c =\n\tp 1 1 0\nv d =\n\tp 0 1 0\n"
VERTS += "v e =\n\tp 0 0 1\nv f =\n\tp 1 0 1\n"
MAT = "m white =\n\tc\n\trd .5\n"

CASES = {
    # (a) one 7-vertex polygon to mgflib, two triangles to mgfe
    "bare-cr-in-lf": MAT + VERTS + "f a b c\rf a c f\n",
    # (b) mgflib joins the comment and the face after `\`+LF; CRLF would not be joined
    "crlf-comment-continued-by-lf": (MAT + VERTS).replace("\n", "\r\n")
    + "# note \\\nf a b c\r\nf a c d\r\n",
    # (c) mgfe joins `rs\`+CR, mgflib reads the word `rs\`
    "backslash-cr": "m shiny =\n\tc\n\trd .2\n\trs\\\r.6 .05\n" + VERTS + "f a b c\n",
    "cr-only-long-face": (MAT + VERTS).replace("\n", "\r") + "f " + " a b c d" * 12 + "\r",
    "crlf-continuation": MAT + VERTS + "f a b \\\r\nc\n",
}
WIDE = FormatOptions(width=40)


@pytest.mark.parametrize("case", sorted(CASES))
def test_formatter_keeps_the_mgflib_reading(case: str) -> None:
    text = CASES[case]
    for options in (FormatOptions(), WIDE):
        out = format_text(text, options)
        assert mgflib_reading(out) == mgflib_reading(text)
        assert format_text(out, options) == out  # and it is stable


def test_issue_cases_keep_their_bytes() -> None:
    assert "f a b c\rf a c f\n" in format_text(CASES["bare-cr-in-lf"])
    assert "# note \\\nf a b c" in format_text(CASES["crlf-comment-continued-by-lf"])
    assert "rs\\\r.6 .05" in format_text(CASES["backslash-cr"])


def test_second_reading_models_mgflib() -> None:
    assert mgflib_reading("f a b c\rf a c f\n") == [
        (b"f", b"a", b"b", b"c", b"f", b"a", b"c", b"f")
    ]
    assert mgflib_reading("# x \\\nf a b c\n") == []  # the comment swallows the face
    assert mgflib_reading("# x \\\r\nf a b c\r\n") == [(b"f", b"a", b"b", b"c")]
    assert mgflib_reading("rs\\\r.6 .05\n") == [(b"rs\\", b".6", b".05")]
    assert mgflib_reading("p 0 \\\n1 0\n") == [(b"p", b"0", b"1", b"0")]
    assert mgflib_reading("p 0 0\x00 junk\np 1 1 1\n") == [
        (b"p", b"0", b"0"),
        (b"p", b"1", b"1", b"1"),
    ]
    assert mgflib_reading("f " + "a " * 3000 + "\n") == [(b"<ELINE>",)]


def test_check_refuses_a_changed_second_reading() -> None:
    with pytest.raises(UnsafeFormatError):
        assert_same_for_mgflib("f a b c\rf a c f\n", "f a b c\nf a c f\n")
    assert_same_for_mgflib("p 0 0 1.0\n", "p 0 0 1\n")  # a respelled number means the same


def _mgf2rad(path: Path) -> tuple[int | None, str]:
    v = _run_on_file("mgf2rad", (), path, 20, True, True, None)
    # Comments carry the file name and line numbers, which formatting may move.
    body = "\n".join(ln for ln in v.stdout.splitlines() if not ln.startswith("#"))
    return v.returncode, re.sub(r"[ \t]+", " ", body)


@pytest.mark.skipif(radiance_bin("mgf2rad") is None, reason="pyradiance is not installed")
@pytest.mark.parametrize("case", sorted(CASES))
def test_mgf2rad_output_unchanged_by_formatting(case: str, tmp_path: Path) -> None:
    text = CASES[case]
    before = tmp_path / "before.mgf"
    before.write_bytes(text.encode())
    after = tmp_path / "after" / "before.mgf"  # same name: mgf2rad names objects after it
    after.parent.mkdir()
    after.write_bytes(format_text(text, WIDE).encode())
    assert _mgf2rad(after) == _mgf2rad(before)
