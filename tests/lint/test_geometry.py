"""The geometry checks run on the checker's primitives unless --no-geometry."""

from __future__ import annotations

import pytest
from lintkit import TRIANGLE

from mgfe_lsp.lint import engine
from mgfe_lsp.lint.catalogue import geometry_codes

#: A negative radius turns the sphere inside out: only the geometry checks report it (MG617).
INWARD = "v c =\n  p 0 0 0\nsph c -1\n"


def test_geometry_findings_and_opt_out(tree, lint):
    if not engine.geometry_available():
        pytest.skip("mgfe_lsp.geometry.check_primitives is not available")
    root = tree({"s.mgf": INWARD})
    with_geo = lint("--format", "json", "s.mgf", cwd=root).json()["diagnostics"]
    geo = geometry_codes()
    assert any(d["code"] in geo for d in with_geo), with_geo
    without = lint("--format", "json", "--no-geometry", "s.mgf", cwd=root).json()["diagnostics"]
    assert not any(d["code"] in geo for d in without)


def test_geometry_absent_is_skipped_silently(tree, lint, monkeypatch):
    monkeypatch.setattr(engine, "_geometry", None)
    root = tree({"s.mgf": TRIANGLE})
    r = lint("s.mgf", cwd=root)
    assert r.code == 0 and r.err == ""


def test_geometry_findings_in_fragments_carry_the_include_chain(tree, lint):
    if not engine.geometry_available():
        pytest.skip("mgfe_lsp.geometry.check_primitives is not available")
    root = tree({"top.mgf": "# top\ni part.mgf\n", "part.mgf": INWARD})
    diags = lint("--format", "json", "top.mgf", cwd=root).json()["diagnostics"]
    geo = [d for d in diags if d["code"] in geometry_codes()]
    assert geo and all(d["included_from"] == [{"file": "top.mgf", "line": 2}] for d in geo)
