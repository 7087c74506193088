"""The rule registry: one declaring module per code, constants named after their rules, loud
failures, and every keyword of the entity table handled."""

from __future__ import annotations

import ast
import re
import subprocess
import sys
from pathlib import Path

import pytest

from mgfe_lsp import rules
from mgfe_lsp.diagnostics import RULES, Rule
from mgfe_lsp.entities import ENTITIES

ROOT = Path(__file__).resolve().parents[1]
PKG = ROOT / "mgfe_lsp"
FAMILY_OF_HUNDREDS = {1: "syntax", 2: "references", 3: "values", 4: "includes", 6: "geometry",
                      7: "portability", 8: "suppressions"}  # fmt: skip


def _declarations() -> list[tuple[str, str, str, str]]:
    """(module path, constant, code, name) of every `Rule(...)` call in the package."""
    out = []
    for path in sorted(PKG.rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        consts = {id(n.value): n.targets[0].id for n in tree.body
                  if isinstance(n, ast.Assign) and isinstance(n.targets[0], ast.Name)}  # fmt: skip
        for node in ast.walk(tree):
            if isinstance(node, ast.Call) and getattr(node.func, "id", "") == "Rule":
                code, name = (a.value for a in node.args[:2] if isinstance(a, ast.Constant))
                rel = path.relative_to(ROOT).as_posix()
                out.append((rel, consts.get(id(node), ""), code, name))
    return out


def test_every_code_is_declared_once_in_a_family_module_named_after_the_rule():
    decls = _declarations()
    codes = [c for _, _, c, _ in decls]
    assert len(codes) == len(set(codes)), sorted(c for c in codes if codes.count(c) > 1)
    for path, const, code, name in decls:
        assert path.startswith("mgfe_lsp/rules/"), f"{code} is declared in {path}"
        assert const == name.upper().replace("-", "_"), (code, const, name)
        n = int(code[2:])
        family = FAMILY_OF_HUNDREDS.get(n // 100) or ("media", "animation")
        assert Path(path).stem in family, (code, path)
    assert set(codes) == set(rules.load())


def test_origin_and_explain_name_the_declaring_module():
    rules.load()
    assert set(rules.ORIGIN) == set(RULES)
    out = subprocess.run(
        [sys.executable, "-m", "mgfe_lsp.lint.cli", "--explain", "MG201"],
        capture_output=True, text=True, cwd=ROOT, check=True,
    ).stdout  # fmt: skip
    assert "mgfe_lsp/rules/references.py" in out
    retired = subprocess.run(
        [sys.executable, "-m", "mgfe_lsp.lint.cli", "--explain", "MG607"],
        capture_output=True, text=True, cwd=ROOT, check=True,
    ).stdout  # fmt: skip
    assert retired.startswith("MG607 is retired") and "## MG318" in retired


def test_retired_codes_are_not_declared_and_point_at_rules():
    for code, (now, why) in rules.RETIRED.items():
        assert code not in rules.load() and now in rules.load() and why


def test_a_broken_rule_module_fails_loudly(monkeypatch: pytest.MonkeyPatch):
    # No import of a family is guarded: its error reaches the caller, never a shorter list.
    monkeypatch.setattr(rules, "ORIGIN", {})
    monkeypatch.setattr(rules, "FAMILIES", (*rules.FAMILIES, "no_such_family_for_test"))
    with pytest.raises(ModuleNotFoundError, match="no_such_family_for_test"):
        rules.load()


#: Entity keywords the checker has no handler for, on purpose.
NO_HANDLER = {
    "#": "a comment: the parser keeps it as trivia; it means nothing to the checker",
    "{": "an MGFE block comment opens: trivia, like `#`",
    "}": "an MGFE block comment closes: trivia, like `#`",
}


def test_every_entity_keyword_has_a_handler_or_none_on_purpose():
    from mgfe_lsp.semantics.checker import Checker
    from mgfe_lsp.workspace.loader import Loader

    handled = set(Checker(Loader())._handlers)
    missing = set(ENTITIES) - handled
    assert missing == set(NO_HANDLER), sorted(missing ^ set(NO_HANDLER))
    assert not handled - set(ENTITIES)


def test_rules_are_plain_data():
    for r in rules.load().values():
        assert isinstance(r, Rule) and r.code.startswith("MG") and r.summary


# ------------------------------------------------------------------ one home per rule
#: (module, rule constant) pairs where a module other than the rule's declaring module still
#: names the rule, each with its reason. Everything else reaches a rule through its check.
NAMED_ELSEWHERE: dict[tuple[str, str], str] = {}


def _family_constants() -> dict[str, str]:
    """Rule constant -> the module that declares it (`mgfe_lsp.rules.<family>`)."""
    out = {}
    for path in sorted((PKG / "rules").glob("*.py")):
        for node in ast.parse(path.read_text(encoding="utf-8")).body:
            if (
                isinstance(node, ast.Assign) and isinstance(node.value, ast.Call)
                and getattr(node.value.func, "id", "") == "Rule"
            ):  # fmt: skip
                out[node.targets[0].id] = f"mgfe_lsp.rules.{path.stem}"
    return out


def _rule_references(path: Path, consts: dict[str, str]) -> list[tuple[str, int]]:
    """(constant, line) of every mention of a rule constant that `path` does not declare:
    a name imported from a rules module, or an attribute of an imported rules module."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    names: dict[str, str] = {}  # local name -> constant
    modules: set[str] = set()  # local names bound to a rules family module
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("mgfe_lsp.rules"):
            for a in node.names:
                full = f"{node.module}.{a.name}"
                if a.name in consts:
                    names[a.asname or a.name] = a.name
                elif full.startswith("mgfe_lsp.rules.") or node.module == "mgfe_lsp.rules":
                    modules.add(a.asname or a.name)
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.name.startswith("mgfe_lsp.rules"):
                    modules.add(a.asname or a.name)
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Name) and node.id in names:
            found.append((names[node.id], node.lineno))
        elif isinstance(node, ast.Attribute) and node.attr in consts:
            base = ast.unparse(node.value)
            if base in modules or base.startswith("mgfe_lsp.rules"):
                found.append((node.attr, node.lineno))
    return found


def _module(path: Path) -> str:
    rel = path.relative_to(ROOT).with_suffix("")
    parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts
    return ".".join(parts)


def test_every_rule_is_reported_from_its_declaring_module_only():
    """A stage reaches a rule through the check beside its declaration (ruff's one home per
    rule): no other module names the rule's constant, or spells its code."""
    consts = _family_constants()
    problems = []
    for path in sorted(PKG.rglob("*.py")):
        here = _module(path)
        for const, line in _rule_references(path, consts):
            if consts[const] != here and (here, const) not in NAMED_ELSEWHERE:
                problems.append(f"{path.relative_to(ROOT)}:{line} names {const}")
        if here.startswith("mgfe_lsp.rules"):
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Constant) and isinstance(node.value, str):
                if re.fullmatch(r"MG\d{3}", node.value):
                    problems.append(f"{path.relative_to(ROOT)}:{node.lineno} spells {node.value}")
    assert not problems, "\n".join(problems)
    assert all(consts[c] != m for m, c in NAMED_ELSEWHERE), "a stale allow-list entry"


def test_every_rule_has_its_check_beside_it():
    """Each rule constant is used by a function of its declaring module: its check."""
    consts = _family_constants()
    unchecked = []
    for path in sorted((PKG / "rules").glob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        used = {
            n.id for f in tree.body if isinstance(f, ast.FunctionDef)
            for n in ast.walk(f) if isinstance(n, ast.Name)
        }  # fmt: skip
        mine = {c for c, m in consts.items() if m == f"mgfe_lsp.rules.{path.stem}"}
        unchecked += sorted(mine - used)
    assert not unchecked, unchecked


def test_the_reference_scan_sees_imports_and_attributes(tmp_path: Path):
    probe = tmp_path / "probe.py"
    probe.write_text(
        "from mgfe_lsp.rules.values import ZERO_SCALE as Z\nfrom mgfe_lsp.rules import media\n"
        "import mgfe_lsp.rules.syntax as syn\nimport mgfe_lsp.rules.references\n"
        "a = Z\nb = media.RECTPRISM_CORNERS\nc = syn.UNKNOWN_ENTITY\n"
        "d = mgfe_lsp.rules.references.UNDEFINED_VERTEX\n",
        encoding="utf-8",
    )
    found = {c for c, _ in _rule_references(probe, _family_constants())}
    assert found == {"ZERO_SCALE", "RECTPRISM_CORNERS", "UNKNOWN_ENTITY", "UNDEFINED_VERTEX"}
