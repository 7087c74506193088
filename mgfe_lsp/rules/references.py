"""MG2xx names and contexts: definitions, references and the `o`/`xf` stack.

Each rule is declared once, here, followed by its check; its constant is named after the rule.
"""

from __future__ import annotations

from collections.abc import Sequence

from mgfe_lsp.diagnostics import Diagnostic, Related, Rule, Severity
from mgfe_lsp.rules.host import N, Reporter

E, W, I, H = Severity.ERROR, Severity.WARNING, Severity.INFO, Severity.HINT  # noqa: E741

UNDEFINED_VERTEX = Rule(
    "MG201", "undefined-vertex", E, "A geometric entity or template names a vertex never defined.",
    "Vertices are looked up when they are used; define them with `v name =` before.",
    bad="f a b c\n", good="v a =\n  p 0 0 0\n...\nf a b c\n", mgflib="EUNDEF",
)  # fmt: skip
UNDEFINED_COLOUR = Rule(
    "MG202", "undefined-colour", E, "A colour is reselected, used as a template or mixed before "
    "it is defined.", bad="cmix 1 red 1 blue\n", good="c red =\n  cxy .64 .33\n",
    mgflib="EUNDEF",
    explanation=(
        'Colours are looked up when they are reselected (`c name`), copied (`c x = name`) '
        'or mixed (`cmix`); define them first with `c name =`.'
    ),
)  # fmt: skip
UNDEFINED_MATERIAL = Rule(
    "MG203", "undefined-material", E, "A material is reselected or used as a template before it "
    "is defined.", bad="m glass\n", good="m glass =\n  ts .9 0\n", mgflib="EUNDEF",
    explanation=(
        '`m name` reselects a material that must already exist; `m name =` creates it. A '
        'missing `=` is the usual cause.'
    ),
)  # fmt: skip
UNDEFINED_NAME = Rule(
    "MG204", "undefined-name", E, "An MGFE name (phase function, medium, camera, curve, pcurve, "
    "cv, pv, texture) is used before it is defined.",
    bad="phf cloudy\n", good="phf cloudy =\n  type Isotropic\n",
    explanation=(
        "Every MGFE named context follows MGF's four forms: `phf name =` defines, `phf "
        'name` reselects an existing one.'
    ),
)  # fmt: skip


def undefined(at: Reporter[N], node: N, index: int, space: str, label: str, name: str) -> None:
    """A reference at word `index` to `name`, which `space` does not define (`label`: what
    the message calls it)."""
    if space == "vertex":
        rule = UNDEFINED_VERTEX
    elif space == "colour":
        rule = UNDEFINED_COLOUR
    elif space == "material":
        rule = UNDEFINED_MATERIAL
    else:
        rule = UNDEFINED_NAME
    at.at_word(node, index, rule, f"undefined {label} `{name}`")


UNMATCHED_CONTEXT_CLOSE = Rule(
    "MG205", "unmatched-context-close", E, "A bare `xf` or `o` closes a context that is not open.",
    bad="o\n", good="o lamp\n...\no\n", mgflib="ECNTXT (Unmatched context close)",
    explanation=(
        'A bare `xf` or `o` pops the innermost transform or object; with nothing open '
        'mgflib stops with `Unmatched context close`.'
    ),
)  # fmt: skip


def unmatched_context_close(at: Reporter[N], kind: str, start: int, end: int) -> None:
    """An `xf` or `o` end (`kind`) with no open context of its kind to close."""
    at.report(UNMATCHED_CONTEXT_CLOSE, f"`{kind}` closes no open {kind} context", start, end)


UNCLOSED_CONTEXT = Rule(
    "MG206", "unclosed-context", W, "An `xf` or `o` context is still open at the end of its file.",
    "The spec asks every file to balance its own contexts; mgflib does not check the top-level "
    "file, but an unbalanced included file can make it loop for ever (see MG403).",
    bad="xf -t 1 0 0\nsph c 1\n", good="xf -t 1 0 0\nsph c 1\nxf\n", mgflib="accepts",
)  # fmt: skip


def unclosed_context(at: Reporter[N], what: str, start: int, end: int) -> None:
    """A context (`what`: "`xf`" or "object `name`") still open at the end of the top file."""
    at.report(UNCLOSED_CONTEXT, f"{what} opened here is still open at the end of the file",
              start, end)  # fmt: skip


OVERLAPPING_CONTEXTS = Rule(
    "MG207", "overlapping-contexts", W, "An `o` and an `xf` context overlap instead of nesting.",
    "mgflib pushes array instance names on the object stack, so an overlap inside an array "
    "pops the wrong name and garbles every later object path (an error there).",
    bad="xf -a 2 -t 1 0 0\no part\nxf\no\n", good="o part\nxf -a 2 -t 1 0 0\nxf\no\n",
)  # fmt: skip


def overlapping_contexts(
    at: Reporter[N],
    kind: str,
    start: int,
    end: int,
    top_kind: str,
    top: Related,
    inside_array: bool,
) -> None:
    """An end of `kind` that closes a context opened before the still-open `top_kind` one
    (`top`: where that opened)."""
    at.report(
        OVERLAPPING_CONTEXTS,
        f"this `{kind}` closes a context opened before the still-open `{top_kind}`"
        + (": inside an array this garbles the instance names" if inside_array else ""),
        start, end, related=(top,), severity=Severity.ERROR if inside_array else None,
    )  # fmt: skip


SELF_TEMPLATE = Rule(
    "MG208", "self-template", E, "`m a = a` (or `v`, `c`, ...) names itself as its template.",
    "When `a` is undefined, Radiance's mgflib copies an uninitialised record and LBNL's rejects "
    "it; when `a` exists it is a no-op (reported as info).",
    bad="m a = a\n", good="m a =\n", mgflib="accepted (uninitialised) / EUNDEF (LBNL)",
)  # fmt: skip


def self_template(at: Reporter[N], node: N, words: Sequence[str], defined: bool) -> None:
    """`kw name = name`; `defined`: `name` already has a definition."""
    name = words[1]
    if not defined:
        at.at_word(node, 3, SELF_TEMPLATE, f"`{name}` is its own template but is not defined yet")
        return
    at.at_word(node, 3, SELF_TEMPLATE, f"`{words[0]} {name} = {name}` changes nothing",
               severity=Severity.INFO)  # fmt: skip


RESERVED_NAME = Rule(
    "MG209", "reserved-name", W, "A name starts with `_`, which is reserved for the parser.",
    "mgflib generates vertices `_cv1`, `_rv3`, `_pv1`, ... while expanding cones, rings and "
    "prisms, and silently overwrites user vertices of those names.",
    bad="v _cv1 =\n", good="v cv1 =\n", mgflib="accepts (and overwrites)",
)  # fmt: skip


def reserved_context_name(at: Reporter[N], node: N, name: str) -> None:
    """The name a context entity defines or selects (word 1)."""
    if name.startswith("_"):
        at.at_word(node, 1, RESERVED_NAME, f"`{name}`: names starting with `_` are reserved for "
                   "the parser's own vertices")  # fmt: skip


def reserved_name(at: Reporter[N], node: N, index: int, name: str) -> bool:
    """A name defined at word `index`."""
    if name.startswith("_"):
        at.at_word(node, index, RESERVED_NAME, f"`{name}`: names starting with `_` are reserved")
        return True
    return False


REDEFINITION = Rule(
    "MG210", "redefinition", I, "A named context is defined again (`m a =` when `a` exists).",
    "Legal, and common in real files: the context is reset and redefined; copies made earlier "
    "and geometry already emitted keep the old values. Only a redefinition that changes the "
    "values is reported: a part file repeating the same material block is not.",
    bad='m glass =\n  ts .9 0\nm glass =\n  ts .8 0\n',
    good='m glass =\n  ts .9 0\nm glass2 =\n  ts .8 0\n',
)  # fmt: skip


def redefinition(
    label: str,
    name: str,
    start: int,
    end: int,
    path: str,
    previous: Related,
    chain: tuple[tuple[str, int], ...],
) -> Diagnostic:
    """The finding for `name` defined again at start:end; the checker keeps it only if the new
    definition ends up different from the `previous` one."""
    return Diagnostic(REDEFINITION, f"{label} `{name}` is redefined with different values",
                      start, end, path, related=(previous,), chain=chain)  # fmt: skip


UNUSED_DEFINITION = Rule(
    "MG211", "unused-definition", H, "A named vertex, colour, material, phase function, medium, "
    "curve, pcurve, cv or pv is defined but never used.",
    "Reported for definitions in the file being checked, not in files it includes (libraries "
    "define more than one scene uses).", tags=("unnecessary",),
    bad='c red =\n  cxy .64 .33\n',
    good=(
        'c red =\n  cxy .64 .33\nm paint =\n'
        '  c red\n  rd .5\nv a =\n  p 0 0 0\n'
        'v b =\n  p 1 0 0\nv c =\n  p 0 1 0\n'
        'f a b c\n'
    ),
)  # fmt: skip


def unused_definition(label: str, name: str, start: int, end: int, path: str) -> Diagnostic:
    """A definition of the top file that nothing used (the checker decides at the end)."""
    return Diagnostic(UNUSED_DEFINITION, f"{label} `{name}` is defined but never used",
                      start, end, path)  # fmt: skip


FIELD_WITHOUT_CONTEXT = Rule(
    "MG212", "field-without-context", W, "A field entity (`cvs`, `deg`, `knt`, `in`, `out`) "
    "appears where no curve or pcurve is current.",
    bad="deg 3\n", good="curve path =\n  deg 3\n",
    explanation=(
        '`cvs`, `deg`, `knt`, `in` and `out` set fields of the current curve or pcurve; '
        'with none selected they change an unnamed one nothing can refer to.'
    ),
)  # fmt: skip


def field_without_context(at: Reporter[N], node: N, kw: str, space: str, current: bool) -> None:
    """A curve field `kw` of the `space` name space; `current`: a curve of it is current."""
    if not current:
        at.at_word(node, 0, FIELD_WITHOUT_CONTEXT, f"`{kw}` sets a field of the unnamed "
                   f"{space}: no {space} is current")  # fmt: skip


def cvs_without_context(at: Reporter[N], node: N, focus: str) -> bool:
    """`cvs` and the curve kind it lists points for ("": none is current)."""
    if not focus:
        at.at_word(node, 0, FIELD_WITHOUT_CONTEXT, "`cvs` outside a curve or pcurve")
        return True
    return False


UNNAMED_VERTEX_EDIT = Rule(
    "MG213", "unnamed-vertex-edit", H, "`p` or `n` changes the unnamed vertex, which no entity can "
    "ever reference.", bad="v\np 0 0 0\n", good="v a =\n  p 0 0 0\n", tags=("unnecessary",),
    explanation=(
        'Geometry names its vertices, so the unnamed vertex (selected by a bare `v`) can '
        'never be used: changing it has no effect.'
    ),
)  # fmt: skip


def unnamed_vertex_edit(at: Reporter[N], node: N, named: bool) -> None:
    """A `p` or `n` entity; `named`: a named vertex is current."""
    if not named:
        at.at_node(node, UNNAMED_VERTEX_EDIT, "this changes the unnamed vertex, which no "
                   "entity can reference")  # fmt: skip
