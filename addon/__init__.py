"""Blender-facing side of GL Lighting, one package per feature:

    look/      Apply, live update, Revert
    shading/   Flat / Gouraud / Phong: the per-vertex modifier, normals tools
    passes/    the term passes (AOVs)
    bake/      bake to colour attributes and images
    inspect/   the point inspector
    compare/   renders against Cycles
    code/      the look as code: GLSL / GLSL ES / Godot shaders, GL calls out and in
    ui/        the panels and menus the features share
    core/      what every feature reads and records (no feature's own logic), and the
               property groups of the scripting API

Arrows run one way: ``ui`` → the features → ``core`` → ``node_groups``
(``tests/extension/test_layers.py``). Each package registers its own classes; they run in the order
below and are undone in reverse, so nothing is left behind when the extension is disabled.
"""

from . import bake, code, compare, core, inspect, look, shading, ui

_PACKAGES = (core, look, bake, shading, compare, inspect, code, ui)


def register() -> None:
    for package in _PACKAGES:
        package.register()


def unregister() -> None:
    for package in reversed(_PACKAGES):
        package.unregister()
