"""Preconditions of the operators, shared by their ``poll`` methods (as node_wrangler's
``nw_check_*`` helpers are): each returns whether the operator can work in ``context`` and,
where it cannot, tells the user why through ``poll_message_set`` (the tooltip of the greyed
button, and the message of the error a script gets)."""

from __future__ import annotations

import bpy

from . import inspector


def look_applied(operator: type[bpy.types.Operator], context: bpy.types.Context,
                 consequence: str = "nothing to revert") -> bool:
    scene = context.scene
    if scene is None or not scene.gl_lighting.is_applied:
        operator.poll_message_set(f"The GL look is not applied in this scene: {consequence}")
        return False
    return True


def scene_camera(operator: type[bpy.types.Operator], context: bpy.types.Context) -> bool:
    scene = context.scene
    if scene is None or scene.camera is None:
        operator.poll_message_set("The scene has no camera: the comparison renders the "
                                  "camera's view (Add > Camera, then make it the scene camera)")
        return False
    return True


def mesh_in_context(operator: type[bpy.types.Operator], context: bpy.types.Context) -> bool:
    """A selected mesh object, or an active one when nothing is selected."""
    objects = list(context.selected_objects) or [context.active_object]
    if not any(obj is not None and obj.type == "MESH" for obj in objects):
        operator.poll_message_set("Select a mesh object: normals are set on the selected "
                                  "meshes")
        return False
    return True


def inspectable(operator: type[bpy.types.Operator], context: bpy.types.Context) -> bool:
    """An active mesh object and a scene camera (the inspector's view)."""
    reason = inspector.unavailable(getattr(context, "scene", None), context.active_object)
    if reason is not None:
        operator.poll_message_set(reason)
        return False
    return True
