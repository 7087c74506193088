"""Every rule of the MGFE 1.0 spec has a scene in the corpus that breaks it and one that keeps
it: the first gets the rule's finding at the stated line, the second none of that rule.

Each row: what the spec says (its entity table, Table 2 or the entity reference), the code,
the violating file and line in corpus/invalid, the valid file in corpus/valid that uses the
same entity correctly, and that entity's keyword (the valid file must use it).
"""

from __future__ import annotations

import re

import pytest
from lintkit import CORPUS, REPO

SPEC_RULES = [
    ("`{` begins a block comment that a `}` line ends", "MG107",
     "block_unterminated.mgfe", 11, "blocks.mgfe", "{"),
    ("`}` ends a block comment (one must be open)", "MG108",
     "block_unmatched_end.mgfe", 4, "blocks.mgfe", "}"),
    ("`type` is Isotropic, Schlick, Schlick2 or Henyey-Greenstein", "MG105",
     "phf_unknown_type.mgfe", 3, "cloud.mgfe", "type"),
    ("`k`, `l`, `r` are the phase function's parameters (|k| < 1, |l| < 1, 0 <= r <= 1)",
     "MG501", "phf_k_range.mgfe", 4, "haze.mgfe", "k"),
    ("each phase-function type uses its own parameters", "MG502",
     "phf_param_ignored.mgfe", 4, "cloud.mgfe", "phf"),
    ("`albedo omega` sets the medium's albedo (within [0, 1])", "MG503",
     "albedo_range.mgfe", 3, "cloud.mgfe", "albedo"),
    ("`ktgridfile filename` modulates kt with a grid file", "MG401",
     "grid_missing.mgfe", 5, "cloud.mgfe", "ktgridfile"),
    ("a grid file holds nx x ny x nz values", "MG409",
     "grid_short.mgfe", 4, "haze.mgfe", "albedogridfile"),
    ("`mpm` (not `m`) selects a medium material", "MG203",
     "mpm_via_m.mgfe", 10, "cloud.mgfe", "mpm"),
    ("a medium affects closed volumes only (Table 2: sph, cyl, cone, prism, torus, rectprism, "
     "fullspace)", "MG504", "medium_open_surface.mgfe", 11, "haze.mgfe", "cyl"),
    ("`fullspace` sets the participating medium everywhere (one must be selected)", "MG515",
     "fullspace_no_medium.mgfe", 2, "haze.mgfe", "fullspace"),
    ("`rectprism pmin pmax`: a rectangular prism between two corners", "MG513",
     "rectprism_corners.mgfe", 6, "cloud.mgfe", "rectprism"),
    ("`cv id = X Y Z W`: a control vertex with a positive weight", "MG507",
     "cv_weight.mgfe", 2, "car.mgfe", "cv"),
    ("`pv id = x y tantype ix iy tantype ox oy`: tangent kinds are TAN_*", "MG105",
     "pv_tangent.mgfe", 2, "car.mgfe", "pv"),
    ("`in preInfinity` / `out postInfinity` take PRE_* / POST_* modes", "MG105",
     "pcurve_in_value.mgfe", 5, "car.mgfe", "in"),
    ("a pcurve's `cvs` lists pv keyframes", "MG514",
     "cvs_wrong_kind.mgfe", 5, "car.mgfe", "pcurve"),
    ("keyframes of a pcurve come in increasing x", "MG508",
     "pcurve_keys_order.mgfe", 24, "car.mgfe", "cvs"),
    ("`deg value`: a NURBS curve's degree, at most its control points minus one", "MG505",
     "nurbs_degree.mgfe", 7, "car.mgfe", "deg"),
    ("`knt value ...`: n + d + 1 non-decreasing knots", "MG506",
     "nurbs_knot_count.mgfe", 17, "car.mgfe", "knt"),
    ("`channel obj type curve coord pcurve...`: obj is an object", "MG509",
     "channel_unknown_object.mgfe", 25, "car.mgfe", "channel"),
    ("channel types are XTranslate ... ZScale", "MG105",
     "channel_unknown_type.mgfe", 25, "car.mgfe", "channel"),
    ("a motion-path curve is followed by its coordinate ([X], [Y] or [Z])", "MG511",
     "channel_form.mgfe", 13, "car.mgfe", "channel"),
    ("`cam`: `eye`, `center` and `up` give a view (eye and centre apart)", "MG512",
     "camera_eye_center.mgfe", 13, "car.mgfe", "eye"),
    ("`texture pathname sizeU sizeV`: the texture file exists", "MG401",
     "texture_missing.mgfe", 2, "texture.mgfe", "texture"),
    ("MGFE entities belong in MGFE (.mgfe) files", "MG109",
     "mgfe_entity_in_mgf.mgf", 10, "cloud.mgfe", "rectprism"),
]  # fmt: skip


def _report(lint, rel: str) -> list[dict]:
    r = lint("--isolated", "--format", "json", "--exit-zero", f"corpus/{rel}", cwd=REPO)
    return r.json()["diagnostics"]


@pytest.mark.parametrize(
    ("rule", "code", "bad", "line", "good", "keyword"), SPEC_RULES, ids=[r[2] for r in SPEC_RULES]
)
def test_spec_rule_is_checked(lint, rule, code, bad, line, good, keyword):
    found = [(d["code"], d["line"]) for d in _report(lint, f"invalid/{bad}")]
    assert (code, line) in found, (rule, found)
    text = (CORPUS / "valid" / good).read_text(encoding="utf-8")
    assert re.search(rf"^[ \t]*{re.escape(keyword)}(\s|$)", text, re.M), (good, keyword)
    assert code not in [d["code"] for d in _report(lint, f"valid/{good}")], rule


def test_every_mgfe_invalid_scene_is_in_the_table():
    listed = {r[2] for r in SPEC_RULES}
    on_disk = {p.name for p in (CORPUS / "invalid").glob("*.mgfe")}
    assert on_disk <= listed, sorted(on_disk - listed)
