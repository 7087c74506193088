"""The command-line front ends start numpy with one BLAS thread unless the user chose otherwise.

OpenBLAS starts a thread per core at import, which costs a small scene's cold lint about a
third of its CPU for matrices of 3x3 and 4x4 (see `mgfe_lsp._blas`). Each probe is a new
process, so numpy is imported after the front end, as the installed scripts do.
"""

from __future__ import annotations

import os
import subprocess
import sys

import pytest
from lintkit import REPO

_PROBE = """
import importlib, sys
importlib.import_module(sys.argv[1])
import numpy
threads = [l for l in open("/proc/self/status") if l.startswith("Threads:")][0].split()[1]
import os
print(os.environ.get("OPENBLAS_NUM_THREADS"), threads)
"""

FRONT_ENDS = ["mgfe_lsp.lint.cli", "mgfe_lsp.fmt.cli", "mgfe_lsp.server.app"]


def _probe(module: str, **env: str) -> tuple[str, int]:
    full = {**os.environ, "PYTHONPATH": str(REPO), **env}
    if "OPENBLAS_NUM_THREADS" not in env:
        full.pop("OPENBLAS_NUM_THREADS", None)
    p = subprocess.run([sys.executable, "-c", _PROBE, module], env=full,
                       capture_output=True, text=True, timeout=120)  # fmt: skip
    assert p.returncode == 0, p.stderr
    setting, threads = p.stdout.split()
    return setting, int(threads)


@pytest.mark.skipif(not os.path.exists("/proc/self/status"), reason="needs Linux /proc")
@pytest.mark.parametrize("module", FRONT_ENDS)
def test_front_end_starts_numpy_with_one_thread(module):
    assert _probe(module) == ("1", 1)


def test_the_users_setting_is_kept():
    setting, _ = _probe("mgfe_lsp.lint.cli", OPENBLAS_NUM_THREADS="2")
    assert setting == "2"


def test_the_library_leaves_the_setting_alone():
    setting, _ = _probe("mgfe_lsp.api")
    assert setting == "None"
