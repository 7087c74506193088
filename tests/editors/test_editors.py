"""mgfe-lsp in real clients: headless Neovim, Emacs eglot (Debian packages, installed by
`.ci/run`) and Node's vscode-jsonrpc (the message layer of VS Code's client).

Each editor opens corpus scenes (copies, so a rename never touches the repository) and reports
what it received; the assertions are on the editor's own view: the diagnostics it shows, a
hover, a definition in an included file and the buffer after it applied a rename. A missing
editor skips its test unless MGFE_REQUIRE_EDITORS is set (CI sets it), and negative controls
show the drivers fail when the server misbehaves.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
CORPUS = ROOT / "corpus"
SERVER = [sys.executable, "-m", "mgfe_lsp.server.app"]
JSONRPC = HERE / "jsonrpc"
TIMEOUT_S = 90


def need(tool: str) -> str:
    found = shutil.which(tool)
    if found is None:
        if os.environ.get("MGFE_REQUIRE_EDITORS"):
            pytest.fail(f"{tool} is not installed (.ci/run installs it)")
        pytest.skip(f"{tool} is not installed")
    return found


@pytest.fixture(scope="module")
def scenes(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("editors")
    shutil.copytree(CORPUS / "valid", root / "valid")
    shutil.copy(CORPUS / "invalid" / "undefined_vertex.mgf", root / "undefined_vertex.mgf")
    return root


def env(tmp: Path, cfg: dict[str, object] | None = None) -> dict[str, str]:
    e = dict(os.environ, HOME=str(tmp), TMPDIR=str(tmp), PYTHONPATH=str(ROOT))
    if cfg is not None:
        e["MGFE_E2E"] = json.dumps(cfg)
    return e


def spot(path: Path, line_text: str, word: str) -> list[int]:
    """The 0-based (line, column) of `word` on the first line equal to `line_text`."""
    lines = path.read_text(encoding="utf-8").splitlines()
    n = lines.index(line_text)
    return [n, lines[n].index(word) + 1]


def cornell_requests(scenes: Path) -> tuple[Path, dict[str, object]]:
    scene = scenes / "valid" / "cornell.mgf"
    cfg = {
        "cmd": SERVER,
        "hover": spot(scene, "\t\tf w000 w100 w110 w010", "w000"),
        "definition": spot(scene, "\t\tm red", "red"),
        "rename": [*spot(scene, "v w000 =", "w000"), "corner"],
    }
    return scene, cfg


def run(argv: list[str], environ: dict[str, str]) -> tuple[int, list[object], str]:
    proc = subprocess.run(argv, env=environ, capture_output=True, text=True, timeout=TIMEOUT_S)
    records: list[object] = []
    for line in proc.stdout.splitlines():
        line = line.strip()
        if line.startswith("{"):
            records.append(json.loads(line))
        elif line:
            records.append(line)
    return proc.returncode, records, proc.stderr


def by_key(records: list[object]) -> dict[str, object]:
    out: dict[str, object] = {}
    for r in records:
        if isinstance(r, dict):
            out.update(r)
    return out


def nvim(scene: Path, cfg: dict[str, object], tmp: Path) -> tuple[int, list[object], str]:
    exe = need("nvim")
    argv = [exe, "--headless", "--clean", "-u", "NONE", "-c", f"luafile {HERE / 'nvim_lsp.lua'}"]
    return run([*argv, str(scene)], env(tmp, cfg))


def emacs(scene: Path, cfg: dict[str, object], tmp: Path) -> tuple[int, list[object], str]:
    exe = need("emacs")
    argv = [exe, "-q", "--batch", "-l", str(HERE / "eglot_lsp.el"), str(scene)]
    return run(argv, env(tmp, cfg))


def check_cornell(rc: int, records: list[object], err: str, scenes: Path) -> None:
    assert rc == 0 and records[-1] == "OK", (records, err[-2000:])
    got = by_key(records)
    assert "defined at line 8" in str(got["hover"])  # `v w000 =` on line 8
    definition = got["definition"]
    assert isinstance(definition, dict)
    lib = (scenes / "valid" / "lib" / "materials.mgf").as_uri()
    assert definition["uri"] == lib
    line = definition["range"]["start"]["line"] if "range" in definition else definition["line"]
    assert line == 35  # `m red =` in the included library
    renamed = got["renamed"]
    assert isinstance(renamed, list)
    assert "v corner =" in renamed and "\t\tf corner w100 w110 w010" in renamed
    assert not any("w000" in ln for ln in renamed)


@pytest.mark.parametrize("editor", [nvim, emacs], ids=["neovim", "emacs-eglot"])
def test_diagnostics_hover_definition_rename(editor, scenes: Path, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    scene, cfg = cornell_requests(scenes)
    rc, records, err = editor(scene, cfg, tmp_path)
    check_cornell(rc, records, err, scenes)
    # the scene's one finding, shown by the editor (a note in Emacs, a hint in Neovim)
    (d,) = by_key(records)["diagnostics"]  # type: ignore[misc]
    assert "MG406" in json.dumps(d)
    bad = scenes / "undefined_vertex.mgf"
    cfg = {
        "cmd": SERVER,
        "hover": spot(bad, "f a b zz", "a"),
        "definition": spot(bad, "f a b zz", "b"),
        "rename": [*spot(bad, "v c =", "c"), "cc"],
    }
    rc, records, err = editor(bad, cfg, tmp_path)
    assert rc == 0 and records[-1] == "OK", (records, err[-2000:])
    diags = json.dumps(by_key(records)["diagnostics"])
    assert "MG201" in diags and "zz" in diags
    assert "f a b zz" in by_key(records)["renamed"]  # type: ignore[operator]


def test_neovim_fails_when_the_server_dies(scenes: Path, tmp_path: Path) -> None:
    scene, cfg = cornell_requests(scenes)
    cfg["cmd"] = [sys.executable, "-c", "import sys; sys.exit(3)"]
    rc, records, _ = nvim(scene, cfg, tmp_path)
    assert rc == 1 and str(records[-1]).endswith("language server exited")


def jsonrpc(scene: Path, line: int, col: int, server: list[str], tmp: Path):  # type: ignore[no-untyped-def]
    node = need("node")
    if not (JSONRPC / "node_modules" / "vscode-jsonrpc").is_dir():
        if os.environ.get("MGFE_REQUIRE_EDITORS"):
            pytest.fail("tests/editors/jsonrpc has no node_modules (.ci/run runs npm ci there)")
        pytest.skip("vscode-jsonrpc is not installed (npm ci in tests/editors/jsonrpc)")
    argv = [node, str(JSONRPC / "smoke.js"), str(scene), str(line), str(col), "--", *server]
    return run(argv, env(tmp))


def test_vscode_jsonrpc_reads_the_byte_stream(scenes: Path, tmp_path: Path) -> None:
    bad = scenes / "undefined_vertex.mgf"
    line, col = spot(bad, "f a b zz", "a")
    rc, records, err = jsonrpc(bad, line, col, SERVER, tmp_path)
    assert rc == 0 and records[-1] == "OK", (records, err[-2000:])
    got = by_key(records)
    assert got["exit"] == 0  # `shutdown` then `exit`: the server ends cleanly
    assert {"line": line, "code": "MG201"} in got["diagnostics"]  # type: ignore[operator]
    assert "defined at line 6" in got["hover"]  # type: ignore[operator]
    # Negative control: one stray line on stdout before the server starts breaks the stream.
    junk = [sys.executable, "-c", "print('junk'); import runpy; "
            "runpy.run_module('mgfe_lsp.server.app', run_name='__main__')"]  # fmt: skip
    rc, records, _ = jsonrpc(bad, line, col, junk, tmp_path)
    assert rc == 1 and "Content-Length" in str(records[0])


def doc_block(language: str, after: str) -> str:
    """The first ```language block of docs/server.md after the line starting with `after`."""
    text = (ROOT / "docs" / "server.md").read_text(encoding="utf-8")
    rest = text[text.index("\n" + after) :]
    start = rest.index(f"```{language}\n") + len(language) + 4
    return rest[start : rest.index("```", start)]


@pytest.fixture
def shim(tmp_path: Path) -> dict[str, str]:
    """`mgfe-lsp` on PATH, running this tree's server (the snippets name the command)."""
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    exe = bin_dir / "mgfe-lsp"
    exe.write_text(f'#!/bin/sh\nexec "{sys.executable}" -m mgfe_lsp.server.app "$@"\n')
    exe.chmod(0o755)
    e = env(tmp_path)
    e["PATH"] = f"{bin_dir}{os.pathsep}{e['PATH']}"
    return e


WAIT_LUA = """
local function out(s) io.stdout:write(s .. "\\n") end
local ok, err = pcall(function()
  vim.cmd("edit " .. vim.fn.fnameescape(os.getenv("MGFE_FILE")))
  local got = vim.wait(20000, function() return #vim.diagnostic.get(0) > 0 end, 20)
  for _, d in ipairs(vim.diagnostic.get(0)) do out(d.message) end
  if not got then error("no diagnostics") end
end)
if ok then vim.cmd("qall!") else out("ERROR: " .. tostring(err)); vim.cmd("cquit 1") end
"""

WAIT_EL = """
(condition-case err
    (progn
      (setq project-find-functions
            (list (lambda (_d) (cons 'transient (file-name-directory (getenv "MGFE_FILE"))))))
      (find-file (getenv "MGFE_FILE"))
      ;; eglot-ensure connects after the next command; batch Emacs runs none, so run the hook
      (run-hooks 'post-command-hook)
      (let ((deadline (+ (float-time) 20)))
        (while (and (null (flymake-diagnostics)) (< (float-time) deadline))
          (accept-process-output nil 0.1)))
      (dolist (d (flymake-diagnostics)) (princ (concat (flymake-diagnostic-text d) "\\n")))
      (kill-emacs (if (flymake-diagnostics) 0 1)))
  (error (princ (format "ERROR: %s\\n" (error-message-string err))) (kill-emacs 1)))
"""


def test_the_documented_neovim_set_up_works(
    scenes: Path, tmp_path: Path, shim: dict[str, str]
) -> None:
    exe = need("nvim")
    new = vim_version(exe) >= (0, 11)
    snippet = doc_block("lua", "Neovim 0.11 and later" if new else "Neovim 0.7 to 0.10")
    init = tmp_path / "init.lua"
    init.write_text(snippet + WAIT_LUA, encoding="utf-8")
    shim["MGFE_FILE"] = str(scenes / "undefined_vertex.mgf")
    rc, records, err = run([exe, "--headless", "--clean", "-u", str(init)], shim)
    assert rc == 0 and any("`zz`" in str(r) for r in records), (records, err[-2000:])


def test_the_documented_emacs_set_up_works(
    scenes: Path, tmp_path: Path, shim: dict[str, str]
) -> None:
    exe = need("emacs")
    init = tmp_path / "init.el"
    init.write_text("(require 'eglot)\n" + doc_block("elisp", "Emacs with eglot") + WAIT_EL)
    shim["MGFE_FILE"] = str(scenes / "undefined_vertex.mgf")
    rc, records, err = run([exe, "-q", "--batch", "-l", str(init)], shim)
    assert rc == 0 and any("`zz`" in str(r) for r in records), (records, err[-2000:])


def vim_version(exe: str) -> tuple[int, int]:
    first = subprocess.run([exe, "--version"], capture_output=True, text=True).stdout.split()[1]
    major, minor = first.lstrip("v").split(".")[:2]
    return int(major), int(minor)
