"""Every corpus scene: formatting is stable and keeps the entity stream."""

from __future__ import annotations

from pathlib import Path

import pytest

from mgfe_lsp.fmt import FormatOptions, SyntaxErrorsFound, format_text
from mgfe_lsp.fmt.safety import stream
from mgfe_lsp.syntax.parser import parse

REPO = Path(__file__).resolve().parents[2]
REAL = REPO / "corpus" / "real"
SUFFIXES = (".mgf", ".mgfe")


def _files() -> list[Path]:
    # corpus/real (published scenes) is inside corpus/, so it is covered here.
    return sorted(p for p in (REPO / "corpus").rglob("*") if p.suffix in SUFFIXES)


FILES = _files()


def _read(p: Path) -> str:
    return p.read_bytes().decode("utf-8", "surrogateescape")


@pytest.mark.parametrize("path", FILES, ids=lambda p: f"{p.parent.name}/{p.name}")
@pytest.mark.parametrize("width", [100, 30])
def test_idempotent_and_equivalent(path: Path, width: int) -> None:
    text = _read(path)
    opts = FormatOptions(width=width, force=True)
    once = format_text(text, opts, path=str(path))
    assert format_text(once, opts, path=str(path)) == once
    # Independent of the formatter's own check: same entities, comments, block comments.
    assert stream(parse(once, path=str(path)).nodes) == stream(parse(text, path=str(path)).nodes)


@pytest.mark.parametrize("path", FILES, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_refuses_exactly_the_files_with_errors(path: Path) -> None:
    text = _read(path)
    result = parse(text, path=str(path))
    has_errors = any(d.effective_severity.name == "ERROR" for d in result.diagnostics)
    if has_errors:
        with pytest.raises(SyntaxErrorsFound):
            format_text(text, path=str(path))
    else:
        assert format_text(format_text(text, path=str(path)), path=str(path)) == format_text(
            text, path=str(path)
        )


def test_real_corpus_is_formatted_too() -> None:
    assert any(p.parent == REAL and p.suffix == ".mgf" for p in FILES)
