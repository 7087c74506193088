"""Suppression comments: next-entity and file-wide forms, and the rules about them."""

from __future__ import annotations

from lintkit import TRIANGLE


def found(lint, root, *extra) -> list[tuple[int, str]]:
    r = lint("--format", "json", *extra, "s.mgf", cwd=root)
    return [(d["line"], d["code"]) for d in r.json()["diagnostics"]]


def test_ignore_covers_the_whole_continued_entity(tree, lint):
    # The undefined vertex sits on the *third* physical line of the entity.
    scene = TRIANGLE + "# mgfe: ignore[MG201]\nf a \\\n  b \\\n  zz\nf a b yy\n"
    root = tree({"s.mgf": scene})
    assert found(lint, root) == [(12, "MG201")]


def test_ignore_only_silences_the_named_codes(tree, lint):
    root = tree({"s.mgf": TRIANGLE + "# mgfe: ignore[MG202]\nf a b zz\n"})
    assert (9, "MG201") in found(lint, root)


def test_ignore_accepts_prefixes_and_lists(tree, lint):
    root = tree({"s.mgf": TRIANGLE + "# mgfe: ignore[MG2]\nf a b zz\n"
                 "# mgfe: ignore[MG102, MG201] reason: legacy\nf a yy c\n"})  # fmt: skip
    assert found(lint, root) == [(10, "MG801")]  # MG102 silenced nothing


def test_ignore_must_directly_precede_the_entity(tree, lint):
    root = tree({"s.mgf": TRIANGLE + "# mgfe: ignore[MG201]\n\nf a b zz\n"})
    got = found(lint, root)
    assert (10, "MG201") in got and (8, "MG801") in got


def test_stacked_suppressions(tree, lint):
    # `v _x =`, never used: reserved name (MG209) and unused definition (MG211) on one entity.
    scene = TRIANGLE + "v _x =\n  p 0 0 0\n"
    root = tree({"s.mgf": scene})
    assert {c for _, c in found(lint, root)} == {"MG209", "MG211"}
    stacked = scene.replace("v _x", "# mgfe: ignore[MG209]\n# mgfe: ignore[MG211]\nv _x")
    (root / "s.mgf").write_text(stacked)
    assert found(lint, root) == []


def test_ignore_file(tree, lint):
    scene = "f a b zz\n" + TRIANGLE + "# mgfe: ignore-file[MG201]\nf a b yy\n"
    root = tree({"s.mgf": scene})
    assert found(lint, root) == []


def test_unused_suppression_is_reported_and_fixable(tree, lint):
    scene = "# mgfe: ignore-file[MG3]\n" + TRIANGLE + "# mgfe: ignore[MG201, MG102]\nf a b zz\n"
    root = tree({"s.mgf": scene})
    r = lint("--format", "json", "s.mgf", cwd=root)
    unused = [d for d in r.json()["diagnostics"] if d["code"] == "MG801"]
    assert [(d["line"], d["column"]) for d in unused] == [(1, 21), (9, 23)]
    assert all(d["fix"]["safe"] for d in unused)
    fixed = lint("--fix", "s.mgf", cwd=root)
    assert fixed.code == 0
    text = (root / "s.mgf").read_text()
    assert text == TRIANGLE + "# mgfe: ignore[MG201]\nf a b zz\n"


def test_unused_check_skips_rules_that_did_not_run(tree, lint):
    scene = TRIANGLE + "# mgfe: ignore[MG211]\nm paint =\n# mgfe: ignore[MG611]\nf a b c\n"
    root = tree({"mgfe.toml": 'ignore = ["MG211"]\n', "s.mgf": scene})
    assert found(lint, root, "--no-geometry") == []


def test_unknown_and_malformed_suppressions(tree, lint):
    scene = "# mgfe: ignore[MG999]\n# mgfe: ignore MG201\n# mgfe: ignore[]\n# mgfe: fmt: off\n"
    root = tree({"s.mgf": scene + TRIANGLE})
    assert found(lint, root) == [(1, "MG802"), (2, "MG803"), (3, "MG803")]


def test_suppression_rules_can_be_silenced_file_wide(tree, lint):
    root = tree({"s.mgf": "# mgfe: ignore-file[MG801]\n# mgfe: ignore[MG201]\n" + TRIANGLE})
    assert found(lint, root) == []


def test_suppressions_in_an_included_file(tree, lint):
    root = tree({
        "s.mgf": TRIANGLE + "i part.mgf\n",
        "part.mgf": "# mgfe: ignore[MG201]\nf a b zz\nf a b yy\n",
    })  # fmt: skip
    r = lint("--format", "json", "s.mgf", cwd=root)
    got = [(d["file"], d["line"], d["code"]) for d in r.json()["diagnostics"]]
    assert ("part.mgf", 3, "MG201") in got and ("part.mgf", 2, "MG201") not in got
