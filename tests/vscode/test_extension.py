"""The extension's own logic (node:test), its grammars (vscode-tmgrammar-test and the whole
corpus through vscode-textmate) and the generated files being current. No VS Code needed."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))
import harness  # noqa: E402

if shutil.which("node") is None and not harness.REQUIRED:
    pytest.skip("needs node", allow_module_level=True)

EXT = harness.EXT


@pytest.fixture(scope="module")
def node_modules() -> None:
    harness.install_node_modules()


def run(argv: list[str]) -> subprocess.CompletedProcess[str]:
    return subprocess.run(argv, cwd=EXT, capture_output=True, text=True, timeout=300, check=False)


def test_generated_grammar_and_snippets_are_current() -> None:
    p = run([sys.executable, "scripts/generate.py", "--check"])
    assert p.returncode == 0, p.stdout + p.stderr


def test_unit_tests(node_modules: None) -> None:
    p = run(["npm", "run", "-s", "test:unit"])
    assert p.returncode == 0, p.stdout[-4000:] + p.stderr[-2000:]
    assert "# fail 0" in p.stdout and "# pass " in p.stdout


def test_grammar_assertions(node_modules: None) -> None:
    p = run(["npm", "run", "-s", "test:grammar"])
    assert p.returncode == 0, p.stdout[-4000:] + p.stderr[-2000:]
    assert p.stdout.count("run successfuly") == len(list((EXT / "test" / "grammar").glob("*.mgf*")))


def tokenize(paths: list[Path]) -> list[dict]:
    p = run(["node", "test/grammar/tokenize.js", *map(str, paths)])
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout)


def test_every_corpus_scene_tokenizes_as_the_checker_reads_it(node_modules: None) -> None:
    """Valid scenes: no invalid token, every entity's first word a keyword of its dialect;
    each line that continues a logical line stays inside that entity."""
    valid = harness.CORPUS / "valid"
    scenes = sorted(p for p in valid.rglob("*") if p.suffix in (".mgf", ".mgfe"))
    assert len(scenes) >= 10
    keyword_scopes = ("storage.type.", "keyword.", "support.function.")
    checked = 0
    for f in tokenize(scenes):
        continued = False
        for line in f["lines"]:
            scopes = [s for t in line["tokens"] for s in t["scopes"]]
            assert not any(s.startswith("invalid.") for s in scopes), (f["file"], line)
            toks = line["tokens"]
            if toks:
                first = toks[0]["scopes"]
                if continued:  # still the entity (or comment) the previous line began
                    assert first[0].startswith(("meta.", "comment.")), (f["file"], line)
                elif not any(s.startswith("comment.") for s in first):
                    assert first[-1].startswith(keyword_scopes), (f["file"], line)
                    checked += 1
            continued = line["text"].endswith("\\")
    assert checked > 500


def test_invalid_corpus_keywords_are_marked() -> None:
    inv = harness.CORPUS / "invalid"
    names = ("unknown_keyword.mgf", "mgfe_entity_in_mgf.mgf", "continuation_trailing_space.mgf")
    by_name = {Path(f["file"]).name: f for f in tokenize([inv / n for n in names])}
    for name, scope in (
        ("unknown_keyword.mgf", "invalid.illegal.unknown-entity.mgf"),
        ("mgfe_entity_in_mgf.mgf", "invalid.illegal.unknown-entity.mgf"),
        ("continuation_trailing_space.mgf", "invalid.illegal.continuation-trailing-space.mgf"),
    ):
        scopes = {s for line in by_name[name]["lines"] for t in line["tokens"] for s in t["scopes"]}
        assert scope in scopes, name
