"""Numbers whose squares overflow float64 never reach the geometry (found by the server soak).

Three bare numbers inside a vertex definition are read as its position (MG103), but that
recovery skipped the MG306 taming that a `p` line gets: `2 1e16 -1e300` gave a vertex at
z = -1e300, and the polygon analysis squared a 1e300 difference (`OverflowError` in a
preview), a cone on it got an infinite axis and a zero frame (`ZeroDivisionError` in
`mgfe-lint`). Now the recovered numbers are tamed too, and the geometry layer itself refuses
(MG601) a primitive handed coordinates beyond 1e150 instead of raising.
"""

from __future__ import annotations

import dataclasses
import warnings
from pathlib import Path

import numpy as np
import pytest
from renderkit import camera

from mgfe_lsp.geometry.checks import analyse
from mgfe_lsp.render import preview
from mgfe_lsp.render.camera import CameraError, box_corners, fit
from mgfe_lsp.render.cli import main
from mgfe_lsp.render.png import decode_png
from mgfe_lsp.semantics.checker import check_text
from mgfe_lsp.semantics.scene import Primitive, Vertex

BALL = "m ball =\n\tc\n\t\tcxy .4 .4\n\trd .5\nv c =\n\tp 0 0 0\nsph c 1\n"
# The soak's scene, reduced: a vertex positioned by bare numbers, used by a face and a cone.
FAR = "v far = \n2 1e16 -1e300\nv b =\n\tp 0.485 -2 9.014\nf far b c\ncone c 1 far 2\n"
VIEW = camera((0, -5, 0), (0, 0, 0))


def _prims(text: str) -> list[Primitive]:
    return [p for p in check_text(text, "t.mgf").primitives if p.keyword in ("f", "cone")]


def test_bare_vertex_numbers_are_tamed_like_a_p_line() -> None:
    result = check_text(BALL + FAR, "t.mgf")
    assert "MG306" in [d.code for d in result.diagnostics]
    points = [v.point for p in result.primitives for v in p.vertices]
    assert (2.0, 1e16, 1.0) in points
    assert max(abs(c) for p in points for c in p) <= 1e30


def test_geometry_refuses_overflowing_coordinates_instead_of_raising() -> None:
    for prim in _prims(BALL + FAR):
        far = [Vertex(v.name, (2.0, 1e16, -1e300), v.normal) for v in prim.vertices[:1]]
        shape, found = analyse(dataclasses.replace(prim, vertices=far + prim.vertices[1:]))
        assert shape is None
        assert [d.code for d in found] == ["MG601"]
        assert "overflow float64" in found[0].message


def test_preview_and_cli_draw_a_scene_with_overflowing_bare_numbers(tmp_path: Path) -> None:
    img = decode_png(preview(BALL + FAR + VIEW, None, width=32, height=32).png)
    assert img.shape == (32, 32, 3) and img[16, 16].sum() > 0  # the ball is there
    scene = tmp_path / "far.mgf"
    scene.write_text(BALL + FAR + VIEW)
    out = tmp_path / "far.png"
    assert main([str(scene), "-o", str(out), "--size", "24", "--no-progress"]) == 0
    assert decode_png(out.read_bytes())[12, 12].sum() > 0


# Found by fuzzing the preview: a uniform scale of 1e-320 is not "flat" relative to itself,
# but inverting it (to march a medium through the torus) overflowed to inf.
TINY = "xf -s 1e-320\n\talbedogridfile pipe.mgf\nv t =\n\tn 0 0 1\ntorus t 1e-320 1\nxf\n"


def test_a_vanishing_uniform_scale_is_a_singular_transform() -> None:
    (prim,) = [p for p in check_text(TINY, "t.mgf").primitives if p.keyword == "torus"]
    shape, found = analyse(prim)
    assert shape is None
    assert [d.code for d in found] == ["MG603"]
    assert "inverse overflows" in found[0].message
    img = decode_png(preview(BALL + TINY + VIEW, None, width=32, height=32).png)
    assert img[16, 16].sum() > 0


def test_the_fitted_camera_frames_a_scene_far_from_the_origin() -> None:
    # Found by fuzzing the preview: the fit probed from one unit off a centre at 1e16,
    # which rounds onto the centre (CameraError: the eye and the centre coincide).
    far = "v c =\n\tp -1 1 1.9\nxf -s 1e16\nsph c 0.783\nxf\n"
    p = preview(far, None, width=32, height=32)
    assert decode_png(p.png).shape == (32, 32, 3) and p.camera is None


def test_the_fitted_camera_stands_back_from_a_box_smaller_than_the_float_spacing() -> None:
    # Found by the server soak: a box of size 2 at (1e16, 1e16, 1e16) probed the view from
    # its own radius, which rounds onto the centre in all three axes.
    lo, hi = np.full(3, 1e16), np.array([1e16, 1e16, 1e16 + 2])
    cam = fit(lo, hi, 32, 32)
    assert np.all(cam.to_camera(box_corners(lo, hi))[:, 2] > 0)  # the box is in front
    v = "v a =\n\tp 1e16 1e16 1e16\nv b =\n\tp 1e16 1e16 10000000000000002\n"
    p = preview(v + "sph a 1\ncyl a 1 b\n", None, width=32, height=32)
    assert decode_png(p.png).shape == (32, 32, 3)


def test_a_box_too_large_to_frame_is_a_render_error_not_a_crash() -> None:
    with pytest.raises(CameraError, match="cannot be framed"):
        fit(np.array([-1e300, 0, 0]), np.array([1e300, 1, 1]), 32, 32)


@pytest.mark.parametrize("normal", [None, (0.0, 0.0, -1.0)])
def test_a_shadow_map_of_a_light_far_from_the_origin(normal: tuple[float, ...] | None) -> None:
    # Found by the server soak: each shadow-map view looked at the light plus a unit axis,
    # which at 1e16 rounds back onto the light (CameraError: eye and centre coincide).
    from mgfe_lsp.render.scene import build_mesh, load_scene
    from mgfe_lsp.render.shade import ShadowMap, culled_back

    b = 1e16
    verts = [("a", b, b, b), ("b", b + 64, b, b), ("c", b, b + 64, b)]
    text = "m wall =\n\trd .5\n" + "".join(
        f"v {n} =\n\tp {x!r} {y!r} {z!r}\n" for n, x, y, z in verts
    )
    scene = load_scene(text + "m wall\nf a b c\n", None)
    mesh = build_mesh(scene, fit(*scene.bounds(), 16, 16), 0.5)
    light = np.array([b + 16, b + 16, b + 32])
    n = None if normal is None else np.array(normal)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no overflowing texel index either
        smap = ShadowMap(mesh, culled_back(scene), light, n, 8, 1e-3)
        lit = smap.lit(np.array([[b + 8, b + 8, b]]), np.array([[0.0, 0.0, 1.0]]))
    assert lit.tolist() == [1.0]  # nothing between the light and the face
