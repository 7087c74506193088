"""The parser-library API of the MGFE spec, in Python terms.

The spec's C library (`mgfe_init`, `mgfe_parse`, `mgfe_ehand[]`, `mgfe_current_*_`,
`xf_xfmpoint`...) becomes a `Reader` with handlers per entity. Each handler receives an
`EntityEvent` with the entity's words, the current material, medium, phase function and
vertex lookup, and the current transform. As in the spec's Table 3, an entity without its own
handler reaches its parent entity's handler (`cxy` reaches `c`'s, `rd` reaches `m`'s).
Inside `xf -a` arrays a handler is called once per instance, as mgflib re-reads the body.

    >>> reader = Reader()
    >>> @reader.on("sph")
    ... def sphere(e): print(e.keyword, e.xf_xfmpoint(e.vertex(e.args[0]).point))
    >>> result = reader.read("scene.mgf")  # doctest: +SKIP
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from mgfe_lsp.entities import ENTITIES
from mgfe_lsp.semantics.checker import Checker, CheckResult, Event, check_files
from mgfe_lsp.semantics.scene import MaterialState, MediumState, Vertex
from mgfe_lsp.syntax.parser import parse
from mgfe_lsp.workspace.loader import Loader, norm

__all__ = ["EntityEvent", "Reader", "check_files", "parse"]

Handler = Callable[["EntityEvent"], object]


@dataclass
class EntityEvent:
    """One entity as a handler sees it (the spec's `mgfe_current_X_` made into properties)."""

    keyword: str
    args: tuple[str, ...]
    path: str
    line: int  # 1-based first physical line
    transform: np.ndarray  # 4x4 world matrix of this instance (column vectors)
    instance: tuple[int, ...]  # array instance indices, () outside arrays
    _checker: Checker

    # -- the current contexts
    @property
    def material(self) -> MaterialState:
        material = self._checker.ctx.material
        st = material.value.state
        st.name = material.name
        return st

    @property
    def medium(self) -> MediumState | None:
        from mgfe_lsp.semantics.values import medium_state

        return medium_state(self._checker)

    @property
    def phase_function(self) -> tuple[str, dict[str, float]]:
        p = self._checker.ctx.phf.value
        return p.type, {k: v[0] for k, v in p.params.items()}

    @property
    def objects(self) -> tuple[str, ...]:
        return tuple(f.name for f in self._checker.frames if f.kind == "o")

    def vertex(self, name: str) -> Vertex | None:
        """A named vertex as it stands now (local coordinates), or None if undefined."""
        v = self._checker.ctx.vertex.defs.get(name)
        if v is None:
            return None
        return Vertex(name, v.point, v.normal)

    # -- the current transform (mgflib's xf_xfmpoint, xf_xfmvect, xf_rotvect, xf_scale)
    def xf_xfmpoint(self, p: tuple[float, float, float]) -> tuple[float, float, float]:
        """Scale, rotate and move a point to its world position."""
        q = self.transform @ np.array([*p, 1.0])
        return (float(q[0]), float(q[1]), float(q[2]))

    def xf_xfmvect(self, v: tuple[float, float, float]) -> tuple[float, float, float]:
        """Scale and rotate a vector (no translation)."""
        q = self.transform[:3, :3] @ np.array(v, dtype=float)
        return (float(q[0]), float(q[1]), float(q[2]))

    def xf_rotvect(self, n: tuple[float, float, float]) -> tuple[float, float, float]:
        """Rotate a vector (a normal): no scaling, no translation; mirrors apply."""
        s = self.scale_factor
        q = self.transform[:3, :3] @ np.array(n, dtype=float) / s
        return (float(q[0]), float(q[1]), float(q[2]))

    def xf_scale(self, d: float) -> float:
        """Apply the transform's (uniform) scale factor to a length."""
        return d * self.scale_factor

    @property
    def scale_factor(self) -> float:
        return float(abs(float(np.linalg.det(self.transform[:3, :3]))) ** (1 / 3))

    @property
    def mirrored(self) -> bool:
        """Faces must reverse their vertex order (an odd number of reflections)."""
        return bool(np.linalg.det(self.transform[:3, :3]) < 0)


class Reader:
    """Open and read MGF/MGFE scenes, calling the handlers registered per entity."""

    def __init__(self, *, dialect: str | None = None) -> None:
        self.handlers: dict[str, Handler] = {}
        self.dialect = dialect

    def on(self, *keywords: str) -> Callable[[Handler], Handler]:
        """Decorator: register a handler for these entities (`mgfe_ehand[...] = fn`)."""
        unknown = [k for k in keywords if k not in ENTITIES]
        if unknown:
            raise ValueError(f"unknown entities: {', '.join(unknown)}")

        def register(fn: Handler) -> Handler:
            for k in keywords:
                self.handlers[k] = fn
            return fn

        return register

    def handler_for(self, keyword: str) -> Handler | None:
        """The entity's own handler, else its parent's (MGFE Table 3)."""
        seen = keyword
        while True:
            h = self.handlers.get(seen)
            if h is not None:
                return h
            parent = ENTITIES[seen].parent if seen in ENTITIES else None
            if parent is None:
                return None
            seen = parent

    def read(self, path: str | os.PathLike[str], *, text: str | None = None) -> CheckResult:
        """Read a scene, calling handlers in file order; returns the checker's result."""
        loader = Loader(dialect=self.dialect)
        root = norm(path)
        if text is not None:
            loader.overlays[root] = text
        checker = Checker(loader, listener=self._dispatch)
        checker.check_root(root)
        return CheckResult(sorted(checker.diags, key=lambda d: d.sort_key()), checker.parses,
                           checker.prims, set(checker.parses) - {root}, [root],
                           checker.definitions(), set(checker.object_names),
                           checker.cameras)  # fmt: skip

    def _dispatch(self, event: Event) -> None:
        h = self.handler_for(event.keyword)
        if h is None:
            return
        ch = event.checker
        line = ch.parses[event.path].position(event.node.start)[0] + 1
        for matrix, instance, _mirrored in ch.world:
            h(EntityEvent(event.keyword, event.args, event.path, line, matrix, instance, ch))
