"""Animation channels at time t (placeholder until channels are evaluated)."""

from __future__ import annotations

import numpy as np

from mgfe_lsp.render.scene import RenderScene


def frame_transforms(scene: RenderScene, t: float | None) -> dict[int, np.ndarray]:
    return {}
