"""What the features share in the interface: the Properties-editor panels of the Scene, Light,
Material and Object tabs, in which each feature draws its part (``panels``), and the Shader
Editor's Add menu of the library groups (``menus``). Imports the features; no feature imports
it.
"""

from __future__ import annotations

from . import menus, panels


def register() -> None:
    panels.register()
    menus.register()


def unregister() -> None:
    menus.unregister()
    panels.unregister()
