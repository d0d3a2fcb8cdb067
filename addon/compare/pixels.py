"""Pixels in and out without packages Blender lacks: 32-bit EXRs are read back through
``bpy.data.images`` (linear floats), PNGs are written by a small zlib encoder.

Arrays are top row first, shape (H, W, C), as image files store them; Blender's own
``Image.pixels`` start at the bottom row.
"""

from __future__ import annotations

import struct
import zlib
from pathlib import Path

import bpy
import numpy as np


def read_image(path: Path) -> np.ndarray:
    """The RGBA floats of an image file, (H, W, 4) float32. The data-block ``images.load``
    makes is removed again, so reading leaves nothing in the file."""
    image = bpy.data.images.load(str(path), check_existing=False)
    try:
        width, height = image.size
        if width == 0 or height == 0:
            raise OSError(f"cannot read {path}: Blender sees an empty image")
        buffer = np.empty(width * height * 4, dtype=np.float32)
        image.pixels.foreach_get(buffer)
    finally:
        bpy.data.images.remove(image)
    return buffer.reshape(height, width, 4)[::-1].copy()


def _chunk(kind: bytes, data: bytes) -> bytes:
    return (struct.pack(">I", len(data)) + kind + data
            + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))


def write_png(path: Path, rgb: np.ndarray) -> None:
    """An 8-bit RGB PNG of ``rgb`` (H, W, 3) uint8, top row first."""
    rgb = np.ascontiguousarray(rgb, dtype=np.uint8)
    height, width = rgb.shape[:2]
    rows = np.concatenate([np.zeros((height, 1), np.uint8), rgb.reshape(height, width * 3)],
                          axis=1)  # filter byte 0 (None) before every row
    header = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    data = (b"\x89PNG\r\n\x1a\n" + _chunk(b"IHDR", header)
            + _chunk(b"IDAT", zlib.compress(rows.tobytes(), 6)) + _chunk(b"IEND", b""))
    path.write_bytes(data)


def png_size(path: Path) -> tuple[int, int]:
    """(width, height) from a PNG's header."""
    with open(path, "rb") as file:
        head = file.read(24)
    if head[:8] != b"\x89PNG\r\n\x1a\n":
        raise OSError(f"{path} is not a PNG")
    return struct.unpack(">II", head[16:24])


def srgb_encode(linear: np.ndarray) -> np.ndarray:
    """The sRGB transfer function (IEC 61966-2-1) of values clipped to [0, 1]."""
    x = np.clip(linear, 0.0, 1.0)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1.0 / 2.4) - 0.055)


def to_bytes(rgba: np.ndarray, view_transform: str) -> np.ndarray:
    """8-bit RGB of linear RGBA: 'RAW' writes the values themselves (a GL framebuffer),
    'STANDARD' encodes them for an sRGB display. Non-finite pixels become magenta, so they
    show."""
    rgb = np.asarray(rgba[..., :3], dtype=np.float64)
    bad = ~np.isfinite(rgb).all(axis=-1)
    rgb = np.where(np.isfinite(rgb), rgb, 0.0)
    encoded = srgb_encode(rgb) if view_transform == "STANDARD" else np.clip(rgb, 0.0, 1.0)
    out = np.round(encoded * 255.0).astype(np.uint8)
    out[bad] = (255, 0, 255)
    return out
