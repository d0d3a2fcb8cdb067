"""The Geometry Nodes modifier that carries GOURAUD / FLAT shading on an object.

Ours is the modifier named "GL Lighting" whose group is a GL vertex model; it is appended
last so the stored colour sees the final geometry, and removing it restores the stack.
"""

from __future__ import annotations

import bpy

from ..node_groups.geometry_model import OBJECT_PREFIX

MODIFIER_NAME = "GL Lighting"


def _ours(modifier: bpy.types.Modifier) -> bool:
    return (modifier.type == "NODES" and modifier.name.startswith(MODIFIER_NAME)
            and (modifier.node_group is None
                 or modifier.node_group.name.startswith(OBJECT_PREFIX)))


def modifier(obj: bpy.types.Object) -> bpy.types.Modifier | None:
    return next((m for m in obj.modifiers if _ours(m)), None)


def ensure_modifier(obj: bpy.types.Object, group: bpy.types.NodeTree) -> None:
    mod = modifier(obj) or obj.modifiers.new(MODIFIER_NAME, "NODES")
    if mod.node_group is not group:
        mod.node_group = group
    last = len(obj.modifiers) - 1
    index = list(obj.modifiers).index(mod)
    if index != last:
        obj.modifiers.move(index, last)


def remove_modifier(obj: bpy.types.Object) -> bool:
    mod = modifier(obj)
    if mod is None:
        return False
    obj.modifiers.remove(mod)
    return True
