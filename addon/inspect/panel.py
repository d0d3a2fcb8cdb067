"""The inspector's operator (``bpy.ops.gl_lighting.inspect``) and its 3D View sidebar panel
(N panel, tab "GL Lighting"): one row per light with colour swatches and numbers, the sum,
what clamping did, and the lights culling left out with their bounds."""

from __future__ import annotations

import bpy

from .. import look
from ..core import checks
from . import inspector


def _rgb(values) -> str:
    return " ".join(f"{v:.4g}" for v in values)


class GL_LIGHTING_OT_inspect(bpy.types.Operator):
    """Explain the GL colour at the point of the active object nearest a location (the 3D
    cursor by default): every light's attenuation, spot factor, n·l, cosine and terms"""

    bl_idname = "gl_lighting.inspect"
    bl_label = "Inspect GL Lighting"
    bl_options = {"REGISTER", "UNDO"}

    location: bpy.props.FloatVectorProperty(
        name="Location", size=3, subtype="XYZ",
        description="World-space point to inspect (default: the 3D cursor); the nearest "
                    "point of the active object's surface is explained")

    @classmethod
    def poll(cls, context: bpy.types.Context) -> bool:
        return checks.allowed(cls, inspector.unavailable(getattr(context, "scene", None),
                                                         context.active_object))

    def execute(self, context: bpy.types.Context) -> set[str]:
        scene = context.scene
        location = (self.location if self.properties.is_property_set("location")
                    else scene.cursor.location)
        try:
            result = inspector.inspect(context, context.active_object, location)
        except inspector.InspectionError as error:
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        inspector.store(scene, result)
        obj = context.active_object
        shading = look.object_shadings(scene, [obj])[0][obj.name_full]
        if shading != "PHONG":
            self.report({"WARNING"}, f"{shading.title()} shading renders colours lit at the "
                                     "vertices or faces; this is the equation at the point")
        self.report({"INFO"}, f"GL Lighting: '{result.object}' at ({_rgb(result.point)}): "
                              f"colour {_rgb(result.color)}")
        return {"FINISHED"}


def _swatch(layout: bpy.types.UILayout, rgb) -> None:
    """A colour swatch of a (display-clamped) colour."""
    layout.template_node_socket(color=(*(min(max(c, 0.0), 1.0) for c in rgb), 1.0))


def _colour_row(layout: bpy.types.UILayout, label: str, rgb) -> None:
    row = layout.row(align=True)
    _swatch(row, rgb)
    row.label(text=f"{label}  {_rgb(rgb)}")


def _draw_light(layout: bpy.types.UILayout, light: inspector.LightInspection) -> None:
    box = layout.box()
    col = box.column(align=True)
    row = col.row(align=True)
    _swatch(row, light.contribution)
    row.label(text=f"{light.name} ({light.type.lower()})", icon="LIGHT")
    distance = "" if light.distance is None else f"d {light.distance:.4g}  "
    col.label(text=f"{distance}att {light.att:.4g}  spot {light.spot:.4g}")
    col.label(text=f"n·l {light.n_dot_l:.4g}  cosine {light.cosine:.4g}"
              + ("  (in shadow)" if light.n_dot_l <= 0.0 else ""))
    for name, rgb in (("ambient", light.ambient), ("diffuse", light.diffuse),
                      ("specular", light.specular)):
        _colour_row(col, name, rgb)
    _colour_row(col, "adds (att·spot·sum)", light.contribution)


def _draw_clamping(layout: bpy.types.UILayout, result: inspector.Inspection,
                   clamp: bool) -> None:
    if not clamp:
        layout.label(text="Clamp off: the colour is the unclamped sum", icon="INFO")
        return
    changed = [f"{channel} {t:.4g} → {c:.4g}" for channel, t, c in
               zip("RGB", result.total, result.color, strict=True) if t != c]
    if changed:
        layout.label(text="Clamped: " + ", ".join(changed), icon="ERROR")
    else:
        layout.label(text="Clamping changed nothing", icon="CHECKMARK")


class VIEW3D_PT_gl_lighting_inspector(bpy.types.Panel):
    """The GL equation at the 3D cursor, term by term"""

    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "GL Lighting"
    bl_label = "GL Lighting Inspector"

    @classmethod
    def poll(cls, context: bpy.types.Context) -> bool:
        return getattr(context, "scene", None) is not None

    def draw(self, context: bpy.types.Context) -> None:
        layout = self.layout
        scene = context.scene
        layout.operator("gl_lighting.inspect", text="Inspect under cursor",
                        icon="EYEDROPPER")
        result = inspector.last(scene)
        if result is None:
            layout.label(text="Snap the 3D cursor to a surface (Shift+S), then inspect",
                         icon="INFO")
            return
        col = layout.column(align=True)
        col.label(text=f"{result.object} · {result.material}", icon="MATERIAL")
        col.label(text=f"point {_rgb(result.point)}")
        col.label(text=f"normal {_rgb(result.normal)}")
        col.label(text=f"view {_rgb(result.view)}")
        col = layout.column(align=True)
        _colour_row(col, "emission", result.emission)
        _colour_row(col, "global ambient", result.global_ambient)
        used = [light for light in result.lights if not light.culled]
        for light in used:
            _draw_light(layout, light)
        col = layout.column(align=True)
        _colour_row(col, "sum", result.total)
        _colour_row(col, "colour", result.color)
        _draw_clamping(layout, result, scene.gl_lighting.clamp)
        culled = [light for light in result.lights if light.culled]
        if culled:
            col = layout.column(align=True)
            col.label(text="Culled (left out of this material):", icon="HIDE_ON")
            for light in culled:
                row = col.row(align=True)
                _swatch(row, light.contribution)
                row.label(text=f"{light.name}: bound {light.bound:.3g}, here "
                               f"{_rgb(light.contribution)}")


classes = (GL_LIGHTING_OT_inspect, VIEW3D_PT_gl_lighting_inspector)

register, unregister = bpy.utils.register_classes_factory(classes)
