"""The Preview contract the language server calls, the CLI, and the request bounds."""

from __future__ import annotations

import sys

import numpy as np
import pytest
from renderkit import CORPUS, SCENES, camera

import mgfe_lsp.render as render_pkg
from mgfe_lsp.render import Preview, RenderError, preview
from mgfe_lsp.render.cli import MAX_FRAMES, main
from mgfe_lsp.render.png import decode_png

BALL = """
m ball =
  c
    cxy .4 .4
  rd .5
v c =
  p 0 0 0
sph c 1
"""


def test_preview_returns_a_png_of_the_requested_size():
    text = BALL + camera((0, -5, 0), (0, 0, 0))
    p = preview(text, str(SCENES / "ball.mgfe"), width=48, height=32)
    assert isinstance(p, Preview)
    img = decode_png(p.png)
    assert img.shape == (32, 48, 3)
    assert img[16, 24].sum() > 0 and img[0, 0].sum() == 0  # the ball in the middle only
    assert p.cameras == ["view1"] and p.camera == "view1"
    assert p.time_range is None and p.elapsed >= 0


def test_preview_is_cached_per_text_and_view():
    text = BALL + "# cache probe\n"
    first = preview(text, None, width=40, height=40)
    again = preview(text, None, width=40, height=40)
    assert again.png == first.png and again.elapsed <= first.elapsed
    other = preview(text, None, width=40, height=41)
    assert decode_png(other.png).shape == (41, 40, 3)
    changed = preview(text.replace("cxy .4 .4", "cxy .3 .45"), None, width=40, height=40)
    assert changed.png != first.png


def test_preview_cancels():
    with pytest.raises(InterruptedError):
        preview(BALL + "# cancel\n", None, width=64, height=64, cancel=lambda: True)


def test_preview_time_limit(monkeypatch):
    monkeypatch.setattr(render_pkg, "MAX_PREVIEW_SECONDS", -1.0)
    with pytest.raises(RenderError, match="time limit"):
        preview(BALL + "# slow\n", None, width=32, height=32)


@pytest.mark.parametrize("w,h", [(0, 10), (10, 5000), (-3, 3)])
def test_preview_size_bounds(w, h):
    with pytest.raises(RenderError, match="must be an integer within"):
        preview(BALL, None, width=w, height=h)


def test_preview_unknown_camera_is_a_clear_error():
    with pytest.raises(RenderError, match="no camera `side`"):
        preview(BALL, None, camera="side", width=16, height=16)


def test_preview_imports_nothing_heavy():
    import subprocess

    code = (
        "import sys; import mgfe_lsp.render as r; "
        "r.preview(open(sys.argv[1]).read(), sys.argv[1], width=32, height=32); "
        "heavy = [m for m in ('mitsuba', 'colour', 'scipy', 'matplotlib', 'pyradiance', 'PIL') "
        "if m in sys.modules]; print(heavy)"
    )
    out = subprocess.run(
        [sys.executable, "-c", code, str(CORPUS / "cornell.mgf")],
        capture_output=True,
        text=True,
        check=True,
    )
    assert out.stdout.strip() == "[]"


CORPUS_SCENES = sorted(p for p in CORPUS.glob("*.mgf*") if p.is_file())


@pytest.mark.parametrize("path", CORPUS_SCENES, ids=lambda p: p.name)
def test_cli_renders_every_corpus_scene(path, tmp_path):
    out = tmp_path / "thumb.png"
    assert main([str(path), "-o", str(out), "--size", "64", "--no-progress"]) == 0
    img = decode_png(out.read_bytes())
    assert img.shape == (64, 64, 3)
    assert np.all(np.isfinite(img)) and img.max() > 0  # something is visible


def test_cli_options_and_errors(tmp_path, capsys):
    scene = CORPUS / "cornell.mgf"
    out = tmp_path / "t.png"
    assert (
        main(
            [
                str(scene),
                "-o",
                str(out),
                "--size",
                "40x30",
                "--quality",
                "2",
                "--tolerance",
                "1",
                "--no-progress",
            ]
        )
        == 0
    )
    assert decode_png(out.read_bytes()).shape == (30, 40, 3)
    assert main([str(scene), "-o", str(out), "--size", "9000"]) == 2
    assert "must be an integer within" in capsys.readouterr().err
    assert main([str(scene), "-o", str(out), "--frames", str(MAX_FRAMES + 1)]) == 2
    assert f"must be within 1..{MAX_FRAMES}" in capsys.readouterr().err
    assert main([str(scene), "-o", str(out), "--frames", "3"]) == 2
    assert "needs an animated scene" in capsys.readouterr().err
    assert main([str(scene), "-o", str(out), "--camera", "x"]) == 2
    assert "no camera `x`" in capsys.readouterr().err
    assert main([str(tmp_path / "none.mgf"), "-o", str(out)]) == 2
    assert "no such file" in capsys.readouterr().err
