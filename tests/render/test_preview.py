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
    with pytest.raises(RenderError, match="exceeded its time limit of -1 s"):
        preview(BALL + "# slow\n", None, width=32, height=32)


def test_preview_time_limit_stops_inside_the_raster(monkeypatch):
    """The deadline is polled between raster batches too: a long visibility stage stops
    with the time-limit message, not only at the gaps between stages."""
    import mgfe_lsp.render.engine as engine

    real = engine._check_time
    calls = []

    def late(opts):  # type: ignore[no-untyped-def]
        calls.append(1)
        if len(calls) == 1:  # the check after tessellation passes; the raster's poll fails
            return False
        return real(opts)

    monkeypatch.setattr(engine, "_check_time", late)
    monkeypatch.setenv("MGFE_RENDER_NO_EMBREE", "1")  # the z-buffer, whose batches poll
    monkeypatch.setattr(render_pkg, "MAX_PREVIEW_SECONDS", -1.0)
    text = BALL + camera((0, -5, 0), (0, 0, 0)) + "# raster poll\n"
    with pytest.raises(RenderError, match="time limit") as info:
        preview(text, None, width=64, height=64, tolerance_px=0.3)
    assert any(entry.name.startswith("rasterize") for entry in info.traceback)


def test_preview_time_limit_stops_inside_the_media_march(monkeypatch):
    """A medium's ray march polls the deadline at every step (a dense medium at a high
    quality is the slowest stage there is)."""
    import mgfe_lsp.render.engine as engine

    real = engine._check_time
    calls = []

    def late(opts):  # type: ignore[no-untyped-def]
        calls.append(1)
        return False if len(calls) <= 6 else real(opts)  # the stages before the march pass

    fog = "mpm air =\n  kt .3\n  albedo .5\nmpm air\nfullspace\nmpm\n"
    monkeypatch.setattr(engine, "_check_time", late)
    monkeypatch.setattr(render_pkg, "MAX_PREVIEW_SECONDS", -1.0)
    monkeypatch.setenv("MGFE_RENDER_NO_EMBREE", "1")
    with pytest.raises(RenderError, match="time limit") as info:
        preview(BALL + fog + camera((0, -5, 0), (0, 0, 0)), None, width=24, height=24)
    assert any(entry.name == "_march" for entry in info.traceback)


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
#: The real-world and the invalid scenes: they must render too (what is valid of them).
OTHER_SCENES = sorted(
    p for d in ("real", "invalid") for p in (CORPUS.parent / d).glob("*.mgf*") if p.is_file()
)


@pytest.mark.parametrize("path", CORPUS_SCENES, ids=lambda p: p.name)
def test_cli_renders_every_corpus_scene(path, tmp_path):
    out = tmp_path / "thumb.png"
    assert main([str(path), "-o", str(out), "--size", "64", "--no-progress"]) == 0
    img = decode_png(out.read_bytes())
    assert img.shape == (64, 64, 3)
    assert np.all(np.isfinite(img)) and img.max() > 0  # something is visible


@pytest.mark.parametrize("path", OTHER_SCENES, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_cli_renders_real_and_invalid_corpus_scenes(path, tmp_path, capsys):
    out = tmp_path / "thumb.png"
    assert main([str(path), "-o", str(out), "--size", "24", "--no-progress"]) == 0
    assert decode_png(out.read_bytes()).shape == (24, 24, 3)
    assert "Traceback" not in capsys.readouterr().err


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
    # What depends on the scene is exit status 1, never 2 (that is for usage).
    assert main([str(scene), "-o", str(out), "--frames", "3"]) == 1
    assert "needs an animated scene" in capsys.readouterr().err
    assert main([str(scene), "-o", str(out), "--camera", "x"]) == 1
    assert "no camera `x` in the scene" in capsys.readouterr().err
    assert main([str(tmp_path / "none.mgf"), "-o", str(out)]) == 2
    assert "no such file" in capsys.readouterr().err
    assert main([str(tmp_path), "-o", str(out)]) == 2
    assert "not a regular file" in capsys.readouterr().err
    assert main([str(scene), "-o", str(tmp_path / "no" / "t.png"), "--size", "8"]) == 2
    assert "cannot write" in capsys.readouterr().err


@pytest.mark.parametrize(
    "size,message",
    [
        ("9000", "each side must be within 1..4096"),
        ("4096x4097", "each side must be within 1..4096"),
        ("0", "each side must be within 1..4096"),
        ("0x10", "each side must be within 1..4096"),
        ("inf", "sides must be whole numbers"),
        ("nan", "sides must be whole numbers"),
        ("1e9", "sides must be whole numbers"),
        ("-5", "sides must be whole numbers"),
        ("64x", "sides must be whole numbers"),
        ("99999999999999999999999", "each side must be within 1..4096"),
    ],
)
def test_cli_size_bounds(size, message, tmp_path, capsys):
    out = tmp_path / "t.png"
    assert main([str(CORPUS / "cornell.mgf"), "-o", str(out), "--size", size]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err and not out.exists()


@pytest.mark.parametrize("frames", [str(MAX_FRAMES + 1), "0", "-1", "1e3", "inf", "10**9"])
def test_cli_frame_bounds(frames, tmp_path, capsys):
    out = tmp_path / "t.gif"
    assert main([str(CORPUS / "car.mgfe"), "-o", str(out), "--frames", frames]) == 2
    err = capsys.readouterr().err
    assert f"must be a whole number within 1..{MAX_FRAMES}" in err and "Traceback" not in err


@pytest.mark.parametrize(
    "option,value,message",
    [
        ("--tolerance", "nan", "tolerance nan px must be within"),
        ("--tolerance", "0", "tolerance 0.0 px must be within"),
        ("--quality", "9", "quality 9 must be an integer within"),
        ("--time", "inf", "time inf must be a finite number"),
        ("--fps", "nan", "--fps nan: must be within"),
    ],
)
def test_cli_option_bounds(option, value, message, tmp_path, capsys):
    out = tmp_path / "t.png"
    assert main([str(CORPUS / "cornell.mgf"), "-o", str(out), option, value]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


HOSTILE = {
    "huge radius": "v a =\n  p 0 0 0\nsph a 1e300\n",
    "overflowing array": "xf -a 1000000000000000000000 -t 1 0 0\nv a =\n p 0 0 0\nsph a 1\nxf\n",
    "far apart": "v a =\n p 1e300 0 0\nv b =\n p -1e300 0 0\nsph a 1\nsph b 1\n",
    "opaque fog": "v a =\n p 0 0 0\nmpm f =\n kt 1e308\n albedo 1\nmpm f\nfullspace\nsph a 1\n",
    "degenerate camera": "cam c =\n  eye 0 0 0\n  center 0 0 0\nv a =\n p 0 0 0\nsph a 1\n",
    "no geometry": "# nothing\n",
}


@pytest.mark.parametrize("text", HOSTILE.values(), ids=list(HOSTILE))
def test_cli_hostile_scenes_exit_cleanly(text, tmp_path, capsys):
    """Whatever a scene holds, the renderer answers 0 (a picture) or 1 (a message), never the
    usage status 2 and never a traceback."""
    scene = tmp_path / "s.mgfe"
    scene.write_text(text)
    out = tmp_path / "t.png"
    status = main([str(scene), "-o", str(out), "--size", "24", "--no-progress"])
    err = capsys.readouterr().err
    assert status in (0, 1) and "Traceback" not in err
    if status == 0:
        assert decode_png(out.read_bytes()).shape == (24, 24, 3)
    else:
        assert err.startswith("mgfe-render: ")
