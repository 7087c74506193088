"""MG4xx includes and files: what `i`, `ies`, texture and grid paths point at.

Each rule is declared once, here, followed by its check; its constant is named after the rule.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol

from mgfe_lsp.diagnostics import Diagnostic, Related, Rule, Severity
from mgfe_lsp.rules.host import N, Reporter


class FileProblem(Protocol):
    """One problem a data file's reader found."""

    @property
    def line(self) -> int: ...

    @property
    def message(self) -> str: ...

    @property
    def severity(self) -> str: ...


E, W, I, H = Severity.ERROR, Severity.WARNING, Severity.INFO, Severity.HINT  # noqa: E741

FILE_NOT_FOUND = Rule(
    "MG401", "file-not-found", E, "An included or referenced file does not exist.",
    "Paths are relative to the directory of the file that names them.",
    mgflib="ENOFILE",
    bad='i lamps/desk.mgf\n',
    good='# after creating lamps/desk.mgf\ni lamps/desk.mgf\n',
)  # fmt: skip


def refused_file(
    at: Reporter[N], node: N, index: int, what: str, word: str, kind: str, why: str
) -> None:
    """A path word the workspace refuses to read: `kind` and `why` are its refusal's
    (`workspace.files`); `what` names the file's role ("include", "IES", ...)."""
    rule = _refusal_rule(kind)
    if kind == "missing":
        at.at_word(node, index, rule, f"{what} file `{word}` not found")
    else:
        at.at_word(node, index, rule, f"{what} file `{word}`: {why}")


def unreadable_root(path: str, kind: str | None, why: str | None) -> Diagnostic:
    """A file to check that cannot be read (`kind`, `why`: its refusal, if it has one)."""
    rule = _refusal_rule(kind)
    msg = f"cannot read the file: {why}" if why is not None else "cannot read the file"
    return Diagnostic(rule, msg, 0, 0, path)


ABSOLUTE_INCLUDE_PATH = Rule(
    "MG402", "absolute-include-path", E, "An include or file path is absolute.",
    "The MGF spec forbids absolute paths; Radiance's mgflib accepts them, MGF97 mangles them.",
    bad="i /home/me/lamp.mgf\n", good="i lib/lamp.mgf\n", mgflib="accepts",
)  # fmt: skip


def absolute_include_path(at: Reporter[N], node: N, index: int, word: str, absolute: bool
                          ) -> bool:  # fmt: skip
    """A path word; `absolute`: the workspace reads it as an absolute path."""
    if absolute:
        at.at_word(
            node,
            index,
            ABSOLUTE_INCLUDE_PATH,
            f"absolute path `{word}`: MGF paths must be relative to the including file",
        )
        return True
    return False


UNBALANCED_INCLUDE = Rule(
    "MG403", "unbalanced-include", E, "An included file leaves `xf` or `o` unbalanced.",
    "mgflib loops for ever on such an include (without a transform), or garbles the stack.",
    mgflib="hangs",
    bad='# main.mgf\ni part.mgf\n# part.mgf\nxf -t 1 0 0\n',
    good='# part.mgf\nxf -t 1 0 0\nxf\n',
)  # fmt: skip


def unbalanced_close(at: Reporter[N], kind: str, start: int, end: int) -> None:
    """An end of `kind` in an included file that would close a context its includer opened."""
    at.report(UNBALANCED_INCLUDE, f"`{kind}` closes no open {kind} context in this file",
              start, end)  # fmt: skip


def unbalanced_open(at: Reporter[N], what: str, start: int, end: int) -> None:
    """A context (`what`) an included file opens and never closes."""
    at.report(UNBALANCED_INCLUDE, f"{what} opened here is never closed in this included file "
              "(mgflib loops for ever on it)", start, end)  # fmt: skip


INCLUDE_CYCLE = Rule(
    "MG404", "include-cycle", E, "A file includes itself, directly or through other files.",
    "mgflib recurses until it crashes.", mgflib="segmentation fault",
    bad='# a.mgf\ni b.mgf\n# b.mgf\ni a.mgf\n',
    good='# a.mgf\ni b.mgf\n# b.mgf\n# (no include back)\n',
)  # fmt: skip


def include_cycle(at: Reporter[N], node: N, word: str, names: list[str], target: str) -> None:
    """`word` names `target`, already being included through the files `names`."""
    at.at_word(node, 1, INCLUDE_CYCLE, f"`{word}` is already being included "
               f"({' → '.join(names)} → {target})")  # fmt: skip


INCLUDE_TOO_DEEP = Rule(
    "MG405", "include-too-deep", E, "Includes nest deeper than 32 files, or one file reaches "
    "more than 2000 includes.",
    explanation=(
        'mgfe follows includes at most 32 files deep; deeper chains are almost always a '
        'cycle through many files.'
    ),
    bad='# f0.mgf includes f1.mgf, which includes f2.mgf, ... f40.mgf\n',
    good='# keep include chains short\n',
)  # fmt: skip


def too_many_includes(at: Reporter[N], node: N, limit: int) -> None:
    """The include that would exceed `limit` includes read for one root file."""
    at.at_word(node, 1, INCLUDE_TOO_DEEP, f"more than {limit} includes from one file: the rest "
               "are not followed")  # fmt: skip


def include_too_deep(at: Reporter[N], node: N, limit: int) -> None:
    """The include that would nest more than `limit` files."""
    at.at_word(node, 1, INCLUDE_TOO_DEEP, f"includes nest deeper than {limit} files")


NON_PORTABLE_PATH = Rule(
    "MG406", "non-portable-path", H, "A path is not portable: backslashes, a drive letter, upper "
    "case, blanks, or names longer than ISO-9660 8.3.",
    "The spec asks for `/` separators, lower case and 8.3 names (directories of at most 8 "
    "characters); mgflib paths are limited to 95 characters. MGFE's own four-letter suffix "
    "(`car.mgfe`) is allowed: the 8.3 rule is MGF's and cannot apply to it.",
    bad="i Lib\\LongLampName.MGF\n", good="i lib/lamp.mgf\n",
)  # fmt: skip


def non_portable_path(at: Reporter[N], node: N, index: int, word: str) -> None:
    problem = _portability(word)
    if problem:
        at.at_word(node, index, NON_PORTABLE_PATH, f"`{word}`: {problem}")


def _portability(word: str) -> str:
    if "\\" in word:
        return "use `/` as the path separator"
    if word != word.lower():
        return "MGF paths should be lower case"
    parts = [p for p in word.split("/") if p not in ("", ".", "..")]
    for p in parts[:-1]:
        if len(p) > 8 or "." in p:
            return f"directory `{p}` is not an 8-character name without a suffix"
    if parts:
        stem, _, suffix = parts[-1].partition(".")
        # MGFE's own suffix has four letters: the 8.3 rule is MGF's, it cannot apply to it.
        long_suffix = len(suffix) > 3 and suffix != "mgfe"
        if len(stem) > 8 or long_suffix or "." in suffix:
            return f"`{parts[-1]}` is not an ISO-9660 8.3 file name"
    if len(word) > 95:
        return "mgflib copies paths into a 96-byte buffer"
    return ""


INVALID_IES_FILE = Rule(
    "MG407", "invalid-ies-file", E, "An `ies` file is not a well-formed IES LM-63 file.",
    "Checked: the header, keyword lines, TILT, the counts line and that the angle and candela "
    "counts match.",
    bad='ies lamp.ies\n# lamp.ies: TILT=NONE, then a truncated counts line\n',
    good='ies lamp.ies -m 1\n# lamp.ies: a complete LM-63 file\n',
)  # fmt: skip


def invalid_ies_file(
    at: Reporter[N], node: N, word: str, target: str, problems: Sequence[FileProblem]
) -> None:
    """What the IES reader found in the file `target` that the entity names as `word`."""
    errors = [p for p in problems if p.severity == "error"]
    if errors:
        more = f" (and {len(errors) - 1} more)" if len(errors) > 1 else ""
        _data_file(at, node, INVALID_IES_FILE, word, errors[0], more, target, "the IES file")


def _data_file(
    at: Reporter[N],
    node: N,
    rule: Rule,
    word: str,
    first: FileProblem,
    more: str,
    target: str,
    label: str,
) -> None:
    """The first error of a data file named by word 1 (`label`: what the related location
    calls the file)."""
    at.at_word(node, 1, rule, f"{word}:{first.line}: {first.message}{more}",
               related=(Related(target, 0, 0, label),))  # fmt: skip


INCLUDE_DIRECTORY = Rule(
    "MG408", "include-directory", E, "An include names a directory, not a file.",
    "mgflib reads a directory as an empty file and says nothing.", mgflib="accepts (empty)",
    bad='i lamps\n',
    good='i lamps/desk.mgf\n',
)  # fmt: skip


def include_directory(at: Reporter[N], node: N, word: str) -> None:
    at.at_word(node, 1, INCLUDE_DIRECTORY, f"`{word}` is a directory")


INVALID_GRID_FILE = Rule(
    "MG409", "invalid-grid-file", E, "A `ktgridfile` or `albedogridfile` is not a valid grid.",
    "The grid format is documented in docs/gridfile.md: `nx ny nz`, then nx·ny·nz "
    "non-negative numbers (x fastest); albedo values within [0,1].",
    bad='mpm fog =\n  ktgridfile fog.grd\n# fog.grd: `2 2 2` then only 7 values\n',
    good='mpm fog =\n  ktgridfile fog.grd\n# fog.grd: `2 2 2` then 8 values\n',
)  # fmt: skip


def invalid_grid_file(
    at: Reporter[N], node: N, word: str, target: str, problems: Sequence[FileProblem]
) -> None:
    """What the grid reader found in the file `target` that the entity names as `word`."""
    errors = [p for p in problems if p.severity == "error"]
    if errors:
        _data_file(at, node, INVALID_GRID_FILE, word, errors[0], "", target, "the grid file")


PATH_OUTSIDE_WORKSPACE = Rule(
    "MG410", "path-outside-workspace", E, "An included or referenced file lies outside the "
    "workspace root (after resolving symlinks), so it is not read.",
    "A scene may only name files inside its workspace: the configured root, else the nearest "
    "folder holding an mgfe configuration or a version-control root, else the folder of the "
    "file being checked. `../` that climbs out of it, or a symlink that points out of it, is "
    "refused, so a scene cannot make the linter read (and quote) files such as `/etc/passwd`. "
    "Only the user lifts this: `--allow-outside-workspace`, `MGFE_ALLOW_OUTSIDE_WORKSPACE=1`, "
    "`allow-outside-workspace = true` in a configuration named with `--config`, or the server "
    "setting `allowOutsideWorkspace`; the scanned tree's own configuration cannot.",
    bad="i ../../../../etc/passwd\n", good="i lib/lamp.mgf\n",
)  # fmt: skip
UNREADABLE_FILE = Rule(
    "MG411", "unreadable-file", E, "An included or referenced path is not a regular file that "
    "can be read: a device, a FIFO, a socket, or a file without read permission.",
    "Only regular files are read: `/dev/zero` would fill memory and a FIFO would wait for a "
    "writer for ever. mgflib reads whatever it is given.",
    bad="ies lamp.ies\n# lamp.ies: a named pipe (FIFO)\n", good="ies lamp.ies\n",
)  # fmt: skip
FILE_TOO_LARGE = Rule(
    "MG412", "file-too-large", E, "A scene, include, IES, grid or texture file is larger than "
    "mgfe reads (64 MiB).",
    "The cap is applied before anything reads the file in full, so an enormous file cannot "
    "exhaust memory.",
    bad="i huge.mgf\n# huge.mgf: 100 MB\n", good="# split the scene into includes\n",
)  # fmt: skip


#: The refusal kinds of `workspace.files` (a directory is the caller's to report).
REFUSAL_KINDS = ("missing", "absolute", "outside", "special", "unreadable", "too-large")


def _refusal_rule(kind: str | None) -> Rule:
    """The rule that reports a refusal of this kind."""
    if kind == "absolute":
        return ABSOLUTE_INCLUDE_PATH
    if kind == "outside":
        return PATH_OUTSIDE_WORKSPACE
    if kind in ("special", "unreadable"):
        return UNREADABLE_FILE
    if kind == "too-large":
        return FILE_TOO_LARGE
    return FILE_NOT_FOUND
