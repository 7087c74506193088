"""The server's plain functions, without any LSP machinery."""

from __future__ import annotations

from pathlib import Path

import pytest
from lsprotocol import types

from mgfe_lsp.server import completion, hover, symbols
from mgfe_lsp.server.documents import DocumentStore
from mgfe_lsp.server.includers import IncluderIndex
from mgfe_lsp.server.positions import UTF8, UTF16, UTF32, LineIndex, apply_change
from mgfe_lsp.workspace.loader import norm

EMOJI = "\U0001f600"
TRI = "v a =\n  p 0 0 0\nv b =\n  p 1 0 0\nv c =\n  p 0 1 0\n"


def p(line: int, ch: int) -> types.Position:
    return types.Position(line=line, character=ch)


@pytest.mark.parametrize(("encoding", "col"), [(UTF16, 4), (UTF8, 6), (UTF32, 3)])
def test_columns_after_a_non_bmp_character(encoding: str, col: int) -> None:
    text = f"v a =\n# {EMOJI}x\n"
    index = LineIndex(text, encoding)
    x = text.index("x")
    assert index.position(x) == p(1, col)
    assert index.offset(p(1, col)) == x


def test_lines_end_at_lf_crlf_and_cr_but_not_form_feed() -> None:
    text = "a\r\nb\rc\n\fd"
    index = LineIndex(text)
    assert [index.position(text.index(ch)) for ch in "abcd"] == [p(0, 0), p(1, 0), p(2, 0), p(3, 1)]
    assert index.offset(p(0, 99)) == 1  # clamped to the line, before its terminator
    assert index.offset(p(9, 0)) == len(text)


def test_incremental_change_in_utf16_units() -> None:
    text = f"f {EMOJI} zz\n"
    change = types.TextDocumentContentChangePartial(
        range=types.Range(start=p(0, 5), end=p(0, 7)), text="c"
    )
    assert apply_change(text, change, UTF16) == f"f {EMOJI} c\n"
    whole = types.TextDocumentContentChangeWholeDocument(text="o\n")
    assert apply_change(text, whole, UTF16) == "o\n"


def test_includers_are_found_transitively_and_updated_from_file_events(tmp_path: Path) -> None:
    (tmp_path / "sub").mkdir()
    (tmp_path / "top.mgf").write_text("i mid.mgf\n")
    (tmp_path / "mid.mgf").write_text("i sub/leaf.mgf -t 1 0 0\n")
    (tmp_path / "sub" / "leaf.mgf").write_text("f a b c\n")
    (tmp_path / "other.mgfe").write_text("v a =\n")
    leaf, root = norm(tmp_path / "sub" / "leaf.mgf"), norm(tmp_path)
    index = IncluderIndex()
    assert index.includers({leaf}, {}) == set()  # nothing scanned yet: nothing known
    index.scan([root])
    assert index.includers({leaf}, {}) == {norm(tmp_path / "mid.mgf"), norm(tmp_path / "top.mgf")}
    mid = tmp_path / "mid.mgf"
    mid.write_text("# no include any more\n")
    index.update(str(mid), exists=True)  # what a watched-file event does
    assert index.includers({leaf}, {}) == set()
    # Editor text wins over the disk.
    assert index.includers({leaf}, {norm(mid): "i sub/leaf.mgf\n"}) == {
        norm(mid),
        norm(tmp_path / "top.mgf"),
    }
    index.update(str(tmp_path / "top.mgf"), exists=False)
    assert index.includers({leaf}, {norm(mid): "i sub/leaf.mgf\n"}) == {norm(mid)}


def _store(tmp: Path, text: str) -> tuple[DocumentStore, str]:
    store = DocumentStore()
    doc = store.open((tmp / "a.mgf").as_uri(), text, 1)
    return store, doc.path


def test_analysis_is_cached_per_generation_and_sees_edits(tmp_path: Path) -> None:
    store, path = _store(tmp_path, TRI + "f a b zz\n")
    first = store.analyze()
    assert store.analyze() is first
    assert sorted(d.code for d, _ in first.kept[path]) == ["MG201", "MG211"]  # c is unused
    uri = next(iter(store.docs))
    store.change(uri, 2, [types.TextDocumentContentChangeWholeDocument(text=TRI + "f a b c\n")])
    assert store.analyze() is not first
    assert store.analyze().kept.get(path, []) == []


def test_diagnostics_built_once_are_published_again_where_they_now_are(tmp_path: Path) -> None:
    from mgfe_lsp.server import publish

    store, path = _store(tmp_path, TRI + "f a b zz\nf a b yy\n")
    uri = next(iter(store.docs))
    first = publish.for_path(store.analyze(), path)
    again = publish.for_path(store.analyze(), path)
    assert [d.range for d in again] == [d.range for d in first] and len(first) == 3
    # a line typed above them: the same findings, one line down (not the cached ranges)
    top = types.Range(start=types.Position(line=0, character=0),
                      end=types.Position(line=0, character=0))  # fmt: skip
    store.change(uri, 2, [types.TextDocumentContentChangePartial(range=top, text="# x\n")])
    analysis = store.analyze()
    moved = publish.for_path(analysis, path)
    assert [d.range.start.line for d in moved] == [d.range.start.line + 1 for d in first]
    fresh = [publish._build(analysis, d, sev, "") for d, sev in analysis.kept[path]]
    assert moved == fresh


def test_published_diagnostics_are_kept_for_one_publish_only(tmp_path: Path) -> None:
    """Each line typed above the findings moves them all: what is kept for reuse is the last
    publish, not every position they ever had (the soak's server grew with each edit)."""
    from mgfe_lsp.server import publish

    store, path = _store(tmp_path, TRI + "".join(f"f a b z{i}\n" for i in range(50)))
    uri = next(iter(store.docs))
    top = types.Range(start=types.Position(line=0, character=0),
                      end=types.Position(line=0, character=0))  # fmt: skip
    for v in range(2, 40):
        store.change(uri, v, [types.TextDocumentContentChangePartial(range=top, text="#\n")])
        shown = publish.for_path(store.analyze(), path)
    assert len(shown) == 51  # 50 undefined vertices and the unused `c`
    assert len(publish._BUILT[path]) == len(shown)  # not 38 shifted copies of each
    assert len(publish._BUILT) <= publish._BUILT_PATHS


def test_suppression_and_configured_ignore_come_from_the_linter(tmp_path: Path) -> None:
    (tmp_path / "mgfe.toml").write_text('ignore = ["MG211"]\n')
    store = DocumentStore()
    text = "v a =\n  p 0 0 0\nv b =\n  p 0 0 0\n# mgfe: ignore[MG201]\nf a a zz\n"
    doc = store.open((tmp_path / "s.mgf").as_uri(), text, 1)
    assert store.analyze().kept.get(doc.path, []) == []


def test_completion_names_defined_before_the_cursor(tmp_path: Path) -> None:
    store, path = _store(
        tmp_path, "v a =\n  p 0 0 0\nc red =\n  cxy .6 .3\nf a \nv late =\n  p 1 1 1\ncmix 1 \n"
    )
    a = store.analyze()
    items = completion.complete(a, path, p(4, 4)).items
    assert [i.label for i in items] == ["a"]
    assert [i.label for i in completion.complete(a, path, p(7, 7)).items] == ["red"]


def test_hover_on_an_argument_and_on_a_keyword(tmp_path: Path) -> None:
    store, path = _store(tmp_path, "v a =\n  p 0 0 0\nsph a 2\n")
    a = store.analyze()
    assert "**radius** of `sph`" in hover.hover(a, path, p(2, 6)).contents.value
    assert hover.hover(a, path, p(2, 1)).contents.value.startswith("```mgf\nsph vc radius")


def test_symbols_of_an_object_left_open_run_to_the_end(tmp_path: Path) -> None:
    store, path = _store(tmp_path, "o lamp\nv a =\n  p 0 0 0\n")
    (lamp,) = symbols.document_symbols(store.analyze(), path)
    assert lamp.name == "lamp" and lamp.children == [] and lamp.detail == "object, 1 vertex"
    assert lamp.range.end == p(3, 0)


def test_the_scene_primitive_budget_is_reported_as_the_linter_reports_it(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from mgfe_lsp.semantics import checker

    monkeypatch.setattr(checker, "MAX_PRIMITIVES", 5)  # 500,000 in a real scene
    text = TRI + "sph a 1\n" * 8
    store, path = _store(tmp_path, text)

    def budget() -> list[tuple[int, str]]:
        return [(d.start, d.message) for d, _ in store.analyze().kept[path] if d.code == "MG305"]

    def linted(text: str) -> list[tuple[int, str]]:
        (tmp_path / "lint.mgf").write_text(text)
        found = checker.check_files([tmp_path / "lint.mgf"], collect=True).diagnostics
        return [(d.start, d.message) for d in found if d.code == "MG305"]

    assert budget() == linted(text) == [(len(TRI) + 5 * 8, "the scene has more than 5 "
                                         "primitives; the rest are not expanded")]  # fmt: skip
    uri = next(iter(store.docs))
    top = types.Range(start=p(6, 0), end=p(6, 0))
    store.change(uri, 2, [types.TextDocumentContentChangePartial(range=top, text="sph a 2\n")])
    text = TRI + "sph a 2\n" + "sph a 1\n" * 8  # the resumed check moves the budget's line
    assert budget() == linted(text) == [(len(TRI) + 5 * 8, linted(text)[0][1])]


@pytest.mark.parametrize("word", ["\x00", "a\x1b[31m", "\u202eevil", "x\ud800"])
def test_scene_text_in_a_message_is_spelled_out_as_mgfe_lint_shows_it(
    tmp_path: Path, word: str
) -> None:
    """The ten-minute soak's text once held a NUL where an entity goes: the server sent it raw,
    mgfe-lint spelled it out (and a lone surrogate cannot be sent as UTF-8 at all)."""
    from mgfe_lsp.server import publish
    from mgfe_lsp.util import printable

    store, path = _store(tmp_path, TRI + word + " 1 2\n")
    shown = [d for d in publish.for_path(store.analyze(), path) if d.code == "MG101"]
    assert [d.message for d in shown] == [f"unknown entity `{printable(word)}`"]
    assert printable(word) != word
    shown[0].message.encode("utf-8")  # a surrogate would raise here
