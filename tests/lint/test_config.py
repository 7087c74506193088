"""Configuration files, their discovery, validation and command-line overrides."""

from __future__ import annotations

import json

import pytest
from lintkit import TRIANGLE

UNDEFINED = TRIANGLE + "f a b e\n"  # MG201 error on line 8
UNUSED = TRIANGLE + "m paint =\n  rd .5\n"  # MG211 hint on line 8


def codes(run) -> list[str]:
    return [d["code"] for d in run.json()["diagnostics"]]


def test_mgfe_toml_ignore_and_select(tree, lint):
    root = tree({"mgfe.toml": 'ignore = ["MG211"]\n', "s.mgf": UNUSED})
    assert codes(lint("--format", "json", "s.mgf", cwd=root)) == []
    (root / "mgfe.toml").write_text('select = ["MG2"]\nignore = ["MG20"]\n')
    assert codes(lint("--format", "json", "s.mgf", cwd=root)) == ["MG211"]


def test_pyproject_tool_mgfe(tree, lint):
    root = tree({"pyproject.toml": '[project]\nname = "x"\n[tool.mgfe]\nignore = ["MG2"]\n',
                 "s.mgf": UNDEFINED})  # fmt: skip
    r = lint("--format", "json", "s.mgf", cwd=root)
    assert codes(r) == [] and r.code == 0


def test_pyproject_without_tool_mgfe_is_skipped(tree, lint):
    root = tree({"mgfe.toml": 'ignore = ["MG211"]\n', "sub/pyproject.toml": "[project]\n",
                 "sub/s.mgf": UNUSED})  # fmt: skip
    assert codes(lint("--format", "json", "sub/s.mgf", cwd=root)) == []


def test_closest_configuration_wins(tree, lint):
    root = tree({
        "mgfe.toml": 'ignore = ["MG211"]\n',
        "strict/mgfe.toml": "select = [\"ALL\"]\n",
        "a.mgf": UNUSED,
        "strict/b.mgf": UNUSED,
    })  # fmt: skip
    report = lint("--format", "json", ".", cwd=root).json()
    assert [(d["file"], d["code"]) for d in report["diagnostics"]] == [("strict/b.mgf", "MG211")]


def test_mgfe_toml_beats_pyproject_in_one_directory(tree, lint):
    root = tree({"mgfe.toml": "", "pyproject.toml": '[tool.mgfe]\nignore = ["MG211"]\n',
                 "s.mgf": UNUSED})  # fmt: skip
    assert codes(lint("--format", "json", "s.mgf", cwd=root)) == ["MG211"]


def test_per_file_ignores(tree, lint):
    root = tree({
        "mgfe.toml": '[per-file-ignores]\n"legacy/*.mgf" = ["MG201"]\n"*.mgfe" = ["MG2"]\n',
        "legacy/old.mgf": UNDEFINED,
        "new.mgf": UNDEFINED,
    })  # fmt: skip
    report = lint("--format", "json", ".", cwd=root).json()
    assert {(d["file"], d["code"]) for d in report["diagnostics"]} == {("new.mgf", "MG201")}


def test_severity_override_changes_level_and_exit(tree, lint):
    root = tree({"mgfe.toml": '[severity]\nMG201 = "warning"\nMG211 = "error"\n',
                 "s.mgf": UNDEFINED, "t.mgf": UNUSED})  # fmt: skip
    r = lint("--format", "json", "s.mgf", cwd=root)
    assert [d["severity"] for d in r.json()["diagnostics"]] == ["warning"] and r.code == 0
    r = lint("--format", "json", "t.mgf", cwd=root)
    assert [d["severity"] for d in r.json()["diagnostics"]] == ["error"] and r.code == 1


def test_dialect_glob(tree, lint):
    scene = "rectprism a b\n"  # MGFE-only: MG109 in an .mgf file
    root = tree({"mgfe.toml": '[dialect]\n"ext/*.mgf" = "mgfe"\n', "ext/x.mgf": scene,
                 "y.mgf": scene})  # fmt: skip
    report = lint("--format", "json", "--select", "MG109", ".", cwd=root).json()
    assert [d["file"] for d in report["diagnostics"]] == ["y.mgf"]


def test_fail_on_from_configuration_and_command_line(tree, lint):
    root = tree({"mgfe.toml": 'fail-on = "hint"\n', "s.mgf": UNUSED})
    assert lint("s.mgf", cwd=root).code == 1
    assert lint("--fail-on", "error", "s.mgf", cwd=root).code == 0


def test_include_and_exclude_keys(tree, lint):
    root = tree({
        "mgfe.toml": 'exclude = ["generated"]\ninclude = ["*.mgf", "*.scene"]\n',
        "generated/g.mgf": UNDEFINED,
        "a.scene": UNDEFINED,
        "b.mgfe": UNDEFINED,
    })  # fmt: skip
    files = {d["file"] for d in lint("--format", "json", ".", cwd=root).json()["diagnostics"]}
    assert files == {"a.scene"}


def test_format_table_is_left_to_the_formatter(tree, lint):
    root = tree({"mgfe.toml": "ignore = []\n[format]\nindent = 4\n", "s.mgf": TRIANGLE})
    assert lint("s.mgf", cwd=root).code == 0
    root2 = tree({"pyproject.toml": "[tool.mgfe.format]\nindent = 2\n", "t.mgf": TRIANGLE})
    assert lint("t.mgf", cwd=root2).code == 0


@pytest.mark.parametrize(
    "config, needle",
    [
        ("select = [\n", "cannot read"),
        ("colour = true\n", "unknown key `colour`"),
        ('ignore = ["MG999"]\n', "unknown rule code or prefix `MG999`"),
        ('ignore = ["XYZ"]\n', "unknown rule code or prefix"),
        ('[severity]\nMG201 = "fatal"\n', "not a level"),
        ('fail-on = "never"\n', "not a level"),
        ('[dialect]\n"*.x" = "mgf3"\n', "not a dialect"),
        ('[per-file-ignores]\n"*.mgf" = ["MG2000"]\n', "unknown rule code"),
        ("select = 3\n", "expected a list"),
        ('format = "yes"\n', "must be a table"),
    ],
)
def test_broken_configuration_is_exit_2(tree, lint, config, needle):
    root = tree({"mgfe.toml": config, "s.mgf": TRIANGLE})
    r = lint("s.mgf", cwd=root)
    assert r.code == 2 and needle in r.err and r.out == ""


def test_broken_pyproject_is_exit_2(tree, lint):
    root = tree({"pyproject.toml": '[tool.mgfe]\nselect = ["MG1", 7]\n', "s.mgf": TRIANGLE})
    assert lint("s.mgf", cwd=root).code == 2


def test_explicit_config_and_isolated(tree, lint):
    root = tree({
        "mgfe.toml": 'ignore = ["MG201"]\n',
        "ci/strict.toml": 'select = ["ALL"]\n',
        "s.mgf": UNDEFINED,
    })  # fmt: skip
    assert lint("s.mgf", cwd=root).code == 0
    assert lint("--config", "ci/strict.toml", "s.mgf", cwd=root).code == 1
    assert lint("--isolated", "s.mgf", cwd=root).code == 1
    r = lint("--config", "missing.toml", "s.mgf", cwd=root)
    assert r.code == 2 and "no such configuration file" in r.err


def test_isolated_ignores_a_broken_configuration(tree, lint):
    root = tree({"mgfe.toml": "nonsense = 1\n", "s.mgf": TRIANGLE})
    assert lint("--isolated", "s.mgf", cwd=root).code == 0


def test_command_line_select_ignore_extend_select(tree, lint):
    root = tree({"mgfe.toml": 'select = ["MG1"]\n', "s.mgf": UNDEFINED + "#c\n"})
    assert codes(lint("--format", "json", "s.mgf", cwd=root)) == ["MG102"]
    assert codes(lint("--format", "json", "--extend-select", "MG201", "s.mgf", cwd=root)) == [
        "MG201", "MG102",
    ]  # fmt: skip
    r = lint("--format", "json", "--select", "MG2", "--ignore", "MG211", "s.mgf", cwd=root)
    assert codes(r) == ["MG201"]
    r = lint("--select", "MG9", "s.mgf", cwd=root)
    assert r.code == 2 and "MG9" in r.err


def test_more_specific_selector_wins(tree, lint):
    root = tree({"mgfe.toml": 'select = ["MG201"]\nignore = ["MG2"]\n', "s.mgf": UNDEFINED})
    assert codes(lint("--format", "json", "s.mgf", cwd=root)) == ["MG201"]


def test_show_settings(tree, lint):
    root = tree({"sub/mgfe.toml": 'ignore = ["MG3"]\n[per-file-ignores]\n"x.mgf" = ["MG1"]\n',
                 "sub/x.mgf": TRIANGLE})  # fmt: skip
    r = lint("--show-settings", "sub/x.mgf", cwd=root)
    shown = json.loads(r.out)
    assert r.code == 0
    assert shown["config"] == "sub/mgfe.toml" and shown["ignore"] == ["MG3"]
    assert shown["per-file-ignores"] == ["MG1"] and shown["fail-on"] == "error"
    assert shown["file"] == "sub/x.mgf"
