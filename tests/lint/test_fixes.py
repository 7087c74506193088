"""--fix, --diff and --unsafe-fixes; fixes never change what a valid scene means."""

from __future__ import annotations

import shutil

import pytest
from lintkit import CORPUS, TRIANGLE

from mgfe_lsp.lint.config import Resolver
from mgfe_lsp.lint.engine import FindingFix
from mgfe_lsp.lint.fixes import apply_edits
from mgfe_lsp.lint.runner import RunOptions, run
from mgfe_lsp.syntax.parser import parse
from mgfe_lsp.syntax.tree import Kind
from mgfe_lsp.workspace.collect import collect

#: Two safe fixes (MG102 inserts a blank, MG103 inserts `p`) and one error left after them.
SCENE = "#red wall\nv a =\n  0 0 0\n" + TRIANGLE.replace("v a =\n  p 0 0 0\n", "") + "f a b zz\n"
FIXED = "# red wall\nv a =\n  p 0 0 0\n" + TRIANGLE.replace("v a =\n  p 0 0 0\n", "") + "f a b zz\n"


def test_fix_writes_safe_fixes_and_reports_the_rest(tree, lint):
    root = tree({"s.mgf": SCENE})
    r = lint("--format", "concise", "--fix", "s.mgf", cwd=root)
    assert (root / "s.mgf").read_text() == FIXED
    assert r.code == 1  # the undefined vertex cannot be fixed
    assert "MG201" in r.out and "MG102" not in r.out and "MG103" not in r.out
    assert "(2 fixed)" in r.out
    assert [p.name for p in root.iterdir()] == ["s.mgf"]  # atomic write: no stray temp file


def test_diff_writes_nothing(tree, lint):
    root = tree({"s.mgf": SCENE})
    r = lint("--diff", "s.mgf", cwd=root)
    assert (root / "s.mgf").read_text() == SCENE
    assert r.code == 1
    assert "-#red wall\n+# red wall\n" in r.out and "+  p 0 0 0\n" in r.out
    assert r.out.startswith("--- a/s.mgf\n+++ b/s.mgf\n")
    clean = tree({"t.mgf": TRIANGLE})
    assert lint("--diff", "t.mgf", cwd=clean).code == 0


def test_unsafe_fixes_need_the_flag(tree, lint):
    # A suppression that is not directly before an entity: its removal is an unsafe fix.
    scene = TRIANGLE + "# mgfe: ignore[MG201]\n\nf a b c\n"
    root = tree({"s.mgf": scene})
    lint("--fix", "s.mgf", cwd=root)
    assert (root / "s.mgf").read_text() == scene
    lint("--fix", "--unsafe-fixes", "s.mgf", cwd=root)
    assert (root / "s.mgf").read_text() == TRIANGLE + "\nf a b c\n"


def test_fix_keeps_bom_and_crlf(tree, lint):
    root = tree({"s.mgf": b"\xef\xbb\xbf#x\r\n" + TRIANGLE.replace("\n", "\r\n").encode()})
    lint("--fix", "--select", "MG102", "s.mgf", cwd=root)
    data = (root / "s.mgf").read_bytes()
    assert data == b"\xef\xbb\xbf# x\r\n" + TRIANGLE.replace("\n", "\r\n").encode()


def test_fix_in_an_included_file(tree, lint):
    root = tree({"top.mgf": "i part.mgf\n", "part.mgf": "#note\n"})
    lint("--fix", "top.mgf", cwd=root)
    assert (root / "part.mgf").read_text() == "# note\n"


def test_fix_stdin_prints_the_fixed_source(tree, lint):
    root = tree({})
    r = lint("--fix", "-", "--stdin-filename", "s.mgf", cwd=root, stdin="#note\n")
    assert r.out == "# note\n" and r.code == 0
    assert "All checks passed" in r.err


def test_apply_edits_skips_overlaps_and_applies_back_to_front():
    text = "abcdef"
    fixes = [
        FindingFix("x", True, [(1, 3, "XY")], []),
        FindingFix("overlap", True, [(2, 4, "!!")], []),
        FindingFix("insert", True, [(5, 5, "+")], []),
        FindingFix("two edits", True, [(0, 0, "<"), (6, 6, ">")], []),
    ]
    new, n = apply_edits(text, fixes)
    assert (new, n) == ("<aXYde+f>", 3)


def _entities(text: str, path: str) -> list[tuple[str, ...]]:
    return [n.words for n in parse(text, path=path).nodes if n.kind is Kind.ENTITY]


@pytest.mark.parametrize("unsafe", [False, True])
def test_fixing_the_corpus_keeps_valid_scenes_meaning(tmp_path, lint, unsafe):
    copy = tmp_path / "corpus"
    shutil.copytree(CORPUS, copy)
    files = sorted(p for p in copy.rglob("*") if p.suffix in (".mgf", ".mgfe"))
    before = {p: p.read_bytes() for p in files}
    args = ["--fix", "--exit-zero", "--format", "concise", "-q", "."]
    lint(*args, *(["--unsafe-fixes"] if unsafe else []), cwd=copy)
    changed = [p for p in files if p.read_bytes() != before[p]]
    assert changed, "the invalid corpus has fixable findings"
    for p in files:
        if "valid" in p.relative_to(copy).parts[:1]:
            old = before[p].decode("utf-8", "surrogateescape")
            new = p.read_bytes().decode("utf-8", "surrogateescape")
            assert _entities(new, str(p)) == _entities(old, str(p)), p
    # Fixing is done: a second run finds nothing more to fix.
    resolver = Resolver()
    result = run(collect([str(copy)], resolver), resolver, RunOptions())
    assert not [f for f in result.findings if f.fix and (f.fix.safe or unsafe)]
