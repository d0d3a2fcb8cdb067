"""The term passes' AOVs on the scene's view layers (``Scene.gl_lighting.term_passes``).

Apply adds a colour AOV per term pass to every view layer that has none of that name, and
records on the view layer which ones it added (``view_layer["gl_lighting_aovs"]``), so that
turning the passes off or reverting removes exactly those: a user's own AOV survives, also
one named like a pass that the user made first.
"""

from __future__ import annotations

import bpy

from ...node_groups.shader_model import TERM_PASSES

ADDED = "gl_lighting_aovs"  # view layer custom property: the AOVs this add-on added


def add(scene: bpy.types.Scene) -> None:
    for layer in scene.view_layers:
        added = list(layer.get(ADDED, ()))
        for name in TERM_PASSES.values():
            if name not in layer.aovs:
                aov = layer.aovs.add()
                aov.name, aov.type = name, "COLOR"
                added.append(name)
        if added:
            layer[ADDED] = sorted(set(added))


def remove(scene: bpy.types.Scene) -> None:
    for layer in scene.view_layers:
        for name in layer.get(ADDED, ()):
            aov = layer.aovs.get(name)
            if aov is not None:
                layer.aovs.remove(aov)
        layer.pop(ADDED, None)


def update(scene: bpy.types.Scene, applied: bool) -> None:
    """The AOVs as the scene's settings want them: there while the look is applied with
    term passes, gone otherwise."""
    if applied and scene.gl_lighting.term_passes:
        add(scene)
    else:
        remove(scene)
