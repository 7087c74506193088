"""What a checked scene keeps per line: a large scene holds a million of each record."""

from __future__ import annotations

import gc
import tracemalloc

from synth import synthetic_scene

from mgfe_lsp.semantics.checker import check_text
from mgfe_lsp.semantics.contexts import VertexDef
from mgfe_lsp.syntax.tree import Node


def test_records_hold_no_more_references_than_they_need() -> None:
    # Each reference is 8 bytes per line (nodes) or per vertex (definitions).
    assert Node.__basicsize__ - object.__basicsize__ <= 9 * 8
    assert VertexDef.__basicsize__ - object.__basicsize__ <= 8 * 8


def test_neighbouring_points_share_their_coordinates() -> None:
    r = check_text("v a =\n p 0.5 2 3\nv b =\n p 1.5 2 3\nv c =\n p 1.5 2 3\n")
    vertices = r.definitions["vertex"]
    a, b, c = vertices["a"], vertices["b"], vertices["c"]
    assert a.point == (0.5, 2.0, 3.0) and b.point == c.point == (1.5, 2.0, 3.0)
    assert a.point[1] is b.point[1] and a.point[2] is b.point[2]  # written the same
    assert c.point is b.point  # the same point again
    assert a.point[0] is not b.point[0]


def test_faces_share_their_empty_lists() -> None:
    r = check_text("v a =\n p 0 0 0\nv b =\n p 1 0 0\nv c =\n p 0 1 0\nf a b c\nf c b a\n")
    one, two = r.primitives
    assert one.numbers == one.holes == []
    assert one.numbers is two.numbers and one.holes is two.holes


def test_definitions_can_be_left_out_without_changing_the_findings() -> None:
    text = synthetic_scene(2_000) + "v unused =\n p 0 0 0\nf v0.0 v0.1 missing\n"
    full = check_text(text, "s.mgf")
    lean = check_text(text, "s.mgf", definitions=False)
    assert full.definitions["vertex"] and lean.definitions == {}
    assert [d.sort_key() for d in lean.diagnostics] == [d.sort_key() for d in full.diagnostics]
    assert len(lean.primitives) == len(full.primitives)


def test_a_checked_scene_holds_few_bytes_a_line() -> None:
    """What the check of a synthetic scene (vertices, positions, quads) keeps alive, per line:
    the nodes, line index, definitions, points and primitives. About 340 bytes; it was 387."""
    lines = 22_500
    text = synthetic_scene(lines)
    check_text(synthetic_scene(2_000, seed=5), "warm.mgf")  # caches and imports settled
    gc.collect()
    tracemalloc.start()
    try:
        result = check_text(text, "big.mgf", definitions=False)
        gc.collect()
        held = tracemalloc.get_traced_memory()[0]
        del result
        gc.collect()
        per_line = (held - tracemalloc.get_traced_memory()[0]) / lines
    finally:
        tracemalloc.stop()
    assert per_line < 365, f"{per_line:.0f} bytes a line"
