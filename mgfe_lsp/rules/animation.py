"""MG5xx MGFE animation and cameras: curves, keyframes, channels, `cam`.

Each rule is declared once, here; its constant is named after the rule.
"""

from __future__ import annotations

from mgfe_lsp.diagnostics import Rule, Severity

E, W, I, H = Severity.ERROR, Severity.WARNING, Severity.INFO, Severity.HINT  # noqa: E741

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
NURBS_WEIGHT = Rule(
    "MG507", "nurbs-weight", E, "A control vertex weight is not positive.",
    bad="cv a = 0 0 0 0\n", good="cv a = 0 0 0 1\n",
    explanation=(
        'Rational B-spline weights divide the coordinates; zero or negative weights break '
        'the curve.'
    ),
)  # fmt: skip
KEYFRAMES_NOT_INCREASING = Rule(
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
CHANNEL_UNKNOWN_OBJECT = Rule(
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
CHANNEL_FORM = Rule(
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
INVALID_CAMERA = Rule(
    "MG512", "invalid-camera", E, "A camera is degenerate: eye equals centre, the up vector is "
    "zero or parallel to the view direction, or an aperture is outside (0°, 180°).",
    explanation=(
        'A camera needs a view direction (eye ≠ centre), an up vector that is neither zero '
        'nor along that direction, and apertures strictly between 0° and 180°.'
    ),
    bad='cam main =\n  eye 0 0 5\n  center 0 0 5\n',
    good='cam main =\n  eye 0 0 5\n  center 0 0 0\n  up 0 1 0\n  view 60 45\n',
)  # fmt: skip
CVS_WRONG_KIND = Rule(
    "MG514", "cvs-wrong-kind", E, "`cvs` in a curve must name cv points and in a pcurve pv "
    "keyframes.",
    explanation=(
        'The same `cvs` entity lists NURBS control vertices in a `curve` and keyframes in a'
        ' `pcurve`; mixing them up names points of the wrong kind.'
    ),
    bad='cv c0 = 0 0 0 1\npcurve t =\n  cvs c0\n',
    good='pv k0 = 0 0 TAN_LINEAR 0 0 TAN_LINEAR 0 0\npcurve t =\n  cvs k0\n',
)  # fmt: skip
