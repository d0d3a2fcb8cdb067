"""Error of a render against the converged reference, on linear RGB.

RMSE, mean and max absolute error run over every pixel and channel where both images are
finite; ``nonfinite`` counts the render's pixels with a NaN or infinite channel. PSNR takes
1.0 (display white) as the peak and is capped at ``PSNR_CAP`` for identical images, so the
report holds only finite numbers. The relative error is measured where both renders cover
the pixel (alpha ≥ 0.999: no edge or background), against max(|reference|, ``REL_FLOOR``)
so that black pixels do not divide by zero.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

PSNR_CAP = 200.0
REL_FLOOR = 1e-2
COVERED_ALPHA = 0.999


def nonfinite(rgba: np.ndarray) -> int:
    return int((~np.isfinite(rgba)).any(axis=-1).sum())


def difference(render: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """|render − reference| per pixel and channel (RGB), 0 where either is not finite."""
    a = np.asarray(render[..., :3], dtype=np.float64)
    b = np.asarray(reference[..., :3], dtype=np.float64)
    finite = np.isfinite(a) & np.isfinite(b)
    return np.where(finite, np.abs(np.where(finite, a, 0.0) - np.where(finite, b, 0.0)), 0.0)


@dataclass(frozen=True)
class Difference:
    """How far a render is from the reference (``records.RenderResult`` carries it)."""

    rmse: float
    psnr: float
    max_abs: float
    mean_abs: float
    nonfinite: int
    max_rel: float
    covered_pixels: int


def compare(render: np.ndarray, reference: np.ndarray) -> Difference:
    if render.shape != reference.shape:
        raise ValueError(f"render is {render.shape[1]}×{render.shape[0]}, the reference "
                         f"{reference.shape[1]}×{reference.shape[0]}")
    diff = difference(render, reference)
    rmse = float(np.sqrt(np.mean(diff * diff)))
    psnr = PSNR_CAP if rmse == 0.0 else min(PSNR_CAP, -20.0 * math.log10(rmse))
    covered = (render[..., 3] >= COVERED_ALPHA) & (reference[..., 3] >= COVERED_ALPHA)
    covered &= np.isfinite(render).all(axis=-1) & np.isfinite(reference).all(axis=-1)
    if covered.any():
        base = np.maximum(np.abs(reference[..., :3][covered].astype(np.float64)), REL_FLOOR)
        max_rel = float((diff[covered] / base).max())
    else:
        max_rel = 0.0
    return Difference(
        rmse=rmse,
        psnr=float(psnr),
        max_abs=float(diff.max()) if diff.size else 0.0,
        mean_abs=float(diff.mean()) if diff.size else 0.0,
        nonfinite=nonfinite(render),
        max_rel=max_rel,
        covered_pixels=int(covered.sum()),
    )
