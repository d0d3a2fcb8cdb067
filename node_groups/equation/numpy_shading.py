"""Vectorized per-vertex evaluation of the whole equation with numpy: the fast reference and
bake path of GOURAUD/FLAT shading, built from the same expression graph as the node trees.

:func:`shade` evaluates :func:`model.material_color` itself, so every term the model has is
here too, with the lights of one kind evaluated together; points are processed in
cache-sized chunks.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike, DTypeLike

from . import model
from .expr import VECTOR, Expr, input_, normalize
from .numpy_backend import evaluate

CHUNK = 16384


@dataclass(frozen=True)
class Light:
    """One GL light: its features and its values by :data:`model.LIGHT_FIELDS` name."""

    features: model.LightFeatures
    values: Mapping[str, ArrayLike]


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


def _surface(scene: model.SceneFeatures) -> model.Surface:
    position = input_("position", VECTOR)
    normal = input_("normal", VECTOR)  # unit: shade() normalizes once for every light
    if scene.local_viewer:
        view = normalize(input_("eye", VECTOR) - position)
    else:
        view = input_("view_axis", VECTOR)
    return model.Surface(position=position, normal=normal, view=view)


PART_NAMES = ("n_dot_l", "cosine", "distance", "attenuation", "spot", "ambient", "diffuse",
              "specular")


def light_parts(positions: np.ndarray, normals: np.ndarray, light: Light,
                material: model.MaterialFeatures, material_values: Mapping[str, ArrayLike],
                scene: model.SceneFeatures, *, eye: ArrayLike = (0.0, 0.0, 0.0),
                view_axis: ArrayLike = (0.0, 0.0, 1.0),
                dtype: DTypeLike = np.float32) -> dict[str, np.ndarray]:
    """The factors of one light's term (:class:`model.LightParts`, by :data:`PART_NAMES`)
    at points (N, 3), evaluated as :func:`shade` evaluates the whole term; ``distance`` is
    absent for a directional light."""
    parts = model.light_parts(0, light.features, material, scene, _surface(scene))
    names = [n for n in PART_NAMES if getattr(parts, n) is not None]
    env: dict[str, ArrayLike] = {f"m_{k}": v for k, v in material_values.items()}
    env |= {f"L0_{k}": v for k, v in light.values.items()}
    env |= dict(position=positions, normal=_unit(np.asarray(normals, dtype=dtype).reshape(-1, 3)),
                eye=eye, view_axis=view_axis)
    count = len(positions)
    values = evaluate([getattr(parts, n) for n in names], env, dtype)
    return {n: np.broadcast_to(v, (count, 3) if getattr(parts, n).kind == VECTOR else (count,))
            for n, v in zip(names, values, strict=True)}


def shade(positions: np.ndarray, normals: np.ndarray, lights: Sequence[Light],
          material: model.MaterialFeatures, material_values: Mapping[str, ArrayLike],
          scene: model.SceneFeatures, *, global_ambient: ArrayLike = (0.2, 0.2, 0.2),
          eye: ArrayLike = (0.0, 0.0, 0.0), view_axis: ArrayLike = (0.0, 0.0, 1.0),
          dtype: DTypeLike = np.float32, chunk: int = CHUNK) -> np.ndarray:
    """Lit colours (N, 3) of points: :func:`model.material_color` evaluated on them (normals
    of any length; zero: unlit), its light sum evaluated by :func:`_light_batches`.

    ``scene.lights`` is ignored: ``lights`` says what to build. ``material_values`` maps
    material field names (``diffuse``, ...) to values."""
    positions = np.asarray(positions, dtype=dtype)
    normals = _unit(np.asarray(normals, dtype=dtype).reshape(-1, 3))
    scene = replace(scene, lights=tuple(light.features for light in lights))
    graph = model.material_color(scene, material, _surface(scene),
                                 light_sum=input_("light_sum", VECTOR))
    batches = _light_batches(lights, material, scene, dtype)
    env: dict[str, ArrayLike] = {f"m_{k}": v for k, v in material_values.items()}
    env |= dict(eye=eye, view_axis=view_axis, global_ambient=global_ambient)
    out = np.empty_like(positions)
    for start in range(0, len(positions), chunk):
        p, n = positions[start:start + chunk], normals[start:start + chunk]
        here = env | {"position": p, "normal": n}
        light_sum = np.zeros_like(p)
        for term, stacked in batches:
            light_sum += evaluate([term], here | stacked, dtype)[0].sum(axis=0)
        (color,) = evaluate([graph], here | {"light_sum": light_sum}, dtype)
        out[start:start + chunk] = np.broadcast_to(color, p.shape)
    return out


def _light_batches(lights: Sequence[Light], material: model.MaterialFeatures,
                   scene: model.SceneFeatures, dtype: DTypeLike
                   ) -> list[tuple[Expr, dict[str, np.ndarray]]]:
    """One :func:`model.light_term` graph per kind of light, with the values of every light
    of that kind stacked along a leading axis, so one evaluation computes them all (numpy's
    cost is per operation: 8 lights of 3 kinds take 3 passes, not 8)."""
    kinds: dict[model.LightFeatures, list[Light]] = {}
    for light in lights:
        kinds.setdefault(light.features, []).append(light)
    batches = []
    for features, members in kinds.items():
        term = model.light_term(0, features, material, scene, _surface(scene))
        stacked = {}
        for name in features.fields():
            values = np.stack([np.asarray(m.values[name], dtype=dtype) for m in members])
            # (L, 1, 3) for vectors, (L, 1) for floats: broadcast against (chunk, 3) points.
            stacked[f"L0_{name}"] = values[:, None, :] if values.ndim == 2 else values[:, None]
        batches.append((term, stacked))
    return batches
