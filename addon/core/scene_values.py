"""The current values of the GL inputs, read from Blender data as the source groups' drivers
read them (``node_groups/sources.py``), for the numpy evaluator: what the live look shows at
this frame, computed without a renderer (the bake)."""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import bpy
import numpy as np
from mathutils import Matrix
from numpy.typing import ArrayLike

from ...node_groups.equation.model import MaterialFeatures
from ...node_groups.equation.numpy_shading import Light
from ...node_groups.equation.parameters import (
    LIGHT_PARAMETERS,
    MATERIAL_PARAMETERS,
    SCENE_PARAMETERS,
    by_name,
)
from ...node_groups.equation.physical import gl_color_from_physical
from ...node_groups.sources import LightSource
from ...node_groups.visibility import renders_now
from . import ownership, scene_reader, storage

_LIGHT = by_name(LIGHT_PARAMETERS)
_COLORS = ("ambient", "diffuse", "specular")


def _unit_z_axis(matrix: Matrix) -> np.ndarray:
    """A world matrix's +Z axis, normalized as the driver does (zero stays zero)."""
    axis = np.array(matrix.col[2][:3], dtype=np.float64)
    return axis / max(float(np.sqrt(axis @ axis)), 1e-30)


# What a Physical light's source group gives for its GL-only fields: no ambient, the
# inverse-square law (0, 0, 1), no spot exponent.
_PHYSICAL: dict[str, ArrayLike] = {
    "ambient": (0.0, 0.0, 0.0), "constant_attenuation": 0.0, "linear_attenuation": 0.0,
    "quadratic_attenuation": 1.0, "spot_exponent": 0.0}


def light_values(source: LightSource, names: Iterable[str],
                 view_layer: bpy.types.ViewLayer | None = None) -> dict[str, ArrayLike]:
    """The light's fields ``names`` (of :data:`model.LIGHT_FIELDS`); with ``view_layer``,
    its colours as that view layer renders them at this frame (0 for a light hidden from
    it, no diffuse or specular with that ray visibility off), without: as where it
    renders (culling's bound, which must hold in every view layer and frame)."""
    data, matrix = source.object.data, source.matrix_world
    values: dict[str, ArrayLike] = {}
    for name in names:
        if name == "position":
            values[name] = np.array(matrix.translation, dtype=np.float64)
        elif name == "axis":
            values[name] = _unit_z_axis(matrix)
        elif name == "cos_cutoff":
            values[name] = math.cos(data.spot_size * 0.5) if data.type == "SPOT" else -1.0
        elif source.mode == "PHYSICAL" and name in _PHYSICAL:
            values[name] = _PHYSICAL[name]
        elif source.mode == "PHYSICAL":  # diffuse and specular
            values[name] = gl_color_from_physical(data.type, tuple(data.color), data.energy,
                                                  getattr(data, "exposure", 0.0))
        else:
            values[name] = storage.get_value(data, _LIGHT[name])
        if name in _COLORS and view_layer is not None:  # as the colour's driver does
            values[name] = np.asarray(values[name], dtype=np.float64) * renders_now(
                source.object, source.visibility, name, source.gates, view_layer)
    return values


def light(source: LightSource, view_layer: bpy.types.ViewLayer | None = None) -> Light:
    """The light as its source group lights: its features and the values they read
    (``view_layer``: as in :func:`light_values`)."""
    return Light(source.features, light_values(source, source.features.fields(), view_layer))


@dataclass(frozen=True)
class View:
    """GL's eye: its position (local viewer) and the eye-space +Z axis in world space."""

    eye: np.ndarray
    axis: np.ndarray


def view(scene: bpy.types.Scene) -> View:
    """The scene camera's view, as a render sees it (the camera must exist)."""
    camera = scene.camera
    return View(np.array(camera.matrix_world.translation, dtype=np.float64),
                _unit_z_axis(camera.matrix_world))


def global_ambient(scene: bpy.types.Scene) -> np.ndarray:
    return np.array(storage.get_value(scene, SCENE_PARAMETERS[0]), dtype=np.float64)


def material(material: bpy.types.Material | None, prune: bool
             ) -> tuple[MaterialFeatures, dict[str, ArrayLike]]:
    """The features and values a slot lights with: its material's when the GL look is on
    it, GL's default material otherwise (as the per-vertex groups do)."""
    if material is None or not ownership.is_applied(material):
        return (scene_reader.default_material_features(),
                {p.name: p.default for p in MATERIAL_PARAMETERS})
    return scene_reader.material_features(material, prune), material_values(material)


def material_values(material: bpy.types.Material) -> dict[str, ArrayLike]:
    """The material's GL values by :data:`model.MATERIAL_FIELDS` name."""
    return {p.name: storage.get_value(material, p) for p in MATERIAL_PARAMETERS}
