"""What a comparison produces, as typed records: one per finished render, one per render
left out, and a snapshot of the whole run. ``session`` makes them; ``report`` (the JSON and
HTML files) and ``state`` (the panel) only read them, so neither needs a live session."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from .metrics import Difference


@dataclass(frozen=True)
class RenderResult(Difference):
    """One finished render, its time and its error against the converged reference
    (``metrics.compare``'s numbers, the fields of :class:`metrics.Difference`), and the
    files written for it."""

    name: str
    label: str
    engine: str  # 'CYCLES' | 'EEVEE'
    look: str  # 'PBR' | 'GL'
    role: str  # 'reference' | 'noise' | 'model' | 'engine'
    samples: int
    shading: str | None
    specular_model: str | None
    seconds: float  # the render alone
    prepare_seconds: float  # switching the scene to it first
    exr: str
    png: str
    heatmap: str | None = None
    heatmap_max: float | None = None


@dataclass(frozen=True)
class Skipped:
    name: str
    reason: str


@dataclass(frozen=True)
class Snapshot:
    """The comparison as it stands: what has finished, what was left out and why."""

    scene: str
    out: Path
    status: str  # 'running' | 'completed' | 'cancelled' | 'failed'
    message: str
    resolution: tuple[int, int]
    settings: dict
    results: tuple[RenderResult, ...]
    skipped: tuple[Skipped, ...]
    warnings: tuple[str, ...]
    material_mapping: tuple[dict, ...]
    light_mapping: tuple[dict, ...]
    seconds: float
    sheet_written: bool
    done: int
    total: int
