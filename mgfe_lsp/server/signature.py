"""textDocument/signatureHelp: an entity's positional arguments, the one being typed active.

One signature per form of the entity (`v`, `m`, ... have four), from the entity table; the
active signature is the shortest form that fits the words typed so far.
"""

from __future__ import annotations

from lsprotocol import types

from mgfe_lsp.entities import ENTITIES, Arg, Entity, _arg_usage
from mgfe_lsp.server.completion import line_words
from mgfe_lsp.server.documents import Analysis


def _signature(entity: Entity, form: tuple[Arg, ...]) -> types.SignatureInformation:
    label = entity.keyword
    params = []
    for a in form:
        text = _arg_usage(a)
        start = len(label) + 1
        label += " " + text
        doc = a.doc + (f" (range {a.bounds})" if a.bounds else "")
        params.append(types.ParameterInformation(label=(start, start + len(text)),
                                                 documentation=doc or None))  # fmt: skip
    return types.SignatureInformation(label=label, documentation=entity.summary,
                                      parameters=params)  # fmt: skip


def _active(form: tuple[Arg, ...], i: int) -> int | None:
    if i < len(form):
        return i
    if form and form[-1].repeat in "+*":
        return len(form) - 1
    return None


def signature_help(
    analysis: Analysis, path: str, pos: types.Position
) -> types.SignatureHelp | None:
    parse = analysis.parse(path)
    if parse is None:
        return None
    words = line_words(parse, analysis.offset(path, pos))
    if len(words) < 2:
        return None
    entity = ENTITIES.get(words[0])
    if entity is None or entity.keyword in ("#", "{", "}") or not any(entity.forms):
        return None
    i = len(words) - 2  # the argument being typed
    forms = [f for f in entity.forms if f]
    active = next((k for k, f in enumerate(forms) if _active(f, i) is not None), None)
    if active is None:
        return None  # more words than any form takes (MG104 reports it)
    return types.SignatureHelp(
        signatures=[_signature(entity, f) for f in forms],
        active_signature=active,
        active_parameter=_active(forms[active], i),
    )
