"""MG7xx portability: mgflib's limits and line endings other tools misread.

Each rule is declared once, here; its constant is named after the rule.
"""

from __future__ import annotations

from mgfe_lsp.diagnostics import Rule, Severity

LINE_TOO_LONG_FOR_MGFLIB = Rule(
    "MG701", "line-too-long-for-mgflib", Severity.WARNING,
    "A logical line has 4095 bytes or more, which mgflib rejects (`Input line too long`).",
    "mgflib (Radiance, MGF97) reads lines into a 4096-byte buffer; continuations count too. "
    "Split long faces or spectra across several entities. LBNL's build allows 64000 bytes.",
    mgflib="ELINE",
    bad='# a face with 1200 vertices on one line\n',
    good='# split it into several faces, or continue the line with `\\`\n',
)  # fmt: skip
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
CRLF_CONTINUATION = Rule(
    "MG703", "crlf-continuation", Severity.WARNING,
    "A continuation backslash is followed by CRLF: mgfe joins the lines, mgflib does not.",
    "mgflib checks only that the byte before LF is a backslash; in CRLF files it is CR, so the "
    "backslash becomes a word and the next line a new entity. Save the file with LF endings.",
    mgflib="does not continue the line",
    bad='# f a b \\<CR><LF>  c<CR><LF>  (saved with CRLF line endings)\n',
    good='# the same file saved with LF line endings\n',
)  # fmt: skip
CR_LINE_ENDINGS = Rule(
    "MG704", "cr-line-endings", Severity.WARNING,
    "The file uses bare CR line endings, which mgflib reads as one single line.",
    "The MGF spec allows CR, but mgflib's `fgets` only ends lines at LF. Convert to LF.",
    bad='# v a =<CR>p 0 0 0<CR>  (old Mac line endings)\n',
    good='v a =\np 0 0 0\n',
)  # fmt: skip
BYTE_ORDER_MARK = Rule(
    "MG705", "byte-order-mark", Severity.WARNING,
    "The file starts with a UTF-8 byte order mark.",
    "mgflib glues the BOM to the first keyword, which becomes an unknown entity, so the first "
    "definition is silently lost. mgfe ignores the BOM; remove it for other readers.",
    bad='\ufeffv a =\n  p 0 0 0\n',
    good='v a =\n  p 0 0 0\n',
)  # fmt: skip
