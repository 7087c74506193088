"""The package's shape: imports point down the pipeline only; the README's examples run."""

from __future__ import annotations

import ast
import contextlib
import io
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PKG = ROOT / "mgfe_lsp"

#: Pipeline order. A module may import its own layer and the layers below it.
LAYERS = {
    "diagnostics": 0, "entities": 0, "util": 0, "workspace": 0,
    "syntax": 1, "semantics": 2, "geometry": 3, "render": 4,
    "lint": 5, "fmt": 5, "api": 5, "server": 6,
}  # fmt: skip
#: Front ends on one layer do not import each other; the server (above them) may use them.
FRONT_ENDS = {"lint", "fmt", "api"}
#: Deliberate exceptions: mgfe-fmt collects files and reads the configuration through the
#: linter's collector and configuration, so that both tools see the same files and keys.
SHARED = {("fmt", "mgfe_lsp.lint.config"), ("fmt", "mgfe_lsp.lint.runner")}


def _layer_of(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def _imports(path: Path) -> list[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            out.append(node.module)
        elif isinstance(node, ast.Import):
            out.extend(a.name for a in node.names)
    return [m for m in out if m == "mgfe_lsp" or m.startswith("mgfe_lsp.")]


def test_no_upward_imports() -> None:
    problems = []
    for path in PKG.rglob("*.py"):
        rel = path.relative_to(ROOT).with_suffix("")
        here = _layer_of(".".join(rel.parts))
        if here == "__init__":
            continue
        for mod in _imports(path):
            there = _layer_of(mod)
            if there == "__init__":
                continue
            if LAYERS[there] > LAYERS[here]:
                problems.append(f"{rel} imports {mod} (upward)")
            elif (
                there in FRONT_ENDS and here in FRONT_ENDS and there != here
                and (here, mod) not in SHARED
            ):  # fmt: skip
                problems.append(f"{rel} imports the front end {mod}")
    assert not problems, "\n".join(problems)


def test_every_package_folder_has_a_layer() -> None:
    for p in PKG.iterdir():
        if p.is_dir() and not p.name.startswith("_") and p.name != "grammar":
            assert p.name in LAYERS, p


def _readme_blocks(lang: str) -> list[str]:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    return re.findall(rf"```{lang}\n(.*?)```", text, re.S)


@pytest.mark.parametrize("block", _readme_blocks("python"), ids=lambda b: b.split("\n")[0][:40])
def test_readme_python_examples_run(block: str) -> None:
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(block, "README.md", "exec"), {})
    # Comment lines starting `# MG` show the exact output the example prints.
    expected = [line[2:] for line in block.splitlines() if line.startswith("# MG")]
    if expected:
        assert out.getvalue().splitlines() == expected


def test_readme_has_exactly_two_setup_commands() -> None:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    setup = text.split("## Set up", 1)[1].split("\n## ", 1)[0]
    commands = re.findall(r"```sh\n(.*?)```", setup, re.S)
    assert len(commands) == 2
    assert "pytest" in commands[1] and "mgfe-lint" in commands[0]


def test_ci_runs_the_readme_test_command() -> None:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    test_cmd = re.findall(r"```sh\n(.*?)```", text.split("## Set up", 1)[1], re.S)[1].strip()
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    install, run = (part.strip() for part in test_cmd.split("&&"))
    assert install.replace("python3 -m pip install", "").strip() in ci
    assert run in ci


def test_readme_links_exist() -> None:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    for link in re.findall(r"\]\(([^)#]+)\)", text):
        assert (ROOT / link).exists(), link


def test_documents_named_in_the_code_exist() -> None:
    named = set()
    for path in [*PKG.rglob("*.py"), ROOT / "README.md", *(ROOT / "docs").glob("*.md")]:
        named |= set(re.findall(r"docs/[\w.-]+\.(?:md|png)", path.read_text(encoding="utf-8")))
    missing = sorted(n for n in named if not (ROOT / n).exists())
    assert not missing


def test_the_wheel_ships_the_one_grammar_file() -> None:
    import tomllib

    from mgfe_lsp.syntax.grammar import grammar_text

    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    include = project["tool"]["hatch"]["build"]["targets"]["wheel"]["force-include"]
    assert include == {"grammar/mgfe.lark": "mgfe_lsp/grammar/mgfe.lark"}
    assert grammar_text() == (ROOT / "grammar" / "mgfe.lark").read_text(encoding="utf-8")
    # No copy of the grammar lives in the source tree.
    assert not (PKG / "grammar").exists()
