"""The entity table: the one statement of what each MGF / MGFE keyword means.

The grammar (`grammar/mgfe.lark`) says what a line may look like; this table says what its
words mean: argument names and kinds, the dialect, which contexts an entity reads and writes,
value constraints, the parent entity (for the parser API's handler fallback, MGFE Table 3) and a
short description. The checker, hover, completion, signature help and the formatter read it;
`tests/test_entities.py` checks that it and the grammar cover the same keywords and arguments.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any, Literal

Dialect = Literal["mgf", "mgfe"]
Repeat = Literal["1", "?", "+", "*"]


@dataclass(frozen=True, slots=True)
class Arg:
    """One argument slot.

    kind: `number`, `int`, `name` (a new context name), `ref:<space>` (a reference into a name
    space: vertex, colour, material, phf, mpm, cam, curve, pcurve, cv, pv, texture, object),
    `path`, `=`, `xform` (transform flags), `hole` (an `fh` separator), `enum:<TERMINAL>`,
    `pair` (a cmix weight and colour) or `option:<flag>:<kind>` (a flag and its value).
    """

    name: str
    kind: str
    doc: str = ""
    repeat: Repeat = "1"
    #: Inclusive/exclusive numeric bounds as text, e.g. "[0,1]", "(0,180)", ">=0"; informative
    #: (the checker's rules enforce them and are documented in the rule catalogue).
    bounds: str = ""


@dataclass(frozen=True, slots=True)
class Entity:
    keyword: str
    dialect: Dialect
    category: str
    summary: str
    #: Alternative argument sequences (most entities have one).
    forms: tuple[tuple[Arg, ...], ...]
    reads: tuple[str, ...] = ()
    writes: tuple[str, ...] = ()
    #: MGFE Table 3: entities without their own handler reach this one's.
    parent: str | None = None
    #: Context entity whose fields this entity sets (`p` -> `v`).
    field_of: tuple[str, ...] = ()
    #: Is this a named context selector with the four forms?
    context: str | None = None
    #: Geometric entity, and the dialects in which it encloses a volume (the checker marks
    #: its primitives closed there: `cyl` and `cone` are open tubes in MGF 2.0, solids in MGFE).
    geometry: bool = False
    solid_in: tuple[Dialect, ...] = ()
    notes: str = ""

    def usage(self) -> str:
        """One-line signature per form, e.g. `p x y z`."""
        return " | ".join(
            " ".join([self.keyword, *(_arg_usage(a) for a in form)]).strip() for form in self.forms
        )


def _arg_usage(a: Arg) -> str:
    text = a.name
    if a.kind == "=":
        text = "="
    return {"1": text, "?": f"[{text}]", "+": f"{text}...", "*": f"[{text}...]"}[a.repeat]


# ------------------------------------------------------------------ building blocks

NUM = "number"


def _num(name: str, doc: str = "", bounds: str = "") -> Arg:
    return Arg(name, NUM, doc, bounds=bounds)


def _ctx_forms(space: str) -> tuple[tuple[Arg, ...], ...]:
    """The four forms of a named context: bare, `id`, `id =`, `id = template`."""
    ident = Arg("id", "name", f"name of the {space} context")
    eq = Arg("=", "=", "define (or reset) the named context")
    tmpl = Arg("template", f"ref:{space}", "existing context whose values are copied")
    return ((), (ident,), (ident, eq), (ident, eq, tmpl))


def _ctx(keyword: str, dialect: Dialect, space: str, summary: str, **kw: Any) -> Entity:
    return Entity(
        keyword,
        dialect,
        kw.pop("category", space),
        summary,
        _ctx_forms(space),
        context=space,
        writes=(space,),
        **kw,
    )


def _field(
    keyword: str,
    dialect: Dialect,
    category: str,
    summary: str,
    forms: tuple[tuple[Arg, ...], ...],
    *,
    of: str,
    space: str,
    **kw: Any,
) -> Entity:
    """A field entity of the named context `of` (it writes `space`; `of` is its parent)."""
    return Entity(keyword, dialect, category, summary, forms, writes=(space,), parent=of,
                  field_of=(of,), **kw)  # fmt: skip


def _valued_forms(space: str, what: str, values: tuple[Arg, ...]) -> tuple[tuple[Arg, ...], ...]:
    """Forms of `cv`, `pv` and `texture`: the four context forms, `values` alone (setting the
    current one) and `id = values` (defining a named one)."""
    ident = Arg("id", "name", f"name of the {what}")
    return (*_ctx_forms(space), values, (ident, Arg("=", "="), *values))


_CV_VALUES = (_num("x"), _num("y"), _num("z"), _num("w", "weight", ">0"))
_PV_VALUES = (
    _num("x", "input (time)"),
    _num("y", "output"),
    Arg("intan", "enum:TANGENT", "input tangent kind"),
    _num("ix", "input tangent x"),
    _num("iy", "input tangent y"),
    Arg("outtan", "enum:TANGENT", "output tangent kind"),
    _num("ox", "output tangent x"),
    _num("oy", "output tangent y"),
)


XFORM = Arg(
    "xform",
    "xform",
    "transform flags: -t dx dy dz, -rx/-ry/-rz deg, -s f, -mx/-my/-mz, -i N, -a N",
    repeat="?",
)
V = "ref:vertex"

ENUMS: dict[str, tuple[str, ...]] = {
    "PHF_TYPE": ("Isotropic", "Schlick", "Schlick2", "Henyey-Greenstein"),
    "TANGENT": (
        "TAN_FIXED",
        "TAN_LINEAR",
        "TAN_FLAT",
        "TAN_STEP",
        "TAN_SLOW",
        "TAN_FAST",
        "TAN_SMOOTH",
        "TAN_CLAMPED",
        "TAN_SPLINE",
    ),
    "PRE_INFINITY": (
        "PRE_CONSTANT",
        "PRE_LINEAR",
        "PRE_CYCLE",
        "PRE_CYCLE_RELATIVE",
        "PRE_OSCILLATE",
    ),
    "POST_INFINITY": (
        "POST_CONSTANT",
        "POST_LINEAR",
        "POST_CYCLE",
        "POST_CYCLE_RELATIVE",
        "POST_OSCILLATE",
    ),
    "CHANNEL_TYPE": (
        "XTranslate",
        "YTranslate",
        "ZTranslate",
        "XRotate",
        "YRotate",
        "ZRotate",
        "XScale",
        "YScale",
        "ZScale",
    ),
    "COORD": ("[X]", "[Y]", "[Z]"),
}

#: The transform flags: flag -> argument kinds (the `xf` grammar of the MGF spec and mgflib's
#: xf.c).
XF_FLAGS: dict[str, tuple[str, ...]] = {
    "-t": (NUM, NUM, NUM),
    "-rx": (NUM,),
    "-ry": (NUM,),
    "-rz": (NUM,),
    "-s": (NUM,),
    "-mx": (),
    "-my": (),
    "-mz": (),
    "-i": ("int",),
    "-a": ("int",),
}
XF_FLAG_DOCS: dict[str, str] = {
    "-t": "translate by (dx, dy, dz)",
    "-rx": "rotate counter-clockwise about X by deg degrees",
    "-ry": "rotate counter-clockwise about Y by deg degrees",
    "-rz": "rotate counter-clockwise about Z by deg degrees",
    "-s": "scale uniformly by f (non-zero; negative reflects through the origin)",
    "-mx": "mirror in the YZ plane (negate x)",
    "-my": "mirror in the XZ plane (negate y)",
    "-mz": "mirror in the XY plane (negate z)",
    "-i": "apply the flags that follow N times",
    "-a": "make an array of N instances of the flags that follow (N a positive integer)",
}
#: Transform spellings of other dialects, with what to write instead.
XF_FOREIGN: dict[str, str] = {
    "-sx": "non-uniform scale is a RenderPark extension; MGF has only uniform `-s f`",
    "-sy": "non-uniform scale is a RenderPark extension; MGF has only uniform `-s f`",
    "-sz": "non-uniform scale is a RenderPark extension; MGF has only uniform `-s f`",
    "-r": "rotation about an arbitrary axis is a RenderPark extension; use -rx, -ry, -rz",
}

GEOM_READS = ("material", "vertex", "xf", "object")
MEDIUM_READS = ("mpm", "phf", "xf", "object")

# ------------------------------------------------------------------ the table

_ENTITIES: list[Entity] = [
    # General
    Entity(
        "#",
        "mgf",
        "general",
        "Comment: the rest of the logical line is ignored.",
        ((Arg("text", "word", "anything", "*"),),),
        notes="`#` must be followed by a blank or the line end; `#text` is not a comment.",
    ),
    Entity(
        "{",
        "mgfe",
        "general",
        "Begin a block comment (MGFE), ended by a line starting `}`.",
        ((Arg("text", "word", "anything", "*"),),),
    ),
    Entity(
        "}",
        "mgfe",
        "general",
        "End a block comment (MGFE).",
        ((Arg("text", "word", "anything", "*"),),),
    ),
    Entity(
        "o",
        "mgf",
        "object",
        "Begin an object context `o name`, or end the innermost with `o`.",
        ((), (Arg("name", "name", "object name (pushed on the object stack)"),)),
        writes=("object",),
    ),
    Entity(
        "xf",
        "mgf",
        "transform",
        "Begin a transform context with the given flags, or end the innermost with `xf`.",
        ((XFORM,),),
        writes=("xf",),
    ),
    Entity(
        "i",
        "mgf",
        "include",
        "Include another MGF file, optionally transformed.",
        ((Arg("pathname", "path", "relative path, `/` separated"), XFORM),),
        reads=("xf",),
        parent=None,
    ),
    Entity(
        "ies",
        "mgf",
        "include",
        "Include an IES LM-63 luminaire, optionally scaled (`-m`) and transformed.",
        (
            (
                Arg("pathname", "path", "relative path of the .ies file"),
                Arg("-m mult", "option:-m:number", "multiply all candela values by mult", "?"),
                XFORM,
            ),
        ),
        reads=("xf",),
    ),
    # Materials
    _ctx("m", "mgf", "material", "Get or set the current material context.", category="material"),
    _field(
        "sides",
        "mgf",
        "material",
        "Number of sides of the current material (1 or 2).",
        ((Arg("n", "int", "1: one-sided (back invisible), 2: two-sided", bounds="{1,2}"),),),
        of="m",
        space="material",
    ),
    _field(
        "rd",
        "mgf",
        "material",
        "Diffuse reflectance of the current material.",
        ((_num("rho_d", "photometric diffuse reflectance", "[0,1]"),),),
        of="m",
        space="material",
        reads=("colour",),
    ),
    _field(
        "td",
        "mgf",
        "material",
        "Diffuse transmittance of the current material.",
        ((_num("tau_d", "photometric diffuse transmittance", "[0,1]"),),),
        of="m",
        space="material",
        reads=("colour",),
    ),
    _field(
        "ed",
        "mgf",
        "material",
        "Diffuse emittance of the current material (lm/m²).",
        ((_num("epsilon_d", "emittance in lumens per square metre", ">=0"),),),
        of="m",
        space="material",
        reads=("colour",),
    ),
    _field(
        "rs",
        "mgf",
        "material",
        "Specular reflectance and roughness of the current material.",
        (
            (
                _num("rho_s", "photometric specular reflectance", "[0,1]"),
                _num("alpha_r", "RMS facet slope (roughness)", ">=0"),
            ),
        ),
        of="m",
        space="material",
        reads=("colour",),
    ),
    _field(
        "ts",
        "mgf",
        "material",
        "Specular transmittance and roughness of the current material.",
        (
            (
                _num("tau_s", "photometric specular transmittance", "[0,1]"),
                _num("alpha_t", "RMS facet slope (roughness)", ">=0"),
            ),
        ),
        of="m",
        space="material",
        reads=("colour",),
    ),
    _field(
        "ir",
        "mgf",
        "material",
        "Complex index of refraction of the current material.",
        ((_num("n_real", "real part", ">0"), _num("n_imag", "imaginary part (metals)")),),
        of="m",
        space="material",
    ),
    # Colours
    _ctx("c", "mgf", "colour", "Get or set the current colour context.", category="colour"),
    _field(
        "cxy",
        "mgf",
        "colour",
        "CIE 1931 (x, y) chromaticity of the current colour.",
        ((_num("x", "CIE x", "[0,1]"), _num("y", "CIE y", "[0,1]")),),
        of="c",
        space="colour",
    ),
    _field(
        "cspec",
        "mgf",
        "colour",
        "Relative spectrum of the current colour, sampled evenly from l_min to l_max nm.",
        (
            (
                _num("l_min", "first wavelength (nm)"),
                _num("l_max", "last wavelength (nm)"),
                _num("v1", "first sample"),
                Arg("v", NUM, "further samples", "+"),
            ),
        ),
        of="c",
        space="colour",
    ),
    _field(
        "cct",
        "mgf",
        "colour",
        "Black-body spectrum at the given temperature (K).",
        ((_num("temperature", "correlated colour temperature in kelvin", ">=1000"),),),
        of="c",
        space="colour",
    ),
    _field(
        "cmix",
        "mgf",
        "colour",
        "Mix named colours by relative luminance into the current colour.",
        (
            (
                _num("w1", "weight (relative luminance)"),
                Arg("c1", "ref:colour", "colour"),
                Arg("w_c", "pair", "further weight and colour pairs", "+"),
            ),
        ),
        of="c",
        space="colour",
        reads=("colour",),
    ),
    # Vertices
    _ctx("v", "mgf", "vertex", "Get or set the current vertex context.", category="vertex"),
    _field(
        "p",
        "mgf",
        "vertex",
        "Position of the current vertex.",
        ((_num("x"), _num("y"), _num("z")),),
        of="v",
        space="vertex",
    ),
    _field(
        "n",
        "mgf",
        "vertex",
        "Surface normal of the current vertex (0 0 0: no normal).",
        ((_num("dx"), _num("dy"), _num("dz")),),
        of="v",
        space="vertex",
    ),
    # Geometry
    Entity(
        "f",
        "mgf",
        "geometry",
        "Polygon through the named vertices (counter-clockwise front).",
        ((Arg("v1", V), Arg("v2", V), Arg("v3", V), Arg("vn", V, "more vertices", "*")),),
        reads=GEOM_READS,
        geometry=True,
    ),
    Entity(
        "fh",
        "mgf",
        "geometry",
        "Face with holes: outline, then each hole after a `-` separator (MGF 2.0).",
        (
            (
                Arg("v1", V),
                Arg("v2", V),
                Arg("v3", V),
                Arg("vn", V, "more outline vertices", "*"),
                Arg("holes", "hole", "`-` then at least three hole vertices, repeated", "*"),
            ),
        ),
        reads=GEOM_READS,
        geometry=True,
    ),
    Entity(
        "sph",
        "mgf",
        "geometry",
        "Sphere (negative radius: normals point inward).",
        ((Arg("vc", V, "centre vertex"), _num("radius", "non-zero radius")),),
        reads=GEOM_READS + MEDIUM_READS,
        geometry=True,
        solid_in=("mgf", "mgfe"),
    ),
    Entity(
        "cyl",
        "mgf",
        "geometry",
        "Cylinder from v1 to v2 (open in MGF; a closed solid in MGFE).",
        (
            (
                Arg("v1", V, "centre of the first end"),
                _num("radius", "non-zero radius"),
                Arg("v2", V, "centre of the second end"),
            ),
        ),
        reads=GEOM_READS + MEDIUM_READS,
        geometry=True,
        solid_in=("mgfe",),
    ),
    Entity(
        "cone",
        "mgf",
        "geometry",
        "Truncated cone from v1 to v2 (open in MGF; a closed solid in MGFE).",
        (
            (
                Arg("v1", V, "centre of the first end"),
                _num("rad1", "radius at v1"),
                Arg("v2", V, "centre of the second end"),
                _num("rad2", "radius at v2"),
            ),
        ),
        reads=GEOM_READS + MEDIUM_READS,
        geometry=True,
        solid_in=("mgfe",),
    ),
    Entity(
        "prism",
        "mgf",
        "geometry",
        "Closed prism: the polygon v1..vn extruded by length against its normal.",
        (
            (
                Arg("v1", V),
                Arg("v2", V),
                Arg("v3", V),
                Arg("vn", V, "more base vertices", "*"),
                _num("length", "extrusion length (negative: inward normals)"),
            ),
        ),
        reads=GEOM_READS + MEDIUM_READS,
        geometry=True,
        solid_in=("mgf", "mgfe"),
    ),
    Entity(
        "ring",
        "mgf",
        "geometry",
        "Flat disc or annulus facing along the centre's normal.",
        (
            (
                Arg("vc", V, "centre vertex (needs a normal)"),
                _num("rmin", "inner radius", ">=0"),
                _num("rmax", "outer radius", ">rmin"),
            ),
        ),
        reads=GEOM_READS,
        geometry=True,
    ),
    Entity(
        "torus",
        "mgf",
        "geometry",
        "Torus about the centre's normal axis.",
        (
            (
                Arg("vc", V, "centre vertex (needs a normal)"),
                _num("rmin", "inner radius"),
                _num("rmax", "outer radius"),
            ),
        ),
        reads=GEOM_READS + MEDIUM_READS,
        geometry=True,
        solid_in=("mgf", "mgfe"),
    ),
    # MGFE: phase functions
    _ctx("phf", "mgfe", "phf", "Get or set the current phase-function context.", category="medium"),
    _field(
        "type",
        "mgfe",
        "medium",
        "Type of the current phase function.",
        ((Arg("type", "enum:PHF_TYPE", "Isotropic, Schlick, Schlick2 or Henyey-Greenstein"),),),
        of="phf",
        space="phf",
    ),
    _field(
        "k",
        "mgfe",
        "medium",
        "First parameter of the current phase function.",
        ((_num("value", "|k| < 1", "(-1,1)"),),),
        of="phf",
        space="phf",
    ),
    _field(
        "l",
        "mgfe",
        "medium",
        "Second parameter of the current phase function.",
        ((_num("value", "|l| < 1", "(-1,1)"),),),
        of="phf",
        space="phf",
    ),
    _field(
        "r",
        "mgfe",
        "medium",
        "Third parameter (mixing weight) of the current phase function.",
        ((_num("value", "0 <= r <= 1", "[0,1]"),),),
        of="phf",
        space="phf",
    ),
    # MGFE: participating media
    _ctx(
        "mpm",
        "mgfe",
        "mpm",
        "Get or set the current participating-medium material.",
        category="medium",
    ),
    _field(
        "albedo",
        "mgfe",
        "medium",
        "Scattering albedo of the current medium.",
        ((_num("omega", "albedo", "[0,1]"),),),
        of="mpm",
        space="mpm",
        reads=("colour",),
    ),
    _field(
        "em",
        "mgfe",
        "medium",
        "Self-emission of the current medium.",
        ((_num("epsilon", "emittance", ">=0"),),),
        of="mpm",
        space="mpm",
        reads=("colour",),
    ),
    _field(
        "kt",
        "mgfe",
        "medium",
        "Extinction coefficient of the current medium (1/m).",
        ((_num("kappa_t", "extinction coefficient", ">=0"),),),
        of="mpm",
        space="mpm",
        reads=("colour",),
    ),
    _field(
        "ktgridfile",
        "mgfe",
        "medium",
        "Grid file modulating kt of the current medium.",
        ((Arg("filename", "path", "grid file (see docs/gridfile.md)"),),),
        of="mpm",
        space="mpm",
        reads=("colour",),
    ),
    _field(
        "albedogridfile",
        "mgfe",
        "medium",
        "Grid file modulating the albedo of the current medium.",
        ((Arg("filename", "path", "grid file (see docs/gridfile.md)"),),),
        of="mpm",
        space="mpm",
        reads=("colour",),
    ),
    Entity(
        "rectprism",
        "mgfe",
        "geometry",
        "Axis-aligned box between two corner vertices.",
        ((Arg("pmin", V, "minimum corner"), Arg("pmax", V, "maximum corner")),),
        reads=GEOM_READS + MEDIUM_READS,
        geometry=True,
        solid_in=("mgfe",),
    ),
    Entity(
        "fullspace",
        "mgfe",
        "geometry",
        "The current medium fills all of space.",
        ((),),
        reads=MEDIUM_READS,
        geometry=True,
    ),
    # MGFE: animation
    Entity(
        "cv",
        "mgfe",
        "animation",
        "Control vertex (x y z w) of a NURBS curve.",
        _valued_forms("cv", "control vertex", _CV_VALUES),
        context="cv",
        writes=("cv",),
    ),
    Entity(
        "pv",
        "mgfe",
        "animation",
        "Keyframe: input x, output y, input tangent kind and vector, output tangent kind "
        "and vector.",
        _valued_forms("pv", "keyframe", _PV_VALUES),
        context="pv",
        writes=("pv",),
    ),
    _ctx(
        "pcurve",
        "mgfe",
        "pcurve",
        "Get or set the current keyframe (animation) curve.",
        category="animation",
    ),
    _field(
        "in",
        "mgfe",
        "animation",
        "How the current pcurve behaves before its first key.",
        ((Arg("preInfinity", "enum:PRE_INFINITY"),),),
        of="pcurve",
        space="pcurve",
    ),
    _field(
        "out",
        "mgfe",
        "animation",
        "How the current pcurve behaves after its last key.",
        ((Arg("postInfinity", "enum:POST_INFINITY"),),),
        of="pcurve",
        space="pcurve",
    ),
    Entity(
        "cvs",
        "mgfe",
        "animation",
        "Keyframes (pv) of the current pcurve, or control vertices (cv) of the current curve.",
        ((Arg("points", "ref:point", "pv names (in a pcurve) or cv names (in a curve)", "+"),),),
        writes=("pcurve", "curve"),
        field_of=("pcurve", "curve"),
    ),
    _ctx(
        "curve",
        "mgfe",
        "curve",
        "Get or set the current NURBS curve (motion path).",
        category="animation",
    ),
    _field(
        "deg",
        "mgfe",
        "animation",
        "Degree of the current NURBS curve.",
        ((Arg("value", "int", "degree", bounds=">=1"),),),
        of="curve",
        space="curve",
    ),
    _field(
        "knt",
        "mgfe",
        "animation",
        "Knot vector of the current NURBS curve.",
        ((Arg("value", NUM, "non-decreasing knots", "+"),),),
        of="curve",
        space="curve",
    ),
    Entity(
        "channel",
        "mgfe",
        "animation",
        "Animate object `obj` along one transform axis, driven by keyframe curves.",
        (
            (
                Arg("obj", "ref:object", "object name (from `o`)"),
                Arg("type", "enum:CHANNEL_TYPE", "which transform component is animated"),
                Arg("curve", "ref:curve", "motion-path NURBS curve", "?"),
                Arg("coord", "enum:COORD", "coordinate of the curve that drives the channel", "?"),
                Arg("actions", "ref:pcurve", "keyframe curves", "*"),
            ),
        ),
        reads=("object", "curve", "pcurve"),
    ),
    # MGFE: cameras
    _ctx("cam", "mgfe", "cam", "Get or set the current camera.", category="camera"),
    _field(
        "eye",
        "mgfe",
        "camera",
        "Eye point of the current camera (world space).",
        ((_num("x"), _num("y"), _num("z")),),
        of="cam",
        space="cam",
    ),
    _field(
        "center",
        "mgfe",
        "camera",
        "Centre of interest of the current camera (world space).",
        ((_num("x"), _num("y"), _num("z")),),
        of="cam",
        space="cam",
    ),
    _field(
        "up",
        "mgfe",
        "camera",
        "Up vector of the current camera (world space).",
        ((_num("u"), _num("w"), _num("t")),),
        of="cam",
        space="cam",
    ),
    _field(
        "view",
        "mgfe",
        "camera",
        "Horizontal and vertical apertures of the current camera (degrees).",
        (
            (
                _num("alfa", "horizontal aperture", "(0,180)"),
                _num("beta", "vertical aperture", "(0,180)"),
            ),
        ),
        of="cam",
        space="cam",
    ),
    # MGFE: textures
    Entity(
        "texture",
        "mgfe",
        "texture",
        "Texture image with its size (`texture path sizeU sizeV`), or a named texture context.",
        (
            (
                Arg("pathname", "path", "image file"),
                _num("sizeU", "width in scene units", ">0"),
                _num("sizeV", "height in scene units", ">0"),
            ),
        )
        + _ctx_forms("texture")
        + (
            (
                Arg("id", "name"),
                Arg("=", "="),
                Arg("pathname", "path", "image file"),
                _num("sizeU", "width", ">0"),
                _num("sizeV", "height", ">0"),
            ),
        ),
        context="texture",
        writes=("texture",),
    ),
]

ENTITIES: dict[str, Entity] = {e.keyword: e for e in _ENTITIES}
KEYWORDS: frozenset[str] = frozenset(ENTITIES)
MGF_KEYWORDS: frozenset[str] = frozenset(k for k, e in ENTITIES.items() if e.dialect == "mgf")
#: Context selectors and the entities that set their fields (for indentation and API).
CONTEXT_KEYWORDS: frozenset[str] = frozenset(k for k, e in ENTITIES.items() if e.context)
GEOMETRY_KEYWORDS: frozenset[str] = frozenset(k for k, e in ENTITIES.items() if e.geometry)

#: mgflib's own parser limits (R21 / MGF97), reported as portability warnings.
MGFLIB_MAX_LINE_BYTES = 4095  # a logical line of this many bytes or more is rejected
MGFLIB_MAX_WORDS = 1023

_NAME_RE = re.compile(r"_*[A-Za-z][!-~]*\Z")
_FLOAT_RE = re.compile(r"[+-]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][+-]?[0-9]+)?\Z")
_INT_RE = re.compile(r"[+-]?[0-9]+\Z")


def is_name(word: str) -> bool:
    """mgflib's `isname`: leading underscores, a letter, then visible ASCII."""
    return _NAME_RE.match(word) is not None


def is_number(word: str) -> bool:
    """mgflib's `isflt`."""
    return _FLOAT_RE.match(word) is not None


def is_int(word: str) -> bool:
    """mgflib's `isint`."""
    return _INT_RE.match(word) is not None
