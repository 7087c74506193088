"""Server tests start real `mgfe-lsp` processes: run them after everything else (as pygls'
own suite does), so a quick `pytest -x` reports core failures first."""

from __future__ import annotations

from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    ours = [i for i in items if HERE in Path(str(i.path)).parents]
    if ours:
        rest = [i for i in items if HERE not in Path(str(i.path)).parents]
        items[:] = rest + ours
