"""``bpy.ops.gl_lighting.bake``: the GL look into colour attributes or images (``bake.py``),
with progress in the window manager (a line per object when headless)."""

from __future__ import annotations

import sys

import bpy

from . import bake
from .reporting import send_notes


def progress_reporter(context: bpy.types.Context):
    """A progress callback: the window manager's progress indicator, and a line per object
    on stdout when Blender runs in the background."""
    wm = context.window_manager
    started = False

    def report(done: int, total: int, name: str) -> None:
        nonlocal started
        if not started:
            wm.progress_begin(0, max(total, 1))
            started = True
        wm.progress_update(done)
        if bpy.app.background:
            line = f"GL bake: {done}/{total}" + (f" {name}" if name else " done")
            print(line, file=sys.stdout, flush=True)
        if done == total:
            wm.progress_end()

    return report


class GL_LIGHTING_OT_bake(bpy.types.Operator):
    """Bake the GL look into colour attributes (per face corner) or images (per texel), shown
    unlit by the materials, for export (glTF: COLOR_0 or baseColorTexture, KHR_materials_unlit)"""

    bl_idname = "gl_lighting.bake"
    bl_label = "Bake GL Look"
    bl_options = {"REGISTER", "UNDO"}

    target: bpy.props.EnumProperty(
        name="Target", default="COLOR_ATTRIBUTE",
        items=[("COLOR_ATTRIBUTE", "Color Attribute",
                "Per face corner, in the object's shading mode"),
               ("IMAGE", "Image", "Per texel of the active UV map, lit per pixel (Phong)")])
    name: bpy.props.StringProperty(
        name="Name", default="GL Bake",
        description="Name of the colour attribute (and of the back one: name + ' Back')")
    selected_only: bpy.props.BoolProperty(
        name="Selected Only", default=False, description="Only the selected objects")
    color_space: bpy.props.EnumProperty(
        name="Color Space", default="AS_IS",
        items=[("AS_IS", "As Is", "The model's value, as the Emission has it (what Blender's "
                "Standard view shows)"),
               ("DISPLAY", "Display", "sRGB-decoded, so that a colour-managed viewer shows the "
                "GL value itself, as a GL framebuffer did")])
    image_size: bpy.props.IntProperty(
        name="Image Size", default=1024, soft_min=bake.IMAGE_SIZES[0],
        soft_max=8192, description="Width and height of each baked image, in texels")

    def execute(self, context: bpy.types.Context) -> set[str]:
        objects = list(context.selected_objects) if self.selected_only else None
        try:
            report = bake.bake(context.scene, target=self.target, name=self.name,
                               objects=objects, color_space=self.color_space,
                               image_size=self.image_size,
                               progress=progress_reporter(context))
        except bake.BakeError as error:
            context.window_manager.progress_end()
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        except BaseException:
            context.window_manager.progress_end()
            raise
        send_notes(self, report)
        self.report({"INFO"}, report.summary(self.target))
        return {"FINISHED"}


classes = (GL_LIGHTING_OT_bake,)

register, unregister = bpy.utils.register_classes_factory(classes)
