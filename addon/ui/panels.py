"""Properties-editor panels "GL Lighting" in the Scene, Light (Object Data) and Material tabs.

Values are drawn through their custom property ``["gl_<name>"]`` once it exists, so the I key
animates the path the drivers read (and the panel keeps working on files where the property
was made by hand); before that, through the ``gl_lighting`` proxy, whose first write creates
the property. Drawing never writes data.
"""

from __future__ import annotations

import bpy

from ...node_groups.equation.gl_state import MAX_LIGHTS
from ...node_groups.equation.parameters import (
    LIGHT_PARAMETERS,
    MATERIAL_PARAMETERS,
    SCENE_PARAMETERS,
    Parameter,
    by_name,
)
from .. import look
from ..code import ui as code_ui
from ..compare import ui as compare_ui
from ..core import ownership, scene_reader
from ..look import sync

_LIGHT = by_name(LIGHT_PARAMETERS)
_SCENE = by_name(SCENE_PARAMETERS)


def draw_value(layout: bpy.types.UILayout, id_: bpy.types.ID, parameter: Parameter) -> None:
    """The custom property if it exists (animatable, add-on independent), else the proxy."""
    if parameter.key in id_:
        layout.prop(id_, f'["{parameter.key}"]', text=parameter.label)
    else:
        layout.prop(id_.gl_lighting, parameter.name, text=parameter.label)


def gl_light_count(scene: bpy.types.Scene) -> int:
    """Lights of the scene that become GL lights (area lights and hidden ones do not)."""
    lights = [*scene_reader.gl_light_objects(scene),
              *(i.light for i in scene_reader.instanced_lights(scene))]
    return sum(1 for obj in lights
               if obj.data is not None and obj.data.type in scene_reader.GL_TYPES)


def draw_light_count_note(layout: bpy.types.UILayout, scene: bpy.types.Scene) -> None:
    count = gl_light_count(scene)
    if count > MAX_LIGHTS:
        col = layout.column(align=True)
        col.label(text=f"{count} lights: more than GL's {MAX_LIGHTS}, all are used", icon="INFO")
        col.label(text="Each adds about 20–30 nodes to every material")


def draw_apply_revert(layout: bpy.types.UILayout, scene: bpy.types.Scene) -> None:
    applied = scene.gl_lighting.is_applied
    row = layout.row(align=True)
    row.operator("gl_lighting.apply", text="Update GL Look" if applied else "Apply GL Look",
                 icon="FILE_REFRESH" if applied else "SHADING_RENDERED")
    row.operator("gl_lighting.revert", text="Revert", icon="LOOP_BACK")


def draw_bake(layout: bpy.types.UILayout) -> None:
    box = layout.box()
    box.label(text="Bake", icon="RENDER_STILL")
    row = box.row(align=True)
    row.operator("gl_lighting.bake", text="Vertex Colors").target = "COLOR_ATTRIBUTE"
    row.operator("gl_lighting.bake", text="Images").target = "IMAGE"
    box.operator("gl_lighting.revert", text="Revert, Keep Baked",
                 icon="LOOP_BACK").keep_baked = True


class PropertiesPanel:
    bl_space_type = "PROPERTIES"
    bl_region_type = "WINDOW"
    bl_label = "GL Lighting"


class SCENE_PT_gl_lighting(PropertiesPanel, bpy.types.Panel):
    """The GL light model and the Apply / Revert buttons"""

    bl_context = "scene"

    @classmethod
    def poll(cls, context: bpy.types.Context) -> bool:
        return getattr(context, "scene", None) is not None

    def draw(self, context: bpy.types.Context) -> None:
        layout = self.layout
        scene = context.scene
        settings = scene.gl_lighting

        draw_apply_revert(layout, scene)
        op = layout.operator("gl_lighting.apply", text="Apply to Selected",
                             icon="RESTRICT_SELECT_OFF")
        op.selected_only = True
        applied = len(look.applied_materials(scene))
        layout.label(text=f"Applied to {applied} material(s)" if applied else "Not applied",
                     icon="CHECKMARK" if applied else "DOT")
        failure = sync.failure(scene)
        if failure:
            layout.label(text=failure, icon="ERROR")

        layout.use_property_split = True
        layout.use_property_decorate = False

        col = layout.column(heading="Light Model")
        draw_value(col, scene, _SCENE["global_ambient"])
        col.prop(settings, "local_viewer")
        col.prop(settings, "two_sided")

        col = layout.column()
        col.prop(settings, "specular_model", expand=True)
        col.prop(settings, "shading", expand=True)
        col.prop(settings, "clamp")
        col.prop(settings, "term_passes")
        col.prop(settings, "prune")
        sub = col.row()
        sub.active = settings.prune
        sub.prop(settings, "tolerance")

        col = layout.column(heading="Normals")
        row = col.row(align=True)
        row.operator_menu_enum("gl_lighting.set_normals", "method", text="Set Normals")
        row.operator("gl_lighting.restore_normals", text="", icon="LOOP_BACK")

        draw_light_count_note(layout, scene)
        draw_bake(layout)
        code_ui.draw(layout)
        compare_ui.draw(layout, context)


class DATA_PT_gl_lighting_light(PropertiesPanel, bpy.types.Panel):
    """The GL values of a light (GL_AMBIENT, GL_DIFFUSE, ... of glLight)"""

    bl_context = "data"

    @classmethod
    def poll(cls, context: bpy.types.Context) -> bool:
        return isinstance(getattr(context, "light", None), bpy.types.Light)

    def draw(self, context: bpy.types.Context) -> None:
        layout = self.layout
        light = context.light
        settings = light.gl_lighting

        if light.type not in scene_reader.GL_TYPES:
            box = layout.box()
            box.alert = True
            box.label(text=f"{light.type.title()} lights have no OpenGL counterpart; ignored",
                      icon="ERROR")
            return

        layout.use_property_split = True
        layout.use_property_decorate = False
        layout.row().prop(settings, "mode", expand=True)
        physical = settings.mode == "PHYSICAL"
        if physical:
            box = layout.box()
            col = box.column(align=True)
            power = "Strength" if light.type == "SUN" else "Power"
            col.label(text=f"Derived from the light's Color and {power}", icon="INFO")
            col.label(text="Ambient 0, diffuse = specular, attenuation (0, 0, 1)"
                      if light.type != "SUN" else "Ambient 0, diffuse = specular")

        col = layout.column()
        col.enabled = not physical  # classic values: unused while Physical
        for name in ("ambient", "diffuse", "specular"):
            draw_value(col, light, _LIGHT[name])
        if light.type in {"POINT", "SPOT"}:
            sub = col.column(align=True, heading="Attenuation")
            for name in ("constant_attenuation", "linear_attenuation", "quadratic_attenuation"):
                draw_value(sub, light, _LIGHT[name])
        else:
            col.label(text="Directional light: no attenuation", icon="LIGHT_SUN")

        if light.type == "SPOT":
            sub = col.column()
            draw_value(sub, light, _LIGHT["spot_exponent"])
        if light.type in {"POINT", "SPOT"}:
            col = layout.column()
            col.prop(settings, "spot_cutoff", text="GL_SPOT_CUTOFF")
        if light.type == "SPOT":
            layout.label(text="Spot Blend has no GL counterpart and is ignored", icon="INFO")

        code_ui.draw_copy(layout, "LIGHT")
        scene = getattr(context, "scene", None)
        if scene is not None:
            draw_light_count_note(layout, scene)


class MATERIAL_PT_gl_lighting(PropertiesPanel, bpy.types.Panel):
    """The GL values of a material (GL_EMISSION, GL_AMBIENT, ... of glMaterial)"""

    bl_context = "material"

    @classmethod
    def poll(cls, context: bpy.types.Context) -> bool:
        material = getattr(context, "material", None)
        return isinstance(material, bpy.types.Material) and not material.is_grease_pencil

    def draw(self, context: bpy.types.Context) -> None:
        layout = self.layout
        material = context.material
        scene = getattr(context, "scene", None)
        if scene is not None:
            draw_apply_revert(layout, scene)

        layout.use_property_split = True
        layout.use_property_decorate = False
        col = layout.column()
        for parameter in MATERIAL_PARAMETERS:
            draw_value(col, material, parameter)

        col = layout.column()
        if ownership.is_applied(material):
            col.prop(material.gl_lighting, "node_count")
        else:
            col.label(text="GL look not applied to this material", icon="DOT")
        code_ui.draw_copy(layout, "MATERIAL")


class OBJECT_PT_gl_lighting(PropertiesPanel, bpy.types.Panel):
    """The object's own GL shading (glShadeModel is set per draw call)"""

    bl_context = "object"

    @classmethod
    def poll(cls, context: bpy.types.Context) -> bool:
        obj = getattr(context, "object", None)
        return obj is not None and obj.type in scene_reader.SURFACE_TYPES

    def draw(self, context: bpy.types.Context) -> None:
        layout = self.layout
        obj = context.object
        layout.use_property_split = True
        layout.use_property_decorate = False
        layout.prop(obj.gl_lighting, "shading")
        if obj.type not in scene_reader.PER_VERTEX_TYPES and obj.gl_lighting.shading in {"FLAT",
                                                                              "GOURAUD"}:
            layout.label(text=f"A {obj.type.lower()} is lit per pixel", icon="INFO")


classes = (SCENE_PT_gl_lighting, DATA_PT_gl_lighting_light, MATERIAL_PT_gl_lighting,
           OBJECT_PT_gl_lighting)

register, unregister = bpy.utils.register_classes_factory(classes)
