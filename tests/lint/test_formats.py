"""Each output format: shape, positions, escaping, schema validity."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from lintkit import SARIF_SCHEMA, TRIANGLE

from mgfe_lsp.diagnostics import RULES
from mgfe_lsp.lint.report import GITHUB_CAP, gh_data, gh_property
from mgfe_lsp.rules import RETIRED

#: `f a b d` uses an undefined vertex `d` on line 7, columns 7-8 (1-based, end exclusive).
SCENE = TRIANGLE.replace("f a b c", "f a b d")


def test_concise_is_one_line_per_finding(tree, lint):
    root = tree({"s.mgf": SCENE})
    r = lint("--format", "concise", "-q", "s.mgf", cwd=root)
    assert r.code == 1
    lines = r.out.splitlines()
    assert "s.mgf:7:7: MG201 undefined vertex `d`" in lines
    assert all(line.startswith("s.mgf:") for line in lines)


def test_full_has_code_frame_with_exact_caret(tree, lint):
    root = tree({"s.mgf": SCENE})
    r = lint("s.mgf", cwd=root)
    lines = r.out.splitlines()
    head = next(i for i, ln in enumerate(lines) if "MG201" in ln)
    assert lines[head] == "s.mgf:7:7: MG201 error: undefined vertex `d`"
    assert lines[head + 2] == "7 | f a b d"
    caret = lines[head + 3]
    assert caret.index("^") == lines[head + 2].index("d") and caret.count("^") == 1
    assert r.out.rstrip().splitlines()[-1].startswith("Found ")


def test_full_shows_include_chain_and_related(tree, lint):
    root = tree({
        "top.mgf": "# top\ni part.mgf\n",
        "part.mgf": "xf -t 1 0 0\n",
    })  # fmt: skip
    r = lint("top.mgf", cwd=root)
    assert "part.mgf:1:1: MG403" in r.out
    assert "  = included from top.mgf:2" in r.out


def test_full_expands_tabs_under_carets(tree, lint):
    root = tree({"s.mgf": SCENE.replace("f a b d", "f\ta b d")})
    lines = lint("s.mgf", cwd=root).out.splitlines()
    row = next(ln for ln in lines if ln.startswith("7 |"))
    caret = lines[lines.index(row) + 1]
    assert caret.index("^") == row.index("d")


def test_json_shape_and_positions(tree, lint):
    root = tree({"s.mgf": SCENE})
    report = lint("--format", "json", "s.mgf", cwd=root).json()
    assert set(report) == {"diagnostics", "summary"}
    d = next(x for x in report["diagnostics"] if x["code"] == "MG201")
    assert {k: d[k] for k in ("file", "line", "column", "end_line", "end_column")} == {
        "file": "s.mgf", "line": 7, "column": 7, "end_line": 7, "end_column": 8,
    }  # fmt: skip
    assert d["severity"] == "error" and d["name"] == RULES["MG201"].name
    assert d["related"] == [] and d["fix"] is None and d["included_from"] == []
    s = report["summary"]
    assert s["files"] == 1 and s["error"] == sum(
        1 for x in report["diagnostics"] if x["severity"] == "error"
    )
    assert set(s) == {"files", "error", "warning", "info", "hint"}


def test_json_paths_outside_cwd_are_absolute(tree, lint, tmp_path):
    root = tree({"a/s.mgf": SCENE, "b/.keep": ""})
    report = lint("--format", "json", str(root / "a" / "s.mgf"), cwd=root / "b").json()
    assert all(d["file"] == (root / "a" / "s.mgf").as_posix() for d in report["diagnostics"])


def test_json_fix_edits_are_one_based(tree, lint):
    root = tree({"s.mgf": "#note\n"})
    d = lint("--format", "json", "s.mgf", cwd=root).json()["diagnostics"][0]
    assert d["code"] == "MG102" and d["fix"]["safe"] is True
    (edit,) = d["fix"]["edits"]
    assert (edit["line"], edit["column"]) == (1, 2) and edit["new_text"] == " "


def test_sarif_validates_against_the_schema(tree, lint):
    jsonschema = pytest.importorskip("jsonschema")
    root = tree({"top.mgf": "#x\ni part.mgf\n" + SCENE, "part.mgf": "xf -t 1 0 0\n"})
    r = lint("--format", "sarif", "top.mgf", cwd=root)
    sarif = json.loads(r.out)
    schema = json.loads(SARIF_SCHEMA.read_text(encoding="utf-8"))
    jsonschema.validate(sarif, schema)
    run = sarif["runs"][0]
    rules = run["tool"]["driver"]["rules"]
    assert [x["id"] for x in rules] == sorted(RULES)
    mg201 = rules[[x["id"] for x in rules].index("MG201")]
    assert mg201["name"] == "undefined-vertex"
    assert mg201["defaultConfiguration"]["level"] == "error"
    assert mg201["help"]["text"] == RULES["MG201"].doc()
    results = run["results"]
    assert {x["ruleId"] for x in results} >= {"MG102", "MG201", "MG403"}
    for res in results:
        region = res["locations"][0]["physicalLocation"]["region"]
        assert region["startLine"] >= 1 and region["startColumn"] >= 1
        assert rules[res["ruleIndex"]]["id"] == res["ruleId"]
    chained = next(x for x in results if x["ruleId"] == "MG403")
    assert chained["relatedLocations"][-1]["physicalLocation"]["artifactLocation"]["uri"] == (
        "top.mgf"
    )
    fixed = next(x for x in results if x["ruleId"] == "MG102")
    assert fixed["fixes"][0]["artifactChanges"][0]["replacements"][0]["insertedContent"] == {
        "text": " "
    }


def test_sarif_rule_index_skips_retired_codes(lint):
    """Retired codes are not in the driver's rules array, so each result's `ruleIndex` must be
    its rule's position among the live rules: findings coded above a retired code would point
    at a neighbour if the index counted the retired ones."""
    corpus = Path(__file__).resolve().parents[2] / "corpus" / "invalid"
    run = json.loads(lint("--format", "sarif", str(corpus), cwd=corpus).out)["runs"][0]
    ids = [x["id"] for x in run["tool"]["driver"]["rules"]]
    assert not set(ids) & set(RETIRED)
    assert ids == sorted(set(RULES) - set(RETIRED))
    results = run["results"]
    assert any(res["ruleId"] > max(RETIRED) for res in results)
    for res in results:
        assert ids[res["ruleIndex"]] == res["ruleId"]


def test_github_escaping_rules():
    assert gh_data("50% a\r\nb") == "50%25 a%0D%0Ab"
    assert gh_property("a:b,c%") == "a%3Ab%2Cc%25"


def test_github_annotations(tree, lint):
    # A non-planar quad written over two physical lines: its finding spans lines 9-10.
    multi = TRIANGLE.replace("f a b c\n", "v d =\n  p 1 1 1\nf a b \\\n  d c\n")
    root = tree({"s,1.mgf": SCENE, "m.mgf": multi})
    r = lint("--format", "github", "s,1.mgf", "m.mgf", cwd=root)
    lines = r.out.splitlines()
    single = next(ln for ln in lines if "title=MG201" in ln)
    assert single.startswith("::error file=s%2C1.mgf,line=7,col=7,endColumn=8,endLine=7,")
    assert single.endswith("::MG201 undefined vertex `d`")
    ranged = [ln for ln in lines if "file=m.mgf,line=9," in ln and "endLine=10" in ln]
    assert ranged, lines
    assert all("col=" not in ln and "endColumn=" not in ln for ln in ranged)


def test_github_summarises_beyond_the_display_cap(tree, lint):
    n = GITHUB_CAP + 3
    scene = "".join(f"f a{i} b c\n" for i in range(n))
    root = tree({"s.mgf": scene})
    lines = lint("--format", "github", "--select", "MG201", "s.mgf", cwd=root).out.splitlines()
    assert sum(ln.startswith("::error ") for ln in lines) == 3 * n
    assert lines[-1].startswith("::notice title=mgfe-lint::") and f"{3 * n} error" in lines[-1]


def test_github_no_summary_under_the_cap(tree, lint):
    root = tree({"s.mgf": SCENE})
    lines = lint("--format", "github", "s.mgf", cwd=root).out.splitlines()
    assert lines and not any(ln.startswith("::notice title=mgfe-lint") for ln in lines)


def test_output_file(tree, lint):
    root = tree({"s.mgf": SCENE})
    r = lint("--format", "json", "-o", "report.json", "s.mgf", cwd=root)
    assert r.out == "" and r.code == 1
    data = json.loads((root / "report.json").read_text())
    assert data["summary"]["error"] >= 1


def test_statistics_sorted_by_count(tree, lint):
    root = tree({"s.mgf": "f x y z\nf x y w\n#c\n"})
    r = lint("--statistics", "s.mgf", cwd=root)
    rows = [ln.split() for ln in r.out.splitlines() if ln.strip() and not ln.startswith("Found")]
    assert rows[0][:2] == ["6", "MG201"] and rows[1][:2] == ["1", "MG102"]
    js = json.loads(lint("--statistics", "--format", "json", "s.mgf", cwd=root).out)
    assert js[0] == {"code": "MG201", "name": "undefined-vertex", "count": 6, "fixable": 0}
