"""Rules of the semantic checker, grouped by family (codes are stable; see docs/rules.md).

MG2xx names and contexts, MG3xx values (MG301-MG305 live in transforms.py), MG4xx includes and
files, MG5xx MGFE media, animation and cameras. The checks themselves are in checker.py and
values.py; each rule's explanation says exactly what fires it.
"""

from __future__ import annotations

from mgfe_lsp.diagnostics import Rule, Severity

E, W, I, H = Severity.ERROR, Severity.WARNING, Severity.INFO, Severity.HINT  # noqa: E741

# ------------------------------------------------------------------ MG2xx names and contexts
UNDEFINED_VERTEX = Rule(
    "MG201", "undefined-vertex", E, "A geometric entity or template names a vertex never defined.",
    "Vertices are looked up when they are used; define them with `v name =` before.",
    bad="f a b c\n", good="v a =\n  p 0 0 0\n...\nf a b c\n", mgflib="EUNDEF",
)  # fmt: skip
UNDEFINED_COLOUR = Rule(
    "MG202", "undefined-colour", E, "A colour is reselected, used as a template or mixed before "
    "it is defined.", bad="cmix 1 red 1 blue\n", good="c red =\n  cxy .64 .33\n",
    mgflib="EUNDEF",
    explanation=(
        'Colours are looked up when they are reselected (`c name`), copied (`c x = name`) '
        'or mixed (`cmix`); define them first with `c name =`.'
    ),
)  # fmt: skip
UNDEFINED_MATERIAL = Rule(
    "MG203", "undefined-material", E, "A material is reselected or used as a template before it "
    "is defined.", bad="m glass\n", good="m glass =\n  ts .9 0\n", mgflib="EUNDEF",
    explanation=(
        '`m name` reselects a material that must already exist; `m name =` creates it. A '
        'missing `=` is the usual cause.'
    ),
)  # fmt: skip
UNDEFINED_NAME = Rule(
    "MG204", "undefined-name", E, "An MGFE name (phase function, medium, camera, curve, pcurve, "
    "cv, pv, texture) is used before it is defined.",
    bad="phf cloudy\n", good="phf cloudy =\n  type Isotropic\n",
    explanation=(
        "Every MGFE named context follows MGF's four forms: `phf name =` defines, `phf "
        'name` reselects an existing one.'
    ),
)  # fmt: skip
UNMATCHED_CLOSE = Rule(
    "MG205", "unmatched-context-close", E, "A bare `xf` or `o` closes a context that is not open.",
    bad="o\n", good="o lamp\n...\no\n", mgflib="ECNTXT (Unmatched context close)",
    explanation=(
        'A bare `xf` or `o` pops the innermost transform or object; with nothing open '
        'mgflib stops with `Unmatched context close`.'
    ),
)  # fmt: skip
UNCLOSED_CONTEXT = Rule(
    "MG206", "unclosed-context", W, "An `xf` or `o` context is still open at the end of its file.",
    "The spec asks every file to balance its own contexts; mgflib does not check the top-level "
    "file, but an unbalanced included file can make it loop for ever (see MG403).",
    bad="xf -t 1 0 0\nsph c 1\n", good="xf -t 1 0 0\nsph c 1\nxf\n", mgflib="accepts",
)  # fmt: skip
OVERLAPPING_CONTEXTS = Rule(
    "MG207", "overlapping-contexts", W, "An `o` and an `xf` context overlap instead of nesting.",
    "mgflib pushes array instance names on the object stack, so an overlap inside an array "
    "pops the wrong name and garbles every later object path (an error there).",
    bad="xf -a 2 -t 1 0 0\no part\nxf\no\n", good="o part\nxf -a 2 -t 1 0 0\nxf\no\n",
)  # fmt: skip
SELF_TEMPLATE = Rule(
    "MG208", "self-template", E, "`m a = a` (or `v`, `c`, ...) names itself as its template.",
    "When `a` is undefined, Radiance's mgflib copies an uninitialised record and LBNL's rejects "
    "it; when `a` exists it is a no-op (reported as info).",
    bad="m a = a\n", good="m a =\n", mgflib="accepted (uninitialised) / EUNDEF (LBNL)",
)  # fmt: skip
RESERVED_NAME = Rule(
    "MG209", "reserved-name", W, "A name starts with `_`, which is reserved for the parser.",
    "mgflib generates vertices `_cv1`, `_rv3`, `_pv1`, ... while expanding cones, rings and "
    "prisms, and silently overwrites user vertices of those names.",
    bad="v _cv1 =\n", good="v cv1 =\n", mgflib="accepts (and overwrites)",
)  # fmt: skip
REDEFINITION = Rule(
    "MG210", "redefinition", I, "A named context is defined again (`m a =` when `a` exists).",
    "Legal, and common in real files: the context is reset and redefined; copies made earlier "
    "and geometry already emitted keep the old values. Only a redefinition that changes the "
    "values is reported: a part file repeating the same material block is not.",
    bad='m glass =\n  ts .9 0\nm glass =\n  ts .8 0\n',
    good='m glass =\n  ts .9 0\nm glass2 =\n  ts .8 0\n',
)  # fmt: skip
UNUSED_DEFINITION = Rule(
    "MG211", "unused-definition", H, "A named vertex, colour, material, phase function, medium, "
    "curve, pcurve, cv or pv is defined but never used.",
    "Reported for definitions in the file being checked, not in files it includes (libraries "
    "define more than one scene uses).", tags=("unnecessary",),
    bad='c red =\n  cxy .64 .33\n',
    good=(
        'c red =\n  cxy .64 .33\nm paint =\n'
        '  c red\n  rd .5\nv a =\n  p 0 0 0\n'
        'v b =\n  p 1 0 0\nv c =\n  p 0 1 0\n'
        'f a b c\n'
    ),
)  # fmt: skip
UNNAMED_CONTEXT_CHANGE = Rule(
    "MG212", "field-without-context", W, "A field entity (`cvs`, `deg`, `knt`, `in`, `out`) "
    "appears where no curve or pcurve is current.",
    bad="deg 3\n", good="curve path =\n  deg 3\n",
    explanation=(
        '`cvs`, `deg`, `knt`, `in` and `out` set fields of the current curve or pcurve; '
        'with none selected they change an unnamed one nothing can refer to.'
    ),
)  # fmt: skip
UNNAMED_VERTEX_EDIT = Rule(
    "MG213", "unnamed-vertex-edit", H, "`p` or `n` changes the unnamed vertex, which no entity can "
    "ever reference.", bad="v\np 0 0 0\n", good="v a =\n  p 0 0 0\n", tags=("unnecessary",),
    explanation=(
        'Geometry names its vertices, so the unnamed vertex (selected by a bare `v`) can '
        'never be used: changing it has no effect.'
    ),
)  # fmt: skip

# ------------------------------------------------------------------ MG3xx values
ILLEGAL_VALUE = Rule(
    "MG310", "illegal-value", E, "A value is outside the range mgflib accepts.",
    "rd, td, rs, ts in [0,1]; ed ≥ 0; roughness ≥ 0; the real part of ir > 1e-6; sides 1 or 2; "
    "cxy x, y ≥ 0 with x + y ≤ 1; cct ≥ 1000 K; a cspec that is empty after trimming to "
    "380–780 nm or has no luminance; cmix weights summing to ≤ 0.",
    bad="rd 1.2\ncct 900\n", good="rd .8\ncct 2700\n", mgflib="EILL",
)  # fmt: skip
REFLECTANCE_SUM = Rule(
    "MG311", "energy-not-conserved", E, "The material's rd + td + rs + ts exceeds 1.",
    "The spec requires the sum to be strictly below 1. mgflib never checks it; Radiance's "
    "mgf2rad rejects such non-emitting materials (`Illegal material specification`). Reported "
    "once per material at the component that crossed 1, when geometry uses it; a sum of "
    "exactly 1 is a warning.",
    bad="m bad =\n  rd .9\n  rs .2 0\n", good="m ok =\n  rd .7\n  rs .2 0\n",
    mgflib="accepts; mgf2rad EBADMAT",
)  # fmt: skip
CXY_LOCUS = Rule(
    "MG312", "cxy-outside-locus", W, "A `cxy` chromaticity lies outside the spectrum locus.",
    "No real colour has it; mgflib only checks x, y ≥ 0 and x + y ≤ 1. y = 0 also breaks "
    "translators that divide by y.", bad="cxy 0 .38\n", good="cxy .3 .38\n",
)  # fmt: skip
CSPEC_RANGE = Rule(
    "MG313", "cspec-outside-visible", W, "A `cspec` range reaches outside 380–780 nm.",
    "Samples outside the visible range are dropped by mgflib; the spec asks for 380–780.",
    bad="cspec 300 800 1 1 1 1 1 1\n", good="cspec 380 780 1 1\n",
)  # fmt: skip
CSPEC_MGFLIB = Rule(
    "MG314", "cspec-mgflib-bug", W, "mgflib reads this spectrum wrongly.",
    "mgflib pairs unfiltered samples with the wrong ȳ weights and shifts fine-step spectra "
    "that do not start at 380 nm, so it may reject a correct spectrum (`cspec 550 560 1 0`) or "
    "compute a different colour. mgfe computes it correctly; other readers will not.",
    mgflib="EILL or a shifted colour",
    bad='cspec 550 560 1 0\n',
    good='cspec 540 570 0 1 0 0\n',
)  # fmt: skip
ROUGHNESS = Rule(
    "MG315", "unusual-roughness", H, "A specular roughness above 0.2 is unusual.",
    "mgfdoc calls roughness (RMS facet slope) values above about 0.2 unusual.",
    bad="rs .05 .5\n", good="rs .05 .05\n",
)  # fmt: skip
CMIX_STYLE = Rule(
    "MG316", "cmix-mixed-kinds", I, "`cmix` repeats a colour or mixes spectral and xy colours.",
    "Legal; mgfdoc: it is safest to mix colours that are all spectral or all CIE xy.",
    bad='c r =\n  cxy .64 .33\ncmix 1 r 1 r\n',
    good='c r =\n  cxy .64 .33\nc g =\n  cxy .3 .6\ncmix 1 r 1 g\n',
)  # fmt: skip
DEGENERATE = Rule(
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
EQUAL_RADII = Rule(
    "MG319", "cone-equal-radii", H, "A `cone` has equal radii: use `cyl`.", bad="cone a 1 b 1\n",
    good="cyl a 1 b\n",
    explanation=(
        'mgfdoc: a cone whose radii are equal is a cylinder and `cyl` should be used; '
        'renderers may treat them differently.'
    ),
)  # fmt: skip
FACE_REPEATS = Rule(
    "MG320", "degenerate-face", W, "A face has fewer than three distinct vertices, repeats a "
    "vertex next to itself, or has zero area.",
    "mgflib accepts `f a a a`; renderers drop or mis-shade such faces. Seams for holes repeat "
    "vertices legitimately, but never two in a row.", bad="f a a b\n", good="f a b c\n",
)  # fmt: skip
NON_PLANAR = Rule(
    "MG321", "non-planar-face", W, "A face's vertices do not lie in one plane.",
    "The spec requires planar polygons and mgflib does not check; the tolerance is 1e-3 of the "
    "face's size.", bad="f a b c top\n", good="f a b c\nf a c top\n",
)  # fmt: skip

# ------------------------------------------------------------------ MG4xx includes and files
FILE_NOT_FOUND = Rule(
    "MG401", "file-not-found", E, "An included or referenced file does not exist.",
    "Paths are relative to the directory of the file that names them.",
    mgflib="ENOFILE",
    bad='i lamps/desk.mgf\n',
    good='# after creating lamps/desk.mgf\ni lamps/desk.mgf\n',
)  # fmt: skip
ABSOLUTE_PATH = Rule(
    "MG402", "absolute-include-path", E, "An include or file path is absolute.",
    "The MGF spec forbids absolute paths; Radiance's mgflib accepts them, MGF97 mangles them.",
    bad="i /home/me/lamp.mgf\n", good="i lib/lamp.mgf\n", mgflib="accepts",
)  # fmt: skip
UNBALANCED_INCLUDE = Rule(
    "MG403", "unbalanced-include", E, "An included file leaves `xf` or `o` unbalanced.",
    "mgflib loops for ever on such an include (without a transform), or garbles the stack.",
    mgflib="hangs",
    bad='# main.mgf\ni part.mgf\n# part.mgf\nxf -t 1 0 0\n',
    good='# part.mgf\nxf -t 1 0 0\nxf\n',
)  # fmt: skip
INCLUDE_CYCLE = Rule(
    "MG404", "include-cycle", E, "A file includes itself, directly or through other files.",
    "mgflib recurses until it crashes.", mgflib="segmentation fault",
    bad='# a.mgf\ni b.mgf\n# b.mgf\ni a.mgf\n',
    good='# a.mgf\ni b.mgf\n# b.mgf\n# (no include back)\n',
)  # fmt: skip
INCLUDE_DEPTH = Rule(
    "MG405", "include-too-deep", E, "Includes nest deeper than 32 files, or one file reaches "
    "more than 2000 includes.",
    explanation=(
        'mgfe follows includes at most 32 files deep; deeper chains are almost always a '
        'cycle through many files.'
    ),
    bad='# f0.mgf includes f1.mgf, which includes f2.mgf, ... f40.mgf\n',
    good='# keep include chains short\n',
)  # fmt: skip
PATH_PORTABILITY = Rule(
    "MG406", "non-portable-path", H, "A path is not portable: backslashes, a drive letter, upper "
    "case, blanks, or names longer than ISO-9660 8.3.",
    "The spec asks for `/` separators, lower case and 8.3 names (directories of at most 8 "
    "characters); mgflib paths are limited to 95 characters. MGFE's own four-letter suffix "
    "(`car.mgfe`) is allowed: the 8.3 rule is MGF's and cannot apply to it.",
    bad="i Lib\\LongLampName.MGF\n", good="i lib/lamp.mgf\n",
)  # fmt: skip
BAD_IES = Rule(
    "MG407", "invalid-ies-file", E, "An `ies` file is not a well-formed IES LM-63 file.",
    "Checked: the header, keyword lines, TILT, the counts line and that the angle and candela "
    "counts match.",
    bad='ies lamp.ies\n# lamp.ies: TILT=NONE, then a truncated counts line\n',
    good='ies lamp.ies -m 1\n# lamp.ies: a complete LM-63 file\n',
)  # fmt: skip
NOT_A_FILE = Rule(
    "MG408", "include-directory", E, "An include names a directory, not a file.",
    "mgflib reads a directory as an empty file and says nothing.", mgflib="accepts (empty)",
    bad='i lamps\n',
    good='i lamps/desk.mgf\n',
)  # fmt: skip
BAD_GRID = Rule(
    "MG409", "invalid-grid-file", E, "A `ktgridfile` or `albedogridfile` is not a valid grid.",
    "The grid format is documented in docs/gridfile.md: `nx ny nz`, then nx·ny·nz "
    "non-negative numbers (x fastest); albedo values within [0,1].",
    bad='mpm fog =\n  ktgridfile fog.grd\n# fog.grd: `2 2 2` then only 7 values\n',
    good='mpm fog =\n  ktgridfile fog.grd\n# fog.grd: `2 2 2` then 8 values\n',
)  # fmt: skip

OUTSIDE_WORKSPACE = Rule(
    "MG410", "path-outside-workspace", E, "An included or referenced file lies outside the "
    "workspace root (after resolving symlinks), so it is not read.",
    "A scene may only name files inside its workspace: the configured root, else the nearest "
    "folder holding an mgfe configuration or a version-control root, else the folder of the "
    "file being checked. `../` that climbs out of it, or a symlink that points out of it, is "
    "refused, so a scene cannot make the linter read (and quote) files such as `/etc/passwd`. "
    "`allow-outside-workspace = true` in the configuration, `--allow-outside-workspace` or the "
    "server setting `allowOutsideWorkspace` lifts this.",
    bad="i ../../../../etc/passwd\n", good="i lib/lamp.mgf\n",
)  # fmt: skip
NOT_REGULAR = Rule(
    "MG411", "unreadable-file", E, "An included or referenced path is not a regular file that "
    "can be read: a device, a FIFO, a socket, or a file without read permission.",
    "Only regular files are read: `/dev/zero` would fill memory and a FIFO would wait for a "
    "writer for ever. mgflib reads whatever it is given.",
    bad="ies lamp.ies\n# lamp.ies: a named pipe (FIFO)\n", good="ies lamp.ies\n",
)  # fmt: skip
FILE_TOO_LARGE = Rule(
    "MG412", "file-too-large", E, "A scene, include, IES, grid or texture file is larger than "
    "mgfe reads (64 MiB).",
    "The cap is applied before anything reads the file in full, so an enormous file cannot "
    "exhaust memory.",
    bad="i huge.mgf\n# huge.mgf: 100 MB\n", good="# split the scene into includes\n",
)  # fmt: skip

# ------------------------------------------------------------------ MG5xx MGFE
PHF_RANGE = Rule(
    "MG501", "phase-parameter-range", E, "A phase-function parameter is out of range: |k| < 1, "
    "|l| < 1, 0 ≤ r ≤ 1.", bad="phf p =\n  type Schlick\n  k 1.2\n",
    good="phf p =\n  type Schlick\n  k .7\n",
    explanation=(
        'Schlick-style and Henyey-Greenstein phase functions diverge at |k| = 1; the mixing'
        ' weight r is a fraction.'
    ),
)  # fmt: skip
PHF_IGNORED = Rule(
    "MG502", "phase-parameter-ignored", I, "A phase-function parameter is set that its type "
    "ignores.",
    "Isotropic uses none; Henyey-Greenstein and Schlick use k (the asymmetry); Schlick2 (two "
    "Schlick lobes mixed by r) uses k, l and r.", tags=("unnecessary",),
    bad='phf p =\n  type Isotropic\n  k .5\nmpm fog =\n  kt .1\nv c =\n  p 0 0 0\nsph c 1\n',
    good='phf p =\n  type Henyey-Greenstein\n  k .5\n',
)  # fmt: skip
MEDIUM_RANGE = Rule(
    "MG503", "medium-value-range", E, "A participating-medium value is out of range: albedo in "
    "[0,1], em ≥ 0, kt ≥ 0.", bad="albedo 1.3\n", good="albedo .9\n",
    explanation=(
        'The albedo is the scattering fraction of extinction, a value in [0, 1]; emission '
        'and extinction cannot be negative.'
    ),
)  # fmt: skip
MEDIUM_OPEN = Rule(
    "MG504", "medium-in-open-surface", W, "A participating medium is attached to a surface that "
    "does not enclose a volume.",
    "In plain MGF, `cyl` and `cone` are open tubes and `f`/`ring` are surfaces; a medium needs a "
    "closed solid (sph, prism, torus, rectprism; cyl and cone in MGFE files) or fullspace.",
    bad='# scene.mgf\nmpm fog =\n  kt .1\nv a =\n  p 0 0 0\nv b =\n  p 0 0 1\ncyl a 1 b\n',
    good=(
        '# scene.mgfe: cyl is closed there\n'
        'mpm fog =\n  kt .1\nv a =\n  p 0 0 0\n'
        'v b =\n  p 0 0 1\ncyl a 1 b\n'
    ),
)  # fmt: skip
NURBS_DEGREE = Rule(
    "MG505", "nurbs-degree", E, "A NURBS curve's degree is below 1 or above what its control "
    "points allow, or a channel's motion path has no degree, knots or control points.",
    "A NURBS curve of degree 0 is a set of points, not a curve; one of degree d needs at least "
    "d + 1 control points. A curve a channel follows must have all three of `deg`, `knt` and "
    "`cvs`, or it cannot be evaluated.",
    bad="cv c0 = 0 0 0 1\ncv c1 = 1 0 0 1\ncurve p =\n  deg 3\n  knt 0 0 0 0 1 1\n  cvs c0 c1\n",
    good="cv c0 = 0 0 0 1\ncv c1 = 1 0 0 1\ncurve p =\n  deg 1\n  knt 0 0 1 1\n  cvs c0 c1\n",
)  # fmt: skip
NURBS_KNOTS = Rule(
    "MG506", "nurbs-knots", E, "A NURBS knot vector is decreasing or has the wrong length.",
    "A curve with n control points of degree d needs n + d + 1 non-decreasing knots.",
    bad='cv c0 = 0 0 0 1\ncv c1 = 1 0 0 1\ncurve p =\n  deg 1\n  knt 0 1 1\n  cvs c0 c1\n',
    good='cv c0 = 0 0 0 1\ncv c1 = 1 0 0 1\ncurve p =\n  deg 1\n  knt 0 0 1 1\n  cvs c0 c1\n',
)  # fmt: skip
CV_WEIGHT = Rule(
    "MG507", "nurbs-weight", E, "A control vertex weight is not positive.",
    bad="cv a = 0 0 0 0\n", good="cv a = 0 0 0 1\n",
    explanation=(
        'Rational B-spline weights divide the coordinates; zero or negative weights break '
        'the curve.'
    ),
)  # fmt: skip
PCURVE_KEYS = Rule(
    "MG508", "keyframes-not-increasing", E, "A pcurve's keyframes are not strictly increasing in "
    "their input x.",
    explanation=(
        'Keyframes give output y at input x (time); a pcurve must list them in strictly '
        'increasing x.'
    ),
    bad=(
        'pv k0 = 1 0 TAN_LINEAR 0 0 TAN_LINEAR 0 0\n'
        'pv k1 = 0 1 TAN_LINEAR 0 0 TAN_LINEAR 0 0\n'
        'pcurve t =\n  cvs k0 k1\n'
    ),
    good=(
        'pv k0 = 0 0 TAN_LINEAR 0 0 TAN_LINEAR 0 0\n'
        'pv k1 = 1 1 TAN_LINEAR 0 0 TAN_LINEAR 0 0\n'
        'pcurve t =\n  cvs k0 k1\n'
    ),
)  # fmt: skip
CHANNEL_OBJECT = Rule(
    "MG509", "channel-unknown-object", E, "A channel animates an object name that no `o` in the "
    "scene (includes too) defines.", bad="channel cart XTranslate path [X] t\n",
    good="o cart\n...\no\nchannel cart XTranslate path [X] t\n",
    explanation=(
        'Channels attach animation to an object by the name given with `o`; the name may be'
        ' defined in an included file.'
    ),
)  # fmt: skip
CHANNEL_DUPLICATE = Rule(
    "MG510", "channel-duplicate", W, "Two channels animate the same object and component.",
    explanation=(
        'Two channels driving the same component of one object fight; the second silently '
        'wins in most players.'
    ),
    bad=(
        'o car\no\npv k = 0 0 TAN_LINEAR 0 0 TAN_LINEAR 0 0\n'
        'pcurve t =\n  cvs k\nchannel car XRotate t\n'
        'channel car XRotate t\n'
    ),
    good=(
        'o car\no\npv k = 0 0 TAN_LINEAR 0 0 TAN_LINEAR 0 0\n'
        'pcurve t =\n  cvs k\nchannel car XRotate t\n'
        'channel car YRotate t\n'
    ),
)  # fmt: skip
CHANNEL_SHAPE = Rule(
    "MG511", "channel-form", W, "A channel has a curve without a coordinate, a coordinate without "
    "a curve, or no keyframe curve.",
    "Read as `channel obj type [curve coord] pcurve...`: the coordinate says which coordinate "
    "of the motion-path curve drives the channel, and the pcurves give its timing.",
    bad=(
        'o car\no\ncv c0 = 0 0 0 1\ncv c1 = 1 0 0 1\n'
        'curve p =\n  deg 1\n  knt 0 0 1 1\n'
        '  cvs c0 c1\nchannel car XTranslate p [X]\n'
    ),
    good=(
        'o car\no\ncv c0 = 0 0 0 1\ncv c1 = 1 0 0 1\n'
        'curve p =\n  deg 1\n  knt 0 0 1 1\n'
        '  cvs c0 c1\npv k = 0 0 TAN_LINEAR 0 0 TAN_LINEAR 0 0\n'
        'pcurve t =\n  cvs k\nchannel car XTranslate p [X] t\n'
    ),
)  # fmt: skip
CAMERA = Rule(
    "MG512", "invalid-camera", E, "A camera is degenerate: eye equals centre, the up vector is "
    "zero or parallel to the view direction, or an aperture is outside (0°, 180°).",
    explanation=(
        'A camera needs a view direction (eye ≠ centre), an up vector that is neither zero '
        'nor along that direction, and apertures strictly between 0° and 180°.'
    ),
    bad='cam main =\n  eye 0 0 5\n  center 0 0 5\n',
    good='cam main =\n  eye 0 0 5\n  center 0 0 0\n  up 0 1 0\n  view 60 45\n',
)  # fmt: skip
RECTPRISM = Rule(
    "MG513", "rectprism-corners", E, "`rectprism` corners are not ordered (pmin < pmax in x, y "
    "and z): a zero or negative extent.", bad="rectprism hi lo\n", good="rectprism lo hi\n",
    explanation=(
        '`rectprism pmin pmax` is the box between two corners; pmin must be below pmax on '
        'every axis.'
    ),
)  # fmt: skip
CVS_KIND = Rule(
    "MG514", "cvs-wrong-kind", E, "`cvs` in a curve must name cv points and in a pcurve pv "
    "keyframes.",
    explanation=(
        'The same `cvs` entity lists NURBS control vertices in a `curve` and keyframes in a'
        ' `pcurve`; mixing them up names points of the wrong kind.'
    ),
    bad='cv c0 = 0 0 0 1\npcurve t =\n  cvs c0\n',
    good='pv k0 = 0 0 TAN_LINEAR 0 0 TAN_LINEAR 0 0\npcurve t =\n  cvs k0\n',
)  # fmt: skip
NO_MEDIUM = Rule(
    "MG515", "fullspace-without-medium", W, "`fullspace` is used while no participating medium "
    "(mpm) is selected.",
    explanation=(
        '`fullspace` fills space with the current participating medium; without one '
        'selected it describes nothing.'
    ),
    bad='fullspace\n',
    good='mpm haze =\n  kt .01\nfullspace\n',
)  # fmt: skip
