"""The material inputs of the model groups (per pixel and per vertex): declared once, and
driven once from the material's GL values, so both kinds of group read a material alike."""

from __future__ import annotations

import bpy

from .drivers import drive_gl_value
from .equation.parameters import MATERIAL_PARAMETERS, Parameter
from .group_sockets import SocketSpec
from .node_builder import set_socket_value

# A model group's material input is named after its parameter ("Diffuse", ...).
PARAMETERS: dict[str, Parameter] = {p.name.capitalize(): p for p in MATERIAL_PARAMETERS}


def material_sockets(needed: set[str]) -> list[SocketSpec]:
    """The inputs for the material fields a graph reads (its ``m_<field>`` inputs)."""
    return [SocketSpec(p.name.capitalize(), "color" if p.is_color else "float",
                       f"{p.gl_name} of the material")
            for p in MATERIAL_PARAMETERS if f"m_{p.name}" in needed]


def drive_material_sockets(node: bpy.types.Node, material: bpy.types.Material | None) -> None:
    """Drive each material input of a model group node from the material's GL value (no
    material: GL's default material, as plain values); other inputs (the vertex model's
    Transform) are the caller's."""
    for socket in node.inputs:
        parameter = PARAMETERS.get(socket.name)
        if parameter is None:
            continue
        if material is None:
            set_socket_value(socket, parameter.default)
        elif parameter.is_color:
            for i in range(3):
                drive_gl_value(socket, "default_value", i, material, parameter, i)
        else:
            drive_gl_value(socket, "default_value", -1, material, parameter)
