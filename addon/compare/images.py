"""Pictures of a comparison, drawn with numpy: a heat map of the absolute difference with a
labelled colour bar, and a sheet of all renders side by side with their names. Text comes
from a 3×5 pixel font, so no imaging package is needed.
"""

from __future__ import annotations

import math

import numpy as np

# 3×5 glyphs, rows top to bottom; '1' is a lit pixel.
_GLYPHS = {
    "0": "111 101 101 101 111", "1": "010 110 010 010 111", "2": "111 001 111 100 111",
    "3": "111 001 111 001 111", "4": "101 101 111 001 001", "5": "111 100 111 001 111",
    "6": "111 100 111 101 111", "7": "111 001 001 001 001", "8": "111 101 111 101 111",
    "9": "111 101 111 001 111", ".": "000 000 000 000 010", "-": "000 000 111 000 000",
    "+": "000 010 111 010 000", " ": "000 000 000 000 000", "A": "010 101 111 101 101",
    "B": "110 101 110 101 110", "C": "011 100 100 100 011", "D": "110 101 101 101 110",
    "E": "111 100 110 100 111", "F": "111 100 110 100 100", "G": "011 100 101 101 011",
    "H": "101 101 111 101 101", "I": "111 010 010 010 111", "J": "001 001 001 101 010",
    "K": "101 101 110 101 101", "L": "100 100 100 100 111", "M": "101 111 111 101 101",
    "N": "110 101 101 101 101", "O": "010 101 101 101 010", "P": "110 101 110 100 100",
    "Q": "010 101 101 110 011", "R": "110 101 110 101 101", "S": "011 100 010 001 110",
    "T": "111 010 010 010 010", "U": "101 101 101 101 111", "V": "101 101 101 101 010",
    "W": "101 101 111 111 101", "X": "101 101 010 101 101", "Y": "101 101 010 010 010",
    "Z": "111 001 010 100 111", "/": "001 001 010 100 100", ":": "000 010 000 010 000",
    "(": "010 100 100 100 010", ")": "010 001 001 001 010", "%": "101 001 010 100 101",
    "=": "000 111 000 111 000", "_": "000 000 000 000 111",
}
GLYPH_W, GLYPH_H = 3, 5
_BITMAPS = {c: np.array([[b == "1" for b in row] for row in g.split()], dtype=bool)
            for c, g in _GLYPHS.items()}

# Inferno (matplotlib's perceptually uniform map) at 0, ¼, ½, ¾, 1.
_STOPS = np.array([(0, 0, 4), (87, 16, 110), (188, 55, 84), (249, 142, 9), (252, 255, 164)],
                  dtype=np.float64)
BACKGROUND = (24, 24, 28)
INK = (235, 235, 235)
GAP = 4
LABEL_CHARS = 7  # the colour bar's widest label: "1.2E-03"


def text_width(text: str, scale: int = 1) -> int:
    return max(len(text) * (GLYPH_W + 1) - 1, 0) * scale


def draw_text(canvas: np.ndarray, x: int, y: int, text: str, scale: int = 1,
              color: tuple[int, int, int] = INK) -> None:
    """Draw ``text`` (upper-cased; unknown characters become blanks) with its top-left corner
    at (x, y), clipped to the canvas."""
    height, width = canvas.shape[:2]
    for i, char in enumerate(text.upper()):
        glyph = _BITMAPS.get(char, _BITMAPS[" "])
        glyph = np.repeat(np.repeat(glyph, scale, axis=0), scale, axis=1)
        left = x + i * (GLYPH_W + 1) * scale
        top = y
        gy0, gx0 = max(0, -top), max(0, -left)
        gy1 = min(glyph.shape[0], height - top)
        gx1 = min(glyph.shape[1], width - left)
        if gy1 <= gy0 or gx1 <= gx0:
            continue
        region = canvas[top + gy0:top + gy1, left + gx0:left + gx1]
        region[glyph[gy0:gy1, gx0:gx1]] = color


def colormap(values: np.ndarray) -> np.ndarray:
    """Values in [0, 1] → inferno RGB bytes."""
    t = np.clip(np.nan_to_num(values, nan=1.0), 0.0, 1.0) * (len(_STOPS) - 1)
    low = np.minimum(np.floor(t).astype(int), len(_STOPS) - 2)
    frac = (t - low)[..., None]
    rgb = _STOPS[low] * (1.0 - frac) + _STOPS[low + 1] * frac
    return np.round(rgb).astype(np.uint8)


def label_scale(height: int) -> int:
    return 2 if height >= 150 else 1


def colorbar_width(height: int) -> int:
    """Pixels the colour bar adds to the right of a heat map of this height."""
    scale = label_scale(height)
    return GAP + 10 * scale + GAP + text_width("0" * LABEL_CHARS, scale) + GAP


def format_scale(value: float) -> str:
    return f"{value:.1E}".replace("E-0", "E-").replace("E+0", "E+") if value > 0 else "0"


def heatmap(diff: np.ndarray, vmax: float) -> np.ndarray:
    """(H, W + colorbar_width(H), 3) bytes: the per-pixel largest channel difference on the
    inferno scale 0 … ``vmax`` (brighter = larger; clipped above), then the bar, labelled
    with ``vmax`` at the top and 0 at the bottom."""
    height, width = diff.shape[:2]
    magnitude = diff.max(axis=-1) if diff.ndim == 3 else diff
    vmax = vmax if vmax > 0.0 and math.isfinite(vmax) else 1.0
    scale = label_scale(height)
    canvas = np.empty((height, width + colorbar_width(height), 3), np.uint8)
    canvas[:] = BACKGROUND
    canvas[:, :width] = colormap(magnitude / vmax)
    bar_left, bar_width = width + GAP, 10 * scale
    ramp = np.linspace(1.0, 0.0, height)[:, None].repeat(bar_width, axis=1)
    canvas[:, bar_left:bar_left + bar_width] = colormap(ramp)
    text_left = bar_left + bar_width + GAP
    if height >= 2 * GLYPH_H * scale + 2:
        draw_text(canvas, text_left, 0, format_scale(vmax), scale)
        draw_text(canvas, text_left, height - GLYPH_H * scale, "0", scale)
    return canvas


def sheet_layout(count: int, width: int, height: int) -> tuple[int, int, int, int]:
    """(columns, rows, sheet width, sheet height) of a sheet of ``count`` tiles."""
    columns = max(1, min(count, 4))
    rows = max(1, math.ceil(count / columns))
    band = GLYPH_H * label_scale(height) + 2 * GAP
    return (columns, rows, columns * width + (columns + 1) * GAP,
            rows * (height + band) + GAP)


def sheet(tiles: list[tuple[str, np.ndarray]]) -> np.ndarray:
    """The tiles (label, (H, W, 3) bytes, all the same size) in rows of up to four, each
    named underneath."""
    height, width = tiles[0][1].shape[:2]
    columns, _, sheet_width, sheet_height = sheet_layout(len(tiles), width, height)
    scale = label_scale(height)
    band = GLYPH_H * scale + 2 * GAP
    canvas = np.empty((sheet_height, sheet_width, 3), np.uint8)
    canvas[:] = BACKGROUND
    for index, (label, tile) in enumerate(tiles):
        row, column = divmod(index, columns)
        left = GAP + column * (width + GAP)
        top = GAP + row * (height + band)
        canvas[top:top + height, left:left + width] = tile
        fitting = label[: max(1, (width // scale + 1) // (GLYPH_W + 1))]
        draw_text(canvas, left, top + height + GAP, fitting, scale)
    return canvas
