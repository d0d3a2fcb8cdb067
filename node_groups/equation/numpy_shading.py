"""Vectorized per-vertex evaluation of the whole equation with numpy: the fast reference and
bake path of GOURAUD/FLAT shading, built from the same expression graph as the node trees.

Lights of the same features are evaluated together: their parameters are stacked along a
leading axis, so one pass of the single-light graph computes every light at once; points
are processed in cache-sized chunks.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from . import model
from .expr import VECTOR, Expr, clamp01, input_, normalize
from .numpy_backend import evaluate

CHUNK = 16384


@dataclass(frozen=True)
class Light:
    """One GL light: its features and its values by :data:`model.LIGHT_FIELDS` name."""

    features: model.LightFeatures
    values: Mapping[str, float | Sequence[float]]


def _unit(normals: np.ndarray) -> np.ndarray:
    """GL_NORMALIZE, once per point: divided by the largest component first, so |n|² can
    neither overflow nor vanish; a zero normal stays zero (unlit, as in the node trees)."""
    squared = np.einsum("ij,ij->i", normals, normals)
    if np.all(np.abs(squared - 1) <= 1e-6):  # already unit, as a mesh's normals are
        return normals
    largest = np.abs(normals).max(axis=-1, keepdims=True)
    scaled = normals / np.where(largest > 0, largest, 1)
    length = np.sqrt(np.einsum("ij,ij->i", scaled, scaled))[:, None]
    return scaled / np.where(length > 0, length, 1)


def _single_light_graph(light: model.LightFeatures, material: model.MaterialFeatures,
                        scene: model.SceneFeatures) -> Expr:
    position = input_("position", VECTOR)
    normal = input_("normal", VECTOR)  # unit: shade() normalizes once for every light
    if scene.local_viewer:
        view = normalize(input_("eye", VECTOR) - position)
    else:
        view = input_("view_axis", VECTOR)
    surface = model.Surface(position=position, normal=normal, view=view)
    return model.light_term(0, light, material, scene, surface)


def shade(positions: np.ndarray, normals: np.ndarray, lights: Sequence[Light],
          material: model.MaterialFeatures, material_values: Mapping[str, object],
          scene: model.SceneFeatures, *, global_ambient=(0.2, 0.2, 0.2), eye=(0.0, 0.0, 0.0),
          view_axis=(0.0, 0.0, 1.0), dtype=np.float32, chunk: int = CHUNK) -> np.ndarray:
    """Lit colours (N, 3) of points, all lights at once (normals of any length; zero: unlit).

    ``scene.lights`` is ignored: ``lights`` says what to build. ``material_values`` maps
    material field names (``diffuse``, ...) to values."""
    positions = np.asarray(positions, dtype=dtype)
    normals = _unit(np.asarray(normals, dtype=dtype).reshape(-1, 3))
    env_common: dict[str, np.ndarray] = {
        f"m_{k}": np.asarray(v, dtype=dtype) for k, v in material_values.items()}
    env_common.update(eye=np.asarray(eye, dtype=dtype),
                      view_axis=np.asarray(view_axis, dtype=dtype),
                      global_ambient=np.asarray(global_ambient, dtype=dtype))

    groups: dict[model.LightFeatures, list[Light]] = {}
    for light in lights:
        groups.setdefault(light.features, []).append(light)
    batches = []
    for features, members in groups.items():
        graph = _single_light_graph(features, material, scene)
        stacked = {}
        for name in features.fields():
            values = np.stack([np.asarray(m.values[name], dtype=dtype) for m in members])
            # (L, 1, 3) for vectors, (L, 1) for floats: broadcast against (chunk, 3) points.
            stacked[f"L0_{name}"] = values[:, None, :] if values.ndim == 2 else values[:, None]
        batches.append((graph, stacked))

    base = model.material_color(model.SceneFeatures(
        global_ambient=scene.global_ambient, clamp=False), material)
    out = np.empty_like(positions)
    for start in range(0, len(positions), chunk):
        p, n = positions[start:start + chunk], normals[start:start + chunk]
        env = env_common | {"position": p, "normal": n}
        color = np.broadcast_to(evaluate([base], env, dtype)[0], p.shape).copy()
        for graph, stacked in batches:
            color += evaluate([graph], env | stacked, dtype)[0].sum(axis=0)
        if scene.clamp:
            color = evaluate([clamp01(input_("c", VECTOR))], {"c": color}, dtype)[0]
        out[start:start + chunk] = color
    return out
