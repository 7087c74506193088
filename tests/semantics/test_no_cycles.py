"""A finished check is freed by reference counting alone: the cyclic collector never has to
find it (a million-vertex scene's checker would otherwise stay in memory while geometry runs)."""

from __future__ import annotations

import gc

from mgfe_lsp.semantics.checker import check_text

SCENE = """m red =
  c
    cxy .45 .3
  rd .5
o box
xf -rz 30 -a 2 -t 1 0 0
v a =
  p 0 0 0
v b =
  p 1 0 0
v c =
  p 1 1 0
f a b c
sph a .5
xf
o
"""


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
