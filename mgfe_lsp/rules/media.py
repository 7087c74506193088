"""MG5xx MGFE media: participating media, phase functions and MGFE primitives.

Each rule is declared once, here; its constant is named after the rule.
"""

from __future__ import annotations

from mgfe_lsp.diagnostics import Rule, Severity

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
PHASE_PARAMETER_IGNORED = Rule(
    "MG502", "phase-parameter-ignored", I, "A phase-function parameter is set that its type "
    "ignores.",
    "Isotropic uses none; Henyey-Greenstein and Schlick use k (the asymmetry); Schlick2 (two "
    "Schlick lobes mixed by r) uses k, l and r.", tags=("unnecessary",),
    bad='phf p =\n  type Isotropic\n  k .5\nmpm fog =\n  kt .1\nv c =\n  p 0 0 0\nsph c 1\n',
    good='phf p =\n  type Henyey-Greenstein\n  k .5\n',
)  # fmt: skip
MEDIUM_VALUE_RANGE = Rule(
    "MG503", "medium-value-range", E, "A participating-medium value is out of range: albedo in "
    "[0,1], em ≥ 0, kt ≥ 0.", bad="albedo 1.3\n", good="albedo .9\n",
    explanation=(
        'The albedo is the scattering fraction of extinction, a value in [0, 1]; emission '
        'and extinction cannot be negative.'
    ),
)  # fmt: skip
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
RECTPRISM_CORNERS = Rule(
    "MG513", "rectprism-corners", E, "`rectprism` corners are not ordered (pmin < pmax in x, y "
    "and z): a zero or negative extent.", bad="rectprism hi lo\n", good="rectprism lo hi\n",
    explanation=(
        '`rectprism pmin pmax` is the box between two corners; pmin must be below pmax on '
        'every axis.'
    ),
)  # fmt: skip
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
