"""Positions read from an incremental parse's nodes equal those of a table of line starts.

An incremental parse leaves its line starts to be computed when asked for, and the server's
`LineIndex` finds lines on the parse's nodes instead: every offset's position, every line's
start and end, and every position's offset must be what the text's own line table says.
"""

from __future__ import annotations

from hypothesis import given, settings
from lsprotocol import types
from test_reparse import scenes_and_edits

from mgfe_lsp.server.completion import line_words
from mgfe_lsp.server.positions import UTF16, UTF32, LineIndex
from mgfe_lsp.syntax.incremental import reparse
from mgfe_lsp.syntax.parser import Parser


def agree(text: str, on_nodes: LineIndex, on_text: LineIndex) -> None:
    assert on_nodes.nodes is not None and on_text.nodes is None
    assert on_nodes.nlines == on_text.nlines == len(on_text.starts)
    for offset in range(len(text) + 1):
        assert on_nodes.position(offset) == on_text.position(offset), offset
    for line in range(on_text.nlines + 2):
        assert on_nodes.line_start(line) == on_text.line_start(line), line
        for col in (0, 1, 3, 200):
            pos = types.Position(line=line, character=col)
            assert on_nodes.offset(pos) == on_text.offset(pos), (line, col)
    for line in range(on_text.nlines):
        assert on_nodes._line_end(line) == on_text._line_end(line), line


@settings(max_examples=200, deadline=None)
@given(scenes_and_edits())
def test_positions_on_the_nodes_of_an_edited_parse(
    case: tuple[str, list[tuple[int, int, str]]],
) -> None:
    text, edits = case
    parser = Parser()
    cur = parser.parse(text, path="scene.mgfe")
    for a, b, new in edits:
        text = text[:a] + new + text[b:]
        got = reparse(parser, cur, text, a, b, len(new))
        cur = got[0] if got is not None else parser.parse(text, path="scene.mgfe")
        if cur.starts is not None:
            continue  # parsed whole: its own table
        for encoding in (UTF16, UTF32):
            agree(text, LineIndex(text, encoding, parse=cur), LineIndex(text, encoding))
        fresh = Parser().parse(text, path="scene.mgfe")
        for offset in range(len(text) + 1):
            assert line_words(cur, offset) == line_words(fresh, offset)
        assert cur.starts is None  # nothing above asked for the table
        assert cur.line_starts == fresh.line_starts


def test_a_continued_line_and_the_empty_last_line() -> None:
    parser = Parser()
    text = "v a =\n\tp 0 0 \\\n1\n# é\n"
    old = parser.parse(text)
    new_text = text[:2] + "b" + text[3:]
    got = reparse(parser, old, new_text, 2, 3, 1)
    assert got is not None and got[0].starts is None
    index = LineIndex(new_text, UTF16, parse=got[0])
    assert index.nlines == 5  # the empty line after the last newline counts
    assert index.line_start(2) == new_text.index("1\n")  # inside the continued entity
    assert index.position(len(new_text)) == types.Position(line=4, character=0)
    assert line_words(got[0], new_text.index("1\n") + 1) == ["p", "0", "0", "1"]


def test_lookups_out_of_order_agree() -> None:
    parser = Parser()
    text = "".join(f"v v{k} =\n  p {k} 0 \\\n  0\n" for k in range(40))
    old = parser.parse(text)
    new_text = text[:3] + "x" + text[3:]
    got = reparse(parser, old, new_text, 3, 3, 1)
    assert got is not None and got[0].starts is None
    on_nodes, on_text = LineIndex(new_text, parse=got[0]), LineIndex(new_text)
    offsets = list(range(len(new_text) + 1))
    for offset in offsets[::7] + offsets[::-3] + offsets[5::11]:
        assert on_nodes.position(offset) == on_text.position(offset), offset
