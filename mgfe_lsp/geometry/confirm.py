"""Watertight confirmation of solids with manifold3d, once per normalised shape.

Topology does not depend on resolution, so each solid is confirmed at the smallest segment
count that exercises every face type of its construction (a sphere needs 3 bands for its
quad band, a horn torus an even tube count), scaled to unit size and centred. The verdict
is cached on the shape normalised by translation, rotation and scale (`Shape.key`): 500
identical cylinders anywhere in the scene pay for one confirmation.
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass, field

import numpy as np

from mgfe_lsp.geometry.shapes import Shape
from mgfe_lsp.geometry.tessellate import Mesh, Segments, build
from mgfe_lsp.rules.geometry import INSIDE_OUT, LEAKS

#: The smallest counts that show every face type of each construction.
CONFIRM_SEGMENTS = {
    "sph": Segments(6),  # two pole fans and one quad band
    "cone": Segments(3),
    "torus": Segments(3, 4),  # even tube count so a horn torus has its axis ring
    "box": Segments(),
    "prism": Segments(),
}


@dataclass(frozen=True)
class Confirmation:
    ok: bool
    #: What is wrong (`rules.geometry.LEAKS` or `INSIDE_OUT`; "" when ok) and why.
    fault: str = ""
    reason: str = ""
    triangles: int = 0
    volume: float = 0.0
    genus: tuple[int, ...] = ()


def expected_genus(shape: Shape) -> int:
    if shape.kind == "torus":
        return 0 if shape.params["horn"] else 1
    if shape.kind == "prism":
        assert shape.poly is not None
        return len(shape.poly.contours) - 1
    return 0


def confirm_mesh(mesh: Mesh, sign: int, genus: int) -> Confirmation:
    """Run manifold3d's checks on one mesh (in double precision)."""
    import manifold3d as m3  # on first use: a scene without solids never loads it

    v = np.ascontiguousarray(mesh.vertices, dtype=np.float64)
    f = np.ascontiguousarray(mesh.faces, dtype=np.uint64)
    ntri = len(f)
    try:
        man = m3.Manifold(m3.Mesh64(v, f))
    except getattr(m3, "ManifoldError", ()) as e:
        # manifold3d 4 raises where 3 set a status ("Not manifold" for NotManifold): the
        # same reason either way.
        name = "".join(w[:1].upper() + w[1:] for w in str(e).split())
        return Confirmation(False, LEAKS, f"manifold3d status {name}", ntri)
    status = man.status()
    if status != m3.Error.NoError:
        return Confirmation(False, LEAKS, f"manifold3d status {status.name}", ntri)
    if man.is_empty():
        return Confirmation(False, LEAKS, "manifold3d collapsed the mesh to nothing", ntri)
    if man.num_tri() != ntri:
        lost = f"{ntri} triangles became {man.num_tri()} (degenerate ones collapsed)"
        return Confirmation(False, LEAKS, lost, ntri)
    vol = float(man.volume())
    parts = man.decompose()
    genera = tuple(int(p.genus()) for p in parts)
    if len(parts) != 1:
        return Confirmation(False, LEAKS, f"{len(parts)} components", ntri, vol, genera)
    if genera[0] != genus:
        reason = f"genus {genera[0]}, expected {genus}"
        return Confirmation(False, LEAKS, reason, ntri, vol, genera)
    if vol == 0 or (vol > 0) != (sign > 0):
        want = "positive" if sign > 0 else "negative"
        reason = f"volume {vol:.3g}, expected {want}"
        return Confirmation(False, INSIDE_OUT, reason, ntri, vol, genera)
    return Confirmation(True, "", "", ntri, vol, genera)


def confirm_shape(shape: Shape) -> Confirmation:
    """Build the normalised shape at its confirmation resolution and check it (uncached)."""
    mesh = build(shape, CONFIRM_SEGMENTS[shape.kind])
    lo, hi = shape.bounds()
    centre = 0.5 * (lo + hi)
    unit = Mesh((mesh.vertices - centre) / shape.size, mesh.faces)
    return confirm_mesh(unit, shape.sign, expected_genus(shape))


@dataclass
class ConfirmCache:
    """LRU cache of confirmations keyed on `Shape.key()`."""

    maxsize: int = 8192
    hits: int = 0
    misses: int = 0
    _store: OrderedDict[tuple[object, ...], Confirmation] = field(
        default_factory=OrderedDict, repr=False
    )

    def confirm(self, shape: Shape) -> Confirmation:
        key = shape.key()
        found = self._store.get(key)
        if found is not None:
            self.hits += 1
            self._store.move_to_end(key)
            return found
        self.misses += 1
        result = confirm_shape(shape)
        self._store[key] = result
        if len(self._store) > self.maxsize:
            self._store.popitem(last=False)
        return result

    def clear(self) -> None:
        self._store.clear()
        self.hits = self.misses = 0

    def __len__(self) -> int:
        return len(self._store)


#: The process-wide cache used when the caller does not pass one.
DEFAULT_CACHE = ConfirmCache()
