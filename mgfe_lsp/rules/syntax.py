"""MG1xx syntax: what the parser reports about a line's words and the file's bytes.

Each rule is declared once, here, followed by its check; its constant is named after the rule.
"""

from __future__ import annotations

import difflib

from mgfe_lsp.diagnostics import Diagnostic, Edit, Fix, Rule, Severity
from mgfe_lsp.entities import KEYWORDS, XF_FLAGS, XF_FOREIGN

#: A finding on one logical line, as the parser caches it: (rule, message, start, end, fix
#: edits), offsets relative to the line.
LineIssue = tuple[Rule, str, int, int, tuple[Edit, ...] | None]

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


def unknown_entity(word: str, start: int, end: int) -> LineIssue:
    """A line's first word (at start:end of the line) that is no keyword (nor a comment)."""
    if word.startswith("#"):
        return comment_without_blank(word, start, end)
    lower = [k for k in KEYWORDS if k.lower() == word.lower()]
    hint = ""
    if lower:
        hint = f"; keywords are case-sensitive: did you mean `{lower[0]}`?"
    else:
        close = difflib.get_close_matches(word, sorted(KEYWORDS), n=1, cutoff=0.75)
        if close:
            hint = f"; did you mean `{close[0]}`?"
    return (UNKNOWN_ENTITY, f"unknown entity `{word}`{hint}", start, end, None)


def replaces_unknown_entity(d: Diagnostic, start: int) -> bool:
    """Whether `d` is the unknown-entity finding at `start` that a more precise one
    (MG103: a position without its `p`) replaces."""
    return d.rule is UNKNOWN_ENTITY and d.start == start


COMMENT_WITHOUT_BLANK = Rule(
    "MG102", "comment-without-blank", Severity.WARNING,
    "`#` is directly followed by text, so the line is not a comment.",
    "A comment is the entity `#`, which must be followed by a blank or the line end; `#text` "
    "is an unknown entity called `#text`. The fix inserts the blank.",
    bad="#red wall\n", good="# red wall\n", mgflib="warns `Unknown entity`",
)  # fmt: skip


def comment_without_blank(word: str, start: int, end: int) -> LineIssue:
    return (COMMENT_WITHOUT_BLANK, f"`{word}` is not a comment: `#` must be followed by a blank",
            start, end, (Edit(start + 1, start + 1, " "),))  # fmt: skip


MISSING_KEYWORD = Rule(
    "MG103", "missing-keyword", Severity.WARNING,
    "A line of numbers has no keyword (for example `0 0 0` where `p 0 0 0` was meant).",
    "Inside a vertex definition three numbers are almost certainly a position; the fix adds "
    "`p` when the line directly follows `v name =`. mgflib skips the line as an unknown "
    "entity (the vertex keeps its default position), so readers accept the file: a warning.",
    bad="v a =\n  0 0 0\n", good="v a =\n  p 0 0 0\n",
)  # fmt: skip


def missing_keyword(
    words: tuple[str, ...], start: int, end: int, path: str, in_vertex: bool
) -> Diagnostic:
    """Three bare numbers at start:end; `in_vertex`: right after `v name =` (the fix is
    certain there)."""
    fix = Fix("insert `p`", (Edit(start, start, "p "),)) if in_vertex else None
    where = " inside a vertex definition" if in_vertex else ""
    return Diagnostic(
        MISSING_KEYWORD,
        f"three numbers without a keyword{where}: did you mean `p {' '.join(words)}`?",
        start, end, path, fix=fix,
    )  # fmt: skip


WRONG_ARGUMENT_COUNT = Rule(
    "MG104", "wrong-argument-count", Severity.ERROR,
    "An entity has too few or too many arguments.",
    "Each entity takes the arguments its usage line shows; the message names the missing "
    "argument or the first extra word.",
    bad="p 1 2\n", good="p 1 2 0\n", mgflib="EARGC (Wrong number of arguments)",
)  # fmt: skip


def missing_argument(kw: str, what: str, usage: str, start: int, end: int) -> LineIssue:
    """A line of `kw` that ends where the grammar expects `what` (the last word: start:end)."""
    return (WRONG_ARGUMENT_COUNT, f"`{kw}` is missing {what}; {usage}", start, end, None)


def too_many_arguments(word: str, usage: str, start: int, end: int) -> LineIssue:
    """A line that goes on at `word` after a complete entity (start:end: `word` to the end)."""
    hint = " (MGF has no end-of-line comments)" if word.startswith("#") else ""
    return (WRONG_ARGUMENT_COUNT, f"too many arguments: unexpected `{word}`{hint}; {usage}",
            start, end, None)  # fmt: skip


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


def misfit_argument(what: str, arg: str, word: str, usage: str, start: int, end: int
                    ) -> LineIssue:  # fmt: skip
    """A word that does not fit the argument `arg` of the one form with the line's count."""
    return (WRONG_ARGUMENT_TYPE, f"expected {what} for {arg}, found `{word}`; {usage}",
            start, end, None)  # fmt: skip


def wrong_argument_type(
    kw: str, expected: str, arg: str, word: str, usage: str, start: int, end: int
) -> LineIssue:
    """`word` where the grammar expects `expected` (argument `arg`, if named) in a `kw` line."""
    extra = ""
    if kw in ("xf", "i", "ies") and word in XF_FOREIGN:
        extra = f" ({XF_FOREIGN[word]})"
    elif kw in ("xf", "i", "ies") and word.startswith("-"):
        close = difflib.get_close_matches(word, list(XF_FLAGS), n=1, cutoff=0.6)
        extra = f" (did you mean `{close[0]}`?)" if close else ""
        extra = extra or " (flags are -t -rx -ry -rz -s -mx -my -mz -i -a)"
    label = f" for {arg}" if arg else ""
    return (WRONG_ARGUMENT_TYPE, f"expected {expected}{label}, found `{word}`{extra}; {usage}",
            start, end, None)  # fmt: skip


INVALID_NAME = Rule(
    "MG106", "invalid-name", Severity.ERROR,
    "A new context or object name is not a valid MGF name.",
    "Names are any number of leading underscores, then an ASCII letter, then visible ASCII "
    "characters (mgflib's `isname`): `1abc`, `_1` and non-ASCII names are illegal.",
    bad="v 1abc =\n", good="v abc1 =\n", mgflib="EILL (Illegal argument value)",
)  # fmt: skip


def invalid_name(word: str, start: int, end: int) -> LineIssue:
    return (INVALID_NAME, f"`{word}` is not a valid name: a name is a letter (after any "
            "underscores) followed by visible ASCII characters", start, end, None)  # fmt: skip


UNTERMINATED_BLOCK_COMMENT = Rule(
    "MG107", "unterminated-block-comment", Severity.WARNING,
    "A block comment `{` is never closed by a line starting with `}`.",
    "Everything up to the end of the file is inside the comment, which is rarely intended; "
    "an MGFE reader accepts it (and an MGF reader skips `{` as an unknown entity).",
    bad="{ old lamp\nsph c 1\n", good="{ old lamp\n}\nsph c 1\n",
)  # fmt: skip


def unterminated_block_comment(start: int, end: int, path: str) -> Diagnostic:
    """The `{` (at start:end) of a block comment the file never closes."""
    return Diagnostic(
        UNTERMINATED_BLOCK_COMMENT,
        "block comment `{` is never closed: the rest of the file is commented out",
        start, end, path,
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


def unmatched_block_comment_end(start: int) -> LineIssue:
    """A `}` (at `start` of its line) outside any block comment."""
    return (UNMATCHED_BLOCK_COMMENT_END, "`}` closes no block comment", start, start + 1, None)


MGFE_ENTITY_IN_MGF = Rule(
    "MG109", "mgfe-entity-in-mgf", Severity.WARNING,
    "An MGFE-only entity appears in a plain MGF 2.0 file.",
    "MGF readers such as mgflib and Radiance's mgf2rad do not know MGFE entities: they warn "
    "and skip the line, so the scene they read lacks it. Rename the file to `.mgfe`, or set "
    "the dialect in the configuration.",
    bad="# scene.mgf\nrectprism a b\n", good="# scene.mgfe\nrectprism a b\n",
    mgflib="Unknown entity",
)  # fmt: skip


def mgfe_entity_in_mgf(kw: str, start: int, path: str) -> Diagnostic:
    """An MGFE keyword (at `start`) in a file read as MGF 2.0."""
    return Diagnostic(
        MGFE_ENTITY_IN_MGF,
        f"`{kw}` is an MGFE entity; MGF 2.0 readers do not know it (use a .mgfe file)",
        start, start + len(kw), path,
    )  # fmt: skip


BACKSLASH_NOT_CONTINUATION = Rule(
    "MG110", "backslash-not-continuation", Severity.WARNING,
    "A backslash at the end of a line is followed by blanks, so it does not continue the line.",
    "Only a backslash directly before the line end continues a line; otherwise the backslash "
    "is a word of its own (a vertex called `\\`, say).",
    bad="f a b c \\ \n  d\n", good="f a b c \\\n  d\n",
)  # fmt: skip


def backslash_not_continuation(k: int, tail: int) -> LineIssue:
    """The backslash at `k` that blanks up to `tail` keep from continuing the line."""
    return (BACKSLASH_NOT_CONTINUATION, "blanks after the backslash: it does not continue the "
            "line and is read as a word", k, tail, (Edit(k + 1, tail, ""),))  # fmt: skip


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


def continuation_at_end_of_file(k: int, path: str) -> Diagnostic:
    """The backslash at `k` that ends the file's last line."""
    return Diagnostic(
        CONTINUATION_AT_END_OF_FILE, "continuation backslash on the last line",
        k, k + 1, path, fix=Fix("remove the backslash", (Edit(k, k + 1, ""),)),
    )  # fmt: skip


NUL_BYTE = Rule(
    "MG112", "nul-byte", Severity.ERROR,
    "The file contains a NUL byte.",
    "mgflib stops reading the physical line at a NUL and loses the rest of it.",
    bad='# f a b<NUL> c  (a NUL byte after `b`)\n',
    good='f a b c\n',
)  # fmt: skip


def nul_byte(k: int) -> LineIssue:
    return (NUL_BYTE, "NUL byte: mgflib ignores the rest of this line", k, k + 1, None)


UNDECODABLE_BYTES = Rule(
    "MG113", "undecodable-bytes", Severity.WARNING,
    "The file is not valid UTF-8 (or ASCII) here; the bytes are kept as they are.",
    "MGF is ASCII; names must be visible ASCII. mgfe keeps such bytes unchanged. In a comment "
    "(a Latin-1 accent in a DOS-era scene) readers do not care, so this is a warning; in a "
    "name the name itself is reported as illegal (MG106).",
    bad='# the bytes caf\\xe9 (Latin-1, not UTF-8) in a name or comment\n',
    good='# cafe (ASCII)\n',
)  # fmt: skip


def undecodable_bytes(start: int, end: int) -> LineIssue:
    """A run of bytes (one surrogate escape each) that are not UTF-8."""
    return (UNDECODABLE_BYTES, f"{end - start} byte(s) that are not UTF-8", start, end, None)


CONTINUED_COMMENT = Rule(
    "MG114", "continued-comment", Severity.WARNING,
    "A comment ends with a backslash, so the next line is part of the comment too.",
    "A backslash continues every logical line, comments included: the entity on the next line "
    "is silently commented out.", bad="# lamp \\\nsph c 1\n", good="# lamp\nsph c 1\n",
    mgflib="comments the next line out too",
)  # fmt: skip


def continued_comment(k: int) -> LineIssue:
    """A comment line whose backslash at `k` continues it onto the next line."""
    return (CONTINUED_COMMENT, "this comment ends with `\\`, so the next line is commented "
            "out too", k, k + 1, None)  # fmt: skip


def fix_title(rule: Rule) -> str:
    """The title of a line finding's fix."""
    if rule is COMMENT_WITHOUT_BLANK:
        return "insert a blank after `#`"
    if rule is BACKSLASH_NOT_CONTINUATION:
        return "remove the blanks after the backslash"
    return f"fix {rule.name}"
