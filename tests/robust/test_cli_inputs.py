"""Whatever an input file named on the command line is, mgfe-lint answers with a finding
(exit 1), never with 2 (usage and configuration), and quotes none of its bytes; mgfe-fmt
refuses it with a message and never blocks on it.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from mgfe_lsp.lint import cli as lint_cli

REPO = Path(__file__).resolve().parents[2]
BINARY = bytes(range(256)) * 8
needs_fifo = pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs FIFOs")


def run(tool: str, args: list[str], cwd: Path) -> subprocess.CompletedProcess[bytes]:
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    env.pop("CI", None)
    return subprocess.run([sys.executable, "-m", f"mgfe_lsp.{tool}.cli", *args], cwd=cwd,
                          env=env, capture_output=True, timeout=60)  # fmt: skip


@pytest.mark.parametrize("fmt", ["full", "json", "github", "sarif"])
def test_lint_binary_file_named_is_a_finding(tmp_path: Path, fmt: str) -> None:
    (tmp_path / "pic.mgf").write_bytes(BINARY)
    p = run("lint", ["--no-cache", "--format", fmt, "pic.mgf"], tmp_path)
    assert p.returncode == 1, p.stderr
    out = p.stdout.decode("utf-8")  # strict: no raw bytes of the file
    assert "MG411" in out and "a binary file, not a scene" in out
    assert "\\x0" not in out and "\\x8" not in out  # not even escaped in a code frame
    if fmt == "json":
        (d,) = json.loads(out)["diagnostics"]
        assert (d["code"], d["line"], d["column"]) == ("MG411", 1, 1)


def test_lint_unreadable_file_named_is_a_finding(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """Permission denied (made so for root too: the open itself fails)."""
    scene = tmp_path / "locked.mgf"
    scene.write_text("v a =\n\tp 0 0 0\nsph a 1\n")
    real_open = os.open

    def denied(path: str | os.PathLike[str], *args: object, **kw: object) -> int:
        if os.fspath(path) == str(scene):
            raise PermissionError(13, "Permission denied", str(path))
        return real_open(path, *args, **kw)  # type: ignore[arg-type]

    monkeypatch.setattr(os, "open", denied)
    monkeypatch.chdir(tmp_path)
    code = lint_cli.main(["--no-cache", "--jobs", "1", "locked.mgf"])
    out = capsys.readouterr().out
    assert code == 1
    assert "locked.mgf:1:1: MG411 error: cannot read the file: cannot be read (Permission " in out
    assert "sph" not in out


@needs_fifo
def test_lint_fifo_device_and_odd_names_are_findings(tmp_path: Path) -> None:
    os.mkfifo(tmp_path / "pipe.mgf")
    os.symlink("/dev/zero", tmp_path / "zero.mgf")
    odd = os.fsencode(tmp_path) + b"/\xff\xfe.mgf"  # a name that is not UTF-8
    with open(odd, "wb") as f:
        f.write(b"v a =\n\tp 0 0 0\nsph b 1\n")
    for name in ("pipe.mgf", "zero.mgf"):
        p = run("lint", ["--no-cache", "--format", "json", name], tmp_path)
        assert p.returncode == 1, p.stderr
        (d,) = json.loads(p.stdout)["diagnostics"]
        assert d["code"] == "MG411" and "not a regular file" in d["message"]
    p = subprocess.run([sys.executable, "-m", "mgfe_lsp.lint.cli", "--no-cache", "--format",
                        "json", b"\xff\xfe.mgf"], cwd=tmp_path, capture_output=True, timeout=60,
                       env={**os.environ, "PYTHONPATH": str(REPO)})  # fmt: skip
    assert p.returncode == 1, p.stderr
    found = json.loads(p.stdout.decode("utf-8"))["diagnostics"]
    assert "MG201" in [d["code"] for d in found]  # undefined `b`: the file was read, checked


def test_lint_peak_list_named_alone_is_a_note(tmp_path: Path) -> None:
    (tmp_path / "peaks.mgf").write_text("BEGIN IONS\nTITLE=x\nPEPMASS=1\nEND IONS\n")
    p = run("lint", ["--no-cache", "peaks.mgf"], tmp_path)
    assert p.returncode == 0, p.stderr
    assert b"skipped peaks.mgf: Mascot Generic Format peak list" in p.stderr


@needs_fifo
def test_fmt_never_blocks_on_what_it_is_named(tmp_path: Path) -> None:
    os.mkfifo(tmp_path / "pipe.mgf")
    os.symlink("/dev/zero", tmp_path / "zero.mgf")
    (tmp_path / "pic.mgf").write_bytes(BINARY)
    (tmp_path / "peaks.mgf").write_text("BEGIN IONS\nTITLE=x\nEND IONS\n")
    expected = {
        "pipe.mgf": "a FIFO (named pipe), not a regular file: not read",
        "zero.mgf": "a character device, not a regular file: not read",
        "pic.mgf": "a binary file, not a scene: not read",
    }
    for name, why in expected.items():
        p = run("fmt", ["--check", name], tmp_path)  # would block or fill memory before
        err = p.stderr.decode("utf-8")
        assert p.returncode == 2 and f"{name}: {why}" in err, err
        assert "no scene file" not in err
    p = run("fmt", ["--check", "peaks.mgf"], tmp_path)
    assert p.returncode == 0 and b"skipped peaks.mgf" in p.stderr
    assert (tmp_path / "pic.mgf").read_bytes() == BINARY
