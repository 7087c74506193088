"""Participating media (placeholder: filled in by the media stage)."""

from __future__ import annotations

import numpy as np


def apply_media(scene, mesh, cam, img, dist, lighting, opts) -> np.ndarray:  # type: ignore[no-untyped-def]
    return img
