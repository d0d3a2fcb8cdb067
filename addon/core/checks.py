"""Preconditions of the operators, shared by their ``poll`` methods (as node_wrangler's
``nw_check_*`` helpers are): each returns whether the operator can work in ``context`` and,
where it cannot, tells the user why through ``poll_message_set`` (the tooltip of the greyed
button, and the message of the error a script gets)."""

from __future__ import annotations

import bpy


def allowed(operator: type[bpy.types.Operator], reason: str | None) -> bool:
    """Whether there is no ``reason`` against running ``operator``; if there is one, it is
    what the user is told. Features build their own checks on this one."""
    if reason is not None:
        operator.poll_message_set(reason)
        return False
    return True


def look_applied(operator: type[bpy.types.Operator], context: bpy.types.Context,
                 consequence: str = "nothing to revert") -> bool:
    scene = context.scene
    applied = scene is not None and scene.gl_lighting.is_applied
    return allowed(operator, None if applied else
                   f"The GL look is not applied in this scene: {consequence}")


def scene_camera(operator: type[bpy.types.Operator], context: bpy.types.Context) -> bool:
    scene = context.scene
    return allowed(operator, None if scene is not None and scene.camera is not None else
                   "The scene has no camera: the comparison renders the camera's view "
                   "(Add > Camera, then make it the scene camera)")
