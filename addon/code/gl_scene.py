"""A Blender scene as GL state: the lights, a material and the light model in eye space for
the current view (``node_groups/equation/gl_state.py``), what the exports print and the
import's placement inverts (``gl_import``).

The view is the scene camera's (scale left out: GL's eye space is rigid). GL light i is the
i-th GL light of the scene, in the order the look numbers them (``scene_reader``)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import bpy
import numpy as np
from mathutils import Matrix

from ...node_groups.equation import gl_state
from ...node_groups.equation.model import LIGHT_FIELDS, MaterialFeatures, SceneFeatures
from ...node_groups.equation.parameters import MATERIAL_PARAMETERS, SCENE_PARAMETERS, by_name
from ..core import scene_reader, scene_values, storage

_SCENE = by_name(SCENE_PARAMETERS)


def view_matrix(scene: bpy.types.Scene) -> tuple[Matrix, str | None]:
    """Eye → world for the scene camera without its scale, and a note where there is no
    camera (then eye space is world space)."""
    camera = scene.camera
    if camera is None:
        return Matrix.Identity(4), ("the scene has no camera: eye space is taken as world "
                                    "space (eye at the origin looking along −Z)")
    location, rotation, _ = camera.matrix_world.decompose()
    return Matrix.LocRotScale(location, rotation, None), None


def _array(matrix: Matrix) -> np.ndarray:
    return np.array([list(row) for row in matrix], dtype=np.float64)


@dataclass
class SceneState:
    """The scene's GL state for one material: the light model, every GL light (more than
    GL's 8 included, in order) and the material; what GL cannot say is in ``notes``."""

    state: gl_state.GLState
    light_names: list[str]
    features: SceneFeatures
    material_features: MaterialFeatures
    notes: list[str] = field(default_factory=list)


def read(scene: bpy.types.Scene, material: bpy.types.Material | None,
         view_layer: bpy.types.ViewLayer | None = None) -> SceneState:
    """The GL state that lights ``material`` (None: GL's default material) in ``scene``."""
    reading = scene_reader.read_lights(scene)
    eye_to_world, note = view_matrix(scene)
    world_to_eye = _array(eye_to_world.inverted())
    notes = [note] if note else []
    state = gl_state.GLState()
    ambient = storage.get_color(scene, _SCENE["global_ambient"])
    settings = scene.gl_lighting
    state.light_model = {
        "GL_LIGHT_MODEL_AMBIENT": (*ambient, 1.0),
        "GL_LIGHT_MODEL_LOCAL_VIEWER": (float(settings.local_viewer),),
        "GL_LIGHT_MODEL_TWO_SIDE": (float(settings.two_sided),)}
    names = []
    for index, source in enumerate(reading.sources):
        light = source.object.data
        fields = scene_values.light_values(source, LIGHT_FIELDS, view_layer)
        cutoff = math.degrees(light.spot_size * 0.5) if light.type == "SPOT" else 180.0
        state.lights[index] = gl_state.to_eye(source.features.type, dict(fields), cutoff,
                                              world_to_eye)
        names.append(source.object.name)
    features, values = scene_values.material(material, scene.gl_lighting.prune)
    for parameter in MATERIAL_PARAMETERS:
        components = tuple(float(c) for c in np.asarray(values[parameter.name]).reshape(-1))
        state.material[parameter.gl_name] = (*components, 1.0) if parameter.is_color \
            else components
    return SceneState(state, names, reading.features, features, [*notes, *reading.warnings])
