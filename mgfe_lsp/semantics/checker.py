"""The semantic checker: walks the entities of a scene the way an MGF interpreter would.

One `Checker` walks one root file and everything it includes, in order, with the context model
of MGF (named contexts v/c/m and MGFE's, hierarchical o/xf) and reports what is wrong. Arrays are
not re-read as mgflib does: the body is checked once and geometry inside it is placed once per
instance. Includes are followed in place; included files get their own per-file balance checks
and their diagnostics carry the include chain.

`check_files` checks a whole set of files: files that others include are checked in the context
of their includers (so names an includer defines resolve), files nothing includes are roots.
"""

from __future__ import annotations

import itertools
import os
import re
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import PurePosixPath

import numpy as np

from mgfe_lsp import util
from mgfe_lsp.diagnostics import Diagnostic, Related, Rule, Severity
from mgfe_lsp.entities import ENTITIES, is_name, is_number
from mgfe_lsp.semantics import rules as R
from mgfe_lsp.semantics import values as V
from mgfe_lsp.semantics.loader import Loader, norm
from mgfe_lsp.semantics.scene import IDENTITY, MaterialState, Primitive, Vertex
from mgfe_lsp.semantics.transforms import ARRAY_EXPLOSION, Xform, parse_xform
from mgfe_lsp.syntax.tree import Kind, Node, ParseResult
from mgfe_lsp.util import gc_paused

MAX_INCLUDE_DEPTH = 32
#: Included files read per root file; a dense include graph has exponentially many paths.
MAX_INCLUDE_VISITS = 2_000
MAX_INSTANCES = 10_000
MAX_PRIMITIVES = 500_000

#: Name spaces of the named contexts, by selecting keyword.
SPACES = {
    "v": "vertex", "c": "colour", "m": "material", "phf": "phf", "mpm": "mpm", "cam": "cam",
    "curve": "curve", "pcurve": "pcurve", "cv": "cv", "pv": "pv", "texture": "texture",
}  # fmt: skip
_UNDEFINED_RULE = {"vertex": R.UNDEFINED_VERTEX, "colour": R.UNDEFINED_COLOUR,
                   "material": R.UNDEFINED_MATERIAL}  # fmt: skip
#: Spaces whose definitions are reported when never used.
_REPORT_UNUSED = {"vertex", "colour", "material", "phf", "mpm", "curve", "pcurve", "cv", "pv"}


class _Located:
    """The range of a definition's name word, computed on demand (most are never reported)."""

    __slots__ = ()
    node: Node
    word: int
    _span: tuple[int, int] | None

    def _name_span(self) -> tuple[int, int]:
        if self._span is None:
            w = self.node.word_spans()[self.word]
            self._span = (w.start, w.end)
        return self._span

    @property
    def start(self) -> int:
        return self._name_span()[0]

    @property
    def end(self) -> int:
        return self._name_span()[1]


class Definition(_Located):
    """A named context as defined by one entity."""

    __slots__ = ("space", "name", "path", "node", "word", "value", "used", "in_root", "_span")

    def __init__(self, space: str, name: str, path: str, node: Node, word: int, value: object,
                 in_root: bool = True) -> None:  # fmt: skip
        self.space, self.name, self.path, self.node, self.word = space, name, path, node, word
        self.value = value
        self.used = False
        self.in_root = in_root
        self._span: tuple[int, int] | None = None


class VertexDef(Vertex, _Located):
    """A named vertex: its definition and its current value in one object.

    Geometry keeps references to the vertices it uses (as `Vertex` records), so the object is
    copied on write: once `shared`, the next `p` or `n` makes a new one (mgflib copies values
    at the moment of use, and later changes must not reach geometry already emitted).
    """

    __slots__ = ("path", "node", "word", "used", "in_root", "_span", "has_point", "shared")
    space = "vertex"

    def __init__(self, name: str, path: str, node: Node, word: int, in_root: bool,
                 point: tuple[float, float, float] = (0.0, 0.0, 0.0),
                 normal: tuple[float, float, float] | None = None,
                 has_point: bool = False) -> None:  # fmt: skip
        self.name, self.point, self.normal = name, point, normal
        self.path, self.node, self.word, self.in_root = path, node, word, in_root
        self.used = False
        self._span = None
        self.has_point = has_point
        self.shared = False

    @property
    def value(self) -> VertexDef:
        return self

    def copy(self) -> VertexVal:
        return VertexVal(self.point, self.normal, self.has_point)

    def fork(self) -> VertexDef:
        """A writable copy carrying the same definition (used when `shared`)."""
        v = VertexDef(self.name, self.path, self.node, self.word, self.in_root, self.point,
                      self.normal, self.has_point)  # fmt: skip
        v.used = self.used
        v._span = self._span
        return v


@dataclass(slots=True)
class VertexVal:
    point: tuple[float, float, float] = (0.0, 0.0, 0.0)
    normal: tuple[float, float, float] | None = None
    has_point: bool = False
    #: Never shared: the unnamed vertex cannot be referenced by geometry.
    shared: bool = False

    def copy(self) -> VertexVal:
        return VertexVal(self.point, self.normal, self.has_point)


@dataclass(slots=True)
class ColourVal:
    xy: tuple[float, float] = (1 / 3, 1 / 3)
    spectral: bool = False

    def copy(self) -> ColourVal:
        return ColourVal(self.xy, self.spectral)


@dataclass(slots=True)
class MaterialVal:
    state: MaterialState = field(default_factory=MaterialState)
    #: Where each reflectance/transmittance component was last set: (path, start, end).
    where: dict[str, tuple[str, int, int]] = field(default_factory=dict)
    checked: bool = False

    def copy(self) -> MaterialVal:
        s = self.state
        st = MaterialState(**{k: getattr(s, k) for k in MaterialState.__dataclass_fields__})
        return MaterialVal(st, dict(self.where), False)


@dataclass(slots=True)
class PhfVal:
    type: str = "Isotropic"
    params: dict[str, tuple[float, str, int, int]] = field(default_factory=dict)
    type_where: tuple[str, int, int] | None = None
    checked: bool = False

    def copy(self) -> PhfVal:
        return PhfVal(self.type, dict(self.params), self.type_where, False)


@dataclass(slots=True)
class MpmVal:
    albedo: float = 0.0
    em: float = 0.0
    kt: float = 0.0
    ktgridfile: str | None = None
    albedogridfile: str | None = None
    touched: bool = False

    def copy(self) -> MpmVal:
        return MpmVal(self.albedo, self.em, self.kt, self.ktgridfile, self.albedogridfile,
                      self.touched)  # fmt: skip


@dataclass(slots=True)
class CamVal:
    eye: tuple[float, float, float] | None = None
    center: tuple[float, float, float] | None = None
    up: tuple[float, float, float] | None = None
    view: tuple[float, float] | None = None
    where: dict[str, tuple[str, int, int]] = field(default_factory=dict)

    def copy(self) -> CamVal:
        return CamVal(self.eye, self.center, self.up, self.view, dict(self.where))


@dataclass(slots=True)
class CurveVal:
    deg: int | None = None
    knots: list[float] | None = None
    cvs: list[str] | None = None
    where: dict[str, tuple[str, int, int]] = field(default_factory=dict)

    def copy(self) -> CurveVal:
        return CurveVal(self.deg, self.knots, self.cvs, dict(self.where))


@dataclass(slots=True)
class PcurveVal:
    pre: str = "PRE_CONSTANT"
    post: str = "POST_CONSTANT"
    cvs: list[str] | None = None

    def copy(self) -> PcurveVal:
        return PcurveVal(self.pre, self.post, self.cvs)


@dataclass(slots=True)
class PointVal:
    """A cv (x y z w) or pv (keyframe) value."""

    values: tuple = ()

    def copy(self) -> PointVal:
        return PointVal(self.values)


_FACTORY: dict[str, Callable[[], object]] = {
    "vertex": VertexVal, "colour": ColourVal, "material": MaterialVal, "phf": PhfVal,
    "mpm": MpmVal, "cam": CamVal, "curve": CurveVal, "pcurve": PcurveVal, "cv": PointVal,
    "pv": PointVal, "texture": PointVal,
}  # fmt: skip


@dataclass(slots=True)
class _Frame:
    """An open hierarchical context: `o name` or `xf ...`."""

    kind: str  # "o" or "xf"
    path: str
    start: int
    end: int
    world: list[tuple[np.ndarray, tuple[int, ...], bool]] | None = None
    mirrored: bool = False
    is_array: bool = False
    name: str = ""


@dataclass(slots=True)
class _FileState:
    path: str
    parse: ParseResult
    frames_at_entry: int
    chain: tuple[tuple[str, int], ...]


@dataclass
class Event:
    """What a parser-API handler sees for one entity (see mgfe_lsp.semantics.api)."""

    keyword: str
    args: tuple[str, ...]
    path: str
    node: Node
    checker: Checker


@dataclass
class CheckResult:
    diagnostics: list[Diagnostic]
    parses: dict[str, ParseResult]
    primitives: list[Primitive]
    #: Files reached only through includes (checked in context).
    fragments: set[str]
    roots: list[str]
    #: Definitions by space and name (the last definition of each name wins).
    definitions: dict[str, dict[str, Definition]]
    object_names: set[str]
    cameras: dict[str, CamVal]


class Checker:
    def __init__(
        self,
        loader: Loader,
        *,
        collect: bool = True,
        listener: Callable[[Event], None] | None = None,
        max_instances: int = MAX_INSTANCES,
    ) -> None:
        self.loader = loader
        self.collect = collect
        self.listener = listener
        self.max_instances = max_instances
        self.diags: list[Diagnostic] = []
        self.prims: list[Primitive] = []
        self.parses: dict[str, ParseResult] = {}
        self.defs: dict[str, dict[str, Definition]] = {s: {} for s in _FACTORY}
        self.all_defs: list[Definition] = []
        self.current: dict[str, object] = {s: f() for s, f in _FACTORY.items()}
        self.current_name: dict[str, str | None] = dict.fromkeys(_FACTORY)
        self.current_def: dict[str, Definition | None] = dict.fromkeys(_FACTORY)
        self.frames: list[_Frame] = []
        #: (world matrix, array instance, mirrored) for each instance in force.
        self.world: list[tuple[np.ndarray, tuple[int, ...], bool]] = [(IDENTITY, (), False)]
        self.mirrored = False
        self.file_stack: list[_FileState] = []
        self.object_names: dict[str, tuple[str, int, int]] = {}
        self.channels: list[tuple[str, int, int, tuple[str, ...], tuple[str, ...], tuple]] = []
        self.cameras: dict[str, CamVal] = {}
        self.curve_focus: str = ""  # "curve" or "pcurve": which one `cvs` fills
        self._truncated = False
        self._visits = 0
        self._visits_reported = False
        self._handlers: dict[str, Callable[[Node, tuple[str, ...]], None]] = {}
        for kw in ENTITIES:
            h = getattr(self, f"_e_{_ident(kw)}", None)
            if h is not None:
                self._handlers[kw] = h

    # ------------------------------------------------------------------ reporting
    @property
    def path(self) -> str:
        return self.file_stack[-1].path

    @property
    def medium_active(self) -> bool:
        """A participating medium is selected (named, or the unnamed one was given values)."""
        return self.current_name["mpm"] is not None or self.current["mpm"].touched  # type: ignore[attr-defined]

    def report(self, rule: Rule, message: str, start: int, end: int, *,
               related: Iterable[Related] = (), severity: Severity | None = None,
               path: str | None = None) -> None:  # fmt: skip
        fs = self.file_stack[-1] if self.file_stack else None
        p = path if path is not None else (fs.path if fs else "")
        chain = fs.chain if fs and p == fs.path else ()
        self.diags.append(
            Diagnostic(
                rule, message, start, end, p, severity=severity, related=tuple(related), chain=chain
            )  # fmt: skip
        )

    def at_word(self, node: Node, index: int, rule: Rule, message: str, **kw) -> None:
        ws = node.word_spans()
        w = ws[min(index, len(ws) - 1)]
        self.report(rule, message, w.start, w.end, **kw)

    def at_node(self, node: Node, rule: Rule, message: str, **kw) -> None:
        ws = node.word_spans()
        self.report(rule, message, ws[0].start, ws[-1].end, **kw)

    # ------------------------------------------------------------------ walking
    def check_root(self, path: str) -> None:
        with gc_paused():
            self._walk_file(norm(path), chain=())
            self._finish()

    def _walk_file(self, path: str, chain: tuple[tuple[str, int], ...]) -> bool:
        parse = self.loader.parse(path)
        if parse is None:
            return False
        self.parses[path] = parse
        fs = _FileState(path, parse, len(self.frames), chain)
        self.file_stack.append(fs)
        self.diags.extend(_with_chain(d, chain) for d in parse.diagnostics)
        handlers = self._handlers
        listener = self.listener
        entity, error = Kind.ENTITY, Kind.ERROR
        for node in parse.nodes:
            kind = node.kind
            if kind is not entity:
                if kind is error:
                    self._recover(node)
                continue
            words = node.words
            h = handlers.get(words[0])
            if h is not None:
                h(node, words)
            if listener is not None:
                listener(Event(words[0], words[1:], path, node, self))
        self._close_file(fs)
        self.file_stack.pop()
        return True

    def _recover(self, node: Node) -> None:
        """Keep going after a syntax error without a cascade of follow-on errors.

        A broken `xf`/`o` still opens its context (so its closing line matches), a broken
        `v name = ...` still defines `name` (so later references to it are not reported again),
        and three bare numbers in a vertex definition are read as its position.
        """
        words = node.words
        kw = words[0]
        if len(words) == 3 and kw not in ENTITIES and all(is_number(w) for w in words):
            # `0 0 0` where `p 0 0 0` was meant (MG103): read it as the position it is.
            if self.current_name["vertex"] is not None and not self.current["vertex"].has_point:
                self._e_p(node, ("p", *words))
            return
        if kw not in ENTITIES or len(words) < 2:
            return
        ws = node.word_spans()
        if kw in ("xf", "o"):
            self.frames.append(_Frame(kw, self.path, ws[0].start, ws[-1].end, world=self.world,
                                      mirrored=self.mirrored, name=words[1]))  # fmt: skip
            if kw == "o":
                self.object_names.setdefault(words[1], (self.path, ws[1].start, ws[1].end))
        elif kw in SPACES and len(words) >= 3 and words[2] == "=" and is_name(words[1]):
            space = SPACES[kw]
            if words[1] not in self.defs[space]:
                d = self._define(space, words[1], _FACTORY[space](), node)
                d.used = True

    def _close_file(self, fs: _FileState) -> None:
        included = len(self.file_stack) > 1
        while len(self.frames) > fs.frames_at_entry:
            fr = self.frames.pop()
            if fr.path == fs.path:
                what = "`xf`" if fr.kind == "xf" else f"object `{fr.name}`"
                if included:
                    self.report(
                        R.UNBALANCED_INCLUDE,
                        f"{what} opened here is never closed in this "
                        "included file (mgflib loops for ever on it)",
                        fr.start,
                        fr.end,
                    )
                else:
                    self.report(R.UNCLOSED_CONTEXT, f"{what} opened here is still open at the end "
                                "of the file", fr.start, fr.end)  # fmt: skip
            self._restore_world(fr)

    def _finish(self) -> None:
        for v in self.defs["vertex"].values():
            if not v.used and v.in_root:
                self.diags.append(Diagnostic(R.UNUSED_DEFINITION, f"vertex `{v.name}` is defined "
                                             "but never used", v.start, v.end, v.path))  # fmt: skip
        for d in self.all_defs:
            if d.used or not d.in_root or d.space not in _REPORT_UNUSED:
                continue
            self.diags.append(
                Diagnostic(
                    R.UNUSED_DEFINITION,
                    f"{_SPACE_LABEL[d.space]} `{d.name}` is defined but never used",
                    d.start,
                    d.end,
                    d.path,
                )
            )
        seen: dict[tuple[str, str], tuple[str, int, int]] = {}
        for path, start, end, words, _roles, chain in self.channels:
            obj, ctype = words[1], words[2]
            if obj not in self.object_names:
                self.diags.append(Diagnostic(R.CHANNEL_OBJECT, f"no object `{obj}` in the scene "
                                             "(define it with `o " + obj + "`)", start, end, path,
                                             chain=chain))  # fmt: skip
            key = (obj, ctype)
            if key in seen:
                p0, s0, e0 = seen[key]
                self.diags.append(Diagnostic(
                    R.CHANNEL_DUPLICATE, f"a second {ctype} channel for `{obj}`", start, end, path,
                    related=(Related(p0, s0, e0, "first channel"),), chain=chain))  # fmt: skip
            else:
                seen[key] = (path, start, end)

    # ------------------------------------------------------------------ named contexts
    def lookup(self, space: str, name: str, node: Node, index: int, *, kind: str = "") -> (
            Definition | None):  # fmt: skip
        d = self.defs[space].get(name)
        if d is None:
            rule = _UNDEFINED_RULE.get(space, R.UNDEFINED_NAME)
            label = kind or _SPACE_LABEL[space]
            self.at_word(node, index, rule, f"undefined {label} `{name}`")
            return None
        d.used = True
        return d

    def _context(self, node: Node, words: tuple[str, ...]) -> None:
        """The four forms of `v`, `c`, `m`, `phf`, `mpm`, `cam`, `curve`, `pcurve`, ..."""
        space = SPACES[words[0]]
        n = len(words)
        if n == 3 and space == "vertex":
            # `v name =`, by far the most common definition: the shortest path.
            if words[1][0] == "_":
                self.at_word(node, 1, R.RESERVED_NAME, f"`{words[1]}`: names starting with `_` "
                             "are reserved for the parser's own vertices")  # fmt: skip
            self._define_vertex(words[1], node, None)
            return
        if space in ("curve", "pcurve"):
            self.curve_focus = space
        if n == 1:
            self.current[space] = _FACTORY[space]()
            self.current_name[space] = None
            self.current_def[space] = None
            return
        name = words[1]
        if n == 2:
            d = self.lookup(space, name, node, 1)
            if d is not None:
                self.current[space] = d.value
                self.current_name[space] = name
                self.current_def[space] = d
            return
        if name.startswith("_"):
            self.at_word(node, 1, R.RESERVED_NAME, f"`{name}`: names starting with `_` are "
                         "reserved for the parser's own vertices")  # fmt: skip
        if n == 4:
            tname = words[3]
            if tname == name:
                prev = self.defs[space].get(name)
                if prev is None:
                    self.at_word(node, 3, R.SELF_TEMPLATE, f"`{name}` is its own template but is "
                                 "not defined yet")  # fmt: skip
                    self._define(space, name, _FACTORY[space](), node)
                    return
                prev.used = True
                self.at_word(node, 3, R.SELF_TEMPLATE, f"`{words[0]} {name} = {name}` changes "
                             "nothing", severity=Severity.INFO)  # fmt: skip
                self.current[space] = prev.value
                self.current_name[space] = name
                self.current_def[space] = prev
                return
            t = self.lookup(space, tname, node, 3, kind=f"{_SPACE_LABEL[space]} template")
            value = t.value.copy() if t is not None else _FACTORY[space]()  # type: ignore[attr-defined]
        else:
            value = _FACTORY[space]()
        self._define(space, name, value, node)

    def _define_vertex(self, name: str, node: Node, value: VertexVal | None,
                       word: int = 1) -> VertexDef:  # fmt: skip
        table = self.defs["vertex"]
        prev = table.get(name)
        fs = self.file_stack[-1]
        if value is None:
            d = VertexDef(name, fs.path, node, word, len(self.file_stack) == 1)
        else:
            d = VertexDef(name, fs.path, node, word, len(self.file_stack) == 1, value.point,
                          value.normal, value.has_point)  # fmt: skip
        if prev is not None and prev.node is node:  # the same entity again (an include twice)
            d.used = prev.used
        table[name] = d
        self.current["vertex"] = d
        self.current_name["vertex"] = name
        self.current_def["vertex"] = d
        return d

    def _writable_vertex(self) -> VertexVal | VertexDef:
        """The current vertex, forked first if geometry already holds it."""
        v = self.current["vertex"]
        if type(v) is VertexDef and v.shared:
            v = v.fork()
            self.defs["vertex"][v.name] = v
            self.current["vertex"] = v
            self.current_def["vertex"] = v
        return v  # type: ignore[return-value]

    def _define(self, space: str, name: str, value: object, node: Node, word: int = 1
                ) -> Definition:  # fmt: skip
        if space == "vertex":
            return self._define_vertex(name, node, value, word)  # type: ignore[arg-type,return-value]
        table = self.defs[space]
        prev = table.get(name)
        fs = self.file_stack[-1]
        d = Definition(space, name, fs.path, node, word, value, len(self.file_stack) == 1)
        if prev is not None:
            if prev.node is node:  # the same entity again (a file included twice)
                d.used = prev.used
            elif space != "vertex":
                # Vertices are routinely redefined (rad2mgf output, array bodies): no note.
                self.at_word(node, word, R.REDEFINITION, f"{_SPACE_LABEL[space]} `{name}` is "
                             "redefined", related=(Related(prev.path, prev.start, prev.end,
                                                           "previous definition"),))  # fmt: skip
        table[name] = d
        self.all_defs.append(d)
        self.current[space] = value
        self.current_name[space] = name
        self.current_def[space] = d
        return d

    _e_v = _e_c = _e_m = _e_phf = _e_mpm = _e_cam = _e_curve = _e_pcurve = _context

    # ------------------------------------------------------------------ vertices
    def _e_p(self, node: Node, words: tuple[str, ...]) -> None:
        v = self.current["vertex"]
        if v.shared:  # type: ignore[attr-defined]
            v = self._writable_vertex()
        v.point = (float(words[1]), float(words[2]), float(words[3]))
        v.has_point = True
        if self.current_name["vertex"] is None:
            self.at_node(node, R.UNNAMED_VERTEX_EDIT, "this changes the unnamed vertex, which no "
                         "entity can reference")  # fmt: skip

    def _e_n(self, node: Node, words: tuple[str, ...]) -> None:
        v = self.current["vertex"]
        if v.shared:  # type: ignore[attr-defined]
            v = self._writable_vertex()
        n = (float(words[1]), float(words[2]), float(words[3]))
        v.normal = None if n == (0.0, 0.0, 0.0) else n
        if self.current_name["vertex"] is None:
            self.at_node(node, R.UNNAMED_VERTEX_EDIT, "this changes the unnamed vertex, which no "
                         "entity can reference")  # fmt: skip

    # ------------------------------------------------------------------ colours and materials
    def _e_cxy(self, node: Node, words: tuple[str, ...]) -> None:
        V.cxy(self, node, words)

    def _e_cspec(self, node: Node, words: tuple[str, ...]) -> None:
        V.cspec(self, node, words)

    def _e_cct(self, node: Node, words: tuple[str, ...]) -> None:
        V.cct(self, node, words)

    def _e_cmix(self, node: Node, words: tuple[str, ...]) -> None:
        V.cmix(self, node, words)

    def _material_field(self, node: Node, words: tuple[str, ...]) -> None:
        V.material_field(self, node, words)

    _e_sides = _e_rd = _e_td = _e_ed = _e_rs = _e_ts = _e_ir = _material_field

    # ------------------------------------------------------------------ objects and transforms
    def _e_o(self, node: Node, words: tuple[str, ...]) -> None:
        ws = node.word_spans()
        if len(words) == 1:
            self._pop(node, "o")
            return
        name = words[1]
        self.object_names.setdefault(name, (self.path, ws[1].start, ws[1].end))
        self.frames.append(_Frame("o", self.path, ws[0].start, ws[-1].end, name=name))

    def _e_xf(self, node: Node, words: tuple[str, ...]) -> None:
        if len(words) == 1:
            self._pop(node, "xf")
            return
        xf = self._xform(node, 1)
        ws = node.word_spans()
        self._push_xf(xf, ws[0].start, ws[-1].end)

    def _xform(self, node: Node, first: int) -> Xform:
        xf = parse_xform(node.words[first:], node.roles[first:], self.max_instances)
        for issue in xf.issues:
            self.at_word(node, first + issue.word, issue.rule, issue.message)
        return xf

    def _push_xf(self, xf: Xform, start: int, end: int) -> None:
        fr = _Frame("xf", self.path, start, end, world=self.world, mirrored=self.mirrored,
                    is_array=xf.is_array)  # fmt: skip
        self.frames.append(fr)
        total = len(self.world) * len(xf.instances)
        pairs = itertools.islice(itertools.product(self.world, xf.instances), self.max_instances)
        world = [(outer @ inner, oi + ii, om != im) for (outer, oi, om), (inner, ii, im) in pairs]
        if total > self.max_instances:
            if not self._truncated:
                self.report(
                    ARRAY_EXPLOSION,
                    f"nested arrays make {total} instances; "
                    f"mgfe expands the first {self.max_instances}",
                    start,
                    end,
                )
                self._truncated = True
        self.world = world
        self.mirrored = self.mirrored != xf.mirrored

    def _pop(self, node: Node, kind: str) -> None:
        ws = node.word_spans()
        fs = self.file_stack[-1]
        if len(self.frames) <= fs.frames_at_entry:
            where = " in this file" if len(self.file_stack) > 1 and self.frames else ""
            rule = R.UNMATCHED_CLOSE
            if len(self.file_stack) > 1 and self.frames:
                rule = R.UNBALANCED_INCLUDE
            self.report(rule, f"`{kind}` closes no open {kind} context{where}", ws[0].start,
                        ws[0].end)  # fmt: skip
            return
        top = self.frames[-1]
        if top.kind != kind:
            # Find the matching frame further down: the contexts overlap.
            match = next((i for i in range(len(self.frames) - 1, fs.frames_at_entry - 1, -1)
                          if self.frames[i].kind == kind), None)  # fmt: skip
            if match is None:
                self.report(
                    R.UNMATCHED_CLOSE,
                    f"`{kind}` closes no open {kind} context",
                    ws[0].start,
                    ws[0].end,
                )
                return
            inside_array = any(f.is_array for f in self.frames[match:])
            self.report(
                R.OVERLAPPING_CONTEXTS,
                f"this `{kind}` closes a context opened before the still-open `{top.kind}`"
                + (": inside an array this garbles the instance names" if inside_array else ""),
                ws[0].start, ws[0].end,
                related=(Related(top.path, top.start, top.end, f"`{top.kind}` opened here"),),
                severity=Severity.ERROR if inside_array else None,
            )  # fmt: skip
            fr = self.frames.pop(match)
        else:
            fr = self.frames.pop()
        if fr.kind == "xf":
            self._restore_world(fr)

    def _restore_world(self, fr: _Frame) -> None:
        """Popping an xf frame restores the world that was in force when it was pushed."""
        if fr.kind == "xf" and fr.world is not None:
            self.world = fr.world
            self.mirrored = fr.mirrored

    # ------------------------------------------------------------------ includes
    def _e_i(self, node: Node, words: tuple[str, ...]) -> None:
        target = self._file_ref(node, 1, "include")
        if target is None:
            return
        if self.loader.is_dir(target):
            self.at_word(node, 1, R.NOT_A_FILE, f"`{words[1]}` is a directory")
            return
        if any(fs.path == target for fs in self.file_stack):
            chain = " → ".join(PurePosixPath(fs.path).name for fs in self.file_stack)
            self.at_word(node, 1, R.INCLUDE_CYCLE, f"`{words[1]}` is already being included "
                         f"({chain} → {PurePosixPath(target).name})")  # fmt: skip
            return
        if self._visits >= MAX_INCLUDE_VISITS:
            if not self._visits_reported:
                self._visits_reported = True
                self.at_word(node, 1, R.INCLUDE_DEPTH, f"more than {MAX_INCLUDE_VISITS} includes "
                             "from one file: the rest are not followed")  # fmt: skip
            return
        self._visits += 1
        if len(self.file_stack) >= MAX_INCLUDE_DEPTH:
            self.at_word(node, 1, R.INCLUDE_DEPTH, f"includes nest deeper than "
                         f"{MAX_INCLUDE_DEPTH} files")  # fmt: skip
            return
        ws = node.word_spans()
        pushed = len(words) > 2
        if pushed:
            xf = self._xform(node, 2)
            self._push_xf(xf, ws[0].start, ws[-1].end)
        depth = len(self.frames)
        chain = self.file_stack[-1].chain + ((self.path, ws[0].start),)
        self._walk_file(target, chain)
        while len(self.frames) > depth:  # the included file's own leftovers were reported
            self._restore_world(self.frames.pop())
        if pushed:
            fr = self.frames.pop()
            self._restore_world(fr)

    def _file_ref(self, node: Node, index: int, what: str) -> str | None:
        """Resolve a path word relative to the current file; report problems."""
        word = node.words[index]
        if word.startswith("/") or re.match(r"[A-Za-z]:[\\/]", word):
            self.at_word(node, index, R.ABSOLUTE_PATH, f"absolute path `{word}`: MGF paths must be "
                         "relative to the including file")  # fmt: skip
            return None
        problem = _portability(word)
        if problem:
            self.at_word(node, index, R.PATH_PORTABILITY, f"`{word}`: {problem}")
        base = os.path.dirname(self.path)
        target = norm(os.path.join(base, word.replace("\\", "/")))
        if not self.loader.exists(target) and not self.loader.is_dir(target):
            self.at_word(node, index, R.FILE_NOT_FOUND, f"{what} file `{word}` not found")
            return None
        return target

    def _e_ies(self, node: Node, words: tuple[str, ...]) -> None:
        target = self._file_ref(node, 1, "IES")
        first_xf = 4 if len(words) > 2 and words[2] == "-m" else 2
        if len(words) > first_xf:
            self._xform(node, first_xf)
        if target is None:
            return
        V.check_ies(self, node, target)

    # ------------------------------------------------------------------ geometry
    def _geometry(self, node: Node, words: tuple[str, ...]) -> None:
        V.geometry(self, node, words)

    _e_f = _e_fh = _e_sph = _e_cyl = _e_cone = _e_prism = _e_ring = _e_torus = _geometry
    _e_rectprism = _e_fullspace = _geometry

    def emit(self, node: Node, keyword: str, vertices: list[Vertex], numbers: list[float],
             closed: bool, holes: list[int] | None = None) -> None:  # fmt: skip
        """Record a primitive once per array instance (bounded)."""
        if not self.collect:
            return
        if len(self.prims) + len(self.world) > MAX_PRIMITIVES:
            if not self._truncated:
                self.at_node(
                    node,
                    ARRAY_EXPLOSION,
                    f"the scene has more than "
                    f"{MAX_PRIMITIVES} primitives; the rest are not expanded",
                )
                self._truncated = True
            return
        objects = tuple(f.name for f in self.frames if f.kind == "o") if self.frames else ()
        mat = self.current["material"].state  # type: ignore[attr-defined]
        mat.name = self.current_name["material"]
        medium = V.medium_state(self)
        path = self.path
        end = node.content_end()
        for m, inst, mirrored in self.world:
            self.prims.append(Primitive(keyword, vertices, numbers, m, mirrored, closed,
                                        path, node.start, end, objects, mat,
                                        medium, holes or [], inst))  # fmt: skip

    # ------------------------------------------------------------------ MGFE
    def _mgfe(self, node: Node, words: tuple[str, ...]) -> None:
        V.mgfe_field(self, node, words)

    _e_type = _e_k = _e_l = _e_r = _mgfe
    _e_albedo = _e_em = _e_kt = _e_ktgridfile = _e_albedogridfile = _mgfe
    _e_eye = _e_center = _e_up = _e_view = _mgfe
    _e_in = _e_out = _e_cvs = _e_deg = _e_knt = _mgfe

    def _e_cv(self, node: Node, words: tuple[str, ...]) -> None:
        V.point_entity(self, node, words, "cv")

    def _e_pv(self, node: Node, words: tuple[str, ...]) -> None:
        V.point_entity(self, node, words, "pv")

    def _e_texture(self, node: Node, words: tuple[str, ...]) -> None:
        V.texture(self, node, words)

    def _e_channel(self, node: Node, words: tuple[str, ...]) -> None:
        V.channel(self, node, words)


_SPACE_LABEL = {
    "vertex": "vertex", "colour": "colour", "material": "material", "phf": "phase function",
    "mpm": "medium", "cam": "camera", "curve": "curve", "pcurve": "pcurve", "cv": "cv point",
    "pv": "pv keyframe", "texture": "texture",
}  # fmt: skip


def _ident(keyword: str) -> str:
    return {"#": "comment", "{": "block_open", "}": "block_close"}.get(keyword, keyword)


def _with_chain(d: Diagnostic, chain: tuple[tuple[str, int], ...]) -> Diagnostic:
    if chain:
        d = Diagnostic(d.rule, d.message, d.start, d.end, d.path, d.severity, d.related, d.fix,
                       chain)  # fmt: skip
    return d


def _portability(word: str) -> str:
    if "\\" in word:
        return "use `/` as the path separator"
    if word != word.lower():
        return "MGF paths should be lower case"
    parts = [p for p in word.split("/") if p not in ("", ".", "..")]
    for p in parts[:-1]:
        if len(p) > 8 or "." in p:
            return f"directory `{p}` is not an 8-character name without a suffix"
    if parts:
        stem, _, suffix = parts[-1].partition(".")
        if len(stem) > 8 or len(suffix) > 3 or "." in suffix:
            return f"`{parts[-1]}` is not an ISO-9660 8.3 file name"
    if len(word) > 95:
        return "mgflib copies paths into a 96-byte buffer"
    return ""


# ------------------------------------------------------------------ workspace entry points


def include_targets(parse: ParseResult) -> list[str]:
    """Files an `i` line of this file names (resolved, existing or not)."""
    base = os.path.dirname(parse.path)
    out = []
    for n in parse.entities():
        if n.words[0] == "i" and not n.words[1].startswith("/"):
            out.append(norm(os.path.join(base, n.words[1].replace("\\", "/"))))
    return out


def check_files(
    paths: Iterable[str | os.PathLike],
    *,
    loader: Loader | None = None,
    collect: bool = True,
) -> CheckResult:
    """Check a set of files together: includers first, fragments in their context.

    Each diagnostic appears once, however many includers reach the file.
    """
    loader = loader or Loader()
    files = sorted({norm(p) for p in paths})
    included: set[str] = set()
    for f in files:
        parse = loader.parse(f)
        if parse is not None:
            included.update(include_targets(parse))
    roots = [f for f in files if f not in included]
    # A set of files that only include each other (a cycle) still needs a root.
    reached: set[str] = set()
    diags: list[Diagnostic] = []
    prims: list[Primitive] = []
    parses: dict[str, ParseResult] = {}
    defs: dict[str, dict[str, Definition]] = {}
    objects: set[str] = set()
    cameras: dict[str, CamVal] = {}
    pending = list(roots)
    while True:
        for root in pending:
            ch = Checker(loader, collect=collect)
            if loader.parse(root) is None:
                diags.append(Diagnostic(R.FILE_NOT_FOUND, "cannot read the file", 0, 0, root))
                continue
            ch.check_root(root)
            diags.extend(ch.diags)
            prims.extend(ch.prims)
            parses.update(ch.parses)
            reached.update(ch.parses)
            for space, d in ch.defs.items():
                defs.setdefault(space, {}).update(d)
            objects.update(ch.object_names)
            cameras.update(ch.cameras)
        left = [f for f in files if f not in reached]
        if not left:
            break
        pending = left[:1]
    unique: dict[tuple, Diagnostic] = {}
    for d in diags:
        unique.setdefault((d.path, d.start, d.end, d.rule.code, d.message), d)
    out = sorted(unique.values(), key=Diagnostic.sort_key)
    fragments = {p for p in parses if p not in roots}
    return CheckResult(out, parses, prims, fragments, roots, defs, objects, cameras)


def check_text(text: str, path: str = "untitled.mgf", **kw) -> CheckResult:
    """Check one document given as text (its includes are read from disk)."""
    p = norm(path)
    loader = kw.pop("loader", None) or Loader()
    loader.overlays[p] = text
    return check_files([p], loader=loader, **kw)


def sniff_mascot(head: str | bytes | ParseResult) -> bool:
    """True when a .mgf file is a Mascot Generic Format peak list, not a scene."""
    return util.sniff_mascot(head.text if isinstance(head, ParseResult) else head)
