"""Scope-correct names: every reference resolved to the definition in force where it is read.

MGF names are dynamic: `m a =` replaces any earlier `a` from that point on, for every later
entity in execution order, and included files run in place (their definitions stay after the
`i` returns). A map "name -> last definition" is therefore wrong wherever a scene reuses a name
(vertex names reused, materials redefined, a library included after a file's own definition).

`build` walks a checked component once, in the checker's order (roots first, includes followed
in place, each array body once, as the checker does), and records for every name word which
definition it reads. Each entity gets a sequence number in that order, so "names in scope at
the cursor" is the set of definitions with a smaller number. A file included again is not
walked again: the definitions its first walk made are applied as one update (definitions do
not depend on the state they are made in), which keeps dense include graphs linear.

The index needs only the parses of the component (no values, no geometry), and reads words,
roles and spans through the public syntax API. It is built per check result and cached.
"""

from __future__ import annotations

import bisect
import threading
from collections import OrderedDict
from dataclasses import dataclass
from typing import TYPE_CHECKING

from mgfe_lsp.entities import ENTITIES, is_name
from mgfe_lsp.semantics.checker import SPACES, CheckResult
from mgfe_lsp.server import query
from mgfe_lsp.server.query import arg_slot, slot_space
from mgfe_lsp.syntax.tree import Kind, Node, ParseResult
from mgfe_lsp.util import gc_paused
from mgfe_lsp.workspace.includes import is_absolute, resolve

if TYPE_CHECKING:
    from mgfe_lsp.server.documents import Analysis

OBJECT = "object"
#: Spaces a reference can name (the named contexts and objects).
NAME_SPACES = frozenset(SPACES.values()) | {OBJECT}
#: File visits per root (a dense include graph has exponentially many paths).
MAX_VISITS = 2_000


class Site:
    """One definition: `space name` defined by word `word` of `node` in `path`."""

    __slots__ = ("space", "name", "path", "node", "word", "seq", "refs", "also")

    def __init__(self, space: str, name: str, path: str, node: Node, word: int, seq: int) -> None:
        self.space, self.name, self.path, self.node, self.word = space, name, path, node, word
        self.seq = seq
        #: References that read this definition, as `NameIndex.ref` codes (plain integers:
        #: the cyclic collector never scans them, which matters with 10^5 of them).
        self.refs: list[int] = []
        #: Further `o name` lines of the same object (an object may be opened many times).
        self.also: list[int] | None = None

    @property
    def span(self) -> tuple[int, int]:
        w = self.node.word_spans()[self.word]
        return w.start, w.end


@dataclass(slots=True)
class Occurrence:
    """A name word under a cursor and the definition it means."""

    site: Site
    path: str
    node: Node
    word: int
    is_def: bool

    @property
    def span(self) -> tuple[int, int]:
        w = self.node.word_spans()[self.word]
        return w.start, w.end

    @property
    def name(self) -> str:
        return self.node.words[self.word]


#: Bits of a word index in a reference code (an entity line has fewer than 65536 words).
_WORD_BITS = 16
_WORD_MASK = (1 << _WORD_BITS) - 1


class NameIndex:
    def __init__(self) -> None:
        self.sites: list[Site] = []
        #: Entity nodes that hold a name, and the file of each (reference codes index them).
        self.nodes: list[Node] = []
        self.node_paths: list[str] = []
        #: path -> id(node) -> occurrence code(s): `(site << 17) | (word << 1) | is_def`. Keyed
        #: by identity, not offset: an edit moves later nodes in place (their offsets change),
        #: and a line the edit re-read is a new node the index does not know (no answer, rather
        #: than the answer for whatever line now sits at the old offset). The index keeps every
        #: node it names alive (through the check's parses), so no id is reused meanwhile.
        self.occ: dict[str, dict[int, int | list[int]]] = {}
        #: path -> (entity start offsets, their sequence numbers), in walk order.
        #: id(node) -> sequence number, for every entity line that names something.
        self.node_seq: dict[int, int] = {}
        #: space -> site indices in sequence order.
        self.by_space: dict[str, list[int]] = {}

    # ---------------------------------------------------------------- queries
    def at(self, path: str, node: Node, word: int) -> Occurrence | None:
        hit = self.occ.get(path, {}).get(id(node))
        for code in (hit,) if isinstance(hit, int) else hit or ():
            if (code >> 1) & _WORD_MASK == word:
                site = self.sites[code >> (_WORD_BITS + 1)]
                return Occurrence(site, path, node, word, bool(code & 1))
        return None

    def ref(self, code: int) -> tuple[str, Node, int]:
        """(path, node, word index) of a reference code."""
        i = code >> _WORD_BITS
        return self.node_paths[i], self.nodes[i], code & _WORD_MASK

    def refs_of(self, site: Site) -> list[tuple[str, Node, int]]:
        return [self.ref(c) for c in site.refs]

    def seq_before(self, parse: ParseResult, offset: int) -> int | None:
        """The sequence number of the point just before the line at `offset` (None: nothing
        before it is known), found from the nearest line above that the index knows."""
        nodes, seq_of = parse.nodes, self.node_seq
        i = bisect.bisect_right(nodes, offset, key=_start) - 1
        node = nodes[i] if i >= 0 else None
        if node is not None and node.start == offset:
            i -= 1  # the line itself does not count
        for k in range(i, max(-1, i - 20_000), -1):
            seq = seq_of.get(id(nodes[k]))
            if seq is not None:
                return seq + 1
        return 0 if i < 20_000 else None

    def seq_of(self, node: Node) -> int:
        return self.node_seq.get(id(node), -1)

    def in_scope(self, space: str, parse: ParseResult, offset: int, limit: int = 500,
                 prefix: str = "") -> list[Site]:  # fmt: skip
        """Definitions in force at the line at `offset`, the most recent first, one per name
        (of the names that start with `prefix`)."""
        seq = self.seq_before(parse, offset)
        if seq is None:
            return []
        order = self.by_space.get(space, [])
        lo, hi = 0, len(order)
        while lo < hi:  # bisect on the sites' sequence numbers (in order by construction)
            mid = (lo + hi) // 2
            if self.sites[order[mid]].seq < seq:
                lo = mid + 1
            else:
                hi = mid
        end = lo
        out: list[Site] = []
        seen: set[str] = set()
        for i in range(end - 1, -1, -1):
            s = self.sites[order[i]]
            if s.name not in seen:
                seen.add(s.name)
                if not s.name.startswith(prefix):
                    continue
                out.append(s)
                if len(out) >= limit:
                    break
        return out

    def occurrences(self, site: Site) -> list[tuple[str, Node, int, bool]]:
        """The definition and every use of it: (path, node, word, is_def)."""
        out = [(site.path, site.node, site.word, True)]
        out.extend((*self.ref(c), True) for c in site.also or ())
        out.extend((*self.ref(c), False) for c in site.refs)
        return out

    def sites_named(self, space: str, name: str) -> list[Site]:
        return [self.sites[i] for i in self.by_space.get(space, ()) if self.sites[i].name == name]


class _Walker:
    def __init__(self, parses: dict[str, ParseResult]) -> None:
        self.parses = parses
        self.ix = NameIndex()
        #: space -> name -> the site in force.
        self.state: dict[str, dict[str, int]] = {}
        #: The occurrences of the file being walked (id(node) -> codes).
        self.occ: dict[int, int | list[int]] = {}
        #: Every definition made, in order (site indices): a file's share is its delta.
        self.log: list[int] = []
        self.deltas: dict[str, list[int]] = {}
        self.stack: list[str] = []
        self.seq = 0
        self.focus = "curve"
        self.visits = 0
        self.walked: set[str] = set()
        self._node: Node | None = None
        self._node_id = 0
        #: The node being walked and its words (a node splits its text on every `words`).
        self.cur_node: Node | None = None
        self.cur_words: tuple[str, ...] = ()

    # ------------------------------------------------------------------ recording
    def node_id(self, path: str, node: Node) -> int:
        if node is not self._node:
            ix = self.ix
            self._node, self._node_id = node, len(ix.nodes)
            ix.nodes.append(node)
            ix.node_paths.append(path)
        return self._node_id

    def _words(self, node: Node) -> tuple[str, ...]:
        return self.cur_words if node is self.cur_node else node.words

    def define(self, space: str, path: str, node: Node, word: int) -> None:
        name = self._words(node)[word]
        ix = self.ix
        table = self.state.get(space)
        if table is None:
            table = self.state[space] = {}
        if space == OBJECT:
            prev = table.get(name)
            if prev is not None:  # objects are opened again, never redefined
                site = ix.sites[prev]
                if site.also is None:
                    site.also = []
                site.also.append((self.node_id(path, node) << _WORD_BITS) | word)
                self._occ(node, word, prev, 1)
                return
        si = len(ix.sites)
        ix.sites.append(Site(space, name, path, node, word, self.seq))
        order = ix.by_space.get(space)
        if order is None:
            order = ix.by_space[space] = []
        order.append(si)
        self._occ(node, word, si, 1)
        table[name] = si
        self.log.append(si)

    def ref(self, space: str, path: str, node: Node, word: int) -> None:
        table = self.state.get(space)
        si = table.get(self._words(node)[word]) if table is not None else None
        if si is None:
            return
        self.ix.sites[si].refs.append((self.node_id(path, node) << _WORD_BITS) | word)
        self._occ(node, word, si, 0)

    def _occ(self, node: Node, word: int, si: int, is_def: int) -> None:
        code = (((si << _WORD_BITS) | word) << 1) | is_def
        key = id(node)
        hit = self.occ.get(key)
        if hit is None:
            self.occ[key] = code
        elif isinstance(hit, int):
            self.occ[key] = [hit, code]
        else:
            hit.append(code)

    def apply(self, delta: list[int]) -> None:
        sites, state = self.ix.sites, self.state
        for si in delta:
            s = sites[si]
            state.setdefault(s.space, {})[s.name] = si
        self.log.extend(delta)

    # ------------------------------------------------------------------ walking
    def walk(self, path: str) -> None:
        parse = self.parses.get(path)
        if parse is None or path in self.stack:
            return
        self.visits += 1
        delta = self.deltas.get(path)
        if delta is not None:  # included again: its definitions take effect again
            self.apply(delta)
            return
        if self.visits > MAX_VISITS:
            return
        self.stack.append(path)
        self.walked.add(path)
        first_log = len(self.log)
        outer_occ = self.occ
        self.occ = self.ix.occ.setdefault(path, {})
        seq_of = self.ix.node_seq
        entity, error = Kind.ENTITY, Kind.ERROR
        silent, special, plans = _SILENT, _SPECIAL, _PLANS
        state, sites, occ = self.state, self.ix.sites, self.occ
        for node in parse.nodes:
            kind = node.kind
            if kind is entity:
                roles = node.roles  # the keyword first: no need to split the line's words
                if (roles[0] if roles else node.words[0]) in silent:
                    continue  # `p`, `rd`, ...: no names (most lines of a scene)
                words = node.words  # computed from the text on each access: once here
                self.cur_node, self.cur_words = node, words
                seq_of[id(node)] = self.seq
                self.seq += 1
                kw = words[0]
                n = len(words)
                if n == 3 and words[2] == "=" and kw in SPACES:
                    if kw in ("curve", "pcurve"):
                        self.focus = kw  # which points `cvs` names
                    self.define(SPACES[kw], path, node, 1)  # `v name =`: the common case
                elif kw in special:
                    self.entity(path, node)
                else:  # faces and other geometry: references only, inlined (most lines)
                    plan = plans.get((kw, n))
                    if plan is None:
                        plan = _plan(kw, n)
                    codes: list[int] = []
                    nid = 0
                    for i, sp in plan:
                        table = state.get(sp)
                        si = table.get(words[i]) if table is not None else None
                        if si is not None:
                            if not codes:
                                nid = self.node_id(path, node)
                            sites[si].refs.append((nid << _WORD_BITS) | i)
                            codes.append(((si << _WORD_BITS) | i) << 1)
                    if codes:
                        occ[id(node)] = codes[0] if len(codes) == 1 else codes
            elif kind is error:
                self.recover(path, node)
        self.stack.pop()
        self.occ = outer_occ
        self.deltas[path] = self.log[first_log:]

    def recover(self, path: str, node: Node) -> None:
        """A broken `v name = ...` still defines `name`, as in the checker."""
        words = node.words
        self.cur_node, self.cur_words = node, words
        if len(words) >= 3 and words[2] == "=" and words[0] in SPACES and is_name(words[1]):
            self.define(SPACES[words[0]], path, node, 1)

    def entity(self, path: str, node: Node) -> None:
        words = self._words(node)
        kw = words[0]
        n = len(words)
        space = SPACES.get(kw)
        if space is not None:
            self.context(space, path, node, words)
            return
        if kw == "i":
            if n >= 2 and not is_absolute(words[1]):
                target = resolve(path, words[1])
                self.walk(target)
            return
        if kw == "o":
            if n >= 2:
                self.define(OBJECT, path, node, 1)
            return
        if kw == "cvs":
            want = "pv" if self.focus == "pcurve" else "cv"
            for i in range(1, n):
                self.ref(want, path, node, i)
            return
        if kw == "channel":
            if n >= 2:
                self.ref(OBJECT, path, node, 1)
            roles = node.roles
            first = 3
            if n > 4 and len(roles) > 4 and roles[4] == "COORD":
                self.ref("curve", path, node, 3)
                first = 5
            for i in range(first, n):
                if words[i] not in ("[X]", "[Y]", "[Z]"):
                    self.ref("pcurve", path, node, i)
            return
        for i, sp in _plan(kw, n):
            self.ref(sp, path, node, i)

    def context(self, space: str, path: str, node: Node, words: tuple[str, ...]) -> None:
        n = len(words)
        if space in ("curve", "pcurve"):
            self.focus = space
        roles = node.roles
        if space in ("cv", "pv"):
            if n > 1 and len(roles) > 1 and roles[1] == "NUMBER":
                return  # `cv x y z w`: the current point's values
            if n > 4:
                self.define(space, path, node, 1)  # `cv id = x y z w`
                return
        elif space == "texture":
            if n == 4 and len(roles) > 2 and roles[2] == "NUMBER":
                return  # `texture file sx sy`
            if n == 6:
                self.define(space, path, node, 1)
                return
        if n == 2:
            self.ref(space, path, node, 1)
        elif n >= 3 and words[2] == "=":
            if n == 4:
                self.ref(space, path, node, 3)  # the template, read before the new definition
            self.define(space, path, node, 1)


def _start(node: Node) -> int:
    return node.start


_PLANS: dict[tuple[str, int], tuple[tuple[int, str], ...]] = {}
#: Keywords with their own handling in `_Walker.entity` (the rest only reference names).
_SPECIAL = frozenset({*SPACES, "i", "o", "cvs", "channel"})
#: Keywords whose lines never name anything (fields like `p`, `rd`, `cxy`).
_SILENT = frozenset(
    kw
    for kw, e in ENTITIES.items()
    if kw not in SPACES
    and kw not in ("i", "o", "cvs", "channel")
    and not any(a.kind.startswith("ref:") or a.kind == "pair" for f in e.forms for a in f)
)


def _plan(keyword: str, n: int) -> tuple[tuple[int, str], ...]:
    """(word index, space) of each name reference on an entity line of `n` words."""
    key = (keyword, n)
    plan = _PLANS.get(key)
    if plan is None:
        entity = ENTITIES.get(keyword)
        out: list[tuple[int, str]] = []
        if entity is not None and entity.context is None:
            for i in range(n - 1):
                space = slot_space(entity, arg_slot(entity, n - 1, i), i)
                if space in NAME_SPACES:
                    out.append((i + 1, space))
        plan = _PLANS[key] = tuple(out)
    return plan


def build(result: CheckResult) -> NameIndex:
    """The names index of one checked component."""
    w = _Walker(result.parses)
    with gc_paused():  # many small long-lived objects: a collection would only cost time
        for root in [*result.roots, *sorted(result.parses)]:
            if root in w.walked:
                continue
            # Each root runs afresh; a file an earlier root walked is applied, not walked again.
            w.state, w.visits, w.focus = {}, 0, "curve"
            w.walk(root)
    return w.ix


_CACHE: OrderedDict[int, tuple[CheckResult, NameIndex]] = OrderedDict()
#: path -> the newest index built for a check that holds the file (see `usable`).
_LAST: dict[str, NameIndex] = {}
_LOCK = threading.Lock()
_BUILD_LOCK = threading.Lock()


def cached(result: CheckResult) -> NameIndex | None:
    with _LOCK:
        hit = _CACHE.get(id(result))
        return hit[1] if hit is not None and hit[0] is result else None


def usable(result: CheckResult, path: str) -> NameIndex | None:
    """The index of `result` if built, else the newest one built for `path` (None: none yet).

    An older index still answers for every line an edit did not touch: it names nodes by
    identity, and an edit keeps unchanged lines' nodes (moved in place). What the edit itself
    changed is seen once the new index is built (in the names thread, about 0.2 s for a
    60k-line scene); until then a use reads what it read before the edit.
    """
    with _LOCK:
        hit = _CACHE.get(id(result))
        if hit is not None and hit[0] is result:
            return hit[1]
        return _LAST.get(path)


def index_for(result: CheckResult) -> NameIndex:
    """The cached index of a check result (built once per result; a few are kept)."""
    key = id(result)
    with _LOCK:
        hit = _CACHE.get(key)
        if hit is not None and hit[0] is result:
            _CACHE.move_to_end(key)
            return hit[1]
    with _BUILD_LOCK:  # one build at a time: a second caller waits for the first's result
        with _LOCK:
            hit = _CACHE.get(key)
            if hit is not None and hit[0] is result:
                return hit[1]
        ix = build(result)
        with _LOCK:
            _CACHE[key] = (result, ix)
            for p in result.parses:
                _LAST[p] = ix
            while len(_CACHE) > 8:
                _CACHE.popitem(last=False)
        return ix


def covers(ix: NameIndex, parse: ParseResult | None) -> bool:
    """Does `ix` know this parse's nodes (it was built from this parse, or from one an edit
    turned into it)? False for a document parsed afresh (opened, or replaced as a whole)."""
    if parse is None:
        return False
    seen = 0
    for node in parse.nodes:
        if node.kind is Kind.ENTITY:
            if id(node) in ix.node_seq:
                return True
            seen += 1
            if seen > 200:
                break
    return not any(n.kind is Kind.ENTITY for n in parse.nodes[:1000])  # nothing to know


def query_parse(analysis: Analysis, path: str) -> ParseResult | None:
    """The parse to look names up in: the checked one while the document still reads the
    same (a document opened after its file was checked from disk has new nodes with the same
    text), else the live one (an edit keeps unchanged lines' nodes, moved in place)."""
    live = analysis.parse(path)
    result = analysis.check_for(path)
    checked = result.parses.get(path) if result is not None else None
    if checked is not None and live is not None and checked is not live:
        if len(checked.text) == len(live.text) and checked.text == live.text:
            return checked
    return live


def best(analysis: Analysis, result: CheckResult, path: str) -> NameIndex:
    """`usable` if it knows the document's nodes, else the check's own (built now if need be)."""
    ix = usable(result, path)
    if ix is None or (ix is not cached(result) and not covers(ix, query_parse(analysis, path))):
        ix = index_for(result)
    return ix


def occurrence_at(
    analysis: Analysis, path: str, offset: int
) -> tuple[NameIndex, Occurrence] | None:
    """The name word at `offset` of `path` and what it means, if it is one."""
    result = analysis.check_for(path)
    parse = query_parse(analysis, path)
    if result is None or parse is None:
        return None
    cur = query.at(parse, offset)
    if cur.node is None or cur.word is None or cur.index <= 0:
        return None
    ix = best(analysis, result, path)
    occ = ix.at(path, cur.node, cur.index)
    if occ is None:
        return None
    if ix is not cached(result):  # an older index: its definition must still be in the text
        site = occ.site
        site_parse = query_parse(analysis, site.path)
        if site_parse is None or site_parse.node_at(site.node.start) is not site.node:
            return None
    return ix, occ
