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
    "diagnostics": 0, "entities": 0, "util": 0, "_blas": 0, "rules": 0, "workspace": 1,
    "syntax": 1, "semantics": 2, "geometry": 3, "render": 4,
    "lint": 5, "fmt": 5, "api": 5, "server": 6,
}  # fmt: skip
#: Front ends on one layer do not import each other; the server (above them) may use them.
FRONT_ENDS = {"lint", "fmt", "api"}
#: Deliberate exception: mgfe-fmt reads the configuration through the linter's, so that both
#: tools validate the same keys and select the same files (`workspace.collect` walks them).
SHARED = {("fmt", "mgfe_lsp.lint.config")}


#: Modules that import a computed module name, with what they reach (a new computed import
#: fails the test until it is listed here; `test_computed_imports_stay_in_their_layer` checks
#: the targets).
COMPUTED_IMPORTS = {
    "mgfe_lsp.rules": "its family modules, `mgfe_lsp.rules.<FAMILIES>`",
}


def _layer_of(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def _module_name(path: Path) -> str:
    rel = path.relative_to(ROOT).with_suffix("")
    parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts
    return ".".join(parts)


def _resolve(module: str | None, level: int, here: str, is_package: bool) -> str:
    """The absolute name of `from <level dots><module> import ...` written in `here`."""
    if level == 0:
        return module or ""
    base = here.split(".")
    base = base if is_package else base[:-1]
    base = base[: len(base) - (level - 1)]
    return ".".join([*base, module] if module else base)


def _imports(path: Path) -> list[str]:
    """Every mgfe_lsp module `path` imports: at module or function level, relative, under
    TYPE_CHECKING, or through `importlib.import_module` / `__import__` with a constant name."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    here = _module_name(path)
    is_package = path.name == "__init__.py"
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            mod = _resolve(node.module, node.level, here, is_package)
            out.append(mod)
            # `from mgfe_lsp.x import y` may import the submodule y.
            out.extend(f"{mod}.{a.name}" for a in node.names if _is_module(f"{mod}.{a.name}"))
        elif isinstance(node, ast.Import):
            out.extend(a.name for a in node.names)
        elif isinstance(node, ast.Call) and _dynamic_import(node):
            arg = node.args[0] if node.args else None
            if isinstance(arg, ast.Constant) and isinstance(arg.value, str):
                out.append(arg.value)
            else:
                out.append(f"<computed>:{here}")
    return [m for m in out if m == "mgfe_lsp" or m.startswith(("mgfe_lsp.", "<computed>"))]


def _dynamic_import(node: ast.Call) -> bool:
    f = node.func
    if isinstance(f, ast.Name):
        return f.id in ("__import__", "import_module")
    return isinstance(f, ast.Attribute) and f.attr == "import_module"


def _is_module(name: str) -> bool:
    p = ROOT.joinpath(*name.split("."))
    return p.with_suffix(".py").is_file() or (p / "__init__.py").is_file()


def _graph() -> dict[str, set[str]]:
    graph: dict[str, set[str]] = {}
    for path in PKG.rglob("*.py"):
        here = _module_name(path)
        graph[here] = {m for m in _imports(path) if _is_module(m) and m != here}
    return graph


def test_no_upward_imports() -> None:
    problems = []
    for path in PKG.rglob("*.py"):
        rel = path.relative_to(ROOT).with_suffix("")
        here = _layer_of(".".join(rel.parts))
        if here == "__init__":
            continue
        for mod in _imports(path):
            if mod.startswith("<computed>"):
                if mod.split(":", 1)[1] not in COMPUTED_IMPORTS:
                    problems.append(f"{rel} imports a computed module name (list it)")
                continue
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


def test_the_import_scan_sees_every_kind_of_import(tmp_path: Path) -> None:
    probe = PKG / "semantics" / "_probe_for_test.py"
    probe.write_text(
        "import importlib\nfrom typing import TYPE_CHECKING\nif TYPE_CHECKING:\n"
        "    from mgfe_lsp.lint import report\nfrom . import values\nfrom .. import util\n"
        "def f():\n    from mgfe_lsp.server import app\n"
        "    importlib.import_module('mgfe_lsp.fmt.cli')\n    __import__('mgfe_lsp.geometry')\n"
        "    importlib.import_module(name)\n",
        encoding="utf-8",
    )
    try:
        found = set(_imports(probe))
    finally:
        probe.unlink()
    assert {"mgfe_lsp.lint.report", "mgfe_lsp.semantics.values", "mgfe_lsp.util",
            "mgfe_lsp.server.app", "mgfe_lsp.fmt.cli", "mgfe_lsp.geometry",
            "<computed>:mgfe_lsp.semantics._probe_for_test"} <= found  # fmt: skip


def test_no_import_cycles() -> None:
    """No module reaches itself through imports (at any level, TYPE_CHECKING included)."""
    graph = _graph()
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    cycles: list[list[str]] = []

    def visit(v: str) -> None:  # Tarjan's strongly connected components
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            # A package importing its own submodules (re-exports) is not a circle.
            comp = [m for m in comp if not any(o.startswith(m + ".") for o in comp)]
            if len(comp) > 1:
                cycles.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    assert not cycles, "import cycles: " + "; ".join(" <-> ".join(c) for c in cycles)


def test_computed_imports_stay_in_their_layer() -> None:
    from mgfe_lsp import rules

    for family in rules.FAMILIES:
        assert _is_module(f"mgfe_lsp.rules.{family}")
        imported = _imports(PKG / "rules" / f"{family}.py")
        assert all(LAYERS[_layer_of(m)] <= LAYERS["rules"] for m in imported), family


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
