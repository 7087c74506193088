"""Hypothesis: random MGF-ish documents format idempotently and keep their meaning."""

from __future__ import annotations

from decimal import Decimal

from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from mgfe_lsp.diagnostics import Edit, Severity
from mgfe_lsp.entities import is_number
from mgfe_lsp.fmt import FormatOptions, SyntaxErrorsFound, format_edits, format_text
from mgfe_lsp.fmt.safety import stream
from mgfe_lsp.syntax.parser import parse
from mgfe_lsp.syntax.tree import Kind

NAME = st.sampled_from(["a", "b", "v1", "red", "x.y", "c\\", "_u", "glass"])
NUM = st.sampled_from(["0", "1", "-1", ".5", "1.", "+5", "1e3", "1E+05", "-0", "007", "2.50"])
XF_FLAG = st.sampled_from([["-t", "1", "2", "3"], ["-rz", "90"], ["-s", "2"], ["-a", "3"]])
TEXT = st.sampled_from(["note", "fmt:", "mgfe:", "off", "on", "\\", "{", "x#1", "--"])


def _flat(x: object) -> list[str]:
    return [w for p in x for w in _flat(p)] if isinstance(x, (list, tuple)) else [str(x)]


def _words(*parts: st.SearchStrategy) -> st.SearchStrategy[list[str]]:
    return st.tuples(*parts).map(_flat)


def _lit(w: str) -> st.SearchStrategy[str]:
    return st.just(w)


ENTITY = st.one_of(
    _words(_lit("v"), NAME, _lit("=")),
    _words(_lit("v"), NAME, _lit("="), NAME),
    _words(_lit("p"), NUM, NUM, NUM),
    _words(_lit("n"), NUM, NUM, NUM),
    _words(_lit("m"), NAME, _lit("=")),
    _words(_lit("m"), NAME),
    _words(_lit("c")),
    _words(_lit("c"), NAME, _lit("=")),
    _words(_lit("cxy"), NUM, NUM),
    _words(_lit("rd"), NUM),
    _words(_lit("rs"), NUM, NUM),
    _words(_lit("sides"), st.sampled_from(["1", "+2", "02"])),
    _words(_lit("f"), st.lists(NAME, min_size=3, max_size=40)),
    _words(_lit("cspec"), NUM, NUM, st.lists(NUM, min_size=1, max_size=40)),
    _words(_lit("cmix"), st.lists(st.tuples(NUM, NAME).map(list), min_size=1, max_size=8)),
    _words(_lit("o"), NAME),
    _words(_lit("o")),
    _words(_lit("xf"), st.lists(XF_FLAG, max_size=8)),
    _words(_lit("xf")),
    _words(_lit("sph"), NAME, NUM),
)
COMMENT = _words(_lit("#"), st.lists(TEXT, max_size=6))
FMT = st.sampled_from([["#", "mgfe:", "fmt:", "off"], ["#", "mgfe:", "fmt:", "on"]])
GARBAGE = st.sampled_from([["F", "a", "b"], ["p", "1", "2"], ["#x"], ["}"], ["1", "2", "3"]])
BLANK = st.sampled_from([" ", "  ", "\t", " \t "])
EOL = st.sampled_from(["\n", "\r\n", "\r"])


@st.composite
def line(draw, garbage: bool) -> str:
    kind = draw(st.sampled_from(["e"] * 6 + ["c", "b", "f"] + (["g"] if garbage else [])))
    if kind == "b":
        return draw(st.sampled_from(["", " ", "\t  "]))
    words = draw({"e": ENTITY, "c": COMMENT, "f": FMT, "g": GARBAGE}[kind])
    out = draw(st.sampled_from(["", "  ", "\t", "    "]))
    for k, w in enumerate(words):
        if k:
            # A continuation between words (never after `#`, which needs a real blank).
            if draw(st.integers(0, 9)) == 0 and words[0] != "#":
                out += " \\" + "\x00EOL\x00" + draw(st.sampled_from(["", "   ", "\t"]))
            else:
                out += draw(BLANK)
        out += w
    return out + draw(st.sampled_from(["", "", " ", "\t "]))


@st.composite
def document(draw, garbage: bool = False) -> str:
    eol = draw(EOL)
    mixed = draw(st.integers(0, 4)) == 0
    lines = draw(st.lists(line(garbage), max_size=30))
    parts = []
    for ln in lines:
        e = draw(EOL) if mixed else eol
        parts.append(ln.replace("\x00EOL\x00", e) + e)
    text = "".join(parts)
    if text and draw(st.booleans()):
        text = text.rstrip("\r\n")  # no final newline
    return text


OPTIONS = st.builds(
    FormatOptions,
    indent=st.sampled_from([2, 4, "tab", 0]),
    width=st.integers(10, 100),
    max_blank_lines=st.integers(0, 2),
    normalize_numbers=st.booleans(),
    force=st.just(True),
)
SETTINGS = settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _same(a: list[tuple], b: list[tuple], numbers: bool) -> bool:
    if len(a) != len(b):
        return False
    for x, y in zip(a, b, strict=True):
        if x == y:
            continue
        if not numbers or x[0] is not y[0] or x[0] not in (Kind.ENTITY, Kind.ERROR):
            return False
        if len(x[1]) != len(y[1]):
            return False
        for u, v in zip(x[1], y[1], strict=True):
            if u != v and not (is_number(u) and is_number(v) and Decimal(u) == Decimal(v)):
                return False
    return True


@SETTINGS
@given(document(garbage=True), OPTIONS)
# Dropping the only LF-ended blank line turned a mixed file into a CR-only one.
@example("\n  o\r", FormatOptions(indent=2, width=10, max_blank_lines=0, force=True))
def test_idempotent(text: str, options: FormatOptions) -> None:
    once = format_text(text, options)
    assert format_text(once, options) == once


@SETTINGS
@given(document(garbage=True), OPTIONS)
def test_equivalent(text: str, options: FormatOptions) -> None:
    once = format_text(text, options)
    before, after = stream(parse(text).nodes), stream(parse(once).nodes)
    assert _same(before, after, options.normalize_numbers)


@SETTINGS
@given(document(garbage=True), OPTIONS)
def test_force_keeps_malformed_lines(text: str, options: FormatOptions) -> None:
    once = format_text(text, options)
    for node in parse(text).nodes:
        if node.kind is Kind.ERROR:
            assert node.text in once


@SETTINGS
@given(document(), OPTIONS)
def test_edits_reproduce_format_text(text: str, options: FormatOptions) -> None:
    edits = format_edits(text, options)
    out = text
    for e in sorted(edits, key=lambda e: e.start, reverse=True):
        assert isinstance(e, Edit)
        out = out[: e.start] + e.new_text + out[e.end :]
    assert out == format_text(text, options)


@SETTINGS
@given(document(garbage=True))
def test_refuses_exactly_when_there_are_errors(text: str) -> None:
    result = parse(text)
    errors = any(d.effective_severity >= Severity.ERROR for d in result.diagnostics)
    try:
        format_text(text)
    except SyntaxErrorsFound:
        assert errors
    else:
        assert not errors
