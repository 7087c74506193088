"""PNG encoding without an imaging library (zlib only), so a preview imports nothing heavy;
animations (APNG, GIF) go through pillow."""

from __future__ import annotations

import struct
import zlib

import numpy as np


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def encode_png(image: np.ndarray, level: int = 6) -> bytes:
    """8-bit RGB (H, W, 3) to PNG bytes."""
    img = np.ascontiguousarray(image, dtype=np.uint8)
    h, w = img.shape[:2]
    raw = np.zeros((h, w * 3 + 1), dtype=np.uint8)  # filter byte 0 on each row
    raw[:, 1:] = img.reshape(h, w * 3)
    head = struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)
    return (
        b"\x89PNG\r\n\x1a\n"
        + _chunk(b"IHDR", head)
        + _chunk(b"IDAT", zlib.compress(raw.tobytes(), level))
        + _chunk(b"IEND", b"")
    )


def decode_png(data: bytes) -> np.ndarray:
    """Read back what `encode_png` writes (8-bit RGB, filter 0); for tests and tools."""
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos = 8
    idat = b""
    w = h = 0
    while pos < len(data):
        (n,) = struct.unpack(">I", data[pos : pos + 4])
        kind = data[pos + 4 : pos + 8]
        body = data[pos + 8 : pos + 8 + n]
        if kind == b"IHDR":
            w, h = struct.unpack(">II", body[:8])
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw = np.frombuffer(zlib.decompress(idat), dtype=np.uint8).reshape(h, w * 3 + 1)
    return raw[:, 1:].reshape(h, w, 3).copy()


def encode_animation(frames: list[np.ndarray], path_or_format: str, fps: float) -> bytes:
    """Frames to APNG (`png`/`apng`) or GIF bytes through pillow."""
    import io

    from PIL import Image

    fmt = "GIF" if path_or_format.lower().endswith("gif") else "PNG"
    images = [Image.fromarray(np.ascontiguousarray(f, dtype=np.uint8)) for f in frames]
    buf = io.BytesIO()
    duration = int(round(1000.0 / fps))
    images[0].save(
        buf, format=fmt, save_all=True, append_images=images[1:], duration=duration, loop=0
    )
    return buf.getvalue()
