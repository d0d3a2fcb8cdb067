"""The GL lighting state as glLight / glMaterial / glLightModel / glShadeModel hold it: the one
table of GL names, sizes and GL's own initial values (OpenGL 1.5 §2.14.2 / ES 1.1 §2.12.2,
table "Lighting and color") that the GL calls writer, the GL calls parser, the generated
shaders' uniforms and their ``.json`` read.

Positions and directions are in eye space, as GL keeps them: GL_POSITION and
GL_SPOT_DIRECTION are transformed by the modelview matrix when they are set (§2.14.1); the
eye sits at the origin and looks along −Z. :func:`to_eye` and :func:`from_eye` convert a
light between the model's world-space fields (``model.LIGHT_FIELDS``) and this state.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from .model import LightType
from .parameters import LIGHT_PARAMETERS, MATERIAL_PARAMETERS, Parameter

GLValues = dict[str, tuple[float, ...]]
MAX_LIGHTS = 8  # GL_MAX_LIGHTS: at least 8, and the GL_LIGHT0 … GL_LIGHT7 that gl.h names


@dataclass(frozen=True)
class GLValue:
    """One value of glLight / glMaterial / glLightModel: its GL name, how many components
    the *v call reads, GL's initial value, and the model field it feeds (None: geometry)."""

    gl_name: str
    size: int
    initial: tuple[float, ...]
    field: str | None = None
    is_color: bool = False

    @property
    def uniform_suffix(self) -> str:
        """GL_SPOT_DIRECTION → "spot_direction"."""
        return self.gl_name.removeprefix("GL_").lower()


def _from_parameter(parameter: Parameter) -> GLValue:
    """A colour reads RGBA (alpha 1), a number one value; the initial value is GL's."""
    if isinstance(parameter.default, tuple):
        return GLValue(parameter.gl_name, 4, (*parameter.default, 1.0), parameter.name, True)
    return GLValue(parameter.gl_name, 1, (parameter.default,), parameter.name)


# glLight: the colours, attenuations and spot exponent of parameters.py, and the geometry.
LIGHT_VALUES: dict[str, GLValue] = {v.gl_name: v for v in (
    *(_from_parameter(p) for p in LIGHT_PARAMETERS),
    GLValue("GL_POSITION", 4, (0.0, 0.0, 1.0, 0.0)),
    GLValue("GL_SPOT_DIRECTION", 3, (0.0, 0.0, -1.0)),
    GLValue("GL_SPOT_CUTOFF", 1, (180.0,)),
)}
# GL gives diffuse and specular 1 to GL_LIGHT0 only, 0 to the others (parameters.py gives
# every light 1, since each Blender light is its own): what a text that does not set them
# means.
_DARK_BY_DEFAULT = ("GL_DIFFUSE", "GL_SPECULAR")

MATERIAL_VALUES: dict[str, GLValue] = {v.gl_name: v for v in map(_from_parameter,
                                                                   MATERIAL_PARAMETERS)}
LIGHT_MODEL_VALUES: dict[str, GLValue] = {v.gl_name: v for v in (
    GLValue("GL_LIGHT_MODEL_AMBIENT", 4, (0.2, 0.2, 0.2, 1.0), "global_ambient", True),
    GLValue("GL_LIGHT_MODEL_LOCAL_VIEWER", 1, (0.0,)),
    GLValue("GL_LIGHT_MODEL_TWO_SIDE", 1, (0.0,)),
)}
# glShadeModel of each shading (Phong has no GL 1.x call: GL lights per vertex), and back
SHADE_MODEL_OF = {"FLAT": "GL_FLAT", "GOURAUD": "GL_SMOOTH", "PHONG": "GL_SMOOTH"}
SHADING_OF = {"GL_SMOOTH": "GOURAUD", "GL_FLAT": "FLAT"}


def initial_light(index: int) -> GLValues:
    """GL_LIGHT<index> as GL initializes it."""
    values = {name: v.initial for name, v in LIGHT_VALUES.items()}
    if index != 0:
        for name in _DARK_BY_DEFAULT:
            values[name] = (0.0, 0.0, 0.0, 1.0)
    return values


@dataclass
class GLState:
    """The lighting state of a GL context (the parts the look models)."""

    light_model: GLValues = field(default_factory=lambda: {
        name: v.initial for name, v in LIGHT_MODEL_VALUES.items()})
    lights: dict[int, GLValues] = field(default_factory=dict)  # the enabled lights
    material: GLValues = field(default_factory=lambda: {
        name: v.initial for name, v in MATERIAL_VALUES.items()})
    shade_model: str = "GL_SMOOTH"


# --- uniform names: one per GL value, named after it ---------------------------------------

def light_uniform(index: int, gl_name: str) -> str:
    """u_light0_diffuse, u_light0_position, u_light0_spot_cutoff, …"""
    return f"u_light{index}_{LIGHT_VALUES[gl_name].uniform_suffix}"


def material_uniform(gl_name: str) -> str:
    """u_material_shininess, …"""
    return f"u_material_{MATERIAL_VALUES[gl_name].uniform_suffix}"


def light_model_uniform(gl_name: str) -> str:
    """u_light_model_ambient"""
    return f"u_{LIGHT_MODEL_VALUES[gl_name].uniform_suffix}"


def uniform_values(state: GLState) -> dict[str, list[float] | float]:
    """Every uniform a generated shader may declare, with its value in ``state``: colours as
    RGB (the shaders light RGB), GL_POSITION as the 4 components GL keeps."""
    out: dict[str, list[float] | float] = {}

    def put(name: str, value: GLValue, given: tuple[float, ...]) -> None:
        values = given[:3] if value.is_color else given
        out[name] = [float(c) for c in values] if len(values) > 1 else float(values[0])

    ambient = "GL_LIGHT_MODEL_AMBIENT"  # the switches are features, not uniforms
    put(light_model_uniform(ambient), LIGHT_MODEL_VALUES[ambient], state.light_model[ambient])
    for gl_name, value in MATERIAL_VALUES.items():
        put(material_uniform(gl_name), value, state.material[gl_name])
    for index, light in sorted(state.lights.items()):
        for gl_name, value in LIGHT_VALUES.items():
            put(light_uniform(index, gl_name), value, light[gl_name])
    return out


# --- world-space model fields <-> eye-space GL values --------------------------------------

def _unit(v: np.ndarray) -> np.ndarray:
    length = float(np.sqrt(v @ v))
    return v / length if length > 0 else v


def to_eye(light_type: LightType, fields: Mapping[str, ArrayLike], cutoff_degrees: float,
           world_to_eye: np.ndarray) -> GLValues:
    """The GL values of one light from its world-space model fields (``position``, ``axis``
    and the colours, attenuations and spot exponent by :data:`model.LIGHT_FIELDS` name),
    its GL_SPOT_CUTOFF, and the rigid view matrix (world → eye, 4×4)."""
    values: GLValues = {}
    for gl_name, value in LIGHT_VALUES.items():
        if value.field is not None:
            raw = np.asarray(fields[value.field], dtype=np.float64).reshape(-1)
            values[gl_name] = (*map(float, raw), 1.0) if value.is_color else (float(raw[0]),)
    rotation, translation = world_to_eye[:3, :3], world_to_eye[:3, 3]
    if light_type == "SUN":  # w = 0: the direction toward the light
        axis = _unit(rotation @ np.asarray(fields["axis"], dtype=np.float64))
        values["GL_POSITION"] = (*map(float, axis), 0.0)
    else:
        position = rotation @ np.asarray(fields["position"], dtype=np.float64) + translation
        values["GL_POSITION"] = (*map(float, position), 1.0)
    if light_type == "SPOT":  # a Blender spot shines along its −Z, GL's spot direction
        direction = -_unit(rotation @ np.asarray(fields["axis"], dtype=np.float64))
        values["GL_SPOT_DIRECTION"] = tuple(map(float, direction))
        values["GL_SPOT_CUTOFF"] = (float(cutoff_degrees),)
    else:
        values["GL_SPOT_DIRECTION"] = LIGHT_VALUES["GL_SPOT_DIRECTION"].initial
        values["GL_SPOT_CUTOFF"] = (180.0,)
    return values


@dataclass(frozen=True)
class WorldLight:
    """Where a GL light goes in the world, and what kind of Blender light it becomes."""

    type: LightType
    position: np.ndarray | None  # point and spot
    axis: np.ndarray | None  # unit +Z of the light object: toward a sun, against a spot
    cutoff_degrees: float
    notes: tuple[str, ...] = ()


def from_eye(values: GLValues, eye_to_world: np.ndarray, name: str) -> WorldLight:
    """The inverse of :func:`to_eye` for the geometry of GL light ``name`` (GL_LIGHT0, …)."""
    rotation, translation = eye_to_world[:3, :3], eye_to_world[:3, 3]
    x, y, z, w = values["GL_POSITION"]
    cutoff = values["GL_SPOT_CUTOFF"][0]
    notes: list[str] = []
    if w == 0.0:
        if cutoff != 180.0:
            notes.append(f"{name} is directional with GL_SPOT_CUTOFF {cutoff:g}: a sun has no "
                         "cone, imported without it")
        axis = _unit(rotation @ np.array([x, y, z]))
        return WorldLight("SUN", None, axis, 180.0, tuple(notes))
    position = rotation @ (np.array([x, y, z]) / w) + translation
    if cutoff == 180.0:
        return WorldLight("POINT", position, None, 180.0, tuple(notes))
    direction = _unit(rotation @ np.asarray(values["GL_SPOT_DIRECTION"], dtype=np.float64))
    return WorldLight("SPOT", position, -direction, cutoff, tuple(notes))
