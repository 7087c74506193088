"""The precomputed CIE tables are colour-science's, and the run time never imports it."""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mgfe_lsp.semantics import cie_data
from mgfe_lsp.semantics.colour import xyy_to_srgb8

REPO = Path(__file__).resolve().parents[2]

with warnings.catch_warnings():
    warnings.simplefilter("ignore")  # colour-science warns about optional SciPy features
    import colour


def _generator():
    spec = importlib.util.spec_from_file_location("gen_cie_data", REPO / "tools/gen_cie_data.py")
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_module_is_what_the_generator_writes_today(monkeypatch: pytest.MonkeyPatch):
    gen = _generator()
    today = gen.extract()
    # The observer is tabulated data: exact. The sRGB matrix is colour-science's arithmetic,
    # which a numpy release may round differently in the last bit: within 4 ulp.
    np.testing.assert_array_max_ulp(
        np.array(today["srgb"]), np.array(cie_data.XYZ_E_TO_LINEAR_SRGB), maxulp=4
    )
    monkeypatch.setattr(gen, "extract", lambda: {**today, "srgb": cie_data.XYZ_E_TO_LINEAR_SRGB})
    committed = (REPO / "mgfe_lsp/semantics/cie_data.py").read_text(encoding="utf-8")
    assert gen.render() == committed, "run python3 tools/gen_cie_data.py"


def test_tables_are_colour_sciences_observer():
    cmfs = colour.MSDS_CMFS["CIE 1931 2 Degree Standard Observer"]
    wl = cie_data.CMFS_START + cie_data.CMFS_STEP * np.arange(len(cie_data.CMFS_1931))
    assert np.array_equal(wl, np.asarray(cmfs.wavelengths, dtype=float))
    assert np.array_equal(np.array(cie_data.CMFS_1931), np.asarray(cmfs.values, dtype=float))


_unit = st.floats(0.01, 0.99)


@settings(max_examples=200, deadline=None)
@given(_unit, _unit, st.floats(0.0, 1.0))
def test_srgb8_is_colour_sciences(x, y, big_y):
    e_white = colour.CCS_ILLUMINANTS["CIE 1931 2 Degree Standard Observer"]["E"]
    xyz = colour.xyY_to_XYZ(np.array([x, y, big_y]))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        linear = colour.XYZ_to_sRGB(
            xyz, e_white, chromatic_adaptation_transform="Bradford", apply_cctf_encoding=False
        )
    enc = colour.cctf_encoding(np.clip(linear, 0.0, 1.0), function="sRGB")
    expected = np.round(255 * np.asarray(enc, dtype=float))
    # Rounding at exactly .5 may go either way after a different order of operations.
    assert np.abs(np.array(xyy_to_srgb8(x, y, big_y)) - expected).max() <= 1


# ------------------------------------------------------------------ cold-path import guard

# lark too: the entity grammar's tables are precomputed in `mgfe_lsp.syntax.grammar_tables`.
HEAVY = ("colour", "scipy", "matplotlib", "pyradiance", "trimesh", "lark")

COLOURFUL = """\
c red =
  cxy .45 .3
c lamp =
  cspec 380 780 1 2 3 4 5 4 3 2 1
c warm =
  cct 3200
c mix =
  cmix 1 red 2 lamp 1 warm
m paint =
  c mix
  rd .7
v a =
  p 0 0 0
v b =
  p 1 0 0
v c =
  p 0 1 0
m paint
f a b c
sph a .2
"""

_PROBE = """
import json, os, sys
from {module} import main
code = main(sys.argv[1:])
print(json.dumps({{"code": code, "modules": sorted(sys.modules)}}))
"""


def _modules(module: str, args: list[str], cwd: Path) -> list[str]:
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    p = subprocess.run(
        [sys.executable, "-c", _PROBE.format(module=module), *args], cwd=cwd, env=env,
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert p.returncode in (0, 1), p.stderr
    out = json.loads(p.stdout.splitlines()[-1])
    return out["modules"]


def _heavy(modules: list[str]) -> list[str]:
    return [m for m in modules if m.split(".")[0] in HEAVY]


@pytest.mark.parametrize(
    ("module", "args"),
    [
        ("mgfe_lsp.lint.cli", ["--no-cache", "--exit-zero", "--output-file", os.devnull, "s.mgf"]),
        ("mgfe_lsp.fmt.cli", ["--check", "s.mgf"]),
    ],
)
def test_cold_run_of_a_colourful_scene_imports_no_colour_science(tmp_path, module, args):
    (tmp_path / "s.mgf").write_text(COLOURFUL)
    modules = _modules(module, args, tmp_path)
    assert _heavy(modules) == []
    if module == "mgfe_lsp.lint.cli":  # the colours were really computed
        assert "mgfe_lsp.semantics.colour" in modules


def test_server_modules_import_no_colour_science():
    code = (
        "import json, sys\nimport mgfe_lsp.server.app\n"
        "from mgfe_lsp.semantics.checker import check_text\n"
        f"check_text({COLOURFUL!r}, 'scene.mgf')\nprint(json.dumps(sorted(sys.modules)))"
    )
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    p = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                       timeout=120, check=True)  # fmt: skip
    modules = json.loads(p.stdout.splitlines()[-1])
    assert "mgfe_lsp.semantics.colour" in modules
    assert _heavy(modules) == []
