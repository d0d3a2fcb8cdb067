"""``bpy.ops.gl_lighting.bake``: the GL look into colour attributes or images (``bake.py``).
Invoked from the UI it runs modal, one object per timer tick, with the window manager's
progress and Esc to cancel (nothing is written before the last object); called from a
script or headless it runs at once, a line per object on stdout when in the background."""

from __future__ import annotations

import sys

import bpy

from . import bake, checks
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

    _job: bake.Bake | None = None
    _timer = None

    @classmethod
    def poll(cls, context: bpy.types.Context) -> bool:
        return checks.look_applied(cls, context, "apply it, then bake")

    def _options(self, context: bpy.types.Context) -> dict:
        return dict(target=self.target, name=self.name, color_space=self.color_space,
                    image_size=self.image_size,
                    objects=list(context.selected_objects) if self.selected_only else None)

    def _done(self, report: bake.BakeOutcome) -> set[str]:
        send_notes(self, report)
        self.report({"INFO"}, report.summary(self.target))
        return {"FINISHED"}

    # --- synchronous (scripts, background) ---------------------------------------------------

    def execute(self, context: bpy.types.Context) -> set[str]:
        wm = context.window_manager
        try:
            report = bake.bake(context.scene, progress=progress_reporter(context),
                               **self._options(context))
        except bake.BakeError as error:
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        finally:
            wm.progress_end()
        return self._done(report)

    # --- modal (interactive): one object per timer tick, Esc cancels ---------------------------

    def invoke(self, context: bpy.types.Context, event: bpy.types.Event) -> set[str]:
        if bpy.app.background or context.window is None:
            return self.execute(context)
        try:
            self._job = bake.Bake(context.scene, **self._options(context))
        except bake.BakeError as error:
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        wm = context.window_manager
        wm.progress_begin(0, max(self._job.total, 1))
        self._timer = wm.event_timer_add(0.01, window=context.window)
        wm.modal_handler_add(self)
        return {"RUNNING_MODAL"}

    def modal(self, context: bpy.types.Context, event: bpy.types.Event) -> set[str]:
        job = self._job
        if job is None:
            return {"CANCELLED"}
        if event.type == "ESC":
            self._stop(context)
            self.report({"WARNING"}, "GL Lighting: bake cancelled, nothing was changed")
            return {"CANCELLED"}
        if event.type != "TIMER":
            return {"RUNNING_MODAL"}  # the scene must not change under the bake
        try:
            more = job.step()
        except Exception:
            self._stop(context)
            raise
        context.window_manager.progress_update(job.done)
        if more:
            return {"RUNNING_MODAL"}
        self._stop(context)
        return self._done(job.write())

    def cancel(self, context: bpy.types.Context) -> None:
        self._stop(context)

    def _stop(self, context: bpy.types.Context) -> None:
        wm = context.window_manager
        if self._timer is not None:
            wm.event_timer_remove(self._timer)
            self._timer = None
        wm.progress_end()
        self._job = None


classes = (GL_LIGHTING_OT_bake,)

register, unregister = bpy.utils.register_classes_factory(classes)
