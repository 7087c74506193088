"""MG7xx portability: mgflib's limits and line endings other tools misread.

Each rule is declared once, here, followed by its check; its constant is named after the rule.
"""

from __future__ import annotations

from mgfe_lsp.diagnostics import Diagnostic, Rule, Severity
from mgfe_lsp.entities import MGFLIB_MAX_LINE_BYTES, MGFLIB_MAX_WORDS
from mgfe_lsp.rules.syntax import LineIssue

LINE_TOO_LONG_FOR_MGFLIB = Rule(
    "MG701", "line-too-long-for-mgflib", Severity.WARNING,
    "A logical line has 4095 bytes or more, which mgflib rejects (`Input line too long`).",
    "mgflib (Radiance, MGF97) reads lines into a 4096-byte buffer; continuations count too. "
    "Split long faces or spectra across several entities. LBNL's build allows 64000 bytes.",
    mgflib="ELINE",
    bad='# a face with 1200 vertices on one line\n',
    good='# split it into several faces, or continue the line with `\\`\n',
)  # fmt: skip


def line_too_long_for_mgflib(nbytes: int, end: int) -> LineIssue | None:
    """A logical line of `nbytes` bytes in UTF-8, `end` characters long without its ending."""
    if nbytes >= MGFLIB_MAX_LINE_BYTES:
        return (LINE_TOO_LONG_FOR_MGFLIB, f"logical line of {nbytes} bytes (mgflib's limit is "
                f"{MGFLIB_MAX_LINE_BYTES - 1})", 0, end, None)  # fmt: skip
    return None


TOO_MANY_WORDS_FOR_MGFLIB = Rule(
    "MG702", "too-many-words-for-mgflib", Severity.WARNING,
    "An entity has more than 1023 words, which mgflib rejects.",
    mgflib="EARGC",
    explanation=(
        'mgflib stores at most 1023 words per entity (R21, MGF97; LBNL allows 15999), '
        'counting continued lines; split long faces or spectra.'
    ),
    bad='# f v1 v2 ... v1100\n',
    good='# two faces of 550 vertices each\n',
)  # fmt: skip


def too_many_words_for_mgflib(nwords: int, end: int) -> LineIssue | None:
    """A logical line of `nwords` words, `end` characters long without its ending."""
    if nwords > MGFLIB_MAX_WORDS:
        return (TOO_MANY_WORDS_FOR_MGFLIB, f"{nwords} words (mgflib's limit is "
                f"{MGFLIB_MAX_WORDS})", 0, end, None)  # fmt: skip
    return None


CRLF_CONTINUATION = Rule(
    "MG703", "crlf-continuation", Severity.WARNING,
    "A continuation backslash is followed by CRLF: mgfe joins the lines, mgflib does not.",
    "mgflib checks only that the byte before LF is a backslash; in CRLF files it is CR, so the "
    "backslash becomes a word and the next line a new entity. Save the file with LF endings.",
    mgflib="does not continue the line",
    bad='# f a b \\<CR><LF>  c<CR><LF>  (saved with CRLF line endings)\n',
    good='# the same file saved with LF line endings\n',
)  # fmt: skip


def crlf_continuation(k: int) -> LineIssue:
    """The backslash at `k` of a line that continues before a CRLF."""
    return (CRLF_CONTINUATION, "continuation before CRLF: mgflib does not join these lines",
            k, k + 1, None)  # fmt: skip


def crlf_continuations(diags: list[Diagnostic]) -> list[Diagnostic]:
    """This rule's findings among `diags` (the formatter keeps such lines as written)."""
    return [d for d in diags if d.rule is CRLF_CONTINUATION]


CR_LINE_ENDINGS = Rule(
    "MG704", "cr-line-endings", Severity.WARNING,
    "The file uses bare CR line endings, which mgflib reads as one single line.",
    "The MGF spec allows CR, but mgflib's `fgets` only ends lines at LF. Convert to LF.",
    bad='# v a =<CR>p 0 0 0<CR>  (old Mac line endings)\n',
    good='v a =\np 0 0 0\n',
)  # fmt: skip


def cr_line_endings(start: int, path: str) -> Diagnostic:
    """The first bare CR (at `start`) of a file."""
    return Diagnostic(CR_LINE_ENDINGS, "bare CR line ending: mgflib reads the whole file as "
                      "one line", start, start + 1, path)  # fmt: skip


BYTE_ORDER_MARK = Rule(
    "MG705", "byte-order-mark", Severity.WARNING,
    "The file starts with a UTF-8 byte order mark.",
    "mgflib glues the BOM to the first keyword, which becomes an unknown entity, so the first "
    "definition is silently lost. mgfe ignores the BOM; remove it for other readers.",
    bad='\ufeffv a =\n  p 0 0 0\n',
    good='v a =\n  p 0 0 0\n',
)  # fmt: skip


def byte_order_mark(path: str) -> Diagnostic:
    return Diagnostic(BYTE_ORDER_MARK, "UTF-8 byte order mark", 0, 0, path)
