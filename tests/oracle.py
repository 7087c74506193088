"""Radiance as an oracle: run the real mgflib-based tools shipped inside the pyradiance wheel.

pyradiance bundles Radiance's executables in a ``bin`` folder next to its ``__init__.py`` (the
package itself calls it ``pyradiance.anci.BINPATH``). We locate that folder with
``importlib.util.find_spec`` so that nothing is imported (pyradiance's import pulls in numpy and
its C extensions) and nothing about the local machine is hard-coded.

``mgf2rad`` is the strictest practical reference: it runs every mgflib context handler and adds
its own material check (MG_EBADMAT for reflectance/transmittance sums outside [0, 1]).
"""

from __future__ import annotations

import importlib.util
import os
import shutil
import signal
import subprocess
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[1]
VERDICTS_TSV = REPO_ROOT / "tests" / "data" / "mgflib-verdicts.tsv"


class OracleUnavailable(RuntimeError):
    """Raised when a Radiance binary is needed but pyradiance is not installed."""


@dataclass(frozen=True)
class Verdict:
    """Outcome of one run of a Radiance tool on a scene file."""

    ok: bool  # exit status 0, no crash, no time-out
    returncode: int | None  # None when the process was killed for running too long
    stderr: str
    crashed: bool  # killed by a signal (mgflib segfaults on include cycles and `xf -a`)
    timed_out: bool  # mgflib loops for ever on an unbalanced include
    stdout: str = ""  # only kept by mgfilt_run


def _package_dir() -> Path | None:
    """The installed pyradiance package folder, found without importing it."""
    try:
        spec = importlib.util.find_spec("pyradiance")
    except (ImportError, ValueError):
        return None
    if spec is None:
        return None
    if spec.submodule_search_locations:
        return Path(next(iter(spec.submodule_search_locations)))
    return Path(spec.origin).parent if spec.origin else None


def radiance_bin(name: str) -> Path | None:
    """Path of the Radiance executable ``name`` bundled with pyradiance, or None."""
    pkg = _package_dir()
    if pkg is None:
        return None
    for candidate in (pkg / "bin" / name, pkg / "bin" / f"{name}.exe"):
        if candidate.is_file() and os.access(candidate, os.X_OK):
            return candidate
    return None


def _radiance_env() -> dict[str, str]:
    """Environment in which Radiance tools find each other (mgf2rad runs ies2rad) and lamp.tab."""
    env = dict(os.environ)
    pkg = _package_dir()
    if pkg is not None:
        env["PATH"] = os.pathsep.join([str(pkg / "bin"), env.get("PATH", "")])
        env["RAYPATH"] = os.pathsep.join([".", str(pkg / "lib"), env.get("RAYPATH", "")])
    return env


def _run(cmd: list[str], cwd: Path, timeout: float, keep_stdout: bool) -> Verdict:
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        proc = subprocess.Popen(
            cmd,
            cwd=cwd,
            env=_radiance_env(),
            stdin=subprocess.DEVNULL,
            stdout=out if keep_stdout else subprocess.DEVNULL,
            stderr=err,
            start_new_session=True,  # so a hung run can be killed with its children
        )
        timed_out = False
        try:
            proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            timed_out = True
            try:
                os.killpg(proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            proc.wait()
        out.seek(0)
        err.seek(0)
        stdout = out.read().decode("utf-8", "replace") if keep_stdout else ""
        stderr = err.read().decode("utf-8", "replace")
    rc = None if timed_out else proc.returncode
    crashed = rc is not None and rc < 0
    return Verdict(
        ok=rc == 0,
        returncode=rc,
        stderr=stderr,
        crashed=crashed,
        timed_out=timed_out,
        stdout=stdout,
    )


def _run_on_file(
    tool: str,
    args: Sequence[str],
    path: Path,
    timeout: float,
    keep_stdout: bool,
    isolate: bool,
    root: Path | None,
) -> Verdict:
    exe = radiance_bin(tool)
    if exe is None:
        raise OracleUnavailable(f"{tool}: pyradiance is not installed")
    path = Path(path).resolve()
    if not isolate:
        return _run([str(exe), *args, path.name], path.parent, timeout, keep_stdout)
    # Work in a copy of the tree: mgf2rad runs ies2rad, which writes <name>.rad/.dat into the
    # working directory, and a cached .rad would hide later errors.
    top = Path(root).resolve() if root is not None else path.parent
    rel = path.parent.relative_to(top)
    with tempfile.TemporaryDirectory(prefix="mgfe-oracle-") as tmp:
        copy = Path(tmp) / "tree"
        shutil.copytree(top, copy, symlinks=True)
        return _run([str(exe), *args, path.name], copy / rel, timeout, keep_stdout)


def mgf2rad_verdict(
    path: Path, timeout: float = 10, *, isolate: bool = True, root: Path | None = None
) -> Verdict:
    """Run ``mgf2rad`` on ``path`` with the file's directory as working directory.

    Includes resolve relative to that directory. With ``isolate`` (the default) the run happens in
    a temporary copy of ``root`` (default: the file's directory), so nothing is written next to
    the scene; pass ``root`` when includes climb out of the file's own directory with ``../``.
    """
    return _run_on_file("mgf2rad", (), path, timeout, False, isolate, root)


def mgfilt_run(
    args: Sequence[str],
    path: Path,
    timeout: float = 10,
    *,
    isolate: bool = True,
    root: Path | None = None,
) -> Verdict:
    """Run ``mgfilt <args…> <file>`` (for example ``["2"]`` or ``["v,p,f,xf"]``), keeping stdout."""
    return _run_on_file("mgfilt", list(args), path, timeout, True, isolate, root)


def _unescape(text: str) -> str:
    """Expand the TSV's two escapes, ``\\n`` and ``\\t``."""
    return text.replace("\\n", "\n").replace("\\t", "\t")


def _preamble(header_lines: list[str]) -> str:
    """Read the shared preamble from the TSV header (``v a = / p 0 0 0, v b = / …``)."""
    for line in header_lines:
        if "preamble" in line and "):" in line:
            spec = line.split("):", 1)[1].strip()
            entries = [entry.strip() for entry in spec.split(",")]
            lines = [part.strip() for entry in entries for part in entry.split(" / ")]
            return "".join(f"{ln}\n" for ln in lines if ln)
    raise ValueError("mgflib-verdicts.tsv: no preamble line in the header")


def verdict_cases(tsv: Path = VERDICTS_TSV) -> list[tuple[str, str, str]]:
    """The mgflib verdict cases as (case as written in the TSV, mgflib code, full file text)."""
    header: list[str] = []
    cases: list[tuple[str, str, str]] = []
    preamble: str | None = None
    columns: list[str] | None = None
    for raw in tsv.read_text(encoding="utf-8").splitlines():
        if columns is None:
            if raw.startswith("#"):
                header.append(raw)
                continue
            columns = raw.split("\t")
            preamble = _preamble(header)
            continue
        if not raw.strip():
            continue
        row = dict(zip(columns, raw.split("\t"), strict=False))
        case = row["case"]
        cases.append((case, row["mgflib_code"], f"{preamble}{_unescape(case)}\n"))
    return cases


def expected_ok(code: str) -> bool:
    """TSV code → accepted? ``0`` is accepted; any other number and ``CRASH`` are rejections."""
    return code.strip() == "0"
