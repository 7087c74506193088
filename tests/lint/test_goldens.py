"""Golden JSON reports for every corpus scene (tests/lint/goldens mirrors corpus/).

Regenerate with `python -m pytest tests/lint --update-goldens` and review the diff.
"""

from __future__ import annotations

import json

import pytest
from lintkit import CORPUS, GOLDENS, REPO

SCENES = sorted(
    p.relative_to(CORPUS).as_posix()
    for p in CORPUS.rglob("*")
    if p.suffix in (".mgf", ".mgfe") and p.is_file()
)


def _report(lint, rel: str) -> dict:
    r = lint("--isolated", "--format", "json", "--exit-zero", f"corpus/{rel}", cwd=REPO)
    assert r.code == 0, r.err
    return r.json()


@pytest.mark.parametrize("rel", SCENES)
def test_golden(rel, lint, update_goldens):
    report = _report(lint, rel)
    golden = GOLDENS / f"{rel}.json"
    text = json.dumps(report, indent=2, ensure_ascii=False) + "\n"
    if update_goldens:
        golden.parent.mkdir(parents=True, exist_ok=True)
        golden.write_text(text, encoding="utf-8")
    assert golden.is_file(), f"no golden for {rel}: run pytest tests/lint --update-goldens"
    assert json.loads(golden.read_text(encoding="utf-8")) == report


@pytest.mark.parametrize("rel", [s for s in SCENES if s.startswith("valid/")])
def test_valid_scenes_have_no_error_or_warning(rel, lint):
    report = _report(lint, rel)
    bad = [d for d in report["diagnostics"] if d["severity"] in ("error", "warning")]
    assert not bad, [f"{d['file']}:{d['line']}: {d['code']} {d['message']}" for d in bad]


@pytest.mark.parametrize("rel", [s for s in SCENES if s.startswith("invalid/")
                                 and "/" not in s[len("invalid/"):]])  # fmt: skip
def test_invalid_scenes_have_a_finding(rel, lint):
    # Some are hint-level on purpose (`cone` with equal radii: "use `cyl`").
    assert _report(lint, rel)["diagnostics"]


def test_no_orphan_goldens():
    expected = {f"{s}.json" for s in SCENES}
    present = {p.relative_to(GOLDENS).as_posix() for p in GOLDENS.rglob("*.json")}
    assert present <= expected, sorted(present - expected)
