"""Parser and validator for IES LM-63 photometric files (1986, 1991, 1995, 2002 and 2019 forms).

Layout of a file:

* an optional first line naming the version: none for LM-63-1986 (free-form label lines follow),
  ``IESNA91`` for 1991, ``IESNA:LM-63-1995`` or ``IESNA:LM-63-2002``, ``IES:LM-63-2019``;
* label lines; from 1991 on these are keyword lines ``[KEY] value`` (``[MORE]`` continues the
  previous keyword);
* the line ``TILT=NONE``, ``TILT=INCLUDE`` or ``TILT=<file>``;
* then numbers only, as a whitespace-separated stream in which line breaks carry no meaning:
  with ``TILT=INCLUDE`` the lamp-to-luminaire geometry (1-3), the number of angle/factor pairs,
  the angles and the factors; then number of lamps, lumens per lamp, candela multiplier,
  number of vertical angles, number of horizontal angles, photometric type (1 = C, 2 = B, 3 = A),
  units type (1 = feet, 2 = metres), width, length, height; then ballast factor, "future use"
  (the ballast-lamp photometric factor of 1986/1991) and input watts; then the vertical angles,
  the horizontal angles, and one row of candela values per horizontal angle.

`parse_ies` never raises. It returns an `IesFile` when there are no errors (warnings and notes
ride along in `IesFile.problems`), or the list of all problems when there is at least one error.
Lines and columns are 1-based; columns count characters.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterator
from dataclasses import dataclass, field, replace
from typing import Literal

__all__ = ["IesFile", "IesProblem", "TiltData", "parse_ies"]

Severity = Literal["error", "warning", "info"]


@dataclass(frozen=True, slots=True)
class IesProblem:
    message: str
    line: int
    column: int | None = None
    severity: Severity = "error"


@dataclass(frozen=True, slots=True)
class TiltData:
    """The ``TILT=INCLUDE`` block."""

    geometry: int  # 1 vertical, 2 horizontal along 0-180 plane, 3 horizontal along 90-270
    angles: tuple[float, ...]
    factors: tuple[float, ...]


@dataclass(frozen=True, slots=True)
class IesFile:
    version: str  # "LM-63-1986", "LM-63-1991", "LM-63-1995", "LM-63-2002", "LM-63-2019"
    header: str | None  # the first line when it names the version
    labels: tuple[str, ...]  # free-form lines before TILT= (1986) or lines that are not keywords
    keywords: tuple[tuple[str, str, int], ...]  # (KEY, value, line); [MORE] lines kept as such
    tilt: str  # "NONE", "INCLUDE" or the tilt file name
    tilt_data: TiltData | None
    n_lamps: int
    lumens_per_lamp: float  # -1: absolute photometry
    candela_multiplier: float
    photometric_type: int
    units_type: int
    width: float
    length: float
    height: float
    ballast_factor: float
    future_use: float
    input_watts: float
    vertical_angles: tuple[float, ...]
    horizontal_angles: tuple[float, ...]
    candela: tuple[tuple[float, ...], ...]  # candela[h][v]
    problems: tuple[IesProblem, ...] = field(default=())

    def keyword(self, key: str) -> str | None:
        """Value of the first ``[KEY]`` line, with its ``[MORE]`` lines joined by newlines."""
        key = key.upper()
        out: list[str] | None = None
        for k, value, _ in self.keywords:
            if out is None:
                if k == key:
                    out = [value]
            elif k == "MORE":
                out.append(value)
            else:
                break
        return None if out is None else "\n".join(out)


# Keywords of the published versions. Files often carry others (e.g. [WATT]); 2002 asks for a
# leading underscore on user keywords, earlier versions say nothing, so unknown ones are notes.
_KNOWN_KEYWORDS = frozenset(
    """TEST TESTLAB TESTDATE ISSUEDATE DATE MANUFAC LUMCAT LUMINAIRE LAMPCAT LAMP BALLAST
    BALLASTCAT MAINTCAT DISTRIBUTION FLASHAREA COLORCONSTANT LAMPPOSITION NEARFIELD FILEGENINFO
    LUMINOUSGEOMETRY OTHER SEARCH MORE BLOCK ENDBLOCK""".split()
)
_REQUIRED = {
    "LM-63-1991": ("TEST", "MANUFAC"),
    "LM-63-1995": ("TEST", "MANUFAC"),
    "LM-63-2002": ("TEST", "TESTLAB", "ISSUEDATE", "MANUFAC"),
    "LM-63-2019": ("TEST", "TESTLAB", "ISSUEDATE", "MANUFAC"),
}
_MAX_LINE = 256  # LM-63-2002's limit, and ies2rad's buffer
_MAX_ERRORS = 100  # per severity: keep a broken file from flooding the editor

_LINE_BREAK = re.compile(r"\r\n|\r|\n")
_TOKEN = re.compile(r"[^\s,]+")
_NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")
_KEYWORD_LINE = re.compile(r"\s*\[([^\]]*)\](.*)")
_TILT_LINE = re.compile(r"\s*TILT\s*=(.*)", re.IGNORECASE)  # value stripped later
_EPS = 1e-6


@dataclass(slots=True)
class _Token:
    text: str
    line: int
    column: int


class _Stop(Exception):
    """Internal: the data stream can no longer be followed."""


class _Reader:
    def __init__(self, tokens: list[_Token], last_line: int, problems: list[IesProblem]):
        self.tokens = tokens
        self.pos = 0
        self.last_line = last_line
        self.problems = problems
        self.counts: dict[str, int] = {}

    def report(self, message: str, tok: _Token | None, severity: Severity = "error") -> None:
        seen = self.counts[severity] = self.counts.get(severity, 0) + 1
        if seen > _MAX_ERRORS:
            return
        if seen == _MAX_ERRORS:
            message = f"{message} (further {severity}s not shown)"
        line = tok.line if tok else self.last_line
        self.problems.append(IesProblem(message, line, tok.column if tok else None, severity))

    def number(self, what: str, stop: bool = True) -> tuple[float, _Token]:
        """Next number; at the end of the data always stop, on a bad token stop if asked."""
        if self.pos >= len(self.tokens):
            self.report(f"file ends before {what}", None)
            raise _Stop
        tok = self.tokens[self.pos]
        self.pos += 1
        if not _NUMBER.fullmatch(tok.text):
            self.report(f"expected a number for {what}, found '{tok.text[:40]}'", tok)
            if stop:
                raise _Stop
            return math.nan, tok
        value = float(tok.text)
        if not math.isfinite(value):
            self.report(f"{what} is too large: '{tok.text[:40]}'", tok)
            if stop:
                raise _Stop
            return math.nan, tok
        return value, tok

    def integer(self, what: str) -> tuple[int, _Token]:
        # LM-63-1986 allows integers written with a decimal point ("3.0").
        value, tok = self.number(what)
        if value != int(value):
            self.report(f"{what} must be a whole number, found '{tok.text[:40]}'", tok)
            raise _Stop
        return int(value), tok

    def numbers(self, count: int, what: str) -> list[tuple[float, _Token]]:
        out = []
        for i in range(count):
            out.append(self.number(f"{what} {i + 1} of {count}", stop=False))
        return out


def _split_lines(text: str) -> list[str]:
    return _LINE_BREAK.split(text)


def _header(lines: list[str], problems: list[IesProblem]) -> tuple[str, str | None, int]:
    """(version, header text, index of the first line after the header)."""
    first = next((i for i, s in enumerate(lines) if s.strip()), None)
    if first is None:
        return "LM-63-1986", None, 0
    head = lines[first].strip()
    m = re.fullmatch(r"IESNA\s*:\s*LM-63-(\d{4})", head, re.IGNORECASE) or re.fullmatch(
        r"IES\s*:\s*LM-63-(\d{4})", head, re.IGNORECASE
    )
    if m:
        year = m.group(1)
        if year not in ("1991", "1995", "2002", "2019"):
            problems.append(
                IesProblem(
                    f"unknown LM-63 version {year}; checked as LM-63-2002", first + 1, 1, "warning"
                )
            )
            year = "2002"
        canonical = {"1991": "IESNA91", "2019": "IES:LM-63-2019"}.get(year, f"IESNA:LM-63-{year}")
        if head != canonical:
            problems.append(
                IesProblem(f"the header should read '{canonical}'", first + 1, 1, "warning")
            )
        return f"LM-63-{year}", head, first + 1
    m = re.fullmatch(r"IESNA\s*(\d\d)", head, re.IGNORECASE)
    if m:
        year = {"91": "1991", "95": "1995", "02": "2002"}.get(m.group(1))
        if year is None:
            problems.append(
                IesProblem(
                    f"unknown version '{head}'; checked as LM-63-1991", first + 1, 1, "warning"
                )
            )
            year = "1991"
        if head != "IESNA91":
            # Only 1991 used this short form; ies2rad still reads it.
            problems.append(
                IesProblem(
                    f"non-standard header '{head}': LM-63-{year} files start with "
                    f"'{'IESNA91' if year == '1991' else 'IESNA:LM-63-' + year}'",
                    first + 1,
                    1,
                    "warning",
                )
            )
        return f"LM-63-{year}", head, first + 1
    if head.upper().startswith("IESNA"):
        problems.append(IesProblem(f"unrecognised header '{head[:40]}'", first + 1, 1, "warning"))
        return "LM-63-1991", head, first + 1
    return "LM-63-1986", None, 0


def _labels(
    lines: list[str], start: int, end: int, version: str, problems: list[IesProblem]
) -> tuple[list[str], list[tuple[str, str, int]]]:
    labels: list[str] = []
    keywords: list[tuple[str, str, int]] = []
    for i in range(start, end):
        text = lines[i]
        if not text.strip():
            continue
        if version == "LM-63-1986":
            labels.append(text.rstrip())
            continue
        m = _KEYWORD_LINE.fullmatch(text)
        if not m:
            labels.append(text.rstrip())
            problems.append(
                IesProblem("label line is not of the form '[KEYWORD] value'", i + 1, 1, "warning")
            )
            continue
        key, value = m.group(1), m.group(2).strip()
        col = text.index("[") + 2
        if not re.fullmatch(r"[A-Za-z0-9_]+", key):
            problems.append(IesProblem(f"malformed keyword '[{key[:40]}]'", i + 1, col, "warning"))
        elif key != key.upper():
            problems.append(
                IesProblem(f"keyword '{key}' should be in capitals", i + 1, col, "warning")
            )
        key = key.upper()
        if key == "MORE" and not keywords:
            problems.append(IesProblem("[MORE] has no keyword to continue", i + 1, col, "warning"))
        if key not in _KNOWN_KEYWORDS and not key.startswith("_"):
            sev: Severity = "warning" if version in ("LM-63-2002", "LM-63-2019") else "info"
            problems.append(
                IesProblem(
                    f"keyword [{key[:40]}] is not defined by {version} "
                    "(user keywords start with '_' since LM-63-2002)",
                    i + 1,
                    col,
                    sev,
                )
            )
        keywords.append((key, value, i + 1))
    present = {k for k, _, _ in keywords}
    for key in _REQUIRED.get(version, ()):
        if key not in present:
            line = end if end > 0 else 1
            problems.append(
                IesProblem(f"{version} requires the keyword [{key}]", line, None, "warning")
            )
    return labels, keywords


def _check_order(values: list[tuple[float, _Token]], what: str, rd: _Reader) -> None:
    for (a, _), (b, tok) in zip(values, values[1:], strict=False):
        if math.isnan(a) or math.isnan(b):
            continue
        if b < a:
            rd.report(f"{what} decrease: {b:g} after {a:g}", tok)
        elif b == a:
            rd.report(f"{what} repeat {b:g}", tok, "warning")


def _check_range(
    values: list[tuple[float, _Token]],
    what: str,
    lo: float,
    hi: float,
    firsts: tuple[float, ...],
    lasts: tuple[float, ...],
    rd: _Reader,
    ptype_name: str,
) -> None:
    good = [(v, t) for v, t in values if not math.isnan(v)]
    for v, tok in good:
        if v < lo - _EPS or v > hi + _EPS:
            rd.report(f"{what} {v:g} outside {lo:g}..{hi:g} for {ptype_name} photometry", tok)
    if len(good) != len(values) or not good:
        return
    first, ftok = good[0]
    last, ltok = good[-1]
    if not any(abs(first - f) <= _EPS for f in firsts):
        allowed = " or ".join(f"{f:g}" for f in firsts)
        rd.report(
            f"first {what[:-1]} should be {allowed} for {ptype_name} photometry", ftok, "warning"
        )
    if not any(abs(last - x) <= _EPS for x in lasts):
        allowed = " or ".join(f"{x:g}" for x in lasts)
        rd.report(
            f"last {what[:-1]} should be {allowed} for {ptype_name} photometry", ltok, "warning"
        )


def _tokens(lines: list[str], start: int, problems: list[IesProblem]) -> Iterator[_Token]:
    warned_comma = False
    for i in range(start, len(lines)):
        text = lines[i]
        if not warned_comma and "," in text:
            warned_comma = True
            problems.append(
                IesProblem(
                    "commas between numbers are not understood by every reader",
                    i + 1,
                    text.index(",") + 1,
                    "warning",
                )
            )
        for m in _TOKEN.finditer(text):
            yield _Token(m.group(), i + 1, m.start() + 1)


def parse_ies(text: str) -> IesFile | list[IesProblem]:
    """Parse an LM-63 file; an `IesFile` when there is no error, else every problem found."""
    problems: list[IesProblem] = []
    if not isinstance(text, str):
        return [IesProblem("IES data must be text", 1)]
    text = text.removeprefix("\ufeff")
    lines = _split_lines(text)
    for i, s in enumerate(lines):
        if len(s) > _MAX_LINE:
            problems.append(
                IesProblem(
                    f"line is {len(s)} characters long; LM-63 allows {_MAX_LINE}",
                    i + 1,
                    _MAX_LINE + 1,
                    "warning",
                )
            )
    version, header, start = _header(lines, problems)
    tilt_index = next((i for i in range(start, len(lines)) if _TILT_LINE.fullmatch(lines[i])), None)
    if tilt_index is None:
        problems.append(IesProblem("no TILT= line: this is not an IES LM-63 file", len(lines)))
        return problems
    labels, keywords = _labels(lines, start, tilt_index, version, problems)

    tilt_text = lines[tilt_index]
    tilt_match = _TILT_LINE.fullmatch(tilt_text)
    assert tilt_match is not None
    tilt = tilt_match.group(1).strip()
    tline = tilt_index + 1
    if not tilt_text.startswith("TILT="):
        problems.append(
            IesProblem("write 'TILT=' in capitals at the start of the line", tline, 1, "warning")
        )
    if tilt.upper() in ("NONE", "INCLUDE"):
        if tilt != tilt.upper():
            problems.append(
                IesProblem(f"write TILT={tilt.upper()} in capitals", tline, 1, "warning")
            )
        tilt = tilt.upper()
    elif not tilt:
        problems.append(IesProblem("TILT= needs NONE, INCLUDE or a file name", tline, 1))

    tokens = list(_tokens(lines, tilt_index + 1, problems))
    last_line = tokens[-1].line if tokens else tline
    rd = _Reader(tokens, last_line, problems)
    result: IesFile | None = None
    try:
        result = _read_data(rd, version, header, labels, keywords, tilt)
    except _Stop:
        result = None
    problems.sort(key=lambda p: (p.line, p.column or 0))
    if result is None or any(p.severity == "error" for p in problems):
        return problems
    return replace(result, problems=tuple(problems))


def _read_data(
    rd: _Reader,
    version: str,
    header: str | None,
    labels: list[str],
    keywords: list[tuple[str, str, int]],
    tilt: str,
) -> IesFile:
    tilt_data = None
    if tilt == "INCLUDE":
        geometry, gtok = rd.integer("the lamp-to-luminaire geometry")
        if geometry not in (1, 2, 3):
            rd.report(f"lamp-to-luminaire geometry must be 1, 2 or 3, not {geometry}", gtok)
        npairs, ntok = rd.integer("the number of tilt angles")
        if npairs < 1:
            rd.report(f"number of tilt angles must be at least 1, not {npairs}", ntok)
            raise _Stop
        angles = rd.numbers(npairs, "tilt angle")
        factors = rd.numbers(npairs, "tilt factor")
        _check_order(angles, "tilt angles", rd)
        for v, tok in angles:
            if v < -_EPS or v > 180 + _EPS:
                rd.report(f"tilt angle {v:g} outside 0..180", tok)
        for v, tok in factors:
            if v < 0:
                rd.report(f"tilt factor {v:g} is negative", tok)
        tilt_data = TiltData(geometry, tuple(v for v, _ in angles), tuple(v for v, _ in factors))

    n_lamps, tok = rd.integer("the number of lamps")
    if n_lamps < 1:
        rd.report(f"number of lamps must be at least 1, not {n_lamps}", tok)
    lumens, tok = rd.number("the lumens per lamp")
    if lumens <= 0 and lumens != -1:
        rd.report(
            f"lumens per lamp must be positive, or -1 for absolute photometry, not {lumens:g}", tok
        )
    mult, tok = rd.number("the candela multiplier")
    if mult < 0:
        rd.report(f"candela multiplier {mult:g} is negative", tok)
    elif mult == 0:
        rd.report("candela multiplier is 0: the luminaire gives no light", tok, "warning")
    n_v, vtok = rd.integer("the number of vertical angles")
    n_h, htok = rd.integer("the number of horizontal angles")
    if n_v < 1:
        rd.report(f"number of vertical angles must be at least 1, not {n_v}", vtok)
    elif n_v == 1:
        rd.report("a single vertical angle cannot describe a distribution", vtok, "warning")
    if n_h < 1:
        rd.report(f"number of horizontal angles must be at least 1, not {n_h}", htok)
    ptype, ptok = rd.integer("the photometric type")
    if ptype not in (1, 2, 3):
        rd.report(f"photometric type must be 1 (C), 2 (B) or 3 (A), not {ptype}", ptok)
    units, utok = rd.integer("the units type")
    if units not in (1, 2):
        rd.report(f"units type must be 1 (feet) or 2 (metres), not {units}", utok)
    dims = []
    for name in ("width", "length", "height"):
        value, tok = rd.number(f"the luminous {name}")
        if value < 0 and version in ("LM-63-1986", "LM-63-1991", "LM-63-1995"):
            # Negative sizes describe round shapes only from LM-63-2002 on.
            rd.report(f"negative luminous {name} {value:g} before LM-63-2002", tok, "warning")
        dims.append(value)
    ballast, tok = rd.number("the ballast factor")
    if ballast <= 0:
        rd.report(f"ballast factor must be positive, not {ballast:g}", tok)
    future, tok = rd.number("the future-use value")
    if future != 1 and version not in ("LM-63-1986", "LM-63-1991"):
        rd.report(f"the future-use value should be 1 in {version}, not {future:g}", tok, "warning")
    watts, tok = rd.number("the input watts")
    if watts < 0:
        rd.report(f"input watts {watts:g} is negative", tok)
    if n_v < 1 or n_h < 1:
        raise _Stop

    vert = rd.numbers(n_v, "vertical angle")
    horiz = rd.numbers(n_h, "horizontal angle")
    _check_order(vert, "vertical angles", rd)
    _check_order(horiz, "horizontal angles", rd)
    if ptype == 1:
        name = "type C"
        _check_range(vert, "vertical angles", 0, 180, (0, 90), (90, 180), rd, name)
        first_h = horiz[0][0] if horiz else math.nan
        lasts = (270.0,) if abs(first_h - 90) <= _EPS else (0.0, 90.0, 180.0, 360.0)
        _check_range(horiz, "horizontal angles", 0, 360, (0, 90), lasts, rd, name)
    elif ptype in (2, 3):
        name = "type B" if ptype == 2 else "type A"
        _check_range(vert, "vertical angles", -90, 90, (-90, 0), (90,), rd, name)
        _check_range(horiz, "horizontal angles", -90, 90, (-90, 0), (90,), rd, name)

    rows: list[tuple[float, ...]] = []
    for h in range(n_h):
        row = rd.numbers(n_v, f"candela value for horizontal angle {h + 1}, vertical angle")
        for v, tok in row:
            if v < 0:
                rd.report(f"candela value {v:g} is negative", tok)
        rows.append(tuple(v for v, _ in row))
    if rd.pos < len(rd.tokens):
        extra = len(rd.tokens) - rd.pos
        rd.report(
            f"{extra} value(s) after the candela table; readers ignore them",
            rd.tokens[rd.pos],
            "warning",
        )
    return IesFile(
        version=version,
        header=header,
        labels=tuple(labels),
        keywords=tuple(keywords),
        tilt=tilt,
        tilt_data=tilt_data,
        n_lamps=n_lamps,
        lumens_per_lamp=lumens,
        candela_multiplier=mult,
        photometric_type=ptype,
        units_type=units,
        width=dims[0],
        length=dims[1],
        height=dims[2],
        ballast_factor=ballast,
        future_use=future,
        input_watts=watts,
        vertical_angles=tuple(v for v, _ in vert),
        horizontal_angles=tuple(v for v, _ in horiz),
        candela=tuple(rows),
    )
