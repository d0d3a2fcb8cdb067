"""The Blender-free arithmetic of baking: which texel centres each UV triangle covers (with
their barycentric coordinates), padding the texels outside every face, and the sRGB decode.

Texel (i, j) of a W×H image has its centre at UV ((i + ½)/W, (j + ½)/H); row j = 0 is
v = 0, the bottom row, as Blender stores image pixels. Sampling at texel centres is what a
renderer does when it reads the texture at those UVs (no filter jitter, unlike Cycles'
bake).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# A texel centre on a triangle's edge belongs to it (both triangles of a shared edge may
# claim it; one keeps it): a tolerance in barycentric units.
EDGE_EPS = 1e-9
# Triangles whose UV area is below this (in texels²) cover no texel centre of their own.
MIN_AREA = 1e-12


@dataclass(frozen=True)
class Texels:
    """Covered texel centres: flat index j·W + i, the triangle that covers it, and the
    barycentric weights (K, 3) of the centre in that triangle's corners."""

    index: np.ndarray
    triangle: np.ndarray
    weights: np.ndarray  # float64


def rasterize(uv: np.ndarray, width: int, height: int, chunk: int = 1 << 21) -> Texels:
    """The texel centres inside the UV triangles ``uv`` (T, 3, 2), each texel once, in no
    particular order.
    ``chunk`` bounds the candidate texels examined at a time (memory)."""
    uv = np.asarray(uv, dtype=np.float64).reshape(-1, 3, 2)
    # In texel units the centre of texel i sits at coordinate i.
    p = uv * np.array([width, height], dtype=np.float64) - 0.5
    a, e1, e2 = p[:, 0], p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    det = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    low = np.ceil(p.min(axis=1) - 1e-7).astype(np.int64)
    high = np.floor(p.max(axis=1) + 1e-7).astype(np.int64)
    low = np.maximum(low, 0)
    high = np.minimum(high, [width - 1, height - 1])
    size = np.maximum(high - low + 1, 0)
    counts = np.where(np.abs(det) > MIN_AREA, size[:, 0] * size[:, 1], 0)

    found_index, found_triangle, found_weights = [], [], []
    bounds = np.cumsum(counts)
    start_triangle = 0
    while start_triangle < len(counts):
        base = bounds[start_triangle - 1] if start_triangle else 0
        stop = max(int(np.searchsorted(bounds, base + chunk, side="right")),
                   start_triangle + 1)
        span = slice(start_triangle, stop)
        local = counts[span]
        triangle = np.repeat(np.arange(start_triangle, stop), local)
        if len(triangle):
            first = np.cumsum(local) - local
            offset = np.arange(len(triangle)) - np.repeat(first, local)
            columns = size[triangle, 0]
            x = low[triangle, 0] + offset % columns
            y = low[triangle, 1] + offset // columns
            qx, qy = x - a[triangle, 0], y - a[triangle, 1]
            d = det[triangle]
            w1 = (qx * e2[triangle, 1] - qy * e2[triangle, 0]) / d
            w2 = (e1[triangle, 0] * qy - e1[triangle, 1] * qx) / d
            w0 = 1.0 - w1 - w2
            inside = (w0 >= -EDGE_EPS) & (w1 >= -EDGE_EPS) & (w2 >= -EDGE_EPS)
            found_index.append((y * width + x)[inside])
            found_triangle.append(triangle[inside])
            found_weights.append(np.stack([w0, w1, w2], axis=-1)[inside])
        start_triangle = stop
    if not found_index:
        return Texels(np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros((0, 3)))
    index = np.concatenate(found_index)
    # A texel claimed twice (a shared edge) keeps one claim: the last write wins, no sort.
    owner = np.empty(width * height, dtype=np.int64)
    owner[index] = np.arange(len(index))
    kept = np.flatnonzero(owner[index] == np.arange(len(index)))
    return Texels(index[kept], np.concatenate(found_triangle)[kept],
                  np.concatenate(found_weights)[kept])


_NEIGHBOURS = [(dy, dx) for dy in (-1, 0, 1) for dx in (-1, 0, 1) if dy or dx]


def _shifted(array: np.ndarray, dy: int, dx: int) -> np.ndarray:
    """array moved by (dy, dx), zero-filled at the border (no wrap-around)."""
    out = np.zeros_like(array)
    h, w = array.shape[:2]
    out[max(dy, 0):h + min(dy, 0), max(dx, 0):w + min(dx, 0)] = \
        array[max(-dy, 0):h + min(-dy, 0), max(-dx, 0):w + min(-dx, 0)]
    return out


def dilate(image: np.ndarray, covered: np.ndarray, passes: int) -> tuple[np.ndarray,
                                                                           np.ndarray]:
    """Grow the covered region by up to ``passes`` texel rings: each uncovered texel next
    to covered ones takes the mean of its covered 8-neighbours (the bake margin)."""
    image = image.copy()
    covered = covered.copy()
    for _ in range(passes):
        if covered.all():
            break
        total = np.zeros_like(image)
        count = np.zeros(covered.shape, dtype=np.float64)
        weight = covered.astype(np.float64)
        for dy, dx in _NEIGHBOURS:
            total += _shifted(image * weight[..., None], dy, dx)
            count += _shifted(weight, dy, dx)
        ring = ~covered & (count > 0)
        if not ring.any():
            break
        image[ring] = total[ring] / count[ring][:, None]
        covered = covered | ring
    return image, covered


def fill(image: np.ndarray, covered: np.ndarray) -> np.ndarray:
    """Every uncovered texel from the covered ones around it, however far (push-pull: a
    coverage-weighted image pyramid, read back coarse to fine), so that no mip level mixes
    in an unbaked value."""
    if covered.all() or not covered.any():
        return image.copy()
    h, w = covered.shape
    # push: halve until one texel, weighting each texel by its coverage
    levels = [(image * covered[..., None], covered.astype(np.float64))]
    while levels[-1][1].shape[0] > 1 or levels[-1][1].shape[1] > 1:
        color, weight = levels[-1]
        ph, pw = color.shape[0] % 2, color.shape[1] % 2
        color = np.pad(color, ((0, ph), (0, pw), (0, 0)))
        weight = np.pad(weight, ((0, ph), (0, pw)))
        color = color.reshape(color.shape[0] // 2, 2, color.shape[1] // 2, 2, -1).sum((1, 3))
        weight = weight.reshape(weight.shape[0] // 2, 2, weight.shape[1] // 2, 2).sum((1, 3))
        levels.append((color, weight))
    # pull: a texel without coverage takes its parent's mean
    color, weight = levels[-1]
    mean = color / np.maximum(weight, 1e-30)[..., None]
    for color, weight in reversed(levels[:-1]):
        parent = np.repeat(np.repeat(mean, 2, axis=0), 2, axis=1)[:color.shape[0],
                                                                   :color.shape[1]]
        own = color / np.maximum(weight, 1e-30)[..., None]
        mean = np.where((weight > 0)[..., None], own, parent)
    out = image.copy()
    out[~covered] = mean[:h, :w][~covered]
    return out


def pad(image: np.ndarray, covered: np.ndarray, margin: int = 16) -> np.ndarray:
    """The texels outside every face: ``margin`` rings from their neighbours, the rest from
    the image pyramid (:func:`fill`)."""
    image, covered = dilate(image, covered, margin)
    return fill(image, covered)


def interpolate(values: np.ndarray, corners: np.ndarray, texels: Texels) -> np.ndarray:
    """Per-corner ``values`` (C, k) at the texel centres: Σ w_i · values[corner_i] over the
    covering triangle's corners (``corners``: (T, 3) corner indices)."""
    picked = corners[texels.triangle]
    weights = texels.weights.astype(values.dtype)
    out = weights[:, :1] * values[picked[:, 0]]
    for k in (1, 2):
        out += weights[:, k:k + 1] * values[picked[:, k]]
    return out


def srgb_decode(encoded: np.ndarray) -> np.ndarray:
    """IEC 61966-2-1 sRGB → linear: the value a colour-managed display shows as ``encoded``."""
    encoded = np.asarray(encoded)
    return np.where(encoded <= 0.04045, encoded / 12.92,
                    ((np.maximum(encoded, 0.04045) + 0.055) / 1.055) ** 2.4)
