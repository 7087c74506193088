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
from dataclasses import dataclass
from pathlib import PurePosixPath
from typing import Any

import numpy as np

from mgfe_lsp import util
from mgfe_lsp.diagnostics import Diagnostic, Related, Rule, Severity
from mgfe_lsp.entities import ENTITIES, is_name, is_number
from mgfe_lsp.rules import animation as animation_rules
from mgfe_lsp.rules import includes as include_rules
from mgfe_lsp.rules import references as reference_rules
from mgfe_lsp.rules import values as value_rules
from mgfe_lsp.semantics import values as V
from mgfe_lsp.semantics.contexts import (
    HAS_POINT,
    IN_ROOT,
    USED,
    CamVal,
    Contexts,
    Frame,
    Space,
    Value,
    VertexDef,
    VertexVal,
    World,
)
from mgfe_lsp.semantics.scene import NO_HOLES, Primitive, Vertex
from mgfe_lsp.semantics.transforms import MAX_MAGNITUDE, Xform, parse_xform
from mgfe_lsp.syntax.tree import Kind, Node, ParseResult
from mgfe_lsp.util import gc_paused
from mgfe_lsp.workspace import files
from mgfe_lsp.workspace.files import Refusal, Scope
from mgfe_lsp.workspace.includes import include_targets, is_absolute, resolve
from mgfe_lsp.workspace.loader import Loader, norm

MAX_INCLUDE_DEPTH = 32
#: Included files read per root file; a dense include graph has exponentially many paths.
MAX_INCLUDE_VISITS = 2_000
MAX_INSTANCES = 10_000
MAX_PRIMITIVES = 500_000
#: Array copies stop once the scene holds this many primitives: a short file of nested arrays
#: must not make hundreds of thousands of primitives for geometry to analyse.
MAX_ARRAY_PRIMITIVES = 10_000
#: Instance matrices all the transforms of a scene may compute together.
MAX_SCENE_INSTANCES = 30_000
#: A cheap test for a word that may be too large (an exponent of 10 or more, or 31 digits);
#: `_tame_numbers` decides.
_HUGE = re.compile(r"\d[eE]\+?0*[1-9]\d|\d{31}")
# `_HUGE` tries every digit of a text as a start, so a whole file takes 0.1 s; for an ASCII
# text these two scans decide the same much faster: an exponent found from its letter (then
# a digit before it), and 31 digits in a row as 31 zeros once every digit is made a zero.
_EXPONENT = re.compile(r"[eE]\+?0*[1-9][0-9]")
_DIGITS_TO_ZERO = str.maketrans("123456789", "0" * 9)
_LONG_RUN = "0" * 31
_CHUNK = 1 << 20
_NUMBER_ROLES = frozenset({"NUMBER", "INT"})

#: Name spaces of the named contexts, by selecting keyword.
SPACES = {
    "v": "vertex", "c": "colour", "m": "material", "phf": "phf", "mpm": "mpm", "cam": "cam",
    "curve": "curve", "pcurve": "pcurve", "cv": "cv", "pv": "pv", "texture": "texture",
}  # fmt: skip
#: Spaces whose definitions are reported when never used.
_REPORT_UNUSED = {"vertex", "colour", "material", "phf", "mpm", "curve", "pcurve", "cv", "pv"}


@dataclass(slots=True)
class _FileState:
    path: str
    parse: ParseResult
    frames_at_entry: int
    chain: tuple[tuple[str, int], ...]


@dataclass
class Event:
    """What a parser-API handler sees for one entity (see `mgfe_lsp.api.Reader`)."""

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
    definitions: dict[str, dict[str, Any]]
    object_names: set[str]
    cameras: dict[str, CamVal]


#: Fields of a context value that record where things were written or what was checked,
#: not what the context means.
_BOOKKEEPING = frozenset({"where", "type_where", "checked", "epoch", "touched", "shared"})


def _meaning(value: Any) -> object:
    """What a context value means, comparable with `==` (positions and flags left out)."""
    state = getattr(value, "state", None)
    if state is not None:  # a material: its MaterialState, copied (it is mutable)
        # Not its name: a collecting check names the state where a surface uses it, which
        # must not make a redefinition differ (the server does not collect).
        return tuple(getattr(state, k) for k in type(state).__dataclass_fields__ if k != "name")
    params = getattr(value, "params", None)
    if params is not None:  # a phase function: parameter values without their positions
        return (value.type, tuple(sorted((k, p[0]) for k, p in params.items())))
    fields = getattr(type(value), "__dataclass_fields__", None)
    if fields is None:
        return id(value)  # unknown kind: never equal to another definition
    return tuple(
        (k, tuple(v) if isinstance(v, list) else v)
        for k in fields if k not in _BOOKKEEPING
        for v in (getattr(value, k),)
    )  # fmt: skip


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
        self.parses: dict[str, ParseResult] = {}
        #: Every piece of walking state (named and hierarchical contexts, facts, outputs).
        self.ctx = Contexts()
        self.file_stack: list[_FileState] = []
        #: Where the files the scene names may come from (set by `check_root`).
        self.scope: Scope | None = None
        #: space -> (name, what the previous definition meant, its MG210 finding): settled
        #: when the new definition is complete (the next entity of its keyword, the end).
        self._redefined: dict[str, tuple[str, object, Diagnostic]] = {}
        #: Primitives recorded so far, counted with or without collecting (the scene budget).
        self.primitive_count = 0
        #: (resolved path, word, scope) -> (refusal, is a directory): a file included many
        #: times (a fixture per room) is resolved and checked once per check, not per include.
        self._file_refs: dict[tuple[str, str, int], tuple[Refusal | None, bool]] = {}
        #: The words and the value of the last `p` (see `_e_p`).
        self._p_words: tuple[str, str, str] = ("", "", "")
        self._p_point: tuple[float, float, float] = (0.0, 0.0, 0.0)
        self._handlers: dict[str, Callable[[Node, tuple[str, ...]], None]] = {}
        for kw in ENTITIES:
            h = getattr(self, f"_e_{_ident(kw)}", None)
            if h is not None:
                self._handlers[kw] = h

    def release(self) -> None:
        """Drop the handlers once the walk is over: they are bound methods, a cycle through
        the checker that would keep all its records alive until the next full collection
        (tens of MB on a million-vertex scene, held while geometry runs)."""
        self._handlers = {}

    # ------------------------------------------------------------------ state
    @property
    def diags(self) -> list[Diagnostic]:
        return self.ctx.out.diagnostics

    @property
    def prims(self) -> list[Primitive]:
        return self.ctx.out.primitives

    @property
    def frames(self) -> list[Frame]:
        return self.ctx.frames

    @property
    def world(self) -> World:
        return self.ctx.world

    @property
    def object_names(self) -> dict[str, tuple[str, int, int]]:
        return self.ctx.objects.to_dict()

    @property
    def cameras(self) -> dict[str, CamVal]:
        return self.ctx.cameras.to_dict()

    def definitions(self) -> dict[str, dict[str, Any]]:
        """The last definition of each name, by space."""
        return {ns.space: ns.defs.to_dict() for ns in self.ctx.spaces()}

    # ------------------------------------------------------------------ reporting
    @property
    def path(self) -> str:
        return self.file_stack[-1].path

    @property
    def dialect(self) -> str:
        return self.file_stack[-1].parse.dialect

    @property
    def chain(self) -> tuple[tuple[str, int], ...]:
        return self.file_stack[-1].chain

    @property
    def medium_active(self) -> bool:
        """A participating medium is selected (named, or the unnamed one was given values)."""
        mpm = self.ctx.mpm
        return mpm.name is not None or mpm.value.touched

    def read_text(self, path: str) -> str | None:
        return self.loader.read_text(path)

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

    def at_word(self, node: Node, index: int, rule: Rule, message: str, **kw: Any) -> None:
        ws = node.word_spans()
        w = ws[min(index, len(ws) - 1)]
        self.report(rule, message, w.start, w.end, **kw)

    def at_node(self, node: Node, rule: Rule, message: str, **kw: Any) -> None:
        ws = node.word_spans()
        self.report(rule, message, ws[0].start, ws[-1].end, **kw)

    # ------------------------------------------------------------------ walking
    def check_root(self, path: str) -> None:
        path = norm(path)
        self.scope = self.loader.scope_for(path)
        with gc_paused():
            self._walk_file(path, chain=())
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
        # A match never spans a line end, so a file without one has none in any line.
        huge = _may_be_huge(parse.text)
        for node in parse.nodes:
            kind = node.kind
            if kind is not entity:
                if kind is error:
                    self._recover(node)
                continue
            if huge and _HUGE.search(node.text) is not None:
                node = self._tame_numbers(node)
            words = node.words
            h = handlers.get(words[0])
            if h is not None:
                h(node, words)
            if listener is not None:
                listener(Event(words[0], words[1:], path, node, self))
        self._close_file(fs)
        self.file_stack.pop()
        return True

    def _tame_numbers(self, node: Node) -> Node:
        """Report numbers too large to compute with (MG306); the handlers see them as 1.

        Array counts are left alone: they are counted, never allocated, and MG305 reports them.
        """
        words = list(node.words)
        roles = node.roles
        changed = False
        for i, (w, r) in enumerate(zip(words, roles, strict=False)):
            if r not in _NUMBER_ROLES or (i > 0 and words[i - 1] == "-a"):
                continue
            try:
                x = float(w)
            except ValueError:
                continue
            if value_rules.number_too_large(self, node, i, w, x, MAX_MAGNITUDE):
                words[i] = "1"
                changed = True
        if not changed:
            return node
        return Node(node.kind, node.start, node.text, node.line, node.nlines, tuple(words),
                    node.shape)  # fmt: skip

    def _recover(self, node: Node) -> None:
        """Keep going after a syntax error without a cascade of follow-on errors.

        A broken `xf`/`o` still opens its context (so its closing line matches), a broken
        `v name = ...` still defines `name` (so later references to it are not reported again),
        and three bare numbers in a vertex definition are read as its position.
        """
        words = node.words
        kw = words[0]
        ctx = self.ctx
        if len(words) == 3 and kw not in ENTITIES and all(is_number(w) for w in words):
            # `0 0 0` where `p 0 0 0` was meant (MG103): read it as the position it is.
            if ctx.vertex.name is not None and not ctx.vertex.value.has_point:
                # Tamed as a `p` line is: a recovered 1e300 would overflow the geometry.
                xyz = [
                    "1" if value_rules.number_too_large(self, node, i, w, float(w), MAX_MAGNITUDE)
                    else w
                    for i, w in enumerate(words)
                ]  # fmt: skip
                self._e_p(node, ("p", *xyz))
            return
        if kw not in ENTITIES or len(words) < 2:
            return
        ws = node.word_spans()
        if kw in ("xf", "o"):
            self.frames.append(Frame(kw, self.path, ws[0].start, ws[-1].end, world=ctx.world,
                                     mirrored=ctx.mirrored, name=words[1]))  # fmt: skip
            if kw == "o":
                ctx.objects.setdefault(words[1], (self.path, ws[1].start, ws[1].end))
        elif kw in SPACES and len(words) >= 3 and words[2] == "=" and is_name(words[1]):
            ns = self._space(kw)
            if words[1] not in ns.defs:
                d = self.define(ns.space, words[1], ns.fresh(), node)
                d.used = True

    def _space(self, keyword: str) -> Space:
        return self.ctx.vertex if keyword == "v" else self.ctx.space(keyword)

    def _close_file(self, fs: _FileState) -> None:
        included = len(self.file_stack) > 1
        while len(self.frames) > fs.frames_at_entry:
            fr = self.frames.pop()
            if fr.path == fs.path:
                what = "`xf`" if fr.kind == "xf" else f"object `{fr.name}`"
                if included:
                    include_rules.unbalanced_open(self, what, fr.start, fr.end)
                else:
                    reference_rules.unclosed_context(self, what, fr.start, fr.end)
            self._restore_world(fr)

    def _finish(self) -> None:
        ctx = self.ctx
        for space in list(self._redefined):
            self._settle(space)
        V.check_phf_params(self)
        for v in ctx.vertex.defs.values():
            if v.flags & (USED | IN_ROOT) == IN_ROOT:  # in the root file, never used
                self.diags.append(
                    reference_rules.unused_definition("vertex", v.name, v.start, v.end, v.path)
                )
        for ns in ctx.named:
            if ns.space not in _REPORT_UNUSED:
                continue
            for d in ns.all_definitions():
                if d.used or not d.in_root:
                    continue
                self.diags.append(
                    reference_rules.unused_definition(ns.label, d.name, d.start, d.end, d.path)
                )
        seen: dict[tuple[str, str], tuple[str, int, int]] = {}
        objects = ctx.objects
        for c in ctx.channels:
            path, start, end, words, chain = c.path, c.start, c.end, c.words, c.chain
            obj, ctype = words[1], words[2]
            unknown = animation_rules.channel_unknown_object(obj, objects, start, end, path, chain)
            if unknown is not None:
                self.diags.append(unknown)
            key = (obj, ctype)
            if key in seen:
                p0, s0, e0 = seen[key]
                first = Related(p0, s0, e0, "first channel")
                self.diags.append(
                    animation_rules.channel_duplicate(obj, ctype, start, end, path, first, chain)
                )
            else:
                seen[key] = (path, start, end)

    # ------------------------------------------------------------------ named contexts
    def lookup(self, space: str, name: str, node: Node, index: int, *, kind: str = "") -> (
            Any | None):  # fmt: skip
        """The definition `name` refers to, marked used; reported when undefined."""
        ns = self.ctx.by_space(space)
        d = ns.defs.get(name)
        if d is None:
            reference_rules.undefined(self, node, index, space, kind or ns.label, name)
            return None
        return ns.use(d)

    def context_entity(self, node: Node, words: tuple[str, ...]) -> None:
        """The four forms of `v`, `c`, `m`, `phf`, `mpm`, `cam`, `curve`, `pcurve`, ..."""
        kw = words[0]
        n = len(words)
        if n == 3 and kw == "v":
            # `v name =`, by far the most common definition: the shortest path.
            reference_rules.reserved_context_name(self, node, words[1])
            self._define_vertex(words[1], node, None)
            return
        ns = self._space(kw)
        space = ns.space
        if self._redefined:
            self._settle(space)
        if space == "phf":
            V.check_phf_params(self)  # the definition in progress is complete
        if space in ("curve", "pcurve"):
            self.ctx.curve_focus = space
        if n == 1:
            ns.reset()
            return
        name = words[1]
        if n == 2:
            d = self.lookup(space, name, node, 1)
            if d is not None:
                ns.select(d)
            return
        reference_rules.reserved_context_name(self, node, name)
        if n == 4:
            tname = words[3]
            if tname == name:
                prev = ns.defs.get(name)
                reference_rules.self_template(self, node, words, prev is not None)
                if prev is None:
                    self.define(space, name, ns.fresh(), node)
                    return
                ns.select(ns.use(prev))
                return
            t = self.lookup(space, tname, node, 3, kind=f"{ns.label} template")
            value = t.value.copy() if t is not None else ns.fresh()
        else:
            value = ns.fresh()
        self.define(space, name, value, node)

    def _define_vertex(self, name: str, node: Node, value: VertexVal | VertexDef | None,
                       word: int = 1) -> VertexDef:  # fmt: skip
        vs = self.ctx.vertex
        prev = vs.defs.get(name)
        stack = self.file_stack
        path = stack[-1].path
        in_root = len(stack) == 1
        if value is None:
            d = VertexDef(name, path, node, word, in_root, epoch=vs.epoch)
        else:
            d = VertexDef(name, path, node, word, in_root, value.point, value.normal,
                          value.has_point, vs.epoch)  # fmt: skip
        if prev is not None and prev.node is node:  # the same entity again (an include twice)
            d.used = prev.used
        vs.define(d)
        return d

    def define(self, space: str, name: str, value: Value, node: Node, word: int = 1) -> Any:
        """Enter a definition of `name` in `space` and make it current."""
        if space == "vertex":
            assert isinstance(value, VertexVal | VertexDef)
            return self._define_vertex(name, node, value, word)
        ns = self.ctx.by_space(space)
        fs = self.file_stack[-1]
        d = ns.new(name, fs.path, node, word, value, len(self.file_stack) == 1)
        prev = ns.defs.get(name)
        if prev is not None:
            if prev.node is node:  # the same entity again (a file included twice)
                d.used = prev.used
            else:
                # Vertices are routinely redefined (rad2mgf output, array bodies): no note.
                # Neither is a redefinition to the same values (real scenes repeat material
                # blocks in every part): kept only if the new definition ends up different.
                self._settle(space)
                ws = node.word_spans()
                w = ws[min(word, len(ws) - 1)]
                fs = self.file_stack[-1]
                previous = Related(prev.path, prev.start, prev.end, "previous definition")
                diag = reference_rules.redefinition(
                    ns.label, name, w.start, w.end, fs.path, previous, fs.chain
                )
                self._redefined[space] = (name, _meaning(prev.value), diag)
        ns.define(d)
        return d

    def _settle(self, space: str) -> None:
        """Report a pending redefinition of `space` unless it came out the same as before."""
        pending = self._redefined.pop(space, None)
        if pending is None:
            return
        name, before, diag = pending
        d = self.ctx.by_space(space).defs.get(name)
        if d is None or _meaning(d.value) != before:
            self.diags.append(diag)

    _e_v = _e_c = _e_m = _e_phf = _e_mpm = _e_cam = _e_curve = _e_pcurve = context_entity

    # ------------------------------------------------------------------ vertices
    def _e_p(self, node: Node, words: tuple[str, ...]) -> None:
        vs = self.ctx.vertex
        v = vs.writable()
        # Consecutive vertices share coordinates (the corners of a quad, the points along a
        # wall): a coordinate written as in the point before is that point's float object, and
        # a repeated point its tuple (a float costs 24 bytes, a point 136, a million of each).
        wx, wy, wz = words[1], words[2], words[3]
        ox, oy, oz = self._p_words
        if wx == ox and wy == oy and wz == oz:
            v.point = self._p_point
        else:
            px, py, pz = self._p_point
            v.point = self._p_point = (
                px if wx == ox else float(wx),
                py if wy == oy else float(wy),
                pz if wz == oz else float(wz),
            )
            self._p_words = (wx, wy, wz)
        if type(v) is VertexDef:
            v.flags |= HAS_POINT  # `has_point`, without the property's call
        else:
            v.has_point = True
        if vs.name is None:  # the rule's one case (a call less for each of a scene's vertices)
            reference_rules.unnamed_vertex_edit(self, node, False)

    def _e_n(self, node: Node, words: tuple[str, ...]) -> None:
        vs = self.ctx.vertex
        v = vs.writable()
        n = (float(words[1]), float(words[2]), float(words[3]))
        v.normal = None if n == (0.0, 0.0, 0.0) else n
        reference_rules.unnamed_vertex_edit(self, node, vs.name is not None)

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
        self.ctx.objects.setdefault(name, (self.path, ws[1].start, ws[1].end))
        self.frames.append(Frame("o", self.path, ws[0].start, ws[-1].end, name=name))

    def _e_xf(self, node: Node, words: tuple[str, ...]) -> None:
        if len(words) == 1:
            self._pop(node, "xf")
            return
        xf = self._xform(node, 1)
        ws = node.word_spans()
        self._push_xf(xf, ws[0].start, ws[-1].end)

    def _instance_cap(self) -> int:
        """Instances the next transform may expand: the scene's budget of instance matrices
        is shared by every `xf`, so nested arrays of a short file cannot cost minutes."""
        return max(1, min(self.max_instances, MAX_SCENE_INSTANCES - self.ctx.matrices))

    def _xform(self, node: Node, first: int) -> Xform:
        xf = parse_xform(node.words[first:], node.roles[first:], self._instance_cap())
        if len(xf.instances) > 1:
            self.ctx.matrices += len(xf.instances)
        for issue in xf.issues:
            self.at_word(node, first + issue.word, issue.rule, issue.message)
        return xf

    def _push_xf(self, xf: Xform, start: int, end: int) -> None:
        ctx = self.ctx
        fr = Frame("xf", self.path, start, end, world=ctx.world, mirrored=ctx.mirrored,
                   is_array=xf.is_array)  # fmt: skip
        self.frames.append(fr)
        total = len(self.world) * len(xf.instances)
        cap = self._instance_cap()
        pairs = itertools.islice(itertools.product(self.world, xf.instances), cap)
        with np.errstate(over="ignore", invalid="ignore"):
            world = [(outer @ inner, oi + ii, om != im)
                     for (outer, oi, om), (inner, ii, im) in pairs]  # fmt: skip
        if not all(np.abs(m).max() <= MAX_MAGNITUDE for m, _, _ in world):  # also inf and NaN
            value_rules.nested_transforms_overflow(self, start, end, MAX_MAGNITUDE)
            world = list(self.world)
        if len(world) > 1:
            ctx.matrices += len(world)
        if not ctx.truncated and value_rules.nested_arrays_too_large(self, start, end, total, cap):
            ctx.truncated = True
        ctx.world = world
        ctx.mirrored = ctx.mirrored != xf.mirrored

    def _pop(self, node: Node, kind: str) -> None:
        ws = node.word_spans()
        fs = self.file_stack[-1]
        if len(self.frames) <= fs.frames_at_entry:
            if len(self.file_stack) > 1 and self.frames:  # its includer's context
                include_rules.unbalanced_close(self, kind, ws[0].start, ws[0].end)
            else:
                reference_rules.unmatched_context_close(self, kind, ws[0].start, ws[0].end)
            return
        top = self.frames[-1]
        if top.kind != kind:
            # Find the matching frame further down: the contexts overlap.
            match = next((i for i in range(len(self.frames) - 1, fs.frames_at_entry - 1, -1)
                          if self.frames[i].kind == kind), None)  # fmt: skip
            if match is None:
                reference_rules.unmatched_context_close(self, kind, ws[0].start, ws[0].end)
                return
            inside_array = any(f.is_array for f in self.frames[match:])
            opened = Related(top.path, top.start, top.end, f"`{top.kind}` opened here")
            reference_rules.overlapping_contexts(
                self, kind, ws[0].start, ws[0].end, top.kind, opened, inside_array
            )
            fr = self.frames.pop(match)
        else:
            fr = self.frames.pop()
        if fr.kind == "xf":
            self._restore_world(fr)

    def _restore_world(self, fr: Frame) -> None:
        """Popping an xf frame restores the world that was in force when it was pushed."""
        if fr.kind == "xf" and fr.world is not None:
            self.ctx.world = fr.world
            self.ctx.mirrored = fr.mirrored

    # ------------------------------------------------------------------ includes
    def _e_i(self, node: Node, words: tuple[str, ...]) -> None:
        target = self.file_ref(node, 1, "include")
        if target is None:
            return
        if self._is_dir(target, words[1]):
            include_rules.include_directory(self, node, words[1])
            return
        if any(fs.path == target for fs in self.file_stack):
            names = [PurePosixPath(fs.path).name for fs in self.file_stack]
            include_rules.include_cycle(self, node, words[1], names, PurePosixPath(target).name)
            return
        ctx = self.ctx
        if ctx.include_visits >= MAX_INCLUDE_VISITS:
            if not ctx.visits_reported:
                ctx.visits_reported = True
                include_rules.too_many_includes(self, node, MAX_INCLUDE_VISITS)
            return
        ctx.include_visits += 1
        if len(self.file_stack) >= MAX_INCLUDE_DEPTH:
            include_rules.include_too_deep(self, node, MAX_INCLUDE_DEPTH)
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

    def file_ref(self, node: Node, index: int, what: str) -> str | None:
        """Resolve a path word relative to the current file; report problems.

        A path that is absolute, outside the workspace, not a regular file or too large is
        reported and never read (None); a directory is returned for the caller to report.
        """
        word = node.words[index]
        if include_rules.absolute_include_path(self, node, index, word, is_absolute(word)):
            return None
        include_rules.non_portable_path(self, node, index, word)
        target = resolve(self.path, word)
        why = self._file_ref(target, word)[0]
        if why is None or why.kind == files.DIRECTORY:
            return target
        include_rules.refused_file(self, node, index, what, word, why.kind, why.message)
        return None

    def _file_ref(self, target: str, word: str) -> tuple[Refusal | None, bool]:
        key = (target, word, id(self.scope))
        hit = self._file_refs.get(key)
        if hit is None:
            why = self.loader.refusal(target, self.scope, word)
            hit = self._file_refs[key] = (why, self.loader.is_dir(target))
        return hit

    def _is_dir(self, target: str, word: str) -> bool:
        return self._file_ref(target, word)[1]

    def _e_ies(self, node: Node, words: tuple[str, ...]) -> None:
        target = self.file_ref(node, 1, "IES")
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
        world = self.world
        if len(world) > 1:
            # The array budget is counted with or without collecting (the server does not),
            # so both report the same.
            ctx = self.ctx
            if ctx.array_prims + len(world) > MAX_ARRAY_PRIMITIVES:
                if not ctx.truncated:
                    value_rules.array_primitives_exhausted(self, node, MAX_ARRAY_PRIMITIVES)
                    ctx.truncated = True
                world = world[:1]
            else:
                ctx.array_prims += len(world)
        # Counted without collecting too, so that the server reports the budget as the
        # linter does.
        if self.primitive_count + len(world) > MAX_PRIMITIVES:
            if not self.ctx.truncated:
                value_rules.primitives_exhausted(self, node, MAX_PRIMITIVES)
                self.ctx.truncated = True
            return
        self.primitive_count += len(world)
        if not self.collect:
            return
        frames = self.ctx.frames
        objects = tuple([f.name for f in frames if f.kind == "o"]) if frames else ()
        material = self.ctx.material
        mat = material.value.state
        mat.name = material.name
        medium = V.medium_state(self)
        path = self.file_stack[-1].path
        start, end = node.start, node.content_end()
        append = self.ctx.out.primitives.append
        for m, inst, mirrored in world:
            append(Primitive(keyword, vertices, numbers, m, mirrored, closed, path, start, end,
                             objects, mat, medium, NO_HOLES if holes is None else holes,
                             inst))  # fmt: skip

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


def _may_be_huge(text: str) -> bool:
    """`_HUGE.search(text) is not None`, faster."""
    if not text.isascii():
        return _HUGE.search(text) is not None
    for m in _EXPONENT.finditer(text):
        if m.start() > 0 and text[m.start() - 1] in "0123456789":
            return True
    # In chunks (each overlapping the next by a run's length): a copy of a whole 24 MB file
    # would add to the peak memory.
    n, step = len(text), _CHUNK
    return any(
        _LONG_RUN in text[i : i + step + 30].translate(_DIGITS_TO_ZERO) for i in range(0, n, step)
    )


def _ident(keyword: str) -> str:
    return {"#": "comment", "{": "block_open", "}": "block_close"}.get(keyword, keyword)


def _with_chain(d: Diagnostic, chain: tuple[tuple[str, int], ...]) -> Diagnostic:
    if chain:
        d = Diagnostic(d.rule, d.message, d.start, d.end, d.path, d.severity, d.related, d.fix,
                       chain)  # fmt: skip
    return d


# ------------------------------------------------------------------ workspace entry points


def check_files(
    paths: Iterable[str | os.PathLike[str]],
    *,
    loader: Loader | None = None,
    collect: bool = True,
    make: Callable[[], Checker] | None = None,
    definitions: bool = True,
) -> CheckResult:
    """Check a set of files together: includers first, fragments in their context.

    Each diagnostic appears once, however many includers reach the file. `definitions`:
    fill `CheckResult.definitions` (False leaves it empty: a copy of every name space, a
    million vertices for a large scene, that a caller who only reports does not need).
    """
    loader = loader or Loader()
    files = sorted({norm(p) for p in paths})
    included: set[str] = set()
    for f in files if len(files) > 1 else ():  # one file is its own root, whatever it includes
        parse = loader.parse(f)
        if parse is not None:
            included.update(include_targets(parse))
    roots = [f for f in files if f not in included]
    # A set of files that only include each other (a cycle) still needs a root.
    reached: set[str] = set()
    diags: list[Diagnostic] = []
    prims: list[Primitive] = []
    parses: dict[str, ParseResult] = {}
    defs: dict[str, dict[str, Any]] = {}
    objects: set[str] = set()
    cameras: dict[str, CamVal] = {}
    pending = list(roots)
    while True:
        for root in pending:
            ch = make() if make is not None else Checker(loader, collect=collect)
            if loader.parse(root) is None:
                why = loader.refused.get(root)
                kind, message = (why.kind, why.message) if why else (None, None)
                diags.append(include_rules.unreadable_root(root, kind, message))
                reached.add(root)  # reported: never picked again as a root
                continue
            try:
                ch.check_root(root)
            finally:
                # Also when a superseded check is cancelled mid-walk: the server would
                # otherwise keep every abandoned walk's records until a full collection.
                ch.release()
            diags.extend(ch.diags)
            prims.extend(ch.prims)
            parses.update(ch.parses)
            reached.update(ch.parses)
            for space, d in ch.definitions().items() if definitions else ():
                mine = defs.get(space)
                if mine is None:
                    defs[space] = d  # already a copy: a million vertices are not copied twice
                else:
                    mine.update(d)
            objects.update(ch.object_names)
            cameras.update(ch.cameras)
        left = [f for f in files if f not in reached]
        if not left:
            break
        pending = left[:1]
    unique: dict[tuple[str, int, int, str, str], Diagnostic] = {}
    for diag in diags:
        unique.setdefault(diag.sort_key(), diag)
    out = sorted(unique.values(), key=Diagnostic.sort_key)
    fragments = {p for p in parses if p not in roots}
    return CheckResult(out, parses, prims, fragments, roots, defs, objects, cameras)


def check_text(text: str, path: str = "untitled.mgf", **kw: Any) -> CheckResult:
    """Check one document given as text (its includes are read from disk)."""
    p = norm(path)
    loader = kw.pop("loader", None) or Loader()
    loader.overlays[p] = text
    return check_files([p], loader=loader, **kw)


def sniff_mascot(head: str | bytes | ParseResult) -> bool:
    """True when a .mgf file is a Mascot Generic Format peak list, not a scene."""
    return util.sniff_mascot(head.text if isinstance(head, ParseResult) else head)
