"""MG5xx MGFE media: participating media, phase functions and MGFE primitives.

Each rule is declared once, here, followed by its check; its constant is named after the rule.
"""

from __future__ import annotations

from collections.abc import Sequence

from mgfe_lsp.diagnostics import Rule, Severity
from mgfe_lsp.rules.host import N, Reporter

E, W, I, H = Severity.ERROR, Severity.WARNING, Severity.INFO, Severity.HINT  # noqa: E741

PHASE_PARAMETER_RANGE = Rule(
    "MG501", "phase-parameter-range", E, "A phase-function parameter is out of range: |k| < 1, "
    "|l| < 1, 0 ≤ r ≤ 1.", bad="phf p =\n  type Schlick\n  k 1.2\n",
    good="phf p =\n  type Schlick\n  k .7\n",
    explanation=(
        'Schlick-style and Henyey-Greenstein phase functions diverge at |k| = 1; the mixing'
        ' weight r is a fraction.'
    ),
)  # fmt: skip


def phase_parameter_range(at: Reporter[N], node: N, words: Sequence[str], x: float) -> bool:
    """`k`, `l` or `r` of a phase function and its value."""
    kw = words[0]
    ok = 0 <= x <= 1 if kw == "r" else abs(x) < 1
    if not ok:
        at.at_word(
            node,
            1,
            PHASE_PARAMETER_RANGE,
            f"{kw} {words[1]}: "
            + ("must be within [0, 1]" if kw == "r" else "|" + kw + "| must be < 1"),
        )
        return True
    return False


PHASE_PARAMETER_IGNORED = Rule(
    "MG502", "phase-parameter-ignored", I, "A phase-function parameter is set that its type "
    "ignores.",
    "Isotropic uses none; Henyey-Greenstein and Schlick use k (the asymmetry); Schlick2 (two "
    "Schlick lobes mixed by r) uses k, l and r.", tags=("unnecessary",),
    bad='phf p =\n  type Isotropic\n  k .5\nmpm fog =\n  kt .1\nv c =\n  p 0 0 0\nsph c 1\n',
    good='phf p =\n  type Henyey-Greenstein\n  k .5\n',
)  # fmt: skip


_PHF_USES = {"Isotropic": (), "Henyey-Greenstein": ("k",), "Schlick": ("k",),
             "Schlick2": ("k", "l", "r")}  # fmt: skip


def _article(word: str) -> str:
    return "an" if word[:1] in "AEIOU" else "a"


def phase_parameter_ignored(
    at: Reporter[N], phf_type: str, params: dict[str, tuple[float, str, int, int]]
) -> None:
    """A complete phase function: its type and (value, path, start, end) per parameter set."""
    uses = _PHF_USES.get(phf_type, ())
    for k, (_, path, s, e) in params.items():
        if k not in uses:
            what = f"{_article(phf_type)} {phf_type} phase function"
            at.report(PHASE_PARAMETER_IGNORED, f"`{k}` is ignored by {what}",
                      s, e, path=path)  # fmt: skip


MEDIUM_VALUE_RANGE = Rule(
    "MG503", "medium-value-range", E, "A participating-medium value is out of range: albedo in "
    "[0,1], em ≥ 0, kt ≥ 0.", bad="albedo 1.3\n", good="albedo .9\n",
    explanation=(
        'The albedo is the scattering fraction of extinction, a value in [0, 1]; emission '
        'and extinction cannot be negative.'
    ),
)  # fmt: skip


def medium_value_range(at: Reporter[N], node: N, words: Sequence[str], x: float) -> bool:
    """`albedo`, `em` or `kt` of a medium and its value."""
    kw = words[0]
    if x < 0 or kw == "albedo" and x > 1:
        at.at_word(
            node,
            1,
            MEDIUM_VALUE_RANGE,
            f"{kw} {words[1]}: " + ("must be within [0, 1]" if kw == "albedo" else "must be ≥ 0"),
        )
        return True
    return False


MEDIUM_IN_OPEN_SURFACE = Rule(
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


def medium_in_open_surface(at: Reporter[N], node: N, kw: str, closed: bool) -> None:
    """A surface `kw` drawn while a participating medium is selected."""
    if not closed:
        why = " (open in MGF 2.0 files; closed in .mgfe)" if kw in ("cyl", "cone") else ""
        at.at_word(
            node,
            0,
            MEDIUM_IN_OPEN_SURFACE,
            f"a participating medium is selected but `{kw}` does not enclose a volume{why}",
        )


RECTPRISM_CORNERS = Rule(
    "MG513", "rectprism-corners", E, "`rectprism` corners are not ordered (pmin < pmax in x, y "
    "and z): a zero or negative extent.", bad="rectprism hi lo\n", good="rectprism lo hi\n",
    explanation=(
        '`rectprism pmin pmax` is the box between two corners; pmin must be below pmax on '
        'every axis.'
    ),
)  # fmt: skip


def rectprism_corners(
    at: Reporter[N], node: N, words: Sequence[str], lo: Sequence[float], hi: Sequence[float]
) -> bool:
    bad = [a for a, x, y in zip("xyz", lo, hi, strict=True) if not x < y]
    if bad:
        at.at_node(
            node,
            RECTPRISM_CORNERS,
            f"pmin `{words[1]}` is not below pmax `{words[2]}` in " + ", ".join(bad),
        )
        return True
    return False


FULLSPACE_WITHOUT_MEDIUM = Rule(
    "MG515", "fullspace-without-medium", W, "`fullspace` is used while no participating medium "
    "(mpm) is selected.",
    explanation=(
        '`fullspace` fills space with the current participating medium; without one '
        'selected it describes nothing.'
    ),
    bad='fullspace\n',
    good='mpm haze =\n  kt .01\nfullspace\n',
)  # fmt: skip


def fullspace_without_medium(at: Reporter[N], node: N, medium_active: bool) -> None:
    if not medium_active:
        at.at_word(
            node,
            0,
            FULLSPACE_WITHOUT_MEDIUM,
            "`fullspace` with no participating medium selected",
        )


def geometry_rectprism_corners(d: Sequence[float]) -> tuple[tuple[Rule, str, None] | None, bool]:
    """Geometry's `rectprism` and `d` = pmax − pmin: the finding, and whether the box is
    still built (from the box between the corners)."""
    if any(x == 0 for x in d):
        return (RECTPRISM_CORNERS, "rectprism corners share a coordinate: the box is flat", None), (
            False
        )
    if any(x < 0 for x in d):
        axes = "".join("xyz"[i] for i in range(3) if d[i] < 0)
        return (RECTPRISM_CORNERS, f"pmin exceeds pmax in {axes}; the box between them is used",
                None), True  # fmt: skip
    return None, True
