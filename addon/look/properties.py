"""``Scene.gl_lighting``, ``Light.gl_lighting``, ``Material.gl_lighting`` and
``Object.gl_lighting``: the scripting API (names are a contract).

Colour and number values are proxies of custom properties (``addon/core/storage.py``), so the
file keeps rendering and animating without the add-on; they are not animatable through this
path: animate ``["gl_<name>"]`` (the panels draw that property, so the I key does so).
Switches that change which terms exist (specular model, two-sided, ...) are ordinary
properties whose update rebuilds the scene's GL trees.
"""

from __future__ import annotations

import math

import bpy

from ...node_groups.equation.parameters import (
    LIGHT_PARAMETERS,
    MATERIAL_PARAMETERS,
    OBJECT_SHADING_MODES,
    SCENE_PARAMETERS,
    SHADING_MODES,
    Parameter,
)
from ..core import storage
from . import material_tree, sync


def _changed(id_: bpy.types.ID) -> None:
    sync.values_changed(id_)


def _proxy(parameter: Parameter):
    def get(self):
        return storage.get_value(self.id_data, parameter)

    def set_(self, value):
        storage.set_value(self.id_data, parameter, value)
        if not self.id_data.is_evaluated:
            _changed(self.id_data)

    common = dict(name=parameter.label, description=parameter.tooltip, get=get, set=set_,
                  options=set())
    if parameter.is_color:
        return bpy.props.FloatVectorProperty(subtype="COLOR", size=3, min=parameter.min,
                                             max=parameter.max, soft_min=0.0,
                                             soft_max=parameter.soft_max, **common)
    return bpy.props.FloatProperty(min=parameter.min, max=parameter.max, soft_min=0.0,
                                   soft_max=parameter.soft_max, **common)


def _rebuild(self, context) -> None:
    _changed(self.id_data)


def _get_tolerance(self) -> float:
    return self.get("tolerance", 0.0)


def _set_tolerance(self, value: float) -> None:
    """NaN has no place in the range (Blender would store it): refused, as GL values are."""
    if math.isnan(value):
        raise ValueError("tolerance cannot be NaN; the value was left unchanged")
    self["tolerance"] = min(max(value, 0.0), 1.0)  # a setter gets the value unclamped


def _with_proxies(name: str, parameters: tuple[Parameter, ...], extra: dict) -> type:
    annotations = {p.name: _proxy(p) for p in parameters} | extra
    return type(name, (bpy.types.PropertyGroup,), {"__annotations__": annotations})


def _node_count(self) -> int:
    return material_tree.node_count(self.id_data)


def _cutoff(self) -> float:
    light = self.id_data
    return 180.0 if light.type != "SPOT" else light.spot_size * 90.0 / 3.141592653589793


SceneSettings = _with_proxies("GL_PG_scene", SCENE_PARAMETERS, {
    "local_viewer": bpy.props.BoolProperty(
        name="Local Viewer", default=False, update=_rebuild,
        description="GL_LIGHT_MODEL_LOCAL_VIEWER: view vector toward the eye at every "
                    "point; off (GL's default): the view's backward axis everywhere"),
    "two_sided": bpy.props.BoolProperty(
        name="Two-Sided", default=False, update=_rebuild,
        description="GL_LIGHT_MODEL_TWO_SIDE: light back faces with the reversed normal; "
                    "off (GL's default): back faces are lit like the front"),
    "specular_model": bpy.props.EnumProperty(
        name="Specular", default="BLINN", update=_rebuild,
        items=[("BLINN", "Blinn", "n·h with the half vector h = normalize(l + v), as GL"),
               ("PHONG", "Phong", "r·v with the mirror vector r = 2(n·l)n − l")],
        description="Specular model"),
    "clamp": bpy.props.BoolProperty(
        name="Clamp", default=True, update=_rebuild,
        description="Clamp the lit colour to [0, 1] per channel as GL does; off keeps HDR"),
    "shading": bpy.props.EnumProperty(
        name="Shading", default="PHONG", update=_rebuild,
        items=SHADING_MODES,
        description="Where the equation is evaluated"),
    "prune": bpy.props.BoolProperty(
        name="Prune", default=True, update=_rebuild,
        description="Build only the terms the scene uses (off: every term of every light, "
                    "for comparing costs); the image is the same either way"),
    "tolerance": bpy.props.FloatProperty(
        name="Tolerance", default=0.0, min=0.0, max=1.0, soft_max=1.0 / 64, precision=5,
        get=_get_tolerance, set=_set_tolerance, update=_rebuild,
        description="Leave a light out of a material where it can add less than this to any "
                    "colour channel of the objects using it (0: exact; lights that add "
                    "exactly nothing, such as a spot missing them, always go)"),
    "term_passes": bpy.props.BoolProperty(
        name="Term Passes", default=False, update=_rebuild,
        description="Write each term, unclamped, to its own colour AOV on every view layer "
                    "(GL Emission, GL Ambient, GL Diffuse, GL Specular) for compositing; "
                    "written by objects lit per pixel"),
    "is_applied": bpy.props.BoolProperty(
        name="Applied", default=False, options={"HIDDEN"},
        description="The GL look is applied to this scene"),
})

LightSettings = _with_proxies("GL_PG_light", LIGHT_PARAMETERS, {
    "mode": bpy.props.EnumProperty(
        name="Mode", default="CLASSIC", update=_rebuild,
        items=[("CLASSIC", "Classic", "The GL values below"),
               ("PHYSICAL", "Physical", "Derived from the light's colour and power so that "
                "a Lambert material matches Cycles' direct lighting: attenuation (0, 0, 1), "
                "diffuse = specular = colour·power/(4π²), sun: colour·strength/π")],
        description="Where the GL light values come from"),
    "spot_cutoff": bpy.props.FloatProperty(
        name="Spot Cutoff", get=_cutoff, options=set(),
        description="GL_SPOT_CUTOFF in degrees: half of the spot's Size (180 for a point)"),
})

MaterialSettings = _with_proxies("GL_PG_material", MATERIAL_PARAMETERS, {
    "node_count": bpy.props.IntProperty(
        name="Nodes", get=_node_count, options=set(),
        description="Nodes the GL look evaluates for this material (groups expanded)"),
})

ObjectSettings = type("GL_PG_object", (bpy.types.PropertyGroup,), {"__annotations__": {
    "shading": bpy.props.EnumProperty(
        name="Shading", default="SCENE", update=_rebuild, items=OBJECT_SHADING_MODES,
        description="Where the equation is evaluated for this object (Scene: the scene's "
                    "Shading)"),
}})

_OWNERS = ((bpy.types.Scene, SceneSettings), (bpy.types.Light, LightSettings),
           (bpy.types.Material, MaterialSettings), (bpy.types.Object, ObjectSettings))


def register() -> None:
    for owner, group in _OWNERS:
        bpy.utils.register_class(group)
        owner.gl_lighting = bpy.props.PointerProperty(type=group)


def unregister() -> None:
    for owner, group in reversed(_OWNERS):
        del owner.gl_lighting
        bpy.utils.unregister_class(group)
