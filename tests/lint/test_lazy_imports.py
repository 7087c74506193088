"""The warm path imports only the lint layer: no checker, parser, numpy or geometry.

A warm re-lint reads the cache; importing the checker (numpy, lark's grammar, manifold3d) would
cost more than the lint itself. These tests look at `sys.modules` in a fresh process.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st
from lintkit import CORPUS, REPO, TRIANGLE

from mgfe_lsp.lint import report
from mgfe_lsp.lint.runner import package_version
from mgfe_lsp.util import norm
from mgfe_lsp.workspace.collect import is_mascot

HEAVY = ("numpy", "lark", "manifold3d", "colour", "trimesh", "mgfe_lsp.semantics.checker",
         "mgfe_lsp.syntax.parser", "mgfe_lsp.syntax.grammar", "mgfe_lsp.geometry")  # fmt: skip

_PROBE = """
import json, os, sys
from mgfe_lsp.lint.cli import main
code = main(sys.argv[1:] + ["--output-file", os.devnull])
print(json.dumps({"code": code, "modules": sorted(sys.modules)}))
"""


def _probe(args: list[str], cwd: Path) -> dict:
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    env.pop("CI", None)
    p = subprocess.run([sys.executable, "-c", _PROBE, *args], cwd=cwd, env=env,
                       capture_output=True, text=True, timeout=120)  # fmt: skip
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout.splitlines()[-1])


def _heavy(modules: list[str]) -> list[str]:
    return [m for m in modules if m in HEAVY or m.startswith(tuple(h + "." for h in HEAVY))]


def test_warm_run_imports_no_checker(tmp_path):
    root = tmp_path / "corpus"
    shutil.copytree(CORPUS, root)
    args = ["--format", "json", "--exit-zero", "--cache-dir", str(tmp_path / "cache"), "."]
    cold = _probe(args, root)
    assert "numpy" in cold["modules"]  # the probe does see the imports of a cache miss
    warm = _probe(args, root)
    assert warm["code"] == 0
    assert _heavy(warm["modules"]) == []


_NO_SOLIDS = """m red =
  c
    cxy .45 .3
  rd .5
xf -rx -20 -a 3 -t 0 .1 0
v a =
  p 0 0 0
v b =
  p 1 0 0
v c =
  p 1 1 0
v d =
  p 0 1 .5
f a b c d
f a b c
xf
"""


def test_cold_run_without_solids_imports_no_manifold(tmp_path):
    """manifold3d confirms solids; faces, colours and arrays never need it (nor its load)."""
    (tmp_path / "flat.mgf").write_text(_NO_SOLIDS)
    (tmp_path / "solid.mgf").write_text(_NO_SOLIDS + "sph a 1\n")
    args = ["--format", "json", "--exit-zero", "--no-cache"]
    flat = _probe([*args, "flat.mgf"], tmp_path)["modules"]
    assert "mgfe_lsp.geometry.pipeline" in flat  # the geometry checks did run
    assert [m for m in flat if m.split(".")[0] == "manifold3d"] == []
    assert "manifold3d" in _probe([*args, "solid.mgf"], tmp_path)["modules"]


@pytest.mark.parametrize("fmt", ["full", "concise", "github", "json"])
def test_warm_reports_need_no_rule_module(tmp_path, fmt):
    (tmp_path / "s.mgf").write_text(TRIANGLE + "f a b zz\n")
    args = ["--format", fmt, "--statistics", "--exit-zero", "s.mgf"]
    _probe(args, tmp_path)
    assert _heavy(_probe(args, tmp_path)["modules"]) == []


def test_warm_run_still_rejects_unknown_codes(tree, lint):
    root = tree({"mgfe.toml": 'ignore = ["MG211"]\n', "s.mgf": TRIANGLE})
    assert lint("s.mgf", cwd=root, cache=True).code == 0
    (root / "mgfe.toml").write_text('ignore = ["MG2O1"]\n')
    r = lint("s.mgf", cwd=root, cache=True)
    assert r.code == 2 and "unknown rule code or prefix `MG2O1`" in r.err
    r = lint("--ignore", "MG999", "s.mgf", cwd=root, cache=True)
    assert r.code == 2 and "MG999" in r.err


def test_norm_is_the_loaders():
    from mgfe_lsp.semantics.loader import norm as loader_norm

    for p in ("a.mgf", "./x/../b.mgf", "/abs//c.mgf", "d\\e.mgf", ".", "sub/"):
        assert norm(p) == loader_norm(p)


HEADS = ["BEGIN IONS\nPEPMASS=1\n", "v a =\n  p 0 0 0\n", "# PEPMASS=\n", "\ufeffBEGIN IONS",
         "é" * 3000 + "BEGIN IONS"]  # fmt: skip


@pytest.mark.parametrize("head", HEADS)
def test_mascot_prefilter_agrees_with_the_checker(tmp_path, head):
    from mgfe_lsp.semantics.checker import sniff_mascot

    p = tmp_path / "x.mgf"
    p.write_bytes(head.encode())
    expected = sniff_mascot(head.encode()[:4096])
    assert is_mascot(str(p)) == expected
    assert is_mascot(str(p), head) == sniff_mascot(head[:4096])


def test_package_version_is_the_metadata_one():
    from importlib.metadata import PackageNotFoundError, version

    try:
        expected = version("mgfe")
    except PackageNotFoundError:
        expected = "0+unknown"
    assert package_version() == expected


_JSON = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats() | st.text(),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(), inner, max_size=4),
    max_leaves=20,
)


@given(_JSON, st.booleans())
def test_dumps_indented_is_json_dumps(value, ascii_only):
    expected = json.dumps(value, indent=2, ensure_ascii=ascii_only)
    assert report.dumps_indented(value, ensure_ascii=ascii_only) == expected


def test_render_json_is_json_dumps(tmp_path):
    from mgfe_lsp.lint.config import Resolver
    from mgfe_lsp.lint.runner import RunOptions, run
    from mgfe_lsp.workspace.collect import collect

    root = tmp_path / "corpus"
    shutil.copytree(CORPUS, root)
    resolver = Resolver(isolated=True)
    result = run(collect([str(root)], resolver), resolver, RunOptions())
    findings = result.findings
    assert any(f.related for f in findings) and any(f.chain for f in findings)
    assert any(f.fix is not None for f in findings)
    cwd = norm(root)
    for subset in (findings, findings[:1], []):
        expected = json.dumps(report.json_report(subset, 7, cwd), indent=2, ensure_ascii=False)
        assert report.render_json(subset, 7, cwd) == expected + "\n"
