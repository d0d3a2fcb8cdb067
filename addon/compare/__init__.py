"""Render comparisons against Cycles: the GL look beside the physically based render of the
same lights and materials, with a speed-against-error report.

    bpy.ops.gl_lighting.compare(output_dir="//compare")    # also Scene tab > GL Lighting
    bpy.ops.gl_lighting.materials_from_principled()        # GL values from a Cycles scene

``plan`` (options, what to render) → ``session`` (one render per step, files written at
once, the scene restored by ``restore``; its results are ``records``) → ``report`` (JSON,
HTML, ``svg_plot``), with ``pbr`` (values from ``node_groups.equation.physical``) for the
physically based side, ``render`` for the engines and ``pixels``/``images``/``metrics`` for
the pictures and numbers.
"""

from __future__ import annotations

import bpy

from . import operators, state, ui

_CLASSES = (*ui.classes, *operators.classes)


def register() -> None:
    for cls in _CLASSES:
        bpy.utils.register_class(cls)
    ui.register_settings()


def unregister() -> None:
    ui.unregister_settings()
    for cls in reversed(_CLASSES):
        bpy.utils.unregister_class(cls)
    state.clear()
