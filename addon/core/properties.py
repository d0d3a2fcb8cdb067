"""``Scene.gl_lighting``, ``Light.gl_lighting``, ``Material.gl_lighting`` and
``Object.gl_lighting``: the scripting API (names are a contract).

Colour and number values are proxies of custom properties (``storage``), so the
file keeps rendering and animating without the add-on; they are not animatable through this
path: animate ``["gl_<name>"]`` (the panels draw that property, so the I key does so).
Switches that change which terms exist (specular model, two-sided, ...) are ordinary
properties whose update rebuilds the scene's GL trees. What Blender calls back (get, set,
update) lives in ``property_callbacks``, which says why it imports no ``bpy``.
"""

from __future__ import annotations

import bpy

from ...node_groups.equation.parameters import (
    LIGHT_PARAMETERS,
    MATERIAL_PARAMETERS,
    OBJECT_SHADING_MODES,
    SCENE_PARAMETERS,
    SHADING_MODES,
    Parameter,
)
from . import property_callbacks as callbacks


def _proxy(parameter: Parameter):
    get, set_ = callbacks.value_accessors(parameter)
    common = dict(name=parameter.label, description=parameter.tooltip, get=get, set=set_,
                  options=set())
    if parameter.is_color:
        return bpy.props.FloatVectorProperty(subtype="COLOR", size=3, min=parameter.min,
                                             max=parameter.max, soft_min=0.0,
                                             soft_max=parameter.soft_max, **common)
    return bpy.props.FloatProperty(min=parameter.min, max=parameter.max, soft_min=0.0,
                                   soft_max=parameter.soft_max, **common)


def _with_proxies(name: str, parameters: tuple[Parameter, ...], extra: dict) -> type:
    annotations = {p.name: _proxy(p) for p in parameters} | extra
    return type(name, (bpy.types.PropertyGroup,), {"__annotations__": annotations})


SceneSettings = _with_proxies("GL_PG_scene", SCENE_PARAMETERS, {
    "local_viewer": bpy.props.BoolProperty(
        name="Local Viewer", default=False, update=callbacks.rebuild,
        description="GL_LIGHT_MODEL_LOCAL_VIEWER: view vector toward the eye at every "
                    "point; off (GL's default): the view's backward axis everywhere"),
    "two_sided": bpy.props.BoolProperty(
        name="Two-Sided", default=False, update=callbacks.rebuild,
        description="GL_LIGHT_MODEL_TWO_SIDE: light back faces with the reversed normal; "
                    "off (GL's default): back faces are lit like the front"),
    "specular_model": bpy.props.EnumProperty(
        name="Specular", default="BLINN", update=callbacks.rebuild,
        items=[("BLINN", "Blinn", "n·h with the half vector h = normalize(l + v), as GL"),
               ("PHONG", "Phong", "r·v with the mirror vector r = 2(n·l)n − l")],
        description="Specular model"),
    "clamp": bpy.props.BoolProperty(
        name="Clamp", default=True, update=callbacks.rebuild,
        description="Clamp the lit colour to [0, 1] per channel as GL does; off keeps HDR"),
    "shading": bpy.props.EnumProperty(
        name="Shading", default="PHONG", update=callbacks.rebuild,
        items=SHADING_MODES,
        description="Where the equation is evaluated"),
    "prune": bpy.props.BoolProperty(
        name="Prune", default=True, update=callbacks.rebuild,
        description="Build only the terms the scene uses (off: every term of every light, "
                    "for comparing costs); the image is the same either way"),
    "tolerance": bpy.props.FloatProperty(
        name="Tolerance", default=0.0, min=0.0, max=1.0, soft_max=1.0 / 64, precision=5,
        get=callbacks.get_tolerance, set=callbacks.set_tolerance, update=callbacks.rebuild,
        description="Leave a light out of a material where it can add less than this to any "
                    "colour channel of the objects using it (0: exact; lights that add "
                    "exactly nothing, such as a spot missing them, always go)"),
    "term_passes": bpy.props.BoolProperty(
        name="Term Passes", default=False, update=callbacks.rebuild,
        description="Write each term, unclamped, to its own colour AOV on every view layer "
                    "(GL Emission, GL Ambient, GL Diffuse, GL Specular) for compositing; "
                    "written by objects lit per pixel"),
    "is_applied": bpy.props.BoolProperty(
        name="Applied", default=False, options={"HIDDEN"},
        description="The GL look is applied to this scene"),
})

LightSettings = _with_proxies("GL_PG_light", LIGHT_PARAMETERS, {
    "mode": bpy.props.EnumProperty(
        name="Mode", default="CLASSIC", update=callbacks.rebuild,
        items=[("CLASSIC", "Classic", "The GL values below"),
               ("PHYSICAL", "Physical", "Derived from the light's colour and power so that "
                "a Lambert material matches Cycles' direct lighting: attenuation (0, 0, 1), "
                "diffuse = specular = colour·power/(4π²), sun: colour·strength/π")],
        description="Where the GL light values come from"),
    "spot_cutoff": bpy.props.FloatProperty(
        name="Spot Cutoff", get=callbacks.spot_cutoff, options=set(),
        description="GL_SPOT_CUTOFF in degrees: half of the spot's Size (180 for a point)"),
})

MaterialSettings = _with_proxies("GL_PG_material", MATERIAL_PARAMETERS, {
    "node_count": bpy.props.IntProperty(
        name="Nodes", get=callbacks.node_count, options=set(),
        description="Nodes the GL look evaluates for this material (groups expanded)"),
})

ObjectSettings = type("GL_PG_object", (bpy.types.PropertyGroup,), {"__annotations__": {
    "shading": bpy.props.EnumProperty(
        name="Shading", default="SCENE", update=callbacks.rebuild, items=OBJECT_SHADING_MODES,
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
