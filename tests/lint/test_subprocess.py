"""The real entry point, as a process: stdin, exit code, output on stdout only."""

from __future__ import annotations

import json
import os
import subprocess
import sys

from lintkit import REPO, TRIANGLE


def _run(args: list[str], cwd, stdin: str = "") -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    env.pop("CI", None)
    return subprocess.run(
        [sys.executable, "-m", "mgfe_lsp.lint.cli", "--no-cache", *args],
        input=stdin, capture_output=True, text=True, cwd=cwd, env=env, timeout=120,
    )  # fmt: skip


def test_module_entry_point_json_on_stdin(tmp_path):
    p = _run(["--format", "json", "-", "--stdin-filename", "x.mgf"], tmp_path,
             TRIANGLE + "f a b zz\n")  # fmt: skip
    assert p.returncode == 1, p.stderr
    report = json.loads(p.stdout)
    assert [d["code"] for d in report["diagnostics"]] == ["MG201"]
    assert report["diagnostics"][0]["file"] == "x.mgf"
    assert p.stderr == ""  # no progress bar when stderr is not a terminal


def test_module_entry_point_clean_and_usage(tmp_path):
    (tmp_path / "s.mgf").write_text(TRIANGLE)
    assert _run(["s.mgf"], tmp_path).returncode == 0
    assert _run(["--bogus"], tmp_path).returncode == 2
