"""Small helpers shared by every layer (light: nothing heavy is imported here)."""

from __future__ import annotations

import gc
import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path


def norm(path: str | os.PathLike) -> str:
    """The key a file is known by: absolute, normalised, with `/` separators."""
    return Path(os.path.abspath(path)).as_posix()


def sniff_mascot(head: str | bytes) -> bool:
    """True when a .mgf file is a Mascot Generic Format peak list (proteomics), not a scene.

    Only the first 4 KB are looked at, and nothing is parsed: this runs on every input file.
    """
    if isinstance(head, bytes):
        head = head[:4096].decode("utf-8", "replace")
    head = head[:4096]
    return "BEGIN IONS" in head or "PEPMASS=" in head


@contextmanager
def gc_paused() -> Iterator[None]:
    """Pause the cyclic garbage collector while building many small acyclic objects.

    Parsing and checking create hundreds of thousands of nodes and records that are never part
    of reference cycles; without this the collector rescans them all again and again (it cost
    more than the checking itself on a 100k-line scene).
    """
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was_enabled:
            gc.enable()
