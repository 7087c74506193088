"""The lexical level and the parser: losslessness, positions, logical lines, words, comments."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mgfe_lsp.entities import ENTITIES
from mgfe_lsp.syntax.grammar import default_grammar, file_parser
from mgfe_lsp.syntax.parser import Parser, parse, split_words
from mgfe_lsp.syntax.tree import Kind

ROOT = Path(__file__).resolve().parents[1]
REAL = ROOT / "corpus" / "real"
CORPUS_FILES = sorted(p for p in (ROOT / "corpus").rglob("*") if p.suffix in (".mgf", ".mgfe"))
REAL_FILES = sorted(REAL.glob("*.mgf"))


def codes(text: str, path: str = "t.mgf") -> list[str]:
    return [d.code for d in parse(text, path=path).diagnostics]


def entities(text: str, path: str = "t.mgf") -> list[tuple[str, ...]]:
    return [n.words for n in parse(text, path=path).nodes if n.kind is Kind.ENTITY]


# ------------------------------------------------------------------ round trip


@pytest.mark.parametrize("path", CORPUS_FILES, ids=lambda p: p.name)
def test_round_trip_files(path: Path) -> None:
    data = path.read_bytes()
    result = parse(data, path=str(path))
    assert result.to_bytes() == data
    # Nodes partition the text exactly, in order.
    off = 0
    for n in result.nodes:
        assert n.start == off
        off = n.end
    assert off == len(result.text)


def test_real_files_parse_clean() -> None:
    assert REAL_FILES, "corpus/real holds the published scenes"
    for path in REAL_FILES:
        result = parse(path.read_bytes(), path=str(path))
        assert not [d for d in result.diagnostics if d.rule.severity.name == "ERROR"], path


@given(st.binary(max_size=400))
@settings(max_examples=300, deadline=None)
def test_never_raises_on_bytes(data: bytes) -> None:
    result = parse(data, path="x.mgfe")
    assert result.to_bytes() == data


_PIECES = st.sampled_from(
    ["p", "f", "v", "xf", "-t", "-a", "#", "#x", "{", "}", "=", "a", "1", "-1.5e3", "\\", " ",
     "\t", "\n", "\r\n", "\r", "\ufeff", "\x00", "é", "\\\n", "\\\r\n", "cspec", "fh", "-", "[X]"]
)  # fmt: skip


@given(st.lists(_PIECES, max_size=60).map("".join))
@settings(max_examples=400, deadline=None)
def test_round_trip_generated(text: str) -> None:
    for path in ("x.mgf", "x.mgfe"):
        result = parse(text, path=path)
        assert result.to_text() == text
        for d in result.diagnostics:
            assert 0 <= d.start <= d.end <= len(result.text)


@given(st.lists(_PIECES, max_size=40).map("".join))
@settings(max_examples=200, deadline=None)
def test_cache_does_not_change_results(text: str) -> None:
    """A warm parser (cached lines) answers exactly like a cold one."""
    warm = Parser()
    warm.parse(text + "\n" + text)
    a, b = Parser().parse(text), warm.parse(text)
    assert [(n.kind, n.words, n.start) for n in a.nodes] == [(n.kind, n.words, n.start)
                                                             for n in b.nodes]  # fmt: skip
    assert [(d.code, d.start, d.end) for d in a.diagnostics] == [
        (d.code, d.start, d.end) for d in b.diagnostics
    ]


_WORDS = st.text(alphabet="ab1.-+eE_x=[]#", min_size=1, max_size=8)


@given(_WORDS)
@settings(max_examples=500, deadline=None)
def test_signature_shortcut_matches_full_computation(word: str) -> None:
    g = default_grammar()
    assert g.candidates(word) == g._sigs[g._full_signature(word)]


# ------------------------------------------------------------------ logical lines


def test_continuation_lf() -> None:
    assert entities("p 0 \\\n1 0\n") == [("p", "0", "1", "0")]
    assert entities("p 0\\\n1 0\n") == [("p", "0", "1", "0")]  # the line end is a blank


def test_continuation_crlf_joins_but_warns() -> None:
    text = "f a \\\r\nb c\r\n"
    assert entities(text) == [("f", "a", "b", "c")]
    assert "MG703" in codes(text)


def test_continuation_cr_only_file() -> None:
    text = "v a =\rp 0 0 \\\r1\r"
    assert entities(text) == [("v", "a", "="), ("p", "0", "0", "1")]
    assert "MG704" in codes(text)


@given(
    st.lists(
        st.tuples(st.sampled_from(["v a =", "p 1 2 3", "f a \\", "\\", "", "# c \\", "x\\ "]),
                  st.sampled_from(["\n", "\r\n", "\r", ""])),
        max_size=12,
    )
)  # fmt: skip
@settings(max_examples=300, deadline=None)
def test_logical_lines_join_each_run_of_continued_lines(parts: list[tuple[str, str]]) -> None:
    """The joined lines are the physical lines from each one that is not continued from the
    line before, to the first that is not continued itself (or the end)."""
    from mgfe_lsp.syntax.parser import _CONT_ENDS, _logical_lines, physical_lines

    text = "".join(a + b for a, b in parts)
    lines = physical_lines(text)
    logicals, spans = _logical_lines(text, lines)
    expected, counts = [], []
    i = 0
    while i < len(lines):
        j = i + 1
        while j < len(lines) and lines[j - 1].endswith(_CONT_ENDS):
            j += 1
        expected.append("".join(lines[i:j]))
        counts.append(j - i)
        i = j
    assert logicals == expected
    assert [k for k, _ in zip(spans, logicals, strict=False)] == counts


def test_backslash_then_blank_is_a_word() -> None:
    text = "f a b c \\ \nd\n"
    result = parse(text)
    assert result.nodes[0].words == ("f", "a", "b", "c", "\\")
    assert "MG110" in codes(text)


def test_comment_is_continued() -> None:
    text = "# lamp \\\nsph c 1\n"
    assert entities(text) == []
    assert "MG114" in codes(text)


def test_backslash_at_end_without_newline_is_a_word() -> None:
    assert parse("f a b c \\").nodes[0].words == ("f", "a", "b", "c", "\\")


def test_continuation_at_end_of_file() -> None:
    text = "p 0 0 0 \\\n"
    assert entities(text) == [("p", "0", "0", "0")]
    assert "MG111" in codes(text)


def test_line_length_limit() -> None:
    ok = "# " + "x" * 4091 + "\n"  # 4093 characters + LF: mgflib accepts
    bad = "# " + "x" * 4092 + "\n"  # 4094 + LF: rejected
    assert "MG701" not in codes(ok)
    assert "MG701" in codes(bad)


def test_logical_line_length_counts_continuations() -> None:
    text = "f " + " ".join(["a"] * 1000) + " \\\n" + " ".join(["b"] * 1100) + "\n"
    assert "MG701" in codes(text)


def test_nul_byte() -> None:
    text = "p 0 0\x000\n"
    result = parse(text)
    d = [d for d in result.diagnostics if d.code == "MG112"][0]
    assert result.position(d.start) == (0, 5)


def test_bom_does_not_swallow_the_keyword() -> None:
    text = "\ufeffv a =\np 0 0 0\n"
    result = parse(text)
    assert result.nodes[0].words == ("v", "a", "=")
    assert result.nodes[0].kind is Kind.ENTITY
    assert result.to_text() == text
    assert "MG705" in codes(text)
    assert result.position(result.nodes[0].start) == (0, 0)


def test_undecodable_bytes_are_kept_and_reported() -> None:
    data = b"v caf\xe9 =\n"
    result = parse(data)
    assert result.to_bytes() == data
    assert "MG113" in [d.code for d in result.diagnostics]


# ------------------------------------------------------------------ words and comments


def test_words_split_on_ascii_blanks_only() -> None:
    assert split_words("p 0\t0\v0\f\r\n") == ["p", "0", "0", "0"]
    assert split_words("f a\xa0b c") == ["f", "a\xa0b", "c"]  # NBSP is not a blank to mgflib
    assert split_words("f a\x1cb c") == ["f", "a\x1cb", "c"]


def test_word_limit() -> None:
    ok = "f " + " ".join(["a"] * 1022) + "\n"
    bad = "f " + " ".join(["a"] * 1023) + "\n"
    assert "MG702" not in codes(ok)
    assert "MG702" in codes(bad)


def test_comment_needs_a_blank() -> None:
    assert parse("# fine\n").nodes[0].kind is Kind.COMMENT
    assert parse("#\n").nodes[0].kind is Kind.COMMENT
    assert parse("#\tfine\n").nodes[0].kind is Kind.COMMENT
    result = parse("#text\n")
    assert result.nodes[0].kind is Kind.ERROR
    (d,) = [d for d in result.diagnostics if d.code == "MG102"]
    assert d.fix is not None and d.fix.edits[0].new_text == " " and d.fix.edits[0].start == 1


def test_keywords_are_case_sensitive() -> None:
    result = parse("F a b c\n")
    (d,) = result.diagnostics
    assert d.code == "MG101" and "`f`" in d.message


def test_missing_p_inside_vertex_has_a_safe_fix() -> None:
    result = parse("v a =\n  0 0 0\n")
    (d,) = result.diagnostics
    assert d.code == "MG103" and d.fix is not None
    assert result.position(d.start) == (1, 2)
    assert d.fix.edits[0].new_text == "p "


def test_block_comments() -> None:
    text = "{ old\nsph c 1\n} end\nf a b c\n"
    result = parse(text, path="x.mgfe")
    assert [n.kind for n in result.nodes] == [Kind.BLOCK_COMMENT, Kind.ENTITY]
    assert result.nodes[0].nlines == 3
    assert codes(text, "x.mgfe") == []
    assert "MG109" in codes(text, "x.mgf")  # `{` is MGFE


def test_unterminated_block_comment_reported_at_the_brace() -> None:
    result = parse("p 0 0 0\n  { never\nsph c 1\n", path="x.mgfe")
    (d,) = result.diagnostics
    assert d.code == "MG107"
    assert result.position(d.start) == (1, 2) and d.end - d.start == 1


def test_stray_block_end() -> None:
    assert codes("} x\n", "x.mgfe") == ["MG108"]


# ------------------------------------------------------------------ positions


def test_positions_multiline_tabs_crlf_non_ascii() -> None:
    text = "v é =\r\n\tf a \\\r\n\t  zz c\r\n"
    result = parse(text)
    bad_name = result.diagnostics[0]
    assert bad_name.code == "MG106"
    assert result.position(bad_name.start) == (0, 2) and bad_name.end - bad_name.start == 1
    face = result.nodes[1]
    assert face.line == 1 and face.nlines == 2
    spans = face.word_spans()
    assert [result.position(w.start) for w in spans] == [(1, 1), (1, 3), (2, 3), (2, 6)]
    assert [text[w.start : w.end] for w in spans] == ["f", "a", "zz", "c"]


def test_one_word_span_equals_the_full_list_without_keeping_it() -> None:
    text = "v é =\r\n\tf a \\\r\n\t  zz c\r\n"
    nodes = parse(text).nodes
    assert len(nodes) == 2
    for node in nodes:
        n = len(node.words)
        singles = [node.word_span(i) for i in range(n)]
        assert not isinstance(node._words, list)  # asking for one word keeps no list
        assert singles == node.word_spans()
        assert node.word_span(n - 1) == singles[-1]  # now read from the kept list
        with pytest.raises(IndexError):
            node.word_span(n)


def test_argument_error_ranges() -> None:
    result = parse("p 1 2 x\nxf -tx 1 2 3\np 1\n")
    got = [(d.code, result.position(d.start), result.position(d.end)) for d in result.diagnostics]
    assert got == [
        ("MG105", (0, 6), (0, 7)),
        ("MG105", (1, 3), (1, 6)),
        ("MG104", (2, 2), (2, 3)),
    ]


def test_offset_and_position_are_inverse() -> None:
    text = "v a =\n\tp 0 0 0\r\nf a b \\\n c\n"
    result = parse(text)
    for off in range(len(text) + 1):
        line, col = result.position(off)
        assert result.offset(line, col) == off


# ------------------------------------------------------------------ keywords of both specs


_SAMPLES = {
    "#": "# a comment", "{": None, "}": None, "o": "o lamp", "xf": "xf -t 1 2 3 -rz 90 -a 2 -s 2",
    "i": "i sub/lamp.mgf -t 0 0 1", "ies": "ies lamp.ies -m 2 -t 0 0 1", "m": "m a = b",
    "sides": "sides 1", "rd": "rd .5", "td": "td .1", "ed": "ed 10", "rs": "rs .1 .05",
    "ts": "ts .1 .05", "ir": "ir 1.5 0", "c": "c red =", "cxy": "cxy .3 .3",
    "cspec": "cspec 400 700 1 2 3", "cct": "cct 3000", "cmix": "cmix 1 r 2 g", "v": "v a =",
    "p": "p 1 2 3", "n": "n 0 0 1", "f": "f a b c", "fh": "fh a b c d - e f g",
    "sph": "sph c 1", "cyl": "cyl a 1 b", "cone": "cone a 1 b 0", "prism": "prism a b c 1",
    "ring": "ring c 0 1", "torus": "torus c 1 2", "phf": "phf p =", "type": "type Schlick2",
    "k": "k .3", "l": "l -.4", "r": "r .5", "mpm": "mpm m1 =", "albedo": "albedo .9",
    "em": "em 0", "kt": "kt .04", "ktgridfile": "ktgridfile g.grd",
    "albedogridfile": "albedogridfile g.grd", "rectprism": "rectprism lo hi",
    "fullspace": "fullspace", "cv": "cv cv0 = 1 2 3 1",
    "pv": "pv pv0 = 0 1 TAN_LINEAR -1 0 TAN_LINEAR .2 .9", "cam": "cam main =",
    "eye": "eye 0 0 5", "center": "center 0 0 0", "up": "up 0 1 0", "view": "view 60 45",
    "pcurve": "pcurve timing =", "in": "in PRE_LINEAR", "out": "out POST_LINEAR",
    "cvs": "cvs pv0 pv1", "curve": "curve path =", "deg": "deg 3", "knt": "knt 0 0 1 1",
    "texture": "texture wood.ppm 1 1",
    "channel": "channel car XTranslate carCurve [X] timing",
}  # fmt: skip


def test_samples_cover_every_keyword() -> None:
    assert set(_SAMPLES) == set(ENTITIES)


@pytest.mark.parametrize("keyword", sorted(k for k, v in _SAMPLES.items() if v))
def test_every_keyword_parses(keyword: str) -> None:
    result = parse(_SAMPLES[keyword] + "\n", path="x.mgfe")
    assert result.nodes[0].kind in (Kind.ENTITY, Kind.COMMENT), result.diagnostics
    assert not result.diagnostics


def test_hierarchical_whole_file_grammar_agrees_with_the_fast_lexer() -> None:
    """Level 1 of the grammar, run by Lark on whole files, finds the same logical lines."""
    fp = file_parser()
    for path in CORPUS_FILES:
        text = path.read_bytes().decode("utf-8", "surrogateescape").lstrip("\ufeff")
        ours_parse = parse(text, path=str(path))
        if any(d.code in ("MG107", "MG108") for d in ours_parse.diagnostics):
            continue  # an unterminated block or a stray `}` is error recovery, not grammar
        try:
            tree = fp.parse(text)
        except Exception:  # unterminated block comments and other invalid files
            if "invalid" in path.parts:
                continue
            raise
        lark_lines = []
        for line in tree.children:
            toks = line.children
            if toks[0].type == "LINE_WORD":
                lark_lines.append(tuple(t.value for t in toks))
        ours = [n.words for n in ours_parse.nodes if n.kind in (Kind.ENTITY, Kind.ERROR)]
        assert lark_lines == ours, path


_NUMBERS = st.sampled_from(["1", "-1", "+2", "0", "1.5", "-2.5", ".5", "1e3", "-1E-2", "007"])


@given(st.sampled_from(sorted(set(ENTITIES) - {"#", "{", "}"})), st.lists(_NUMBERS, max_size=9))
@settings(max_examples=800, deadline=None)
def test_all_number_fast_path_matches_word_by_word(keyword: str, nums: list[str]) -> None:
    g = default_grammar()
    words = [keyword, *nums]
    assert g.shape(words, " ".join(words)) == g.shape(words)


def test_precomputed_tables_are_what_lark_builds_today():
    """The cold path loads the grammar's tables without Lark; they must be Lark's, for the
    shipped grammar (a stale module would silently fall back to Lark, so it is compared)."""
    from mgfe_lsp.syntax import grammar_tables
    from mgfe_lsp.syntax.grammar import grammar_sha256, grammar_text, tables_source

    path = Path(grammar_tables.__file__)
    assert grammar_tables.GRAMMAR_SHA256 == grammar_sha256(grammar_text())
    assert tables_source(grammar_text()) == path.read_text(encoding="utf-8"), (
        "run python3 -m mgfe_lsp.syntax.grammar"
    )


def test_a_grammar_without_precomputed_tables_is_built_by_lark():
    """An edited grammar (here only a comment added) has no precomputed tables: Lark builds
    them, and the verdicts are the shipped grammar's."""
    from mgfe_lsp.syntax.grammar import Grammar, grammar_text

    edited = Grammar(grammar_text() + "\n// edited\n")
    shipped = default_grammar()
    lines = ["p 1 2 3", "f a b c d", "xf -t 1 2 3 -rx 30", "cxy .3 .3", "m red =", "f a"]
    lines += ["prism a b c 1.5", "fh a b - c d e", "sph a", "cspec 380 780 1 2", "c x = y"]
    for line in lines:
        words = line.split()
        assert edited.shape(words) == shipped.shape(words), line
    assert edited.literals_by_rule == shipped.literals_by_rule


_PIECES = ["v", "p", "f", "a", "1", ".5", "=", "#", "{", "}", "\\", " ", "\t", "\n", "\r\n",
           "\r", "\x0b", "\x1c", "\x00", "\xa0", "é"]  # fmt: skip
_WORDY = st.lists(st.sampled_from(_PIECES), max_size=40).map("".join)


@settings(max_examples=400, deadline=None)
@given(_WORDY)
def test_node_words_are_mgflibs_split_of_the_node(text):
    """Words read back from a node (the parser marks most lines as split by `str.split`) are
    the careful split of its text, however the line was written; twice in a row as well."""
    for node in parse(text, path="s.mgf").nodes:
        if node.kind is Kind.BLOCK_COMMENT:
            continue  # a block comment keeps its first line's words
        expected = tuple(split_words(node.text)) if node.kind is not Kind.BLANK else ()
        assert node.words == expected
        assert node.words == expected


def test_plain_lines_take_the_short_split():
    from mgfe_lsp.syntax.tree import PLAIN_WORDS

    # A fresh parser (a line cached from an earlier parse takes the cached path, unmarked).
    text = "v a =\n  p 0 0 0\n# note\np 1 2 \\\n 3\n"
    nodes = Parser(line_cache=False).parse(text, path="s.mgf").nodes
    assert [n._words is PLAIN_WORDS for n in nodes] == [True, True, True, False]
    assert [n.words for n in nodes] == [("v", "a", "="), ("p", "0", "0", "0"), ("#", "note"),
                                        ("p", "1", "2", "3")]  # fmt: skip


def test_the_word_cache_keeps_its_newer_half_past_its_bound(monkeypatch) -> None:  # noqa: ANN001
    # A mesh exporter writes every vertex before the faces that name them: a cache that
    # forgot everything at its bound made every face past it classify its names again.
    from mgfe_lsp.syntax import grammar as G

    g = G.Grammar()
    monkeypatch.setattr(G, "_WORD_CACHE", 10)
    names = [f"name{i}" for i in range(25)]
    for w in names:
        g.signature(w)
    kept = [w for w in names if w in g._word_sig]
    assert len(g._word_sig) <= 11
    assert kept == names[-len(kept) :] and len(kept) >= 5  # the newest, in order
    assert all(g.signature(w) == g.signature("other") for w in names)  # same class, same id
