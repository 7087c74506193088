"""No input makes the checker raise or run unbounded (generated scenes, adversarial includes)."""

from __future__ import annotations

from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mgfe_lsp.semantics.checker import check_files, check_text
from mgfe_lsp.workspace.loader import norm

_LINES = [
    "v a =", "v b = a", "v c = zz", "v a = a", "p 0 0 0", "p 1 0 0", "n 0 0 1", "n 0 0 0",
    "v", "c", "c r =", "cxy .3 .3", "cxy .7 .1", "cspec 380 780 1 2", "cct 3000", "cmix 1 r 1 r",
    "m", "m x =", "m x", "m y = x", "rd .9", "rs .5 .3", "ts .2 .1", "ed 5", "sides 1", "ir 1.5 0",
    "f a b c", "f a a a", "fh a b c - a b c", "sph a 1", "sph a 0", "cyl a 1 b", "cone a 1 a 2",
    "ring a 0 1", "torus a 1 2", "prism a b c 1", "rectprism a b", "fullspace",
    "xf -t 1 0 0", "xf -a 3 -rz 90", "xf -a 5000 -t 1 0 0 -a 5000 -t 0 1 0", "xf -s 0", "xf",
    "xf -mx", "o thing", "o", "i nothere.mgf", "i /abs.mgf", "i ../up.mgf -a 2", "ies x.ies",
    "phf p =", "type Schlick2", "k .5", "l 2", "r .5", "mpm m =", "albedo 2", "kt 1", "em -1",
    "ktgridfile g.grd", "cv c0 = 0 0 0 1", "cv 1 2 3 0", "pv k = 0 0 TAN_LINEAR 0 0 TAN_FLAT 1 1",
    "curve cu =", "deg 2", "knt 0 0 1 1", "cvs c0 k", "pcurve t =", "in PRE_LINEAR", "cvs k",
    "channel thing XRotate cu [X] t", "channel ghost XScale [Y]", "cam cm =", "eye 0 0 0",
    "center 0 0 0", "up 0 0 0", "view 200 0", "texture w.ppm 1 1", "texture tx = w.ppm 0 1",
    "{", "}", "# comment \\", "#x", "F a", "0 0 0", "\\", "-a", "= =", "é", "\x00",
]  # fmt: skip


@given(st.lists(st.sampled_from(_LINES), max_size=40), st.sampled_from(["s.mgf", "s.mgfe"]))
@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
def test_checker_never_raises(lines: list[str], name: str) -> None:
    r = check_text("\n".join(lines) + "\n", name)
    for d in r.diagnostics:
        assert d.start <= d.end
    assert len(r.primitives) <= 500_000


@given(st.text(max_size=300))
@settings(max_examples=200, deadline=None)
def test_checker_never_raises_on_any_text(text: str) -> None:
    r = check_text(text, "s.mgfe")
    parse = r.parses[norm("s.mgfe")]
    assert parse.to_text() == text
    assert all(0 <= d.start <= d.end <= len(parse.text) for d in r.diagnostics)


def test_many_files_including_each_other(tmp_path: Path) -> None:
    """A dense include graph (every file includes every other) terminates quickly."""
    names = [f"f{i}.mgf" for i in range(12)]
    for n in names:
        body = "".join(f"i {m}\n" for m in names if m != n) + "xf -a 4 -t 1 0 0\nxf\n"
        (tmp_path / n).write_text(body)
    r = check_files([tmp_path / n for n in names])
    assert {"MG404", "MG405"} <= {d.code for d in r.diagnostics}
