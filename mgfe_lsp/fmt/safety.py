"""Safety: the errors the formatter raises and the equivalence check run on every result."""

from __future__ import annotations

import re

from mgfe_lsp.diagnostics import Diagnostic
from mgfe_lsp.entities import is_number
from mgfe_lsp.fmt.numbers import same_value
from mgfe_lsp.syntax.tree import Kind, Node, ParseResult

_BLANKS = " \t\f\v"
_EOL = re.compile(r"\r\n|\r|\n")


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
    """A comment's text up to what the formatter may change: the first line's indentation,
    trailing blanks and the line terminators."""
    lines = _EOL.split(text)
    if lines and lines[-1] == "":
        lines.pop()
    if not lines:
        return ()
    lines[0] = lines[0].lstrip(_BLANKS)
    lines[-1] = lines[-1].rstrip(_BLANKS)
    return tuple(lines)


def stream(nodes: list[Node]) -> list[tuple]:
    """What a file means, in order: entities (kind and words), comments and block comments."""
    out: list[tuple] = []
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
            if _same_words(x[1], y[1]):
                continue
        raise UnsafeFormatError(i, x, y)
    if len(a) != len(b):
        i = min(len(a), len(b))
        raise UnsafeFormatError(i, a[i] if i < len(a) else None, b[i] if i < len(b) else None)
