"""Exit codes: 0 clean, 1 findings at or above --fail-on, 2 usage/configuration/internal."""

from __future__ import annotations

import pytest
from lintkit import TRIANGLE

from mgfe_lsp.lint import engine


def test_clean_is_0(tree, lint):
    root = tree({"s.mgf": TRIANGLE})
    r = lint("s.mgf", cwd=root)
    assert r.code == 0 and "All checks passed" in r.out


def test_error_is_1_and_exit_zero_is_0(tree, lint):
    root = tree({"s.mgf": "f a b c\n"})
    assert lint("s.mgf", cwd=root).code == 1
    assert lint("--exit-zero", "s.mgf", cwd=root).code == 0


@pytest.mark.parametrize("level, expected", [("error", 0), ("warning", 0), ("info", 0),
                                             ("hint", 1)])  # fmt: skip
def test_fail_on_threshold(tree, lint, level, expected):
    root = tree({"s.mgf": TRIANGLE + "m paint =\n"})  # only a hint (unused material)
    assert lint("--fail-on", level, "s.mgf", cwd=root).code == expected


def test_warning_threshold(tree, lint):
    root = tree({"s.mgf": TRIANGLE + "#note\n"})  # a warning
    assert lint("s.mgf", cwd=root).code == 0
    assert lint("--fail-on", "warning", "s.mgf", cwd=root).code == 1


@pytest.mark.parametrize(
    "args",
    [["--format", "xml", "."], ["--jobs", "-1", "."], ["--fail-on", "fatal", "."],
     ["--no-such-option"], ["-", "-"]],
)  # fmt: skip
def test_usage_errors_are_2(tree, lint, args):
    root = tree({"s.mgf": TRIANGLE})
    r = lint(*args, cwd=root)
    assert r.code == 2 and "mgfe-lint: error" in r.err


def test_missing_path_is_2(tree, lint):
    root = tree({"s.mgf": TRIANGLE})
    r = lint("s.mgf", "nope.mgf", cwd=root)
    assert r.code == 2 and "nope.mgf: no such file" in r.err


def test_internal_error_is_2(tree, lint, monkeypatch):
    def boom(*a, **k):
        raise RuntimeError("kaboom")

    monkeypatch.setattr(engine, "check_files", boom)
    root = tree({"s.mgf": TRIANGLE})
    r = lint("s.mgf", cwd=root)
    assert r.code == 2 and "internal error" in r.err and "kaboom" in r.err


def test_help_and_version_are_0(lint):
    assert lint("--help").code == 0
    r = lint("--version")
    assert r.code == 0 and r.out.startswith("mgfe-lint ")


def test_explain_and_list_rules(lint):
    r = lint("--explain", "MG201")
    assert r.code == 0 and r.out.startswith("## MG201 `undefined-vertex` (error)")
    assert lint("--explain", "undefined-vertex").out == r.out
    bad = lint("--explain", "MG999")
    assert bad.code == 2 and "unknown rule" in bad.err
    listed = lint("--list-rules")
    assert listed.code == 0
    rows = listed.out.splitlines()
    assert [r.split()[0] for r in rows] == sorted(r.split()[0] for r in rows)
    assert any(r.startswith("MG801  unused-suppression") for r in rows)
