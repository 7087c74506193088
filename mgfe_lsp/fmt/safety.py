"""Safety: the errors the formatter raises and the equivalence check run on every result."""

from __future__ import annotations

import re

from mgfe_lsp.diagnostics import Diagnostic
from mgfe_lsp.entities import is_number
from mgfe_lsp.fmt.numbers import same_value
from mgfe_lsp.syntax.tree import Kind, Node, ParseResult
from mgfe_lsp.util import to_bytes

_BLANKS = " \t\f\v"
_EOL = re.compile(r"\r\n|\r|\n")
_COMMENT_LEAD = re.compile(r"(?:[ \t\f\v]|\\(?:\r\n|\r|\n))*")


class FormatError(Exception):
    """Base class: the text was not formatted (nothing should be written)."""


class SyntaxErrorsFound(FormatError):
    """The text has syntax errors and `force` was not given."""

    def __init__(self, diagnostics: list[Diagnostic], result: ParseResult | None = None) -> None:
        self.diagnostics = diagnostics
        #: The parse of the refused text (for positions), when known.
        self.result = result
        super().__init__(f"{len(diagnostics)} syntax error(s); not formatted (use force)")


class UnsafeFormatError(FormatError):
    """The formatted text does not mean the same as the input: a formatter bug, never written."""

    def __init__(self, index: int, before: object, after: object) -> None:
        self.index, self.before, self.after = index, before, after
        super().__init__(
            f"formatting would change the scene at item {index}: {before!r} became {after!r}; "
            "the file was left unchanged (please report this)"
        )


def comment_key(text: str) -> tuple[str, ...]:
    """A comment's text up to what the formatter may change: its lead (indentation and blank
    continuation lines before the `#`), trailing blanks and the line terminators."""
    # The lead: blanks and blank continuation lines before the `#` (`\`+LF then ` #`).
    lines = _EOL.split(text[_COMMENT_LEAD.match(text).end() :])  # type: ignore[union-attr]
    if lines and lines[-1] == "":
        lines.pop()
    if not lines:
        return ()
    lines[-1] = lines[-1].rstrip(_BLANKS)
    return tuple(lines)


#: (kind, words) of an entity, (kind, normalised text) of a comment.
Meaning = tuple[Kind, tuple[str, ...] | str]


def stream(nodes: list[Node]) -> list[Meaning]:
    """What a file means, in order: entities (kind and words), comments and block comments."""
    out: list[Meaning] = []
    for n in nodes:
        k = n.kind
        if k is Kind.ENTITY or k is Kind.ERROR:
            out.append((k, n.words))
        elif k is Kind.COMMENT:
            out.append((k, comment_key(n.text)))
        elif k is Kind.BLOCK_COMMENT:
            out.append((k, n.text))
    return out


def _same_words(a: tuple[str, ...], b: tuple[str, ...]) -> bool:
    if len(a) != len(b):
        return False
    return all(
        x == y or (is_number(x) and is_number(y) and same_value(x, y))
        for x, y in zip(a, b, strict=True)
    )


def assert_equivalent(before: ParseResult, after: ParseResult, *, numbers: bool) -> None:
    """Raise `UnsafeFormatError` unless both texts hold the same entities and comments.

    With `numbers`, a number may be respelled as long as its decimal value is unchanged.
    """
    a, b = stream(before.nodes), stream(after.nodes)
    if not numbers and a == b:
        return
    for i, (x, y) in enumerate(zip(a, b, strict=False)):
        if x == y:
            continue
        if numbers and x[0] is y[0] and x[0] is not Kind.COMMENT and x[0] is not Kind.BLOCK_COMMENT:
            if isinstance(x[1], tuple) and isinstance(y[1], tuple) and _same_words(x[1], y[1]):
                continue
        raise UnsafeFormatError(i, x, y)
    if len(a) != len(b):
        i = min(len(a), len(b))
        raise UnsafeFormatError(i, a[i] if i < len(a) else None, b[i] if i < len(b) else None)


#: mgflib's `isspace` in the C locale.
_MGFLIB_SPACE = b" \t\n\r\v\f"
_MGFLIB_MAX_LINE = 4095


def mgflib_reading(text: str) -> list[tuple[bytes, ...]]:
    """The entities Radiance's mgflib reads from `text`: the second reading of a file.

    mgflib ends a physical line at LF only (CR is white space), continues a line only when a
    backslash comes directly before the LF, truncates a physical line at a NUL byte and stops
    on a logical line of 4095 bytes or more (an `ELINE` item ends the reading). Comments (`#`
    as the first word) are left out: they hold no meaning, but what they swallow is missing.
    """
    data = to_bytes(text)
    out: list[tuple[bytes, ...]] = []
    logical = bytearray()
    pos, n = 0, len(data)
    while pos < n:
        nl = data.find(b"\n", pos)
        end = n if nl < 0 else nl + 1
        phys = data[pos:end]
        pos = end
        z = phys.find(b"\0")
        if z >= 0:  # strlen: the rest of the physical line is lost
            phys = phys[:z]
        logical += phys
        if len(logical) >= _MGFLIB_MAX_LINE:
            out.append((b"<ELINE>",))
            return out
        if len(logical) >= 2 and logical[-1] == 0x0A and logical[-2] == 0x5C and pos < n:
            continue
        _mgflib_words(bytes(logical), out)
        logical.clear()
    if logical:
        _mgflib_words(bytes(logical), out)
    return out


def _mgflib_words(line: bytes, out: list[tuple[bytes, ...]]) -> None:
    words = tuple(line.replace(b"\\\n", b"\n").split())
    if words and words[0] != b"#":
        out.append(words)


def _same_mgflib(a: tuple[bytes, ...], b: tuple[bytes, ...]) -> bool:
    if a == b:
        return True
    if len(a) != len(b):
        return False
    for x, y in zip(a, b, strict=True):
        if x != y:
            sx, sy = x.decode("latin-1"), y.decode("latin-1")
            if not (is_number(sx) and is_number(sy) and same_value(sx, sy)):
                return False
    return True


def assert_same_for_mgflib(before: str, after: str) -> None:
    """Raise `UnsafeFormatError` unless mgflib reads the same entities from both texts."""
    a, b = mgflib_reading(before), mgflib_reading(after)
    for i, (x, y) in enumerate(zip(a, b, strict=False)):
        if not _same_mgflib(x, y):
            raise UnsafeFormatError(i, ("mgflib", x), ("mgflib", y))
    if len(a) != len(b):
        i = min(len(a), len(b))
        raise UnsafeFormatError(i, ("mgflib", a[i] if i < len(a) else None),
                                ("mgflib", b[i] if i < len(b) else None))  # fmt: skip
