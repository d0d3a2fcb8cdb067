"""The Export Code / Import Code section of the Scene tab's GL Lighting panel, and the
"Copy as GL Calls" buttons of the Light and Material tabs (drawn by ``ui/panels``)."""

from __future__ import annotations

import bpy

from .operators import TARGET_ITEMS


def draw(layout: bpy.types.UILayout) -> None:
    box = layout.box()
    box.label(text="Export Code", icon="FILE_SCRIPT")
    grid = box.grid_flow(columns=2, align=True)
    for identifier, label, _ in TARGET_ITEMS:
        grid.operator("gl_lighting.export_code", text=label).target = identifier
    box.label(text="Import Code", icon="IMPORT")
    row = box.row(align=True)
    row.operator("gl_lighting.import_code", text="GL Calls from File")
    row.operator("gl_lighting.import_code", text="Paste GL Calls",
                 icon="PASTEDOWN").clipboard = True
    box.operator("gl_lighting.copy_gl_calls", text="Copy Scene as GL Calls",
                 icon="COPYDOWN").what = "SCENE"


def draw_copy(layout: bpy.types.UILayout, what: str) -> None:
    layout.operator("gl_lighting.copy_gl_calls", text="Copy as GL Calls",
                    icon="COPYDOWN").what = what
