"""textDocument/documentSymbol: the outline of a scene, as a hierarchy.

`o` objects and `xf` blocks nest (each runs to its closing line); inside them are the named
contexts a reader looks for (materials, colours, cameras, media, curves, ...) and the files
included. Vertex definitions are not listed one by one (a real scene has tens of thousands):
each object or block says how many vertices and faces it holds instead, so the outline stays
small and fast on a 60k-line scene.
"""

from __future__ import annotations

from collections.abc import Sequence

from lsprotocol import types

from mgfe_lsp.entities import ENTITIES
from mgfe_lsp.server.documents import Analysis

KINDS = {
    "material": types.SymbolKind.Class,
    "colour": types.SymbolKind.Constant,
    "cam": types.SymbolKind.Event,
    "phf": types.SymbolKind.Function,
    "mpm": types.SymbolKind.Struct,
    "curve": types.SymbolKind.Function,
    "pcurve": types.SymbolKind.Function,
    "texture": types.SymbolKind.File,
}
#: Context definitions too many to list (vertices, NURBS control points, keyframes).
_UNLISTED = frozenset({"vertex", "cv", "pv"})
_GEOMETRY = frozenset(kw for kw, e in ENTITIES.items() if e.geometry)


def _count(n: int, one: str, many: str) -> str:
    return "" if n == 0 else f"1 {one}" if n == 1 else f"{n} {many}"


class _Open:
    __slots__ = ("sym", "start", "kind", "vertices", "geometry")

    def __init__(self, sym: types.DocumentSymbol, start: int, kind: str) -> None:
        self.sym, self.start, self.kind = sym, start, kind
        self.vertices = self.geometry = 0


def document_symbols(analysis: Analysis, path: str) -> list[types.DocumentSymbol] | None:
    parse = analysis.parse(path)
    if parse is None:
        return None
    top: list[types.DocumentSymbol] = []
    stack: list[_Open] = []

    def add(sym: types.DocumentSymbol) -> None:
        (stack[-1].sym.children if stack else top).append(sym)  # type: ignore[union-attr]

    def close(end: int) -> None:
        o = stack.pop()
        o.sym.range = analysis.range(path, o.start, end)
        counts = [
            _count(o.vertices, "vertex", "vertices"),
            _count(o.geometry, "surface", "surfaces"),
        ]
        o.sym.detail = ", ".join(c for c in [o.sym.detail or "", *counts] if c)
        if stack:
            stack[-1].vertices += o.vertices
            stack[-1].geometry += o.geometry

    def open_block(node_start: int, w0: int, w1: int, name: str, kind: types.SymbolKind,
                   detail: str, what: str) -> None:  # fmt: skip
        rng = analysis.range(path, w0, w1)
        sym = types.DocumentSymbol(name=name, kind=kind, range=rng, selection_range=rng,
                                   detail=detail, children=[])  # fmt: skip
        add(sym)
        stack.append(_Open(sym, node_start, what))

    geometry = _GEOMETRY
    for node in parse.entities():
        # The roles give the keyword and the word count without splitting the line (a node
        # computes its words from the text on each access): most lines end here.
        roles = node.roles
        kw = roles[0] if roles else node.keyword
        if kw == "p" or kw == "n":
            continue
        if kw == "v":  # counted, not listed (the most common line after `p`)
            if stack and len(roles) >= 3:
                stack[-1].vertices += 1
            continue
        if kw in geometry:
            if stack:
                stack[-1].geometry += 1
            continue
        words = node.words
        if kw == "o" or kw == "xf":
            if len(words) == 1:
                if stack and stack[-1].kind == kw:
                    close(node.content_end())
                continue
            ws = node.word_spans()
            if kw == "o":
                open_block(node.start, ws[1].start, ws[1].end, words[1],
                           types.SymbolKind.Namespace, "object", "o")  # fmt: skip
            else:
                label = " ".join(words)
                label = label if len(label) <= 60 else label[:57] + "..."
                open_block(node.start, ws[0].start, ws[-1].end, label, types.SymbolKind.Module,
                           "transform", "xf")  # fmt: skip
            continue
        if kw == "i" and len(words) > 1:
            w = node.word_spans()[1]
            rng = analysis.range(path, w.start, w.end)
            add(types.DocumentSymbol(name=words[1], kind=types.SymbolKind.File, range=rng,
                                     selection_range=rng, detail="include"))  # fmt: skip
            continue
        entity = ENTITIES.get(kw)
        if entity is None or not entity.context or len(words) < 3 or words[2] != "=":
            continue
        if entity.context in _UNLISTED:
            if entity.context == "vertex" and stack:
                stack[-1].vertices += 1
            continue
        w = node.word_spans()[1]
        add(
            types.DocumentSymbol(
                name=words[1],
                kind=KINDS.get(entity.context, types.SymbolKind.Object),
                range=analysis.range(path, node.start, node.content_end()),
                selection_range=analysis.range(path, w.start, w.end),
                detail=entity.context,
            )
        )
    while stack:  # blocks left open run to the end of the file
        close(len(parse.text))
    return top


def flatten(
    symbols: Sequence[types.DocumentSymbol], uri: str, container: str | None = None
) -> list[types.SymbolInformation]:
    """For clients without hierarchical symbol support."""
    out = []
    for s in symbols:
        out.append(
            types.SymbolInformation(
                name=s.name,
                kind=s.kind,
                location=types.Location(uri=uri, range=s.range),
                container_name=container,
            )  # fmt: skip
        )
        out.extend(flatten(s.children or [], uri, s.name))
    return out
