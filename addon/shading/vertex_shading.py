"""The Geometry Nodes modifier that carries GOURAUD / FLAT shading on an object.

Ours is the one modifier whose ``persistent_uid`` the object records (a user's modifier
called "GL Lighting" is never taken for ours) and whose group, if any, is a generated GL
group; it is appended last so the stored colour sees the final geometry, and removing it
restores the stack.
"""

from __future__ import annotations

import bpy

from ...node_groups.group_sockets import is_generated
from ..core.ownership import MODIFIER_RECORD as RECORD

MODIFIER_NAME = "GL Lighting"


def modifier(obj: bpy.types.Object) -> bpy.types.Modifier | None:
    uid = obj.get(RECORD)
    return next((m for m in obj.modifiers if m.type == "NODES" and m.persistent_uid == uid
                 and (m.node_group is None or is_generated(m.node_group))), None)


def ensure_modifier(obj: bpy.types.Object, group: bpy.types.NodeTree) -> None:
    mod = modifier(obj)
    if mod is None:
        mod = obj.modifiers.new(MODIFIER_NAME, "NODES")
        obj[RECORD] = mod.persistent_uid
    if mod.node_group is not group:
        mod.node_group = group
    last = len(obj.modifiers) - 1
    index = list(obj.modifiers).index(mod)
    if index != last:
        obj.modifiers.move(index, last)


def remove_modifier(obj: bpy.types.Object) -> bool:
    mod = modifier(obj)
    obj.pop(RECORD, None)
    if mod is None:
        return False
    obj.modifiers.remove(mod)
    return True
