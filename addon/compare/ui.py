"""The Compare section of the Scene panel, and the choices it keeps.

The choices live on the window manager (``WindowManager.gl_lighting_compare``), not the
scene: they are UI state, and a comparison must leave the scene as it found it. The button
hands them to the operator.
"""

from __future__ import annotations

import bpy

from . import state
from .operators import default_output_dir, settings_properties


class GL_PG_compare_settings(bpy.types.PropertyGroup):
    use_eevee: bpy.props.BoolProperty(
        name="EEVEE", default=False,
        description="Also render with EEVEE (needs a GPU; slow the first time)")


GL_PG_compare_settings.__annotations__.update(settings_properties(min_size=16))


def _settings(context) -> GL_PG_compare_settings:
    wm = getattr(context, "window_manager", None) or bpy.context.window_manager
    return wm.gl_lighting_compare


def draw(layout: bpy.types.UILayout, context) -> None:
    scene = context.scene
    settings = _settings(context)
    col = layout.column(heading="Compare")
    col.prop(settings, "output_dir")
    col.prop(settings, "samples")
    col.prop(settings, "reference_samples")
    col.prop(settings, "size")
    col.prop(settings, "materials")
    col.prop(settings, "use_eevee")
    running = scene.name_full in state.RUNNING
    row = col.row(align=True)
    row.enabled = not running
    op = row.operator("gl_lighting.compare", text="Compare with Cycles", icon="RENDER_STILL")
    op.output_dir = settings.output_dir or default_output_dir()
    op.samples = settings.samples
    op.reference_samples = settings.reference_samples
    op.size = settings.size
    op.materials = settings.materials
    op.engines = {"CYCLES", "EEVEE"} if settings.use_eevee else {"CYCLES"}
    row.operator("gl_lighting.materials_from_principled", text="", icon="MATERIAL")

    shown = state.SHOWN.get(scene.name_full)
    if shown is None:
        return
    box = col.box()
    if running:
        box.label(text=f"Rendering {shown.done + 1}/{shown.total}: {shown.message} (Esc "
                       "cancels)", icon="TIME")
    elif shown.status != "completed":
        box.label(text=f"{shown.status.title()}: {shown.message}", icon="ERROR")
    for label, seconds, rmse in shown.rows:
        split = box.split(factor=0.5)
        split.label(text=label)
        split.label(text=f"{seconds:.2f} s  RMSE {rmse:.2e}")
    if shown.folder and not running:
        op = box.operator("wm.path_open", text="Open Report Folder", icon="FILE_FOLDER")
        op.filepath = shown.folder


classes = (GL_PG_compare_settings,)


def register_settings() -> None:
    bpy.types.WindowManager.gl_lighting_compare = bpy.props.PointerProperty(
        type=GL_PG_compare_settings)


def unregister_settings() -> None:
    del bpy.types.WindowManager.gl_lighting_compare
