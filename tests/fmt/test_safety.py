"""Refusal on syntax errors, --force, the equivalence check, line endings, fmt: off."""

from __future__ import annotations

import pytest

from mgfe_lsp.fmt import (
    FormatOptions,
    SyntaxErrorsFound,
    UnsafeFormatError,
    engine,
    format_text,
)
from mgfe_lsp.fmt.safety import mgflib_reading
from mgfe_lsp.syntax.parser import parse

FORCE = FormatOptions(force=True)


def test_refuses_syntax_errors() -> None:
    text = "v a =\np 1 2\nF a b c\n"
    with pytest.raises(SyntaxErrorsFound) as info:
        format_text(text)
    codes = {d.code for d in info.value.diagnostics}
    assert codes == {"MG104"}  # an unknown entity (MG101) is a warning: it does not refuse


def test_unterminated_block_comment_stays_a_comment() -> None:
    # A warning (MG107), so the text is formatted; what the comment swallowed is not touched.
    text = "o  x\no\n{ never closed\nv a =\np   0 0 0\n"
    assert format_text(text, path="x.mgfe") == "o x\no\n{ never closed\nv a =\np   0 0 0\n"


def test_force_leaves_malformed_lines_byte_for_byte() -> None:
    bad1 = "   p   1  2 \t\n"
    bad2 = "F  a b   c   \n"
    text = "v a =\n" + bad1 + "v b =\n      p 0 0 0\n" + bad2 + "o   x\nf a b c\no\n"
    out = format_text(text, FORCE)
    assert bad1 in out and bad2 in out
    assert out == "v a =\n" + bad1 + "v b =\n  p 0 0 0\n" + bad2 + "o x\n  f a b c\no\n"


def test_mgfe_entity_in_mgf_file_is_formatted_like_any_entity() -> None:
    text = "rectprism   a   b\nv a =\np 0 0 0\n"
    # MG109 is a warning (mgflib skips the line): the file is formatted, not refused.
    for options in (None, FORCE):
        assert format_text(text, options, path="scene.mgf").startswith("rectprism a b\n")
    assert format_text(text, path="scene.mgfe").startswith("rectprism a b\n")


def test_force_keeps_error_at_end_without_newline() -> None:
    text = "v a =\np 0 0 0\np 1 2"
    assert format_text(text, FORCE) == "v a =\n  p 0 0 0\np 1 2"


def test_equivalence_check_aborts_a_bad_result(monkeypatch: pytest.MonkeyPatch) -> None:
    # Simulate a formatter bug that drops a word: the check must catch it.
    real = engine._Renderer.entity

    def broken(self, node, level):
        piece = real(self, node, level)
        return piece.replace(" c", "") if node.keyword == "f" else piece

    monkeypatch.setattr(engine._Renderer, "entity", broken)
    with pytest.raises(UnsafeFormatError) as info:
        format_text("f a b c d\n")
    assert "would change the scene" in str(info.value)


def test_equivalence_check_catches_a_swallowed_line(monkeypatch: pytest.MonkeyPatch) -> None:
    real = engine._Renderer.comment

    def broken(self, node, level):  # a comment that suddenly continues onto the next line
        return real(self, node, level).rstrip("\n") + "\\\n"

    monkeypatch.setattr(engine._Renderer, "comment", broken)
    with pytest.raises(UnsafeFormatError):
        format_text("# note\nf a b c\n")


def test_comments_kept_verbatim_and_attached() -> None:
    text = "v a =\n   #  Odd   spacing\t kept\np 0 0 0\n# about the face\nf a b c\n"
    out = format_text(text)
    assert out == "v a =\n  #  Odd   spacing\t kept\n  p 0 0 0\n# about the face\nf a b c\n"


def test_comment_ending_in_backslash_does_not_start_continuing() -> None:
    text = "# ends in a backslash \\"  # no final newline: the backslash is a word
    out = format_text(text)
    assert out == "# ends in a backslash \\ \n"
    assert [n.words for n in parse(out).nodes] == [n.words for n in parse(text).nodes]


def test_entity_word_ending_in_backslash_at_eof() -> None:
    text = "f a b c\\"
    out = format_text(text)
    assert out == "f a b c\\ \n"
    assert parse(out).nodes[0].words == ("f", "a", "b", "c\\")


def test_continuation_at_eof_is_dropped_harmlessly() -> None:
    assert format_text("p 1 2 3 \\\n") == "p 1 2 3\n"


@pytest.mark.parametrize("eol", ["\n", "\r\n", "\r"])
def test_line_endings_are_kept(eol: str) -> None:
    text = eol.join(["v a =", "p 0 0 0", "", "", "o x", "f a b c", "o", ""])
    out = format_text(text)
    assert out == eol.join(["v a =", "  p 0 0 0", "", "o x", "  f a b c", "o", ""])


def test_mixed_line_endings_use_the_dominant_one() -> None:
    text = "v a =\r\np 0 0 0\r\nv b =\np 1 0 0\r\n"
    assert format_text(text) == "v a =\r\n  p 0 0 0\r\nv b =\r\n  p 1 0 0\r\n"


def test_crlf_files_are_never_wrapped() -> None:
    text = "f " + " ".join(f"v{i}" for i in range(60)) + "\r\n"
    out = format_text(text, FormatOptions(width=40))
    assert out == text
    lf = format_text(text.replace("\r\n", "\n"), FormatOptions(width=40))
    assert "\\\n" in lf


def test_crlf_continuation_is_left_alone() -> None:
    # mgfe joins `\` + CRLF, mgflib does not: the formatter must not pick a reading.
    text = "v a =\r\np 0 0 0\r\nf a \\\r\n\tb c\r\n"
    out = format_text(text)
    assert out.endswith("f a \\\r\n\tb c\r\n")


def test_cr_only_file_is_not_wrapped() -> None:
    # mgflib continues a line only after `\`+LF: in a CR file a `\`+CR continuation would be
    # a word `\` to it, so long lines stay on one line.
    text = "f " + " ".join(f"v{i}" for i in range(30)) + "\r"
    out = format_text(text, FormatOptions(width=40))
    assert out == text
    assert mgflib_reading(out) == mgflib_reading(text)


def test_byte_order_mark_is_kept() -> None:
    out = format_text("\ufeffv a =\np 0 0 0\n")
    assert out == "\ufeffv a =\n  p 0 0 0\n"


def test_fmt_off_to_end_of_file() -> None:
    text = "v a =\np 0 0 0\n# mgfe: fmt: off\n  f   a b c   \n\n\n\nxf"
    out = format_text(text)
    assert out == "v a =\n  p 0 0 0\n# mgfe: fmt: off\n  f   a b c   \n\n\n\nxf"


def test_fmt_off_region_keeps_structure_for_what_follows() -> None:
    text = "o x\n# mgfe: fmt: off\nf   a b c\n# mgfe: fmt: on\nf a   b c\no\n"
    assert format_text(text) == "o x\n# mgfe: fmt: off\nf   a b c\n# mgfe: fmt: on\n  f a b c\no\n"


def test_wrapping_never_crosses_mgflib_line_limit() -> None:
    # 1000 one-letter vertices: one line is under 4095 bytes, a narrow wrap would not be.
    words = " ".join("a" for _ in range(1000))
    text = f"o x\nf {words}\no\n"
    out = format_text(text, FormatOptions(width=10))
    line = out.splitlines()[1]
    assert len(out.splitlines()) == 3 and line.split() == ["f", *words.split()]


def test_numbers_untouched_by_default() -> None:
    text = "v a =\n  p .5 1. +5\n"
    assert format_text(text) == text


def test_normalized_numbers_keep_their_value() -> None:
    out = format_text("v a =\np .5 1E3 -0.0\n", FormatOptions(normalize_numbers=True))
    assert out == "v a =\n  p 0.5 1e3 -0\n"


def test_empty_and_blank_documents() -> None:
    assert format_text("") == ""
    assert format_text("\n\n  \n") == ""
