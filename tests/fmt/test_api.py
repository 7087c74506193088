"""Range formatting and minimal edits (the language server's entry points)."""

from __future__ import annotations

import pytest

from mgfe_lsp.diagnostics import Edit
from mgfe_lsp.fmt import (
    FormatOptions,
    SyntaxErrorsFound,
    format_edits,
    format_range,
    format_text,
)


def apply(text: str, edits: list[Edit]) -> str:
    for e in sorted(edits, key=lambda e: e.start, reverse=True):
        text = text[: e.start] + e.new_text + text[e.end :]
    return text


MESSY = "v a =\np   0 0 0\nv b =\np 1 \\\n   0 0\nv c =\np 0  1 0\n"


def test_range_formats_only_the_touched_logical_lines() -> None:
    start = MESSY.index("   0 0\n")  # inside the continuation line of the second `p`
    out = format_range(MESSY, start, start + 1)
    assert out == "v a =\np   0 0 0\nv b =\n  p 1 0 0\nv c =\np 0  1 0\n"


def test_range_uses_indentation_from_the_whole_document() -> None:
    text = "o x\no y\nf a b c\no\no\n"
    start = text.index("f a")
    assert format_range(text, start, start) == "o x\no y\n    f a b c\no\no\n"


def test_range_ignores_errors_elsewhere_but_not_inside() -> None:
    text = "p 1 2\nv a =\np    0 0 0\n"
    start = text.index("p    0")
    assert format_range(text, start, len(text)) == "p 1 2\nv a =\n  p 0 0 0\n"
    with pytest.raises(SyntaxErrorsFound):
        format_range(text, 0, 3)
    assert format_range(text, 0, 3, FormatOptions(force=True)) == text


def test_edits_are_minimal_and_reproduce_format_text() -> None:
    edits = format_edits(MESSY)
    assert apply(MESSY, edits) == format_text(MESSY)
    # Only blanks are touched: indentation inserted, runs of blanks shortened, the
    # continuation of the second `p` joined; no edit replaces a word or the whole document.
    assert all(e.new_text.strip(" ") == "" for e in edits)
    assert all(MESSY[e.start : e.end].strip(" \\\n") == "" for e in edits)
    assert edits[0] == Edit(MESSY.index("p   0"), MESSY.index("p   0"), "  ")
    assert edits[1] == Edit(MESSY.index("   0 0 0"), MESSY.index("   0 0 0") + 3, " ")
    assert all(a.end <= b.start for a, b in zip(edits, edits[1:], strict=False))


def test_no_edits_for_formatted_text() -> None:
    assert format_edits(format_text(MESSY)) == []


def test_edits_for_a_range() -> None:
    start = MESSY.index("v c")
    edits = format_edits(MESSY, range=(start, len(MESSY)))
    assert apply(MESSY, edits) == MESSY.replace("p 0  1 0", "  p 0 1 0")


def test_edits_count_the_byte_order_mark() -> None:
    text = "\ufeffv a =\np 0 0 0\n"
    edits = format_edits(text)
    assert apply(text, edits) == "\ufeffv a =\n  p 0 0 0\n"


def test_removed_blank_lines_are_small_edits() -> None:
    text = "v a =\n\n\n\n  p 0 0 0\n"
    edits = format_edits(text)
    assert apply(text, edits) == "v a =\n\n  p 0 0 0\n"
    assert sum(e.end - e.start for e in edits) == 2
