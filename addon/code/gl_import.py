"""GL calls into the scene: the text is parsed first (``gl_calls_parser``: a parse error
changes nothing), then each value a call sets is placed. GL_LIGHTi becomes the i-th GL light
of the scene, created where missing (starting at GL's initial values for GL_LIGHTi) and
placed from GL_POSITION / GL_SPOT_DIRECTION for the current view; glMaterial sets the
active object's active material; glLightModel the scene; glShadeModel the scene's shading.
What cannot be placed is listed in the outcome."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import bpy
import numpy as np
from mathutils import Matrix, Vector
from numpy.typing import ArrayLike

from ...node_groups.equation import gl_state
from ...node_groups.equation.gl_calls_parser import GLCalls, parse
from ...node_groups.equation.parameters import (
    LIGHT_PARAMETERS,
    MATERIAL_PARAMETERS,
    SCENE_PARAMETERS,
    Parameter,
)
from .. import look
from ..core import scene_reader, storage
from ..core.reporting import Outcome
from .gl_scene import view_matrix

_GEOMETRY = ("GL_POSITION", "GL_SPOT_DIRECTION", "GL_SPOT_CUTOFF")


@dataclass
class ImportOutcome(Outcome):
    """What the import set: the lights (by name), those it created, the material."""

    lights: list[str] = field(default_factory=list)
    created: list[str] = field(default_factory=list)
    material: str | None = None

    def summary(self) -> str:
        parts = [f"{len(self.lights)} light(s)" + (f" ({len(self.created)} new)"
                                                   if self.created else "")]
        if self.material:
            parts.append(f"material '{self.material}'")
        return "GL calls imported: " + ", ".join(parts)


def import_calls(scene: bpy.types.Scene, text: str,
                 active: bpy.types.Object | None) -> ImportOutcome:
    """Place the calls of ``text`` into ``scene`` (``active``: the object whose active
    material glMaterial sets). Raises ``GLCallsError`` before changing anything."""
    calls = parse(text)
    outcome = ImportOutcome(skipped=list(calls.notes))
    if calls.ignored:
        outcome.warnings.append("not lighting state, ignored: " + ", ".join(calls.ignored))
    eye_to_world, note = view_matrix(scene)
    if note and any(name in values for values in calls.lights.values() for name in _GEOMETRY):
        outcome.warnings.append(note)
    on = calls.lights_on()
    for index in sorted(set(calls.lights) | set(calls.enabled)):
        if index not in on and index in calls.lights:
            outcome.skipped.append(f"GL_LIGHT{index} is set up but not enabled: not imported")
    for index in on:
        _place_light(scene, index, calls.lights.get(index, {}), eye_to_world, outcome)
    _place_light_model(scene, calls, outcome)
    if calls.material:
        _place_material(active, calls.material, outcome)
    if calls.shade_model is not None:
        scene.gl_lighting.shading = gl_state.SHADING_OF[calls.shade_model]
    if scene.gl_lighting.is_applied:
        look.update(scene)
    return outcome


def _set(id_: bpy.types.ID, parameter: Parameter, given: tuple[float, ...], what: str,
         outcome: Outcome) -> None:
    value = given[:3] if parameter.is_color else given[0]
    stored = storage.validated(parameter, value)
    if stored != (tuple(value) if isinstance(value, tuple) else value):
        outcome.warnings.append(f"{what} {parameter.gl_name} {_shown(given)} is outside the "
                                f"add-on's range: set to {_shown(stored)}")
    storage.set_value(id_, parameter, stored)


def _shown(value) -> str:
    values = value if isinstance(value, tuple) else (value,)
    return "(" + ", ".join(f"{v:g}" for v in values) + ")" if len(values) > 1 else \
        f"{values[0]:g}"


def _new_light(scene: bpy.types.Scene, index: int, light_type: str,
               existing: list[bpy.types.Object]) -> bpy.types.Object:
    """A light named to sort after the scene's GL lights, so that it is GL light ``index``
    (the look numbers lights by name)."""
    name = f"GL_LIGHT{index}"
    if existing and name <= existing[-1].name:
        name = f"{existing[-1].name} GL_LIGHT{index}"
    data = bpy.data.lights.new(name, light_type)
    obj = bpy.data.objects.new(name, data)
    scene.collection.objects.link(obj)
    return obj


def _current_geometry(obj: bpy.types.Object, eye_to_world: Matrix) -> gl_state.GLValues:
    """The light's GL_POSITION, GL_SPOT_DIRECTION and GL_SPOT_CUTOFF now (eye space)."""
    light = obj.data
    world_to_eye = np.array([list(row) for row in eye_to_world.inverted()])
    matrix = obj.matrix_world
    axis = np.array(matrix.col[2][:3])
    fields: dict[str, ArrayLike] = {p.name: p.default for p in LIGHT_PARAMETERS}
    fields |= {"position": np.array(matrix.translation),
               "axis": axis / max(float(np.linalg.norm(axis)), 1e-30)}
    cutoff = math.degrees(light.spot_size * 0.5) if light.type == "SPOT" else 180.0
    light_type = scene_reader.GL_TYPES.get(light.type, "POINT")
    values = gl_state.to_eye(light_type, fields, cutoff, world_to_eye)
    return {name: values[name] for name in _GEOMETRY}


def _place_light(scene: bpy.types.Scene, index: int, given: gl_state.GLValues,
                 eye_to_world: Matrix, outcome: ImportOutcome) -> None:
    name = f"GL_LIGHT{index}"
    existing = scene_reader.gl_light_objects(scene)
    obj = existing[index] if index < len(existing) else None
    if obj is not None and obj.data.type not in scene_reader.GL_TYPES:
        outcome.skipped.append(f"{name}: '{obj.name}' is a {obj.data.type.lower()} light, "
                               "which has no GL counterpart: not changed")
        return
    values = dict(given)
    if obj is None:
        values = gl_state.initial_light(index) | values
    elif any(n in values for n in _GEOMETRY):
        values = _current_geometry(obj, eye_to_world) | values
    world = None
    if any(n in values for n in _GEOMETRY):
        world = gl_state.from_eye(values, np.array([list(r) for r in eye_to_world]), name)
        outcome.skipped.extend(world.notes)
    if obj is None:
        assert world is not None  # a new light has every value
        obj = _new_light(scene, index, world.type, existing)
        outcome.created.append(obj.name)
    elif obj.data.users > 1:
        obj.data = obj.data.copy()  # the values are this light's, not its data's other users
        outcome.warnings.append(f"'{obj.name}' shared its light data: it has its own now")
    light = obj.data
    if world is not None:
        if light.type != world.type:
            light.type = world.type
        _place(obj, world)
    parameters = [p for p in LIGHT_PARAMETERS if p.gl_name in values]
    if parameters:
        light.gl_lighting.mode = "CLASSIC"
    for parameter in parameters:
        _set(light, parameter, values[parameter.gl_name], name, outcome)
    outcome.lights.append(obj.name)


def _place(obj: bpy.types.Object, world: gl_state.WorldLight) -> None:
    location, rotation, scale = obj.matrix_world.decompose()
    if world.position is not None:
        location = Vector(world.position)
    if world.axis is not None:  # the light's +Z: toward a sun, against a spot's direction
        rotation = Vector(world.axis).to_track_quat("Z", "Y")
    obj.matrix_world = Matrix.LocRotScale(location, rotation, scale)
    if world.type == "SPOT":
        obj.data.spot_size = math.radians(2.0 * world.cutoff_degrees)


def _place_light_model(scene: bpy.types.Scene, calls: GLCalls, outcome: Outcome) -> None:
    settings = scene.gl_lighting
    model = calls.light_model
    if "GL_LIGHT_MODEL_AMBIENT" in model:
        _set(scene, SCENE_PARAMETERS[0], model["GL_LIGHT_MODEL_AMBIENT"], "the light model",
             outcome)
    if "GL_LIGHT_MODEL_LOCAL_VIEWER" in model:
        settings.local_viewer = model["GL_LIGHT_MODEL_LOCAL_VIEWER"][0] != 0.0
    if "GL_LIGHT_MODEL_TWO_SIDE" in model:
        settings.two_sided = model["GL_LIGHT_MODEL_TWO_SIDE"][0] != 0.0
    if calls.lights or calls.material:  # GL's own equation
        if settings.specular_model != "BLINN":
            settings.specular_model = "BLINN"
            outcome.warnings.append("specular set to Blinn, the one GL computes")
        if not settings.clamp:
            settings.clamp = True
            outcome.warnings.append("clamp turned on: GL clamps every lit colour")


def _place_material(active: bpy.types.Object | None, given: gl_state.GLValues,
                    outcome: ImportOutcome) -> None:
    material = active.active_material if active is not None else None
    if material is None and active is not None and hasattr(active.data, "materials"):
        material = bpy.data.materials.new("GL Material")
        active.data.materials.append(material)
        outcome.warnings.append(f"'{active.name}' had no material: 'GL Material' created")
    if material is None:
        outcome.skipped.append("glMaterial: there is no active object with materials to set")
        return
    for parameter in MATERIAL_PARAMETERS:
        if parameter.gl_name in given:
            _set(material, parameter, given[parameter.gl_name], f"material '{material.name}'",
                 outcome)
    outcome.material = material.name
