"""mgfe-fmt in-process (`main([...])`) and once as a subprocess."""

from __future__ import annotations

import io
import os
import subprocess
import sys
from pathlib import Path

import pytest

from mgfe_lsp.fmt.cli import main

MESSY = "v a =\np   0 0 0\n"
CLEAN = "v a =\n  p 0 0 0\n"


def test_formats_in_place(write) -> None:
    f = write("a.mgf", MESSY)
    assert main([str(f)]) == 0
    assert f.read_text() == CLEAN


def test_check_exit_codes(write, capsys) -> None:
    messy, clean = write("m.mgf", MESSY), write("c.mgf", CLEAN)
    assert main(["--check", str(messy), str(clean)]) == 1
    assert f"would reformat {messy}" in capsys.readouterr().err
    assert messy.read_text() == MESSY
    assert main(["--check", str(clean)]) == 0


def test_diff_writes_nothing_and_exits_1_on_pending_changes(write, capsys) -> None:
    f = write("a.mgf", MESSY)
    assert main(["--diff", str(f)]) == 1  # as `mgfe-lint --diff`: changes are pending
    out = capsys.readouterr().out
    assert "-p   0 0 0" in out and "+  p 0 0 0" in out
    assert f.read_text() == MESSY
    clean = write("c.mgf", CLEAN)
    assert main(["--diff", str(clean)]) == 0


def test_default_path_is_the_current_directory(write, monkeypatch, capsys) -> None:
    f = write("d/sub/a.mgf", MESSY)
    monkeypatch.chdir(f.parent.parent)
    assert main(["--check"]) == 1
    assert "would reformat sub/a.mgf" in capsys.readouterr().err


def test_no_scene_file_is_an_error(tmp_path: Path, monkeypatch, capsys) -> None:
    (tmp_path / "notes.txt").write_text(MESSY)
    monkeypatch.chdir(tmp_path)
    assert main([]) == 2
    assert "no scene file" in capsys.readouterr().err


def test_collects_what_the_linter_collects(write, monkeypatch) -> None:
    from mgfe_lsp.lint.config import Resolver
    from mgfe_lsp.workspace.collect import collect

    root = write("r/UPPER.MGF", MESSY).parent
    write("r/Lower.Mgfe", "phf x =\ntype Isotropic\n")
    write("r/build/skipped.mgf", MESSY)
    write("r/old/x.mgf", MESSY)
    write("r/mgfe.toml", 'exclude = ["old"]\n')
    write("r/peaks.mgf", "BEGIN IONS\nPEPMASS=1\nEND IONS\n")
    (root / "bin.mgf").write_bytes(bytes(range(256)) * 8)
    monkeypatch.chdir(root)
    linted = collect(["."], Resolver()).files
    assert [Path(p).name for p in linted] == ["Lower.Mgfe", "UPPER.MGF"]
    assert main(["."]) == 0
    assert (root / "UPPER.MGF").read_text() == CLEAN
    assert (root / "old" / "x.mgf").read_text() == MESSY
    assert (root / "build" / "skipped.mgf").read_text() == MESSY


def test_summary_counts_skipped_files(write, capsys) -> None:
    d = write("s/a.mgf", MESSY).parent
    write("s/bad.mgf", "v a =\np 1 2\n")
    write("s/peaks.mgf", "BEGIN IONS\nPEPMASS=1\nEND IONS\n")
    assert main(["--check", str(d)]) == 2
    assert "1 file(s) would be reformatted, 0 file(s) unchanged, 2 file(s) skipped" in (
        capsys.readouterr().err
    )


@pytest.mark.parametrize("where", ["top", "format"])
def test_unknown_keys_rejected_like_the_linter(write, capsys, where) -> None:
    from mgfe_lsp.lint.cli import main as lint_main

    content = "colour = 1\n" if where == "top" else "[format]\ncolour = 1\n"
    write("k/mgfe.toml", content)
    f = write("k/a.mgf", MESSY)
    assert main([str(f)]) == 2
    fmt_err = capsys.readouterr().err
    assert lint_main([str(f)]) == 2
    lint_err = capsys.readouterr().err
    assert "unknown" in fmt_err and "`colour`" in fmt_err
    assert fmt_err.split("configuration error: ")[1] == lint_err.split("configuration error: ")[1]
    assert f.read_text() == MESSY


def test_directories_recurse_into_scene_files(write) -> None:
    a = write("d/a.mgf", MESSY)
    b = write("d/sub/b.mgfe", "phf x =\ntype Isotropic\n")
    other = write("d/notes.txt", MESSY)
    assert main([str(a.parent)]) == 0
    assert a.read_text() == CLEAN
    assert b.read_text() == "phf x =\n  type Isotropic\n"
    assert other.read_text() == MESSY


def test_syntax_errors_exit_2_and_are_printed(write, capsys) -> None:
    f = write("bad.mgf", "v a =\np 1 2\n")
    assert main([str(f)]) == 2
    err = capsys.readouterr().err
    assert f"{f}:2:5: MG104" in err
    assert f.read_text() == "v a =\np 1 2\n"
    assert main(["--force", str(f)]) == 0


def test_safety_abort_exits_3_and_writes_nothing(write, monkeypatch, capsys) -> None:
    from mgfe_lsp.fmt import engine

    real = engine._Renderer.entity
    monkeypatch.setattr(
        engine._Renderer, "entity", lambda self, n, lv: real(self, n, lv).replace("0 0 0", "0 0")
    )
    f = write("a.mgf", MESSY)
    assert main([str(f)]) == 3
    assert "would change the scene" in capsys.readouterr().err
    assert f.read_text() == MESSY


def test_range_in_lines(write) -> None:
    f = write("a.mgf", "v a =\np   0 0 0\nv b =\np   1 0 0\n")
    assert main(["--range", "4:4", str(f)]) == 0
    assert f.read_text() == "v a =\np   0 0 0\nv b =\n  p 1 0 0\n"


@pytest.mark.parametrize("argv", [["--range", "3:1", "x"], ["--width", "abc", "x"]])
def test_usage_errors_exit_2(argv) -> None:
    assert main(argv) == 2


def test_missing_file_exit_2(tmp_path: Path) -> None:
    assert main([str(tmp_path / "nope.mgf")]) == 2


def test_options_from_flags(write) -> None:
    f = write("a.mgf", "o x\nf a b c d e f g h\no\n")
    assert main(["--indent", "4", "--width", "13", str(f)]) == 0
    assert f.read_text() == "o x\n    f a b c \\\n      d e f \\\n      g h\no\n"


def test_stdin_to_stdout(monkeypatch, capsysbinary) -> None:
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(b"rectprism a b\r\n")))
    assert main(["-", "--stdin-filename", "x.mgfe"]) == 0
    assert capsysbinary.readouterr().out == b"rectprism a b\r\n"
    # Without the name it is an MGF file, where rectprism is only a warning (MG109): formatted.
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(b"rectprism  a b\n")))
    assert main(["-"]) == 0
    assert capsysbinary.readouterr().out == b"rectprism a b\n"
    # A syntax error refuses the text.
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(b"p 1 2\n")))
    assert main(["-"]) == 2


def test_stdin_check(monkeypatch) -> None:
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(MESSY.encode())))
    assert main(["--check", "-"]) == 1


def test_closest_config_wins(write) -> None:
    write("proj/pyproject.toml", "[tool.mgfe.format]\nindent = 4\n")
    write("proj/sub/mgfe.toml", "[format]\nindent = 1\n")
    top = write("proj/a.mgf", MESSY)
    deep = write("proj/sub/deeper/b.mgf", MESSY)
    assert main([str(top), str(deep)]) == 0
    assert top.read_text() == "v a =\n    p 0 0 0\n"
    assert deep.read_text() == "v a =\n p 0 0 0\n"
    # Flags beat configuration files.
    write("proj/c.mgf", MESSY)
    assert main(["--indent", "3", str(top.parent / "c.mgf")]) == 0
    assert (top.parent / "c.mgf").read_text() == "v a =\n   p 0 0 0\n"


def test_explicit_config(write) -> None:
    cfg = write("elsewhere/style.toml", "[format]\nmax-blank-lines = 0\n")
    f = write("a.mgf", "v a =\n\n\np 0 0 0\n")
    assert main(["--config", str(cfg), str(f)]) == 0
    assert f.read_text() == CLEAN


@pytest.mark.parametrize(
    "content",
    ["[format\nindent = 2\n", "[format]\nindent = 'wide'\n", "[format]\ncolour = 1\n"],
)
def test_broken_config_exit_2(write, content: str) -> None:
    write("p/mgfe.toml", content)
    f = write("p/a.mgf", MESSY)
    assert main([str(f)]) == 2
    assert f.read_text() == MESSY


def test_pyproject_without_mgfe_table_is_skipped(write) -> None:
    write("q/mgfe.toml", "[format]\nindent = 4\n")
    write("q/inner/pyproject.toml", "[tool.other]\nx = 1\n")
    f = write("q/inner/a.mgf", MESSY)
    assert main([str(f)]) == 0
    assert f.read_text() == "v a =\n    p 0 0 0\n"


def test_write_is_atomic_and_keeps_mode(write) -> None:
    f = write("a.mgf", MESSY)
    os.chmod(f, 0o640)
    assert main([str(f)]) == 0
    assert (f.stat().st_mode & 0o777) == 0o640
    assert sorted(p.name for p in f.parent.iterdir()) == ["a.mgf"]  # no temp file left


def test_subprocess_entry_point(write) -> None:
    f = write("a.mgf", MESSY)
    repo = Path(__file__).resolve().parents[2]
    env = {**os.environ, "PYTHONPATH": str(repo)}
    run = subprocess.run(
        [sys.executable, "-m", "mgfe_lsp.fmt.cli", "--check", str(f)],
        capture_output=True,
        text=True,
        env=env,
    )
    assert run.returncode == 1
    assert "would reformat" in run.stderr
