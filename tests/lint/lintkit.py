"""Constants shared by the linter tests (fixtures live in conftest.py)."""

from __future__ import annotations

from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
CORPUS = REPO / "corpus"
GOLDENS = Path(__file__).resolve().parent / "goldens"
SARIF_SCHEMA = REPO / "tests" / "data" / "sarif-schema-2.1.0.json"

#: A small valid triangle, used to build scenes with one known mistake.
TRIANGLE = "v a =\n  p 0 0 0\nv b =\n  p 1 0 0\nv c =\n  p 0 1 0\nf a b c\n"
