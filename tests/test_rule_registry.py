"""The rule registry: one declaring module per code, constants named after their rules, loud
failures, and every keyword of the entity table handled."""

from __future__ import annotations

import ast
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
