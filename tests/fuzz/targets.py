"""One fuzz execution: an input through parser, checker, geometry and formatter, with the
properties every input must keep.

Properties (a violation is a `Problem`, never an exception escaping):
- nothing raises (parse, check, geometry, format, render when `mgfe_lsp.render` exists);
- parse is lossless: the tree's text is the input;
- the whole execution finishes within `TIME_BASE + TIME_PER_KB * size`;
- the formatter either refuses (syntax errors) or returns text that mgfe and mgflib both read
  as the input (its own check raises `UnsafeFormatError` otherwise, which is a finding here),
  and formatting again changes nothing.

The scenes are checked as files of a small workspace (`Workspace`) that holds the files the
generator names: includes, an IES file, a grid, a FIFO, a symlink to `/dev/zero`, a file that
includes itself, and a secret outside the root that must never appear in a message.
"""

from __future__ import annotations

import os
import signal
import time
import traceback
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

TIME_BASE = 5.0  # seconds for any input (geometry of a few primitives, the first imports)
TIME_PER_KB = 1.0
SECRET = "fuzz-secret-6f1d2c"


class Slow(Exception):
    """The execution ran past its time bound."""


@dataclass
class Problem:
    target: str
    kind: str  # "raise", "slow", "roundtrip", "unsafe-format", "not-idempotent", "leak"
    detail: str


@contextmanager
def deadline(seconds: float) -> Iterator[None]:
    """Raise `Slow` when the block uses more than `seconds` of CPU time (user + system):
    CPU time, not wall time, so a machine busy with other work does not make inputs slow."""
    if not hasattr(signal, "setitimer"):
        yield
        return

    def fire(signum: int, frame: object) -> None:
        raise Slow(f"over {seconds:.1f} s of CPU time")

    old = signal.signal(signal.SIGPROF, fire)
    signal.setitimer(signal.ITIMER_PROF, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_PROF, 0)
        signal.signal(signal.SIGPROF, old)


class Workspace:
    """A folder (a VCS root) holding what generated scenes name, and a secret outside it."""

    def __init__(self, base: Path) -> None:
        self.base = base
        self.root = base / "ws"
        r = self.root
        (r / ".git").mkdir(parents=True, exist_ok=True)
        (r / "sub").mkdir(exist_ok=True)
        (base / "outside.mgf").write_text(f"{SECRET} is not a scene\n")
        (r / "inc.mgf").write_text("v ia =\n\tp 0 0 0\nv ib =\n\tp 1 0 0\nv ic =\n\tp 0 1 0\n"
                                   "f ia ib ic\n")  # fmt: skip
        (r / "sub" / "part.mgf").write_text("i ../inc.mgf\nsph ia 0.5\n")
        (r / "self.mgf").write_text("i self.mgf\n")
        (r / "lamp.ies").write_text(IES)
        (r / "fog.grd").write_text("2 1 1\n0.5 0.25\n")
        (r / "tex.png").write_bytes(b"\x89PNG\r\n\x1a\n")
        for name, target in (("zero.mgf", "/dev/zero"), ("leak.mgf", str(base / "outside.mgf"))):
            if not os.path.lexists(r / name):
                os.symlink(target, r / name)
        if hasattr(os, "mkfifo") and not os.path.exists(r / "pipe.mgf"):
            os.mkfifo(r / "pipe.mgf")


IES = """IESNA:LM-63-2002
[TEST] fuzz
TILT=NONE
1 1000 1 3 1 1 2 0.1 0.1 0
1 1 100
0 45 90
0
100 80 0
"""


def _render_module() -> object | None:
    try:
        import mgfe_lsp.render as render  # noqa: PLC0415 - lands separately

        return render if hasattr(render, "preview") else None
    except ImportError:
        return None


def execute(data: bytes, ws: Workspace, *, geometry: bool = True, suffix: str = ".mgf",
            render: bool = False, check: bool = True, again: bool = True
            ) -> list[Problem]:  # fmt: skip
    """Run every target on `data`; return the properties it broke."""
    from mgfe_lsp.fmt import FormatError, UnsafeFormatError, format_text
    from mgfe_lsp.semantics.checker import check_text
    from mgfe_lsp.syntax.parser import parse

    problems: list[Problem] = []
    bound = TIME_BASE + TIME_PER_KB * len(data) / 1024
    path = str(ws.root / f"scene{suffix}")
    stage = "parse"
    try:
        with deadline(bound):
            tree = parse(data, path=path)
            text = data.decode("utf-8", "surrogateescape")
            if tree.to_text() != text:
                problems.append(Problem("parse", "roundtrip", "to_text() differs from the input"))
            stage = "check"
            result = check_text(text, path) if check or geometry else None
            for d in result.diagnostics if result else ():
                if SECRET in d.message:
                    problems.append(Problem("check", "leak", d.message[:200]))
            if geometry and result is not None and result.primitives:
                stage = "geometry"
                from mgfe_lsp.geometry.pipeline import check_primitives

                check_primitives(result.primitives)
            stage = "format"
            try:
                once = format_text(text, path=path)
            except UnsafeFormatError as e:
                problems.append(Problem("format", "unsafe-format", str(e)[:300]))
            except FormatError:
                pass  # refused: syntax errors
            else:
                if again and format_text(once, path=path) != once:
                    problems.append(Problem("format", "not-idempotent", ""))
            mod = _render_module() if render else None
            if mod is not None:
                stage = "render"
                mod.preview(text, path, width=32, height=32)  # type: ignore[attr-defined]
    except Slow as e:
        problems.append(Problem(stage, "slow", f"{e} for {len(data)} bytes"))
    except Exception:  # noqa: BLE001 - every exception is a finding
        problems.append(Problem(stage, "raise", traceback.format_exc(limit=6)[-1500:]))
    return problems


def timed_execute(data: bytes, ws: Workspace, **kw: object) -> tuple[list[Problem], float]:
    t0 = time.perf_counter()
    out = execute(data, ws, **kw)  # type: ignore[arg-type]
    return out, time.perf_counter() - t0
