"""Incremental checking gives exactly what a fresh check gives, after any sequence of edits."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mgfe_lsp.semantics import checker, resume
from mgfe_lsp.semantics.checker import check_files
from mgfe_lsp.semantics.loader import Loader, norm
from mgfe_lsp.syntax.incremental import reparse

ROOT, FRAG = norm("/scene/root.mgf"), norm("/scene/frag.mgf")
LINES = [
    "v a =", "v b =", "v c =", "p 0 0 0", "p 1 0 0", "p 0 1 0", "n 0 0 1", "v d = a",
    "f a b c", "f a b zz", "sph a .5", "cyl a .1 b", "m red =", "rd .5", "rd .9", "sides 1",
    "m red", "m", "m glass = red", "c", "cxy .3 .3", "c blue =", "c blue", "xf -t 1 0 0",
    "xf -a 3 -t 1 0 0", "xf -rz 90", "xf", "o box", "o", "i frag.mgf", "# comment", "",
    "0 0 0", "F a b", "ring a 0 1 b", "v _x =", "m red = red",
]  # fmt: skip
FRAG_LINES = ["v a =", "p 2 2 2", "f a b c", "m red", "rd .2", "o inner", "o", "xf", "v e =",
              "sph e 1", "# frag"]  # fmt: skip


def key(d):  # noqa: ANN001, ANN201
    return (d.path, d.start, d.end, d.rule.code, d.message, d.related, d.chain, d.fix)


@st.composite
def sessions(draw: st.DrawFn):  # noqa: ANN201
    # Real scenes redefine names: some scenes draw from a few lines only, so that identical
    # definitions repeat (and runs of them end the file).
    pool = draw(st.sampled_from([LINES, LINES, LINES[:3] + LINES[12:14], LINES[:2]]))
    root = [draw(st.sampled_from(pool)) for _ in range(draw(st.integers(5, 80)))]
    frag = [draw(st.sampled_from(FRAG_LINES)) for _ in range(draw(st.integers(0, 10)))]
    edits = []
    for _ in range(draw(st.integers(1, 6))):
        which = draw(st.sampled_from([ROOT, ROOT, ROOT, FRAG]))
        op = draw(st.sampled_from(["replace", "insert", "delete", "char", "dup", "last"]))
        edits.append((which, op, draw(st.integers(0, 1000)), draw(st.sampled_from(pool)),
                      draw(st.sampled_from(["", " ", "1", "a", "\n", "x"]))))  # fmt: skip
    return "".join(f"{ln}\n" for ln in root), "".join(f"{ln}\n" for ln in frag), edits


def line_edit(text: str, op: str, at: int, line: str, ch: str) -> tuple[int, int, str]:
    starts = [0] + [i + 1 for i, c in enumerate(text) if c == "\n"]
    k = at % len(starts)
    s = starts[k]
    e = starts[k + 1] if k + 1 < len(starts) else len(text)
    if op == "replace":
        return s, e, line + "\n"
    if op == "insert":
        return s, s, line + "\n"
    if op == "delete":
        return s, e, ""
    if op == "dup":  # a copy of the line after it (a redefinition identical to the one before)
        return e, e, text[s:e] if text[s:e].endswith("\n") else "\n" + text[s:e]
    if op == "last":  # delete the last line or two: nothing after the edit is re-read
        k = max(len(starts) - 2 - at % 2, 0)
        return starts[k], len(text), ""
    pos = s + (at % max(e - s, 1))
    return pos, min(pos + (at % 2), len(text)), ch


@pytest.fixture(autouse=True)
def dense_checkpoints(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(resume, "MIN_SPACING", 2)


# Found by this test: deleting the last of several identical `v a =` lines once left the
# checkpoint just past the deleted line in place as a resume point, so the resumed check kept
# the deleted line's definition (its MG211 at the old offset).
DELETED_REDEFINITION = (
    "v a =\n" * 7,
    "",
    [(ROOT, "insert", 0, "v a =", ""), (ROOT, "delete", 7, "v a =", ""),
     (ROOT, "delete", 6, "v a =", "")],
)  # fmt: skip


def test_deleted_identical_redefinition() -> None:
    test_incremental_check_equals_fresh_check.hypothesis.inner_test(DELETED_REDEFINITION)


# Found by this test: deleting one of several identical `v a =` lines gave the line after it
# the deleted line's node, and the kept definition a node the document no longer had; the
# next edit (before it) moved the document's nodes but not that one: MG211 at a stale offset.
DELETED_THEN_EDITED_BEFORE = (
    "v a =\n" * 5 + "v b =\n" * 2,
    "",
    [(ROOT, "delete", 2, "v a =", ""), (ROOT, "replace", 0, "p 0 0 0", "")],
)


def test_a_definition_keeps_the_node_of_its_line_through_edits() -> None:
    test_incremental_check_equals_fresh_check.hypothesis.inner_test(DELETED_THEN_EDITED_BEFORE)


# Found by this test: deleting the first of two `m red = red` lines (the second only selects
# the first) left the later redefinition's "previous definition" pointing into the deleted
# line; reused, it pointed at the edit's start (0, 0) instead of the line now first.
RELATED_IN_DELETED_LINE = (
    "m red = red\nm red = red\n" + "v a =\n" * 19 + "f a b c\nm red =\nrd .5\n",
    "",
    [(ROOT, "delete", 0, "v a =", "")],
)


def test_a_reused_finding_never_points_into_deleted_text() -> None:
    test_incremental_check_equals_fresh_check.hypothesis.inner_test(RELATED_IN_DELETED_LINE)


@settings(max_examples=150, deadline=None)
@given(sessions())
def test_incremental_check_equals_fresh_check(case) -> None:  # noqa: ANN001
    root, frag, edits = case
    texts = {ROOT: root, FRAG: frag}
    loader = resume.LiveLoader()
    for p, t in texts.items():
        loader.live[p] = loader.parser.parse(t, path=p)
    runs: dict = {}
    _, runs = resume.check_component([ROOT, FRAG], loader, runs, resume.Changes())
    for which, op, at, line, ch in edits:
        text = texts[which]
        s, e, new = line_edit(text, op, at, line, ch)
        texts[which] = text[:s] + new + text[e:]
        changes = resume.Changes()
        got = reparse(loader.parser, loader.live[which], texts[which], s, e, len(new))
        if got is None:
            loader.live[which] = loader.parser.parse(texts[which], path=which)
            changes.replaced.add(which)
        else:
            loader.live[which] = got[0]
            changes.edits[which] = [got[1]]
        result, runs = resume.check_component([ROOT, FRAG], loader, runs, changes)
        fresh = check_files([ROOT, FRAG], loader=Loader(overlays=dict(texts)), collect=False)
        assert [key(d) for d in result.diagnostics] == [key(d) for d in fresh.diagnostics]
        assert {s: set(t) for s, t in result.definitions.items()} == {
            s: set(t) for s, t in fresh.definitions.items()
        }


#: One primitive more before states converge: the rest of the previous run, which did not
#: reach the budget, would be reused although this run reaches it at the last line.
ONE_MORE_PRIMITIVE = ("v a =\n" + "sph a .5\n" * 12, "", [(ROOT, "insert", 1, "sph a .5", "")])


def test_a_resumed_check_reports_the_primitive_budget_an_edit_reaches() -> None:
    test_incremental_check_equals_fresh_check_at_the_primitive_budgets.hypothesis.inner_test(
        ONE_MORE_PRIMITIVE
    )


@settings(max_examples=60, deadline=None)
@given(sessions())
def test_incremental_check_equals_fresh_check_at_the_primitive_budgets(case) -> None:  # noqa: ANN001
    # Budgets a few lines reach: the scene's primitive count is not part of the compared
    # state, so a resumed check must still report the budget where a fresh one does.
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(checker, "MAX_PRIMITIVES", 12)
        mp.setattr(checker, "MAX_ARRAY_PRIMITIVES", 4)
        test_incremental_check_equals_fresh_check.hypothesis.inner_test(case)
        root, frag, _ = case
        texts = {ROOT: root, FRAG: frag}
        lean = check_files([ROOT, FRAG], loader=Loader(overlays=dict(texts)), collect=False)
        full = check_files([ROOT, FRAG], loader=Loader(overlays=dict(texts)), collect=True)
        assert [key(d) for d in lean.diagnostics] == [key(d) for d in full.diagnostics]
