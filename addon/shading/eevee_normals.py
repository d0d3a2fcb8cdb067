"""EEVEE's normals at the precision the look needs.

EEVEE (and Workbench) upload vertex normals packed to 10 bits per component unless the
scene's *High Quality Normals* is on (16 bits). Measured against Cycles' float normals on a
smooth sphere: 10 bits put the interpolated normal up to 1.6e-3 off, which the specular
exponent turns into 3.6e-3 in the lit colour; 16 bits, 3e-5. So Apply turns the setting on
and records that it did (on the scene, so the record travels with the file), and Revert
turns it off again if Apply turned it on.
"""

from __future__ import annotations

import bpy

TURNED_ON = "gl_lighting_turned_on_high_quality_normals"  # scene custom property


def turn_on(scene: bpy.types.Scene) -> None:
    render = scene.render
    if not render.use_high_quality_normals:
        render.use_high_quality_normals = True
        scene[TURNED_ON] = True


def restore(scene: bpy.types.Scene) -> None:
    if scene.pop(TURNED_ON, False):
        scene.render.use_high_quality_normals = False
