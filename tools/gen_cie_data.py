"""Write `mgfe_lsp/semantics/cie_data.py` from colour-science (run after upgrading it).

    python3 tools/gen_cie_data.py [--check]

The run time never imports colour-science (it costs about a second, through matplotlib and
SciPy); it reads the tables this script extracts. `tests/semantics/test_cie_data.py` runs
`render()` again and compares it with the committed module, so the numbers still come from
colour-science. `--check` exits 1 when the committed module is out of date.
"""

from __future__ import annotations

import sys
import warnings
from pathlib import Path

import numpy as np

TARGET = Path(__file__).resolve().parents[1] / "mgfe_lsp" / "semantics" / "cie_data.py"
OBSERVER = "CIE 1931 2 Degree Standard Observer"


def _colour():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # optional SciPy and matplotlib features
        import colour
    return colour


def extract() -> dict[str, object]:
    """The tables, as plain Python floats."""
    colour = _colour()
    cmfs = colour.MSDS_CMFS[OBSERVER]
    wl = np.asarray(cmfs.wavelengths, dtype=float)
    step = float(wl[1] - wl[0])
    assert np.allclose(np.diff(wl), step), "the observer table is no longer evenly spaced"
    values = np.asarray(cmfs.values, dtype=float)
    # XYZ (relative to illuminant E, the white of MGF colours) -> linear sRGB with a Bradford
    # adaptation to D65: linear in XYZ, so the images of the unit vectors are its columns.
    e_white = colour.CCS_ILLUMINANTS[OBSERVER]["E"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        cols = [
            colour.XYZ_to_sRGB(
                np.eye(3)[k], e_white, chromatic_adaptation_transform="Bradford",
                apply_cctf_encoding=False,
            )
            for k in range(3)
        ]  # fmt: skip
    matrix = np.stack(cols, axis=1)
    return {
        "version": colour.__version__,
        "start": float(wl[0]),
        "step": step,
        "cmfs": [tuple(float(v) for v in row) for row in values],
        "srgb": [tuple(float(v) for v in row) for row in matrix],
    }


def render() -> str:
    d = extract()
    rows = "\n".join(f"    ({a!r}, {b!r}, {c!r})," for a, b, c in d["cmfs"])  # type: ignore[attr-defined]
    srgb = "\n".join(f"    ({a!r}, {b!r}, {c!r})," for a, b, c in d["srgb"])  # type: ignore[attr-defined]
    return f'''"""CIE tables extracted from colour-science {d["version"]} by tools/gen_cie_data.py.

Generated: do not edit. A test regenerates the module and compares it with this one.
"""

#: Wavelength (nm) of the first row of `CMFS_1931` and the spacing of its rows.
CMFS_START = {d["start"]!r}
CMFS_STEP = {d["step"]!r}

#: The CIE 1931 2 degree standard observer: (xbar, ybar, zbar) per wavelength.
CMFS_1931: tuple[tuple[float, float, float], ...] = (
{rows}
)

#: XYZ relative to illuminant E -> linear sRGB (Bradford adaptation to D65), row-major.
XYZ_E_TO_LINEAR_SRGB: tuple[tuple[float, float, float], ...] = (
{srgb}
)
'''


def main(argv: list[str]) -> int:
    text = render()
    if "--check" in argv:
        return 0 if TARGET.read_text(encoding="utf-8") == text else 1
    TARGET.write_text(text, encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
