"""An incremental re-parse equals a fresh parse of the edited text, after any edit sequence."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from mgfe_lsp.syntax.incremental import reparse
from mgfe_lsp.syntax.parser import Parser
from mgfe_lsp.syntax.tree import ParseResult

LINES = [
    "v a =", "  p 0 0 0", "0 0 0", "v b = a", "  n 0 0 1", "f a b c", "# comment", "",
    "m red =", "  rd .5", "{", "}", "{ block", "xf -t 1 0 0", "xf", "o obj", "o",
    "sph a 1 \\", "  ", "F a b", "#bad", "p 1 2", "c", "cxy .3 .3", "i x.mgf",
]  # fmt: skip
PIECES = ["\n", "\\\n", "{", "}", "0", " ", "v", "a", "#", "p 1 2 3\n", "v q =\n", "é", "\t"]


def shape(p: ParseResult) -> tuple:
    nodes = [(n.kind, n.start, n.text, n.line, n.nlines, n.words, n.word_spans()) for n in p.nodes]
    diags = [(d.rule.code, d.start, d.end, d.message, d.fix) for d in p.diagnostics]
    return nodes, diags, p.line_starts, p.to_text()


@st.composite
def scenes_and_edits(draw: st.DrawFn) -> tuple[str, list[tuple[int, int, str]]]:
    lines = draw(st.lists(st.sampled_from(LINES), min_size=0, max_size=30))
    text = "".join(f"{ln}\n" for ln in lines)
    if draw(st.booleans()) and text:
        text = text[:-1]  # no final newline
    edits = []
    length = len(text)
    for _ in range(draw(st.integers(1, 6))):
        a = draw(st.integers(0, length))
        b = draw(st.integers(a, min(length, a + 12)))
        new = "".join(draw(st.lists(st.sampled_from(PIECES), max_size=3)))
        edits.append((a, b, new))
        length += len(new) - (b - a)
    return text, edits


@settings(max_examples=300, deadline=None)
@given(scenes_and_edits(), st.sampled_from(["mgf", "mgfe"]))
def test_reparse_equals_fresh_parse(
    case: tuple[str, list[tuple[int, int, str]]], dialect: str
) -> None:
    text, edits = case
    parser = Parser()
    path = f"scene.{dialect}"
    cur = parser.parse(text, path=path)
    for a, b, new in edits:
        text = text[:a] + new + text[b:]
        got = reparse(parser, cur, text, a, b, len(new))
        cur = got[0] if got is not None else parser.parse(text, path=path)
        assert shape(cur) == shape(Parser().parse(text, path=path))


def test_a_continued_closing_brace_does_not_end_a_block_comment() -> None:
    # Found by the test above: `}` after a backslash continues the line before it, so the
    # block comment an edit opens runs to the end of the file, as a fresh parse reads it.
    case = ("v a =\nv a =\nv a =\nsph a 1 \\\n}\nv a =\n", [(1, 13, "\n{")])
    test_reparse_equals_fresh_parse.hypothesis.inner_test(case, "mgf")


def test_a_deleted_line_takes_its_node_with_it() -> None:
    # Deleting one of several identical lines: the lines after it keep their own nodes
    # (moved), and the deleted line's node is the one that goes. A definition in a checkpoint
    # holds its node; one the document no longer has is never moved by later edits.
    parser = Parser()
    old = parser.parse("v a =\n" * 5 + "v b =\n", path="r.mgf")
    before = list(old.nodes)
    got = reparse(parser, old, "v a =\n" * 4 + "v b =\n", 12, 18, 0)
    assert got is not None
    new = got[0].nodes
    assert [n.start for n in new] == [0, 6, 12, 18, 24]
    assert [before.index(n) for n in new] == [0, 1, 3, 4, 5]
    assert not any(n is before[2] for n in new)
