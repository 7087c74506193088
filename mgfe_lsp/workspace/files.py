"""Safe file access: the workspace root, and reading only regular files inside it.

A scene names other files (`i`, `ies`, `texture`, `ktgridfile`, `albedogridfile`). A scene
is untrusted input (a pull request, a download), so what it names must not make mgfe read,
quote or hang on anything outside its workspace:

- The workspace root of a file is the configured root, else the nearest folder (the file's own
  or above) holding an mgfe configuration (`mgfe.toml`, or `pyproject.toml` with `[tool.mgfe]`)
  or a version-control root (`.git`, `.hg`, `.svn`), else the folder of the file itself (the
  file named on the command line or opened in the editor).
- A path a scene names is admitted only when it is relative and, after resolving every symlink
  (a symlink counts as its target), lies inside the root; `Scope.allow_outside` (the user's
  `--allow-outside-workspace`, never the scanned tree's own configuration) lifts the second
  condition, never the first.
- Only regular files are ever opened: the type is checked with `os.stat` before opening, and
  again with `fstat` on a non-blocking descriptor, so a FIFO cannot hang a read and a device
  (`/dev/zero`) cannot fill memory.
- At most `max_bytes + 1` bytes are read (a `/proc` file reports size 0), before anything
  hashes, decodes or parses the data.

Every function returns the data or a `Refusal` with a reason that names the path and never
its content; a refused file is never parsed, so no message can quote it.
"""

from __future__ import annotations

import os
import re
import stat
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

__all__ = [
    "MAX_FILE_BYTES",
    "Refusal",
    "Scope",
    "find_root",
    "inside",
    "read_bytes",
    "read_head",
    "refusal",
]

#: The largest file mgfe reads (scene, include, IES, grid or texture file).
MAX_FILE_BYTES = 64 * 1024 * 1024
VCS_MARKERS = (".git", ".hg", ".svn")
_TOOL_MGFE = re.compile(rb"^\s*\[\s*tool\s*\.\s*mgfe\s*[\].]", re.M)

# Refusal kinds.
MISSING = "missing"
DIRECTORY = "directory"
ABSOLUTE = "absolute"
OUTSIDE = "outside"
SPECIAL = "special"
TOO_LARGE = "too-large"
UNREADABLE = "unreadable"
#: Why a binary file named as a scene is not checked (an UNREADABLE refusal).
NOT_TEXT = "a binary file, not a scene: not read"


@dataclass(frozen=True, slots=True)
class Refusal:
    """Why a file is not read. `message` names the path's kind of problem, never its content."""

    kind: str
    message: str


@dataclass(frozen=True, slots=True)
class Scope:
    """Where the files one top-level scene names may come from."""

    root: str
    allow_outside: bool = False
    max_bytes: int = MAX_FILE_BYTES


def _real(path: str) -> str:
    return os.path.realpath(path)


def inside(path: str, root: str) -> bool:
    """True when `path`, all symlinks resolved, is `root` or below it."""
    real, top = _real(path), _real(root)
    return real == top or real.startswith(top.rstrip(os.sep) + os.sep)


def _is_workspace_marker(directory: Path) -> bool:
    for name in VCS_MARKERS:
        if os.path.lexists(directory / name):
            return True
    if (directory / "mgfe.toml").is_file():
        return True
    pyproject = directory / "pyproject.toml"
    if pyproject.is_file():
        data = read_bytes(str(pyproject), max_bytes=1024 * 1024)
        return isinstance(data, bytes) and _TOOL_MGFE.search(data) is not None
    return False


def find_root(path: str, configured: str | None = None) -> str:
    """The workspace root of a file: `configured`, else the nearest folder with an mgfe
    configuration or a VCS root, else the file's own folder (a folder is its own start)."""
    if configured:
        return Path(os.path.abspath(configured)).as_posix()
    start = Path(os.path.abspath(path))
    if not start.is_dir():
        start = start.parent
    for d in (start, *start.parents):
        if _is_workspace_marker(d):
            return d.as_posix()
    return start.as_posix()


def _kind_of(mode: int) -> str:
    if stat.S_ISFIFO(mode):
        return "a FIFO (named pipe)"
    if stat.S_ISCHR(mode):
        return "a character device"
    if stat.S_ISBLK(mode):
        return "a block device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


def _too_large(max_bytes: int) -> Refusal:
    return Refusal(TOO_LARGE, f"larger than {max_bytes:,} bytes: not read")


def refusal(path: str, scope: Scope | None = None, *, word: str | None = None) -> Refusal | None:
    """Why `path` (as a scene named it: `word`) may not be read, or None when it may.

    A directory gives a `directory` refusal: callers report it as they see fit.
    """
    try:
        return _refusal(path, scope, word)
    except (ValueError, UnicodeError):  # a NUL byte or a lone surrogate in the name
        return Refusal(MISSING, "not found (not a valid file name)")


def _refusal(path: str, scope: Scope | None, word: str | None) -> Refusal | None:
    if word is not None and (word.startswith(("/", "\\")) or re.match(r"[A-Za-z]:", word)):
        return Refusal(ABSOLUTE, "an absolute path: not read")
    if scope is not None and not scope.allow_outside and not inside(path, scope.root):
        how = "resolves to a place" if os.path.islink(path) else "is"
        return Refusal(OUTSIDE, f"{how} outside the workspace root: not read "
                       "(see `--allow-outside-workspace`)")  # fmt: skip
    try:
        st = os.stat(path)
    except FileNotFoundError:
        return Refusal(MISSING, "not found")
    except NotADirectoryError:
        return Refusal(MISSING, "not found")
    except OSError as e:
        return Refusal(UNREADABLE, f"cannot be read ({e.strerror or type(e).__name__})")
    if stat.S_ISDIR(st.st_mode):
        return Refusal(DIRECTORY, "a directory")
    if not stat.S_ISREG(st.st_mode):
        return Refusal(SPECIAL, f"{_kind_of(st.st_mode)}, not a regular file: not read")
    limit = scope.max_bytes if scope is not None else MAX_FILE_BYTES
    if st.st_size > limit:
        return _too_large(limit)
    return None


_OPEN_FLAGS = (
    os.O_RDONLY
    | getattr(os, "O_NONBLOCK", 0)
    | getattr(os, "O_NOCTTY", 0)
    | getattr(os, "O_CLOEXEC", 0)
    | getattr(os, "O_BINARY", 0)
)


def read_bytes(
    path: str,
    scope: Scope | None = None,
    *,
    word: str | None = None,
    max_bytes: int | None = None,
    truncate: bool = False,
) -> bytes | Refusal:
    """The bytes of a regular file, or why not. With `scope`, the file must lie inside its
    root; without, only the type and size are checked (a file the user named). `truncate`
    returns the first `max_bytes` bytes of a larger file instead of refusing it."""
    limit = max_bytes if max_bytes is not None else (scope.max_bytes if scope else MAX_FILE_BYTES)
    why = refusal(path, scope, word=word)
    if why is not None and not (truncate and why.kind == TOO_LARGE):
        return why
    try:
        # Open the resolved target: the check above was made on it.
        fd = os.open(_real(path), _OPEN_FLAGS)
    except (ValueError, UnicodeError):
        return Refusal(MISSING, "not found (not a valid file name)")
    except OSError as e:
        return Refusal(UNREADABLE, f"cannot be read ({e.strerror or type(e).__name__})")
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):  # replaced since the check
            return Refusal(SPECIAL, f"{_kind_of(st.st_mode)}, not a regular file: not read")
        chunks: list[bytes] = []
        left = limit + 1
        while left > 0:
            try:
                chunk = os.read(fd, min(left, 1 << 20))
            except BlockingIOError:  # pragma: no cover - regular files do not block
                break
            if not chunk:
                break
            chunks.append(chunk)
            left -= len(chunk)
    except OSError as e:
        return Refusal(UNREADABLE, f"cannot be read ({e.strerror or type(e).__name__})")
    finally:
        os.close(fd)
    data = b"".join(chunks)
    if len(data) > limit:
        if truncate:
            return data[:limit]
        return _too_large(limit)
    return data


def read_head(path: str, size: int = 4096) -> bytes | None:
    """The first `size` bytes of a regular file (None for anything else)."""
    data = read_bytes(path, max_bytes=size, truncate=True)
    return data if isinstance(data, bytes) else None


def decode(data: bytes) -> str:
    """Scene text from bytes, invalid UTF-8 kept as surrogate escapes (as the parser does)."""
    return data.decode("utf-8", "surrogateescape")


@dataclass
class Scopes:
    """The scope of each top-level file, from the settings and root discovery (cached)."""

    root: str | None = None
    allow_outside: bool = False
    max_bytes: int = MAX_FILE_BYTES
    #: Per-file settings (a configuration file's keys), consulted when given.
    settings: Callable[[str], tuple[str | None, bool]] | None = None
    _cache: dict[str, Scope] = field(default_factory=dict)

    def __call__(self, path: str) -> Scope:
        hit = self._cache.get(path)
        if hit is None:
            root, allow = self.root, self.allow_outside
            if self.settings is not None:
                cfg_root, cfg_allow = self.settings(path)
                root = root or cfg_root
                allow = allow or cfg_allow
            hit = Scope(find_root(path, root), allow, self.max_bytes)
            self._cache[path] = hit
        return hit
