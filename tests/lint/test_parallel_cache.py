"""--jobs and the cache: identical, sorted output whatever the path taken."""

from __future__ import annotations

import shutil

from lintkit import CORPUS, TRIANGLE


def _corpus(tmp_path):
    copy = tmp_path / "corpus"
    shutil.copytree(CORPUS, copy)
    return copy


def test_jobs_and_cache_give_identical_output(tmp_path, lint):
    root = _corpus(tmp_path)
    cache = str(tmp_path / "cache")
    plain = lint("--format", "json", ".", cwd=root)
    two = lint("--format", "json", "--jobs", "2", ".", cwd=root)
    cold = lint("--format", "json", "--cache-dir", cache, ".", cwd=root, cache=True)
    warm = lint("--format", "json", "--cache-dir", cache, "--jobs", "2", ".", cwd=root,
                cache=True)  # fmt: skip
    assert plain.json()["diagnostics"], "the corpus has findings"
    assert plain.out == two.out == cold.out == warm.out
    assert plain.code == two.code == warm.code == 1
    full = lint(".", cwd=root)
    assert lint("--jobs", "3", ".", cwd=root).out == full.out
    diags = plain.json()["diagnostics"]
    keys = [(d["file"], d["line"], d["column"]) for d in diags]
    assert keys == sorted(keys)


def test_warm_run_uses_the_cache(tmp_path, lint, monkeypatch):
    from mgfe_lsp.lint import runner

    root = _corpus(tmp_path)
    cache = str(tmp_path / "cache")
    lint("--cache-dir", cache, ".", cwd=root, cache=True)
    calls = []
    real = runner.lint_component
    monkeypatch.setattr(runner, "lint_component", lambda *a, **k: calls.append(a) or real(*a, **k))
    lint("--cache-dir", cache, ".", cwd=root, cache=True)
    assert calls == []


def test_cache_sees_changes_in_included_files(tree, lint):
    root = tree({"top.mgf": TRIANGLE.replace("f a b c\n", "") + "i part.mgf\n",
                 "part.mgf": "f a b c\n"})  # fmt: skip
    args = ("--format", "concise", "-q", "top.mgf")
    assert lint(*args, cwd=root, cache=True).out == ""
    (root / "part.mgf").write_text("f a b zz\n")
    assert "part.mgf:1:7: MG201" in lint(*args, cwd=root, cache=True).out
    assert (root / ".mgfe_cache").is_dir()


def test_cache_sees_files_that_appear(tree, lint):
    root = tree({"top.mgf": "i later.mgf\n"})
    args = ("--format", "concise", "-q", "top.mgf")
    assert "MG401" in lint(*args, cwd=root, cache=True).out
    (root / "later.mgf").write_text("# now here\n")
    assert lint(*args, cwd=root, cache=True).out == ""


def test_cache_sees_configuration_changes(tree, lint):
    root = tree({"mgfe.toml": "", "s.mgf": "f a b zz\n"})
    args = ("--format", "concise", "-q", "s.mgf")
    assert "MG201" in lint(*args, cwd=root, cache=True).out
    (root / "mgfe.toml").write_text('ignore = ["MG201"]\n')
    assert lint(*args, cwd=root, cache=True).out == ""
    assert (root / ".mgfe_cache").is_dir()  # next to the configuration


def test_no_cache_writes_nothing(tree, lint):
    root = tree({"s.mgf": TRIANGLE})
    lint("s.mgf", cwd=root)  # the fixture passes --no-cache
    assert not (root / ".mgfe_cache").exists()


def test_cache_sees_changes_in_ies_files(tmp_path, lint):
    for name in ("luminaire.mgf", "lum.ies"):
        shutil.copy(CORPUS / "valid" / name, tmp_path / name)
    args = ("--format", "concise", "-q", "--select", "MG4", "luminaire.mgf")
    assert lint(*args, cwd=tmp_path, cache=True).out == ""
    (tmp_path / "lum.ies").write_text("not an IES file\n")
    assert lint(*args, cwd=tmp_path, cache=True).out != ""
