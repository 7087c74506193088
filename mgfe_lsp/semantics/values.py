"""Value checks of the semantic checker, entity by entity (the rules are in rules.py).

Each function takes the running checker as a `Host` (the narrow view below), the entity's node
and its words. They read and write the host's `Contexts` exactly as mgflib's context handlers
do (copying the current colour into a material component, resetting on `=`), and report what
is out of range. A value is changed only through `Namespace.writable()`, so snapshots of the
contexts never see later edits.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Sequence
from typing import Any, Protocol

from mgfe_lsp.diagnostics import Related, Rule, Severity
from mgfe_lsp.entities import ENTITIES
from mgfe_lsp.rules.animation import (
    CHANNEL_FORM,
    CVS_WRONG_KIND,
    INVALID_CAMERA,
    KEYFRAMES_NOT_INCREASING,
    NURBS_DEGREE,
    NURBS_KNOTS,
    NURBS_WEIGHT,
)
from mgfe_lsp.rules.includes import INVALID_GRID_FILE, INVALID_IES_FILE
from mgfe_lsp.rules.media import (
    FULLSPACE_WITHOUT_MEDIUM,
    MEDIUM_IN_OPEN_SURFACE,
    MEDIUM_VALUE_RANGE,
    PHASE_PARAMETER_IGNORED,
    PHASE_PARAMETER_RANGE,
    RECTPRISM_CORNERS,
)
from mgfe_lsp.rules.references import FIELD_WITHOUT_CONTEXT, RESERVED_NAME
from mgfe_lsp.rules.values import (
    CMIX_MIXED_KINDS,
    CONE_EQUAL_RADII,
    CSPEC_MGFLIB_BUG,
    CSPEC_OUTSIDE_VISIBLE,
    CXY_OUTSIDE_LOCUS,
    DEGENERATE_FACE,
    DEGENERATE_PRIMITIVE,
    ENERGY_NOT_CONSERVED,
    ILLEGAL_VALUE,
    MISSING_NORMAL,
    NON_PLANAR_FACE,
    UNUSUAL_ROUGHNESS,
)
from mgfe_lsp.semantics import colour
from mgfe_lsp.semantics.contexts import CamVal, Channel, Contexts, CurveVal, Value
from mgfe_lsp.semantics.scene import MediumState, Vertex
from mgfe_lsp.syntax.tree import Node

FTINY = 1e-6


class Host(Protocol):
    """What value checks may use of the checker running them."""

    ctx: Contexts

    @property
    def path(self) -> str: ...

    @property
    def dialect(self) -> str: ...

    @property
    def chain(self) -> tuple[tuple[str, int], ...]: ...

    @property
    def medium_active(self) -> bool: ...

    def report(self, rule: Rule, message: str, start: int, end: int, *,
               related: Iterable[Related] = (), severity: Severity | None = None,
               path: str | None = None) -> None: ...  # fmt: skip

    def at_word(self, node: Node, index: int, rule: Rule, message: str, **kw: Any) -> None: ...

    def at_node(self, node: Node, rule: Rule, message: str, **kw: Any) -> None: ...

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
    if x < 0 or y < 0 or x + y > 1:
        ch.at_node(node, ILLEGAL_VALUE, f"cxy {words[1]} {words[2]}: x and y must be ≥ 0 with "
                   "x + y ≤ 1")  # fmt: skip
        return
    if y == 0:
        ch.at_word(node, 2, CXY_OUTSIDE_LOCUS, "y = 0 has no luminance (translators divide by y)")
    elif not colour.in_spectrum_locus(x, y):
        ch.at_node(
            node, CXY_OUTSIDE_LOCUS, f"({words[1]}, {words[2]}) lies outside the spectrum locus"
        )
    _set_colour(ch, (x, y), False)


def cspec(ch: Host, node: Node, words: tuple[str, ...]) -> None:
    lmin, lmax = float(words[1]), float(words[2])
    vals = [float(w) for w in words[3:]]
    problems = colour.cspec_problems(lmin, lmax, vals)
    if problems:
        ch.at_node(node, ILLEGAL_VALUE, "cspec: " + "; ".join(problems))
        return
    if lmin < 380 or lmax > 780:
        ch.at_node(node, CSPEC_OUTSIDE_VISIBLE, f"cspec {words[1]}–{words[2]} nm reaches outside "
                   "380–780 nm; those samples are dropped")  # fmt: skip
    bug = colour.mgflib_cspec_bug(lmin, lmax, vals)
    if bug:
        ch.at_node(node, CSPEC_MGFLIB_BUG, bug)
    try:
        _set_colour(ch, colour.cspec_to_xy(lmin, lmax, vals), True)
    except ValueError:
        pass


def cct(ch: Host, node: Node, words: tuple[str, ...]) -> None:
    t = float(words[1])
    if t < 1000:
        ch.at_word(node, 1, ILLEGAL_VALUE, f"cct {words[1]}: the temperature must be ≥ 1000 K")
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
    if total <= 0:
        ch.at_node(node, ILLEGAL_VALUE, f"cmix weights sum to {total:g}; the sum must be > 0")
        return
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        ch.at_node(
            node, CMIX_MIXED_KINDS, f"colour {', '.join(f'`{n}`' for n in dup)} appears twice"
        )
    if len({p[2] for p in pairs}) > 1:
        ch.at_node(node, CMIX_MIXED_KINDS, "mixes spectral and CIE xy colours")
    if ok:
        try:
            _set_colour(ch, colour.cmix_xy(pairs), any(p[2] for p in pairs))
        except ValueError:
            pass


# ------------------------------------------------------------------ materials

_UNIT = {"rd", "td", "rs", "ts"}


def material_field(ch: Host, node: Node, words: tuple[str, ...]) -> None:
    kw = words[0]
    mat = ch.ctx.material.writable()
    st = mat.state
    if kw == "sides":
        n = int(words[1])
        if n not in (1, 2):
            ch.at_word(node, 1, ILLEGAL_VALUE, f"sides {words[1]}: must be 1 or 2")
            return
        st.sides = n
        return
    a = float(words[1])
    if kw == "ir":
        if a <= FTINY:
            ch.at_word(node, 1, ILLEGAL_VALUE, f"ir {words[1]}: the real part must be > 0")
            return
        st.nr, st.ni = a, float(words[2])
        return
    if kw in _UNIT and not 0 <= a <= 1:
        ch.at_word(node, 1, ILLEGAL_VALUE, f"{kw} {words[1]}: must be within [0, 1]")
        return
    if kw == "ed" and a < 0:
        ch.at_word(node, 1, ILLEGAL_VALUE, f"ed {words[1]}: emittance must be ≥ 0")
        return
    if kw in ("rs", "ts"):
        rough = float(words[2])
        if rough < 0:
            ch.at_word(node, 2, ILLEGAL_VALUE, f"roughness {words[2]} must be ≥ 0")
            return
        if rough > 0.2:
            ch.at_word(
                node, 2, UNUSUAL_ROUGHNESS, f"roughness {words[2]} is unusually high (> 0.2)"
            )
        setattr(st, f"{kw}_a", rough)
    # The current colour is copied into the component (by value, as mgflib does).
    ch.ctx.colour.use_current()
    xy = ch.ctx.colour.value.xy
    setattr(st, kw, a)
    if kw == "rd":
        st.rd_xy = xy
    elif kw == "ed":
        st.ed_xy = xy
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
    st = mat.state
    total = st.rd + st.td + st.rs + st.ts
    if total < 1 or st.ed > 0.1 and total <= 1:
        return
    where = mat.where
    last = max((k for k in _UNIT if k in where), key=lambda k: where[k][1], default=None)
    if last is None:
        return
    path, s, e = where[last]
    name = ns.name
    label = f"material `{name}`" if name else "the unnamed material"
    used = [k for k in ("rd", "td", "rs", "ts") if getattr(st, k)]
    parts = " + ".join(f"{k} {getattr(st, k):g}" for k in used)
    ws = node.word_spans()
    related = (Related(ch.path, ws[0].start, ws[-1].end, "used here"),)
    if total > 1:
        ch.report(ENERGY_NOT_CONSERVED, f"{label}: {parts} = {total:g} > 1 (not energy conserving)",
                  s, e, path=path, related=related)  # fmt: skip
    else:
        ch.report(ENERGY_NOT_CONSERVED, f"{label}: {parts} = 1; the spec asks for a sum below 1",
                  s, e, path=path, related=related, severity=Severity.WARNING)  # fmt: skip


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
        if not (d.used and d.shared):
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
    if not closed:
        kw = node.words[0]
        why = " (open in MGF 2.0 files; closed in .mgfe)" if kw in ("cyl", "cone") else ""
        ch.at_word(
            node,
            0,
            MEDIUM_IN_OPEN_SURFACE,
            f"a participating medium is selected but `{kw}` does not enclose a volume{why}",
        )


_PHF_USES = {"Isotropic": (), "Henyey-Greenstein": ("k",), "Schlick": ("k",),
             "Schlick2": ("k", "l", "r")}  # fmt: skip


def _article(word: str) -> str:
    return "an" if word[:1] in "AEIOU" else "a"


def check_phf_params(ch: Host) -> None:
    """Report the current phase function's parameters that its type ignores, once, at the
    words that set them: when the definition is complete (the next `phf` entity, the end of
    the scene) or when a medium first uses it, whichever comes first."""
    if ch.ctx.phf.value.checked:
        return
    p = ch.ctx.phf.writable()
    p.checked = True
    uses = _PHF_USES.get(p.type, ())
    for k, (_, path, s, e) in p.params.items():
        if k not in uses:
            what = f"{_article(p.type)} {p.type} phase function"
            ch.report(PHASE_PARAMETER_IGNORED, f"`{k}` is ignored by {what}",
                      s, e, path=path)  # fmt: skip


def geometry(ch: Host, node: Node, words: tuple[str, ...]) -> None:
    kw = words[0]
    if kw == "fullspace":
        if not _medium_active(ch):
            ch.at_word(
                node,
                0,
                FULLSPACE_WITHOUT_MEDIUM,
                "`fullspace` with no participating medium selected",
            )
        _use_medium(ch, node, True)
        ch.emit(node, kw, [], [], True)
        return
    check_material_use(ch, node)
    roles = node.roles
    # The entity table says in which dialects a primitive encloses a volume.
    closed = _dialect(ch) in ENTITIES[kw].solid_in
    if kw in ("f", "fh"):
        holes: list[int] = []
        if kw == "f":
            idx: list[int] | range = range(1, len(words))
        else:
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
        if _face_checks(ch, node, verts, holes):
            ch.emit(node, kw, verts, [], False, holes)
        return
    if kw == "sph":
        verts = _vertices(ch, node, [1])
        r = float(words[2])
        if _round0(r) == 0:
            ch.at_word(node, 2, DEGENERATE_PRIMITIVE, "a sphere of radius 0")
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
        if r1 == 0 and r2 == 0:
            ch.at_word(
                node,
                ri[0],
                DEGENERATE_PRIMITIVE,
                f"a {kw} with zero radius" if kw == "cyl" else "both cone radii are zero",
            )
            return
        if r1 * r2 < 0:
            ch.at_node(
                node,
                DEGENERATE_PRIMITIVE,
                "cone radii of opposite signs (both must be ≥ 0, or both ≤ 0 for inward normals)",
            )
            return
        if verts is None:
            return
        if _norm(_sub(verts[0].point, verts[1].point)) <= FTINY:
            ch.at_node(
                node,
                DEGENERATE_PRIMITIVE,
                f"the two ends of the {kw} coincide"
                + ("; use `ring` for a flat annulus" if kw == "cone" else ""),
            )
            return
        if kw == "cone" and r1 == r2:
            ch.at_node(node, CONE_EQUAL_RADII, "equal radii: write `cyl "
                       f"{words[1]} {words[2]} {words[3]}`")  # fmt: skip
        _use_medium(ch, node, closed)
        ch.emit(node, kw, verts, [r1, r2], closed)
        return
    if kw == "prism":
        verts = _vertices(ch, node, list(range(1, len(words) - 1)))
        length = float(words[-1])
        if abs(length) <= FTINY:
            ch.at_word(node, len(words) - 1, DEGENERATE_PRIMITIVE, "prism length is zero")
            return
        _use_medium(ch, node, closed)
        if verts is None:
            return
        n = _area_normal([v.point for v in verts])
        if _norm(n) <= FTINY * FTINY:
            ch.at_node(
                node,
                DEGENERATE_PRIMITIVE,
                "the prism base has no area (collinear, repeated or self-cancelling vertices)",
            )
            return
        ch.emit(node, kw, verts, [length], closed)
        return
    if kw in ("ring", "torus"):
        verts = _vertices(ch, node, [1])
        rmin, rmax = _round0(float(words[2])), float(words[3])
        if verts is not None and verts[0].normal is None:
            ch.at_word(node, 1, MISSING_NORMAL, f"centre vertex `{words[1]}` of the {kw} has no "
                       "normal")  # fmt: skip
            return
        if kw == "ring":
            if rmin < 0 or rmax <= rmin:
                ch.at_node(
                    node,
                    DEGENERATE_PRIMITIVE,
                    f"ring radii {words[2]} {words[3]}: need 0 ≤ rmin < rmax",
                )
                return
            _use_medium(ch, node, closed)
        else:
            s = math.copysign(1.0, rmin) if rmin != 0 else math.copysign(1.0, rmax)
            if rmin == 0 and rmax == 0 or s * (rmax - rmin) <= 0:
                ch.at_node(
                    node,
                    DEGENERATE_PRIMITIVE,
                    f"torus radii {words[2]} {words[3]}: need 0 ≤ rmin "
                    "< rmax (outward) or rmax < rmin ≤ 0 (inward)",
                )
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
        lo, hi = verts[0].point, verts[1].point
        bad = [a for a, x, y in zip("xyz", lo, hi, strict=True) if not x < y]
        if bad:
            ch.at_node(
                node,
                RECTPRISM_CORNERS,
                f"pmin `{words[1]}` is not below pmax `{words[2]}` in " + ", ".join(bad),
            )
            return
        ch.emit(node, kw, verts, [], closed)


def _face_checks(ch: Host, node: Node, verts: list[Vertex], holes: list[int]) -> bool:
    """Repeats, zero area and planarity of a face (pure Python: faces are the common case).

    False when the face is degenerate: such a face is not passed on to geometry.
    """
    bounds = [0, *holes, len(verts)] if holes else (0, len(verts))
    for a, b in zip(bounds, bounds[1:], strict=False):
        contour = verts[a:b]
        prev = contour[-1].name
        for v in contour:
            if v.name == prev:
                ch.at_node(node, DEGENERATE_FACE, f"vertex `{prev}` repeats next to itself")
                return False
            prev = v.name
        # With no adjacent repeats a triangle has three distinct vertices; longer ones may not.
        if b - a > 3 and len({v.name for v in contour}) < 3:
            ch.at_node(node, DEGENERATE_FACE, "a face needs at least three distinct vertices")
            return False
    outline = verts[: holes[0]] if holes else verts
    # One pass: Newell's normal of the outline (its length is twice the area) and the box.
    nx = ny = nz = 0.0
    x1, y1, z1 = outline[-1].point
    lox = hix = x1
    loy = hiy = y1
    loz = hiz = z1
    for v in outline:
        x2, y2, z2 = v.point
        nx += (y1 - y2) * (z1 + z2)
        ny += (z1 - z2) * (x1 + x2)
        nz += (x1 - x2) * (y1 + y2)
        lox, hix = min(lox, x2), max(hix, x2)
        loy, hiy = min(loy, y2), max(hiy, y2)
        loz, hiz = min(loz, z2), max(hiz, z2)
        x1, y1, z1 = x2, y2, z2
    size = max(hix - lox, hiy - loy, hiz - loz)
    ln = math.sqrt(nx * nx + ny * ny + nz * nz)
    if size == 0 or ln <= 1e-12 * size * size:
        ch.at_node(node, DEGENERATE_FACE, "the face has zero area (its vertices are collinear)")
        return False
    if len(verts) > 3:
        ox, oy, oz = outline[0].point
        dev = 0.0
        for v in verts:
            x, y, z = v.point
            d = abs((x - ox) * nx + (y - oy) * ny + (z - oz) * nz)
            if d > dev:
                dev = d
        dev /= ln
        if dev > 1e-3 * size:
            ch.at_node(
                node,
                NON_PLANAR_FACE,
                f"the face is not planar: a vertex is {dev:.3g} off its "
                f"plane ({dev / size:.1%} of its size)",
            )
    return True


# ------------------------------------------------------------------ includes and files


def check_ies(ch: Host, node: Node, target: str) -> None:
    from mgfe_lsp.semantics.ies import parse_ies

    text = ch.read_text(target)
    if text is None:
        return
    result = parse_ies(text)
    if isinstance(result, list):
        errors = [p for p in result if p.severity == "error"]
        if errors:
            first = errors[0]
            more = f" (and {len(errors) - 1} more)" if len(errors) > 1 else ""
            ch.at_word(
                node,
                1,
                INVALID_IES_FILE,
                f"{node.words[1]}:{first.line}: {first.message}{more}",
                related=(Related(target, 0, 0, "the IES file"),),
            )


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
        errors = [p for p in result if p.severity == "error"]
        if errors:
            first = errors[0]
            ch.at_word(node, 1, INVALID_GRID_FILE, f"{node.words[1]}:{first.line}: {first.message}",
                       related=(Related(target, 0, 0, "the grid file"),))  # fmt: skip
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
            ok = 0 <= x <= 1 if kw == "r" else abs(x) < 1
            if not ok:
                ch.at_word(
                    node,
                    1,
                    PHASE_PARAMETER_RANGE,
                    f"{kw} {words[1]}: "
                    + ("must be within [0, 1]" if kw == "r" else "|" + kw + "| must be < 1"),
                )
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
        if x < 0 or kw == "albedo" and x > 1:
            ch.at_word(
                node,
                1,
                MEDIUM_VALUE_RANGE,
                f"{kw} {words[1]}: "
                + ("must be within [0, 1]" if kw == "albedo" else "must be ≥ 0"),
            )
            return
        setattr(mpm, kw, x)
        return
    if space == "cam":
        cam = ctx.cam.writable()
        nums = tuple(float(w) for w in words[1:])
        setattr(cam, kw, nums)
        cam.where[kw] = where
        if kw == "view":
            bad = [w for w, x in zip(words[1:], nums, strict=True) if not 0 < x < 180]
            if bad:
                ch.at_node(
                    node, INVALID_CAMERA, f"aperture {', '.join(bad)}: must be within (0°, 180°)"
                )
        name = ctx.cam.name or ""
        ctx.cameras[name] = cam
        if cam.eye and cam.center and kw in ("eye", "center", "up"):
            _check_camera(ch, node, cam)
        return
    ns = ctx.pcurve if space == "pcurve" else ctx.curve
    if ns.name is None and ctx.curve_focus != space:
        ch.at_word(node, 0, FIELD_WITHOUT_CONTEXT, f"`{kw}` sets a field of the unnamed "
                   f"{space}: no {space} is current")  # fmt: skip
    if kw in ("in", "out"):
        setattr(ctx.pcurve.writable(), "pre" if kw == "in" else "post", words[1])
    elif kw == "deg":
        d = int(words[1])
        if d < 1:
            ch.at_word(node, 1, NURBS_DEGREE, f"degree {words[1]}: must be ≥ 1")
            return
        curve = ctx.curve.writable()
        curve.deg = d
        curve.where["deg"] = where
        _check_nurbs(ch, curve)
    elif kw == "knt":
        knots = [float(w) for w in words[1:]]
        for i, (a, b) in enumerate(zip(knots, knots[1:], strict=False)):
            if b < a:
                ch.at_word(node, i + 2, NURBS_KNOTS, f"knot {words[i + 2]} is below the one "
                           f"before it ({words[i + 1]}): knots must not decrease")  # fmt: skip
                return
        curve = ctx.curve.writable()
        curve.knots = knots
        curve.where["knt"] = where
        _check_nurbs(ch, curve)


def _check_camera(ch: Host, node: Node, cam: CamVal) -> None:
    assert cam.center is not None and cam.eye is not None
    d = _sub(cam.center, cam.eye)
    if _norm(d) <= FTINY:
        ch.at_node(node, INVALID_CAMERA, "the eye and the centre of interest coincide")
        return
    if cam.up is not None:
        if _norm(cam.up) <= FTINY:
            ch.at_node(node, INVALID_CAMERA, "the up vector is zero")
        elif _norm(_cross(d, cam.up)) <= 1e-9 * _norm(d) * _norm(cam.up):
            ch.at_node(node, INVALID_CAMERA, "the up vector is parallel to the view direction")


def _check_motion_path(ch: Host, node: Node, val: CurveVal, name: str) -> None:
    """A channel's motion path must be a curve that can be evaluated."""
    missing = [f for f, v in (("deg", val.deg), ("knt", val.knots), ("cvs", val.cvs)) if not v]
    if missing:
        ch.at_word(node, 3, NURBS_DEGREE, f"curve `{name}` has no "
                   f"{', '.join(f'`{m}`' for m in missing)}: the motion path cannot be "
                   "evaluated")  # fmt: skip


def _check_nurbs(ch: Host, val: CurveVal) -> None:
    if val.deg is None or val.cvs is None:
        return
    if len(val.cvs) < val.deg + 1:
        path, s, e = val.where.get("cvs") or val.where["deg"]
        ch.report(NURBS_DEGREE, f"{len(val.cvs)} control point{'s' * (len(val.cvs) != 1)} "
                  f"for degree {val.deg}: a NURBS curve of degree d needs at least d + 1",
                  s, e, path=path)  # fmt: skip
        return
    if val.knots is None:
        return
    need = len(val.cvs) + val.deg + 1
    if len(val.knots) != need:
        path, s, e = val.where.get("knt") or val.where["deg"]
        ch.report(NURBS_KNOTS, f"{len(val.knots)} knots, but {len(val.cvs)} control points of "
                  f"degree {val.deg} need {need}", s, e, path=path)  # fmt: skip


def _cvs(ch: Host, node: Node, words: tuple[str, ...]) -> None:
    ctx = ch.ctx
    focus = ctx.curve_focus
    if not focus:
        ch.at_word(node, 0, FIELD_WITHOUT_CONTEXT, "`cvs` outside a curve or pcurve")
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
            if name in others.defs:
                ch.at_word(node, i, CVS_WRONG_KIND, f"`{name}` is a {other}; a {focus} lists "
                           f"{want} points")  # fmt: skip
            else:
                ch.lookup(want, name, node, i)
            continue
        d = points.use(d)
        names.append(name)
        if want == "pv" and d.value.values:
            x = d.value.values[0]
            if isinstance(x, float):
                xs.append((x, i))
    for (a, _), (b, i) in zip(xs, xs[1:], strict=False):
        if not b > a:
            ch.at_word(
                node,
                i,
                KEYFRAMES_NOT_INCREASING,
                f"keyframe `{words[i]}` at x = {b:g} does not come "
                f"after the previous one (x = {a:g})",
            )
            break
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
        if words[1].startswith("_"):
            ch.at_word(node, 1, RESERVED_NAME, f"`{words[1]}`: names starting with `_` are "
                       "reserved")  # fmt: skip
        target = ch.define(space, words[1], ns.fresh(), node).value
        values = words[3:]
    else:
        ch.context_entity(node, words)
        return
    vals = tuple(float(w) if r == "NUMBER" else w for w, r in
                 zip(values, roles[len(words) - len(values):], strict=True))  # fmt: skip
    w = vals[3] if space == "cv" else 1.0
    if isinstance(w, float) and w <= 0:
        ch.at_word(node, len(words) - 1, NURBS_WEIGHT, f"weight {values[3]}: must be > 0")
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
        if float(words[i]) <= 0:
            ch.at_word(node, i, ILLEGAL_VALUE, f"texture size {words[i]}: must be > 0")
    ns.writable().values = tuple(words[first:])


_COORD = re.compile(r"\[.*\]\Z")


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
        if word in ("[X]", "[Y]", "[Z]"):
            ch.at_word(node, i, CHANNEL_FORM, f"coordinate {word} without a motion-path "
                       "curve before it")  # fmt: skip
            continue
        if _COORD.match(word):
            ch.at_word(node, i, CHANNEL_FORM, f"coordinate {word}: a motion path's "
                       "coordinate is [X], [Y] or [Z]")  # fmt: skip
            continue
        if word not in ctx.pcurve.defs and word in ctx.curve.defs:
            # A motion path where a keyframe curve belongs: say so, not "undefined pcurve".
            d = ctx.curve.use(ctx.curve.defs[word])
            nxt = words[i + 1] if i + 1 < len(words) else None
            if nxt is not None and _COORD.match(nxt):
                continue  # its bad coordinate is reported next
            if i == 3:
                msg = (
                    f"`{word}` is a curve (a motion path) without its coordinate: write "
                    f"`{word} [X]` ([X], [Y] or [Z]), then the keyframe curves (pcurves)"
                )
            else:
                msg = (
                    f"`{word}` is a curve (a motion path), not a pcurve: a motion path comes "
                    "right after the channel type, followed by its coordinate"
                )
            ch.at_word(node, i, CHANNEL_FORM, msg)
            continue
        ch.lookup("pcurve", word, node, i)
    if not rest:
        ch.at_node(node, CHANNEL_FORM, "the channel names no keyframe curve (pcurve)")
    ch.ctx.channels.append(Channel(ch.path, ws[1].start, ws[1].end, words, roles, ch.chain))
