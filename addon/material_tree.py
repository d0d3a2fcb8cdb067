"""Putting the GL look into a material's own node tree, and taking it out again exactly.

The user's nodes are never touched beyond what is recorded and restored: three tagged nodes
are added (the model group, an Emission shader, a Material Output made active), other
outputs' targets are set to All so that ours wins (Blender prefers an output with the exact
render target), and a record in ``material["gl_lighting_backup"]`` says what to restore.
The record is a plain custom property, so it survives saving and works without the add-on.
"""

from __future__ import annotations

import bpy

from ..node_groups.drivers import Var, drive, prop_path
from ..node_groups.equation.parameters import MATERIAL_PARAMETERS
from ..node_groups.shader_model import COLOR, evaluated_node_count
from . import storage

TAG = "gl_lighting"  # custom property on the nodes this add-on owns
BACKUP = "gl_lighting_backup"
ROLE_GROUP, ROLE_EMISSION, ROLE_OUTPUT = "model", "emission", "output"
ROLE_BAKE_OUTPUT = "bake_output"
NODE_NAMES = {ROLE_GROUP: "GL Lighting", ROLE_EMISSION: "GL Lighting Emission",
              ROLE_OUTPUT: "GL Lighting Output", ROLE_BAKE_OUTPUT: "GL Bake Output"}
NODE_COLOR = (0.55, 0.35, 0.15)
_PARAMS = {p.name.capitalize(): p for p in MATERIAL_PARAMETERS}


class MaterialSkipped(Exception):
    """The material cannot be given the GL look; the message says why."""


def is_applied(material: bpy.types.Material) -> bool:
    return BACKUP in material


def owned_nodes(tree: bpy.types.NodeTree) -> dict[str, bpy.types.Node]:
    return {node[TAG]: node for node in tree.nodes if TAG in node}


def check_editable(material: bpy.types.Material) -> None:
    if material.library is not None:
        raise MaterialSkipped(f"material '{material.name}' is linked from "
                              f"'{material.library.filepath}' (read-only)")
    if getattr(material, "override_library", None) is not None:
        raise MaterialSkipped(f"material '{material.name}' is a library override")
    if material.is_grease_pencil:
        raise MaterialSkipped(f"material '{material.name}' is a Grease Pencil material")


def _uses_nodes(material: bpy.types.Material) -> bool:
    """Blender 5.0 always uses nodes (and deprecates the switch); 4.2 has the switch."""
    return True if bpy.app.version >= (5, 0, 0) else material.use_nodes


def _record(material: bpy.types.Material) -> None:
    tree = material.node_tree
    outputs = [n for n in tree.nodes if n.bl_idname == "ShaderNodeOutputMaterial"] if tree else []
    material[BACKUP] = {
        "use_nodes": _uses_nodes(material),
        "active_outputs": [n.name for n in outputs if n.is_active_output],
        "targets": {n.name: n.target for n in outputs if n.target != "ALL"},
        "active_node": tree.nodes.active.name if tree and tree.nodes.active else "",
        "had_animation": bool(tree and tree.animation_data),
        "created_props": [p.key for p in MATERIAL_PARAMETERS if p.key not in material],
        "emission_sampling": (material.cycles.emission_sampling
                              if material.cycles.is_property_set("emission_sampling") else ""),
    }


def new_owned(tree: bpy.types.NodeTree, role: str, bl_idname: str,
              name: str = "") -> bpy.types.Node:
    """A node of ours: tagged with its role, so that revert removes it."""
    node = tree.nodes.new(bl_idname)
    node[TAG] = role
    node.name = node.label = name or NODE_NAMES[role]
    node.use_custom_color, node.color = True, NODE_COLOR
    return node


def _remove_owned_drivers(tree: bpy.types.NodeTree, nodes) -> None:
    if tree.animation_data is None:
        return
    prefixes = tuple(f'nodes["{n.name}"]' for n in nodes)
    for fcurve in [fc for fc in tree.animation_data.drivers if fc.data_path.startswith(prefixes)]:
        tree.animation_data.drivers.remove(fcurve)


def apply(material: bpy.types.Material, model_group: bpy.types.NodeTree) -> None:
    """Give ``material`` the GL look computed by ``model_group`` (again: update in place)."""
    check_editable(material)
    if not is_applied(material):
        _record(material)
        for parameter in MATERIAL_PARAMETERS:
            storage.ensure(material, parameter)
    if not _uses_nodes(material):
        material.use_nodes = True
    tree = material.node_tree
    nodes = owned_nodes(tree)
    right = max((n.location.x for n in tree.nodes if TAG not in n), default=0.0) + 300.0
    group = nodes.get(ROLE_GROUP) or new_owned(tree, ROLE_GROUP, "ShaderNodeGroup")
    emission = nodes.get(ROLE_EMISSION) or new_owned(tree, ROLE_EMISSION, "ShaderNodeEmission")
    output = nodes.get(ROLE_OUTPUT) or new_owned(tree, ROLE_OUTPUT, "ShaderNodeOutputMaterial")
    if not nodes:
        for i, node in enumerate((group, emission, output)):
            node.location = (right + 250.0 * i, 300.0)

    _remove_owned_drivers(tree, (group,))
    if group.node_tree is not model_group:
        group.node_tree = model_group
    group.width = 200.0
    for socket in group.inputs:
        parameter = _PARAMS[socket.name]
        key = parameter.key
        if parameter.is_color:
            for i in range(3):
                drive(socket, "default_value", i, "v", [Var("v", material, prop_path(key, i))])
        else:
            drive(socket, "default_value", -1, "v", [Var("v", material, prop_path(key))])
    tree.links.new(group.outputs[COLOR], emission.inputs["Color"])
    emission.inputs["Strength"].default_value = 1.0
    tree.links.new(emission.outputs[0], output.inputs["Surface"])
    for other in tree.nodes:
        if other.bl_idname == "ShaderNodeOutputMaterial" and TAG not in other:
            other.target = "ALL"
    output.target = "ALL"
    if ROLE_BAKE_OUTPUT not in nodes:  # a bake on show stays on show (bake_nodes.py)
        output.is_active_output = True
    # Cycles would build a light tree over every emissive triangle of the look, which no
    # ray ever samples (the look has no BSDF): same image, about 150 ms less per render.
    material.cycles.emission_sampling = "NONE"


def revert(material: bpy.types.Material) -> None:
    """Remove the GL look and restore exactly what ``apply`` found."""
    record = material.get(BACKUP)
    if record is None:
        return
    check_editable(material)
    tree = material.node_tree
    if tree is not None:
        nodes = list(owned_nodes(tree).values())
        _remove_owned_drivers(tree, nodes)
        for node in nodes:
            tree.nodes.remove(node)
        for name, target in record["targets"].items():
            if name in tree.nodes:
                tree.nodes[name].target = target
        for name in record["active_outputs"]:
            if name in tree.nodes:
                tree.nodes[name].is_active_output = True
        active = tree.nodes.get(record["active_node"])
        if active is not None:
            tree.nodes.active = active
        if not record["had_animation"] and tree.animation_data is not None \
                and not tree.animation_data.drivers and tree.animation_data.action is None:
            tree.animation_data_clear()
    sampling = record.get("emission_sampling", "")
    if sampling:
        material.cycles.emission_sampling = sampling
    else:
        material.cycles.property_unset("emission_sampling")
    if _uses_nodes(material) != record["use_nodes"]:
        material.use_nodes = record["use_nodes"]
    # GL values that apply created go again unless the user has tuned them since.
    for parameter in MATERIAL_PARAMETERS:
        if parameter.key in record["created_props"] and \
                storage.get_value(material, parameter) == parameter.default:
            material.pop(parameter.key, None)
    del material[BACKUP]


def node_count(material: bpy.types.Material) -> int:
    """Nodes the GL look evaluates in this material (0 when it is not applied)."""
    tree = material.node_tree
    if tree is None or not is_applied(material):
        return 0
    output = owned_nodes(tree).get(ROLE_OUTPUT)
    return evaluated_node_count(tree, output) if output is not None else 0
