"""Helpers for the renderer tests: small scenes written as MGFE text, rendered in-process."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mgfe_lsp.render.engine import Frame, Options, render_frame
from mgfe_lsp.render.scene import RenderScene, load_scene

SCENES = Path(__file__).resolve().parent / "scenes"
REPO = Path(__file__).resolve().parents[2]
CORPUS = REPO / "corpus" / "valid"


def scene(text: str, name: str = "t.mgfe") -> RenderScene:
    return load_scene(text, str(SCENES / name))


def render(text: str, name: str = "t.mgfe", **kw: object) -> Frame:
    return render_frame(scene(text, name), Options(**kw))  # type: ignore[arg-type]


def camera(
    eye: tuple[float, float, float],
    center: tuple[float, float, float],
    view: tuple[float, float] = (40.0, 40.0),
    up: str = "0 0 1",
) -> str:
    return (
        f"cam view1 =\n  eye {eye[0]} {eye[1]} {eye[2]}\n  center {center[0]} {center[1]} "
        f"{center[2]}\n  up {up}\n  view {view[0]} {view[1]}\n"
    )


def coverage(frame: Frame) -> np.ndarray:
    return np.asarray(frame.linear.sum(axis=-1) > 0)
