"""textDocument/inlayHint: argument names before the numbers of geometric entities
(`sph v1 radius: 0.5`), the number of instances an `xf -a` array makes (arrays around it
included), and, on demand (the `worldPositions` setting), the world position of each vertex a
surface reads, through the `xf` blocks of this file (first array instance; an includer's own
transform is not applied)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from lsprotocol import types

from mgfe_lsp.entities import ENTITIES, is_int, is_number
from mgfe_lsp.semantics.transforms import parse_xform
from mgfe_lsp.server import names
from mgfe_lsp.server.documents import Analysis
from mgfe_lsp.server.query import arg_slot
from mgfe_lsp.syntax.tree import Kind, Node, ParseResult


@dataclass
class InlaySettings:
    argument_names: bool = True
    array_counts: bool = True
    world_positions: bool = False

    def update(self, raw: object) -> None:
        if isinstance(raw, dict):
            for key, attr in (("argumentNames", "argument_names"), ("arrayCounts", "array_counts"),
                              ("worldPositions", "world_positions")):  # fmt: skip
                if isinstance(raw.get(key), bool):
                    setattr(self, attr, raw[key])


def array_count(words: tuple[str, ...]) -> int:
    """Instances of one `xf` line: the product of its `-a N` counts (mgflib's atoi: <1 is 1)."""
    total = 1
    for i, w in enumerate(words[:-1]):
        if w == "-a" and is_int(words[i + 1]):
            total *= max(1, int(words[i + 1]))
    return total


def _vertex_point(parse: ParseResult, site: names.Site) -> tuple[float, float, float] | None:
    """The `p x y z` right under a vertex definition (or its template's, if none)."""
    node: Node | None = site.node
    for _ in range(3):
        node = parse.node_at(node.end) if node is not None else None
        if node is None or node.kind is not Kind.ENTITY:
            if node is not None and node.kind in (Kind.BLANK, Kind.COMMENT):
                continue
            return None
        if node.words[0] == "p" and len(node.words) == 4 and all(map(is_number, node.words[1:])):
            x, y, z = (float(w) for w in node.words[1:])
            return x, y, z
        if node.words[0] != "n":
            return None
    return None


def inlay_hints(
    analysis: Analysis, path: str, rng: types.Range, settings: InlaySettings
) -> list[types.InlayHint] | None:
    parse = analysis.parse(path)
    if parse is None:
        return None
    first, last = rng.start.line, rng.end.line
    out: list[types.InlayHint] = []
    world: list[np.ndarray] = [np.eye(4)]  # first-instance matrix of each open xf
    counts: list[int] = [1]
    result = analysis.check_for(path)
    index = None
    if settings.world_positions and result is not None:
        index = names.best(analysis, result, path)

    def hint(offset: int, label: str, kind: types.InlayHintKind | None, left: bool) -> None:
        out.append(types.InlayHint(position=analysis.range(path, offset, offset).start,
                                   label=label, kind=kind, padding_left=left,
                                   padding_right=not left))  # fmt: skip

    for node in parse.entities():
        if node.line > last:
            break
        words = node.words
        kw = words[0]
        visible = node.line + node.nlines - 1 >= first
        if kw == "xf":
            if len(words) == 1:
                if len(world) > 1:
                    world.pop()
                    counts.pop()
                continue
            n = array_count(words) * counts[-1]
            counts.append(n)
            xf = parse_xform(words[1:], node.roles[1:], 1) if settings.world_positions else None
            world.append(world[-1] @ xf.instances[0][0] if xf and xf.instances else world[-1])
            if visible and settings.array_counts and "-a" in words:
                hint(node.content_end(), f"× {n} instance{'s' if n != 1 else ''}", None, True)
            continue
        if not visible:
            continue
        entity = ENTITIES.get(kw)
        if entity is None or not entity.geometry:
            continue
        spans = node.word_spans()
        nargs = len(words) - 1
        for i in range(1, len(words)):
            arg = arg_slot(entity, nargs, i - 1)
            if arg is None:
                continue
            if arg.kind == "number" and settings.argument_names:
                hint(spans[i].start, f"{arg.name}:", types.InlayHintKind.Parameter, False)
            elif arg.kind == "ref:vertex" and index is not None and len(world) > 1:
                occ = index.at(path, node, i)
                site_parse = analysis.parse(occ.site.path) if occ else None
                point = _vertex_point(site_parse, occ.site) if occ and site_parse else None
                if point is not None:
                    x, y, z, _ = world[-1] @ np.array([*point, 1.0])
                    hint(spans[i].end, f"({x:g}, {y:g}, {z:g})", types.InlayHintKind.Type, True)
    return out
