"""The Radiance oracle (mgf2rad from pyradiance) against mgflib's verdicts, and the example corpus.

The oracle is validated first (it must reproduce the TSV of mgflib verdicts, apart from the
documented places where mgf2rad's own handlers differ from mgflib's), and is then used to check
that the valid corpus loads and that the invalid corpus fails the way each file says it does.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from functools import cache
from pathlib import Path

import pytest
from oracle import (
    REPO_ROOT,
    VERDICTS_TSV,
    Verdict,
    expected_ok,
    mgf2rad_verdict,
    mgfilt_run,
    radiance_bin,
    verdict_cases,
)

CORPUS = REPO_ROOT / "corpus"
VALID = CORPUS / "valid"
INVALID = CORPUS / "invalid"
WORKERS = 2  # the machines have two cores

needs_radiance = pytest.mark.skipif(
    radiance_bin("mgf2rad") is None, reason="pyradiance (Radiance binaries) not installed"
)

# Cases where mgf2rad's verdict differs from mgflib's (the TSV), and why. mgf2rad writes Radiance
# spheres, cones and cylinders itself instead of using mgflib's tessellating fallbacks, so it skips
# their degeneracy checks; it adds its own material check; and pyradiance's Radiance build has the
# 2023 fix for self-templates. docs/corpus.md lists the same cases.
KNOWN_DISAGREEMENTS: dict[str, str] = {
    "sph a 0": "mgf2rad's own sphere handler does not reject radius 0",
    "cyl a 0 top": "mgf2rad's own cylinder handler does not reject radius 0",
    "cyl a 1 a": "mgf2rad's own cylinder handler does not reject coincident ends",
    "cone a 1 a 2": "mgf2rad's own cone handler does not reject coincident ends",
    "cone a 1e-7 top 0": "mgf2rad's own cone handler does not round tiny radii to zero",
    "v q = q": "newer mgflib (in pyradiance) treats `v q = q` with q undefined as EUNDEF",
    "m foo =\\nrd .6\\nrs .6 0\\nf a b c": "mgf2rad rejects rd+rs > 1 (MG_EBADMAT)",
    "m foo =\\nrd .3\\ntd .3\\nrs .3 0\\nts .3 0\\nf a b c": "mgf2rad rejects rd+td+rs+ts > 1",
}


def _outcome(v: Verdict) -> str:
    if v.timed_out:
        return "hangs"
    if v.crashed:
        return "crashes"
    return "accepts" if v.ok else "rejects"


# --------------------------------------------------------------------------- the oracle itself


@needs_radiance
@pytest.mark.parametrize("tool", ["mgf2rad", "mgfilt", "oconv", "rpict"])
def test_radiance_binaries_are_found(tool: str) -> None:
    exe = radiance_bin(tool)
    assert exe is not None and exe.is_file()
    assert exe.parent.name == "bin"


def test_radiance_bin_unknown_tool_is_none() -> None:
    assert radiance_bin("no-such-radiance-tool") is None


@cache
def _verdict_runs(tmp: str) -> dict[int, Verdict]:
    """Run mgf2rad on every verdict case once, two at a time."""
    cases = verdict_cases()
    folder = Path(tmp)

    def run(index: int) -> tuple[int, Verdict]:
        path = folder / f"case{index:03d}.mgf"
        path.write_bytes(cases[index][2].encode("utf-8"))
        return index, mgf2rad_verdict(path, timeout=10, isolate=False)

    with ThreadPoolExecutor(WORKERS) as pool:
        return dict(pool.map(run, range(len(cases))))


@pytest.fixture(scope="module")
def verdict_runs(tmp_path_factory: pytest.TempPathFactory) -> dict[int, Verdict]:
    if radiance_bin("mgf2rad") is None:
        pytest.skip("pyradiance (Radiance binaries) not installed")
    return _verdict_runs(str(tmp_path_factory.mktemp("verdicts")))


def _case_params() -> list[object]:
    return [
        pytest.param(i, case, code, id=f"{i:03d}:{case[:40]}")
        for i, (case, code, _text) in enumerate(verdict_cases())
    ]


def test_verdict_tsv_is_present() -> None:
    assert VERDICTS_TSV.is_file()
    cases = verdict_cases()
    assert len(cases) > 200
    for case, code, text in cases:
        assert text.endswith(case.replace("\\n", "\n").replace("\\t", "\t") + "\n")
        assert code == "0" or code.lstrip("-").isdigit()
    # the shared preamble defines the six vertices every case may use
    assert all(f"v {name} =\n" in cases[0][2] for name in ("a", "b", "c", "d", "nz", "top"))


@pytest.mark.parametrize(("index", "case", "code"), _case_params())
def test_mgf2rad_agrees_with_mgflib(
    verdict_runs: dict[int, Verdict], index: int, case: str, code: str
) -> None:
    verdict = verdict_runs[index]
    assert not verdict.timed_out, case
    agrees = verdict.ok == expected_ok(code)
    if case in KNOWN_DISAGREEMENTS:
        assert not agrees, f"documented disagreement no longer holds: {case!r}"
    else:
        assert agrees, f"{case!r}: mgflib code {code}, mgf2rad {verdict}"
    if code == "CRASH" or code.startswith("-"):
        assert verdict.crashed or not verdict.ok


# --------------------------------------------------------------------------- corpus helpers


def _logical_lines(path: Path) -> Iterator[tuple[int, list[str]]]:
    """(last physical line number, words) per entity; MGFE block comments are skipped."""
    text = path.read_bytes().decode("utf-8")
    in_block = False
    pending = ""
    for number, raw in enumerate(text.split("\n"), start=1):
        if raw.endswith("\\"):  # mgflib continues only on a backslash directly before LF
            pending += raw[:-1] + " "
            continue
        words = (pending + raw).split()
        pending = ""
        if path.suffix == ".mgfe" and words and words[0] in ("{", "}"):
            if (words[0] == "{") != in_block:  # `{` opens (no nesting), `}` closes
                in_block = not in_block
                yield number, words[:1]
            continue
        if in_block or not words or words[0] == "#":
            continue
        yield number, words


def _spectrum_locus() -> list[tuple[float, float]]:
    colour = pytest.importorskip("colour")
    cmfs = colour.MSDS_CMFS["CIE 1931 2 Degree Standard Observer"]
    xy = colour.XYZ_to_xy(cmfs[list(range(380, 701, 5))])
    return [(float(x), float(y)) for x, y in xy]  # the purple line closes the polygon


def _inside(point: tuple[float, float], polygon: list[tuple[float, float]]) -> bool:
    x, y = point
    inside = False
    for (x1, y1), (x2, y2) in zip(polygon, polygon[1:] + polygon[:1], strict=True):
        if (y1 > y) != (y2 > y) and x < x1 + (y - y1) * (x2 - x1) / (y2 - y1):
            inside = not inside
    return inside


def _read_grid(path: Path) -> tuple[tuple[int, int, int], list[float]]:
    """Grid file: `nx ny nz`, then nx*ny*nz floats (x fastest); `#` lines are comments."""
    words = [
        w
        for line in path.read_text().splitlines()
        if not line.lstrip().startswith("#")
        for w in line.split()
    ]
    nx, ny, nz = (int(w) for w in words[:3])
    return (nx, ny, nz), [float(w) for w in words[3:]]


NAMED = {"v", "c", "m", "o", "phf", "mpm", "cam", "pcurve", "curve", "cv", "pv"}
REFL = ("rd", "td", "rs", "ts")


def spec_problems(path: Path) -> list[str]:
    """Spec-only rules that mgflib does not enforce; an empty list means the file is clean."""
    problems: list[str] = []
    depth = {"xf": 0, "o": 0}
    materials: dict[str, dict[str, float]] = {}
    current: dict[str, float] = {}
    objects: set[str] = set()
    curves: dict[str, tuple[int, int, int]] = {}  # name -> (deg, knots, cvs)
    keys: dict[str, float] = {}
    section: str | None = None  # "curve" or "pcurve" while one is being defined
    name = ""
    block_open = 0
    cam: dict[str, list[float]] = {}
    locus = None
    where = path.name
    for line, w in _logical_lines(path):
        kw, args = w[0], w[1:]
        at = f"{where}:{line}"
        if kw in ("{", "}"):
            block_open = line if kw == "{" else 0
            continue
        if kw in NAMED and args and args[0].startswith("_"):
            problems.append(f"{at}: name {args[0]} starts with _")
        if kw in depth:
            depth[kw] += 1 if args else -1
            if depth[kw] < 0:
                problems.append(f"{at}: extra {kw} close")
            if kw == "o" and args:
                objects.add(args[0])
        if kw in ("xf", "i", "ies"):
            for flag, count in zip(args, args[1:], strict=False):
                if flag == "-a" and not (count.isdigit() and int(count) > 0):
                    problems.append(f"{at}: -a {count} is not a positive integer")
        if kw in ("i", "ies", "ktgridfile", "albedogridfile", "texture"):
            target = args[0]
            if target.startswith("/") or "\\" in target or re.match(r"^[A-Za-z]:", target):
                problems.append(f"{at}: {target} is not a relative / path")
            elif not (path.parent / target).is_file():
                problems.append(f"{at}: {target} does not exist")
        if kw in ("ktgridfile", "albedogridfile") and (path.parent / args[0]).is_file():
            (nx, ny, nz), values = _read_grid(path.parent / args[0])
            if len(values) != nx * ny * nz or min(values) < 0:
                problems.append(f"{at}: grid {args[0]} is malformed")
            if kw == "albedogridfile" and max(values) > 1:
                problems.append(f"{at}: albedo factors above 1 in {args[0]}")
        if kw == "m" and len(args) >= 2:
            current = dict(materials.get(args[2], {})) if len(args) == 3 else {}
            materials[args[0]] = current
        elif kw == "m":
            current = materials.get(args[0], {}) if args else {}
        if kw in REFL:
            current[kw] = float(args[0])
        if kw == "cxy":
            locus = locus or _spectrum_locus()
            if not _inside((float(args[0]), float(args[1])), locus):
                problems.append(f"{at}: cxy {args[0]} {args[1]} outside the spectrum locus")
        if kw == "cspec" and (float(args[0]) < 380 or float(args[1]) > 780):
            problems.append(f"{at}: cspec range outside 380-780 nm")
        if kw in ("k", "l", "r") and abs(float(args[0])) >= 1:
            problems.append(f"{at}: phase-function parameter {args[0]} not in (-1, 1)")
        if kw == "albedo" and not 0 <= float(args[0]) <= 1:
            problems.append(f"{at}: albedo {args[0]} outside [0, 1]")
        if kw in ("curve", "pcurve"):
            section, name = kw, args[0]
            curves[name] = (0, 0, 0)
        if kw == "deg" and section == "curve":
            curves[name] = (int(args[0]), *curves[name][1:])
        if kw == "knt" and section == "curve":
            knots = [float(a) for a in args]
            if any(b < a for a, b in zip(knots, knots[1:], strict=False)):
                problems.append(f"{at}: knots decrease")
            curves[name] = (curves[name][0], len(knots), curves[name][2])
        if kw == "cvs" and section == "curve":
            curves[name] = (*curves[name][:2], len(args))
        if kw == "cvs" and section == "pcurve":
            xs = [keys[a] for a in args]
            if any(b <= a for a, b in zip(xs, xs[1:], strict=False)):
                problems.append(f"{at}: pcurve key inputs do not increase")
        if kw == "pv":
            keys[args[0]] = float(args[2])
        if kw == "channel" and args[0] not in objects:
            problems.append(f"{at}: channel for unknown object {args[0]}")
        if kw in ("eye", "center", "up"):
            cam[kw] = [float(a) for a in args]
    if block_open:
        problems.append(f"{where}: block comment opened on line {block_open} never closed")
    for kw, d in depth.items():
        if d > 0:
            problems.append(f"{where}: {d} {kw} left open")
    for name, values in materials.items():
        if sum(values.get(k, 0.0) for k in REFL) >= 1:
            problems.append(f"{where}: material {name} reflects and transmits >= 1")
    for name, (deg, knots, cvs) in curves.items():
        if deg and knots != cvs + deg + 1:
            problems.append(f"{where}: curve {name} has {knots} knots for {cvs} cvs, deg {deg}")
    if "eye" in cam and "center" in cam and math.dist(cam["eye"], cam["center"]) == 0:
        problems.append(f"{where}: camera eye equals center")
    return problems


def _scenes(folder: Path, suffix: str) -> list[Path]:
    return sorted(folder.rglob(f"*{suffix}"))


def _ids(paths: list[Path], base: Path) -> list[str]:
    return [p.relative_to(base).as_posix() for p in paths]


VALID_MGF = _scenes(VALID, ".mgf")
VALID_MGFE = _scenes(VALID, ".mgfe")
INVALID_ALL = sorted(p for p in INVALID.rglob("*") if p.is_file())
INVALID_MGF = _scenes(INVALID, ".mgf")

MGF2_KEYWORDS = set(
    "# c cct cone cmix cspec cxy cyl ed f i ies ir m n o p prism rd ring rs sides sph td torus "
    "ts v xf fh".split()
)
MGFE_KEYWORDS = MGF2_KEYWORDS | set(
    "{ } phf type k l r mpm albedo em kt ktgridfile albedogridfile cv pv cam eye center up view "
    "pcurve in out cvs curve deg knt rectprism fullspace texture channel".split()
)


def _keywords(paths: list[Path]) -> set[str]:
    found: set[str] = set()
    for path in paths:
        text = path.read_bytes().decode("utf-8")
        found |= {ln.split()[0] for ln in text.splitlines() if ln.split()}
    return found


# --------------------------------------------------------------------------- the valid corpus


@needs_radiance
@pytest.mark.parametrize("path", VALID_MGF, ids=_ids(VALID_MGF, VALID))
def test_valid_mgf_is_accepted_by_mgf2rad(path: Path) -> None:
    verdict = mgf2rad_verdict(path, root=VALID)
    assert verdict.ok, verdict.stderr
    assert not verdict.stderr.strip(), verdict.stderr  # not even an unknown-entity warning


@pytest.mark.parametrize("path", VALID_MGF + VALID_MGFE, ids=_ids(VALID_MGF + VALID_MGFE, VALID))
def test_valid_scene_respects_spec_only_rules(path: Path) -> None:
    assert spec_problems(path) == []


def test_valid_corpus_covers_every_entity() -> None:
    assert MGF2_KEYWORDS <= _keywords(VALID_MGF), MGF2_KEYWORDS - _keywords(VALID_MGF)
    missing = MGFE_KEYWORDS - _keywords(VALID_MGFE) - MGF2_KEYWORDS
    assert not missing, missing


def test_valid_corpus_has_crlf_and_continuations() -> None:
    raw = {p.name: p.read_bytes() for p in VALID_MGF + VALID_MGFE}
    assert any(b"\r\n" in b for b in raw.values())
    assert any(b"\\\n" in b for b in raw.values())


@pytest.mark.parametrize("grid", sorted(VALID.rglob("*.grd")), ids=lambda p: p.name)
def test_valid_grid_files_are_well_formed(grid: Path) -> None:
    (nx, ny, nz), values = _read_grid(grid)
    assert min(nx, ny, nz) > 0
    assert len(values) == nx * ny * nz
    assert min(values) >= 0


def test_texture_is_a_real_ppm() -> None:
    head = (VALID / "wood.ppm").read_bytes()
    words = [ln for ln in head.split(b"\n")[:4] if not ln.startswith(b"#")]
    assert words[0] == b"P6"
    width, height = (int(n) for n in words[1].split())
    assert len(head) >= width * height * 3


@needs_radiance
def test_mgfilt_expands_includes() -> None:
    result = mgfilt_run(["2"], VALID / "cornell.mgf", root=VALID)
    assert result.ok, result.stderr
    lamp = (VALID / "sub" / "lamp.mgf").read_text()
    # the included lamp's own emitter line appears in the flattened output
    emitter = next(ln.strip() for ln in lamp.splitlines() if ln.strip().startswith("ed "))
    assert emitter in result.stdout.splitlines()
    assert not (VALID / "sub" / "lamp.rad").exists()


# --------------------------------------------------------------------------- the invalid corpus


def _header(path: Path) -> list[str]:
    text = path.read_bytes().decode("utf-8", "replace").lstrip("\ufeff")
    return text.splitlines()[:2]


@pytest.mark.parametrize("path", INVALID_ALL, ids=_ids(INVALID_ALL, INVALID))
def test_invalid_file_states_its_error(path: Path) -> None:
    first = _header(path)[0]
    assert first.startswith("# expect: ") and len(first) > len("# expect: ") + 10
    assert not (path.with_suffix(path.suffix + ".report.json")).exists()


@needs_radiance
@pytest.mark.parametrize("path", INVALID_MGF, ids=_ids(INVALID_MGF, INVALID))
def test_invalid_mgf_fails_as_stated(path: Path) -> None:
    """The `# mgf2rad:` line says what the oracle does (spec-only errors are still accepted)."""
    stated = _header(path)[1].removeprefix("# mgf2rad:").strip()
    assert stated in {"accepts", "rejects", "crashes", "hangs"}
    verdict = mgf2rad_verdict(path, timeout=3, root=INVALID)
    assert _outcome(verdict) == stated, verdict.stderr


@pytest.mark.parametrize("path", INVALID_MGF, ids=_ids(INVALID_MGF, INVALID))
def test_invalid_mgf_names_a_line(path: Path) -> None:
    first = _header(path)[0]
    match = re.search(r"line (\d+)", first)
    assert match, first
    lines = path.read_bytes().split(b"\n")
    assert 1 <= int(match.group(1)) <= len(lines)


# Invalid files whose mistake is one the spec forbids but mgflib does not check (or only by
# accident): the spec-rule checker used on the valid corpus must find each of them.
SPEC_ONLY = [
    "albedo_range.mgfe",
    "block_unterminated.mgfe",
    "camera_eye_center.mgfe",
    "channel_unknown_object.mgfe",
    "cspec_out_of_range.mgf",
    "cxy_outside_locus.mgf",
    "grid_missing.mgfe",
    "grid_short.mgfe",
    "inc/open_xf.mgf",
    "include_absolute.mgf",
    "name_underscore.mgf",
    "nurbs_knot_count.mgfe",
    "o_left_open.mgf",
    "pcurve_keys_order.mgfe",
    "phf_k_range.mgfe",
    "reflectance_sum.mgf",
    "xf_array_bad_count.mgf",
    "xf_left_open.mgf",
]


@pytest.mark.parametrize("name", SPEC_ONLY)
def test_spec_rule_checker_finds_the_mistake(name: str) -> None:
    assert spec_problems(INVALID / name)


# --------------------------------------------------------------------------- the index


def test_index_lists_every_corpus_file() -> None:
    index = json.loads((CORPUS / "index.json").read_text())
    on_disk = {
        p.relative_to(CORPUS).as_posix()
        for p in CORPUS.rglob("*")
        if p.is_file() and p.name != "index.json"
    }
    assert set(index) == on_disk
    for name, description in index.items():
        assert isinstance(description, str) and description.strip(), name
        assert "\n" not in description, name
