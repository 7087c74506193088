"""Every bound has a diagnostic: huge arrays, numbers, includes, files, lines, grids.

The issue's rows D1, D2, D4, D6, D7 and D10 as regression tests. Memory is bounded with
`RLIMIT_AS` in a child process (a regression fails with MemoryError instead of swapping),
never with timings.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mgfe_lsp.fmt import FormatError, format_text
from mgfe_lsp.semantics import checker
from mgfe_lsp.semantics.checker import check_files, check_text
from mgfe_lsp.syntax.parser import parse

REPO = Path(__file__).resolve().parents[2]
VERTS = "v a =\n\tp 0 0 0\nv b =\n\tp 0 0 1\n"
HINTS = {"MG211"}  # an unused definition, beside the point here
needs_rlimit = pytest.mark.skipif(not hasattr(os, "fork"), reason="needs resource limits")


def lint(args: list[str], cwd: Path, *, memory_mb: int | None = None, stdin: str | None = None,
         timeout: float = 120) -> subprocess.CompletedProcess[str]:  # fmt: skip
    """mgfe-lint as a process, optionally under an address-space limit."""
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    env.pop("CI", None)
    pre = None
    if memory_mb is not None:
        import resource

        limit = memory_mb * 1024 * 1024

        def pre() -> None:
            resource.setrlimit(resource.RLIMIT_AS, (limit, limit))

    return subprocess.run(
        [sys.executable, "-m", "mgfe_lsp.lint.cli", "--no-cache", *args], cwd=cwd, env=env,
        capture_output=True, text=True, timeout=timeout, preexec_fn=pre, input=stdin,
    )  # fmt: skip


def codes(text: str, path: str = "/scene/bounds/s.mgf") -> list[str]:
    return [d.code for d in check_text(text, path).diagnostics if d.code not in HINTS]


@needs_rlimit
def test_d11_a_million_vertices_in_bounded_memory(tmp_path: Path) -> None:
    """D11: a million vertex definitions (24 MB), each an unused-definition hint, lint within a
    2 GB address space. It was MemoryError: every finding carried an empty dict and two empty
    lists of its own, and every definition kept the word list of its whole line."""
    scene = tmp_path / "million.mgf"
    with scene.open("w") as f:
        for i in range(1_000_000):
            f.write(f"v v{i} =\n\tp {i % 97} {i % 89}.5 {i % 83}\n")
    r = lint([scene.name], tmp_path, memory_mb=2048, timeout=900)
    assert r.returncode == 0, r.stderr[-2000:]
    assert "1000000 hints not shown" in r.stdout


# ------------------------------------------------------------------ arrays (D1, D2, D10)


def test_d1_array_count_beyond_any_int_is_counted_not_allocated() -> None:
    cs = codes("xf -a 1000000000000000000000 -t 1 0 0\n" + VERTS + "sph a 1\nxf\n")
    assert cs == ["MG305"]


@needs_rlimit
@pytest.mark.parametrize("count", ["100000000", "1000000000000000000000"])
def test_d1_d2_huge_array_in_bounded_memory(tmp_path: Path, count: str) -> None:
    (tmp_path / "s.mgf").write_text(f"xf -a {count} -t 1 0 0\n{VERTS}sph a 1\nxf\n")
    p = lint(["--format", "json", "s.mgf"], tmp_path, memory_mb=1500)
    assert p.returncode == 1, p.stderr  # a finding, not a crash (2) or MemoryError
    found = [d for d in json.loads(p.stdout)["diagnostics"] if d["code"] not in HINTS]
    assert [d["code"] for d in found] == ["MG305"]
    assert count in found[0]["message"] and "first 10000" in found[0]["message"]


def test_d10_array_copies_share_one_budget() -> None:
    text = VERTS + "xf -a 50 -a 50 -a 50 -t 1 0 0 -a 50\n"
    text += "cyl a 0.5 b\ncyl a 0.4 b\ncone a 0.3 b 0.1\nsph a 0.5\nxf\n"
    assert len(text) < 2048
    r = check_text(text, "/scene/bounds/d10.mgf")
    msgs = [d.message for d in r.diagnostics if d.code == "MG305"]
    assert any("6250000 instances" in m for m in msgs)
    assert any("more than 10,000 primitives" in m for m in msgs)
    # One copy budget for the scene: geometry gets at most that many primitives (plus one
    # first instance per later primitive), whatever the arrays multiply to.
    assert len(r.primitives) <= checker.MAX_ARRAY_PRIMITIVES + 4


def test_nested_arrays_count_before_expanding() -> None:
    text = VERTS + "xf -a 200\nxf -a 200\nsph a 1\nxf\nxf\n"
    r = check_text(text, "/scene/bounds/n.mgf")
    assert any("40000 instances" in d.message for d in r.diagnostics if d.code == "MG305")
    assert len(r.primitives) <= checker.MAX_INSTANCES


SLOW_ARRAY = """o ob0
o
curve
torus a -2 9.863262
xf
v ve0 =
\tp -1 0.801 1
xf -s 0.371 -s 4 -a 100000000
sph ve0 -5
sph ve0 -3
cyl ve0 0 ve0
sph ve0 -1e300
channel v0 XRotate zz zz a
xf
"""


@pytest.mark.parametrize("xf", ["xf -s 0.371 -s 4 -a 100000000", "xf -s 1.0001 -a 100000000"])
def test_triangle_budget_search_is_counted_not_tessellated(
    xf: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    """170 bytes of arrays make 10,000 spheres that need 30 million triangles: the search
    for the coarser tolerance must cost a fixed number of passes over the primitives, not one
    per step (it took 43 before), whether the instances are alike or all of different size."""
    from mgfe_lsp.geometry import plan as planning
    from mgfe_lsp.geometry.pipeline import check_primitives

    text = SLOW_ARRAY.replace("xf -s 0.371 -s 4 -a 100000000", xf)
    r = check_text(text, "/scene/bounds/slow.mgfe")
    calls = 0
    scalar = planning.choose_segments

    def counted(*args: object, **kw: object) -> object:
        nonlocal calls
        calls += 1
        return scalar(*args, **kw)  # type: ignore[arg-type]

    monkeypatch.setattr(planning, "choose_segments", counted)
    found = [d.message for d in check_primitives(r.primitives) if d.code == "MG642"]
    assert len(r.primitives) > 10_000
    assert found and "needs 30,24" in found[0] and "scaled by 19.3" in found[0]
    assert calls <= 2 * len(r.primitives)  # the plan at the tolerance, and the coarse one


def test_budget_counts_match_the_shapes_one_by_one() -> None:
    """The array form of the budget search counts what `choose_segments` and
    `predicted_triangles` count for each shape, over radii, tolerances and clamps."""
    import random

    from mgfe_lsp.geometry import plan as planning
    from mgfe_lsp.geometry.checks import analyse
    from mgfe_lsp.geometry.tessellate import predicted_triangles
    from mgfe_lsp.geometry.tolerance import Tolerance

    rng = random.Random(5)
    lines = [VERTS.replace("p 0 0 1", "p 0 0 1\n\tn 0 0 1") + "v c =\n\tp 1 1 1"]
    for _ in range(60):
        r = f"{rng.choice([-1, 1]) * 10 ** rng.uniform(-4, 4):.6g}"
        lines.append(rng.choice([f"sph a {r}", f"cyl a {r} b", f"cone a {r} b 0",
                                 f"ring b 0 {abs(float(r))}", f"torus b {abs(float(r))} "
                                 f"{abs(float(r)) * 3}", f"torus b 0 {abs(float(r))}",
                                 "rectprism a c"]))  # fmt: skip
    prims = check_text("\n".join(lines) + "\n", "/scene/bounds/mix.mgfe").primitives
    shapes = [s for s in (analyse(p, None)[0] for p in prims) if s is not None]
    assert {s.kind for s in shapes} == {"sph", "cone", "ring", "torus", "box"}
    eps = [10 ** rng.uniform(-6, 2) for _ in shapes]
    for tol in (Tolerance.relative(), Tolerance.relative(n_min=3, n_max=64)):
        counts = planning._Counts(shapes, eps, tol)
        for factor in (1e-3, 1.0, 7.5, 1e4, 2.0**300):
            one_by_one = sum(
                predicted_triangles(s, planning.choose_segments(s, e * factor, tol)[0])
                for s, e in zip(shapes, eps, strict=True)
            )
            assert counts.total(factor) == one_by_one, (tol, factor)


# ------------------------------------------------------------------ numbers (D4)


@pytest.mark.parametrize(
    "line, word",
    [("sph a 1e300", "1e300"), ("sph a 1e309", "1e309"), ("cyl a -1e40 b", "-1e40"),
     ("xf -t 1e31 0 0\nxf", "1e31"), ("xf -rz 1e300\nxf", "1e300"),
     ("cct 1" + "0" * 40, "1" + "0" * 40)],
)  # fmt: skip
def test_d4_numbers_too_large_to_compute_with(line: str, word: str) -> None:
    r = check_text(VERTS + "c\n" + line + "\n", "/scene/bounds/d4.mgf")
    found = [d for d in r.diagnostics if d.code == "MG306"]
    assert len(found) == 1 and f"`{word}`" in found[0].message
    from mgfe_lsp.geometry.pipeline import check_primitives

    check_primitives(r.primitives)  # the tolerance stays finite: no ValueError


def test_d4_in_the_linter_with_geometry(tmp_path: Path) -> None:
    (tmp_path / "s.mgf").write_text(VERTS + "sph a 1e300\n")
    p = lint(["--format", "json", "s.mgf"], tmp_path)
    assert p.returncode == 1, p.stderr
    found = [d["code"] for d in json.loads(p.stdout)["diagnostics"]]
    assert [c for c in found if c not in HINTS] == ["MG306"]


@pytest.mark.parametrize(
    "xf, what",
    [("xf -i 5 -s 1e20", "overflows"), ("xf -i 10000000 -rz 1", "repeats above"),
     ("xf -s 1e20\nxf -s 1e20", "nested transforms overflow")],
)  # fmt: skip
def test_transform_overflow(xf: str, what: str) -> None:
    r = check_text(VERTS + xf + "\nsph a 1\n", "/scene/bounds/xf.mgf")
    found = [d.message for d in r.diagnostics if d.code == "MG306"]
    assert found and what in found[0]
    from mgfe_lsp.geometry.pipeline import check_primitives

    check_primitives(r.primitives)


@pytest.mark.parametrize("scale", ["1e-20", "1e20"])
def test_array_scale_underflow_is_a_finding_not_a_tolerance_error(scale: str) -> None:
    """Instance 17 of `xf -a 20 -s 1e-20` is scaled to 1e-340: the local tolerance (the world
    one divided by the scale) was infinite, and planning raised ValueError."""
    from mgfe_lsp.geometry.pipeline import check_primitives, mesh_scene

    r = check_text(VERTS + f"xf -a 20 -s {scale}\nsph a 1\nxf\n", "/scene/bounds/under.mgf")
    found = {d.code for d in r.diagnostics} | {d.code for d in check_primitives(r.primitives)}
    assert found & {"MG306", "MG603"}, found  # too large to compute with / precision lost
    mesh_scene(r.primitives)


@given(st.text(alphabet="0123456789eE+-. x\n\u0663", max_size=80), st.integers(1, 40))
@settings(max_examples=500, deadline=None)
def test_the_whole_file_scan_for_huge_numbers_agrees_with_the_pattern(
    text: str, chunk: int
) -> None:
    """The fast scan of a file (ASCII: an exponent, then 31 digits in a row, in chunks) finds
    a match exactly when the per-line pattern does (the Arabic-Indic digit is one too)."""
    saved = checker._CHUNK
    checker._CHUNK = chunk  # small chunks: runs that cross their boundaries
    try:
        assert checker._may_be_huge(text) == (checker._HUGE.search(text) is not None)
        long_run = "x" + "7" * 31 + "x"
        assert checker._may_be_huge(text + long_run)
    finally:
        checker._CHUNK = saved


def test_small_exponents_are_not_flagged() -> None:
    assert "MG306" not in codes(VERTS + "sph a 1e10\nxf -t 1e-300 2.5e29 0\nxf\n")


# ------------------------------------------------------------------ text (D6, D7)


@pytest.mark.parametrize(
    "text",
    ["# " + "x" * 4100 + "\ud800\n", "f " + "a " * 1100 + "\udfff\n", "v \ud800 =\n\tp 0 0 0\n",
     "\ud800" * 5000, "p 0 0 \\\r\ud800"],
)  # fmt: skip
def test_d6_parse_check_and_format_never_raise_on_lone_surrogates(text: str) -> None:
    r = parse(text)
    assert r.to_text() == text
    check_text(text, "/scene/bounds/d6.mgf")
    try:
        format_text(text)
    except FormatError:
        pass  # refused (syntax errors), which is an answer


def test_d7_json_is_valid_utf8_for_invalid_bytes(tmp_path: Path) -> None:
    (tmp_path / "s.mgf").write_bytes(b"v a\xea =\n\tp 0 0 0\n")
    p = subprocess.run(
        [sys.executable, "-m", "mgfe_lsp.lint.cli", "--no-cache", "--format", "json", "s.mgf"],
        cwd=tmp_path, capture_output=True, timeout=120,
        env={**os.environ, "PYTHONPATH": str(REPO)},
    )  # fmt: skip
    report = json.loads(p.stdout.decode("utf-8"))  # strict: raises on invalid UTF-8
    assert p.returncode == 1 and report["diagnostics"]


# ------------------------------------------------------------------ includes, files, lines


def test_include_count_is_bounded(tmp_path: Path) -> None:
    (tmp_path / "b.mgf").write_text("# nothing\n")
    (tmp_path / "a.mgf").write_text("i b.mgf\n" * (checker.MAX_INCLUDE_VISITS + 50))
    r = check_files([tmp_path / "a.mgf"], collect=False)
    found = [d.message for d in r.diagnostics if d.code == "MG405"]
    assert found == [f"more than {checker.MAX_INCLUDE_VISITS} includes from one file: the rest "
                     "are not followed"]  # fmt: skip


def test_include_depth_is_bounded(tmp_path: Path) -> None:
    n = checker.MAX_INCLUDE_DEPTH + 5
    for k in range(n):
        (tmp_path / f"f{k}.mgf").write_text(f"i f{k + 1}.mgf\n")
    (tmp_path / f"f{n}.mgf").write_text("# end\n")
    found = [d for d in check_files([tmp_path / "f0.mgf"]).diagnostics if d.code == "MG405"]
    assert found and "deeper than 32" in found[0].message


def test_line_and_word_limits_have_diagnostics() -> None:
    assert "MG701" in codes("f " + "abcdefgh " * 500 + "\n")
    assert "MG702" in codes(VERTS + "f " + "a b " * 520 + "\n")


def test_huge_grid_header_allocates_nothing(tmp_path: Path) -> None:
    (tmp_path / "fog.grd").write_text("100000 100000 100000\n0.5 0.5\n")
    text = "mpm fog =\n\tktgridfile fog.grd\n"
    r = check_text(text, str(tmp_path / "s.mgfe"))
    found = [d.message for d in r.diagnostics if d.code == "MG409"]
    assert found and "expected 1000000000000000 values" in found[0]


def test_cli_never_exits_2_on_input_files(tmp_path: Path) -> None:
    nasty = {
        "nul.mgf": b"v a =\n\tp 0 0 \x00 0\n",
        "bytes.mgf": b"v a =\n\tp 0 0 0\n" * 20 + bytes(range(128, 140)) + b"\n",
        "cr.mgf": b"v a =\r\tp 0 0 0\rsph a 1e400\r",
        "bom.mgfe": b"\xef\xbb\xbfxf -a 99999999999 -i 99999999\nxf\n",
        "deep.mgf": b"xf -t 1 0 0\n" * 3000,
        "long.mgf": b"f " + b"a" * 100_000 + b"\n",
    }
    for name, data in nasty.items():
        (tmp_path / name).write_bytes(data)
    p = lint(["--format", "json", *nasty], tmp_path)
    assert p.returncode in (0, 1), p.stderr
    assert "Traceback" not in p.stderr
