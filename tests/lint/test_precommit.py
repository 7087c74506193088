"""The `repo: local` pre-commit configuration in docs/lint.md works as documented."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from lintkit import REPO, TRIANGLE

pytestmark = pytest.mark.skipif(shutil.which("git") is None, reason="needs git")


def _documented_config() -> str:
    text = (REPO / "docs" / "lint.md").read_text(encoding="utf-8")
    section = text.split("## pre-commit", 1)[1]
    return re.search(r"```yaml\n(.*?)```", section, re.S).group(1)


def _run(cmd: list[str], cwd: Path, env: dict[str, str]) -> subprocess.CompletedProcess[str]:
    return subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=300)


def test_local_hooks_lint_and_check_formatting(tmp_path):
    config = _documented_config()
    assert "repo: local" in config and "example.invalid" not in config
    repo = tmp_path / "scenes"
    repo.mkdir()
    env = dict(os.environ, PRE_COMMIT_HOME=str(tmp_path / "cache"), GIT_CONFIG_GLOBAL=os.devnull,
               PYTHONPATH=str(REPO))  # fmt: skip
    # The hooks run the installed commands; make sure they are this tree's.
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    for name, module in (("mgfe-lint", "mgfe_lsp.lint.cli"), ("mgfe-fmt", "mgfe_lsp.fmt.cli")):
        script = bin_dir / name
        script.write_text(f'#!/bin/sh\nexec "{sys.executable}" -m {module} "$@"\n')
        script.chmod(0o755)
    env["PATH"] = f"{bin_dir}{os.pathsep}{env['PATH']}"
    (repo / ".pre-commit-config.yaml").write_text(config)
    (repo / "ROOM.MGF").write_text(TRIANGLE + "f a b zz\n")  # upper case: still collected
    (repo / "notes.txt").write_text("f a b zz\n")
    for cmd in (["git", "init", "-q"], ["git", "add", "."]):
        assert _run(cmd, repo, env).returncode == 0
    bad = _run([sys.executable, "-m", "pre_commit", "run", "--all-files"], repo, env)
    assert bad.returncode == 1, bad.stdout + bad.stderr
    assert "ROOM.MGF:8:7: MG201 undefined vertex `zz`" in bad.stdout
    (repo / "ROOM.MGF").write_text(TRIANGLE)
    _run(["git", "add", "."], repo, env)
    good = _run([sys.executable, "-m", "pre_commit", "run", "--all-files"], repo, env)
    assert good.returncode == 0, good.stdout + good.stderr
