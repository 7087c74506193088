"""Differential test: our accept/reject verdict against Radiance's own `mgf2rad` (pyradiance).

Runs on every verdict case and every `.mgf` file of both corpora. Every difference is either a
bug or one of the deliberate, spec-based differences documented here (docs/differential.md
gives the prose). "Reject" for us means at least one error-severity diagnostic.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest
from oracle import REPO_ROOT, mgf2rad_verdict, radiance_bin, verdict_cases

from mgfe_lsp.diagnostics import Severity
from mgfe_lsp.semantics.checker import check_files

if radiance_bin("mgf2rad") is None:
    pytest.skip("pyradiance (Radiance's mgf2rad) is not installed", allow_module_level=True)

#: Error codes we report on input that mgf2rad accepts, and why (the spec or a clear error
#: where mgflib crashes, hangs or silently loses data). The severity policy (docs/rules.md)
#: keeps this list short: what readers skip (unknown entities, `#text`, a bare `0 0 0`, MGFE
#: entities in an MGF file) is a warning, not an error.
DELIBERATE: dict[str, str] = {
    "MG105": "`-a` counts must be integers (the spec); mgflib reads them with atoi",
    "MG104": "`xf -a` without a count crashes mgflib",
    "MG106": "illegal names",
    "MG112": "a NUL byte silently truncates the line in mgflib",
    "MG201": "references broken by a truncated or swallowed line",
    "MG205": "a close made unmatched by an earlier broken line",
    "MG208": "self-template of an undefined name (uninitialised in mgflib)",
    "MG302": "`-a N` needs a positive integer (the spec)",
    "MG317": "degenerate primitives mgf2rad writes without checking (mgflib rejects them)",
    "MG402": "absolute include paths (the spec forbids them)",
    "MG403": "an unbalanced include (mgflib hangs)",
    "MG404": "include cycles (mgflib crashes)",
    "MG303": "more than 8 array dimensions",
}
#: Inputs mgf2rad rejects that we accept, and why.
ACCEPTED_BY_US: dict[str, str] = {
    "cspec 550 560 1 0": "mgflib's ȳ pairing bug rejects a valid spectrum (we warn, MG314)",
    "crlf_continuation.mgf": "we join `\\` + CRLF as the spec says (mgflib does not; we warn, "
    "MG703)",
}


def _our_errors(path: Path) -> set[str]:
    r = check_files([path])
    return {d.code for d in r.diagnostics if d.effective_severity >= Severity.ERROR}


def _compare(label: str, path: Path) -> str | None:
    theirs = mgf2rad_verdict(path)
    ours = _our_errors(path)
    if not theirs.ok and not ours:
        if label in ACCEPTED_BY_US:
            return None
        return f"{label}: mgf2rad rejects ({theirs.stderr.strip()[:120]}) but we report no error"
    if theirs.ok and ours:
        undocumented = ours - set(DELIBERATE)
        if undocumented:
            return f"{label}: mgf2rad accepts but we report {sorted(undocumented)}"
    return None


def _corpus_files() -> list[Path]:
    # corpus/real holds the published scenes
    return sorted((REPO_ROOT / "corpus").rglob("*.mgf"))


def test_corpus_files_agree_with_mgf2rad() -> None:
    files = [f for f in _corpus_files() if "inc" not in f.parent.name]
    with ThreadPoolExecutor(2) as pool:
        problems = [p for p in pool.map(lambda f: _compare(f.name, f), files) if p]
    assert not problems, "\n".join(problems)


def test_verdict_cases_agree_with_mgf2rad(tmp_path: Path) -> None:
    jobs = []
    for i, (case, _code, text) in enumerate(verdict_cases()):
        d = tmp_path / f"c{i}"
        d.mkdir()
        (d / "case.mgf").write_text(text)
        jobs.append((case, d / "case.mgf"))
    with ThreadPoolExecutor(2) as pool:
        problems = [p for p in pool.map(lambda j: _compare(*j), jobs) if p]
    assert not problems, "\n".join(problems)


def test_documented_differences_are_real(tmp_path: Path) -> None:
    """Each entry of ACCEPTED_BY_US still is a difference (or it should be removed)."""
    cases = {c: t for c, _k, t in verdict_cases()}
    files = {f.name: f for f in _corpus_files()}
    for label in ACCEPTED_BY_US:
        if label in files:
            path = files[label]
        elif label in cases:
            path = tmp_path / "case.mgf"
            path.write_text(cases[label])
        else:
            continue
        assert not mgf2rad_verdict(path).ok and not _our_errors(path), label


def test_published_scenes_mgf2rad_converts_get_no_error(capsys: pytest.CaptureFixture[str]) -> None:
    """The severity policy on real files: what Radiance reads without error, the default lint
    (checker and geometry) does not call an error."""
    import json

    from mgfe_lsp.lint.cli import main as lint

    real = sorted((REPO_ROOT / "corpus" / "real").glob("*.mgf"))
    converted = [f for f in real if mgf2rad_verdict(f).ok]
    assert len(converted) >= 4, "the published scenes convert"
    for f in converted:
        capsys.readouterr()
        assert lint(["--isolated", "--no-cache", "--format", "json", str(f)]) == 0
        report = json.loads(capsys.readouterr().out)
        errors = [d for d in report["diagnostics"] if d["severity"] == "error"]
        assert not errors, (f.name, errors)
