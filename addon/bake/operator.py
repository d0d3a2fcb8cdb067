"""``bpy.ops.gl_lighting.bake``: the GL look into colour attributes or images (``job.py``).
Invoked from the UI it runs modal (``stepped.SteppedOperator``), with the window manager's
progress and Esc to cancel (nothing is written before the last object); called from a
script or headless it runs at once, a line per object on stdout when in the background."""

from __future__ import annotations

import bpy

from ..core import checks, stepped
from ..core.reporting import send_notes
from . import job


class GL_LIGHTING_OT_bake(stepped.SteppedOperator, bpy.types.Operator):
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
        name="Image Size", default=1024, soft_min=job.IMAGE_SIZES[0],
        soft_max=8192, description="Width and height of each baked image, in texels")

    refused = job.BakeError
    what = "bake"

    @classmethod
    def poll(cls, context: bpy.types.Context) -> bool:
        return checks.look_applied(cls, context, "apply it, then bake")

    def _options(self, context: bpy.types.Context) -> dict:
        return dict(target=self.target, name=self.name, color_space=self.color_space,
                    image_size=self.image_size,
                    objects=list(context.selected_objects) if self.selected_only else None)

    def _finish(self, context: bpy.types.Context, report: job.BakeOutcome) -> set[str]:
        send_notes(self, report)
        self.report({"INFO"}, report.summary(self.target))
        return {"FINISHED"}

    def execute(self, context: bpy.types.Context) -> set[str]:
        try:
            baking = self._job_for(context)
            report = stepped.run(baking, stepped.progress_reporter(context, "GL bake", baking))
        except job.BakeError as error:
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        finally:
            context.window_manager.progress_end()
        return self._finish(context, report)

    def _job_for(self, context: bpy.types.Context) -> job.Bake:
        return job.Bake(context.scene, **self._options(context))


classes = (GL_LIGHTING_OT_bake,)

register, unregister = bpy.utils.register_classes_factory(classes)
