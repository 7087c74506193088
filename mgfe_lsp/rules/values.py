"""MG3xx values: numbers out of range, degenerate primitives, transforms and arrays.

Each rule is declared once, here, followed by its check; its constant is named after the rule.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Protocol

from mgfe_lsp.diagnostics import Related, Rule, Severity
from mgfe_lsp.rules.host import Issue, N, Reporter

#: mgflib's absolute zero (fvect.h FTINY).
FTINY = 1e-6


class Corner(Protocol):
    """A resolved vertex as a geometric entity uses it."""

    @property
    def name(self) -> str: ...

    @property
    def point(self) -> tuple[float, float, float]: ...

    @property
    def normal(self) -> tuple[float, float, float] | None: ...


E, W, I, H = Severity.ERROR, Severity.WARNING, Severity.INFO, Severity.HINT  # noqa: E741

ZERO_SCALE = Rule(
    "MG301", "zero-scale", Severity.ERROR,
    "A transform scales by zero (`-s 0`), which collapses the geometry.",
    "mgflib rejects it. A negative scale is allowed: it reflects through the origin and flips "
    "the face orientation.",
    bad="xf -s 0\n", good="xf -s 2\n", mgflib="ETYPE",
)  # fmt: skip


def zero_scale(flag: str, nums: list[float]) -> Issue | None:
    """An `xf` flag and its numbers; the transform reads a refused `-s 0` as `-s 1`."""
    if flag == "-s" and nums[0] == 0:
        return ZERO_SCALE, "`-s 0` scales the geometry to nothing"
    return None


BAD_ARRAY_COUNT = Rule(
    "MG302", "bad-array-count", Severity.ERROR,
    "`-a N` needs a positive integer instance count.",
    "mgflib reads the count with `atoi` and never checks it: `-a 0`, `-a -3` and `-a x` give "
    "one instance and `-a` with no count crashes it. The spec requires a positive integer.",
    bad="xf -a 0 -t 1 0 0\n", good="xf -a 3 -t 1 0 0\n", mgflib="accepts (crashes on `xf -a`)",
)  # fmt: skip


def bad_array_count(word: str, count: int) -> Issue | None:
    """The count word of an `-a` flag; the transform reads a refused count as 1."""
    if count <= 0:
        return BAD_ARRAY_COUNT, f"`-a {word}`: the instance count must be a positive integer"
    return None


TOO_MANY_ARRAY_DIMENSIONS = Rule(
    "MG303", "too-many-array-dimensions", Severity.ERROR,
    "More than 8 `-a` flags on one transform.",
    "mgflib allows at most 8 array dimensions per `xf` (`XF_MAXDIM`) and reports "
    "`Out of memory` for a ninth. Nest transforms instead.",
    mgflib="EMEM",
    bad='xf -a 2 -a 2 -a 2 -a 2 -a 2 -a 2 -a 2 -a 2 -a 2\nxf\n',
    good='xf -a 2 -a 2 -a 2 -a 2\nxf -a 2 -a 2 -a 2 -a 2 -a 2\nxf\nxf\n',
)  # fmt: skip


def too_many_array_dimensions(arrays: int) -> Issue | None:
    """The number of `-a` flags on one transform."""
    if arrays > 8:
        return TOO_MANY_ARRAY_DIMENSIONS, (
            f"{arrays} `-a` flags: mgflib allows at most 8 array dimensions per transform"
        )
    return None


NON_POSITIVE_REPEAT = Rule(
    "MG304", "non-positive-repeat", Severity.WARNING,
    "`-i N` with N ≤ 0 applies the flags after it zero times.",
    bad="xf -i 0 -rz 90\n", good="xf -i 1 -rz 90\n",
    explanation=(
        '`-i N` repeats the flags after it N times; N ≤ 0 makes them do nothing, which is '
        'legal but almost never meant.'
    ),
)  # fmt: skip


def non_positive_repeat(word: str, count: int) -> Issue | None:
    """The count word of an `-i` flag (as the transform reads it)."""
    if count <= 0:
        return NON_POSITIVE_REPEAT, f"`-i {word}` applies the flags after it zero times"
    return None


ARRAY_TOO_LARGE = Rule(
    "MG305", "array-too-large", Severity.ERROR,
    "An array (with the arrays around it) makes more instances than mgfe expands.",
    "mgfe expands at most `max_instances` instances (10000 by default) for geometry checks and "
    "exports; the rest are not checked. mgflib's counters are 16-bit, so counts above 32767 "
    "also overflow there.",
    bad='xf -a 200 -t 1 0 0 -a 200 -t 0 1 0\nxf\n',
    good='xf -a 20 -t 1 0 0 -a 20 -t 0 1 0\nxf\n',
)  # fmt: skip


def nested_arrays_too_large(at: Reporter[N], start: int, end: int, total: int, cap: int
                            ) -> bool:  # fmt: skip
    """The instances nested arrays make, against the instances left to expand (`cap`)."""
    if total > cap:
        at.report(ARRAY_TOO_LARGE, f"nested arrays make {total} instances; mgfe expands the "
                  f"first {cap}", start, end)  # fmt: skip
        return True
    return False


def array_primitives_exhausted(at: Reporter[N], node: N, limit: int) -> None:
    """The first primitive copied by an array after the scene's `limit` of array copies."""
    at.at_node(node, ARRAY_TOO_LARGE, f"arrays make more than {limit:,} primitives in the "
               "scene; only the first instance of the rest is checked")  # fmt: skip


def primitives_exhausted(at: Reporter[N], node: N, limit: int) -> None:
    """The first primitive past the scene's `limit` of expanded primitives."""
    at.at_node(node, ARRAY_TOO_LARGE, f"the scene has more than {limit} primitives; the rest "
               "are not expanded")  # fmt: skip


def array_too_large(total: int, max_instances: int) -> Issue | None:
    """The instances one transform's arrays make, against what mgfe expands."""
    if total > max_instances:
        return ARRAY_TOO_LARGE, (
            f"the array makes {total} instances; mgfe expands the first {max_instances}"
        )
    return None


NUMBER_OUT_OF_RANGE = Rule(
    "MG306", "number-out-of-range", Severity.ERROR,
    "A number is too large to compute with: its magnitude exceeds 1e30 (or it overflows a "
    "double), a `-i` repeat exceeds 1,000,000, or a transform overflows.",
    "Such numbers overflow to infinity in squares, products and tolerances, and no scene "
    "needs them. The number is read as 1 (a repeat or an overflowing transform as none), so "
    "the rest of the scene is still checked.",
    bad="sph a 1e300\nxf -i 5 -s 1e20\nxf\n", good="sph a 1\nxf -i 5 -s 10\nxf\n",
)  # fmt: skip


def repeat_too_large(word: str, count: int, limit: int) -> Issue | None:
    """The count word of an `-i` flag; the transform reads a refused repeat as 1."""
    if count > limit:
        return NUMBER_OUT_OF_RANGE, f"`-i {word}`: repeats above {limit:,} are not computed"
    return None


def number_too_large(
    at: Reporter[N], node: N, index: int, word: str, x: float, limit: float
) -> bool:
    """A number word and its value; the checker reads a refused number as 1."""
    if not abs(x) <= limit:  # also inf (1e309)
        at.at_word(node, index, NUMBER_OUT_OF_RANGE, f"`{word}` is too large to compute with "
                   f"(above {limit:g} in magnitude); read as 1")  # fmt: skip
        return True
    return False


def nested_transforms_overflow(at: Reporter[N], start: int, end: int, limit: float) -> None:
    """Transforms whose product has a scale or offset beyond `limit` (or not finite)."""
    at.report(NUMBER_OUT_OF_RANGE, f"nested transforms overflow (their scale or offsets exceed "
              f"{limit:g}); this one is read as no transform", start, end)  # fmt: skip


def transform_overflows(max_magnitude: float) -> Issue:
    """A transform whose scale or offsets overflowed; it is read as no transform."""
    return NUMBER_OUT_OF_RANGE, (
        f"the transform overflows (its scale or offsets exceed {max_magnitude:g})"
        "; it is read as no transform"
    )


ILLEGAL_VALUE = Rule(
    "MG310", "illegal-value", E, "A value is outside the range mgflib accepts.",
    "rd, td, rs, ts in [0,1]; ed ≥ 0; roughness ≥ 0; the real part of ir > 1e-6; sides 1 or 2; "
    "cxy x, y ≥ 0 with x + y ≤ 1; cct ≥ 1000 K; a cspec that is empty after trimming to "
    "380–780 nm or has no luminance; cmix weights summing to ≤ 0.",
    bad="rd 1.2\ncct 900\n", good="rd .8\ncct 2700\n", mgflib="EILL",
)  # fmt: skip


def illegal_cxy(at: Reporter[N], node: N, words: Sequence[str], x: float, y: float) -> bool:
    if x < 0 or y < 0 or x + y > 1:
        at.at_node(node, ILLEGAL_VALUE, f"cxy {words[1]} {words[2]}: x and y must be ≥ 0 with "
                   "x + y ≤ 1")  # fmt: skip
        return True
    return False


def illegal_cspec(at: Reporter[N], node: N, problems: list[str]) -> bool:
    """`problems`: what the colour module found wrong with the spectrum."""
    if problems:
        at.at_node(node, ILLEGAL_VALUE, "cspec: " + "; ".join(problems))
        return True
    return False


def illegal_cct(at: Reporter[N], node: N, words: Sequence[str], t: float) -> bool:
    if t < 1000:
        at.at_word(node, 1, ILLEGAL_VALUE, f"cct {words[1]}: the temperature must be ≥ 1000 K")
        return True
    return False


def illegal_cmix(at: Reporter[N], node: N, total: float) -> bool:
    if total <= 0:
        at.at_node(node, ILLEGAL_VALUE, f"cmix weights sum to {total:g}; the sum must be > 0")
        return True
    return False


#: The material components that are fractions.
UNIT_COMPONENTS = {"rd", "td", "rs", "ts"}


def illegal_material_value(at: Reporter[N], node: N, words: Sequence[str]) -> bool:
    """A material entity's numbers (`sides`, `ir`, `rd` ... `ts`, `ed`, a roughness)."""
    kw = words[0]
    if kw == "sides":
        if int(words[1]) not in (1, 2):
            at.at_word(node, 1, ILLEGAL_VALUE, f"sides {words[1]}: must be 1 or 2")
            return True
        return False
    a = float(words[1])
    if kw == "ir":
        if a <= FTINY:
            at.at_word(node, 1, ILLEGAL_VALUE, f"ir {words[1]}: the real part must be > 0")
            return True
        return False
    if kw in UNIT_COMPONENTS and not 0 <= a <= 1:
        at.at_word(node, 1, ILLEGAL_VALUE, f"{kw} {words[1]}: must be within [0, 1]")
        return True
    if kw == "ed" and a < 0:
        at.at_word(node, 1, ILLEGAL_VALUE, f"ed {words[1]}: emittance must be ≥ 0")
        return True
    if kw in ("rs", "ts") and float(words[2]) < 0:
        at.at_word(node, 2, ILLEGAL_VALUE, f"roughness {words[2]} must be ≥ 0")
        return True
    return False


def illegal_texture_size(at: Reporter[N], node: N, words: Sequence[str], index: int) -> None:
    if float(words[index]) <= 0:
        at.at_word(node, index, ILLEGAL_VALUE, f"texture size {words[index]}: must be > 0")


ENERGY_NOT_CONSERVED = Rule(
    "MG311", "energy-not-conserved", E, "The material's rd + td + rs + ts exceeds 1.",
    "The spec requires the sum to be strictly below 1. mgflib never checks it; Radiance's "
    "mgf2rad rejects such non-emitting materials (`Illegal material specification`). Reported "
    "once per material at the component that crossed 1, when geometry uses it; a sum of "
    "exactly 1 is a warning.",
    bad="m bad =\n  rd .9\n  rs .2 0\n", good="m ok =\n  rd .7\n  rs .2 0\n",
    mgflib="accepts; mgf2rad EBADMAT",
)  # fmt: skip


def energy_not_conserved(
    at: Reporter[N],
    state: _Components,
    where: dict[str, tuple[str, int, int]],
    label: str,
    related: tuple[Related, ...],
) -> None:
    """A material at its first use by geometry; `where` holds where each component was set."""
    total = state.rd + state.td + state.rs + state.ts
    if total < 1 or state.ed > 0.1 and total <= 1:
        return
    last = max((k for k in UNIT_COMPONENTS if k in where), key=lambda k: where[k][1],
               default=None)  # fmt: skip
    if last is None:
        return
    path, s, e = where[last]
    used = [k for k in ("rd", "td", "rs", "ts") if getattr(state, k)]
    parts = " + ".join(f"{k} {getattr(state, k):g}" for k in used)
    if total > 1:
        at.report(ENERGY_NOT_CONSERVED, f"{label}: {parts} = {total:g} > 1 (not energy conserving)",
                  s, e, path=path, related=related)  # fmt: skip
    else:
        at.report(ENERGY_NOT_CONSERVED, f"{label}: {parts} = 1; the spec asks for a sum below 1",
                  s, e, path=path, related=related, severity=Severity.WARNING)  # fmt: skip


class _Components(Protocol):
    """A material's reflectance and emittance components."""

    rd: float
    td: float
    rs: float
    ts: float
    ed: float


CXY_OUTSIDE_LOCUS = Rule(
    "MG312", "cxy-outside-locus", W, "A `cxy` chromaticity lies outside the spectrum locus.",
    "No real colour has it; mgflib only checks x, y ≥ 0 and x + y ≤ 1. y = 0 also breaks "
    "translators that divide by y.", bad="cxy 0 .38\n", good="cxy .3 .38\n",
)  # fmt: skip


def cxy_outside_locus(
    at: Reporter[N],
    node: N,
    words: Sequence[str],
    x: float,
    y: float,
    in_locus: Callable[[float, float], bool],
) -> None:
    if y == 0:
        at.at_word(node, 2, CXY_OUTSIDE_LOCUS, "y = 0 has no luminance (translators divide by y)")
    elif not in_locus(x, y):
        at.at_node(
            node, CXY_OUTSIDE_LOCUS, f"({words[1]}, {words[2]}) lies outside the spectrum locus"
        )


CSPEC_OUTSIDE_VISIBLE = Rule(
    "MG313", "cspec-outside-visible", W, "A `cspec` range reaches outside 380–780 nm.",
    "Samples outside the visible range are dropped by mgflib; the spec asks for 380–780.",
    bad="cspec 300 800 1 1 1 1 1 1\n", good="cspec 380 780 1 1\n",
)  # fmt: skip


def cspec_outside_visible(
    at: Reporter[N], node: N, words: Sequence[str], lmin: float, lmax: float
) -> None:
    if lmin < 380 or lmax > 780:
        at.at_node(node, CSPEC_OUTSIDE_VISIBLE, f"cspec {words[1]}–{words[2]} nm reaches outside "
                   "380–780 nm; those samples are dropped")  # fmt: skip


CSPEC_MGFLIB_BUG = Rule(
    "MG314", "cspec-mgflib-bug", W, "mgflib reads this spectrum wrongly.",
    "mgflib pairs unfiltered samples with the wrong ȳ weights and shifts fine-step spectra "
    "that do not start at 380 nm, so it may reject a correct spectrum (`cspec 550 560 1 0`) or "
    "compute a different colour. mgfe computes it correctly; other readers will not.",
    mgflib="EILL or a shifted colour",
    bad='cspec 550 560 1 0\n',
    good='cspec 540 570 0 1 0 0\n',
)  # fmt: skip


def cspec_mgflib_bug(at: Reporter[N], node: N, bug: str | None) -> None:
    """`bug`: how mgflib misreads the spectrum (the colour module's finding), if it does."""
    if bug:
        at.at_node(node, CSPEC_MGFLIB_BUG, bug)


UNUSUAL_ROUGHNESS = Rule(
    "MG315", "unusual-roughness", H, "A specular roughness above 0.2 is unusual.",
    "mgfdoc calls roughness (RMS facet slope) values above about 0.2 unusual.",
    bad="rs .05 .5\n", good="rs .05 .05\n",
)  # fmt: skip


def unusual_roughness(at: Reporter[N], node: N, words: Sequence[str]) -> None:
    if float(words[2]) > 0.2:
        at.at_word(node, 2, UNUSUAL_ROUGHNESS, f"roughness {words[2]} is unusually high (> 0.2)")


CMIX_MIXED_KINDS = Rule(
    "MG316", "cmix-mixed-kinds", I, "`cmix` repeats a colour or mixes spectral and xy colours.",
    "Legal; mgfdoc: it is safest to mix colours that are all spectral or all CIE xy.",
    bad='c r =\n  cxy .64 .33\ncmix 1 r 1 r\n',
    good='c r =\n  cxy .64 .33\nc g =\n  cxy .3 .6\ncmix 1 r 1 g\n',
)  # fmt: skip


def cmix_mixed_kinds(at: Reporter[N], node: N, names: list[str], spectral: set[bool]) -> None:
    """`names`: the colours mixed (resolved ones); `spectral`: which kinds they are."""
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        at.at_node(
            node, CMIX_MIXED_KINDS, f"colour {', '.join(f'`{n}`' for n in dup)} appears twice"
        )
    if len(spectral) > 1:
        at.at_node(node, CMIX_MIXED_KINDS, "mixes spectral and CIE xy colours")


DEGENERATE_PRIMITIVE = Rule(
    "MG317", "degenerate-primitive", E, "A primitive is degenerate: zero size, coincident ends, "
    "radii of opposite signs, torus or ring radii in the wrong order, zero prism area or length.",
    "These are mgflib's own checks (`sph c 0`, `cone a 1 a 2`, `ring c 2 1`, `torus c -1 2`, "
    "`prism a b c 0`, collinear prism bases).", bad="ring c 2 1\n", good="ring c 1 2\n",
    mgflib="EILL",
)  # fmt: skip


def degenerate_sphere(at: Reporter[N], node: N, radius: float) -> bool:
    """`radius` as mgflib reads it (|r| ≤ FTINY is 0)."""
    if radius == 0:
        at.at_word(node, 2, DEGENERATE_PRIMITIVE, "a sphere of radius 0")
        return True
    return False


def degenerate_radii(at: Reporter[N], node: N, kw: str, r1: float, r2: float, word: int) -> bool:
    """A `cyl` or `cone`'s radii as mgflib reads them; `word`: the first radius's index."""
    if r1 == 0 and r2 == 0:
        at.at_word(
            node,
            word,
            DEGENERATE_PRIMITIVE,
            f"a {kw} with zero radius" if kw == "cyl" else "both cone radii are zero",
        )
        return True
    if r1 * r2 < 0:
        at.at_node(
            node,
            DEGENERATE_PRIMITIVE,
            "cone radii of opposite signs (both must be ≥ 0, or both ≤ 0 for inward normals)",
        )
        return True
    return False


def coincident_ends(at: Reporter[N], node: N, kw: str, length: float) -> bool:
    """A `cyl` or `cone` whose axis is `length` long."""
    if length <= FTINY:
        at.at_node(
            node,
            DEGENERATE_PRIMITIVE,
            f"the two ends of the {kw} coincide"
            + ("; use `ring` for a flat annulus" if kw == "cone" else ""),
        )
        return True
    return False


def degenerate_prism_length(at: Reporter[N], node: N, words: Sequence[str], length: float) -> bool:
    if abs(length) <= FTINY:
        at.at_word(node, len(words) - 1, DEGENERATE_PRIMITIVE, "prism length is zero")
        return True
    return False


def degenerate_prism_base(at: Reporter[N], node: N, area: float) -> bool:
    """`area`: the length of mgflib's prism normal (twice the base's vector area)."""
    if area <= FTINY * FTINY:
        at.at_node(
            node,
            DEGENERATE_PRIMITIVE,
            "the prism base has no area (collinear, repeated or self-cancelling vertices)",
        )
        return True
    return False


def degenerate_ring(at: Reporter[N], node: N, words: Sequence[str], rmin: float, rmax: float
                    ) -> bool:  # fmt: skip
    if rmin < 0 or rmax <= rmin:
        at.at_node(
            node,
            DEGENERATE_PRIMITIVE,
            f"ring radii {words[2]} {words[3]}: need 0 ≤ rmin < rmax",
        )
        return True
    return False


def degenerate_torus(at: Reporter[N], node: N, words: Sequence[str], rmin: float, rmax: float
                     ) -> bool:  # fmt: skip
    s = math.copysign(1.0, rmin) if rmin != 0 else math.copysign(1.0, rmax)
    if rmin == 0 and rmax == 0 or s * (rmax - rmin) <= 0:
        at.at_node(
            node,
            DEGENERATE_PRIMITIVE,
            f"torus radii {words[2]} {words[3]}: need 0 ≤ rmin "
            "< rmax (outward) or rmax < rmin ≤ 0 (inward)",
        )
        return True
    return False


MISSING_NORMAL = Rule(
    "MG318", "missing-normal", E, "A `ring` or `torus` centre vertex has no normal.",
    "Their plane is defined by the centre's normal; give it with `n dx dy dz`.",
    bad="v c =\n  p 0 0 0\nring c 0 1\n", good="v c =\n  p 0 0 0\n  n 0 0 1\nring c 0 1\n",
    mgflib="EILL",
)  # fmt: skip


def missing_normal(
    at: Reporter[N], node: N, words: Sequence[str], centre: Sequence[Corner] | None
) -> bool:
    """A `ring` or `torus` and its centre vertex (None: not resolved)."""
    if centre is not None and centre[0].normal is None:
        at.at_word(node, 1, MISSING_NORMAL, f"centre vertex `{words[1]}` of the {words[0]} has no "
                   "normal")  # fmt: skip
        return True
    return False


CONE_EQUAL_RADII = Rule(
    "MG319", "cone-equal-radii", H, "A `cone` has equal radii: use `cyl`.", bad="cone a 1 b 1\n",
    good="cyl a 1 b\n",
    explanation=(
        'mgfdoc: a cone whose radii are equal is a cylinder and `cyl` should be used; '
        'renderers may treat them differently.'
    ),
)  # fmt: skip


def cone_equal_radii(at: Reporter[N], node: N, words: Sequence[str], r1: float, r2: float) -> None:
    if words[0] == "cone" and r1 == r2:
        at.at_node(node, CONE_EQUAL_RADII, "equal radii: write `cyl "
                   f"{words[1]} {words[2]} {words[3]}`")  # fmt: skip


DEGENERATE_FACE = Rule(
    "MG320", "degenerate-face", W, "A face has fewer than three distinct vertices, repeats a "
    "vertex next to itself, or has zero area.",
    "mgflib accepts `f a a a`; renderers drop or mis-shade such faces. Seams for holes repeat "
    "vertices legitimately, but never two in a row.", bad="f a a b\n", good="f a b c\n",
)  # fmt: skip
NON_PLANAR_FACE = Rule(
    "MG321", "non-planar-face", W, "A face's vertices do not lie in one plane.",
    "The spec requires planar polygons and mgflib does not check; the tolerance is 1e-3 of the "
    "face's size.", bad="f a b c top\n", good="f a b c\nf a c top\n",
)  # fmt: skip


def face(at: Reporter[N], node: N, verts: Sequence[Corner], holes: list[int]) -> bool:
    """Repeats and zero area (MG320), then planarity (MG321), of a face (pure Python: faces
    are the common case).

    False when the face is degenerate: such a face is not passed on to geometry.
    """
    bounds = [0, *holes, len(verts)] if holes else (0, len(verts))
    for a, b in zip(bounds, bounds[1:], strict=False):
        contour = verts[a:b]
        prev = contour[-1].name
        for v in contour:
            if v.name == prev:
                at.at_node(node, DEGENERATE_FACE, f"vertex `{prev}` repeats next to itself")
                return False
            prev = v.name
        # With no adjacent repeats a triangle has three distinct vertices; longer ones may not.
        n = b - a
        if n == 4:
            # Without adjacent repeats, two names would have to alternate (no set needed).
            few = contour[0].name == contour[2].name and contour[1].name == contour[3].name
        else:
            few = n > 4 and len({v.name for v in contour}) < 3
        if few:
            at.at_node(node, DEGENERATE_FACE, "a face needs at least three distinct vertices")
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
        # What min() and max() return, without their calls (faces are most entities).
        if x2 < lox:
            lox = x2
        elif x2 > hix:
            hix = x2
        if y2 < loy:
            loy = y2
        elif y2 > hiy:
            hiy = y2
        if z2 < loz:
            loz = z2
        elif z2 > hiz:
            hiz = z2
        x1, y1, z1 = x2, y2, z2
    size = max(hix - lox, hiy - loy, hiz - loz)
    ln = math.sqrt(nx * nx + ny * ny + nz * nz)
    if size == 0 or ln <= 1e-12 * size * size:
        at.at_node(node, DEGENERATE_FACE, "the face has zero area (its vertices are collinear)")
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
            at.at_node(
                node,
                NON_PLANAR_FACE,
                f"the face is not planar: a vertex is {dev:.3g} off its "
                f"plane ({dev / size:.1%} of its size)",
            )
    return True


# ------------------------------------------------------------------ geometry's primitives
# Geometry checks primitives built without the checker (the API) with its own wording; on the
# lint path the checker has rejected these before geometry sees them.


_Found = tuple[Rule, str, None]


def geometry_degenerate_sphere(r: float) -> _Found | None:
    if r == 0:
        return DEGENERATE_PRIMITIVE, "sphere radius is zero", None
    return None


def geometry_degenerate_cone(kw: str, r1: float, r2: float, h: float) -> list[_Found]:
    """A `cyl` or `cone`'s radii and axis length `h`."""
    out: list[_Found] = []
    if r1 == 0 and r2 == 0:
        msg = f"{kw} radius is zero" if kw == "cyl" else "both cone radii are zero"
        out.append((DEGENERATE_PRIMITIVE, msg, None))
    elif r1 * r2 < 0:
        out.append(
            (DEGENERATE_PRIMITIVE, f"cone radii {r1:g} and {r2:g} have opposite signs", None)
        )
    if h == 0:
        out.append((DEGENERATE_PRIMITIVE, f"{kw} end points coincide (zero axis length)", None))
    return out


def geometry_degenerate_torus(rmin: float, rmax: float) -> _Found | None:
    if rmin == 0 and rmax == 0:
        return DEGENERATE_PRIMITIVE, "torus radii are both zero", None
    if rmin * rmax < 0:
        return (
            DEGENERATE_PRIMITIVE,
            (
                f"torus radii {rmin:g}, {rmax:g} have opposite signs "
                "(a spindle torus cannot be written)"
            ),
            None,
        )
    s = (1 if rmin > 0 else -1) if rmin != 0 else (1 if rmax > 0 else -1)
    if s * (rmax - rmin) <= 0:
        return (
            DEGENERATE_PRIMITIVE,
            (f"torus needs |rmax| > |rmin|, got rmin={rmin:g}, rmax={rmax:g}"),
            None,
        )
    return None


def geometry_degenerate_ring(rmin: float, rmax: float) -> _Found | None:
    if rmin < 0 or rmax <= rmin:
        return (
            DEGENERATE_PRIMITIVE,
            (f"ring needs 0 <= rmin < rmax, got rmin={rmin:g}, rmax={rmax:g}"),
            None,
        )
    return None


def geometry_degenerate_prism(length: float) -> _Found | None:
    if length == 0:
        return DEGENERATE_PRIMITIVE, "prism length is zero", None
    return None


def missing_centre_normal(kw: str, name: str, usable: bool) -> _Found | None:
    """Geometry's `ring` or `torus` and whether its centre vertex `name` has a usable normal."""
    if usable:
        return None
    return MISSING_NORMAL, f"centre vertex '{name}' of {kw} has no normal", None
