"""Typed contexts: snapshots are isolated from later edits, cheap to compare, and restorable."""

from __future__ import annotations

from pathlib import Path

from mgfe_lsp.semantics.checker import Checker, Event
from mgfe_lsp.semantics.contexts import Contexts, FrozenTable, Snapshot, Table
from mgfe_lsp.workspace.loader import Loader

CORPUS = Path(__file__).resolve().parents[2] / "corpus"

SCENE = """\
c red =
 cxy 0.6 0.3
m paint =
 c red
 rd 0.5
v a =
 p 0 0 0
v b =
 p 1 0 0
v c =
 p 0 1 0
f a b c
m paint
 rd 0.7
v a =
 p 0 0 5
mpm fog =
 albedo 0.5
phf hg =
 type Henyey-Greenstein
 k 0.3
cam view =
 eye 0 0 -5
 center 0 0 0
o box
f a b c
o
"""


def snapshots(text: str, path: str = "/scene.mgf") -> tuple[Checker, list[Snapshot]]:
    """Check `text`, taking a snapshot after every top-level entity."""
    loader = Loader()
    loader.overlays[path] = text
    snaps: list[Snapshot] = []

    def take(event: Event) -> None:
        snaps.append(event.checker.ctx.snapshot())

    ch = Checker(loader, listener=take)
    ch.check_root(path)
    return ch, snaps


def plain_run_until(text: str, n: int, path: str = "/scene.mgf") -> Snapshot:
    """The state after `n` entities of a run that takes no other snapshot."""
    loader = Loader()
    loader.overlays[path] = text
    box: list[Snapshot] = []
    count = [0]

    def take(event: Event) -> None:
        count[0] += 1
        if count[0] == n:
            box.append(event.checker.ctx.snapshot())

    Checker(loader, listener=take).check_root(path)
    return box[0]


def test_a_snapshot_never_sees_later_edits():
    _, snaps = snapshots(SCENE)
    for n in (2, 5, 12, 14, 16, len(snaps)):
        alone = plain_run_until(SCENE, n)
        assert snaps[n - 1] == alone, n
    # The material's `rd 0.5` is kept in the snapshot taken before `rd 0.7`.
    before = snaps[12].restore()
    assert before.material.name == "paint"
    assert before.material.value.state.rd == 0.5
    after = snaps[13].restore()
    assert after.material.value.state.rd == 0.7
    assert before.material.defs.get("paint").value.state.rd == 0.5


def test_used_flags_are_part_of_the_state():
    _, snaps = snapshots(SCENE)
    # `v c` is defined at entity 10 and first used by `f a b c` (entity 12).
    s = snaps[10].restore()  # after `p 0 1 0`
    assert not s.vertex.defs.get("c").used
    assert snaps[11].restore().vertex.defs.get("c").used
    # Colour `red` is first used by the `c red` inside material `paint` (entity 4).
    assert not snaps[2].restore().colour.defs.get("red").used
    assert snaps[3].restore().colour.defs.get("red").used


def test_snapshots_of_equal_states_are_equal_and_different_ones_are_not():
    _, one = snapshots(SCENE)
    _, two = snapshots(SCENE)
    assert all(a == b for a, b in zip(one, two, strict=True))
    edited = SCENE.replace("rd 0.7", "rd 0.6")
    _, three = snapshots(edited)
    assert [a == b for a, b in zip(one, three, strict=True)] == [i < 13 for i in range(len(one))]
    # Consecutive states differ wherever an entity changed something.
    assert one[0] != one[1]


def test_restored_contexts_resume_like_the_original():
    ch, snaps = snapshots(SCENE)
    ctx = snaps[15].restore()
    ctx.vertex.writable().point = (9.0, 9.0, 9.0)
    ctx.material.writable().state.rd = 0.1
    # The snapshot and the original run are untouched.
    assert snaps[15].restore().vertex.value.point == (0.0, 0.0, 5.0)
    assert snaps[15].restore().material.value.state.rd == 0.7
    assert ch.ctx.vertex.defs.get("a").point == (0.0, 0.0, 5.0)
    assert ctx.snapshot() != snaps[15]


def test_unused_and_redefined_definitions_survive_a_snapshot():
    text = "c x =\n cxy 0.3 0.3\nc x =\n cxy 0.4 0.3\n"
    _, snaps = snapshots(text)
    restored = snaps[-1].restore()
    assert [d.name for d in restored.colour.all_definitions()] == ["x", "x"]


class Counted:
    """A value that counts how often it is compared."""

    compared = 0

    def __init__(self, v: int) -> None:
        self.v = v

    def __eq__(self, other: object) -> bool:
        Counted.compared += 1
        return isinstance(other, Counted) and other.v == self.v

    __hash__ = object.__hash__


def test_table_equality_costs_what_changed():
    t: Table[int, Counted] = Table()
    for i in range(10_000):
        t[i] = Counted(i)
    base = t.freeze()
    a, b = Table(base), Table(base)
    a[5] = Counted(-1)
    b[5] = Counted(-1)
    b[6] = Counted(6)  # a new object, equal value
    Counted.compared = 0
    assert a.freeze() == b.freeze()
    assert Counted.compared <= 4
    b[7] = Counted(0)
    assert a.freeze() != b.freeze()


def test_frozen_tables_without_a_common_ancestor_compare_by_value():
    x: Table[str, int] = Table()
    y: Table[str, int] = Table()
    for i in range(100):
        x[str(i)] = i
        y[str(99 - i)] = 99 - i
    assert x.freeze() == y.freeze()
    y["0"] = 1
    assert x.freeze() != y.freeze()
    assert FrozenTable(None, {}) == Table().freeze()


def test_one_typed_field_per_name_space_of_the_entity_table():
    from mgfe_lsp.semantics.checker import SPACES

    ctx = Contexts()
    assert {ns.space for ns in ctx.spaces()} == set(SPACES.values())
    for kw, space in SPACES.items():
        assert getattr(ctx, space).keyword == kw


def test_corpus_snapshots_restore_to_equal_states():
    for path in sorted(CORPUS.rglob("*.mgf*"))[:40]:
        snaps: list[Snapshot] = []
        ch = Checker(Loader(), listener=lambda e, out=snaps: out.append(e.checker.ctx.snapshot()))
        ch.check_root(str(path))
        for s in snaps[:: max(1, len(snaps) // 5)]:
            assert s.restore().snapshot() == s, path
