"""Operators: Apply and Revert the GL look (``bpy.ops.gl_lighting.apply`` / ``.revert``)."""

from __future__ import annotations

import bpy

from ...node_groups.equation.parameters import SHADING_MODES
from ..core import checks, stepped
from ..core.reporting import send_notes
from . import lifecycle, sync


def _report(operator: bpy.types.Operator, report: lifecycle.LookOutcome, verb: str) -> None:
    send_notes(operator, report)
    operator.report({"INFO"}, report.summary(verb))


class GL_LIGHTING_OT_apply(stepped.SteppedOperator, bpy.types.Operator):
    """Give the scene's mesh objects the OpenGL fixed-function look (updates in place when
    already applied)"""

    bl_idname = "gl_lighting.apply"
    bl_label = "Apply GL Look"
    bl_options = {"REGISTER", "UNDO"}

    selected_only: bpy.props.BoolProperty(
        name="Selected Only", default=False,
        description="Only the selected objects (their materials change for every user)")

    refused = lifecycle.LookError
    what = "Apply"

    def _objects(self, context: bpy.types.Context) -> list[bpy.types.Object] | None:
        return list(context.selected_objects) if self.selected_only else None

    def execute(self, context: bpy.types.Context) -> set[str]:
        try:
            job = self._job_for(context)
            report = stepped.run(job, stepped.progress_reporter(context, "GL apply", job))
        except lifecycle.LookError as error:
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        finally:
            context.window_manager.progress_end()
        return self._finish(context, report)

    def _job_for(self, context: bpy.types.Context) -> lifecycle.Build:
        return lifecycle.start_apply(context.scene, self._objects(context))

    def _finish(self, context: bpy.types.Context, report: lifecycle.LookOutcome) -> set[str]:
        sync.remember(context.scene)
        _report(self, report, "applied to")
        return {"FINISHED"}


class GL_LIGHTING_OT_revert(bpy.types.Operator):
    """Restore the materials exactly as they were before the GL look"""

    bl_idname = "gl_lighting.revert"
    bl_label = "Revert GL Look"
    bl_options = {"REGISTER", "UNDO"}

    keep_baked: bpy.props.BoolProperty(
        name="Keep Baked", default=False,
        description="Keep the baked colour attributes and images as ordinary data")

    @classmethod
    def poll(cls, context: bpy.types.Context) -> bool:
        return checks.look_applied(cls, context)

    def execute(self, context: bpy.types.Context) -> set[str]:
        report = lifecycle.revert(context.scene, self.keep_baked)
        if not report.materials and not report.skipped:
            self.report({"INFO"}, "GL Lighting: nothing to revert")
            return {"CANCELLED"}
        sync.forget(context.scene)
        _report(self, report, "reverted")
        return {"FINISHED"}


class GL_LIGHTING_OT_set_shading(bpy.types.Operator):
    """Choose where the GL equation is evaluated: per face, per vertex or per pixel"""

    bl_idname = "gl_lighting.set_shading"
    bl_label = "Set GL Shading"
    bl_options = {"REGISTER", "UNDO"}

    mode: bpy.props.EnumProperty(
        name="Shading", default="PHONG",
        items=SHADING_MODES)

    def execute(self, context: bpy.types.Context) -> set[str]:
        scene = context.scene
        settings = scene.gl_lighting
        settings.shading = self.mode  # its update rebuilds an applied scene
        if settings.is_applied:
            self.report({"INFO"}, f"GL Lighting: {self.mode.lower()} shading")
        else:
            self.report({"INFO"}, f"GL Lighting: {self.mode.lower()} shading once the GL look "
                                  "is applied")
        return {"FINISHED"}


class GL_LIGHTING_OT_report_failure(bpy.types.Operator):
    """Show why the GL look could not be updated (the live sync reports through it)"""

    bl_idname = "gl_lighting.report_failure"
    bl_label = "GL Lighting Not Updated"
    bl_options = {"INTERNAL"}

    message: bpy.props.StringProperty(name="Message")

    def execute(self, context: bpy.types.Context) -> set[str]:
        self.report({"ERROR"}, self.message)
        return {"FINISHED"}


classes = (GL_LIGHTING_OT_apply, GL_LIGHTING_OT_revert, GL_LIGHTING_OT_set_shading,
           GL_LIGHTING_OT_report_failure)

register, unregister = bpy.utils.register_classes_factory(classes)
