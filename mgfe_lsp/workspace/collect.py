"""The files a run works on: the scenes that paths name, shared by mgfe-lint and mgfe-fmt.

A directory is walked in sorted order; which names it collects and which directories it skips
is the configuration's say (a `Selection`: mgfe-lint's `Resolver`). Files are only ever opened
through `files`, so a symlink out of the tree or a FIFO is skipped, never read.
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

from mgfe_lsp.util import looks_binary, norm, sniff_mascot
from mgfe_lsp.workspace import files as safe_files


class Selection(Protocol):
    """Which files a directory walk collects."""

    def prunes(self, directory: str) -> bool:
        """Whether the walk skips this directory (an absolute posix path) and all below it."""
        ...

    def collects(self, path: str) -> bool:
        """Whether a file met in a directory is collected (a file named on the command line
        always is)."""
        ...


@dataclass
class Inputs:
    files: list[str] = field(default_factory=list)  # absolute posix paths, sorted
    overlays: dict[str, str] = field(default_factory=dict)
    skipped: list[tuple[str, str]] = field(default_factory=list)  # (path, reason)
    missing: list[str] = field(default_factory=list)
    #: stdin held a peak list: answered with a note, like a named one (not "no scene found").
    stdin_skipped: bool = False


BINARY = "binary file, not a scene"


def not_a_scene(path: str) -> str | None:
    """Why a collected file is not checked as a scene (a peak list, a binary file), or None."""
    head = safe_files.read_head(path, 8192)  # regular files only: a FIFO must not block here
    if head is None:
        return None  # the checker reports files it cannot read
    if path.lower().endswith(".mgf") and sniff_mascot(head):
        return "Mascot Generic Format peak list, not a scene"
    if looks_binary(head):
        return BINARY
    return None


def is_mascot(path: str, text: str | None = None) -> bool:
    """A `.mgf` that is a Mascot Generic Format peak list (proteomics), not a scene."""
    if not path.lower().endswith(".mgf"):
        return False
    if text is None:
        head: str | bytes | None = safe_files.read_head(path)  # a FIFO must not block here
        if head is None:
            return False
    else:
        head = text[:4096]
    return sniff_mascot(head)


def collect(
    paths: Iterable[str],
    selection: Selection,
    *,
    stdin_text: str | None = None,
    stdin_filename: str | None = None,
) -> Inputs:
    out = Inputs()
    found: set[str] = set()
    named: set[str] = set()
    for raw in paths:
        if raw == "-":
            name = norm(stdin_filename or "stdin.mgf")
            text = stdin_text or ""
            if is_mascot(name, text):
                out.skipped.append((name, "Mascot Generic Format peak list, not a scene"))
                out.stdin_skipped = True
                continue
            out.overlays[name] = text
            found.add(name)
            continue
        p = norm(raw)
        if os.path.isdir(p):
            for f in _walk(p, selection):
                # A symlink out of the tree, a FIFO: skipped, never opened.
                why = safe_files.refusal(f, safe_files.Scope(p))
                if why is None:
                    found.add(f)
                else:
                    out.skipped.append((f, why.message))
        elif os.path.exists(p):
            # Named explicitly: linted whatever its name and the excludes (a device or FIFO is
            # reported by the checker, never opened for a blocking read).
            found.add(p)
            named.add(p)
        else:
            out.missing.append(raw)
    for f in sorted(found):
        reason = None if f in out.overlays else not_a_scene(f)
        if reason == BINARY and f in named:
            reason = None  # named: a finding of its own (MG411), not a skipped walk entry
        if reason:
            out.skipped.append((f, reason))
        else:
            out.files.append(f)
    return out


def _walk(root: str, selection: Selection) -> Iterable[str]:
    for dirpath, dirnames, filenames in os.walk(root):
        base = Path(dirpath).as_posix()
        dirnames[:] = sorted(d for d in dirnames if not selection.prunes(f"{base}/{d}"))
        for name in sorted(filenames):
            path = f"{base}/{name}"
            if selection.collects(path):
                yield path
