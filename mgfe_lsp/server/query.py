"""What is at a cursor: the node, the word, the entity and the argument slot (one lookup shared
by hover, completion and go to definition, as taplo's `Query::at`)."""

from __future__ import annotations

from dataclasses import dataclass

from mgfe_lsp.entities import ENTITIES, Arg, Entity
from mgfe_lsp.syntax.tree import Kind, Node, ParseResult, Word


@dataclass
class Cursor:
    node: Node | None
    #: Index of the word under (or just before) the cursor in the logical line; -1: none.
    index: int
    word: Word | None
    entity: Entity | None
    arg: Arg | None
    #: The name space a word in this slot names (vertex, material, object, ...), or "".
    space: str


def arg_slot(entity: Entity, nargs: int, i: int) -> Arg | None:
    """The argument slot of argument `i` (0-based) on a line with `nargs` arguments."""
    forms = sorted(entity.forms, key=len)
    fitting = [f for f in forms if len(f) >= nargs or (f and f[-1].repeat in "+*")]
    for form in fitting or forms:
        if i < len(form):
            return form[i]
        if form and form[-1].repeat in "+*":
            return form[-1]
    return None


def slot_space(entity: Entity, arg: Arg | None, i: int) -> str:
    """The name space of argument `i`: references, and a context selector's own name."""
    if arg is None:
        return ""
    if arg.kind.startswith("ref:"):
        return arg.kind[4:]
    if arg.kind == "name" and entity.context and i == 0:
        return entity.context
    if arg.kind == "pair":  # cmix's further (weight, colour) pairs: colours at odd positions
        first = next(
            (k for form in entity.forms for k, a in enumerate(form) if a.kind == "pair"), i
        )
        return "colour" if (i - first) % 2 == 1 else ""
    return ""


def at(parse: ParseResult, offset: int) -> Cursor:
    """The cursor at `offset` (a word touching the offset on either side counts)."""
    node = parse.node_at(offset)
    if node is not None and node.start == offset and offset > 0:
        prev = parse.node_at(offset - 1)
        if prev is not None and prev.kind in (Kind.ENTITY, Kind.ERROR):
            prev_end = prev.content_end()
            if prev_end == offset:
                node = prev
    if node is None or node.kind not in (Kind.ENTITY, Kind.ERROR, Kind.COMMENT):
        return Cursor(node, -1, None, None, None, "")
    index, word = -1, None
    for k, w in enumerate(node.word_spans()):
        if w.start <= offset <= w.end:
            index, word = k, w
            break
    entity = ENTITIES.get(node.keyword)
    if entity is None or index <= 0 or word is None:
        return Cursor(node, index, word, entity, None, "")
    nargs = len(node.words) - 1
    arg = arg_slot(entity, nargs, index - 1)
    return Cursor(node, index, word, entity, arg, slot_space(entity, arg, index - 1))
