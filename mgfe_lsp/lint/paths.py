"""Path keys without importing the loader (it imports the parser, which a warm run never needs).

`norm` must stay identical to `mgfe_lsp.semantics.loader.norm`; tests/lint checks that it is.
"""

from __future__ import annotations

import os
from pathlib import Path


def norm(path: str | os.PathLike) -> str:
    """The key a file is known by: absolute, normalised, with `/` separators."""
    return Path(os.path.abspath(path)).as_posix()
