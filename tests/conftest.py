"""Shared test set-up: tests import helpers (oracle, bench generators) by module name."""

from __future__ import annotations

import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
for extra in (HERE, HERE / "bench"):
    if str(extra) not in sys.path:
        sys.path.insert(0, str(extra))
