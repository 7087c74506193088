"""Shared test set-up: tests import helpers (oracle, bench generators, per-folder kits) by name.

Tests run with `--import-mode=importlib` (test files in different folders may share a name), so
the folders that hold helper modules are put on sys.path here.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
for extra in (HERE, HERE / "bench", *(p for p in HERE.iterdir() if p.is_dir())):
    if str(extra) not in sys.path:
        sys.path.insert(0, str(extra))


# CI runs must not depend on luck: the same examples every run (locally hypothesis explores).
from hypothesis import settings  # noqa: E402

settings.register_profile("ci", derandomize=True, print_blob=True)
if os.environ.get("CI"):
    settings.load_profile("ci")
