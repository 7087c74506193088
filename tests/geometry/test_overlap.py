"""The checker and geometry never describe one problem on one entity twice.

The checker runs its own analytic checks and hands geometry only the primitives that passed
them; geometry leaves out of the lint path the face findings the checker makes itself. The
table below pairs each checker code with the geometry codes that describe the same problem.
"""

from __future__ import annotations

import random
from pathlib import Path

import pytest
from synth import synthetic_scene

from mgfe_lsp.diagnostics import Diagnostic, Severity
from mgfe_lsp.geometry import ConfirmCache, check_primitives
from mgfe_lsp.lint.catalogue import geometry_codes
from mgfe_lsp.semantics.checker import CheckResult, check_files, check_text

ROOT = Path(__file__).resolve().parents[2]
CORPUS = ROOT / "corpus"
REAL = CORPUS / "real"

#: checker code -> geometry codes that describe the same problem.
OVERLAP: dict[str, frozenset[str]] = {
    # prism base of zero area, sizes mgflib rounds to zero (FTINY); the other degenerate
    # primitives are reported under MG317 itself by both (see `mgfe_lsp.rules.RETIRED`)
    "MG317": frozenset({"MG609", "MG613"}),
    "MG320": frozenset({"MG609", "MG612"}),  # < 3 distinct vertices, repeats, zero area
    "MG321": frozenset({"MG611"}),  # non-planar face
}
GEOMETRY = geometry_codes()


def _files(folder: Path, pattern: str = "*.mgf*") -> list[Path]:
    return sorted(p for p in folder.rglob(pattern) if p.suffix in (".mgf", ".mgfe"))


def _overlaps(a: Diagnostic, b: Diagnostic) -> bool:
    if a.path != b.path:
        return False
    if a.start == a.end or b.start == b.end:
        return a.start <= b.end and b.start <= a.end
    return a.start < b.end and b.start < a.end


def duplicates(result: CheckResult, geo: list[Diagnostic]) -> list[tuple[str, str, int]]:
    """(first code, second code, offset) of every pair describing one problem twice."""
    found = []
    for g in geo:
        for c in result.diagnostics:
            if (g.code == c.code or g.code in OVERLAP.get(c.code, ())) and _overlaps(c, g):
                found.append((c.code, g.code, g.start))
    for i, a in enumerate(geo):
        for b in geo[i + 1 :]:
            if a.code == b.code and (a.path, a.start, a.end) == (b.path, b.start, b.end):
                found.append((a.code, b.code, a.start))
    return found


def run(paths: list[Path]) -> tuple[CheckResult, list[Diagnostic]]:
    result = check_files([str(p) for p in paths])
    return result, check_primitives(result.primitives, cache=ConfirmCache())


def test_overlap_table_names_real_rules():
    from mgfe_lsp.diagnostics import RULES

    for checker_code, geo in OVERLAP.items():
        assert checker_code in RULES and checker_code not in GEOMETRY
        assert geo <= GEOMETRY


@pytest.mark.parametrize(
    "path", _files(CORPUS / "valid") + _files(CORPUS / "invalid"), ids=lambda p: p.name
)
def test_corpus_has_no_duplicate_findings(path: Path):
    result, geo = run([path])
    assert duplicates(result, geo) == []
    if "valid" in path.relative_to(CORPUS).parts[:1]:
        bad = [d for d in geo if d.effective_severity >= Severity.WARNING]
        assert bad == [], [(d.code, d.message) for d in bad]


def test_valid_corpus_together_has_no_geometry_warnings():
    result, geo = run(_files(CORPUS / "valid"))
    assert result.primitives, "the valid corpus has geometry"
    assert duplicates(result, geo) == []
    assert [d for d in geo if d.effective_severity >= Severity.WARNING] == []


@pytest.mark.parametrize("path", _files(REAL), ids=lambda p: p.name)
def test_real_files_have_no_duplicate_findings(path: Path):
    result, geo = run([path])
    assert result.primitives
    assert duplicates(result, geo) == []


HEAD = "v a =\n\tp 0 0 0\nv b =\n\tp 1 0 0\nv c =\n\tp 1 1 0\nv n =\n\tp 0 0 0\n\tn 0 0 1\n"

# (scene body, the checker code it must raise): each row of the table, exercised.
CASES = {
    "non-planar face": ("v d =\n\tp 0 1 0.3\nf a b c d\n", "MG321"),
    "non-planar face in an array": (
        "xf -a 3 -t 2 0 0\nv d =\n\tp 0 1 0.3\nf a b c d\nxf\n",
        "MG321",
    ),
    "face repeat": ("f a b b c\n", "MG320"),
    "collinear face": ("v d =\n\tp 2 0 0\nf a b d\n", "MG320"),
    "sphere radius 0": ("sph a 0\n", "MG317"),
    "sphere below FTINY": ("sph a 1e-7\n", "MG317"),
    "cone coincident": ("cone a 1 a 0.5\n", "MG317"),
    "cone opposite radii": ("cone a 1 b -1\n", "MG317"),
    "torus radii": ("torus n 2 1\n", "MG317"),
    "ring radii": ("ring n 1 1\n", "MG317"),
    "ring no normal": ("ring a 0 1\n", "MG318"),
    "prism collinear": ("v d =\n\tp 2 0 0\nprism a b d 1\n", "MG317"),
}


@pytest.mark.parametrize("name", list(CASES))
def test_each_overlap_row_reports_once(name: str):
    body, code = CASES[name]
    ext = "mgfe" if "rectprism" in body else "mgf"
    result = check_text(HEAD + body, f"scene.{ext}")
    geo = check_primitives(result.primitives, cache=ConfirmCache())
    assert code in {d.code for d in result.diagnostics}
    assert duplicates(result, geo) == []
    assert not {d.code for d in geo} & (OVERLAP.get(code, frozenset()) | {code})


def test_rectprism_corners_report_once():
    body = "v d =\n\tp 1 1 1\nrectprism d a\n"
    result = check_text(HEAD + body, "scene.mgfe")
    geo = check_primitives(result.primitives, cache=ConfirmCache())
    assert "MG513" in {d.code for d in result.diagnostics}
    assert duplicates(result, geo) == []


def test_geometry_keeps_what_the_checker_lacks():
    # An asymmetric bow-tie: non-zero Newell area, planar, distinct vertices. The checker
    # passes it; only geometry sees the crossing edges.
    # a (0,0) -> c (2,0) -> d (0,1) -> e (1,1): the edges c-d and e-a cross at (2/3, 2/3).
    # In a 3-instance array it is still one finding: one entity, one range.
    body = "v d =\n\tp 0 1 0\nv e =\n\tp 1 1 0\nxf -a 3 -t 0 0 2\nf a c d e\nxf\nf a b e\n"
    text = HEAD.replace("p 1 1 0", "p 2 0 0") + body
    result = check_text(text, "scene.mgf")
    assert len(result.primitives) == 4
    geo = check_primitives(result.primitives, cache=ConfirmCache())
    codes = [d.code for d in geo]
    assert codes.count("MG610") == 1, [(d.code, d.message) for d in geo]
    assert duplicates(result, geo) == []


def _warped_quads(count: int, seed: int = 3) -> str:
    """Unit quads with a random height at every corner: most are not planar."""
    rng = random.Random(seed)
    out = []
    for q in range(count):
        x, y = rng.uniform(-50, 50), rng.uniform(-50, 50)
        for k, (dx, dy) in enumerate(((0, 0), (1, 0), (1, 1), (0, 1))):
            out.append(f"v q{q}.{k} =\n\tp {x + dx:.4f} {y + dy:.4f} {rng.uniform(0, 3):.3f}")
        out.append(f"f q{q}.0 q{q}.1 q{q}.2 q{q}.3")
    return "\n".join(out) + "\n"


def test_warped_quads_report_once():
    result = check_text(_warped_quads(500), "warped.mgf")
    geo = check_primitives(result.primitives, cache=ConfirmCache())
    assert "MG321" in {d.code for d in result.diagnostics}
    assert duplicates(result, geo) == []
    assert "MG611" not in {d.code for d in geo}


def test_synthetic_bench_scene_reports_once():
    result = check_text(synthetic_scene(3000), "synth.mgf")
    geo = check_primitives(result.primitives, cache=ConfirmCache())
    assert result.primitives
    assert duplicates(result, geo) == []


def test_unchecked_primitives_keep_the_full_analysis():
    # Hand-built primitives (checked=False) still get planarity: the table only applies to
    # what the checker has seen.
    result = check_text(HEAD + "v d =\n\tp 0 1 0.3\nf a b c d\n", "scene.mgf")
    full = check_primitives(result.primitives, cache=ConfirmCache(), checked=False)
    assert "MG611" in {d.code for d in full}
