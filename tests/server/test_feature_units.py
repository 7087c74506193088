"""The feature modules' plain functions on small scenes (no server process)."""

from __future__ import annotations

import asyncio
import importlib
import threading
import time
from pathlib import Path

import pytest
from lsprotocol import types

from mgfe_lsp.semantics.checker import check_files
from mgfe_lsp.server import colours, names, preview, rename
from mgfe_lsp.server.documents import Analysis, DocumentStore

TRI = "v a =\n  p 0 0 0\nv b =\n  p 1 0 0\nv c =\n  p 0 1 0\n"


def index_of(tmp_path: Path, files: dict[str, str], roots: list[str]) -> names.NameIndex:
    for name, text in files.items():
        (tmp_path / name).write_text(text, encoding="utf-8")
    return names.build(check_files([tmp_path / r for r in roots], collect=False))


def uses(ix: names.NameIndex, space: str, name: str) -> list[list[tuple[str, int]]]:
    """For each definition of `name`: (file, line) of its uses."""
    return [
        [(Path(p).name, n.line + 1) for p, n, _ in ix.refs_of(s)]
        for s in ix.sites_named(space, name)
    ]


def test_a_library_included_twice_takes_effect_again(tmp_path: Path) -> None:
    files = {
        "lib.mgf": "m paint =\n  rd .5\n",
        "main.mgf": "i lib.mgf\nm paint =\n  rd .1\nm paint\n"
        + TRI
        + "f a b c\ni lib.mgf\nm paint\n",
    }
    ix = index_of(tmp_path, files, ["main.mgf"])
    # the library's definition, in force again after the second include, and main's own one
    assert uses(ix, "material", "paint") == [[("main.mgf", 13)], [("main.mgf", 4)]]


def test_each_root_runs_afresh_and_cvs_follow_the_curve_kind(tmp_path: Path) -> None:
    files = {
        "one.mgfe": "cv p0 = 0 0 0 1\npv p0 = 0 1 TAN_LINEAR 0 0 TAN_LINEAR 1 0\n"
        "curve k =\ncvs p0\npcurve t =\ncvs p0\n",
        "two.mgfe": "m x =\n  rd .1\n",
    }
    ix = index_of(tmp_path, files, ["one.mgfe", "two.mgfe"])
    assert uses(ix, "cv", "p0") == [[("one.mgfe", 4)]]
    assert uses(ix, "pv", "p0") == [[("one.mgfe", 6)]]


def test_rename_refuses_a_name_that_would_capture_a_use(tmp_path: Path) -> None:
    files = {"s.mgf": TRI + "v d =\n  p 1 1 0\nf a b d\nv b =\n  p 2 2 0\nf a b c\n"}
    ix = index_of(tmp_path, files, ["s.mgf"])
    (d,) = ix.sites_named("vertex", "d")
    with pytest.raises(rename.RenameError, match="would read the renamed"):
        rename.check_name(ix, d, "a")  # `a` on the last face would now read `d`
    (a,) = ix.sites_named("vertex", "a")
    with pytest.raises(rename.RenameError, match="defined again"):
        rename.check_name(ix, a, "d")  # `d` is defined between `a` and its uses
    (c,) = ix.sites_named("vertex", "c")
    rename.check_name(ix, c, "e")  # a fresh name is fine


def test_colour_round_trip_and_the_white_point() -> None:
    for xy in [(0.64, 0.33), (0.3, 0.6), (0.15, 0.06), (0.3127, 0.329)]:
        x, y = colours.rgb_to_xy(*colours.xy_to_rgb(*xy))
        assert (x, y) == pytest.approx(xy, abs=1e-3)
    assert colours.xy_to_rgb(0.3127, 0.329) == pytest.approx((1, 1, 1), abs=1e-3)


def test_preview_without_a_renderer_says_so(monkeypatch: pytest.MonkeyPatch) -> None:
    real = importlib.import_module

    def missing(name: str, *a: object) -> object:
        if name == "mgfe_lsp.render":
            raise ImportError("No module named 'mgfe_lsp.render'")
        return real(name, *a)  # type: ignore[arg-type]

    monkeypatch.setattr(preview.importlib, "import_module", missing)
    with pytest.raises(preview.PreviewFailed, match="renderer is not installed"):
        preview.render("v a =\n", "/x/s.mgf", 1, {}, threading.Event())


def test_a_cancelled_preview_stops() -> None:
    cancel = threading.Event()
    cancel.set()
    with pytest.raises(preview.JsonRpcRequestCancelled):
        preview.render(TRI + "f a b c\n# cancelled at once\n", "/x/c.mgf", 1, {}, cancel)


def test_documents_store_feeds_the_features(tmp_path: Path) -> None:
    store = DocumentStore()
    path = tmp_path / "s.mgf"
    store.open(path.as_uri(), TRI + "c warm =\n  cct 2700\n", 1)
    found = colours.document_colours(store.analyze(), str(path))
    assert found is not None and len(found) == 1
    assert isinstance(found[0].color, types.Color) and found[0].color.red == pytest.approx(1)


def opened(tmp_path: Path) -> tuple[DocumentStore, Path, Analysis]:
    """A store with one document open and checked."""
    store = DocumentStore()
    path = tmp_path / "s.mgf"
    store.open(path.as_uri(), TRI + "f a b c\n", 1)
    return store, path, store.analyze()


def comment_on_top(store: DocumentStore, path: Path, version: int) -> Analysis:
    """A comment line typed above everything; the analysis after it."""
    top = types.Range(
        start=types.Position(line=0, character=0), end=types.Position(line=0, character=0)
    )
    change = types.TextDocumentContentChangePartial(range=top, text="# new\n")
    store.change(path.as_uri(), version, [change])
    return store.analyze()


def test_an_older_index_answers_for_lines_an_edit_moved(tmp_path: Path) -> None:
    from mgfe_lsp.server import definition

    store, path, first = opened(tmp_path)
    uri = path.as_uri()
    names.index_for(first.check_for(str(path)))  # type: ignore[arg-type]
    second = comment_on_top(store, path, 2)
    result = second.check_for(str(path))
    assert result is not None and names.cached(result) is None  # not built for this check
    loc = definition.definition(second, str(path), types.Position(line=7, character=4))  # `b`
    assert loc is not None and loc.range.start == types.Position(line=3, character=2)
    # a definition the edit re-read is not answered from the older index
    line = types.Range(
        start=types.Position(line=3, character=2), end=types.Position(line=3, character=3)
    )
    store.change(uri, 3, [types.TextDocumentContentChangePartial(range=line, text="q")])
    third = store.analyze()
    result = third.check_for(str(path))
    assert result is not None and names.cached(result) is None
    assert definition.definition(third, str(path), types.Position(line=7, character=4)) is None


def test_the_names_index_of_a_new_check_waits_for_a_pause(tmp_path: Path) -> None:
    from mgfe_lsp.server import features

    store, path, first = opened(tmp_path)

    async def session() -> None:
        await features.warm_names(first, str(path))  # no index knows the document: built now
        assert names.cached(first.check_for(str(path))) is not None  # type: ignore[arg-type]
        second = comment_on_top(store, path, 2)
        result = second.check_for(str(path))
        assert result is not None
        await features.warm_names(second, str(path))  # the older index answers meanwhile
        assert names.cached(result) is None
        features.checked(second, store.latest)
        await asyncio.sleep(features.NAMES_IDLE_S / 2)
        assert names.cached(result) is None  # not while checks may still come
        deadline = time.monotonic() + 30
        while names.cached(result) is None and time.monotonic() < deadline:
            await asyncio.sleep(0.05)
        assert names.cached(result) is not None  # built once checks paused

    asyncio.run(session())
