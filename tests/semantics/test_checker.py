"""The semantic checker: contexts, transforms and arrays, includes and fragments, MGFE rules."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from mgfe_lsp.api import Reader
from mgfe_lsp.diagnostics import Severity
from mgfe_lsp.semantics.checker import check_files, check_text

VERTS = "v a =\n p 0 0 0\nv b =\n p 1 0 0\nv c =\n p 0 1 0\nv nz =\n p 0 0 0\n n 0 0 1\n"


def found(text: str, path: str = "scene.mgf") -> list[tuple[str, int]]:
    """(code, 1-based line) of every diagnostic, hints excluded."""
    r = check_text(text, path)
    out = []
    for d in r.diagnostics:
        if d.effective_severity > Severity.HINT:
            out.append((d.code, r.parses[d.path].position(d.start)[0] + 1))
    return out


def codes(text: str, path: str = "scene.mgf") -> set[str]:
    return {c for c, _ in found(text, path)}


def write(tmp: Path, files: dict[str, str]) -> dict[str, Path]:
    out = {}
    for name, text in files.items():
        p = tmp / name
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text)
        out[name] = p
    return out


# ------------------------------------------------------------------ named contexts


def test_four_forms() -> None:
    assert codes("m\nm x =\nm x\nm y = x\nf\n".replace("f\n", "")) == set()
    assert ("MG203", 1) in found("m nope\n")
    assert ("MG203", 1) in found("m y = nope\n")


def test_template_is_copied_by_value() -> None:
    reader = Reader()
    rds: list[float] = []

    @reader.on("f")
    def face(e):
        rds.append(e.material.rd)

    text = VERTS + "m base =\n rd .2\nm copy = base\nm base\n rd .4\nm copy\nf a b c\n"
    reader.read("s.mgf", text=text)
    assert rds == [0.2]


def test_current_colour_survives_material_definitions() -> None:
    reader = Reader()
    xys: list[tuple[float, float]] = []

    @reader.on("f")
    def face(e):
        xys.append(e.material.rd_xy)

    text = VERTS + "m a =\n c\n cxy .64 .33\n rd .5\nm b =\n rd .4\nf a b c\n"
    reader.read("s.mgf", text=text)
    assert xys == [(0.64, 0.33)]


def test_self_template() -> None:
    assert ("MG208", 1) in found("m a = a\n")
    r = check_text("m a =\nm a = a\n", "s.mgf")
    (d,) = [d for d in r.diagnostics if d.code == "MG208"]
    assert d.effective_severity is Severity.INFO


def test_redefinition_is_info_with_related() -> None:
    r = check_text(VERTS + "m a =\n rd .1\nf a b c\nm a =\n rd .2\nf a b c\n", "s.mgf")
    (d,) = [d for d in r.diagnostics if d.code == "MG210"]
    assert d.effective_severity is Severity.INFO and d.related


def test_unused_definitions_are_hints() -> None:
    r = check_text("v lonely =\n p 0 0 0\nc never =\n cxy .3 .3\n", "s.mgf")
    unused = sorted(d.message for d in r.diagnostics if d.code == "MG211")
    assert len(unused) == 2
    assert all(d.rule.tags == ("unnecessary",) for d in r.diagnostics if d.code == "MG211")


def test_reserved_name() -> None:
    assert ("MG209", 1) in found("v _cv1 =\n")


def test_mgfe_contexts_four_forms() -> None:
    text = "phf p =\n type Schlick\n k .5\nphf q = p\nphf p\nphf\nphf nope\n"
    assert found(text, "s.mgfe") == [("MG204", 7)]


# ------------------------------------------------------------------ hierarchical contexts


def test_unmatched_close_and_left_open() -> None:
    assert found("o\n") == [("MG205", 1)]
    assert found("xf\n") == [("MG205", 1)]
    assert ("MG206", 1) in found("xf -t 1 0 0\n")
    assert ("MG206", 1) in found("o thing\n")


def test_overlap_is_a_warning_and_an_error_in_arrays() -> None:
    r = check_text("o a\nxf -t 1 0 0\no\nxf\n", "s.mgf")
    (d,) = [d for d in r.diagnostics if d.code == "MG207"]
    assert d.effective_severity is Severity.WARNING
    r = check_text("xf -a 2 -t 1 0 0\no a\nxf\no\n", "s.mgf")
    (d,) = [d for d in r.diagnostics if d.code == "MG207"]
    assert d.effective_severity is Severity.ERROR


def test_no_cascade_after_a_broken_transform() -> None:
    assert found("xf -a 2.5 -t 1 0 0\nxf\n") == [("MG105", 1)]
    assert found("v 1bad =\n") == [("MG106", 1)]


def test_a_position_without_its_keyword_is_still_read() -> None:
    # `0 1 0` is reported (MG103) and read as `p 0 1 0`, so the face is not degenerate too.
    text = "v a =\n p 0 0 0\nv b =\n p 1 0 0\nv c =\n 0 1 0\nf a b c\n"
    assert found(text) == [("MG103", 6)]


# ------------------------------------------------------------------ transforms and arrays


def _prims(text: str, path: str = "s.mgf"):
    return check_text(text, path).primitives


def test_flag_order_and_nesting() -> None:
    # -t 1 0 0 -rz 90 -s 2 moves the origin to (1,0,0), then (0,1,0), then (0,2,0).
    (p,) = _prims(VERTS + "xf -t 1 0 0 -rz 90 -s 2\nsph a 1\nxf\n")
    assert np.allclose(p.transform @ [0, 0, 0, 1], [0, 2, 0, 1])
    # mgfdoc: xf -t 5 0 0 / xf -rx 180 / ring at (0,10,0) normal +Z -> (5,-10,0), normal -Z.
    (p,) = _prims("v c =\n p 0 10 0\n n 0 0 1\nxf -t 5 0 0\nxf -rx 180\nring c 0 1\nxf\nxf\n")
    assert np.allclose(p.transform @ [0, 10, 0, 1], [5, -10, 0, 1])
    assert np.allclose(p.transform[:3, :3] @ [0, 0, 1], [0, 0, -1])


def test_mirroring_flips_orientation() -> None:
    prims = _prims(VERTS + "xf -mx\nf a b c\nxf\nxf -mx -my\nf a b c\nxf\nxf -s -1\nf a b c\nxf\n")
    assert [p.mirrored for p in prims] == [True, False, True]


def test_arrays_instances_and_order() -> None:
    text = VERTS + "xf -a 3 -t 1 0 0 -a 4 -t 0 1 0 -a 5 -t 0 0 1 -i 1 -t 15 30 45\nsph a 1\nxf\n"
    prims = _prims(text)
    assert len(prims) == 60
    first, last = prims[0], prims[-1]
    assert np.allclose(first.transform @ [0, 0, 0, 1], [15, 30, 45, 1])
    assert np.allclose(last.transform @ [0, 0, 0, 1], [17, 33, 49, 1])
    assert [p.instance for p in prims[:3]] == [(0, 0, 0), (0, 0, 1), (0, 0, 2)]


def test_array_counts() -> None:
    assert ("MG302", 1) in found("xf -a 0 -t 1 0 0\nxf\n")
    assert ("MG104", 1) in found("xf -a\nxf\n")  # mgflib crashes here
    nine = "xf " + "-a 2 " * 9 + "\nxf\n"
    assert ("MG303", 1) in found(nine)
    assert ("MG304", 1) in found("xf -i 0 -rz 9\nxf\n")


def test_huge_arrays_are_bounded() -> None:
    text = VERTS + "xf -a 30000 -t 1 0 0 -a 30000 -t 0 1 0\nsph a 1\nxf\n"
    r = check_text(text, "s.mgf")
    assert "MG305" in {d.code for d in r.diagnostics}
    assert len(r.primitives) <= 10_000


def test_nested_arrays_are_bounded() -> None:
    text = VERTS + "xf -a 200 -t 1 0 0\nxf -a 200 -t 0 1 0\nsph a 1\nxf\nxf\n"
    r = check_text(text, "s.mgf")
    assert "MG305" in {d.code for d in r.diagnostics}
    assert len(r.primitives) <= 10_000


def test_zero_scale() -> None:
    assert ("MG301", 1) in found("xf -s 0\nxf\n")


# ------------------------------------------------------------------ includes


def test_include_relative_missing_absolute(tmp_path: Path) -> None:
    f = write(tmp_path, {"main.mgf": "i sub/x.mgf\ni nothere.mgf\ni /abs/x.mgf\n",
                         "sub/x.mgf": "# fine\n"})  # fmt: skip
    r = check_files([f["main.mgf"]])
    got = {(d.code, r.parses[d.path].position(d.start)[0] + 1) for d in r.diagnostics}
    assert ("MG401", 2) in got and ("MG402", 3) in got
    assert not any(c == "MG401" and ln == 1 for c, ln in got)


def test_self_include_and_cycle(tmp_path: Path) -> None:
    f = write(tmp_path, {"self.mgf": "i self.mgf\n", "a.mgf": "i b.mgf\n", "b.mgf": "i a.mgf\n"})
    assert "MG404" in {d.code for d in check_files([f["self.mgf"]]).diagnostics}
    r = check_files([f["a.mgf"]])
    (d,) = [d for d in r.diagnostics if d.code == "MG404"]
    assert d.path.endswith("b.mgf") and d.chain and d.chain[0][0].endswith("a.mgf")


def test_cycle_only_files_still_get_checked(tmp_path: Path) -> None:
    f = write(tmp_path, {"a.mgf": "i b.mgf\n", "b.mgf": "i a.mgf\n"})
    r = check_files([f["a.mgf"], f["b.mgf"]])
    assert "MG404" in {d.code for d in r.diagnostics}


def test_unbalanced_include(tmp_path: Path) -> None:
    f = write(tmp_path, {"main.mgf": "i inc.mgf\nxf\n", "inc.mgf": "xf -t 1 0 0\n"})
    r = check_files([f["main.mgf"]])
    got = {(d.code, Path(d.path).name) for d in r.diagnostics}
    assert ("MG403", "inc.mgf") in got
    # The include does not leak its open xf: main's `xf` is an unmatched close.
    assert ("MG205", "main.mgf") in got


def test_include_transform_applies_to_the_whole_file(tmp_path: Path) -> None:
    f = write(tmp_path, {"main.mgf": "i part.mgf -a 2 -t 0 0 5\n",
                         "part.mgf": "v c =\n p 0 0 0\nsph c 1\n"})  # fmt: skip
    prims = check_files([f["main.mgf"]]).primitives
    assert [p.transform[2, 3] for p in prims] == [0, 5]


def test_fragment_checked_in_its_includers_context(tmp_path: Path) -> None:
    f = write(tmp_path, {"room.mgf": "v a =\n p 0 0 0\nv b =\n p 1 0 0\nv c =\n p 0 1 0\n"
                                     "m wall =\n rd .5\ni walls.mgf\n",
                         "walls.mgf": "m wall\nf a b c\n"})  # fmt: skip
    alone = check_files([f["walls.mgf"]])
    assert {"MG201", "MG203"} <= {d.code for d in alone.diagnostics}
    together = check_files([f["room.mgf"], f["walls.mgf"]])
    errors = [d for d in together.diagnostics if d.effective_severity >= Severity.ERROR]
    assert errors == []
    assert str(f["walls.mgf"].resolve().as_posix()) in together.fragments


def test_fragment_diagnostics_carry_the_chain_once(tmp_path: Path) -> None:
    f = write(tmp_path, {"a.mgf": "i lib.mgf\n", "b.mgf": "i lib.mgf\n", "lib.mgf": "rd 2\n"})
    r = check_files([f["a.mgf"], f["b.mgf"], f["lib.mgf"]])
    bad = [d for d in r.diagnostics if d.code == "MG310"]
    assert len(bad) == 1 and bad[0].chain


def test_ies_and_grid_files(tmp_path: Path) -> None:
    f = write(tmp_path, {"lum.mgf": "ies bad.ies -m 2\n",
                         "bad.ies": "IESNA:LM-63-1995\nTILT=NONE\n1\n",
                         "m.mgfe": "mpm g =\n ktgridfile g.grd\n albedogridfile h.grd\n",
                         "g.grd": "2 1 1\n1 2\n", "h.grd": "2 1 1\n0.5\n"})  # fmt: skip
    assert "MG407" in {d.code for d in check_files([f["lum.mgf"]]).diagnostics}
    got = [(d.code, d.message) for d in check_files([f["m.mgfe"]]).diagnostics]
    assert [c for c, _ in got if c == "MG409"] == ["MG409"]
    assert any("h.grd" in m for c, m in got if c == "MG409")


def test_include_directory(tmp_path: Path) -> None:
    (tmp_path / "dir").mkdir()
    f = write(tmp_path, {"main.mgf": "i dir\n"})
    assert "MG408" in {d.code for d in check_files([f["main.mgf"]]).diagnostics}


def test_deep_include_chain_is_bounded(tmp_path: Path) -> None:
    files = {f"f{i}.mgf": f"i f{i + 1}.mgf\n" for i in range(40)}
    files["f40.mgf"] = "# end\n"
    f = write(tmp_path, files)
    assert "MG405" in {d.code for d in check_files([f["f0.mgf"]]).diagnostics}


# ------------------------------------------------------------------ values


@pytest.mark.parametrize(
    ("text", "code"),
    [
        ("m x =\n rd .9\n rs .2 0\nf a b c\n", "MG311"),
        ("cxy .7 .1\n", "MG312"),
        ("cspec 350 800 1 1 1 1 1\n", "MG313"),
        ("cspec 550 560 1 0\n", "MG314"),
        ("rs .1 .5\n", "MG315"),
        ("c r =\n cxy .6 .3\ncmix 1 r 1 r\n", "MG316"),
        ("cone a 1 b 1\n", "MG319"),
        ("f a b a c\n".replace("a c", "c c"), "MG320"),
        ("v d =\n p 0 0 1\nv e =\n p 1 1 0\nf a b e d\n", "MG321"),
    ],
)
def test_spec_only_rules(text: str, code: str) -> None:
    r = check_text(VERTS + text, "s.mgf")
    assert code in {d.code for d in r.diagnostics}


def test_energy_sum_of_exactly_one_is_a_warning() -> None:
    r = check_text(VERTS + "m x =\n rd .5\n rs .5 0\nf a b c\n", "s.mgf")
    (d,) = [d for d in r.diagnostics if d.code == "MG311"]
    assert d.effective_severity is Severity.WARNING
    assert r.parses[d.path].position(d.start)[0] + 1 == 12  # the `rs` that reached 1


def test_emitters_are_exempt_from_the_energy_rule_only_below_one() -> None:
    r = check_text(VERTS + "m lamp =\n ed 100\n rd .5\n rs .5 0\nf a b c\n", "s.mgf")
    assert "MG311" not in {d.code for d in r.diagnostics}


# ------------------------------------------------------------------ MGFE


def mgfe(text: str) -> set[str]:
    return codes(VERTS + text, "s.mgfe")


def test_phase_functions() -> None:
    assert "MG501" in mgfe("phf p =\n type Schlick\n k 1\n")
    assert "MG501" in mgfe("phf p =\n type Schlick2\n r 1.5\n")
    r = check_text(VERTS + "phf p =\n type Isotropic\n k .5\nmpm m =\n kt 1\nsph a 1\n", "s.mgfe")
    assert "MG502" in {d.code for d in r.diagnostics}


def test_media() -> None:
    assert "MG503" in mgfe("mpm m =\n albedo 1.2\n")
    assert "MG503" in mgfe("mpm m =\n kt -1\n")
    assert "MG504" in codes(VERTS + "mpm m =\n kt 1\ncyl a 1 b\n", "s.mgf".replace("mgf", "mgf"))
    assert "MG504" not in mgfe("mpm m =\n kt 1\ncyl a 1 b\n")
    assert "MG515" in mgfe("fullspace\n")


def test_nurbs_and_keyframes() -> None:
    base = "cv c0 = 0 0 0 1\ncv c1 = 1 0 0 1\ncv c2 = 2 1 0 1\n"
    ok = base + "curve path =\n deg 2\n knt 0 0 0 1 1 1\n cvs c0 c1 c2\n"
    assert not {"MG505", "MG506"} & mgfe(ok)
    assert "MG506" in mgfe(base + "curve path =\n deg 2\n knt 0 0 1 1 1\n cvs c0 c1 c2\n")
    assert "MG506" in mgfe(base + "curve path =\n deg 2\n knt 0 1 0 1 1 1\n cvs c0 c1 c2\n")
    assert "MG505" in mgfe("curve path =\n deg 0\n")
    assert "MG507" in mgfe("cv w = 0 0 0 0\n")
    keys = ("pv k0 = 1 0 TAN_LINEAR 0 0 TAN_LINEAR 0 0\n"
            "pv k1 = 0 1 TAN_LINEAR 0 0 TAN_LINEAR 0 0\n")  # fmt: skip
    assert "MG508" in mgfe(keys + "pcurve t =\n cvs k0 k1\n")
    assert "MG514" in mgfe(base + "pcurve t =\n cvs c0\n")
    assert "MG212" in mgfe("deg 3\n")


def test_channels() -> None:
    anim = ("cv c0 = 0 0 0 1\ncv c1 = 1 0 0 1\ncurve path =\n deg 1\n knt 0 0 1 1\n cvs c0 c1\n"
            "pv k0 = 0 0 TAN_LINEAR 0 0 TAN_LINEAR 0 0\npv k1 = 1 1 TAN_LINEAR 0 0 TAN_LINEAR 0 0\n"
            "pcurve t =\n cvs k0 k1\n")  # fmt: skip
    assert "MG509" in mgfe(anim + "channel car XTranslate path [X] t\n")
    ok = anim + "o car\nsph a 1\no\nchannel car XTranslate path [X] t\n"
    assert not {"MG509", "MG510", "MG511"} & mgfe(ok)
    assert "MG510" in mgfe(ok + "channel car XTranslate path [X] t\n")
    assert "MG511" in mgfe(anim + "o car\no\nchannel car XTranslate path [X]\n")
    assert "MG204" in mgfe("o car\no\nchannel car XRotate nope [Z] t\n")


def test_channel_object_from_an_include(tmp_path: Path) -> None:
    f = write(tmp_path, {"main.mgfe": "i car.mgfe\npv k = 0 0 TAN_LINEAR 0 0 TAN_LINEAR 0 0\n"
                                      "pcurve t =\n cvs k\nchannel car ZRotate t\n",
                         "car.mgfe": "o car\no\n"})  # fmt: skip
    assert "MG509" not in {d.code for d in check_files([f["main.mgfe"]]).diagnostics}


def test_cameras() -> None:
    assert "MG512" in mgfe("cam c =\n eye 0 0 0\n center 0 0 0\n")
    assert "MG512" in mgfe("cam c =\n eye 0 0 5\n center 0 0 0\n up 0 0 1\n")
    assert "MG512" in mgfe("cam c =\n view 0 45\n")
    assert not mgfe("cam c =\n eye 0 0 5\n center 0 0 0\n up 0 1 0\n view 60 45\n")


def test_rectprism_and_texture(tmp_path: Path) -> None:
    assert "MG513" in mgfe("v hi =\n p 1 1 1\nrectprism hi a\n")
    f = write(tmp_path, {"t.mgfe": "texture wood.ppm 1 1\ntexture oak = missing.ppm 1 0\n",
                         "wood.ppm": "P3\n1 1\n255\n0 0 0\n"})  # fmt: skip
    got = {(d.code, d.message.split()[0]) for d in check_files([f["t.mgfe"]]).diagnostics}
    assert ("MG401", "texture") in got
    assert any(c == "MG310" for c, _ in got)


def test_nested_huge_arrays_do_not_allocate_the_product() -> None:
    text = VERTS + "xf -a 30000 -t 1 0 0\nxf -a 30000 -t 0 1 0\nsph a 1\nxf\nxf\n"
    r = check_text(text, "s.mgf")
    assert "MG305" in {d.code for d in r.diagnostics}
    assert len(r.primitives) <= 10_000
