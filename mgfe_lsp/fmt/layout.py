"""Indentation levels: which block or context body each line belongs to.

Levels depend only on the words of the entities (never on the existing whitespace), which is
what makes the formatter idempotent. See docs/style.md for the rules in prose.
"""

from __future__ import annotations

from mgfe_lsp.entities import ENTITIES
from mgfe_lsp.syntax.tree import Kind, Node

#: Context keyword -> the entities that set its fields (`v` -> {p, n}).
FIELDS: dict[str, frozenset[str]] = {
    kw: frozenset(e.keyword for e in ENTITIES.values() if kw in e.field_of)
    for kw, ent in ENTITIES.items()
    if ent.context
}
_SELECTOR_OF_SPACE = {e.context: kw for kw, e in ENTITIES.items() if e.context}
#: Context keyword -> selectors that may appear inside its body because its fields read them
#: (`rd` reads the current colour, so `c` inside `m name =` belongs to the material).
NESTED: dict[str, frozenset[str]] = {
    kw: frozenset(
        _SELECTOR_OF_SPACE[space]
        for f in FIELDS[kw]
        for space in ENTITIES[f].reads
        if space in _SELECTOR_OF_SPACE and _SELECTOR_OF_SPACE[space] != kw
    )
    for kw in FIELDS
}
BLOCKS = ("o", "xf")


def is_definition(words: tuple[str, ...]) -> bool:
    """`m name =` / `m name = template` (and `cv`, `pv`, `texture` with inline values)."""
    return len(words) >= 3 and words[2] == "=" and ENTITIES[words[0]].context is not None


def is_closer(node: Node) -> bool:
    return node.kind is Kind.ENTITY and len(node.words) == 1 and node.words[0] in BLOCKS


def levels(nodes: list[Node]) -> list[int]:
    """Indentation level of every node (meaningful for entities, errors and comments)."""
    out = [0] * len(nodes)
    stack: list[str] = []  # open `o` / `xf` blocks, innermost last
    body: list[str] = []  # open context bodies, innermost last (`m`, then `c` inside it)
    inner: dict[int, int] = {}  # closer index -> level of the block's content
    for i, node in enumerate(nodes):
        if node.kind is Kind.ERROR:
            # Unknown meaning: it changes no state and is never re-indented itself.
            out[i] = len(stack) + len(body)
            continue
        if node.kind is not Kind.ENTITY:
            continue
        words = node.words
        kw = words[0]
        member = False
        while body:
            owner = body[-1]
            if kw in FIELDS[owner]:
                member = True
            elif kw in NESTED[owner]:
                member = True
                out[i] = len(stack) + len(body)
                body.append(kw)  # its own fields (`cxy` after `c`) go one level deeper
                break
            else:
                body.pop()
                continue
            out[i] = len(stack) + len(body)
            break
        if member:
            continue
        out[i] = len(stack)
        if ENTITIES[kw].context is not None and is_definition(words):
            body.append(kw)
        elif kw in BLOCKS:
            if len(words) > 1:
                stack.append(kw)
            elif kw in stack:
                inner[i] = len(stack)
                while stack.pop() != kw:
                    pass
                out[i] = len(stack)
    # Comments take the level of what follows them (the entity they describe); before a block
    # closer they stay inside the block.
    nxt = len(stack)
    for i in range(len(nodes) - 1, -1, -1):
        kind = nodes[i].kind
        if kind is Kind.ENTITY or kind is Kind.ERROR:
            nxt = inner.get(i, out[i])
        elif kind is Kind.COMMENT:
            out[i] = nxt
    return out
