"""Blender-facing side of GL Lighting: properties, operators, panels, live sync.

Each submodule exposes ``register()``/``unregister()``; they run in the order below and
are undone in reverse, so nothing is left behind when the extension is disabled.
"""

from . import (
    bake_operator,
    compare,
    inspector_ui,
    menus,
    normals,
    operators,
    panels,
    properties,
    sync,
)

_MODULES = (properties, operators, bake_operator, normals, compare, inspector_ui, sync, panels,
            menus)


def register() -> None:
    for module in _MODULES:
        module.register()


def unregister() -> None:
    for module in reversed(_MODULES):
        module.unregister()
