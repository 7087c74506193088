"""Golden cases (black style): `cases/*.mgf` hold the input, a line `# output`, the expected
result, and optionally a first line `# flags: ...` with command-line options."""

from __future__ import annotations

import shlex
from pathlib import Path

import pytest

from mgfe_lsp.fmt import FormatOptions, format_text
from mgfe_lsp.fmt.cli import build_parser, overrides_from
from mgfe_lsp.fmt.config import options_with

CASES = Path(__file__).resolve().parent / "cases"
CASE_FILES = sorted(p for p in CASES.iterdir() if p.suffix in (".mgf", ".mgfe"))


def load(path) -> tuple[str, str, FormatOptions]:
    text = path.read_text(encoding="utf-8")
    flags: list[str] = []
    if text.startswith("# flags:"):
        first, text = text.split("\n", 1)
        flags = shlex.split(first.removeprefix("# flags:"))
    source, sep, expected = text.partition("# output\n")
    assert sep, f"{path.name} has no `# output` line"
    args = build_parser().parse_args([*flags, "case"])
    return source, expected, options_with({}, overrides_from(args))


def test_there_are_cases() -> None:
    assert len(CASE_FILES) >= 8


@pytest.mark.parametrize("path", CASE_FILES, ids=lambda p: p.name)
def test_golden(path) -> None:
    source, expected, options = load(path)
    got = format_text(source, options, path=path.name)
    assert got == expected
    # The expected output is a fixed point: formatting it again changes nothing.
    assert format_text(expected, options, path=path.name) == expected


def test_style_guide_example_is_formatted() -> None:
    doc = (Path(__file__).resolve().parents[2] / "docs" / "style.md").read_text(encoding="utf-8")
    example = doc.split("```mgf\n", 1)[1].split("```", 1)[0]
    assert "\\\n" in example  # it shows a wrapped entity
    assert format_text(example) == example
