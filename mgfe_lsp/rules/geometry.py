"""MG6xx geometry: what tessellation and the solid checks find (manifold3d).

Each rule is declared once, here, followed by its check; its constant is named after the rule.
"""

from __future__ import annotations

from collections.abc import Sequence

from mgfe_lsp.diagnostics import Rule, Severity

#: A finding of geometry without its place: the rule, the message and a severity that
#: replaces the rule's default (None: the default). Geometry reports facts about a primitive;
#: these checks turn each fact into at most one finding.
Found = tuple[Rule, str, Severity | None]

#: mgflib's absolute zero (fvect.h FTINY): `round0` turns |x| <= FTINY into 0.
FTINY = 1e-6
#: Smallest feature / largest world coordinate before float64 visibly loses the shape.
PRECISION_WARN = 1e-8
PRECISION_ERROR = 1e-13
#: The same for float32 consumers (GPU rasterisers, embree, manifold3d's float Mesh).
FLOAT32_INFO = 1e-5
#: Squares and cubes of sizes outside this range under- or overflow float64.
SIZE_RANGE = (1e-100, 1e100)

NON_FINITE_GEOMETRY = Rule(
    "MG601",
    "non-finite-geometry",
    Severity.ERROR,
    "A size, vertex coordinate or transform entry is NaN or infinite.",
    explanation="""
    Nothing sensible can be tessellated from a NaN or an infinity, and the mesh libraries
    do not reliably reject them (manifold3d turns `sphere(nan)` into eight triangles at the
    origin and reports no error). The primitive is skipped.
    """,
    bad="v c =\n\tp 0 0 0\nsph c 1e999\n",
    good="v c =\n\tp 0 0 0\nsph c 1\n",
)


def non_finite_geometry(kw: str, finite: bool) -> Found | None:
    """A primitive and whether its numbers and transform are all finite."""
    if finite:
        return None
    return NON_FINITE_GEOMETRY, f"{kw} has a NaN or infinite number", None


#: Beyond this magnitude a coordinate's distances to others overflow when squared
#: (|a - b|^2 summed over three axes), so lengths, normals and frames come out infinite.
MAX_COORD = 1e150
#: Below this uniform scale a transform's inverse overflows the same way.
MIN_SCALE = 1 / MAX_COORD


def overflowing_geometry(kw: str, coord: float) -> Found | None:
    """A primitive and its largest vertex coordinate (after finiteness held)."""
    if coord <= MAX_COORD:
        return None
    msg = f"{kw} has a coordinate {coord:.3g} whose distances overflow float64; not meshed"
    return NON_FINITE_GEOMETRY, msg, None


SINGULAR_TRANSFORM = Rule(
    "MG603",
    "singular-transform",
    Severity.ERROR,
    "The transform squashes the primitive flat (a zero or vanishing scale).",
    explanation="""
    The linear part of the accumulated transform has a (near) zero singular value, so the
    placed geometry would have no volume. Usually `xf -s 0` or a product of tiny scales.
    """,
    bad="xf -s 0\nsph c 1\nxf\n",
    good="xf -s 0.5\nsph c 1\nxf\n",
)


def singular_transform(kw: str, sv: Sequence[float]) -> Found | None:
    """A primitive and its transform's singular values, largest first."""
    if sv[0] == 0 or sv[-1] <= 1e-12 * sv[0]:
        return SINGULAR_TRANSFORM, f"the transform flattens this {kw}", None
    if sv[-1] < MIN_SCALE:  # uniform, but so small that the inverse overflows
        msg = f"the transform shrinks this {kw} by {sv[-1]:.3g}: its inverse overflows float64"
        return SINGULAR_TRANSFORM, msg, None
    return None


DEGENERATE_POLYGON = Rule(
    "MG609",
    "degenerate-polygon",
    Severity.ERROR,
    "A polygon (face or prism base) has zero area: collinear or self-cancelling vertices.",
    explanation="""
    For a prism this is an error (mgflib: a zero area normal, MG_EILL). For `f`/`fh` it is
    reported as a warning: the face is accepted but draws nothing.
    """,
    mgflib="MG_EILL for prism; f is accepted",
    bad="v a =\n  p 0 0 0\nv b =\n  p 1 0 0\nv c =\n  p 2 0 0\nf a b c\n",
    good="v a =\n  p 0 0 0\nv b =\n  p 1 0 0\nv c =\n  p 0 1 0\nf a b c\n",
)
SELF_INTERSECTING_POLYGON = Rule(
    "MG610",
    "self-intersecting-polygon",
    Severity.ERROR,
    "A polygon's edges cross or touch, so it does not bound a region.",
    explanation="""
    A bow-tie prism base cannot be extruded into a closed solid: its caps no longer match
    its walls. Tested exactly on the edges (seam edges excluded) before any triangulation.
    An error for prisms, a warning for faces.
    """,
    mgflib="accepts",
    bad="# a=(0,0) b=(1,0) c=(0,1) d=(1,2)\nprism a b c d 1\n",
    good="prism a b d c 1\n",
)
NON_PLANAR_POLYGON = Rule(
    "MG611",
    "non-planar-polygon",
    Severity.WARNING,
    "A polygon's vertices leave its plane by more than 0.1 % of its size.",
    explanation="""
    MGF requires planar faces but mgflib never checks. A non-planar face or prism base is
    rendered by triangulating it, and the result depends on the triangulation.
    """,
    mgflib="accepts",
    bad="# d lifted by 0.07 out of the plane of a, b, c\nf a b c d\n",
    good="f a b c d\n",
)
REPEATED_VERTEX = Rule(
    "MG612",
    "repeated-vertex",
    Severity.WARNING,
    "A polygon repeats a vertex consecutively (by name or position); the repeat is dropped.",
    explanation="""
    A zero-length edge makes a degenerate wall on a prism and breaks its manifoldness
    unless dropped; in a face it is harmless but pointless.
    """,
    mgflib="accepts",
    bad="f a b b c\n",
    good="f a b c\n",
)
BELOW_FTINY = Rule(
    "MG613",
    "below-ftiny",
    Severity.WARNING,
    "A size is at most 1e-6 (mgflib's FTINY), which Radiance tools read as zero.",
    explanation="""
    mgflib rounds cone and ring radii, the torus inner radius and the prism length to 0
    when |x| <= 1e-6 (an absolute, unit-dependent threshold), so the same file means
    something else there: an apex, a disc, a horn torus, or an illegal prism. Scale the
    geometry with `xf -s` instead of writing micro-sizes.
    """,
    mgflib="rounds to 0",
    bad="sph c 1e-7\n",
    good="xf -s 1e-7\nsph c 1\nxf\n",
)


def below_ftiny(what: str, x: float) -> Found | None:
    """A size (`what` names it) that mgflib reads as zero."""
    if 0 < abs(x) <= FTINY:
        return BELOW_FTINY, f"{what} {x:g} is at most 1e-6: mgflib reads it as 0", None
    return None


PRECISION_LOSS = Rule(
    "MG614",
    "precision-loss",
    Severity.WARNING,
    "A feature is too small for the size of its coordinates to be represented faithfully.",
    explanation="""
    Float64 has about 16 significant digits: a 1e-6 detail at 1e9 keeps only a handful of
    distinct coordinate values, and mesh libraries collapse it with no error. Warned below a
    ratio of 1e-8, an error (the primitive is not meshed) below 1e-13. Model in local
    coordinates and move the whole object with `xf -t`.
    """,
    bad="v c =\n\tp 1e9 0 0\nsph c 1e-6\n",
    good="xf -t 1e9 0 0\nv c =\n\tp 0 0 0\nsph c 1e-6\nxf\n",
)


def precision(feature: float, coord: float) -> tuple[Found | None, bool]:
    """The smallest feature (world units) against the largest world coordinate: the finding
    (MG605 or MG615) and whether the shape can still be meshed."""
    ratio = feature / coord if coord > 0 else 1.0
    if not ratio < FLOAT32_INFO:  # (NaN included) nearly every face: no message to format
        return None, True
    where = f"a {feature:.3g} feature at coordinates near {coord:.3g} (ratio {ratio:.1e})"
    if ratio < PRECISION_ERROR:
        msg = f"{where} cannot be represented in float64; not meshed"
        return (PRECISION_LOSS, msg, Severity.ERROR), False
    if ratio < PRECISION_WARN:
        return (PRECISION_LOSS, f"{where} keeps few significant digits", None), True
    if ratio < FLOAT32_INFO:
        return (FLOAT32_PRECISION, f"{where} is lost in float32", None), True
    return None, True


SIZE_OUT_OF_RANGE = Rule(
    "MG615",
    "size-out-of-range",
    Severity.WARNING,
    "A size is below 1e-100 or above 1e100: its areas and volumes under- or overflow.",
    explanation="""
    Legal, but r*r*r is 0 or infinite in float64, so volumes, areas and any downstream
    physics come out wrong. Choose sensible units.
    """,
    bad="sph c 1e-300\n",
    good="sph c 0.001\n",
)


def size_out_of_range(x: float) -> Found | None:
    if x != 0 and not (SIZE_RANGE[0] <= abs(x) <= SIZE_RANGE[1]):
        return SIZE_OUT_OF_RANGE, f"size {x:g} under- or overflows when squared", None
    return None


HORN_TORUS = Rule(
    "MG616",
    "horn-torus",
    Severity.INFO,
    "A torus with rmin = 0 touches its axis: a horn torus with a singular point.",
    explanation="""
    Legal, but the surface pinches at the centre (genus 0, not 1). It is tessellated with
    the pinch closed by two apex vertices; renderers may shade the point oddly.
    """,
    bad="torus nz 0 2\n",
    good="torus c 0.5 2\n",
)


def horn_torus(rmin: float) -> Found | None:
    if rmin == 0:
        return HORN_TORUS, "rmin = 0: a horn torus, pinched at its centre", None
    return None


INWARD_NORMALS = Rule(
    "MG617",
    "inward-normals",
    Severity.INFO,
    "A negative size makes the primitive's normals point inward (legal in MGF).",
    explanation="""
    Negative radii (sphere, cylinder, cone, torus) and negative prism lengths describe the
    inside of a cavity. Reported so an accidental sign is noticed.
    """,
    bad="sph c -1\n",
    good="sph c 1\n",
)


def inward_normals(kw: str, what: str, sign: float) -> Found | None:
    """A primitive whose `what` (radius, radii, length) has the sign `sign`."""
    if sign < 0:
        return INWARD_NORMALS, f"negative {what}: the {kw} faces inward", None
    return None


INVALID_HOLES = Rule(
    "MG619",
    "invalid-holes",
    Severity.ERROR,
    "A hole lies outside the outline, inside another hole, or runs the wrong way round.",
    explanation="""
    Holes (`fh` contours after `-`, or seam loops in an `f` or prism base) must lie inside
    the outline, not in each other, and go the opposite way round. A hole written the
    outline's way is reversed (info); the others are errors for prisms, warnings for faces.
    """,
    bad="# e f g h lie outside a b c d\nfh a b c d - e f g h\n",
    good="fh a b c d - h g f e\n",
)


#: Polygon facts of `f`/`fh` that the semantic checker already reports for the same entity
#: (MG320 degenerate-face: fewer than 3 distinct vertices, repeats, zero area; MG321
#: non-planar-face). The checker still hands such faces on, so the lint path (`checked`)
#: leaves these out rather than report one problem twice.
CHECKER_FACE_KINDS = frozenset({"repeated", "non-planar", "degenerate"})


def polygon_issue(kind: str, message: str, solid: bool, checked: bool) -> Found | None:
    """One fact the polygon analysis found (`kind`, with its description) about a prism base
    (`solid`) or a face; `checked`: the checker has reported its own face findings."""
    if checked and not solid and kind in CHECKER_FACE_KINDS:
        return None
    if kind == "repeated":
        rule = REPEATED_VERTEX
    elif kind == "degenerate":
        rule = DEGENERATE_POLYGON
    elif kind == "self-intersecting":
        rule = SELF_INTERSECTING_POLYGON
    elif kind in ("holes", "hole-direction"):
        rule = INVALID_HOLES
    elif kind == "non-planar":
        rule = NON_PLANAR_POLYGON
    else:
        raise KeyError(kind)
    sev = None
    if kind == "hole-direction":
        sev = Severity.INFO
    elif not solid and rule.severity is Severity.ERROR:
        sev = Severity.WARNING
    what = "prism base" if solid else "face"
    return rule, f"{what}: {message}", sev


FLOAT32_PRECISION = Rule(
    "MG620",
    "float32-precision",
    Severity.INFO,
    "A feature is below 1e-5 of its coordinates: float32 consumers (GPU, embree) lose it.",
    explanation="""
    Float64 still holds the shape, but single-precision renderers and mesh formats
    (glTF positions, embree) snap it to a coarse grid. Exported meshes should be placed
    with a node transform rather than baked into large coordinates.
    """,
    bad="v c =\n\tp 1e5 0 0\nsph c 0.5\n",
    good="xf -t 1e5 0 0\nsph c 0.5\nxf\n",
)
NOT_WATERTIGHT = Rule(
    "MG631",
    "not-watertight",
    Severity.ERROR,
    "The tessellated solid is not a closed 2-manifold (manifold3d rejects or alters it).",
    explanation="""
    Every closed primitive (sph, torus, prism, rectprism, and cyl/cone in MGFE) is built
    and handed to manifold3d in double precision: the status must be NoError, the mesh
    non-empty, no triangle may be collapsed, there must be one connected component and its
    genus must be the expected one (0; 1 for a torus; the number of holes for a prism).
    A failure names the check that failed.
    """,
    bad="# a prism base whose seam does not match up\nprism a b c d e f e 1\n",
    good="prism a b c d 1\n",
)


#: What the solid confirmation can find wrong with a mesh.
LEAKS, INSIDE_OUT = "leaks", "inside-out"


def unconfirmed_solid(kw: str, fault: str, reason: str) -> Found:
    """A solid manifold3d did not confirm: `fault` is LEAKS or INSIDE_OUT, `reason` its
    explanation."""
    rule = WRONG_ORIENTATION if fault == INSIDE_OUT else NOT_WATERTIGHT
    return rule, f"{kw}: {reason}", None


WRONG_ORIENTATION = Rule(
    "MG632",
    "wrong-orientation",
    Severity.ERROR,
    "The tessellated solid's signed volume disagrees with its declared orientation.",
    explanation="""
    Positive sizes must give a positive volume (outward normals), negative ones a negative
    volume (inward). manifold3d accepts an inside-out mesh, so the sign is checked
    separately.
    """,
    bad="# a solid whose triangles come out inside-out\n",
    good="sph c 1\n",
)
TOLERANCE_CLAMPED = Rule(
    "MG641",
    "tolerance-clamped",
    Severity.INFO,
    "Meeting the tolerance would need more segments than n_max; n_max is used instead.",
    explanation="""
    The segment count is derived from the tolerance (the chord sagitta r(1-cos(pi/n))) and
    clamped to [n_min, n_max]. When the clamp bites, the real deviation is larger than the
    tolerance; the message gives it.
    """,
    bad="# a 1 km sphere with a 1e-6 absolute tolerance\nsph c 1000\n",
    good="# the same sphere with a relative tolerance (1e-3 of the scene)\nsph c 1000\n",
)


def tolerance_clamped(kw: str, n_max: int, error: float, eps: float) -> Found:
    """A primitive whose resolution the planner clamped at `n_max` segments."""
    return (
        TOLERANCE_CLAMPED,
        (
            f"{kw}: clamped to n_max={n_max}; deviation {error:.3g} instead of {eps:.3g} "
            "(local units)"
        ),
        None,
    )


TRIANGLE_BUDGET = Rule(
    "MG642",
    "triangle-budget",
    Severity.INFO,
    "The scene would exceed its triangle budget at this tolerance; the tolerance is coarsened.",
    explanation="""
    Every tolerance in the scene is multiplied by the smallest common factor that brings
    the predicted triangle count under the budget (default 2 million). Reported on the
    primitive that needed the most triangles.
    """,
    bad="# 10000 spheres meshed for export at a tolerance of 1e-9 of their radius\n",
    good="# the same at 1e-4, or with a larger `budget` in the tolerance\n",
)


def triangle_budget(total: int, budget: int, factor: float, new_total: int) -> Found:
    """The scene's tessellation exceeded the triangle budget and was coarsened."""
    return (
        TRIANGLE_BUDGET,
        (
            f"the scene needs {total:,} triangles at this tolerance (budget {budget:,}); "
            f"tolerance scaled by {factor:.3g} to {new_total:,} triangles"
        ),
        None,
    )


TESSELLATION_REFUSED = Rule(
    "MG643",
    "tessellation-refused",
    Severity.ERROR,
    "Tessellating this would allocate more than the hard triangle limit; it is refused.",
    explanation="""
    Meshes above 20 million triangles (about 0.7 GB of vertices and faces) are never
    allocated: very large segment counts get the process killed by the operating system
    with no exception. Loosen the tolerance or lower n_max.
    """,
    bad="# a 1 km sphere meshed at a 1 nm absolute tolerance\n",
    good="# the same sphere at a 1 mm tolerance\n",
)


def tessellation_refused(kw: str, triangles: int, running: int, limit: int) -> Found:
    """A primitive the planner refused to tessellate past the hard triangle limit."""
    return (
        TESSELLATION_REFUSED,
        (
            f"{kw} would need {triangles:,} triangles (scene so far {running:,}; limit {limit:,}): "
            "refused"
        ),
        None,
    )
