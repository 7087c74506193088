"""The rule catalogue: docs/rules.md is current, every rule is documented and its `bad`
example really fires."""

from __future__ import annotations

import pytest
from lintkit import REPO

from mgfe_lsp.lint import catalogue
from mgfe_lsp.lint.catalogue import load_rules, render
from mgfe_lsp.lint.config import Resolver
from mgfe_lsp.lint.engine import lint_component
from mgfe_lsp.workspace.loader import norm

RULES = load_rules()

#: Undefined-name rules: when a `bad` example fires one of them (and is not about them), it is
#: an excerpt that uses vertices or materials defined elsewhere, so it needs context.
UNDEFINED = {"MG201", "MG202", "MG203", "MG204"}
#: `bad` examples that need something other than names.
NEEDS_CONTEXT = {
    "MG311": "materials are checked where a surface uses them; the example only defines one",
    "MG632": "the example is a description (a comment), not a scene",
    **dict.fromkeys(
        (
            "MG403",
            "MG404",
            "MG405",
            "MG407",
            "MG408",
            "MG409",
            "MG411",
            "MG412",
            "MG641",
            "MG642",
            "MG643",
            "MG701",
            "MG112",
            "MG113",
            "MG703",
            "MG704",
            "MG702",
        ),
        "the example describes several files (or a directory), not one scene",
    ),
}
#: Geometry rules whose examples the checker reports first, under its own code, for the same
#: problem (helper table of docs/geometry.md): the lint reports the input once, which is right.
OVERLAP = {
    "MG601": "MG306", "MG603": "MG301", "MG610": "MG317",
    "MG611": "MG320", "MG612": "MG320", "MG613": "MG317", "MG615": "MG317",
}  # fmt: skip
#: Examples that do not fire their own rule today although they are self-contained (xfail; each
#: is reported to the rule's owner, and the test fails once it fires: then remove it here).
KNOWN_MISMATCHES = {
    "MG609": "in a lint the checker reports the collinear face first (MG320); geometry's MG609 "
    "is for primitives built through the API",
    "MG614": "the checker reports the tiny sphere as MG317",
}


def test_docs_rules_md_is_current():
    path = REPO / "docs" / "rules.md"
    assert path.read_text(encoding="utf-8") == render(), (
        "docs/rules.md is stale: run `python -m mgfe_lsp.lint.catalogue`"
    )


def test_check_mode_reports_staleness(tmp_path):
    out = tmp_path / "rules.md"
    out.write_text("old\n")
    assert catalogue.main(["--output", str(out), "--check"]) == 1
    assert catalogue.main(["--output", str(out)]) == 0
    assert catalogue.main(["--output", str(out), "--check"]) == 0


@pytest.mark.parametrize("code", sorted(RULES))
def test_rule_is_documented(code):
    rule = RULES[code]
    assert rule.summary.strip() and rule.summary.strip()[-1] in ".?!)`", code
    assert rule.name == rule.name.lower() and " " not in rule.name
    assert rule.doc().startswith(f"## {code} `{rule.name}`")


#: The vertices rule examples may use without defining them (the mgflib verdict table's preamble).
PREAMBLE = (
    "v a =\n  p 0 0 0\nv b =\n  p 1 0 0\nv c =\n  p 0 1 0\nv d =\n  p 1 1 0\n"
    "v nz =\n  p 0 0 0\n  n 0 0 1\nv top =\n  p 0 0 1\n"
)


def _fired(text: str, tmp_path) -> set[str]:
    fired: set[str] = set()
    for suffix in (".mgf", ".mgfe"):
        path = norm(tmp_path / f"bad{suffix}")
        result = lint_component([path], {path: text}, Resolver(isolated=True))
        fired |= {f.code for f in result.findings}
    return fired


@pytest.mark.parametrize("code", sorted(c for c in RULES if RULES[c].bad))
def test_bad_example_fires(code, tmp_path):
    if code in NEEDS_CONTEXT:
        pytest.skip(NEEDS_CONTEXT[code])
    rule = RULES[code]
    fired = _fired(rule.bad, tmp_path)
    if code not in fired and fired & UNDEFINED and code not in UNDEFINED:
        # Examples may use the vertices of the catalogue's preamble (a, b, c, d, nz, top).
        fired = _fired(PREAMBLE + rule.bad, tmp_path)
    if code in OVERLAP and code not in fired:
        assert OVERLAP[code] in fired, f"{code}'s example fires neither it nor {OVERLAP[code]}"
        return
    if code in KNOWN_MISMATCHES:
        assert code not in fired, f"{code} fires now: remove it from KNOWN_MISMATCHES"
        pytest.xfail(KNOWN_MISMATCHES[code])
    if code not in fired and fired & UNDEFINED and code not in UNDEFINED:
        pytest.skip(f"the example uses names defined elsewhere ({sorted(fired & UNDEFINED)})")
    assert code in fired, f"{code}'s `bad` example does not fire it (got {sorted(fired)})"
