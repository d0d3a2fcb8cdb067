"""Drivers that carry live values into node sockets without Python at render time.

Every driver here is a *simple expression* (Blender evaluates it natively, with auto-run
scripts off and with the add-on absent) reading native RNA (transforms, light colour and
energy) or plain custom properties (the GL values: see ``addon/core/storage.py``), never a
property registered by the add-on.
"""

from __future__ import annotations

from dataclasses import dataclass

import bpy

from .equation.parameters import Parameter, raw_problem


@dataclass(frozen=True)
class Var:
    """A driver variable: a property of an ID (``path``) or a world-space transform
    channel (``transform`` such as 'LOC_X') of an object."""

    name: str
    id: bpy.types.ID | None
    path: str = ""
    transform: str = ""
    context: str = ""  # 'ACTIVE_VIEW_LAYER': ``path`` read on the view layer that renders


def drive(owner: bpy.types.bpy_struct, prop: str, index: int, expression: str,
          variables: list[Var]) -> bpy.types.FCurve:
    """Add a driver on ``owner.prop[index]`` (index -1: not an array)."""
    fcurve = owner.driver_add(prop, index) if index >= 0 else owner.driver_add(prop)
    driver = fcurve.driver
    driver.type = "SCRIPTED"
    for var in variables:
        dv = driver.variables.new()
        dv.name = var.name
        target = dv.targets[0]
        if var.context:
            dv.type = "CONTEXT_PROP"
            target.context_property = var.context
            target.data_path = var.path
        elif var.transform:
            dv.type = "TRANSFORMS"
            target.id = var.id
            target.transform_type = var.transform
            target.transform_space = "WORLD_SPACE"
        else:
            dv.type = "SINGLE_PROP"
            target.id_type = _id_type(var.id)
            target.id = var.id
            target.data_path = var.path
    driver.expression = expression
    # A driver added from Python comes with a mapping curve: a Generator modifier in 4.2,
    # keyframes (0, 0) and (1, 1) in 5.0, through which the value passes (5.0 turns 5e-5
    # into 0 and 0.5 into 0.49999994). Drop both, so the value passes through unchanged.
    for modifier in list(fcurve.modifiers):
        fcurve.modifiers.remove(modifier)
    while fcurve.keyframe_points:
        fcurve.keyframe_points.remove(fcurve.keyframe_points[0])
    return fcurve


Factor = tuple[str, list[Var]]  # a simple-expression factor ("": none) and its variables


def drive_gl_value(owner: bpy.types.bpy_struct, prop: str, index: int, id_: bpy.types.ID,
                   parameter: Parameter, component: int | None = None,
                   factor: Factor = ("", [])) -> None:
    """Drive ``owner.prop[index]`` with the GL value ``id_["gl_<name>"]`` (one ``component``
    of a colour), clamped to its range as the scripting API clamps (a raw infinity
    saturates), times ``factor``. A raw value of another type would give a failing driver,
    which writes 0: the default is used instead (the reader reports it,
    ``storage.problem``). So is it where a linked ID has no such property: one written here
    would not be saved (the library's file holds the ID), and the reopened file's driver
    would fail."""
    expression, variables = factor
    if not drives(id_, parameter):
        default = parameter.default
        value = default[component] if isinstance(default, tuple) and component is not None \
            else default
        if not expression:
            if index >= 0:
                getattr(owner, prop)[index] = value
            else:
                setattr(owner, prop, value)
            return
        base, base_variables = repr(value), []
    else:
        base = f"min(max(v,{parameter.min!r}),{parameter.max!r})"
        base_variables = [Var("v", id_, prop_path(parameter.key, component))]
    drive(owner, prop, index, f"{base}*{expression}" if expression else base,
          base_variables + variables)


def drives(id_: bpy.types.ID, parameter: Parameter) -> bool:
    """Whether :func:`drive_gl_value` drives ``id_``'s value (or writes the default)."""
    missing_for_good = id_.library is not None and parameter.key not in id_
    return not missing_for_good \
        and raw_problem(parameter, id_.get(parameter.key, parameter.default)) is None


def _id_type(id_: bpy.types.ID) -> str:
    for cls, name in ((bpy.types.Object, "OBJECT"), (bpy.types.Light, "LIGHT"),
                      (bpy.types.Collection, "COLLECTION"),
                      (bpy.types.Material, "MATERIAL"), (bpy.types.Scene, "SCENE"),
                      (bpy.types.Camera, "CAMERA")):
        if isinstance(id_, cls):
            return name
    raise TypeError(f"no driver ID type for {type(id_).__name__}")


def prop_path(key: str, index: int | None = None) -> str:
    """RNA path of a custom property (optionally one array element)."""
    return f'["{key}"]' + (f"[{index}]" if index is not None else "")
