"""Shared fixtures for the linter tests: the CLI run in-process, scratch trees, goldens."""

from __future__ import annotations

import io
import json
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

from mgfe_lsp.lint.cli import main


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption(
        "--update-goldens", action="store_true", default=False,
        help="rewrite tests/lint/goldens from the current linter output",
    )  # fmt: skip


@pytest.fixture
def update_goldens(request: pytest.FixtureRequest) -> bool:
    return bool(request.config.getoption("--update-goldens", default=False))


@dataclass
class Run:
    code: int
    out: str
    err: str

    def json(self) -> dict:
        return json.loads(self.out)


@pytest.fixture
def lint(capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch):
    """Run `mgfe-lint ARGS` in-process (cwd and stdin optional); never uses a shared cache."""

    def _lint(*args: str, cwd: Path | None = None, stdin: str | bytes | None = None,
              cache: bool = False) -> Run:  # fmt: skip
        if cwd is not None:
            monkeypatch.chdir(cwd)
        if stdin is not None:
            data = stdin.encode() if isinstance(stdin, str) else stdin
            monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(data)))
        argv = list(args) if cache else ["--no-cache", *args]
        capsys.readouterr()
        code = main(argv)
        captured = capsys.readouterr()
        return Run(code, captured.out, captured.err)

    return _lint


@pytest.fixture
def tree(tmp_path: Path):
    """Write files under a scratch directory: tree({"a.mgf": "...", "sub/b.mgf": "..."})."""

    def _tree(files: dict[str, str | bytes]) -> Path:
        for name, content in files.items():
            p = tmp_path / name
            p.parent.mkdir(parents=True, exist_ok=True)
            p.write_bytes(content.encode() if isinstance(content, str) else content)
        return tmp_path

    return _tree
