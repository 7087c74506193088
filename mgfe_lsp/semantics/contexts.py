"""The checker's whole state: one typed name space per named context, with cheap snapshots.

MGF's state while reading a scene is its named contexts (`v`, `c`, `m`, and MGFE's `phf`,
`mpm`, `cam`, `curve`, `pcurve`, `cv`, `pv`, `texture`), each with a current value, plus the
hierarchical contexts (`o` and `xf` frames, the world transforms in force) and the facts
gathered so far (object names, cameras, channels). `Contexts` holds all of it, so a checker
can be resumed from a snapshot:

    ctx = Contexts()
    ctx.material.defs.get("glass")     # Definition[MaterialVal] | None (the last one wins)
    ctx.material.value                 # the current MaterialVal (named or unnamed)
    ctx.material.name                  # its name, None for the unnamed context
    ctx.space("m")                     # the same Namespace, by selecting keyword
    snap = ctx.snapshot()              # O(changes since the last snapshot), no deep copies
    ...                                # the checker goes on mutating ctx
    ctx2 = snap.restore()              # a live Contexts equal to the state at `snapshot()`
    snap == other_snap                 # O(changed) when both descend from one snapshot

How snapshots stay cheap and correct:

- Every map (`Table`) is a live dict for lookups plus the dict of writes since its last
  snapshot. `Table.freeze()` hands that delta over to an immutable `FrozenTable` chained to
  the previous one (O(1)); restoring replays the chain once (O(size)).
- Value records (`MaterialVal`, `VertexDef`, ...) are copied on write: `snapshot()` starts a
  new *epoch*, and a record from an older epoch is forked by `Namespace.writable()` /
  `Namespace.use()` before it changes, the fork replacing the old record in the table. So a
  snapshot never sees a later edit, and untouched records stay shared (identical objects).
- `FrozenTable.__eq__` walks both chains up to their nearest common ancestor and compares only
  the keys written since; shared records compare by identity first, then by value. Records
  compare by what a later check can observe: a definition by its name, file, value, used flag
  and defining entity (its offset and words, not the node object, so a re-parse of the same
  text compares equal). Offsets are part of the state (diagnostics point at them): text that
  moved makes states unequal unless the resumer maps offsets before comparing.
- Snapshots are meant to be taken between top-level entities of the root file (no include
  open); the file being walked and the position in it are the resumer's to keep.
  `Outputs` are append-only: a snapshot keeps their lengths, a restore copies the prefixes.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Generic, Protocol, Self, TypeVar, overload

import numpy as np

from mgfe_lsp.semantics.scene import IDENTITY, MaterialState, Primitive, Vertex

if TYPE_CHECKING:
    from mgfe_lsp.diagnostics import Diagnostic
    from mgfe_lsp.syntax.tree import Node

K = TypeVar("K")
T = TypeVar("T")
V = TypeVar("V", bound="Value")

#: (world matrix, array instance, mirrored) for each instance in force.
World = list[tuple[np.ndarray, tuple[int, ...], bool]]
#: (path, start, end) of an entity or word.
Where = tuple[str, int, int]


# ------------------------------------------------------------------ persistent maps


class FrozenTable(Generic[K, T]):
    """An immutable map: the writes of one period, chained to the state before them."""

    __slots__ = ("parent", "delta", "depth", "_full")

    def __init__(self, parent: FrozenTable[K, T] | None, delta: dict[K, T]) -> None:
        self.parent = parent
        self.delta = delta
        self.depth: int = parent.depth + 1 if parent is not None else 0
        self._full: dict[K, T] | None = None

    def to_dict(self) -> dict[K, T]:
        """The whole map (computed once, then cached)."""
        if self._full is None:
            chain: list[FrozenTable[K, T]] = []
            t: FrozenTable[K, T] | None = self
            while t is not None and t._full is None:
                chain.append(t)
                t = t.parent
            full: dict[K, T] = dict(t._full) if t is not None and t._full is not None else {}
            for link in reversed(chain):
                full.update(link.delta)
            self._full = full
        return self._full

    def get(self, key: K) -> T | None:
        t: FrozenTable[K, T] | None = self
        while t is not None:
            if t._full is not None:
                return t._full.get(key)
            if key in t.delta:
                return t.delta[key]
            t = t.parent
        return None

    def __len__(self) -> int:
        return len(self.to_dict())

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, FrozenTable):
            return NotImplemented
        if self is other:
            return True
        a: FrozenTable[K, T] | None = self
        b: FrozenTable[Any, Any] | None = other
        changed: set[Any] = set()
        while a is not b:
            if b is None or (a is not None and a.depth >= b.depth):
                assert a is not None
                changed.update(a.delta)
                a = a.parent
            else:
                changed.update(b.delta)
                b = b.parent
        if a is None and changed and len(changed) > 64:
            # No common ancestor: compare whole maps.
            return self.to_dict() == other.to_dict()
        for key in changed:
            x, y = self.get(key), other.get(key)
            if x is not y and x != y:
                return False
        return True

    __hash__ = None  # type: ignore[assignment]  # equality is by value; a map is not a key


class Table(Generic[K, T]):
    """A live map (plain dict lookups) that can be frozen in O(1)."""

    __slots__ = ("_live", "_delta", "_frozen", "get")

    def __init__(self, frozen: FrozenTable[K, T] | None = None) -> None:
        self._frozen = frozen
        self._live: dict[K, T] = dict(frozen.to_dict()) if frozen is not None else {}
        #: The live dict's own `get`: a vertex lookup per face corner, without a Python call.
        self.get: Callable[[K], T | None] = self._live.get
        #: The writes since the last freeze. Before a first one (a lint never freezes) they
        #: are all of `_live`, in its order: None, so that no entry is kept twice (a million
        #: vertex definitions would fill two dicts).
        self._delta: dict[K, T] | None = {} if frozen is not None else None

    def __getitem__(self, key: K) -> T:
        return self._live[key]

    def __contains__(self, key: object) -> bool:
        return key in self._live

    def __len__(self) -> int:
        return len(self._live)

    def __iter__(self) -> Iterator[K]:
        return iter(self._live)

    def __setitem__(self, key: K, value: T) -> None:
        self._live[key] = value
        delta = self._delta
        if delta is not None:
            delta[key] = value

    def setdefault(self, key: K, value: T) -> T:
        if key in self._live:
            return self._live[key]
        self[key] = value
        return value

    def values(self) -> Iterator[T]:
        return iter(self._live.values())

    def items(self) -> Iterator[tuple[K, T]]:
        return iter(self._live.items())

    def to_dict(self) -> dict[K, T]:
        """A copy of the map."""
        return dict(self._live)

    def freeze(self) -> FrozenTable[K, T]:
        delta = self._delta
        if delta is None:
            self._frozen = FrozenTable(self._frozen, dict(self._live))
            self._delta = {}
        elif delta or self._frozen is None:
            self._frozen = FrozenTable(self._frozen, delta)
            self._delta = {}
        assert self._frozen is not None
        return self._frozen


# ------------------------------------------------------------------ value records


class Value(Protocol):
    """A named context's value: copied on write once a snapshot shares it."""

    epoch: int

    def copy(self) -> Self: ...


@dataclass(slots=True)
class VertexVal:
    """The unnamed vertex (nothing can reference it)."""

    point: tuple[float, float, float] = (0.0, 0.0, 0.0)
    normal: tuple[float, float, float] | None = None
    has_point: bool = False
    #: Never shared: the unnamed vertex cannot be referenced by geometry.
    shared: bool = False
    epoch: int = field(default=0, compare=False)

    def copy(self) -> VertexVal:
        return VertexVal(self.point, self.normal, self.has_point)


@dataclass(slots=True)
class ColourVal:
    xy: tuple[float, float] = (1 / 3, 1 / 3)
    spectral: bool = False
    epoch: int = field(default=0, compare=False)

    def copy(self) -> ColourVal:
        return ColourVal(self.xy, self.spectral)


@dataclass(slots=True)
class MaterialVal:
    state: MaterialState = field(default_factory=MaterialState)
    #: Where each reflectance/transmittance component was last set.
    where: dict[str, Where] = field(default_factory=dict)
    checked: bool = False
    epoch: int = field(default=0, compare=False)

    def copy(self) -> MaterialVal:
        s = self.state
        st = MaterialState(**{k: getattr(s, k) for k in MaterialState.__dataclass_fields__})
        return MaterialVal(st, dict(self.where), False)

    def fork(self) -> MaterialVal:
        """A copy with the same `checked` flag (copy-on-write, not a template copy)."""
        v = self.copy()
        v.checked = self.checked
        return v


@dataclass(slots=True)
class PhfVal:
    type: str = "Isotropic"
    #: Parameter name → (value, path, start, end).
    params: dict[str, tuple[float, str, int, int]] = field(default_factory=dict)
    type_where: Where | None = None
    checked: bool = False
    epoch: int = field(default=0, compare=False)

    def copy(self) -> PhfVal:
        return PhfVal(self.type, dict(self.params), self.type_where, False)

    def fork(self) -> PhfVal:
        return PhfVal(self.type, dict(self.params), self.type_where, self.checked)


@dataclass(slots=True)
class MpmVal:
    albedo: float = 0.0
    em: float = 0.0
    kt: float = 0.0
    ktgridfile: str | None = None
    albedogridfile: str | None = None
    touched: bool = False
    epoch: int = field(default=0, compare=False)

    def copy(self) -> MpmVal:
        return MpmVal(self.albedo, self.em, self.kt, self.ktgridfile, self.albedogridfile,
                      self.touched)  # fmt: skip


@dataclass(slots=True)
class CamVal:
    eye: tuple[float, ...] | None = None
    center: tuple[float, ...] | None = None
    up: tuple[float, ...] | None = None
    view: tuple[float, ...] | None = None
    where: dict[str, Where] = field(default_factory=dict)
    epoch: int = field(default=0, compare=False)

    def copy(self) -> CamVal:
        return CamVal(self.eye, self.center, self.up, self.view, dict(self.where))


@dataclass(slots=True)
class CurveVal:
    deg: int | None = None
    knots: list[float] | None = None
    cvs: list[str] | None = None
    where: dict[str, Where] = field(default_factory=dict)
    epoch: int = field(default=0, compare=False)

    def copy(self) -> CurveVal:
        return CurveVal(self.deg, self.knots, self.cvs, dict(self.where))


@dataclass(slots=True)
class PcurveVal:
    pre: str = "PRE_CONSTANT"
    post: str = "POST_CONSTANT"
    cvs: list[str] | None = None
    epoch: int = field(default=0, compare=False)

    def copy(self) -> PcurveVal:
        return PcurveVal(self.pre, self.post, self.cvs)


@dataclass(slots=True)
class PointVal:
    """A cv (x y z w), pv (keyframe) or texture value."""

    values: tuple[float | str, ...] = ()
    epoch: int = field(default=0, compare=False)

    def copy(self) -> PointVal:
        return PointVal(self.values)


# ------------------------------------------------------------------ definitions


class _Located:
    """The range of a definition's name word, computed on demand (most are never reported)."""

    __slots__ = ()
    node: Node
    word: int

    def _name_span(self) -> tuple[int, int]:
        # Not cached: an incremental re-parse moves the node in place (and drops its spans).
        w = self.node.word_span(self.word)
        return (w.start, w.end)

    @property
    def start(self) -> int:
        return self._name_span()[0]

    @property
    def end(self) -> int:
        return self._name_span()[1]


class Definition(_Located, Generic[V]):
    """A named context as defined by one entity."""

    __slots__ = ("space", "name", "path", "node", "word", "value", "used", "in_root", "epoch")

    def __init__(self, space: str, name: str, path: str, node: Node, word: int, value: V,
                 in_root: bool = True, epoch: int = 0) -> None:  # fmt: skip
        self.space, self.name, self.path, self.node, self.word = space, name, path, node, word
        self.value = value
        self.used = False
        self.in_root = in_root
        self.epoch = epoch

    def fork(self, value: V, epoch: int) -> Definition[V]:
        d = Definition(self.space, self.name, self.path, self.node, self.word, value,
                       self.in_root, epoch)  # fmt: skip
        d.used = self.used
        return d

    def __eq__(self, other: object) -> bool:
        if self is other:
            return True
        if not isinstance(other, Definition):
            return NotImplemented
        return (self.name == other.name and self.space == other.space
                and self.path == other.path and self.word == other.word
                and self.used == other.used and self.in_root == other.in_root
                and self.node.start == other.node.start and self.node.words == other.node.words
                and self.value == other.value)  # fmt: skip

    __hash__ = object.__hash__


#: The bits of `VertexDef.flags`; `HELD`: used and shared, as every vertex a face uses is.
USED, SHARED, IN_ROOT, HAS_POINT = 1, 2, 4, 8
HELD = USED | SHARED


class _Bit:
    """A bool kept as one bit of its instance's `flags`."""

    __slots__ = ("bit",)

    def __init__(self, bit: int) -> None:
        self.bit = bit

    @overload
    def __get__(self, obj: None, owner: type) -> _Bit: ...
    @overload
    def __get__(self, obj: VertexDef, owner: type) -> bool: ...
    def __get__(self, obj: VertexDef | None, owner: type) -> _Bit | bool:
        return self if obj is None else obj.flags & self.bit != 0

    def __set__(self, obj: VertexDef, on: bool) -> None:
        obj.flags = obj.flags | self.bit if on else obj.flags & ~self.bit


class VertexDef(Vertex, _Located):
    """A named vertex: its definition and its current value in one object.

    Geometry keeps references to the vertices it uses (as `Vertex` records), so the object is
    copied on write: once `shared` (or from an older epoch), the next `p` or `n` makes a new
    one (mgflib copies values at the moment of use; later changes must not reach geometry
    already emitted).
    """

    # No more slots than these: a scene of a million vertices holds a million of them, so
    # the four flags (`used`, `shared`, `in_root`, `has_point`) share one (24 bytes less each).
    __slots__ = ("path", "node", "word", "epoch", "flags")
    space = "vertex"

    def __init__(self, name: str, path: str, node: Node, word: int, in_root: bool,
                 point: tuple[float, float, float] = (0.0, 0.0, 0.0),
                 normal: tuple[float, float, float] | None = None,
                 has_point: bool = False, epoch: int = 0) -> None:  # fmt: skip
        self.name, self.point, self.normal = name, point, normal
        self.path, self.node, self.word = path, node, word
        self.flags = (IN_ROOT if in_root else 0) | (HAS_POINT if has_point else 0)
        self.epoch = epoch

    used = _Bit(USED)
    #: Geometry holds the vertex (the next `p` or `n` forks it).
    shared = _Bit(SHARED)
    in_root = _Bit(IN_ROOT)
    has_point = _Bit(HAS_POINT)

    @property
    def value(self) -> VertexDef:
        return self

    def copy(self) -> VertexVal:
        return VertexVal(self.point, self.normal, self.has_point)

    def fork(self, epoch: int = 0) -> VertexDef:
        """A writable copy carrying the same definition."""
        v = VertexDef(self.name, self.path, self.node, self.word, self.in_root, self.point,
                      self.normal, self.has_point, epoch)  # fmt: skip
        v.used = self.used
        return v

    def __eq__(self, other: object) -> bool:
        if self is other:
            return True
        if not isinstance(other, VertexDef):
            return NotImplemented
        return (self.name == other.name and self.point == other.point
                and self.normal == other.normal and self.has_point == other.has_point
                and self.path == other.path and self.word == other.word
                and self.used == other.used and self.shared == other.shared
                and self.in_root == other.in_root and self.node.start == other.node.start
                and self.node.words == other.node.words)  # fmt: skip

    __hash__ = object.__hash__


# ------------------------------------------------------------------ name spaces


class _Epoch:
    """The snapshot generation shared by all name spaces of one `Contexts`."""

    __slots__ = ("now",)

    def __init__(self, now: int = 1) -> None:
        self.now = now


class Namespace(Generic[V]):
    """One named context: its definitions and the current value (named or unnamed)."""

    __slots__ = ("space", "label", "keyword", "factory", "defs", "shadowed", "value", "name",
                 "definition", "_epoch")  # fmt: skip

    def __init__(self, space: str, label: str, keyword: str, factory: type[V],
                 epoch: _Epoch) -> None:  # fmt: skip
        self.space, self.label, self.keyword, self.factory = space, label, keyword, factory
        self._epoch = epoch
        #: The last definition of each name.
        self.defs: Table[str, Definition[V]] = Table()
        #: Definitions a later one of the same name replaced, newest first (for MG unused).
        self.shadowed: Shadowed | None = None
        self.value: V = self.fresh()
        self.name: str | None = None
        self.definition: Definition[V] | None = None

    @property
    def epoch(self) -> int:
        return self._epoch.now

    def fresh(self) -> V:
        v = self.factory()
        v.epoch = self._epoch.now
        return v

    def new(self, name: str, path: str, node: Node, word: int, value: V,
            in_root: bool) -> Definition[V]:  # fmt: skip
        """A definition of this space (not entered yet: see `define`)."""
        return Definition(self.space, name, path, node, word, value, in_root, self._epoch.now)

    def reset(self) -> None:
        """Select the unnamed context, with default values (`c`, `m`, ... alone)."""
        self.value, self.name, self.definition = self.fresh(), None, None

    def select(self, d: Definition[V]) -> None:
        self.value, self.name, self.definition = d.value, d.name, d

    def define(self, d: Definition[V]) -> Definition[V] | None:
        """Enter a new definition and make it current; returns the one it replaces."""
        prev = self.defs.get(d.name)
        if prev is not None:
            self.shadowed = Shadowed(prev, self.shadowed)
        self.defs[d.name] = d
        self.select(d)
        return prev

    def writable(self) -> V:
        """The current value, forked first if a snapshot shares it."""
        v = self.value
        now = self._epoch.now
        if v.epoch == now:
            return v
        fork = getattr(v, "fork", None)
        nv: V = fork() if fork is not None else v.copy()
        nv.epoch = now
        self.value = nv
        d = self.definition
        if d is not None:
            nd = d.fork(nv, now)
            self.defs[d.name] = nd
            self.definition = nd
        return nv

    def use(self, d: Definition[V]) -> Definition[V]:
        """Mark a definition used (forking it if a snapshot shares it); returns the live one."""
        if d.used:
            return d
        if d.epoch != self._epoch.now and self.defs.get(d.name) is d:
            nd = d.fork(d.value, self._epoch.now)
            self.defs[d.name] = nd
            if self.definition is d:
                self.definition = nd
            d = nd
        d.used = True
        return d

    def use_current(self) -> None:
        d = self.definition
        if d is not None and not d.used:
            self.use(d)

    def all_definitions(self) -> Iterator[Definition[V]]:
        """Every definition made, the replaced ones included."""
        yield from self.defs.values()
        s = self.shadowed
        while s is not None:
            yield s.definition
            s = s.rest

    def freeze(self) -> NamespaceSnapshot:
        return NamespaceSnapshot(self.defs.freeze(), self.shadowed, self.value, self.name,
                                 self.definition)  # fmt: skip

    def thaw(self, s: NamespaceSnapshot) -> None:
        self.defs = Table(s.defs)
        self.shadowed, self.value, self.name, self.definition = (
            s.shadowed, s.value, s.name, s.definition)  # fmt: skip


class VertexSpace:
    """The vertex name space: definitions are their own values (`VertexDef`)."""

    __slots__ = ("defs", "value", "name", "_epoch")
    space = "vertex"
    label = "vertex"
    keyword = "v"

    def __init__(self, epoch: _Epoch) -> None:
        self._epoch = epoch
        self.defs: Table[str, VertexDef] = Table()
        self.value: VertexDef | VertexVal = VertexVal(epoch=epoch.now)
        self.name: str | None = None

    @property
    def definition(self) -> VertexDef | None:
        v = self.value
        return v if type(v) is VertexDef else None

    @property
    def epoch(self) -> int:
        return self._epoch.now

    def fresh(self) -> VertexVal:
        return VertexVal(epoch=self._epoch.now)

    def reset(self) -> None:
        self.value, self.name = self.fresh(), None

    def select(self, d: VertexDef) -> None:
        self.value, self.name = d, d.name

    def define(self, d: VertexDef) -> None:
        self.defs[d.name] = d
        self.value, self.name = d, d.name  # `select`, inline: one call per vertex less

    def writable(self) -> VertexDef | VertexVal:
        """The current vertex, forked first if geometry or a snapshot holds it."""
        v = self.value
        if type(v) is VertexDef and (v.flags & SHARED or v.epoch != self._epoch.now):
            v = v.fork(self._epoch.now)
            self.defs[v.name] = v
            self.value = v
        elif v.epoch != self._epoch.now:
            v = v.copy()
            v.epoch = self._epoch.now
            self.value = v
        return v

    def use(self, d: VertexDef, share: bool = False) -> VertexDef:
        """Mark a vertex used; `share`: geometry holds it from now on (copied on write)."""
        flags = d.flags
        if flags & USED and (flags & SHARED or not share):
            return d
        if d.epoch != self._epoch.now and self.defs.get(d.name) is d:
            nd = d.fork(self._epoch.now)
            nd.shared = d.shared
            self.defs[d.name] = nd
            if self.value is d:
                self.value = nd
            d = nd
        d.flags |= HELD if share else USED
        return d

    def freeze(self) -> NamespaceSnapshot:
        return NamespaceSnapshot(self.defs.freeze(), None, self.value, self.name, None)

    def thaw(self, s: NamespaceSnapshot) -> None:
        self.defs = Table(s.defs)
        self.value, self.name = s.value, s.name


class Space(Protocol):
    """What name-space-generic code (the four forms of a context entity) may use."""

    @property
    def space(self) -> str: ...

    @property
    def label(self) -> str: ...

    @property
    def defs(self) -> Table[str, Any]: ...

    def fresh(self) -> Any: ...

    def reset(self) -> None: ...

    def select(self, d: Any) -> None: ...

    def use(self, d: Any) -> Any: ...


@dataclass(frozen=True, slots=True)
class Shadowed:
    """A persistent list of replaced definitions (snapshots share its tail)."""

    definition: Definition[Any]
    rest: Shadowed | None

    def __iter__(self) -> Iterator[Definition[Any]]:
        s: Shadowed | None = self
        while s is not None:
            yield s.definition
            s = s.rest


def _same_list(a: Shadowed | None, b: Shadowed | None) -> bool:
    while a is not b:
        if a is None or b is None or a.definition != b.definition:
            return False
        a, b = a.rest, b.rest
    return True


@dataclass(frozen=True, slots=True, eq=False)
class NamespaceSnapshot:
    defs: FrozenTable[str, Any]
    shadowed: Shadowed | None
    value: Any
    name: str | None
    definition: Any

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, NamespaceSnapshot):
            return NotImplemented
        return (self.name == other.name and self.defs == other.defs
                and (self.value is other.value or self.value == other.value)
                and _same_list(self.shadowed, other.shadowed))  # fmt: skip

    __hash__ = None  # type: ignore[assignment]  # compared by value


# ------------------------------------------------------------------ hierarchical contexts


@dataclass(slots=True)
class Frame:
    """An open hierarchical context: `o name` or `xf ...`."""

    kind: str  # "o" or "xf"
    path: str
    start: int
    end: int
    #: The world in force when the frame was pushed (restored when it closes).
    world: World | None = None
    mirrored: bool = False
    is_array: bool = False
    name: str = ""


@dataclass(slots=True)
class Channel:
    """An MGFE `channel` entity, checked once the whole scene is read."""

    path: str
    start: int
    end: int
    words: tuple[str, ...]
    roles: tuple[str, ...]
    chain: tuple[tuple[str, int], ...]


def _same_world(a: World, b: World) -> bool:
    if a is b:
        return True
    return len(a) == len(b) and all(
        x[1] == y[1] and x[2] == y[2] and (x[0] is y[0] or np.array_equal(x[0], y[0]))
        for x, y in zip(a, b, strict=True)
    )


# ------------------------------------------------------------------ the whole state


@dataclass
class Outputs:
    """What the checker produced so far (append-only)."""

    diagnostics: list[Diagnostic] = field(default_factory=list)
    primitives: list[Primitive] = field(default_factory=list)


class Contexts:
    """Every piece of state the checker reads or writes while walking a scene."""

    def __init__(self) -> None:
        self._epoch = _Epoch()
        e = self._epoch
        self.vertex = VertexSpace(e)
        self.colour = Namespace("colour", "colour", "c", ColourVal, e)
        self.material = Namespace("material", "material", "m", MaterialVal, e)
        self.phf = Namespace("phf", "phase function", "phf", PhfVal, e)
        self.mpm = Namespace("mpm", "medium", "mpm", MpmVal, e)
        self.cam = Namespace("cam", "camera", "cam", CamVal, e)
        self.curve = Namespace("curve", "curve", "curve", CurveVal, e)
        self.pcurve = Namespace("pcurve", "pcurve", "pcurve", PcurveVal, e)
        self.cv = Namespace("cv", "cv point", "cv", PointVal, e)
        self.pv = Namespace("pv", "pv keyframe", "pv", PointVal, e)
        self.texture = Namespace("texture", "texture", "texture", PointVal, e)
        #: Open `o` / `xf` frames, innermost last.
        self.frames: list[Frame] = []
        self.world: World = [(IDENTITY, (), False)]
        self.mirrored = False
        #: Object name → where it was first opened.
        self.objects: Table[str, Where] = Table()
        #: Camera name ("" for the unnamed one) → its latest value.
        self.cameras: Table[str, CamVal] = Table()
        self.channels: list[Channel] = []
        #: "curve" or "pcurve": which one a `cvs` line fills ("" before either).
        self.curve_focus = ""
        #: Bounds already reported (each once per root).
        self.truncated = False
        self.include_visits = 0
        self.visits_reported = False
        #: Array budgets spent (instance matrices, primitives made by arrays): only arrays
        #: move them, so an edit elsewhere leaves the states comparable.
        self.matrices = 0
        self.array_prims = 0
        self.out = Outputs()

    @property
    def named(self) -> tuple[Namespace[Any], ...]:
        """The name spaces other than vertices, in the entity table's order."""
        return (self.colour, self.material, self.phf, self.mpm, self.cam, self.curve,
                self.pcurve, self.cv, self.pv, self.texture)  # fmt: skip

    def spaces(self) -> tuple[VertexSpace | Namespace[Any], ...]:
        return (self.vertex, *self.named)

    def space(self, keyword: str) -> Namespace[Any]:
        """The name space a selecting keyword (`c`, `m`, `phf`, ...) names; not `v`."""
        ns: Namespace[Any] = getattr(self, _SPACE_OF_KEYWORD[keyword])
        return ns

    def by_space(self, space: str) -> Any:
        """A name space by its name (`vertex`, `colour`, `material`, `phf`, ...)."""
        return getattr(self, space)

    def snapshot(self) -> Snapshot:
        """The state as it stands, sharing everything with the live state (copy on write)."""
        s = Snapshot(
            spaces=tuple(ns.freeze() for ns in self.spaces()),
            frames=tuple(self.frames),
            world=self.world,
            mirrored=self.mirrored,
            objects=self.objects.freeze(),
            cameras=self.cameras.freeze(),
            channels=tuple(self.channels),
            curve_focus=self.curve_focus,
            counters=(
                self.truncated,
                self.include_visits,
                self.visits_reported,
                self.matrices,
                self.array_prims,
            ),  # fmt: skip
            outputs=(self.out, len(self.out.diagnostics), len(self.out.primitives)),
            epoch=self._epoch.now,
        )
        self._epoch.now += 1
        return s


#: Name space (attribute of `Contexts`) by selecting keyword.
_SPACE_OF_KEYWORD = {
    "v": "vertex", "c": "colour", "m": "material", "phf": "phf", "mpm": "mpm", "cam": "cam",
    "curve": "curve", "pcurve": "pcurve", "cv": "cv", "pv": "pv", "texture": "texture",
}  # fmt: skip


@dataclass(frozen=True, slots=True, eq=False)
class Snapshot:
    """A frozen `Contexts`; `==` compares states, `restore()` makes a live copy."""

    spaces: tuple[NamespaceSnapshot, ...]
    frames: tuple[Frame, ...]
    world: World
    mirrored: bool
    objects: FrozenTable[str, Where]
    cameras: FrozenTable[str, CamVal]
    channels: tuple[Channel, ...]
    curve_focus: str
    counters: tuple[bool, int, bool, int, int]
    #: The outputs object and its lengths when the snapshot was taken.
    outputs: tuple[Outputs, int, int]
    #: Records of this epoch or older are shared with the snapshot (copied on write).
    epoch: int

    def __eq__(self, other: object) -> bool:
        """Equal states (outputs are not compared: they follow from the state and the text)."""
        if not isinstance(other, Snapshot):
            return NotImplemented
        return (
            self.curve_focus == other.curve_focus
            and self.mirrored == other.mirrored
            and self.counters == other.counters
            and len(self.frames) == len(other.frames)
            and all(_same_frame(a, b) for a, b in zip(self.frames, other.frames, strict=True))
            and _same_world(self.world, other.world)
            and self.channels == other.channels
            and self.objects == other.objects
            and self.cameras == other.cameras
            and self.spaces == other.spaces
        )

    __hash__ = None  # type: ignore[assignment]  # compared by value

    def restore(self) -> Contexts:
        """A live `Contexts` in this state (O(size) once; later snapshots share again)."""
        c = Contexts()
        c._epoch.now = self.epoch + 1
        for ns, s in zip(c.spaces(), self.spaces, strict=True):
            ns.thaw(s)
        c.frames = list(self.frames)
        c.world = self.world
        c.mirrored = self.mirrored
        c.objects = Table(self.objects)
        c.cameras = Table(self.cameras)
        c.channels = list(self.channels)
        c.curve_focus = self.curve_focus
        (c.truncated, c.include_visits, c.visits_reported, c.matrices,
         c.array_prims) = self.counters  # fmt: skip
        out, nd, npr = self.outputs
        c.out = Outputs(out.diagnostics[:nd], out.primitives[:npr])
        return c


def _same_frame(a: Frame, b: Frame) -> bool:
    if a is b:
        return True
    return (a.kind, a.path, a.name, a.mirrored, a.is_array) == (
        b.kind, b.path, b.name, b.mirrored, b.is_array) and (
        a.world is b.world or (a.world is not None and b.world is not None
                               and _same_world(a.world, b.world)))  # fmt: skip
