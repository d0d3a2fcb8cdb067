"""The benchmark's settings: sections, light counts, tolerances, the targets, and the run
configuration (``--quick``, ``--repeats``, ``--no-eevee``)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
LIGHT_COUNTS = (1, 2, 4, 8, 16, 32)
EEVEE_COUNTS = (1, 8, 32, 64, 128)  # EEVEE compiles each light count once: fewer, further
TOLERANCES = (0.0, 1 / 4096, 1 / 1024, 1 / 256)
SECTIONS = ("nodes", "render", "lights", "eevee", "prune", "vertex", "apply", "tolerance",
            "scaling")
# Each section's heading in docs/numbers.md (its anchor: the docs link to it).
SECTION_TITLES = {"nodes": "Nodes per material", "render": "Render time",
                  "lights": "Lights in Cycles", "eevee": "Lights in EEVEE",
                  "prune": "Pruned against full trees", "vertex": "Per-vertex shading",
                  "apply": "Apply and live updates", "tolerance": "Tolerance",
                  "scaling": "Scaling"}
# The performance targets, for 8 lights: GL ≤ 1.25 × floor, GL ≤ Workbench, PBR ≥ 25 × GL.
FLOOR_LIMIT, PBR_LIMIT = 1.25, 25.0
FAIR_FLOOR_LIMIT = 2.0  # against the fair floor (the long-term goal is 1.25)

Json = dict[str, Any]


@dataclass
class Config:
    repeats: int = 5
    quick: bool = False
    eevee: bool = True
    light_counts: tuple[int, ...] = LIGHT_COUNTS
    eevee_counts: tuple[int, ...] = EEVEE_COUNTS
    vertices: int = 1_000_000
    apply_objects: int = 1000
    apply_materials: int = 100
    pbr_samples: int = 128
    timeout_s: float = 3600.0

    @classmethod
    def make(cls, quick: bool, repeats: int | None, eevee: bool) -> Config:
        if quick:  # same scenes and resolution (the targets need them), fewer runs
            return cls(repeats=repeats or 2, quick=True, eevee=eevee,
                       eevee_counts=(1, 8, 32), vertices=250_000, timeout_s=1800.0)
        return cls(repeats=repeats or 5, eevee=eevee)
