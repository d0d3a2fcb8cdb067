"""Checks of the term passes against the float64 reference."""

from __future__ import annotations

import exact_render
import numpy as np
from scenes import GLScene

PASSES = {"emission": "GL Emission", "ambient": "GL Ambient", "diffuse": "GL Diffuse",
          "specular": "GL Specular"}


MATERIAL = dict(emission=(0.05, 0.1, 0.02), ambient=(0.3, 0.35, 0.4), diffuse=(0.6, 0.5, 0.45),
                specular=(0.7, 0.7, 0.8), shininess=16.0)


def _aov(channels: dict[str, np.ndarray], name: str) -> np.ndarray:
    found = []
    for c in "RGB":
        keys = [k for k in channels if k.endswith(f"{name}.{c}")]
        assert keys, f"no pass {name} in {sorted(channels)}"
        found.append(channels[keys[0]])
    return np.stack(found, axis=-1)


def _only(term: str, values: dict = MATERIAL) -> dict:
    """A material's values with every term but ``term`` set to 0."""
    return {key: values.get(key, 0.0) if key in (term, "shininess") else (0.0, 0.0, 0.0)
            for key in ("emission", "ambient", "diffuse", "specular", "shininess")}


def _check_passes(s: GLScene, material: str, tmp_path, min_pixels: int = 200):
    """Every pass of ``material`` against the reference of its one term, unclamped; returns
    the render and each pass's comparison."""
    path = tmp_path / "passes.exr"
    render = exact_render.render(s.scene, path)  # raises on Cycles' SVM stack error
    channels = exact_render.read_exr(path)
    values = dict(s.materials[material])
    comparisons = {}
    for term, name in PASSES.items():
        s.materials[material] = _only(term, values)
        comparison = s.compare(exact_render.Render(_aov(channels, name), render.alpha,
                                                   render.position, render.normal), clamp=False)
        print(f"{name}: max abs error {comparison.max_error:.3g}")
        comparison.assert_matches(tolerance=1e-4, min_pixels=min_pixels)
        comparisons[name] = comparison
    s.materials[material] = values
    return render, comparisons
