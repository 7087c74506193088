"""textDocument/semanticTokens: full, delta and range.

Keywords, names by what they name (a vertex is a variable, a material or colour a type, an
object a namespace; a definition carries the `declaration` modifier), file names as strings,
numbers, `=` and transform flags, comments. Names are classified from the entity table's
argument slots, so a token needs no check result; positions come straight from the parse (a
word never spans lines), converted to the negotiated encoding only on non-ASCII lines.
"""

from __future__ import annotations

import hashlib
from array import array
from collections import OrderedDict

from lsprotocol import types

from mgfe_lsp.entities import ENTITIES
from mgfe_lsp.server.documents import Analysis
from mgfe_lsp.server.links import path_word
from mgfe_lsp.server.query import arg_slot, slot_space
from mgfe_lsp.syntax.tree import Kind, Node, ParseResult

TYPES = ["keyword", "variable", "type", "namespace", "string", "number", "operator",
         "parameter", "comment", "enumMember"]  # fmt: skip
MODIFIERS = ["declaration"]
LEGEND = types.SemanticTokensLegend(token_types=TYPES, token_modifiers=MODIFIERS)
_T = {t: i for i, t in enumerate(TYPES)}
_DECL = 1
_SPACE_TYPE = {"vertex": _T["variable"], "object": _T["namespace"], "cv": _T["variable"],
               "pv": _T["variable"], "point": _T["variable"]}  # fmt: skip

#: Previous full results per document, for deltas: uri -> (result id, data).
_PREVIOUS: OrderedDict[str, tuple[str, list[int]]] = OrderedDict()


_TYPES_CACHE: dict[tuple[str, ...], tuple[tuple[int, int, int], ...]] = {}


def _word_types(node: Node) -> tuple[tuple[int, int, int], ...]:
    """(word index, token type, modifiers) for every word of an entity line.

    The grammar's roles say what each word is (a NUMBER, a VREF, a NAME, `=`, a flag), so the
    answer depends on the keyword and the roles only, and is cached per such shape (a scene has
    few: `p` with three numbers, `f` with four vertex names, ...)."""
    roles = node.roles
    key = (node.words[0], *roles[1:]) if roles else node.words[:1]
    hit = _TYPES_CACHE.get(key)
    if hit is not None:
        return hit
    words = node.words
    kw = words[0]
    entity = ENTITIES.get(kw)
    out = [(0, _T["keyword"], 0)]
    n = len(words)
    pw = path_word(node) if entity is not None else None
    defines = entity is not None and entity.context is not None and n >= 3 and words[2] == "="
    for i in range(1, n if entity is not None else 1):
        role = roles[i] if i < len(roles) else ""
        if i == pw:
            out.append((i, _T["string"], 0))
        elif role == "=":
            out.append((i, _T["operator"], 0))
        elif role in ("NUMBER", "INT"):
            out.append((i, _T["number"], 0))
        elif role.startswith("-"):
            out.append((i, _T["parameter"], 0))  # a transform flag (`-t`, `-a`, `-m`)
        else:
            assert entity is not None
            if entity.context is not None and i == 1:
                space, mods = entity.context, (_DECL if defines else 0)
            elif kw == "o":
                space, mods = "object", _DECL
            else:
                space = slot_space(entity, arg_slot(entity, n - 1, i - 1), i - 1)
                mods = 0
            if space:
                out.append((i, _SPACE_TYPE.get(space, _T["type"]), mods))
            else:
                out.append((i, _T["enumMember"], 0))  # an enum value (`type Isotropic`)
    result = tuple(out)
    if len(_TYPES_CACHE) < 4096 and roles:
        _TYPES_CACHE[key] = result
    return result


#: Token data of one ASCII line by its text: (first column, the first token's length, type
#: and modifiers, the other tokens as relative data, the last token's column). A scene repeats
#: few line shapes and keeps its line texts, so most lines are found here.
_LINE_CACHE: dict[str, tuple[int, tuple[int, int, int], list[int], int]] = {}
_LINE_CACHE_MAX = 250_000


def _line_tokens(
    node: Node, types_: tuple[tuple[int, int, int], ...]
) -> tuple[int, tuple[int, int, int], list[int], int] | None:
    text, words = node.text, node.words
    if not text.isascii():
        return None  # columns in the negotiated units: the general path
    at, cols = 0, []
    for w in range(len(words)):
        at = text.find(words[w], at)
        cols.append(at)
        at += len(words[w])
    (w0, t0, m0), rest = types_[0], types_[1:]
    tail: list[int] = []
    prev = cols[w0]
    for w, t, m in rest:
        tail += (0, cols[w] - prev, len(words[w]), t, m)
        prev = cols[w]
    hit = (cols[w0], (len(words[w0]), t0, m0), tail, prev)
    if len(_LINE_CACHE) >= _LINE_CACHE_MAX:
        _LINE_CACHE.clear()
    _LINE_CACHE[text] = hit
    return hit


def _encode(analysis: Analysis, path: str, parse: ParseResult, first: int, last: int) -> list[int]:
    """Relative-position token data for the nodes whose first line is in [first, last]."""
    index = analysis.line_index(path)
    starts = parse.line_starts
    text = parse.text
    data: list[int] = []
    prev_line = prev_col = 0
    shift = 1 if parse.bom and index.text.startswith("\ufeff") else 0

    def emit(line: int, start: int, end: int, ttype: int, mods: int) -> None:
        nonlocal prev_line, prev_col
        ls = starts[line]
        seg = text[ls:end]
        if seg.isascii() and not (shift and line == 0):
            col, length = start - ls, end - start
        else:  # the negotiated units (UTF-16 by default)
            a, b = index.position(start + shift), index.position(end + shift)
            col, length = a.character, b.character - a.character
        data.extend((line - prev_line, col - prev_col if line == prev_line else col, length,
                     ttype, mods))  # fmt: skip
        prev_line, prev_col = line, col

    node = parse.node_at(starts[min(first, len(starts) - 1)])
    i = parse.nodes.index(node) if node is not None else len(parse.nodes)
    nodes = parse.nodes
    while i < len(nodes):
        node = nodes[i]
        i += 1
        if node.line > last:
            break
        kind = node.kind
        if kind is Kind.COMMENT or kind is Kind.BLOCK_COMMENT:
            for k in range(node.nlines):  # one token per line: few clients take multi-line ones
                line = node.line + k
                s = max(starts[line], node.start)
                e = min(starts[line + 1] if line + 1 < len(starts) else len(text), node.end)
                while e > s and text[e - 1] in "\r\n":
                    e -= 1
                if e > s:
                    emit(line, s, e, _T["comment"], 0)
        elif kind is Kind.ENTITY or kind is Kind.ERROR:
            line = node.line
            if (kind is Kind.ENTITY and node.nlines == 1 and node.start == starts[line]
                    and not (shift and line == 0)):  # fmt: skip
                hit = _LINE_CACHE.get(node.text)
                if hit is None:
                    hit = _line_tokens(node, _word_types(node))
                if hit is not None:
                    col0, head, tail, last_col = hit
                    if line == prev_line:
                        data += (0, col0 - prev_col, *head)
                    else:
                        data += (line - prev_line, col0, *head)
                    data += tail
                    prev_line, prev_col = line, last_col
                    continue
            types_ = _word_types(node) if kind is Kind.ENTITY else ((0, _T["keyword"], 0),)
            spans = node.word_spans()
            for w, ttype, mods in types_:
                line, _ = parse.position(spans[w].start)
                emit(line, spans[w].start, spans[w].end, ttype, mods)
    return data


def _result_id(data: list[int]) -> str:
    return hashlib.blake2b(array("I", data).tobytes(), digest_size=8).hexdigest()


def full(analysis: Analysis, path: str, uri: str) -> types.SemanticTokens | None:
    parse = analysis.parse(path)
    if parse is None:
        return None
    data = _encode(analysis, path, parse, 0, len(parse.line_starts))
    rid = _result_id(data)
    _PREVIOUS[uri] = (rid, data)
    _PREVIOUS.move_to_end(uri)
    while len(_PREVIOUS) > 32:
        _PREVIOUS.popitem(last=False)
    return types.SemanticTokens(data=data, result_id=rid)


def delta(
    analysis: Analysis, path: str, uri: str, previous: str
) -> types.SemanticTokens | types.SemanticTokensDelta | None:
    old = _PREVIOUS.get(uri)
    new = full(analysis, path, uri)
    if new is None or old is None or old[0] != previous:
        return new  # unknown previous result: the whole set
    a, b = old[1], new.data
    lo = 0
    while lo < len(a) and lo < len(b) and a[lo] == b[lo]:
        lo += 1
    hi = 0
    while hi < len(a) - lo and hi < len(b) - lo and a[-1 - hi] == b[-1 - hi]:
        hi += 1
    edits = []
    if lo < len(a) - hi or lo < len(b) - hi:
        edits.append(types.SemanticTokensEdit(start=lo, delete_count=len(a) - hi - lo,
                                              data=b[lo : len(b) - hi]))  # fmt: skip
    return types.SemanticTokensDelta(edits=edits, result_id=new.result_id)


def in_range(analysis: Analysis, path: str, rng: types.Range) -> types.SemanticTokens | None:
    parse = analysis.parse(path)
    if parse is None:
        return None
    return types.SemanticTokens(data=_encode(analysis, path, parse, rng.start.line, rng.end.line))
