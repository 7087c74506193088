"""MG1xx syntax: what the parser reports about a line's words and the file's bytes.

Each rule is declared once, here; its constant is named after the rule.
"""

from __future__ import annotations

from mgfe_lsp.diagnostics import Rule, Severity

UNKNOWN_ENTITY = Rule(
    "MG101", "unknown-entity", Severity.WARNING,
    "A line starts with a word that is not an MGF or MGFE keyword.",
    """
    Keywords are case-sensitive (`F` is not `f`). mgflib warns once about the first unknown
    entity and ignores the line, so whatever it meant to define is silently lost. The message
    suggests the closest keyword. A warning, not an error: the MGF spec has readers skip
    entities they do not know (for forward compatibility), and mgf2rad converts such files;
    set `MG101 = "error"` under `[severity]` for the strict reading.
    """,
    bad="F a b c\n", good="f a b c\n", mgflib="warns about the first one, then ignores it",
)  # fmt: skip
COMMENT_WITHOUT_BLANK = Rule(
    "MG102", "comment-without-blank", Severity.WARNING,
    "`#` is directly followed by text, so the line is not a comment.",
    "A comment is the entity `#`, which must be followed by a blank or the line end; `#text` "
    "is an unknown entity called `#text`. The fix inserts the blank.",
    bad="#red wall\n", good="# red wall\n", mgflib="warns `Unknown entity`",
)  # fmt: skip
MISSING_KEYWORD = Rule(
    "MG103", "missing-keyword", Severity.WARNING,
    "A line of numbers has no keyword (for example `0 0 0` where `p 0 0 0` was meant).",
    "Inside a vertex definition three numbers are almost certainly a position; the fix adds "
    "`p` when the line directly follows `v name =`. mgflib skips the line as an unknown "
    "entity (the vertex keeps its default position), so readers accept the file: a warning.",
    bad="v a =\n  0 0 0\n", good="v a =\n  p 0 0 0\n",
)  # fmt: skip
WRONG_ARGUMENT_COUNT = Rule(
    "MG104", "wrong-argument-count", Severity.ERROR,
    "An entity has too few or too many arguments.",
    "Each entity takes the arguments its usage line shows; the message names the missing "
    "argument or the first extra word.",
    bad="p 1 2\n", good="p 1 2 0\n", mgflib="EARGC (Wrong number of arguments)",
)  # fmt: skip
WRONG_ARGUMENT_TYPE = Rule(
    "MG105", "wrong-argument-type", Severity.ERROR,
    "An argument has the wrong form: a non-number where a number is expected, an unknown "
    "transform flag, a bad keyword value.",
    "Numbers follow mgflib's `isflt`: an optional sign, digits with an optional point, an "
    "optional exponent. `1e`, `0x10`, `inf`, `nan` and `1,5` are not numbers. Transform flags "
    "must be spelled exactly (`-t`, not `-tx`).",
    bad="p 1e 0 0\nxf -tx 1 2 3\n", good="p 1e0 0 0\nxf -t 1 2 3\n",
    mgflib="ETYPE (Wrong argument type)",
)  # fmt: skip
INVALID_NAME = Rule(
    "MG106", "invalid-name", Severity.ERROR,
    "A new context or object name is not a valid MGF name.",
    "Names are any number of leading underscores, then an ASCII letter, then visible ASCII "
    "characters (mgflib's `isname`): `1abc`, `_1` and non-ASCII names are illegal.",
    bad="v 1abc =\n", good="v abc1 =\n", mgflib="EILL (Illegal argument value)",
)  # fmt: skip
UNTERMINATED_BLOCK_COMMENT = Rule(
    "MG107", "unterminated-block-comment", Severity.WARNING,
    "A block comment `{` is never closed by a line starting with `}`.",
    "Everything up to the end of the file is inside the comment, which is rarely intended; "
    "an MGFE reader accepts it (and an MGF reader skips `{` as an unknown entity).",
    bad="{ old lamp\nsph c 1\n", good="{ old lamp\n}\nsph c 1\n",
)  # fmt: skip
UNMATCHED_BLOCK_COMMENT_END = Rule(
    "MG108", "unmatched-block-comment-end", Severity.WARNING,
    "A line starts with `}` but no block comment is open.",
    bad="}\n", good="{ note\n}\n",
    explanation=(
        'Block comments (MGFE) open with a line starting `{` and close with a line starting'
        ' `}`; a `}` with nothing open is most likely a leftover of an edit.'
    ),
)  # fmt: skip
MGFE_ENTITY_IN_MGF = Rule(
    "MG109", "mgfe-entity-in-mgf", Severity.WARNING,
    "An MGFE-only entity appears in a plain MGF 2.0 file.",
    "MGF readers such as mgflib and Radiance's mgf2rad do not know MGFE entities: they warn "
    "and skip the line, so the scene they read lacks it. Rename the file to `.mgfe`, or set "
    "the dialect in the configuration.",
    bad="# scene.mgf\nrectprism a b\n", good="# scene.mgfe\nrectprism a b\n",
    mgflib="Unknown entity",
)  # fmt: skip
BACKSLASH_NOT_CONTINUATION = Rule(
    "MG110", "backslash-not-continuation", Severity.WARNING,
    "A backslash at the end of a line is followed by blanks, so it does not continue the line.",
    "Only a backslash directly before the line end continues a line; otherwise the backslash "
    "is a word of its own (a vertex called `\\`, say).",
    bad="f a b c \\ \n  d\n", good="f a b c \\\n  d\n",
)  # fmt: skip
CONTINUATION_AT_END_OF_FILE = Rule(
    "MG111", "continuation-at-end-of-file", Severity.WARNING,
    "The last line ends with a continuation backslash but nothing follows.",
    bad="f a b c \\\n", good="f a b c\n",
    explanation=(
        'A backslash continues a line into the next one; on the last line there is no next '
        'one, so it is dropped (mgflib does the same) and most likely left over from an '
        'edit.'
    ),
)  # fmt: skip
NUL_BYTE = Rule(
    "MG112", "nul-byte", Severity.ERROR,
    "The file contains a NUL byte.",
    "mgflib stops reading the physical line at a NUL and loses the rest of it.",
    bad='# f a b<NUL> c  (a NUL byte after `b`)\n',
    good='f a b c\n',
)  # fmt: skip
UNDECODABLE_BYTES = Rule(
    "MG113", "undecodable-bytes", Severity.WARNING,
    "The file is not valid UTF-8 (or ASCII) here; the bytes are kept as they are.",
    "MGF is ASCII; names must be visible ASCII. mgfe keeps such bytes unchanged. In a comment "
    "(a Latin-1 accent in a DOS-era scene) readers do not care, so this is a warning; in a "
    "name the name itself is reported as illegal (MG106).",
    bad='# the bytes caf\\xe9 (Latin-1, not UTF-8) in a name or comment\n',
    good='# cafe (ASCII)\n',
)  # fmt: skip
CONTINUED_COMMENT = Rule(
    "MG114", "continued-comment", Severity.WARNING,
    "A comment ends with a backslash, so the next line is part of the comment too.",
    "A backslash continues every logical line, comments included: the entity on the next line "
    "is silently commented out.", bad="# lamp \\\nsph c 1\n", good="# lamp\nsph c 1\n",
    mgflib="comments the next line out too",
)  # fmt: skip
