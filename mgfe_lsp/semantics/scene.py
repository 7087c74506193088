"""The checked scene: what the semantic stage hands to geometry, render and front ends.

Every record keeps the file and the offsets of the entity it came from, so later stages can
report diagnostics at the right place without re-reading the text.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

IDENTITY = np.eye(4)


@dataclass(slots=True)
class Vertex:
    """A resolved vertex as it stood when a geometric entity used it (local coordinates)."""

    name: str
    point: tuple[float, float, float]
    normal: tuple[float, float, float] | None  # None: no normal (the exact zero vector)


@dataclass(slots=True)
class MaterialState:
    """The MGF material context values at the moment of use."""

    name: str | None = None
    sides: int = 2
    rd: float = 0.0
    td: float = 0.0
    ed: float = 0.0
    rs: float = 0.0
    rs_a: float = 0.0
    ts: float = 0.0
    ts_a: float = 0.0
    nr: float = 1.0
    ni: float = 0.0
    #: CIE xy of the colour copied with rd (base colour for previews and exports).
    rd_xy: tuple[float, float] = (1 / 3, 1 / 3)
    ed_xy: tuple[float, float] = (1 / 3, 1 / 3)
    #: Colours copied with rs and ts (a metal's tint, a tinted glass).
    rs_xy: tuple[float, float] = (1 / 3, 1 / 3)
    ts_xy: tuple[float, float] = (1 / 3, 1 / 3)


@dataclass(slots=True)
class MediumState:
    """The MGFE participating-medium (mpm) and phase-function (phf) values at use."""

    name: str | None = None
    albedo: float = 0.0
    em: float = 0.0
    kt: float = 0.0
    ktgridfile: str | None = None
    albedogridfile: str | None = None
    phf_name: str | None = None
    phf_type: str = "Isotropic"
    k: float = 0.0
    l: float = 0.0  # noqa: E741 - the spec's own parameter name
    r: float = 0.0


#: The `numbers` and the `holes` of every primitive that has none: shared, so never to be
#: mutated (a scene of a million faces would otherwise hold two million empty lists).
NO_NUMBERS: list[float] = []
NO_HOLES: list[int] = []


@dataclass(slots=True)
class Primitive:
    """One geometric entity (`f fh sph cyl cone prism ring torus rectprism fullspace`).

    `vertices` are resolved in local coordinates; `numbers` holds the scalar arguments in
    order (radii, length); `transform` is the 4x4 world matrix acting on column vectors
    (p_world = transform @ [p, 1]); `mirrored` is true when the transform has an odd number
    of reflections (faces then reverse their vertex order); `closed` says whether the MGFE
    reading makes it a closed solid (cyl/cone in .mgfe files, prism, sph, torus, rectprism).
    """

    keyword: str
    vertices: list[Vertex]
    numbers: list[float]
    transform: np.ndarray
    mirrored: bool
    closed: bool
    path: str
    start: int
    end: int
    #: Object path (names from `o` and array instances), outermost first.
    objects: tuple[str, ...] = ()
    material: MaterialState | None = None
    medium: MediumState | None = None
    #: For `fh`: the index in `vertices` where each hole starts.
    holes: list[int] = field(default_factory=list)
    #: Array instance index tuple when inside `xf -a` (empty otherwise).
    instance: tuple[int, ...] = ()
