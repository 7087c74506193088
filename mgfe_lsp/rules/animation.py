"""MG5xx MGFE animation and cameras: curves, keyframes, channels, `cam`.

Each rule is declared once, here, followed by its check; its constant is named after the rule.
"""

from __future__ import annotations

import re
from collections.abc import Container, Sequence

from mgfe_lsp.diagnostics import Diagnostic, Related, Rule, Severity
from mgfe_lsp.rules.host import N, Reporter
from mgfe_lsp.rules.values import FTINY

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


def nurbs_degree(at: Reporter[N], node: N, words: Sequence[str], degree: int) -> bool:
    """A `deg` entity and its degree."""
    if degree < 1:
        at.at_word(node, 1, NURBS_DEGREE, f"degree {words[1]}: must be ≥ 1")
        return True
    return False


def motion_path_incomplete(
    at: Reporter[N], node: N, name: str, deg: object, knots: object, cvs: object
) -> None:
    """A channel's motion path (curve `name`) must be a curve that can be evaluated."""
    missing = [f for f, v in (("deg", deg), ("knt", knots), ("cvs", cvs)) if not v]
    if missing:
        at.at_word(node, 3, NURBS_DEGREE, f"curve `{name}` has no "
                   f"{', '.join(f'`{m}`' for m in missing)}: the motion path cannot be "
                   "evaluated")  # fmt: skip


NURBS_KNOTS = Rule(
    "MG506", "nurbs-knots", E, "A NURBS knot vector is decreasing or has the wrong length.",
    "A curve with n control points of degree d needs n + d + 1 non-decreasing knots.",
    bad='cv c0 = 0 0 0 1\ncv c1 = 1 0 0 1\ncurve p =\n  deg 1\n  knt 0 1 1\n  cvs c0 c1\n',
    good='cv c0 = 0 0 0 1\ncv c1 = 1 0 0 1\ncurve p =\n  deg 1\n  knt 0 0 1 1\n  cvs c0 c1\n',
)  # fmt: skip


def nurbs_knots_decrease(at: Reporter[N], node: N, words: Sequence[str], knots: list[float]
                         ) -> bool:  # fmt: skip
    """A `knt` entity and its knots."""
    for i, (a, b) in enumerate(zip(knots, knots[1:], strict=False)):
        if b < a:
            at.at_word(node, i + 2, NURBS_KNOTS, f"knot {words[i + 2]} is below the one "
                       f"before it ({words[i + 1]}): knots must not decrease")  # fmt: skip
            return True
    return False


def nurbs_counts(
    at: Reporter[N],
    deg: int | None,
    knots: list[float] | None,
    cvs: list[str] | None,
    where: dict[str, tuple[str, int, int]],
) -> None:
    """A curve's control points against its degree (MG501), then its knots (MG502);
    `where`: where `deg`, `knt` and `cvs` were given."""
    if deg is None or cvs is None:
        return
    if len(cvs) < deg + 1:
        path, s, e = where.get("cvs") or where["deg"]
        at.report(NURBS_DEGREE, f"{len(cvs)} control point{'s' * (len(cvs) != 1)} "
                  f"for degree {deg}: a NURBS curve of degree d needs at least d + 1",
                  s, e, path=path)  # fmt: skip
        return
    if knots is None:
        return
    need = len(cvs) + deg + 1
    if len(knots) != need:
        path, s, e = where.get("knt") or where["deg"]
        at.report(NURBS_KNOTS, f"{len(knots)} knots, but {len(cvs)} control points of "
                  f"degree {deg} need {need}", s, e, path=path)  # fmt: skip


NURBS_WEIGHT = Rule(
    "MG507", "nurbs-weight", E, "A control vertex weight is not positive.",
    bad="cv a = 0 0 0 0\n", good="cv a = 0 0 0 1\n",
    explanation=(
        'Rational B-spline weights divide the coordinates; zero or negative weights break '
        'the curve.'
    ),
)  # fmt: skip


def nurbs_weight(at: Reporter[N], node: N, words: Sequence[str], weight_word: str,
                 weight: object) -> None:  # fmt: skip
    """A `cv` point's weight (the last word) as read."""
    if isinstance(weight, float) and weight <= 0:
        at.at_word(node, len(words) - 1, NURBS_WEIGHT, f"weight {weight_word}: must be > 0")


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


def keyframes_not_increasing(
    at: Reporter[N], node: N, words: Sequence[str], xs: list[tuple[float, int]]
) -> None:
    """A pcurve's keyframes: (x, word index) of each `pv` point listed."""
    for (a, _), (b, i) in zip(xs, xs[1:], strict=False):
        if not b > a:
            at.at_word(
                node,
                i,
                KEYFRAMES_NOT_INCREASING,
                f"keyframe `{words[i]}` at x = {b:g} does not come "
                f"after the previous one (x = {a:g})",
            )
            break


CHANNEL_UNKNOWN_OBJECT = Rule(
    "MG509", "channel-unknown-object", E, "A channel animates an object name that no `o` in the "
    "scene (includes too) defines.", bad="channel cart XTranslate path [X] t\n",
    good="o cart\n...\no\nchannel cart XTranslate path [X] t\n",
    explanation=(
        'Channels attach animation to an object by the name given with `o`; the name may be'
        ' defined in an included file.'
    ),
)  # fmt: skip


def channel_unknown_object(
    obj: str,
    objects: Container[str],
    start: int,
    end: int,
    path: str,
    chain: tuple[tuple[str, int], ...],
) -> Diagnostic | None:
    """A channel (at start:end) animating `obj`, against the scene's `objects` (a container)."""
    if obj in objects:
        return None
    return Diagnostic(CHANNEL_UNKNOWN_OBJECT, f"no object `{obj}` in the scene (define it with "
                      f"`o {obj}`)", start, end, path, chain=chain)  # fmt: skip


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


def channel_duplicate(
    obj: str,
    ctype: str,
    start: int,
    end: int,
    path: str,
    first: Related,
    chain: tuple[tuple[str, int], ...],
) -> Diagnostic:
    """A second channel of type `ctype` for `obj` (`first`: where the first one is)."""
    return Diagnostic(CHANNEL_DUPLICATE, f"a second {ctype} channel for `{obj}`", start, end,
                      path, related=(first,), chain=chain)  # fmt: skip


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


#: A motion path's coordinate word (`[X]`; anything else in brackets is a bad one).
COORD = re.compile(r"\[.*\]\Z")


def channel_coordinate(at: Reporter[N], node: N, index: int, word: str) -> bool:
    """A channel's word where a keyframe curve belongs."""
    if word in ("[X]", "[Y]", "[Z]"):
        at.at_word(node, index, CHANNEL_FORM, f"coordinate {word} without a motion-path "
                   "curve before it")  # fmt: skip
        return True
    if COORD.match(word):
        at.at_word(node, index, CHANNEL_FORM, f"coordinate {word}: a motion path's "
                   "coordinate is [X], [Y] or [Z]")  # fmt: skip
        return True
    return False


def channel_curve_not_pcurve(at: Reporter[N], node: N, index: int, word: str) -> None:
    """A channel names the curve `word` (a motion path) where a keyframe curve belongs."""
    if index == 3:
        msg = (
            f"`{word}` is a curve (a motion path) without its coordinate: write "
            f"`{word} [X]` ([X], [Y] or [Z]), then the keyframe curves (pcurves)"
        )
    else:
        msg = (
            f"`{word}` is a curve (a motion path), not a pcurve: a motion path comes "
            "right after the channel type, followed by its coordinate"
        )
    at.at_word(node, index, CHANNEL_FORM, msg)


def channel_without_keyframes(at: Reporter[N], node: N, curves: Sequence[int]) -> None:
    """`curves`: the word indices where keyframe curves belong."""
    if not curves:
        at.at_node(node, CHANNEL_FORM, "the channel names no keyframe curve (pcurve)")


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


def invalid_aperture(at: Reporter[N], node: N, words: Sequence[str], nums: Sequence[float]
                     ) -> None:  # fmt: skip
    """A `view` entity's apertures."""
    bad = [w for w, x in zip(words[1:], nums, strict=True) if not 0 < x < 180]
    if bad:
        at.at_node(node, INVALID_CAMERA, f"aperture {', '.join(bad)}: must be within (0°, 180°)")


def invalid_camera(
    at: Reporter[N], node: N, sight: float, up: float | None, side: float | None
) -> None:
    """A camera's |centre − eye| (`sight`), |up| (None: no up vector) and
    |(centre − eye) × up| (`side`)."""
    if sight <= FTINY:
        at.at_node(node, INVALID_CAMERA, "the eye and the centre of interest coincide")
        return
    if up is not None:
        if up <= FTINY:
            at.at_node(node, INVALID_CAMERA, "the up vector is zero")
        elif side is not None and side <= 1e-9 * sight * up:
            at.at_node(node, INVALID_CAMERA, "the up vector is parallel to the view direction")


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


def cvs_wrong_kind(
    at: Reporter[N], node: N, index: int, name: str, focus: str, other_kind: bool
) -> bool:
    """`name` in a `cvs` list is not a point of the kind the current `focus` lists;
    `other_kind`: it is a point of the other kind."""
    if not other_kind:
        return False
    want, other = ("pv", "cv") if focus == "pcurve" else ("cv", "pv")
    at.at_word(node, index, CVS_WRONG_KIND, f"`{name}` is a {other}; a {focus} lists "
               f"{want} points")  # fmt: skip
    return True
