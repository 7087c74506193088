"""Collecting inputs: directories, globs, default excludes, stdin, includes, Mascot files."""

from __future__ import annotations

from lintkit import TRIANGLE

from mgfe_lsp.workspace.includes import components, include_refs

BAD = "f a b zz\n"


def files_of(run) -> list[str]:
    return sorted({d["file"] for d in run.json()["diagnostics"]})


def test_directory_recursion_and_default_excludes(tree, lint):
    root = tree({
        "a.mgf": BAD, "deep/er/b.mgfe": BAD, "notes.txt": BAD,
        ".git/c.mgf": BAD, "node_modules/d.mgf": BAD, ".mgfe_cache/e.mgf": BAD,
    })  # fmt: skip
    r = lint("--format", "json", ".", cwd=root)
    assert files_of(r) == ["a.mgf", "deep/er/b.mgfe"]
    assert r.json()["summary"]["files"] == 2


def test_default_path_is_the_current_directory(tree, lint):
    root = tree({"a.mgf": BAD})
    assert files_of(lint("--format", "json", cwd=root)) == ["a.mgf"]


def test_include_and_exclude_options(tree, lint):
    root = tree({"a.mgf": BAD, "b.mgfe": BAD, "old/c.mgf": BAD, "x.scene": BAD})
    r = lint("--format", "json", "--exclude", "old", "--include", "*.mgf,*.scene", ".", cwd=root)
    assert files_of(r) == ["a.mgf", "x.scene"]


def test_named_files_are_linted_even_if_excluded(tree, lint):
    root = tree({"old/c.mgf": BAD})
    assert files_of(lint("--format", "json", "--exclude", "old", "old/c.mgf", cwd=root)) == [
        "old/c.mgf"
    ]


def test_stdin_with_filename_resolves_includes_and_config(tree, lint):
    root = tree({
        "scenes/mgfe.toml": 'ignore = ["MG211"]\n',
        "scenes/lib/tri.mgf": TRIANGLE.replace("f a b c\n", ""),
    })  # fmt: skip
    text = "i lib/tri.mgf\nf a b zz\n"
    r = lint("--format", "json", "-", "--stdin-filename", "scenes/new.mgf", cwd=root,
             stdin=text)  # fmt: skip
    got = [(d["file"], d["line"], d["code"]) for d in r.json()["diagnostics"]]
    assert got == [("scenes/new.mgf", 2, "MG201")]


def test_stdin_without_filename(tree, lint):
    root = tree({})
    r = lint("--format", "concise", "-q", "-", cwd=root, stdin=BAD)
    assert r.out.startswith("stdin.mgf:1:3: MG201 undefined vertex `a`")


def test_fragments_are_checked_in_context_and_reported_once(tree, lint):
    # `part.mgf` uses vertices its includers define: checked alone it would be all errors.
    root = tree({
        "one.mgf": TRIANGLE.replace("f a b c\n", "") + "i part.mgf\n",
        "two.mgf": TRIANGLE.replace("f a b c\n", "") + "i part.mgf\n",
        "part.mgf": "f a b c\n#x\n",
    })  # fmt: skip
    r = lint("--format", "json", ".", cwd=root)
    diags = r.json()["diagnostics"]
    assert [(d["file"], d["code"]) for d in diags] == [("part.mgf", "MG102")]
    assert diags[0]["included_from"] == [{"file": "one.mgf", "line": 7}]


def test_included_but_not_named_files_are_reported(tree, lint):
    root = tree({"top.mgf": "i sub/part.mgf\n", "sub/part.mgf": BAD})
    r = lint("--format", "json", "top.mgf", cwd=root)
    assert files_of(r) == ["sub/part.mgf"] and r.json()["summary"]["files"] == 2


def test_mascot_generic_format_is_skipped_with_a_note(tree, lint):
    root = tree({"peaks.mgf": "BEGIN IONS\nPEPMASS=413.26\n10 20\nEND IONS\n", "a.mgf": TRIANGLE})
    r = lint(".", cwd=root)
    assert r.code == 0 and "skipped peaks.mgf: Mascot Generic Format" in r.err
    assert "peaks.mgf" not in r.out


def test_a_peak_list_on_stdin_is_skipped_with_a_note_not_a_usage_error(tree, lint):
    peaks = "BEGIN IONS\nPEPMASS=413.26\n10 20\nEND IONS\n"
    r = lint("--stdin-filename", "peaks.mgf", "-", cwd=tree({}), stdin=peaks)
    assert r.code == 0 and "skipped peaks.mgf: Mascot Generic Format" in r.err
    assert "no scene file" not in r.err


def test_include_scan_joins_continuations():
    refs = include_refs("/s/a.mgf", "i \\\n  b.mgf\n  i c.mgf -t 1 0 0\n# i d.mgf\n")
    assert refs == ["/s/b.mgf", "/s/c.mgf"]


def test_components_follow_includes_through_unnamed_files(tree):
    root = tree({"a.mgf": "i mid.mgf\n", "mid.mgf": "i leaf.mgf\n", "leaf.mgf": "",
                 "b.mgf": "i leaf.mgf\n", "c.mgf": ""})  # fmt: skip
    files = [(root / n).as_posix() for n in ("a.mgf", "b.mgf", "c.mgf")]
    groups = components(files, {})
    assert groups == [files[:2], files[2:]]
