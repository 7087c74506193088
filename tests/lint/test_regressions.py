"""False positives and misses found on real scenes: one test each, against the default lint and,
where a reader's verdict matters, against Radiance's `mgf2rad`."""

from __future__ import annotations

import numpy as np
import pytest
from oracle import mgf2rad_verdict, radiance_bin

from mgfe_lsp.geometry.polygon import analyse_polygon, triangulate


def vertices(**pts: tuple[float, ...]) -> str:
    return "".join(f"v {n} =\n\tp {' '.join(map(str, p[:2]))} {p[2] if len(p) > 2 else 0}\n"
                   for n, p in pts.items())  # fmt: skip


#: The issue's seam example: a hole (v5..v8) reached through a seam whose sides only partly
#: coincide (v8 -> v4 passes v5).
SEAM = vertices(v0=(3, 0), v1=(-3, 0), v2=(-3, 6), v3=(3, 6), v4=(3, 2), v5=(2, 2),
                v6=(2, 4), v7=(-2, 4), v8=(-2, 2))  # fmt: skip
SEAM += "f v0 v1 v2 v3 v4 v5 v6 v7 v8 v4\n"
#: A triangular hole hanging from v4, which the outline visits twice.
PINCH = vertices(v0=(0, 0), v1=(6, 0), v2=(6, 6), v3=(0, 6), v4=(6, 3), h1=(4, 2),
                 h2=(2, 3), h3=(4, 4)) + "f v0 v1 v4 h1 h2 h3 v4 v2 v3\n"  # fmt: skip
#: The issue's convex planar sliver: sides of 0.4 next to a side of 1e6.
SLIVER = vertices(q1=(0, 0, 0), q2=(0.4, 0, 0), q3=(1e6, 0.4, 0), q4=(0, 0.4, 0))
needs_mgf2rad = pytest.mark.skipif(radiance_bin("mgf2rad") is None, reason="needs pyradiance")


def _codes(report: dict, *severities: str) -> list[str]:
    return [d["code"] for d in report["diagnostics"] if d["severity"] in severities]


@pytest.mark.parametrize(
    ("scene", "area"), [(SEAM, 36 - 8), (PINCH, 36 - 4)], ids=["partial-seam", "pinch"]
)
def test_seam_holes_are_simple(tree, lint, scene, area):
    root = tree({"s.mgf": scene})
    report = lint("--format", "json", "s.mgf", cwd=root).json()
    assert _codes(report, "error", "warning") == []
    # The hole really is a hole: the triangles cover the outline minus it.
    lines = [ln.split() for ln in scene.splitlines()]
    pts = {lines[i][1]: [float(x) for x in lines[i + 1][1:]] for i in range(0, len(lines) - 1, 2)}
    names = lines[-1][1:]
    poly = analyse_polygon(names, np.array([pts[n] for n in names]))
    assert poly.ok, poly.issues
    tris = triangulate(poly.points[:, :2], poly.contours)
    p = poly.points[:, :2]
    a, b, c = p[tris[:, 0]], p[tris[:, 1]], p[tris[:, 2]]
    covered = 0.5 * np.abs((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0]).sum()
    assert covered == pytest.approx(area)
    assert abs(poly.area) == pytest.approx(area)


def test_a_real_crossing_is_still_found(tree, lint):
    bowtie = vertices(a=(0, 0), b=(1, 0), c=(0, 1), d=(2, 2)) + "f a b c d\n"
    report = lint("--format", "json", "s.mgf", cwd=tree({"s.mgf": bowtie})).json()
    assert "MG610" in _codes(report, "warning")
    touching = vertices(a=(0, 0), b=(4, 0), c=(4, 4), d=(2, 0), e=(0, 4)) + "f a b c d e\n"
    report = lint("--format", "json", "t.mgf", cwd=tree({"t.mgf": touching})).json()
    assert "MG610" in _codes(report, "warning")


@pytest.mark.parametrize("entity", ["prism q1 q2 q3 q4 1\n", "f q1 q2 q3 q4\n"])
def test_convex_sliver_is_not_degenerate(tree, lint, entity):
    report = lint("--format", "json", "s.mgf", cwd=tree({"s.mgf": SLIVER + entity})).json()
    assert _codes(report, "error", "warning") == []


def test_sliver_near_collinear_is_decided_exactly():
    # q3 sits 1e-300 above the line through q1, q2: floats round the orientation to zero, the
    # exact predicate does not, and a vertex that far off the other edge does not touch it.
    from mgfe_lsp.geometry.polygon import _orient_signs

    a0, a1 = np.array([[0.0, 0.0]]), np.array([[1e6, 1e-300]])
    b = np.array([[2e6, 2e-300], [0.5e6, 1.0]])
    assert _orient_signs(a0, a1, b).tolist() == [[0.0, 1.0]]
    assert _orient_signs(a0, np.array([[3.0, 1.0]]), np.array([[6.0, 2.0 + 2**-51]]))[0, 0] == 1


@needs_mgf2rad
@pytest.mark.parametrize("scene", [SEAM, PINCH, SLIVER + "prism q1 q2 q3 q4 1\n"])
def test_mgf2rad_accepts_them_too(tmp_path, scene):
    (tmp_path / "s.mgf").write_text(scene)
    assert mgf2rad_verdict(tmp_path / "s.mgf").ok


# ------------------------------------------------------------------ NURBS and channels
CV = "cv c0 = 0 0 0 1\ncv c1 = 1 0 0 1\ncv c2 = 2 1 0 1\ncv c3 = 3 0 0 1\n"
KEYS = "pv k = 0 0 TAN_LINEAR 0 0 TAN_LINEAR 0 0\npcurve t =\n  cvs k\no car\no\n"


def _mgfe(tree, lint, scene: str) -> list[tuple[str, int, str]]:
    report = lint("--format", "json", "s.mgfe", cwd=tree({"s.mgfe": scene})).json()
    return [(d["code"], d["line"], d["message"]) for d in report["diagnostics"]
            if d["severity"] in ("error", "warning")]  # fmt: skip


def test_too_few_control_points_for_the_degree(tree, lint):
    found = _mgfe(tree, lint, CV + "curve p =\n  deg 3\n  knt 0 0 0 0 1 1\n  cvs c0 c1\n")
    assert [(c, ln) for c, ln, _ in found] == [("MG505", 8)]
    assert "2 control points for degree 3" in found[0][2]
    ok = CV + "curve p =\n  deg 3\n  knt 0 0 0 0 1 1 1 1\n  cvs c0 c1 c2 c3\n"
    assert _mgfe(tree, lint, ok) == []


def test_empty_motion_path_used_by_a_channel(tree, lint):
    found = _mgfe(tree, lint, KEYS + "curve path =\nchannel car XTranslate path [X] t\n")
    assert [(c, ln) for c, ln, _ in found] == [("MG505", 7)]
    assert "has no `deg`, `knt`, `cvs`" in found[0][2]


def test_undefined_control_point_adds_no_count_error(tree, lint):
    found = _mgfe(tree, lint, CV + "curve p =\n  deg 1\n  knt 0 0 1 1\n  cvs c0 cX\n")
    assert [c for c, _, _ in found] == ["MG204"]


@pytest.mark.parametrize(
    ("channel", "expected"),
    [
        ("channel car XTranslate path t", "`path` is a curve (a motion path) without its "
         "coordinate"),
        ("channel car XTranslate path [W] t", "coordinate [W]: a motion path's coordinate is"),
        ("channel car XTranslate t path", "`path` is a curve (a motion path), not a pcurve"),
    ],
)  # fmt: skip
def test_channel_names_the_real_problem(tree, lint, channel, expected):
    path = "curve path =\n  deg 1\n  knt 0 0 1 1\n  cvs c0 c1\n"
    found = _mgfe(tree, lint, CV + KEYS + path + channel + "\n")
    assert [c for c, _, _ in found] == ["MG511"]
    assert expected in found[0][2] and "undefined" not in found[0][2]
    good = CV + KEYS + path + "channel car XTranslate path [X] t\n"
    assert _mgfe(tree, lint, good) == []


def test_ignored_phase_parameter_is_reported_where_written(tree, lint):
    scene = "phf p =\n  type Isotropic\n  k .5\n"  # never used by a medium
    report = lint("--format", "json", "s.mgfe", cwd=tree({"s.mgfe": scene})).json()
    found = [(d["code"], d["line"]) for d in report["diagnostics"] if d["code"] == "MG502"]
    assert found == [("MG502", 3)]
    later = "phf p =\n  k .5\n  type Schlick\n"  # k first, then a type that uses it
    report = lint("--format", "json", "t.mgfe", cwd=tree({"t.mgfe": later})).json()
    assert "MG502" not in [d["code"] for d in report["diagnostics"]]


def test_mgfe_suffix_is_not_an_8_3_violation(tree, lint):
    root = tree({"top.mgfe": "i car.mgfe\ni lib/lamp.mgf\ni LongName.mgfe\n",
                 "car.mgfe": "o car\no\n", "lib/lamp.mgf": "# lamp\n",
                 "LongName.mgfe": "# x\n"})  # fmt: skip
    report = lint("--format", "json", "top.mgfe", cwd=root).json()
    flagged = [d["line"] for d in report["diagnostics"] if d["code"] == "MG406"]
    assert flagged == [3]  # upper case and a 9-letter stem; `car.mgfe` is fine


def test_keyframe_with_a_bad_number_is_a_type_error(tree, lint):
    found = _mgfe(tree, lint, "pv k0 = t0 0 TAN_LINEAR 0 0 TAN_LINEAR 0 0\n")
    assert [(c, ln) for c, ln, _ in found] == [("MG105", 1)]
    assert found[0][2].startswith("expected a number for x, found `t0`")
    assert "too many" not in found[0][2]


def test_identical_redefinition_is_not_a_finding(tree, lint):
    block = "m red =\n  c\n    cxy .6 .3\n  rd .5\n"
    scene = block + block + "m red =\n  rd .7\n"
    report = lint("--format", "json", "--show-severity", "hint", "s.mgf",
                  cwd=tree({"s.mgf": scene})).json()  # fmt: skip
    redefs = [d["line"] for d in report["diagnostics"] if d["code"] == "MG210"]
    assert redefs == [9]  # the third block changes rd; the second repeats the first
