"""textDocument/documentSymbol: named definitions (`v name =`, `m name =`, ...) and `o` objects,
nested by `o` (an object holds what is defined between `o name` and its closing `o`)."""

from __future__ import annotations

from lsprotocol import types

from mgfe_lsp.entities import ENTITIES
from mgfe_lsp.server.documents import Analysis

_KIND = {
    "vertex": types.SymbolKind.Variable,
    "material": types.SymbolKind.Class,
    "colour": types.SymbolKind.Constant,
    "cam": types.SymbolKind.Event,
}


def document_symbols(analysis: Analysis, path: str) -> list[types.DocumentSymbol] | None:
    parse = analysis.parse(path)
    if parse is None:
        return None
    top: list[types.DocumentSymbol] = []
    # Open objects: (symbol, start offset of its `o` line, name word span).
    stack: list[tuple[types.DocumentSymbol, int, tuple[int, int]]] = []

    def add(sym: types.DocumentSymbol) -> None:
        (stack[-1][0].children if stack else top).append(sym)

    def close(end: int) -> None:
        sym, start, name = stack.pop()
        sym.range = analysis.range(path, start, end)

    for node in parse.entities():
        words = node.words
        kw = words[0]
        if kw == "o":
            if len(words) >= 2:
                w = node.word_spans()[1]
                rng = analysis.range(path, w.start, w.end)
                sym = types.DocumentSymbol(
                    name=words[1], kind=types.SymbolKind.Namespace, range=rng,
                    selection_range=rng, detail="object", children=[],
                )  # fmt: skip
                add(sym)
                stack.append((sym, node.start, (w.start, w.end)))
            elif stack:
                close(node.content_end())
            continue
        entity = ENTITIES.get(kw)
        if entity is None or not entity.context or len(words) < 3 or words[2] != "=":
            continue
        w = node.word_spans()[1]
        add(
            types.DocumentSymbol(
                name=words[1],
                kind=_KIND.get(entity.context, types.SymbolKind.Object),
                range=analysis.range(path, node.start, node.content_end()),
                selection_range=analysis.range(path, w.start, w.end),
                detail=entity.context,
            )
        )
    while stack:  # objects left open run to the end of the file
        close(len(parse.text))
    return top


def flatten(
    symbols: list[types.DocumentSymbol], uri: str, container: str | None = None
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
