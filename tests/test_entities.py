"""The grammar and the entity table say the same thing about every keyword and argument.

The table is read here as a second, independent grammar (a small backtracking matcher over its
argument kinds); generated lines must get the same verdict from both.
"""

from __future__ import annotations

import itertools

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mgfe_lsp.entities import ENTITIES, ENUMS, XF_FLAGS, Arg, is_int, is_name, is_number
from mgfe_lsp.syntax.grammar import default_grammar
from mgfe_lsp.syntax.parser import parse
from mgfe_lsp.syntax.tree import Kind

LEVEL1 = {"#", "{", "}"}  # comments are level 1 of the grammar (terminals, not entity rules)


def _kind_ok(kind: str, word: str) -> bool:
    if kind == "number":
        return is_number(word)
    if kind == "int":
        return is_int(word)
    if kind == "name":
        return is_name(word)
    if kind == "=":
        return word == "="
    if kind == "hole":
        return word.startswith("-")
    if kind == "ref:vertex":
        return not word.startswith("-")
    if kind.startswith("enum:"):
        enum = kind[5:]
        return word in ENUMS[enum] if enum in ENUMS else word == enum
    return True  # ref:<other>, path, word


def _match_xform(words: list[str], i: int):
    """Yield every end index of a transform starting at i (flags and their arguments)."""
    yield i
    while i < len(words) and words[i] in XF_FLAGS:
        kinds = XF_FLAGS[words[i]]
        args = words[i + 1 : i + 1 + len(kinds)]
        if len(args) < len(kinds) or not all(
            _kind_ok(k, w) for k, w in zip(kinds, args, strict=True)
        ):
            return
        i += 1 + len(kinds)
        yield i


def _match(form: tuple[Arg, ...], words: list[str], i: int = 0, a: int = 0) -> bool:
    if a == len(form):
        return i == len(words)
    arg = form[a]
    if arg.kind == "xform":
        ends = list(_match_xform(words, i))
        return any(_match(form, words, e, a + 1) for e in ends)
    if arg.kind == "pair":
        steps = [2]
        unit = ("number", "ref:colour")
    elif arg.kind.startswith("option:"):
        _, flag, value_kind = arg.kind.split(":")
        steps = [2]
        unit = (f"enum:{flag}", value_kind)
    elif arg.kind == "hole":
        # `-` separators, each followed by at least three hole vertices
        def holes(j: int):
            yield j
            while j < len(words) and words[j].startswith("-"):
                k = j
                while k < len(words) and words[k].startswith("-"):
                    k += 1
                m = k
                while m < len(words) and not words[m].startswith("-"):
                    m += 1
                if m - k >= 3:
                    yield from range(k + 3, m + 1)
                else:
                    if m == k == len(words):  # trailing separators
                        yield k
                    return
                j = m

        return any(_match(form, words, e, a + 1) for e in holes(i))
    else:
        steps = [1]
        unit = (arg.kind,)

    def one(j: int) -> bool:
        chunk = words[j : j + steps[0]]
        return len(chunk) == len(unit) and all(
            _kind_ok(k, w) for k, w in zip(unit, chunk, strict=True)
        )

    n_min = {"1": 1, "?": 0, "+": 1, "*": 0}[arg.repeat]
    n_max = {"1": 1, "?": 1}.get(arg.repeat, len(words))
    j, count = i, 0
    positions = [i] if n_min == 0 else []
    while count < n_max and one(j):
        j += steps[0]
        count += 1
        if count >= n_min:
            positions.append(j)
    return any(_match(form, words, p, a + 1) for p in reversed(positions))


def table_accepts(words: list[str]) -> bool:
    ent = ENTITIES.get(words[0])
    return ent is not None and any(_match(f, words[1:]) for f in ent.forms)


def grammar_accepts(words: list[str]) -> bool:
    return default_grammar().shape(words).ok


def test_same_keywords() -> None:
    g = default_grammar()
    keywords = {g.literals_by_rule[r] for r in g.entity_rules}
    assert keywords | LEVEL1 == set(ENTITIES)


_SAMPLE = {"number": "1.5", "int": "2", "name": "a1", "=": "=", "path": "sub/x.mgf",
           "hole": "-", "xform": None, "pair": None}  # fmt: skip


def _samples(form: tuple[Arg, ...]) -> list[list[str]]:
    """Concrete word lists for a form: each repeat expanded to its smallest and a larger count."""
    options: list[list[list[str]]] = []
    for arg in form:
        if arg.kind == "xform":
            unit_choices = [[], ["-t", "1", "2", "3"], ["-a", "3", "-rz", "90", "-mx"]]
            options.append(unit_choices)
            continue
        if arg.kind == "pair":
            unit = ["2", "c2"]
        elif arg.kind.startswith("option:"):
            unit = [arg.kind.split(":")[1], "2"]
        elif arg.kind == "hole":
            unit = ["-", "h1", "h2", "h3"]
        elif arg.kind.startswith("enum:"):
            enum = arg.kind[5:]
            unit = [ENUMS[enum][-1]] if enum in ENUMS else [enum]
        elif arg.kind.startswith("ref:"):
            unit = ["r1"]
        elif arg.kind == "word":
            unit = ["anything"]
        else:
            unit = [_SAMPLE[arg.kind]]
        counts = {"1": [1], "?": [0, 1], "+": [1, 3], "*": [0, 2]}[arg.repeat]
        options.append([unit * c for c in counts])
    return [list(itertools.chain.from_iterable(choice)) for choice in itertools.product(*options)]


GRAMMAR_ENTITIES = sorted(set(ENTITIES) - LEVEL1)


@pytest.mark.parametrize("keyword", GRAMMAR_ENTITIES)
def test_table_forms_parse(keyword: str) -> None:
    ent = ENTITIES[keyword]
    for form in ent.forms:
        for args in _samples(form):
            words = [keyword, *args]
            assert grammar_accepts(words), words
            assert table_accepts(words), words


@pytest.mark.parametrize("keyword", GRAMMAR_ENTITIES)
def test_mutations_agree(keyword: str) -> None:
    """Dropping a word, adding one, or spoiling a number: both grammars give one verdict."""
    ent = ENTITIES[keyword]
    for form in ent.forms:
        for args in _samples(form):
            words = [keyword, *args]
            mutants = [words[:-1], [*words, "1"], [*words, "zz"]]
            for i, w in enumerate(words[1:], 1):
                if is_number(w):
                    mutants.append([*words[:i], "x", *words[i + 1 :]])
                if is_name(w):
                    mutants.append([*words[:i], "1abc", *words[i + 1 :]])
            for m in mutants:
                if len(m) >= 1:
                    assert grammar_accepts(m) == table_accepts(m), m


_POOL = ["1", "2.5", "-1", "a", "b", "=", "-", "-t", "-a", "-rx", "Schlick", "TAN_LINEAR",
         "PRE_LINEAR", "POST_CYCLE", "XTranslate", "[X]", "x.mgf", "1abc"]  # fmt: skip


@given(st.sampled_from(GRAMMAR_ENTITIES), st.lists(st.sampled_from(_POOL), max_size=7))
@settings(max_examples=1500, deadline=None)
def test_random_lines_agree(keyword: str, args: list[str]) -> None:
    words = [keyword, *args]
    assert grammar_accepts(words) == table_accepts(words), words


def test_grammar_entities_parse_through_the_parser() -> None:
    """Sanity: the parser (not just the grammar object) uses the same verdicts."""
    for keyword in GRAMMAR_ENTITIES:
        for form in ENTITIES[keyword].forms:
            line = " ".join([keyword, *_samples(form)[0]])
            assert parse(line + "\n", path="x.mgfe").nodes[0].kind is Kind.ENTITY, line


def test_usage_lines_mention_every_argument() -> None:
    for ent in ENTITIES.values():
        usage = ent.usage()
        for form in ent.forms:
            for a in form:
                assert a.name in usage or a.kind == "=", (ent.keyword, a.name)
