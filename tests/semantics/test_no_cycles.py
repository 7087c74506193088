"""A finished check is freed by reference counting alone: the cyclic collector never has to
find it (a million-vertex scene's checker would otherwise stay in memory while geometry runs)."""

from __future__ import annotations

import gc
from pathlib import Path

from mgfe_lsp.semantics.checker import check_text

#: A real scene: materials with colours, an `xf` array, objects and faces.
SCENE = (
    Path(__file__).resolve().parents[2] / "corpus" / "real" / "radiance-blinds20c.mgf"
).read_text()


def test_a_finished_check_leaves_no_garbage_cycle():
    check_text(SCENE, "warm.mgf")  # first-use caches and lazy imports
    gc.collect()
    was = gc.isenabled()
    gc.disable()
    try:
        result = check_text(SCENE, "s.mgf")
        assert result.primitives  # the check did run
        assert gc.collect() == 0
    finally:
        if was:
            gc.enable()
