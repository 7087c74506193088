"""textDocument/documentColor and colorPresentation: a swatch on every `cxy`, `cspec` and `cct`
line, and a colour picker that writes `cxy x y`.

MGF colours are chromaticities (brightness is the material's business), so a swatch shows the
colour at full brightness: xy at Y = 1 to sRGB, scaled so its largest channel is 1. The
presentation maps the picked sRGB colour back to xy. `cspec` and `cct` go through the colour
module's mgflib-faithful maths; the module is imported on first use (it is not needed to start).
"""

from __future__ import annotations

from lsprotocol import types

from mgfe_lsp.entities import is_number
from mgfe_lsp.server.documents import Analysis

# Linear sRGB <-> CIE XYZ (D65, IEC 61966-2-1).
_TO_RGB = ((3.2406, -1.5372, -0.4986), (-0.9689, 1.8758, 0.0415), (0.0557, -0.2040, 1.0570))
_TO_XYZ = ((0.4124, 0.3576, 0.1805), (0.2126, 0.7152, 0.0722), (0.0193, 0.1192, 0.9505))


def _gamma(c: float) -> float:
    return 12.92 * c if c <= 0.0031308 else 1.055 * c ** (1 / 2.4) - 0.055


def _linear(c: float) -> float:
    return c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4


def xy_to_rgb(x: float, y: float) -> tuple[float, float, float]:
    """The sRGB colour (0..1) of chromaticity (x, y) at full brightness, clipped to the gamut."""
    if y <= 0:
        return (0.0, 0.0, 0.0)
    xyz = (x / y, 1.0, (1 - x - y) / y)
    lin = [max(0.0, sum(m * v for m, v in zip(row, xyz, strict=True))) for row in _TO_RGB]
    top = max(lin) or 1.0
    r, g, b = (_gamma(c / top) for c in lin)
    return r, g, b


def rgb_to_xy(r: float, g: float, b: float) -> tuple[float, float]:
    lin = (_linear(r), _linear(g), _linear(b))
    x, y, z = (sum(m * v for m, v in zip(row, lin, strict=True)) for row in _TO_XYZ)
    s = x + y + z
    return (1 / 3, 1 / 3) if s <= 0 else (x / s, y / s)


def _chromaticity(words: tuple[str, ...]) -> tuple[float, float] | None:
    from mgfe_lsp.semantics import colour  # the observer tables: loaded when first needed

    kw, args = words[0], words[1:]
    if not args or not all(is_number(a) for a in args):
        return None
    nums = [float(a) for a in args]
    if kw == "cxy" and len(nums) == 2:
        return nums[0], nums[1]
    if kw == "cct" and len(nums) == 1 and nums[0] > 0:
        return colour.cct_to_xy(nums[0])
    if kw == "cspec" and len(nums) >= 3 and not colour.cspec_problems(nums[0], nums[1], nums[2:]):
        return colour.cspec_to_xy(nums[0], nums[1], nums[2:])
    return None


def document_colours(analysis: Analysis, path: str) -> list[types.ColorInformation] | None:
    parse = analysis.parse(path)
    if parse is None:
        return None
    out = []
    for node in parse.entities():
        if node.words[0] not in ("cxy", "cct", "cspec"):
            continue
        try:
            xy = _chromaticity(node.words)
        except (ValueError, ArithmeticError):
            xy = None  # a value the checker reports; no swatch
        if xy is None:
            continue
        r, g, b = xy_to_rgb(*xy)
        ws = node.word_spans()
        out.append(
            types.ColorInformation(
                range=analysis.range(path, ws[0].start, ws[-1].end),
                color=types.Color(red=r, green=g, blue=b, alpha=1.0),
            )
        )
    return out


def presentations(
    analysis: Analysis, path: str, colour: types.Color, rng: types.Range
) -> list[types.ColorPresentation]:
    x, y = rgb_to_xy(colour.red, colour.green, colour.blue)
    label = f"cxy {x:.4f} {y:.4f}"
    edit = types.TextEdit(range=rng, new_text=label)
    return [types.ColorPresentation(label=label, text_edit=edit)]
