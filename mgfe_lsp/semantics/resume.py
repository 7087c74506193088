"""Incremental checking: the checker resumed from checkpoints, stopped where the state converges.

The checker is a state machine over the root file's entities. A `Run` keeps checkpoints of the
whole checker state every `spacing` top-level entities, the diagnostics found so far at each,
and which included files each stretch between checkpoints read. After edits, `ResumableChecker`
restores the last checkpoint before the first change, walks on, and compares the state at each
later checkpoint (past every change) with the previous run's: once they are equal the rest of
the walk would repeat the previous run, so its diagnostics are reused (moved by the edits) and
its final state is restored for the end-of-scene checks (unused names, unclosed contexts,
channels).

Checkpoints are `Contexts.snapshot()`s (copy on write, compared in O(changed)). Nodes after
an edit are moved in place by the incremental parse, so definitions (which hold their node)
follow it; the few offsets the state holds directly (where an `o` opened, where a material
field was set, ...) are moved by `_Mover`, once per edit, in the checkpoints past the edit.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from operator import attrgetter
from typing import Any

from mgfe_lsp.diagnostics import Diagnostic, Edit, Fix, Related
from mgfe_lsp.semantics import checker as C
from mgfe_lsp.semantics import contexts as ctxs
from mgfe_lsp.semantics.loader import Loader
from mgfe_lsp.syntax.incremental import NodeEdit, TextEdit
from mgfe_lsp.syntax.tree import Kind, Node, ParseResult
from mgfe_lsp.util import gc_paused

_START = attrgetter("start")
#: Checkpoints per root file (about): more make a resume cheaper and a full check dearer.
CHECKPOINTS = 128
MIN_SPACING = 32
#: `cancel` is also polled every POLL_MASK + 1 entities walked (a stretch between
#: checkpoints takes milliseconds).
POLL_MASK = 31
#: A checkpoint whose restore copies n records comes at least n / COST_RATIO entities after
#: the last one (a restore copies the tables; a snapshot itself is copy on write).
COST_RATIO = 64
#: At most this many changed vertices are carried over a reused stretch (see `Checkpoint.patch`).
MAX_PATCH = 64

#: Positions in `Contexts.spaces()` of the spaces whose records hold offsets (material, phf,
#: cam, curve: where each field was set).
_LOCATED_SPACES = (2, 3, 5, 6)


def _moved(w: tuple[str, int, int], path: str, e: TextEdit) -> tuple[str, int, int]:
    if w[0] != path or w[2] < e.start:
        return w
    return (w[0], e.map(w[1]), e.map(w[2]))


class _Mover:
    """Moves the offsets a previous run's checkpoints hold through one edit, in place.

    Checkpoints share records (copy on write), so each record is moved once; records written
    before the edit hold only offsets before it and are left alone.
    """

    def __init__(self, path: str, edit: TextEdit) -> None:
        self.path, self.edit = path, edit
        self.seen: set[int] = set()

    def _first(self, x: object) -> bool:
        k = id(x)
        if k in self.seen:
            return False
        self.seen.add(k)
        return True

    def value(self, v: Any) -> None:
        if v is None or not self._first(v):
            return
        p, e = self.path, self.edit
        where = getattr(v, "where", None)
        if where:
            for k, w in where.items():
                where[k] = _moved(w, p, e)
        params = getattr(v, "params", None)
        if params:
            for k, (x, *w) in params.items():
                params[k] = (x, *_moved((w[0], w[1], w[2]), p, e))
        tw = getattr(v, "type_where", None)
        if tw:
            v.type_where = _moved(tw, p, e)

    def table(self, t: Any, values: bool) -> None:
        """One link of a frozen table: the writes of one stretch."""
        if t is None or not self._first(t):
            return
        t._full = None
        delta = t.delta
        for k, v in delta.items():
            if values:
                self.value(getattr(v, "value", v))
            elif type(v) is tuple:
                delta[k] = _moved(v, self.path, self.edit)

    def snapshot(self, s: ctxs.Snapshot) -> None:
        p, e = self.path, self.edit
        for fr in s.frames:
            if self._first(fr) and fr.path == p and fr.end >= e.start:
                fr.start, fr.end = e.map(fr.start), e.map(fr.end)
        for ch in s.channels:
            if self._first(ch):
                if ch.path == p and ch.end >= e.start:
                    ch.start, ch.end = e.map(ch.start), e.map(ch.end)
                ch.chain = tuple((q, e.map(o) if q == p else o) for q, o in ch.chain)
        self.table(s.objects, False)
        self.table(s.cameras, True)
        for k in _LOCATED_SPACES:
            ns = s.spaces[k]
            self.table(ns.defs, True)
            self.value(ns.value)
            sh = ns.shadowed
            while sh is not None and self._first(sh):
                self.value(sh.definition.value)
                sh = sh.rest


@dataclass
class Checkpoint:
    #: Index into the root's nodes of the first node after the checkpoint.
    index: int
    state: ctxs.Snapshot
    #: Diagnostics found before it (the run's list, root syntax diagnostics excluded).
    found: int
    #: Files other than the root that the stretch *before* this checkpoint read.
    files: frozenset[str]
    #: Files parsed before it, in order (the checker's `parses`).
    parses: tuple[str, ...]
    #: The checker's own state outside `Contexts`: redefinitions waiting to be settled.
    pending: dict[str, tuple[str, object, Diagnostic]] = field(default_factory=dict)
    #: Vertices whose value differs from `state`'s: a later run changed them, and nothing
    #: after this checkpoint names them, so that run reused this one with these on top.
    patch: dict[str, Any] = field(default_factory=dict)
    #: Primitives the scene had made before it (the checker's `primitive_count`).
    prims: int = 0

    def same_pending(self, other: Checkpoint, edits: dict[str, list[TextEdit]]) -> bool:
        a, b = self.pending, other.pending
        return a.keys() == b.keys() and all(
            a[k][:2] == b[k][:2] and _diag_key(a[k][2]) == _diag_key(map_diagnostic(b[k][2], edits))
            for k in a
        )


@dataclass
class Run:
    """One root file's check, kept for the next one."""

    root: str
    spacing: int
    checkpoints: list[Checkpoint]
    diagnostics: list[Diagnostic]
    #: The state after the last entity (before the end-of-file and end-of-scene checks).
    end: Checkpoint | None
    #: Files the stretch after the last checkpoint read.
    tail_files: frozenset[str]
    #: How many entities the walk visited (what an incremental check saved is visible).
    walked: int = 0
    reused: int = 0


@dataclass
class Changes:
    """What changed since the previous runs: edits per file (in order) and files that changed
    some other way (re-read from disk, opened, closed)."""

    edits: dict[str, list[NodeEdit]] = field(default_factory=dict)
    replaced: set[str] = field(default_factory=set)

    def touched(self) -> set[str]:
        return set(self.edits) | self.replaced


Pending = dict[str, tuple[str, object, Diagnostic]]


def _moved_pending(pending: Pending, edits: dict[str, list[TextEdit]]) -> Pending:
    return {k: (name, meaning, map_diagnostic(d, edits))
            for k, (name, meaning, d) in pending.items()}  # fmt: skip


def _diag_key(d: Diagnostic) -> tuple[object, ...]:
    return (d.path, d.start, d.end, d.rule.code, d.message, d.related, d.chain)


def map_offset(edits: list[TextEdit], offset: int) -> int:
    for e in edits:
        offset = e.map(offset)
    return offset


def _replaced(edits: dict[str, list[TextEdit]], path: str, start: int, end: int) -> bool:
    """Whether [start, end) of `path` (before the edits) reaches into text an edit replaced."""
    for e in edits.get(path, ()):
        if start < e.end and end > e.start or e.start < start < e.end:
            return True
        start, end = e.map(start), e.map(end)
    return False


def _stale(d: Diagnostic, edits: dict[str, list[TextEdit]]) -> bool:
    """Whether a finding's related places, fix or include chain reach into replaced text."""
    return (
        any(_replaced(edits, r.path, r.start, r.end) for r in d.related)
        or any(_replaced(edits, p, o, o + 1) for p, o in d.chain)
        or (d.fix is not None and any(_replaced(edits, d.path, x.start, x.end)
                                      for x in d.fix.edits))
    )  # fmt: skip


def _reusable_from(prev: Run, edits: dict[str, list[TextEdit]]) -> int:
    """The first of the previous run's checkpoints its rest may be reused from: what a reuse
    takes (the findings from the checkpoint on, the later checkpoints' pending redefinitions)
    must not point into text the edits replaced."""
    last = max((i for i, d in enumerate(prev.diagnostics) if _stale(d, edits)), default=-1)
    cps = prev.checkpoints
    first = next((j for j, cp in enumerate(cps) if cp.found > last), len(cps))
    for j, cp in enumerate([*cps, *([prev.end] if prev.end is not None else [])]):
        if any(_stale(d, edits) for _, _, d in cp.pending.values()):
            first = max(first, j)
    return first


def map_diagnostic(d: Diagnostic, edits: dict[str, list[TextEdit]]) -> Diagnostic:
    """`d` moved through the edits of its file (and of the files its related places and
    include chain point into); `d` itself when no edit comes before it."""
    own = edits.get(d.path)
    moves = own is not None and any(e.start <= d.end for e in own)
    moves = moves or any(r.path in edits for r in d.related) or any(p in edits for p, _ in d.chain)
    if not moves:
        return d
    e = own or []
    fix = d.fix
    if fix is not None and e:
        fix = Fix(fix.title, tuple(Edit(map_offset(e, x.start), map_offset(e, x.end), x.new_text)
                                   for x in fix.edits), fix.safe)  # fmt: skip
    related = tuple(
        Related(r.path, map_offset(edits.get(r.path, []), r.start),
                map_offset(edits.get(r.path, []), r.end), r.message)
        for r in d.related
    )  # fmt: skip
    chain = tuple((p, map_offset(edits.get(p, []), o)) for p, o in d.chain)
    return Diagnostic(d.rule, d.message, map_offset(e, d.start), map_offset(e, d.end), d.path,
                      d.severity, related, fix, chain, d.extra)  # fmt: skip


class ResumableChecker(C.Checker):
    """A checker that resumes each root from its previous run (`runs`) after `changes`."""

    def __init__(self, loader: Loader, runs: dict[str, Run], changes: Changes,
                 cancel: Callable[[], bool] | None = None) -> None:  # fmt: skip
        super().__init__(loader, collect=False)
        self.runs = runs
        self.changes = changes
        self.cancel = cancel
        self.previous: Run | None = None
        self.run: Run | None = None
        self._files: set[str] = set()
        self._witness: tuple[int, str] | None = None

    def _walk_file(self, path: str, chain: tuple[tuple[str, int], ...]) -> bool:
        if self.file_stack:
            self._files.add(path)
            return super()._walk_file(path, chain)
        return self._walk_root(path)

    def _checkpoint(self, index: int) -> Checkpoint:
        cp = Checkpoint(index, self.ctx.snapshot(), len(self.diags), frozenset(self._files),
                        tuple(self.parses), dict(self._redefined), {},
                        self.primitive_count)  # fmt: skip
        self._files = set()
        return cp

    def _restore(self, cp: Checkpoint, diagnostics: list[Diagnostic],
                 edits: dict[str, list[TextEdit]]) -> None:  # fmt: skip
        self.ctx = cp.state.restore()
        vs = self.ctx.vertex
        for name, d in cp.patch.items():
            vs.defs[name] = d
            if vs.name == name:
                vs.value = d
        self.ctx.out.diagnostics = diagnostics
        self._redefined = dict(cp.pending)  # already moved through the edits
        self.primitive_count = cp.prims
        for p in cp.parses:
            parse = self.loader.parse(p)
            if parse is not None:
                self.parses.setdefault(p, parse)

    def _walk_root(self, path: str) -> bool:
        parse = self.loader.parse(path)
        if parse is None:
            return False
        self.parses[path] = parse
        prev = self.previous = self.runs.get(path)
        fs = C._FileState(path, parse, len(self.frames), ())
        nodes = parse.nodes
        n = len(nodes)
        if prev is not None:
            spacing = prev.spacing
        else:
            spacing = max(MIN_SPACING, sum(1 for nd in nodes if nd.kind is Kind.ENTITY)
                          // CHECKPOINTS)  # fmt: skip
        plan = self._plan(path, nodes)
        checkpoints: list[Checkpoint] = []
        later: dict[int, Checkpoint] = {}
        hi = 0
        start = 0
        edits = self._text_edits()
        if plan is not None:
            checkpoints, later, hi = plan
            if checkpoints:
                cp = checkpoints[-1]
                assert prev is not None
                found = [map_diagnostic(d, edits) for d in prev.diagnostics[: cp.found]]
                self._restore(cp, found, edits)
                start = cp.index
        self.file_stack.append(fs)
        handlers = self._handlers
        entity, error = Kind.ENTITY, Kind.ERROR
        since = walked = 0
        need = spacing
        i = start
        converged: Checkpoint | None = None
        patch: dict[str, Any] | None = None
        # Findings of the previous run that point into text the edits replaced (a related
        # "previous definition" on a deleted line) would point at the edit's start if reused:
        # the walk converges only where everything it reuses comes after them.
        first = _reusable_from(prev, edits) if prev is not None and edits else 0
        order = {id(c): k for k, c in enumerate(prev.checkpoints)} if first and prev else {}
        while i < n:
            node = nodes[i]
            kind = node.kind
            if kind is entity:
                # Checkpoints where the previous run had them (past the changes), so that
                # states can be compared, and wherever the spacing asks for one.
                old = later.get(i) if i >= hi else None
                if since >= need and old is None:
                    # Spaced so that copying state on a restore stays a fraction of walking.
                    need = max(spacing, self._state_size() // COST_RATIO)
                # Before an include, too: what it reads is re-read only when it changed.
                if old is not None or since >= need or (since and node.words[0] == "i"):
                    since = 0
                    need = spacing
                    cp = self._checkpoint(i)
                    checkpoints.append(cp)
                    if self.cancel is not None and self.cancel():
                        raise Cancelled
                    if old is not None and (not first or order.get(id(old), -1) >= first):
                        patch = self._same(cp, old, edits)
                        if patch is not None and self._same_budget(cp, old):
                            converged = old
                            cp.patch = patch
                            break
                since += 1
                walked += 1
                # Between checkpoints too: the server holds a check here while it answers.
                if not walked & POLL_MASK and self.cancel is not None and self.cancel():
                    raise Cancelled
                if C._HUGE.search(node.text) is not None:  # as the checker's own walk does
                    node = self._tame_numbers(node)
                words = node.words
                h = handlers.get(words[0])
                if h is not None:
                    h(node, words)
            elif kind is error:
                self._recover(node)
            i += 1
        if converged is not None and prev is not None and prev.end is not None:
            # The rest repeats the previous run: reuse its findings and its final state.
            k = prev.checkpoints.index(converged)
            found = [*self.diags, *(map_diagnostic(d, edits)
                                    for d in prev.diagnostics[converged.found :])]  # fmt: skip
            base = len(self.diags) - converged.found
            more = cp.prims - converged.prims
            for old in [*prev.checkpoints[k + 1 :], prev.end]:
                j = self._map_index(old.index)
                if j is not None:
                    moved = _moved_pending(old.pending, edits)
                    both = {**old.patch, **cp.patch}
                    checkpoints.append(Checkpoint(j, old.state, old.found + base, old.files,
                                                  old.parses, moved, both,
                                                  old.prims + more))  # fmt: skip
            end = checkpoints.pop()
            self._restore(end, found, edits)
            self.file_stack[-1:] = [fs]
            tail_files = prev.tail_files
            reused = n - i
        else:
            end = self._checkpoint(n)
            tail_files = end.files
            reused = 0
        self.run = Run(path, spacing, checkpoints, list(self.diags), end, tail_files, walked,
                       reused)  # fmt: skip
        # The root's syntax diagnostics come from its current parse, not from a checkpoint.
        self.diags.extend(parse.diagnostics)
        self._close_file(fs)
        self.file_stack.pop()
        return True

    def _same(self, cp: Checkpoint, old: Checkpoint,
              edits: dict[str, list[TextEdit]]) -> dict[str, Any] | None:  # fmt: skip
        """The previous run's checkpoint `old` holds the state at `cp` (None if it does not),
        up to vertices that differ but that nothing after `cp` names: the patch of those.

        A difference found once is looked at first next time (a changed vertex that stays
        defined differs at every later checkpoint: one lookup says so instead of a comparison
        of everything written since)."""
        if not cp.same_pending(old, edits):
            return None
        w = self._witness
        if w is not None:
            k, name = w
            a = cp.state.spaces[k].defs.get(name)
            b = old.patch.get(name) if k == 0 and name in old.patch else None
            b = b if b is not None else old.state.spaces[k].defs.get(name)
            if a is not b and a != b and (k != 0 or self._named_later({name}, cp, old)):
                return None  # a changed vertex is still named later on (or another space)
            self._witness = None
        if not old.patch and old.state == cp.state:
            return {}
        return self._same_but_vertices(cp, old)

    def _same_budget(self, cp: Checkpoint, old: Checkpoint) -> bool:
        """Whether the rest of the previous run also holds for the scene's primitive budget
        (`primitive_count` is not part of the compared state: every primitive moves it).

        With equal counts the rest repeats. Otherwise neither run may reach the budget in the
        rest: the previous one did not if its final count leaves room for the largest single
        record (an array's instances, at most `MAX_ARRAY_PRIMITIVES`), and this one will not
        if its final count, moved by the difference, stays within the budget."""
        more = cp.prims - old.prims
        if not more:
            return True
        assert self.previous is not None and self.previous.end is not None
        final = self.previous.end.prims
        return final + max(more, C.MAX_ARRAY_PRIMITIVES) <= C.MAX_PRIMITIVES

    def _same_but_vertices(self, cp: Checkpoint, old: Checkpoint) -> dict[str, Any] | None:
        a, b = cp.state, old.state
        rest = dataclasses.replace
        if rest(a, spaces=a.spaces[1:]) != rest(b, spaces=b.spaces[1:]):
            self._witness = _difference(a, b)
            return None
        va, vb = a.spaces[0], b.spaces[0]
        if va.name != vb.name:
            return None
        changed = _changed_keys(va.defs, vb.defs)
        if changed is None:
            return None
        patch = old.patch
        differ: dict[str, Any] = {}
        for name in changed | patch.keys():
            x = va.defs.get(name)
            y = patch[name] if name in patch else vb.defs.get(name)
            if x is not y and x != y:
                if x is None or len(differ) >= MAX_PATCH:
                    self._witness = (0, name)
                    return None
                differ[name] = x
        current = va.value
        if va.name in differ or not (current is vb.value or current == (
                patch.get(va.name, vb.value) if va.name else vb.value)):  # fmt: skip
            return None
        if differ and self._named_later(set(differ), cp, old):
            self._witness = (0, next(iter(differ)))
            return None
        for d in differ.values():
            d.epoch = -1  # shared from now on: a resumed check copies before it writes
        return {**patch, **differ}

    def _named_later(self, names: set[str], cp: Checkpoint, old: Checkpoint) -> bool:
        """Whether a later entity of the root, or a file the rest of the walk reads, has a
        word equal to one of `names` (the text is searched: no walk)."""
        assert self.previous is not None
        root = self.parses[self.previous.root]
        texts = [(root.text, root.nodes[cp.index].start if cp.index < len(root.nodes) else 0)]
        k = self.previous.checkpoints.index(old)
        files: set[str] = set(self.previous.tail_files)
        for later in self.previous.checkpoints[k + 1 :]:
            files |= later.files
        for f in files:
            parse = self.loader.parse(f)
            if parse is not None:
                texts.append((parse.text, 0))
        return any(_mentioned(n, t, s) for n in names for t, s in texts)

    def _state_size(self) -> int:
        """About what a restore copies: checkpoints are spaced so that it stays a fraction of
        the walking."""
        c = self.ctx
        return sum(len(ns.defs) for ns in c.spaces()) + len(c.objects)

    # ---------------------------------------------------------------- planning
    def _text_edits(self) -> dict[str, list[TextEdit]]:
        return {p: [e.text for e in es] for p, es in self.changes.edits.items()}

    def _map_index(self, index: int, past: set[int] | None = None,
                   cp: Checkpoint | None = None) -> int | None:  # fmt: skip
        """An old node index of the root moved through the root's edits (None: replaced).
        With `past`, the id of `cp` is added to it when an edit changed nodes before `index`."""
        assert self.previous is not None
        for e in self.changes.edits.get(self.previous.root, ()):
            if past is not None and index > e.first:
                past.add(id(cp))
            mapped = e.map(index)
            if mapped is None:
                return None
            index = mapped
        return index

    def _plan(
        self, path: str, nodes: list[Node]
    ) -> tuple[list[Checkpoint], dict[int, Checkpoint], int] | None:
        """(checkpoints still valid before the first change, the later old checkpoints by
        their new index, the node index where the changes end); None: check from scratch."""
        prev = self.previous
        if prev is None or path in self.changes.replaced or prev.end is None:
            return None
        touched = self.changes.touched()
        lo, hi = len(nodes) + 1, -1
        for e in self.changes.edits.get(path, ()):
            shift = e.count - (e.stop - e.first)
            if hi >= 0:  # move the stretch changed so far through this edit
                lo = lo if lo <= e.first else (e.first if lo < e.stop else lo + shift)
                hi = hi if hi <= e.first else (e.first + e.count if hi < e.stop else hi + shift)
            lo, hi = min(lo, e.first), max(hi, e.first + e.count)
        # Offsets the old checkpoints hold move with the edits (in place, once).
        for p, es in self.changes.edits.items():
            at = {id(cp): cp.index for cp in [*prev.checkpoints, prev.end]}
            for e in es:
                mover = _Mover(p, e.text)
                for cp in [*prev.checkpoints, prev.end]:
                    if p != path or at[id(cp)] >= e.first:
                        mover.snapshot(cp.state)
                    if p == path:
                        moved = e.map(at[id(cp)])
                        at[id(cp)] = e.first if moved is None else moved
        mapped: list[tuple[int, Checkpoint]] = []
        past: set[int] = set()  # checkpoints with a change before them (by id)
        for cp in prev.checkpoints:
            j = self._map_index(cp.index, past, cp)
            if j is not None:
                mapped.append((j, cp))
        # A stretch that read a changed included file is itself changed.
        bounds = [0, *(j for j, _ in mapped), len(nodes)]
        stretches = [cp.files for _, cp in mapped] + [prev.tail_files]
        for k, files in enumerate(stretches):
            if files & touched:
                lo = min(lo, bounds[k])
                hi = max(hi, bounds[k + 1])
        edits = self._text_edits()
        # A checkpoint just past deleted nodes maps to where they were, which is `lo`: its
        # state holds what they defined, so it is compared, never resumed from.
        resume = [Checkpoint(j, cp.state, cp.found, cp.files, cp.parses,
                             _moved_pending(cp.pending, edits), cp.patch, cp.prims)
                  for j, cp in mapped if j <= lo and id(cp) not in past]  # fmt: skip
        later = {j: cp for j, cp in mapped if j > lo or id(cp) in past}
        return resume, later, max(hi, 0)


def _changed_keys(s: Any, t: Any) -> set[str] | None:
    """Keys written in either of two frozen tables since their common ancestor (None: none)."""
    keys: set[str] = set()
    while s is not t and s is not None and t is not None:
        if s.depth >= t.depth:
            keys.update(s.delta)
            s = s.parent
        else:
            keys.update(t.delta)
            t = t.parent
    return keys if s is t else None


def _mentioned(name: str, text: str, start: int) -> bool:
    """`name` occurs in `text[start:]` as a whole word."""
    i = text.find(name, start)
    n = len(name)
    while i >= 0:
        before = text[i - 1] if i > 0 else " "
        after = text[i + n] if i + n < len(text) else " "
        if before.isspace() and after.isspace():
            return True
        i = text.find(name, i + 1)
    return False


def _difference(a: ctxs.Snapshot, b: ctxs.Snapshot) -> tuple[int, str] | None:
    """A name defined differently in `a` and `b` (space index, name), looked for among the
    names written since their common checkpoint; None when the difference is elsewhere."""
    for k, (x, y) in enumerate(zip(a.spaces, b.spaces, strict=True)):
        keys = _changed_keys(x.defs, y.defs)
        if keys is None:
            continue  # no common ancestor: not worth the search
        for name in keys:
            p, q = x.defs.get(name), y.defs.get(name)
            if p is not q and p != q:
                return k, name
    return None


class Cancelled(Exception):
    """A newer edit superseded the check."""


def check_component(
    paths: Iterable[str],
    loader: Loader,
    runs: dict[str, Run],
    changes: Changes,
    cancel: Callable[[], bool] | None = None,
) -> tuple[C.CheckResult, dict[str, Run]]:
    """`check_files` resuming each root's previous run; returns the result and the new runs."""
    made: list[ResumableChecker] = []

    def make() -> C.Checker:
        ch = ResumableChecker(loader, runs, changes, cancel)
        made.append(ch)
        return ch

    with gc_paused():
        result = C.check_files(paths, loader=loader, collect=False, make=make)
    new_runs = {ch.run.root: ch.run for ch in made if ch.run is not None}
    return result, new_runs


class LiveLoader(Loader):
    """A loader whose open documents are parsed incrementally: `live` maps a path to the
    document's current parse (kept up to date by `mgfe_lsp.syntax.incremental.reparse`)."""

    def __init__(self, **kw: Any) -> None:
        super().__init__(**kw)
        self.live: dict[str, ParseResult] = {}

    def refusal(self, path: str, scope: Any, word: str | None = None) -> Any:
        return None if path in self.live else super().refusal(path, scope, word)

    def exists(self, path: str) -> bool:
        return path in self.live or super().exists(path)

    def is_dir(self, path: str) -> bool:
        return path not in self.live and super().is_dir(path)

    def read_text(self, path: str) -> str | None:
        live = self.live.get(path)
        return live.text if live is not None else super().read_text(path)

    def parse(self, path: str) -> ParseResult | None:
        live = self.live.get(path)
        return live if live is not None else super().parse(path)
