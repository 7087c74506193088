"""A check leaves no reference cycles behind, finished or cancelled mid-walk.

The server freezes its long-lived results (`gc.freeze`), and frozen objects in a cycle are
never collected until the frozen heap is thawed. A cancelled check used to keep its checker
alive through its own bound-method handlers: every superseded walk's records piled up (the
ten-minute soak's server grew from 149 MB to 525 MB).
"""

from __future__ import annotations

import gc
from collections.abc import Iterator
from typing import Any

import pytest

from mgfe_lsp.semantics.resume import Cancelled
from mgfe_lsp.server.documents import DocumentStore

SCENE = "".join(
    f"m m{i} =\n\trd .5\nv a{i} =\n\tp {i} 0 0\nv b{i} =\n\tp {i} 1 0\nv c{i} =\n\tp {i} 0 1\n"
    f"xf -a 3 -t 0 0 1\nf a{i} b{i} c{i}\nxf\n"
    for i in range(300)
)


@pytest.fixture
def garbage() -> Iterator[list[Any]]:
    """What a full collection finds unreachable (kept for inspection)."""
    gc.collect()
    gc.set_debug(gc.DEBUG_SAVEALL)
    try:
        yield gc.garbage
    finally:
        gc.set_debug(0)
        gc.garbage.clear()


def _names(objs: list[Any]) -> set[str]:
    return {type(o).__name__ for o in objs}


def test_a_cancelled_check_leaves_no_cycle(garbage: list[Any]) -> None:
    store = DocumentStore()
    store.open("file:///scene/a.mgf", SCENE, 1)
    polls = 0

    def cancel() -> bool:
        nonlocal polls
        polls += 1
        return polls > 3  # a few checkpoints into the walk

    with pytest.raises(Cancelled):
        store.analyze(cancel=cancel)
    assert polls > 3  # it was cancelled mid-walk, not before it began
    gc.collect()
    assert "ResumableChecker" not in _names(garbage) and "Checkpoint" not in _names(garbage)
    assert garbage == []


def test_a_replaced_analysis_leaves_no_cycle(garbage: list[Any]) -> None:
    store = DocumentStore()
    doc = store.open("file:///scene/a.mgf", SCENE, 1)
    first = store.analyze()
    store.open(doc.uri, SCENE.replace("rd .5", "rd .6", 1), 2)
    assert store.analyze() is not first
    del first  # the store holds only the newer analysis now
    gc.collect()
    assert garbage == []
