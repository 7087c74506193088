"""Geometry reads the `Primitive` records the checker actually makes, for every keyword.

Geometry's own tests build primitives by hand; this guards the interface: a record shape
the analysis does not expect is skipped silently (it was, for cylinders, which the checker
records with both radii).
"""

from __future__ import annotations

import pytest

from mgfe_lsp.geometry import ConfirmCache, check_primitives, mesh_scene
from mgfe_lsp.geometry.checks import analyse
from mgfe_lsp.semantics.checker import check_text

HEAD = (
    "v a =\n\tp 0 0 0\nv b =\n\tp 1 0 0\nv c =\n\tp 1 1 0\nv d =\n\tp 0 1 0\n"
    "v e =\n\tp 0 0 1\nv n =\n\tp 0 0 0\n\tn 0 0 1\nv h =\n\tp 2 2 2\n"
)
BODIES = {
    "f": "f a b c d",
    "fh": "fh a b c d",
    "sph": "sph a 1",
    "cyl": "cyl a 1 e",
    "cone": "cone a 1 e 0.5",
    "prism": "prism a b c 1",
    "ring": "ring n 0.5 1",
    "torus": "torus n 0.5 1",
    "rectprism": "rectprism a h",
}


@pytest.mark.parametrize("ext", ["mgf", "mgfe"])
@pytest.mark.parametrize("keyword", list(BODIES))
def test_checker_records_are_analysed_and_meshed(keyword: str, ext: str):
    if keyword == "rectprism" and ext == "mgf":
        pytest.skip("rectprism is MGFE only")
    result = check_text(HEAD + BODIES[keyword] + "\n", f"scene.{ext}")
    [prim] = [p for p in result.primitives if p.keyword == keyword]
    shape, found = analyse(prim, checked=True)
    assert shape is not None, found
    assert shape.closed == (
        keyword in ("sph", "prism", "torus", "rectprism")
        or (ext == "mgfe" and keyword in ("cyl", "cone"))
    )
    mesh = mesh_scene(result.primitives)
    assert len(mesh.faces) > 0 and mesh.diagnostics == []
    assert check_primitives(result.primitives, cache=ConfirmCache()) == []
