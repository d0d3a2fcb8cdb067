"""GL Lighting: the OpenGL 1.x / ES 1.1 fixed-function lighting model as Blender node groups.

The extension entry point: register and unregister only; everything else lives in
``addon/`` (Blender-facing) and ``node_groups/`` (the lighting model).
"""

from . import addon


def register() -> None:
    addon.register()


def unregister() -> None:
    addon.unregister()
