"""Flatten MGFE (and MGF with includes) into one plain MGF 2.0 text that Radiance can read.

`flatten(result)` walks each root file of a checked scene entity by entity, as the checker
did, and writes:

* includes expanded in place (`i file xf...` becomes `xf ...`, the file, `xf`); `ies` paths
  rewritten relative to the root file's folder, where the output is meant to be written;
* MGF 2.0 entities unchanged, except for the MGFE solids: a closed `cyl`/`cone` (in an
  `.mgfe` file) is followed by a disc `ring` on each end with a non-zero radius, centred on
  a generated vertex whose normal points out of the solid (into it for negative radii);
  a `rectprism` becomes its six `f` faces, outward;
* MGFE-only entities dropped (participating media and phase functions, `fullspace`,
  cameras, animation curves and channels, textures), each kind listed once in the warnings;
  block comments become `#` comments.

The resolved vertex positions come from the checker's `Primitive` records (matched by file
and offset), so the generated caps sit exactly where the checker put the ends. Generated
vertex names are fresh (`fl1`, `fl2`, ... skipping every name the scene defines) and never
start with `_` (mgflib's own). Arrays (`xf -a`) are kept: mgflib expands them itself.
"""

from __future__ import annotations

import math
import os
from collections import Counter
from collections.abc import Iterable, Sequence
from pathlib import PurePosixPath

from mgfe_lsp.entities import ENTITIES
from mgfe_lsp.semantics.checker import CheckResult, check_files
from mgfe_lsp.semantics.scene import Primitive
from mgfe_lsp.syntax.tree import Kind, Node, ParseResult
from mgfe_lsp.workspace.includes import resolve
from mgfe_lsp.workspace.loader import Loader, norm

#: Outward faces of the box between lo and hi: corner index bits are (x, y, z), 1 = hi.
#: Each quad is counter-clockwise seen from outside (right-hand normal outward).
BOX_FACES = (
    (0, 4, 6, 2),  # x = lo, normal -x
    (1, 3, 7, 5),  # x = hi, normal +x
    (0, 1, 5, 4),  # y = lo, normal -y
    (2, 6, 7, 3),  # y = hi, normal +y
    (0, 2, 3, 1),  # z = lo, normal -z
    (4, 5, 7, 6),  # z = hi, normal +z
)


def _num(x: float) -> str:
    return f"{x + 0.0:.17g}"  # + 0.0 turns -0 into 0


class _Writer:
    def __init__(self, result: CheckResult, warnings: list[str]) -> None:
        self.result = result
        self.warnings = warnings
        self.dropped: Counter[str] = Counter()
        self.lines: list[str] = []
        self.used = set(result.definitions.get("vertex", {}))
        self.counter = 0
        self.current_vertex: str | None = None
        self.root_dir = ""
        # The first primitive of each entity (array instances share local coordinates).
        self.prims: dict[tuple[str, int], Primitive] = {}
        for p in result.primitives:
            self.prims.setdefault((p.path, p.start), p)

    def fresh(self) -> str:
        while True:
            self.counter += 1
            name = f"fl{self.counter}"
            if name not in self.used:
                self.used.add(name)
                return name

    def vertex(self, point: Sequence[float], normal: Sequence[float] | None = None) -> str:
        name = self.fresh()
        self.lines.append(f"v {name} =")
        self.lines.append("\tp " + " ".join(_num(c) for c in point))
        if normal is not None:
            self.lines.append("\tn " + " ".join(_num(c) for c in normal))
        return name

    def restore_vertex(self) -> None:
        """Generated `v` lines change the current vertex; later `p`/`n` lines edit it."""
        self.lines.append(f"v {self.current_vertex}" if self.current_vertex else "v")

    def file(self, path: str, stack: tuple[str, ...]) -> None:
        parse = self.result.parses.get(path)
        if parse is None:
            self.warnings.append(f"{path}: not read; left out")
            return
        for node in parse.nodes:
            self.node(parse, node, stack + (path,))

    def node(self, parse: ParseResult, node: Node, stack: tuple[str, ...]) -> None:
        if node.kind is Kind.BLANK:
            self.lines.append("")
            return
        if node.kind is Kind.COMMENT:
            self.lines.append(node.text.rstrip("\r\n").rstrip("\\"))
            return
        if node.kind is Kind.BLOCK_COMMENT:
            for line in node.text.splitlines():
                self.lines.append("# " + line.rstrip("\\"))
            self.dropped["block comment (as # lines)"] += 1
            return
        if node.kind is Kind.ERROR or not node.words:
            self.warnings.append(f"{parse.path}: a line that does not parse was left out")
            return
        words = node.words
        kw = words[0]
        entity = ENTITIES.get(kw)
        if kw == "i":
            self.include(parse, node, stack)
            return
        if kw == "rectprism":
            self.rectprism(parse, node)
            return
        if entity is None or entity.dialect == "mgfe":
            self.dropped[kw] += 1
            return
        if kw == "v":
            self.current_vertex = words[1] if len(words) > 1 else None
        if kw == "ies":
            words = (kw, self.relocate(parse.path, words[1]), *words[2:])
        indent = "\t" if entity.field_of else ""  # fields of a context (p, rd, cxy, ...)
        self.lines.append(indent + " ".join(words))
        if kw in ("cyl", "cone"):
            self.caps(parse, node)

    def relocate(self, from_file: str, word: str) -> str:
        target = os.path.join(os.path.dirname(from_file), word)
        return PurePosixPath(os.path.relpath(target, self.root_dir)).as_posix()

    def include(self, parse: ParseResult, node: Node, stack: tuple[str, ...]) -> None:
        words = node.words
        target = resolve(parse.path, words[1])
        if target in stack or target not in self.result.parses:
            self.warnings.append(f"{parse.path}: include `{words[1]}` not expanded")
            return
        if len(words) > 2:
            self.lines.append("xf " + " ".join(words[2:]))
        self.lines.append(f"# ---- begin {words[1]}")
        self.file(target, stack)
        self.lines.append(f"# ---- end {words[1]}")
        if len(words) > 2:
            self.lines.append("xf")

    def caps(self, parse: ParseResult, node: Node) -> None:
        prim = self.prims.get((parse.path, node.start))
        if prim is None or not prim.closed:
            return  # open (MGF) or rejected by the checker: written as it was
        a, b = (prim.vertices[0].point, prim.vertices[1].point)
        r1, r2 = prim.numbers[0], prim.numbers[-1]
        axis = [q - p for p, q in zip(a, b, strict=True)]
        length = math.sqrt(sum(c * c for c in axis))
        sign = 1.0 if (r1 > 0 or r2 > 0) else -1.0  # negative radii: normals point inward
        for centre, r, out in ((a, r1, -1.0), (b, r2, 1.0)):
            if r == 0:
                continue  # an apex needs no cap
            normal = [sign * out * c / length for c in axis]
            name = self.vertex(centre, normal)
            self.lines.append(f"ring {name} 0 {_num(abs(r))}")
        self.restore_vertex()

    def rectprism(self, parse: ParseResult, node: Node) -> None:
        prim = self.prims.get((parse.path, node.start))
        if prim is None:
            self.warnings.append(f"{parse.path}: a rectprism the checker rejected was left out")
            return
        lo, hi = prim.vertices[0].point, prim.vertices[1].point
        corners = [
            (hi[0] if i & 1 else lo[0], hi[1] if i & 2 else lo[1], hi[2] if i & 4 else lo[2])
            for i in range(8)
        ]
        names = [self.vertex(c) for c in corners]
        for quad in BOX_FACES:
            self.lines.append("f " + " ".join(names[i] for i in quad))
        self.restore_vertex()
        self.dropped["rectprism (as 6 faces)"] += 1


def flatten(
    source: CheckResult | ParseResult | Iterable[ParseResult],
    *,
    warnings: list[str] | None = None,
) -> str:
    """One MGF 2.0 text for the whole scene; what was dropped is appended to `warnings`.

    `source` is a `check_files` result, or parse results, which are checked here first (the
    vertex positions of the solids to convert come from the checker). Relative paths in the
    output (`ies`) are relative to the first root file's folder.
    """
    if isinstance(source, CheckResult):
        result = source
    else:
        parses = [source] if isinstance(source, ParseResult) else list(source)
        loader = Loader(overlays={norm(p.path): p.text for p in parses})
        result = check_files([p.path for p in parses], loader=loader)
    notes: list[str] = []
    w = _Writer(result, notes)
    w.root_dir = os.path.dirname(result.roots[0]) if result.roots else ""
    for root in result.roots:
        w.lines.append(f"# ==== {PurePosixPath(root).name}, flattened to MGF 2.0")
        w.file(root, ())
    for kw, n in sorted(w.dropped.items()):
        what = kw if " " in kw else f"MGFE `{kw}`"
        notes.append(f"{what}: {n} line(s) {'converted' if ' (' in kw else 'dropped'}")
    if warnings is not None:
        warnings.extend(notes)
    header = ["# Written by mgfe's flattener: plain MGF 2.0."]
    header += [f"# {n}" for n in notes]
    return "\n".join(header + w.lines) + "\n"
