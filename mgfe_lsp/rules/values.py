"""MG3xx values: numbers out of range, degenerate primitives, transforms and arrays.

Each rule is declared once, here; its constant is named after the rule.
"""

from __future__ import annotations

from mgfe_lsp.diagnostics import Rule, Severity

E, W, I, H = Severity.ERROR, Severity.WARNING, Severity.INFO, Severity.HINT  # noqa: E741

ZERO_SCALE = Rule(
    "MG301", "zero-scale", Severity.ERROR,
    "A transform scales by zero (`-s 0`), which collapses the geometry.",
    "mgflib rejects it. A negative scale is allowed: it reflects through the origin and flips "
    "the face orientation.",
    bad="xf -s 0\n", good="xf -s 2\n", mgflib="ETYPE",
)  # fmt: skip
BAD_ARRAY_COUNT = Rule(
    "MG302", "bad-array-count", Severity.ERROR,
    "`-a N` needs a positive integer instance count.",
    "mgflib reads the count with `atoi` and never checks it: `-a 0`, `-a -3` and `-a x` give "
    "one instance and `-a` with no count crashes it. The spec requires a positive integer.",
    bad="xf -a 0 -t 1 0 0\n", good="xf -a 3 -t 1 0 0\n", mgflib="accepts (crashes on `xf -a`)",
)  # fmt: skip
TOO_MANY_ARRAY_DIMENSIONS = Rule(
    "MG303", "too-many-array-dimensions", Severity.ERROR,
    "More than 8 `-a` flags on one transform.",
    "mgflib allows at most 8 array dimensions per `xf` (`XF_MAXDIM`) and reports "
    "`Out of memory` for a ninth. Nest transforms instead.",
    mgflib="EMEM",
    bad='xf -a 2 -a 2 -a 2 -a 2 -a 2 -a 2 -a 2 -a 2 -a 2\nxf\n',
    good='xf -a 2 -a 2 -a 2 -a 2\nxf -a 2 -a 2 -a 2 -a 2 -a 2\nxf\nxf\n',
)  # fmt: skip
NON_POSITIVE_REPEAT = Rule(
    "MG304", "non-positive-repeat", Severity.WARNING,
    "`-i N` with N ≤ 0 applies the flags after it zero times.",
    bad="xf -i 0 -rz 90\n", good="xf -i 1 -rz 90\n",
    explanation=(
        '`-i N` repeats the flags after it N times; N ≤ 0 makes them do nothing, which is '
        'legal but almost never meant.'
    ),
)  # fmt: skip
ARRAY_TOO_LARGE = Rule(
    "MG305", "array-too-large", Severity.ERROR,
    "An array (with the arrays around it) makes more instances than mgfe expands.",
    "mgfe expands at most `max_instances` instances (10000 by default) for geometry checks and "
    "exports; the rest are not checked. mgflib's counters are 16-bit, so counts above 32767 "
    "also overflow there.",
    bad='xf -a 200 -t 1 0 0 -a 200 -t 0 1 0\nxf\n',
    good='xf -a 20 -t 1 0 0 -a 20 -t 0 1 0\nxf\n',
)  # fmt: skip
NUMBER_OUT_OF_RANGE = Rule(
    "MG306", "number-out-of-range", Severity.ERROR,
    "A number is too large to compute with: its magnitude exceeds 1e30 (or it overflows a "
    "double), a `-i` repeat exceeds 1,000,000, or a transform overflows.",
    "Such numbers overflow to infinity in squares, products and tolerances, and no scene "
    "needs them. The number is read as 1 (a repeat or an overflowing transform as none), so "
    "the rest of the scene is still checked.",
    bad="sph a 1e300\nxf -i 5 -s 1e20\nxf\n", good="sph a 1\nxf -i 5 -s 10\nxf\n",
)  # fmt: skip
ILLEGAL_VALUE = Rule(
    "MG310", "illegal-value", E, "A value is outside the range mgflib accepts.",
    "rd, td, rs, ts in [0,1]; ed ≥ 0; roughness ≥ 0; the real part of ir > 1e-6; sides 1 or 2; "
    "cxy x, y ≥ 0 with x + y ≤ 1; cct ≥ 1000 K; a cspec that is empty after trimming to "
    "380–780 nm or has no luminance; cmix weights summing to ≤ 0.",
    bad="rd 1.2\ncct 900\n", good="rd .8\ncct 2700\n", mgflib="EILL",
)  # fmt: skip
ENERGY_NOT_CONSERVED = Rule(
    "MG311", "energy-not-conserved", E, "The material's rd + td + rs + ts exceeds 1.",
    "The spec requires the sum to be strictly below 1. mgflib never checks it; Radiance's "
    "mgf2rad rejects such non-emitting materials (`Illegal material specification`). Reported "
    "once per material at the component that crossed 1, when geometry uses it; a sum of "
    "exactly 1 is a warning.",
    bad="m bad =\n  rd .9\n  rs .2 0\n", good="m ok =\n  rd .7\n  rs .2 0\n",
    mgflib="accepts; mgf2rad EBADMAT",
)  # fmt: skip
CXY_OUTSIDE_LOCUS = Rule(
    "MG312", "cxy-outside-locus", W, "A `cxy` chromaticity lies outside the spectrum locus.",
    "No real colour has it; mgflib only checks x, y ≥ 0 and x + y ≤ 1. y = 0 also breaks "
    "translators that divide by y.", bad="cxy 0 .38\n", good="cxy .3 .38\n",
)  # fmt: skip
CSPEC_OUTSIDE_VISIBLE = Rule(
    "MG313", "cspec-outside-visible", W, "A `cspec` range reaches outside 380–780 nm.",
    "Samples outside the visible range are dropped by mgflib; the spec asks for 380–780.",
    bad="cspec 300 800 1 1 1 1 1 1\n", good="cspec 380 780 1 1\n",
)  # fmt: skip
CSPEC_MGFLIB_BUG = Rule(
    "MG314", "cspec-mgflib-bug", W, "mgflib reads this spectrum wrongly.",
    "mgflib pairs unfiltered samples with the wrong ȳ weights and shifts fine-step spectra "
    "that do not start at 380 nm, so it may reject a correct spectrum (`cspec 550 560 1 0`) or "
    "compute a different colour. mgfe computes it correctly; other readers will not.",
    mgflib="EILL or a shifted colour",
    bad='cspec 550 560 1 0\n',
    good='cspec 540 570 0 1 0 0\n',
)  # fmt: skip
UNUSUAL_ROUGHNESS = Rule(
    "MG315", "unusual-roughness", H, "A specular roughness above 0.2 is unusual.",
    "mgfdoc calls roughness (RMS facet slope) values above about 0.2 unusual.",
    bad="rs .05 .5\n", good="rs .05 .05\n",
)  # fmt: skip
CMIX_MIXED_KINDS = Rule(
    "MG316", "cmix-mixed-kinds", I, "`cmix` repeats a colour or mixes spectral and xy colours.",
    "Legal; mgfdoc: it is safest to mix colours that are all spectral or all CIE xy.",
    bad='c r =\n  cxy .64 .33\ncmix 1 r 1 r\n',
    good='c r =\n  cxy .64 .33\nc g =\n  cxy .3 .6\ncmix 1 r 1 g\n',
)  # fmt: skip
DEGENERATE_PRIMITIVE = Rule(
    "MG317", "degenerate-primitive", E, "A primitive is degenerate: zero size, coincident ends, "
    "radii of opposite signs, torus or ring radii in the wrong order, zero prism area or length.",
    "These are mgflib's own checks (`sph c 0`, `cone a 1 a 2`, `ring c 2 1`, `torus c -1 2`, "
    "`prism a b c 0`, collinear prism bases).", bad="ring c 2 1\n", good="ring c 1 2\n",
    mgflib="EILL",
)  # fmt: skip
MISSING_NORMAL = Rule(
    "MG318", "missing-normal", E, "A `ring` or `torus` centre vertex has no normal.",
    "Their plane is defined by the centre's normal; give it with `n dx dy dz`.",
    bad="v c =\n  p 0 0 0\nring c 0 1\n", good="v c =\n  p 0 0 0\n  n 0 0 1\nring c 0 1\n",
    mgflib="EILL",
)  # fmt: skip
CONE_EQUAL_RADII = Rule(
    "MG319", "cone-equal-radii", H, "A `cone` has equal radii: use `cyl`.", bad="cone a 1 b 1\n",
    good="cyl a 1 b\n",
    explanation=(
        'mgfdoc: a cone whose radii are equal is a cylinder and `cyl` should be used; '
        'renderers may treat them differently.'
    ),
)  # fmt: skip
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
