"""Fuzzing at CI's short budget: the properties of `targets.execute` on generated scenes, on
byte mutations of the corpus, through the `run.py` script, and lint output that is the same
with and without `--jobs` and the cache.

The long run (`tests/fuzz/run.py --execs 1000000`) and its result are in the README.
"""

from __future__ import annotations

import json
import os
import random
import subprocess
import sys
from pathlib import Path

import pytest
import run as fuzz_run
import scenes
import targets
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

REPO = Path(__file__).resolve().parents[2]
FUZZ = settings(max_examples=30, deadline=None, suppress_health_check=list(HealthCheck))


@pytest.fixture(scope="module")
def ws(tmp_path_factory: pytest.TempPathFactory) -> targets.Workspace:
    return targets.Workspace(tmp_path_factory.mktemp("fuzz"))


def _check(problems: list[targets.Problem]) -> None:
    assert not problems, "\n".join(f"{p.target} {p.kind}: {p.detail}" for p in problems)


@FUZZ
@given(rng=st.randoms(use_true_random=False), suffix=st.sampled_from([".mgf", ".mgfe"]))
def test_generated_scenes(ws: targets.Workspace, rng: random.Random, suffix: str) -> None:
    data = scenes.scene(rng, nasty=0.1).encode("utf-8", "surrogatepass")
    _check(targets.execute(data, ws, geometry=True, suffix=suffix))


@FUZZ
@given(rng=st.randoms(use_true_random=False))
def test_mutated_corpus(ws: targets.Workspace, rng: random.Random) -> None:
    data = scenes.mutate(rng, scenes.corpus_bytes(rng))
    _check(targets.execute(data, ws, geometry=False, suffix=rng.choice([".mgf", ".mgfe"])))


def test_generator_makes_mostly_valid_scenes(ws: targets.Workspace) -> None:
    """The generator must reach the checker's deep paths, not only its syntax errors."""
    from mgfe_lsp.semantics.checker import check_text

    rng = random.Random(7)
    clean = 0
    for _ in range(40):
        text = scenes.scene(rng, nasty=0.0)
        r = check_text(text, str(ws.root / "g.mgfe"))
        clean += not any(d.code.startswith("MG1") for d in r.diagnostics)
    assert clean >= 30


def test_run_script_counts_executions(tmp_path: Path) -> None:
    summary = fuzz_run.run(150, seed=3, out=tmp_path, geometry_every=5, report_every=0)
    assert summary["execs"] == 150 and summary["findings"] == {}, summary["findings"]


def test_regressions_found_by_fuzzing(ws: targets.Workspace) -> None:
    """Inputs the long runs found (each was a crash or a hang before its fix)."""
    for name in sorted((Path(__file__).parent / "regressions").glob("*.bin")):
        _check(targets.execute(name.read_bytes(), ws, geometry=True, suffix=".mgfe"))


def _lint(args: list[str], cwd: Path) -> list[dict]:
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    env.pop("CI", None)
    p = subprocess.run([sys.executable, "-m", "mgfe_lsp.lint.cli", "--format", "json",
                        "--exit-zero", *args, "."], cwd=cwd, env=env, capture_output=True,
                       text=True, timeout=300)  # fmt: skip
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout)["diagnostics"]


@pytest.mark.parametrize("seed", [11, 12])
def test_lint_same_with_jobs_and_cache(tmp_path: Path, seed: int) -> None:
    rng = random.Random(seed)
    ws = targets.Workspace(tmp_path)
    (ws.root / "pipe.mgf").unlink()  # walked inputs: a FIFO is skipped (tested elsewhere)
    for k in range(8):
        text = scenes.scene(rng, size=30, nasty=0.1)
        if k % 3 == 1:
            text = f"i s{k - 1}.mgf\n" + text  # fragments checked in their includer's context
        (ws.root / f"s{k}.mgf").write_text(text, encoding="utf-8", errors="surrogatepass")
    base = _lint(["--no-cache", "--jobs", "1"], ws.root)
    assert base  # a scene with findings, not a nearly clean one
    assert _lint(["--no-cache", "--jobs", "2"], ws.root) == base
    cache = ["--cache-dir", str(tmp_path / "cache")]
    assert _lint(cache, ws.root) == base  # cold
    assert _lint(cache, ws.root) == base  # warm
