"""Value handlers of the semantic checker, entity by entity.

Each function takes the running checker as a `Host` (the narrow view below), the entity's node
and its words. They read and write the host's `Contexts` exactly as mgflib's context handlers
do (copying the current colour into a material component, resetting on `=`), and hand what
they read to the rules' checks (`mgfe_lsp.rules`, beside each rule's declaration), which
report what is out of range. A value is changed only through `Namespace.writable()`, so
snapshots of the contexts never see later edits.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, Protocol

from mgfe_lsp.diagnostics import Related
from mgfe_lsp.entities import ENTITIES
from mgfe_lsp.rules import animation as animation_rules
from mgfe_lsp.rules import includes as include_rules
from mgfe_lsp.rules import media as media_rules
from mgfe_lsp.rules import references as reference_rules
from mgfe_lsp.rules import values as value_rules
from mgfe_lsp.rules.host import Reporter
from mgfe_lsp.rules.values import FTINY
from mgfe_lsp.semantics import colour
from mgfe_lsp.semantics.contexts import HELD, CamVal, Channel, Contexts, CurveVal, Value
from mgfe_lsp.semantics.scene import NO_HOLES, NO_NUMBERS, MediumState, Vertex
from mgfe_lsp.syntax.tree import Node


class Host(Reporter[Node], Protocol):
    """What value checks may use of the checker running them (reporting: `Reporter`)."""

    ctx: Contexts

    @property
    def path(self) -> str: ...

    @property
    def dialect(self) -> str: ...

    @property
    def chain(self) -> tuple[tuple[str, int], ...]: ...

    @property
    def medium_active(self) -> bool: ...

    def lookup(self, space: str, name: str, node: Node, index: int, *,
               kind: str = "") -> Any | None: ...  # fmt: skip

    def define(self, space: str, name: str, value: Value, node: Node,
               word: int = 1) -> Any: ...  # fmt: skip

    def context_entity(self, node: Node, words: tuple[str, ...]) -> None: ...

    def file_ref(self, node: Node, index: int, what: str) -> str | None: ...

    def read_text(self, path: str) -> str | None: ...

    def emit(self, node: Node, keyword: str, vertices: list[Vertex], numbers: list[float],
             closed: bool, holes: list[int] | None = None) -> None: ...  # fmt: skip


# ------------------------------------------------------------------ colours


def _set_colour(ch: Host, xy: tuple[float, float], spectral: bool) -> None:
    c = ch.ctx.colour.writable()
    c.xy = xy
    c.spectral = spectral


def cxy(ch: Host, node: Node, words: tuple[str, ...]) -> None:
    x, y = float(words[1]), float(words[2])
    if value_rules.illegal_cxy(ch, node, words, x, y):
        return
    value_rules.cxy_outside_locus(ch, node, words, x, y, colour.in_spectrum_locus)
    _set_colour(ch, (x, y), False)


def cspec(ch: Host, node: Node, words: tuple[str, ...]) -> None:
    lmin, lmax = float(words[1]), float(words[2])
    vals = [float(w) for w in words[3:]]
    if value_rules.illegal_cspec(ch, node, colour.cspec_problems(lmin, lmax, vals)):
        return
    value_rules.cspec_outside_visible(ch, node, words, lmin, lmax)
    value_rules.cspec_mgflib_bug(ch, node, colour.mgflib_cspec_bug(lmin, lmax, vals))
    try:
        _set_colour(ch, colour.cspec_to_xy(lmin, lmax, vals), True)
    except ValueError:
        pass


def cct(ch: Host, node: Node, words: tuple[str, ...]) -> None:
    t = float(words[1])
    if value_rules.illegal_cct(ch, node, words, t):
        return
    _set_colour(ch, colour.cct_to_xy(t), True)


def cmix(ch: Host, node: Node, words: tuple[str, ...]) -> None:
    pairs = []
    names: list[str] = []
    ok = True
    for i in range(1, len(words), 2):
        w, name = float(words[i]), words[i + 1]
        d = ch.lookup("colour", name, node, i + 1)
        if d is None:
            ok = False
            continue
        names.append(name)
        pairs.append((w, d.value.xy, d.value.spectral))
    total = sum(float(words[i]) for i in range(1, len(words), 2))
    if value_rules.illegal_cmix(ch, node, total):
        return
    value_rules.cmix_mixed_kinds(ch, node, names, {p[2] for p in pairs})
    if ok:
        try:
            _set_colour(ch, colour.cmix_xy(pairs), any(p[2] for p in pairs))
        except ValueError:
            pass


# ------------------------------------------------------------------ materials


def material_field(ch: Host, node: Node, words: tuple[str, ...]) -> None:
    kw = words[0]
    mat = ch.ctx.material.writable()
    st = mat.state
    if value_rules.illegal_material_value(ch, node, words):
        return
    if kw == "sides":
        st.sides = int(words[1])
        return
    a = float(words[1])
    if kw == "ir":
        st.nr, st.ni = a, float(words[2])
        return
    if kw in ("rs", "ts"):
        value_rules.unusual_roughness(ch, node, words)
        setattr(st, f"{kw}_a", float(words[2]))
    # The current colour is copied into the component (by value, as mgflib does).
    ch.ctx.colour.use_current()
    xy = ch.ctx.colour.value.xy
    setattr(st, kw, a)
    if kw == "rd":
        st.rd_xy = xy
    elif kw == "ed":
        st.ed_xy = xy
    elif kw == "rs":
        st.rs_xy = xy
    elif kw == "ts":
        st.ts_xy = xy
    ws = node.word_spans()
    mat.where[kw] = (ch.path, ws[0].start, ws[-1].end)
    mat.checked = False


def check_material_use(ch: Host, node: Node) -> None:
    """rd + td + rs + ts < 1, checked when geometry first uses the material (as mgf2rad does)."""
    ns = ch.ctx.material
    ns.use_current()
    if ns.value.checked:
        return
    mat = ns.writable()
    mat.checked = True
    name = ns.name
    label = f"material `{name}`" if name else "the unnamed material"
    ws = node.word_spans()
    related = (Related(ch.path, ws[0].start, ws[-1].end, "used here"),)
    value_rules.energy_not_conserved(ch, mat.state, mat.where, label, related)


# ------------------------------------------------------------------ geometry


def _vertices(ch: Host, node: Node, indices: Sequence[int]) -> list[Vertex] | None:
    out: list[Vertex] = []
    ok = True
    vs = ch.ctx.vertex
    vdefs = vs.defs
    words = node.words
    for i in indices:
        name = words[i]
        d = vdefs.get(name)
        if d is None:
            ch.lookup("vertex", name, node, i)
            ok = False
            continue
        if d.flags & HELD != HELD:
            d = vs.use(d, share=True)
        out.append(d)
    return out if ok else None


def _round0(x: float) -> float:
    return 0.0 if abs(x) <= FTINY else x


Vec = Sequence[float]
Vec3 = tuple[float, float, float]


def _sub(a: Vec, b: Vec) -> Vec3:
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def _cross(a: Vec, b: Vec) -> Vec3:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _dot(a: Vec, b: Vec) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _norm(a: Vec) -> float:
    return math.sqrt(_dot(a, a))


def _area_normal(points: Sequence[Vec]) -> Vec3:
    """mgflib's prism normal: Σ (v_i − v_1) × (v_{i+1} − v_1) (twice the vector area)."""
    p0 = points[0]
    nx = ny = nz = 0.0
    for a, b in zip(points[1:], points[2:], strict=False):
        c = _cross(_sub(a, p0), _sub(b, p0))
        nx, ny, nz = nx + c[0], ny + c[1], nz + c[2]
    return (nx, ny, nz)


def _dialect(ch: Host) -> str:
    return ch.dialect


def _medium_active(ch: Host) -> bool:
    return ch.medium_active


def medium_state(ch: Host) -> MediumState | None:
    if not _medium_active(ch):
        return None
    ctx = ch.ctx
    m = ctx.mpm.value
    p = ctx.phf.value
    k, l, r = (p.params[x][0] if x in p.params else 0.0 for x in ("k", "l", "r"))  # noqa: E741
    return MediumState(ctx.mpm.name, m.albedo, m.em, m.kt, m.ktgridfile, m.albedogridfile,
                       ctx.phf.name, p.type, k, l, r)  # fmt: skip


def _use_medium(ch: Host, node: Node, closed: bool) -> None:
    if not _medium_active(ch):
        return
    ch.ctx.mpm.use_current()
    ch.ctx.phf.use_current()
    check_phf_params(ch)
    media_rules.medium_in_open_surface(ch, node, node.words[0], closed)


def check_phf_params(ch: Host) -> None:
    """Report the current phase function's parameters that its type ignores, once, at the
    words that set them: when the definition is complete (the next `phf` entity, the end of
    the scene) or when a medium first uses it, whichever comes first."""
    if ch.ctx.phf.value.checked:
        return
    p = ch.ctx.phf.writable()
    p.checked = True
    media_rules.phase_parameter_ignored(ch, p.type, p.params)


def geometry(ch: Host, node: Node, words: tuple[str, ...]) -> None:
    kw = words[0]
    if kw == "fullspace":
        media_rules.fullspace_without_medium(ch, node, _medium_active(ch))
        _use_medium(ch, node, True)
        ch.emit(node, kw, [], [], True)
        return
    check_material_use(ch, node)
    if kw in ("f", "fh"):
        holes = NO_HOLES
        if kw == "f":
            idx: list[int] | range = range(1, len(words))
        else:
            holes = []
            roles = node.roles
            idx = [i for i in range(1, len(words)) if roles[i] == "VREF"]
            k = 0
            for i in range(1, len(words)):
                if roles[i] == "HOLE":
                    if k and (not holes or holes[-1] != k):
                        holes.append(k)
                else:
                    k += 1
            holes = [h for h in holes if h < len(idx)]
        verts = _vertices(ch, node, idx)
        if ch.medium_active:
            _use_medium(ch, node, False)
        if verts is None:
            return
        if value_rules.face(ch, node, verts, holes):
            ch.emit(node, kw, verts, NO_NUMBERS, False, holes)
        return
    roles = node.roles
    # The entity table says in which dialects a primitive encloses a volume.
    closed = _dialect(ch) in ENTITIES[kw].solid_in
    if kw == "sph":
        verts = _vertices(ch, node, [1])
        r = float(words[2])
        if value_rules.degenerate_sphere(ch, node, _round0(r)):
            return
        _use_medium(ch, node, closed)
        if verts:
            ch.emit(node, kw, verts, [r], closed)
        return
    if kw in ("cyl", "cone"):
        if kw == "cyl":
            verts = _vertices(ch, node, [1, 3])
            r1 = r2 = _round0(float(words[2]))
            ri = (2, 2)
        else:
            verts = _vertices(ch, node, [1, 3])
            r1, r2 = _round0(float(words[2])), _round0(float(words[4]))
            ri = (2, 4)
        if value_rules.degenerate_radii(ch, node, kw, r1, r2, ri[0]):
            return
        if verts is None:
            return
        axis = _norm(_sub(verts[0].point, verts[1].point))
        if value_rules.coincident_ends(ch, node, kw, axis):
            return
        value_rules.cone_equal_radii(ch, node, words, r1, r2)
        _use_medium(ch, node, closed)
        ch.emit(node, kw, verts, [r1, r2], closed)
        return
    if kw == "prism":
        verts = _vertices(ch, node, list(range(1, len(words) - 1)))
        length = float(words[-1])
        if value_rules.degenerate_prism_length(ch, node, words, length):
            return
        _use_medium(ch, node, closed)
        if verts is None:
            return
        if value_rules.degenerate_prism_base(
            ch, node, _norm(_area_normal([v.point for v in verts]))
        ):
            return
        ch.emit(node, kw, verts, [length], closed)
        return
    if kw in ("ring", "torus"):
        verts = _vertices(ch, node, [1])
        rmin, rmax = _round0(float(words[2])), float(words[3])
        if value_rules.missing_normal(ch, node, words, verts):
            return
        degenerate = value_rules.degenerate_ring if kw == "ring" else value_rules.degenerate_torus
        if degenerate(ch, node, words, rmin, rmax):
            return
        _use_medium(ch, node, closed)
        if verts:
            ch.emit(node, kw, verts, [rmin, rmax], closed)
        return
    if kw == "rectprism":
        verts = _vertices(ch, node, [1, 2])
        _use_medium(ch, node, closed)
        if verts is None:
            return
        if media_rules.rectprism_corners(ch, node, words, verts[0].point, verts[1].point):
            return
        ch.emit(node, kw, verts, [], closed)


# ------------------------------------------------------------------ includes and files


def check_ies(ch: Host, node: Node, target: str) -> None:
    from mgfe_lsp.semantics.ies import parse_ies

    text = ch.read_text(target)
    if text is None:
        return
    result = parse_ies(text)
    if isinstance(result, list):
        include_rules.invalid_ies_file(ch, node, node.words[1], target, result)


def _grid(ch: Host, node: Node, kind: str) -> str | None:
    from mgfe_lsp.semantics.gridfile import parse_grid

    target = ch.file_ref(node, 1, "grid")
    if target is None:
        return None
    text = ch.read_text(target)
    if text is None:
        return None
    result = parse_grid(text, kind)
    if isinstance(result, list):
        include_rules.invalid_grid_file(ch, node, node.words[1], target, result)
    return target


# ------------------------------------------------------------------ MGFE fields

_FIELD_SPACE = {
    "type": "phf", "k": "phf", "l": "phf", "r": "phf",
    "albedo": "mpm", "em": "mpm", "kt": "mpm", "ktgridfile": "mpm", "albedogridfile": "mpm",
    "eye": "cam", "center": "cam", "up": "cam", "view": "cam",
    "in": "pcurve", "out": "pcurve", "deg": "curve", "knt": "curve",
}  # fmt: skip


def mgfe_field(ch: Host, node: Node, words: tuple[str, ...]) -> None:
    kw = words[0]
    if kw == "cvs":
        _cvs(ch, node, words)
        return
    space = _FIELD_SPACE[kw]
    ctx = ch.ctx
    ws = node.word_spans()
    where = (ch.path, ws[0].start, ws[-1].end)
    if space == "phf":
        phf = ctx.phf.writable()
        if kw == "type":
            phf.type = words[1]
            phf.type_where = where
        else:
            x = float(words[1])
            if media_rules.phase_parameter_range(ch, node, words, x):
                return
            phf.params[kw] = (x, *where)
        phf.checked = False
        return
    if space == "mpm":
        mpm = ctx.mpm.writable()
        mpm.touched = True
        ctx.colour.use_current()
        if kw in ("ktgridfile", "albedogridfile"):
            setattr(mpm, kw, _grid(ch, node, "kt" if kw == "ktgridfile" else "albedo"))
            return
        x = float(words[1])
        if media_rules.medium_value_range(ch, node, words, x):
            return
        setattr(mpm, kw, x)
        return
    if space == "cam":
        cam = ctx.cam.writable()
        nums = tuple(float(w) for w in words[1:])
        setattr(cam, kw, nums)
        cam.where[kw] = where
        if kw == "view":
            animation_rules.invalid_aperture(ch, node, words, nums)
        name = ctx.cam.name or ""
        ctx.cameras[name] = cam
        if cam.eye and cam.center and kw in ("eye", "center", "up"):
            _check_camera(ch, node, cam)
        return
    ns = ctx.pcurve if space == "pcurve" else ctx.curve
    reference_rules.field_without_context(
        ch, node, kw, space, ns.name is not None or ctx.curve_focus == space
    )
    if kw in ("in", "out"):
        setattr(ctx.pcurve.writable(), "pre" if kw == "in" else "post", words[1])
    elif kw == "deg":
        d = int(words[1])
        if animation_rules.nurbs_degree(ch, node, words, d):
            return
        curve = ctx.curve.writable()
        curve.deg = d
        curve.where["deg"] = where
        _check_nurbs(ch, curve)
    elif kw == "knt":
        knots = [float(w) for w in words[1:]]
        if animation_rules.nurbs_knots_decrease(ch, node, words, knots):
            return
        curve = ctx.curve.writable()
        curve.knots = knots
        curve.where["knt"] = where
        _check_nurbs(ch, curve)


def _check_camera(ch: Host, node: Node, cam: CamVal) -> None:
    assert cam.center is not None and cam.eye is not None
    d = _sub(cam.center, cam.eye)
    up = None if cam.up is None else _norm(cam.up)
    side = None if cam.up is None else _norm(_cross(d, cam.up))
    animation_rules.invalid_camera(ch, node, _norm(d), up, side)


def _check_motion_path(ch: Host, node: Node, val: CurveVal, name: str) -> None:
    """A channel's motion path must be a curve that can be evaluated."""
    animation_rules.motion_path_incomplete(ch, node, name, val.deg, val.knots, val.cvs)


def _check_nurbs(ch: Host, val: CurveVal) -> None:
    animation_rules.nurbs_counts(ch, val.deg, val.knots, val.cvs, val.where)


def _cvs(ch: Host, node: Node, words: tuple[str, ...]) -> None:
    ctx = ch.ctx
    focus = ctx.curve_focus
    if reference_rules.cvs_without_context(ch, node, focus):
        return
    want, other = ("pv", "cv") if focus == "pcurve" else ("cv", "pv")
    points, others = (ctx.pv, ctx.cv) if want == "pv" else (ctx.cv, ctx.pv)
    names: list[str] = []
    xs: list[tuple[float, int]] = []
    complete = True  # every name resolved: only then can the knot count be judged
    for i, name in enumerate(words[1:], 1):
        d = points.defs.get(name)
        if d is None:
            complete = False
            if not animation_rules.cvs_wrong_kind(ch, node, i, name, focus, name in others.defs):
                ch.lookup(want, name, node, i)
            continue
        d = points.use(d)
        names.append(name)
        if want == "pv" and d.value.values:
            x = d.value.values[0]
            if isinstance(x, float):
                xs.append((x, i))
    animation_rules.keyframes_not_increasing(ch, node, words, xs)
    if focus == "curve":
        curve = ctx.curve.writable()
        curve.cvs = names
        ws = node.word_spans()
        curve.where.setdefault("knt", (ch.path, ws[0].start, ws[-1].end))
        curve.where["cvs"] = (ch.path, ws[0].start, ws[-1].end)
        if complete:
            _check_nurbs(ch, curve)
    else:
        ctx.pcurve.writable().cvs = names


def point_entity(ch: Host, node: Node, words: tuple[str, ...], space: str) -> None:
    """`cv`/`pv`: a context form, `cv x y z w` (current point) or `cv id = x y z w`."""
    roles = node.roles
    ns = ch.ctx.cv if space == "cv" else ch.ctx.pv
    if len(words) > 1 and roles[1] == "NUMBER":
        values = words[1:]
        target = ns.writable()
    elif len(words) > 4:
        reference_rules.reserved_name(ch, node, 1, words[1])
        target = ch.define(space, words[1], ns.fresh(), node).value
        values = words[3:]
    else:
        ch.context_entity(node, words)
        return
    vals = tuple(float(w) if r == "NUMBER" else w for w, r in
                 zip(values, roles[len(words) - len(values):], strict=True))  # fmt: skip
    if space == "cv":
        animation_rules.nurbs_weight(ch, node, words, values[3], vals[3])
    target.values = vals


def texture(ch: Host, node: Node, words: tuple[str, ...]) -> None:
    roles = node.roles
    n = len(words)
    ns = ch.ctx.texture
    if n == 4 and roles[2] == "NUMBER":
        first = 1
    elif n == 6:
        ch.define("texture", words[1], ns.fresh(), node)
        first = 3
    else:
        ch.context_entity(node, words)
        return
    ch.file_ref(node, first, "texture")
    for i in (first + 1, first + 2):
        value_rules.illegal_texture_size(ch, node, words, i)
    ns.writable().values = tuple(words[first:])


def channel(ch: Host, node: Node, words: tuple[str, ...]) -> None:
    roles = node.roles
    ws = node.word_spans()
    rest = list(range(3, len(words)))
    ctx = ch.ctx
    if len(words) > 4 and roles[4] == "COORD":
        d = ch.lookup("curve", words[3], node, 3)
        if d is not None:
            _check_motion_path(ch, node, d.value, words[3])
        rest = rest[2:]
    for i in rest:
        word = words[i]
        if animation_rules.channel_coordinate(ch, node, i, word):
            continue
        if word not in ctx.pcurve.defs and word in ctx.curve.defs:
            # A motion path where a keyframe curve belongs: say so, not "undefined pcurve".
            d = ctx.curve.use(ctx.curve.defs[word])
            nxt = words[i + 1] if i + 1 < len(words) else None
            if nxt is not None and animation_rules.COORD.match(nxt):
                continue  # its bad coordinate is reported next
            animation_rules.channel_curve_not_pcurve(ch, node, i, word)
            continue
        ch.lookup("pcurve", word, node, i)
    animation_rules.channel_without_keyframes(ch, node, rest)
    ch.ctx.channels.append(Channel(ch.path, ws[1].start, ws[1].end, words, roles, ch.chain))
