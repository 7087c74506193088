"""Geometry: analytic checks, tolerance-driven tessellation and watertight confirmation.

Public entry points:

* `check_primitives(prims, *, dialect_closed=None, tolerance=None, cache=None)` ->
  list[Diagnostic], called by the linter;
* `mesh_scene(prims, tolerance=None, *, dialect_closed=None)` -> SceneMesh, which
  unpacks as (V, F, per-face material index), for export and rendering;
* `segments_for(radius, tol)` and friends in `tolerance`, with the closed-form errors.
"""

from mgfe_lsp.geometry.confirm import DEFAULT_CACHE, ConfirmCache, confirm_shape
from mgfe_lsp.geometry.pipeline import SceneMesh, check_primitives, mesh_scene
from mgfe_lsp.geometry.tolerance import (
    Tolerance,
    circle_error,
    cone_error,
    segments_for,
    sphere_error,
    sphere_segments_for,
    torus_error,
    torus_segments_for,
)

__all__ = [
    "DEFAULT_CACHE",
    "ConfirmCache",
    "SceneMesh",
    "Tolerance",
    "check_primitives",
    "circle_error",
    "cone_error",
    "confirm_shape",
    "mesh_scene",
    "segments_for",
    "sphere_error",
    "sphere_segments_for",
    "torus_error",
    "torus_segments_for",
]
