"""Small helpers shared by every layer (light: nothing heavy is imported here)."""

from __future__ import annotations

import gc
import os
import re
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from functools import cache
from pathlib import Path


def norm(path: str | os.PathLike[str]) -> str:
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


#: Code points a terminal acts on or hides: C0 and C1 controls, DEL, line and paragraph
#: separators, bidirectional overrides and isolates (they reorder what is shown). Tab is kept:
#: code frames expand it. Lone surrogates (bytes that were not UTF-8, decoded with
#: `surrogateescape`) are escaped too.
_UNSAFE = (
    *range(0x09), *range(0x0A, 0x20), 0x7F, *range(0x80, 0xA0), 0x2028, 0x2029,
    *range(0x202A, 0x202F), *range(0x2066, 0x206A), *range(0xD800, 0xE000),
)  # fmt: skip


def _escaped(c: int) -> str:
    if 0xDC80 <= c <= 0xDCFF:  # a byte that was not UTF-8
        return f"\\x{c - 0xDC00:02x}"
    return f"\\x{c:02x}" if c < 0x100 else f"\\u{c:04x}"


_ESCAPES = {c: _escaped(c) for c in _UNSAFE}
_UNSAFE_RE = re.compile(
    "[\x00-\x08\x0a-\x1f\x7f-\x9f\u2028\u2029\u202a-\u202e\u2066-\u2069\ud800-\udfff]"
)


def printable(text: str) -> str:
    """`text` with every control character, bidi override and invalid byte spelled out (`\\x1b`,
    `\\xff`, `\\u202e`), so that scene text shown in a message or a code frame can neither drive
    the terminal nor make the output invalid UTF-8. Plain text is returned as is (fast path)."""
    if (text.isascii() and text.isprintable()) or _UNSAFE_RE.search(text) is None:
        return text
    return text.translate(_ESCAPES)


def looks_binary(head: bytes) -> bool:
    """True when the first bytes of a file are not text: more than a tenth of them (and more
    than eight) are NUL, other control bytes or not UTF-8. A scene with a stray NUL or a few
    Latin-1 letters stays a scene (its mistakes are reported where they are)."""
    head = head[:8192]
    if not head:
        return False
    text = head.decode("utf-8", "surrogateescape")
    if len(head) == 8192:  # the cut may split a UTF-8 sequence
        text = text[:-3]
    bad = sum(1 for c in text if (c < " " and c not in "\t\n\r\f\v") or "\udc80" <= c <= "\udcff")
    return bad > 8 and bad * 10 > len(text)


@cache
def package_version() -> str:
    # importlib.metadata parses METADATA with the email package (~10 ms of imports, a twentieth
    # of a warm run); a wheel's `NAME-VERSION.dist-info` directory already names the version.
    for entry in sys.path:
        try:
            names = os.listdir(entry or ".")
        except OSError:
            continue
        for name in names:
            if name.startswith("mgfe-") and name.endswith(".dist-info"):
                found = name[len("mgfe-") : -len(".dist-info")]
                if found and "-" not in found:  # `-` only separates name and version
                    return found
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("mgfe")
    except PackageNotFoundError:  # pragma: no cover - running from a source tree
        return "0+unknown"


def to_bytes(text: str) -> bytes:
    """UTF-8 bytes of document text: bytes the decoder escaped come back as they were, and a
    lone surrogate (text from an editor or the API can hold one) is written as its 3-byte
    form instead of raising."""
    try:
        return text.encode("utf-8", "surrogateescape")
    except UnicodeEncodeError:
        return text.encode("utf-8", "surrogatepass")
