"""The GL parameters, their defaults and ranges: one table read by the property
definitions, the panels, the drivers and the tests.

Defaults are GL's (OpenGL ES 1.1 §2.12.2, table "Lighting and color"), except that every
light starts with diffuse and specular 1 (GL gives that only to GL_LIGHT0): each Blender
light is its own light.

Values live as plain custom properties ``gl_<name>`` on the Light, Material and Scene
data-blocks, so that a saved file renders (and animates) the same where the add-on is not
installed: drivers read them with native RNA paths such as ``["gl_diffuse"][0]``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import cast


@dataclass(frozen=True)
class Parameter:
    name: str  # the attribute of X.gl_lighting (a scripting-API contract)
    label: str
    gl_name: str
    default: float | tuple[float, float, float]
    min: float = 0.0
    max: float = 1e9
    soft_max: float = 1.0
    description: str = ""

    @property
    def key(self) -> str:
        """Name of the custom property that stores the value."""
        return f"gl_{self.name}"

    @property
    def is_color(self) -> bool:
        return isinstance(self.default, tuple)

    @property
    def tooltip(self) -> str:
        return f"{self.gl_name}: {self.description}"


def _color(name: str, label: str, gl_name: str, default: float, description: str,
           soft_max: float = 1.0) -> Parameter:
    return Parameter(name, label, gl_name, (default,) * 3, 0.0, 1e9, soft_max, description)


LIGHT_PARAMETERS = (
    _color("ambient", "Ambient", "GL_AMBIENT", 0.0, "ambient intensity a_cli of the light"),
    _color("diffuse", "Diffuse", "GL_DIFFUSE", 1.0, "diffuse intensity d_cli of the light"),
    _color("specular", "Specular", "GL_SPECULAR", 1.0,
           "specular intensity s_cli of the light"),
    Parameter("constant_attenuation", "Constant", "GL_CONSTANT_ATTENUATION", 1.0, 0.0, 1e9,
              2.0, "k_c in att = 1/(k_c + k_l·d + k_q·d²)"),
    Parameter("linear_attenuation", "Linear", "GL_LINEAR_ATTENUATION", 0.0, 0.0, 1e9, 1.0,
              "k_l in att = 1/(k_c + k_l·d + k_q·d²)"),
    Parameter("quadratic_attenuation", "Quadratic", "GL_QUADRATIC_ATTENUATION", 0.0, 0.0,
              1e9, 1.0, "k_q in att = 1/(k_c + k_l·d + k_q·d²)"),
    Parameter("spot_exponent", "Spot Exponent", "GL_SPOT_EXPONENT", 0.0, 0.0, 1e4, 128.0,
              "spot falloff: (−l·s_dir)^exponent inside the cone; GL range 0–128"),
)

MATERIAL_PARAMETERS = (
    _color("emission", "Emission", "GL_EMISSION", 0.0, "emitted colour e_cm"),
    _color("ambient", "Ambient", "GL_AMBIENT", 0.2, "ambient reflectance a_cm"),
    _color("diffuse", "Diffuse", "GL_DIFFUSE", 0.8, "diffuse reflectance d_cm"),
    _color("specular", "Specular", "GL_SPECULAR", 0.0, "specular reflectance s_cm"),
    Parameter("shininess", "Shininess", "GL_SHININESS", 0.0, 0.0, 1e5, 128.0,
              "specular exponent s_rm; GL range 0–128, larger values allowed"),
)

SCENE_PARAMETERS = (
    _color("global_ambient", "Global Ambient", "GL_LIGHT_MODEL_AMBIENT", 0.2,
           "scene ambient a_cs, reflected by every material's ambient colour"),
)


def by_name(parameters: tuple[Parameter, ...]) -> dict[str, Parameter]:
    return {p.name: p for p in parameters}


# Where the equation is evaluated (glShadeModel, plus per-pixel): (identifier, label,
# description), the items of every shading choice the add-on shows.
SHADING_MODES = (
    ("FLAT", "Flat", "GL_FLAT: one colour per face, lit at its centre"),
    ("GOURAUD", "Gouraud", "GL_SMOOTH: lit per vertex, colours interpolated"),
    ("PHONG", "Phong", "Lit per pixel with the interpolated normal"),
)
# An object's own choice: the scene's mode, or one of SHADING_MODES (glShadeModel is state
# set per draw call, so one object can be flat and the next smooth).
OBJECT_SHADING_MODES = (("SCENE", "Scene", "The scene's shading"), *SHADING_MODES)


def _is_number(value: object) -> bool:
    return isinstance(value, (int, float)) and not math.isnan(value)


def raw_problem(parameter: Parameter, raw: object) -> str | None:
    """Why a raw custom-property value cannot be this GL value (a number; a colour: three
    numbers), or None if it can. The add-on never stores such a value, but the properties
    are public and artists edit them; the value then counts as its default."""
    if parameter.is_color:
        # an ID property array has a length and indexes, like a sequence
        fits = (not isinstance(raw, (str, bytes)) and hasattr(raw, "__len__")
                and len(cast(Sequence[object], raw)) == 3
                and all(_is_number(c) for c in cast(Sequence[object], raw)))
        return None if fits else "not a colour of three numbers"
    return None if _is_number(raw) else "not a number"
