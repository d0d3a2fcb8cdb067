"""Putting the GL look into a material's own node tree, and taking it out again exactly.

The user's nodes are never touched beyond what is recorded and restored: tagged nodes are
added (the look: a per-pixel model group and/or the per-vertex colour, an Emission shader, a
Material Output made active), other outputs' targets are set to All so that ours wins
(Blender prefers an output with the exact render target), and a record in
``material["gl_lighting_backup"]`` says what to restore. The record is a plain custom
property, so it survives saving and works without the add-on. Our nodes carry the record's
random token: a user's node with a ``gl_lighting`` property of its own is never ours.

The look is per object: an object carries it when its ``gl_lighting_look`` custom property
is 1 (read by an Attribute node of type Object). Where the material also has users without
the look, their pixels keep the user's own surface, volume and displacement. Where some
users are lit per vertex and others per pixel, the pixel takes the per-vertex colour where
the geometry carries it (``geometry_model.LIT_PER_VERTEX``), else the per-pixel model.
"""

from __future__ import annotations

import secrets

import bpy

from ...node_groups.equation.parameters import MATERIAL_PARAMETERS
from ...node_groups.geometry_model import LIT_PER_VERTEX
from ...node_groups.material_sockets import PARAMETERS, drive_material_sockets
from ...node_groups.node_builder import mix_colors
from ...node_groups.shader_model import COLOR
from ..core import storage
from ..core.ownership import (
    AOV_GATE_ROLES,
    AOV_ROLES,
    BACKUP,
    OBJECT_FLAG,
    OWNER,
    ROLE_BAKE_OUTPUT,
    ROLE_CHOICE,
    ROLE_EMISSION,
    ROLE_FLAG,
    ROLE_GROUP,
    ROLE_OUTPUT,
    ROLE_OWN_DISPLACEMENT,
    ROLE_OWN_SURFACE,
    ROLE_OWN_VOLUME,
    ROLE_VERTEX,
    check_editable,
    is_applied,
    is_owned,
    new_owned,
    owned_nodes,
)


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
        "token": secrets.token_hex(8),
    }



def _remove_owned_drivers(material: bpy.types.Material, nodes) -> None:
    """Remove the drivers of our ``nodes``; animation data left empty that the tree did not
    have before Apply goes too (Phong drives the model group, Flat/Gouraud do not: a round
    trip leaves the tree as it was)."""
    tree = material.node_tree
    animation = tree.animation_data
    if animation is None:
        return
    prefixes = tuple(f'nodes["{n.name}"]' for n in nodes)
    for fcurve in [fc for fc in animation.drivers if fc.data_path.startswith(prefixes)]:
        animation.drivers.remove(fcurve)
    if not material[BACKUP]["had_animation"] and not animation.drivers \
            and animation.action is None:
        tree.animation_data_clear()


def _input_names(group: bpy.types.NodeTree | None) -> list[str]:
    if group is None:
        return []
    return [item.name for item in group.interface.items_tree
            if item.item_type == "SOCKET" and item.in_out == "INPUT"]


def _fully_driven(tree: bpy.types.NodeTree, group: bpy.types.Node) -> bool:
    """Whether every input of the model group node has its drivers (3 for a colour)."""
    if tree.animation_data is None:
        return False
    prefix = f'nodes["{group.name}"].inputs['
    driven = {(fc.data_path, fc.array_index) for fc in tree.animation_data.drivers
              if fc.data_path.startswith(prefix) and fc.is_valid}
    wanted = sum(3 if PARAMETERS[s.name].is_color else 1 for s in group.inputs)
    return len(driven) == wanted


def _own_output(material: bpy.types.Material) -> bpy.types.Node | None:
    """The output the user's shader rendered through in Cycles before the look."""
    tree, record = material.node_tree, material[BACKUP]
    names = [n for n in record["active_outputs"]
             if n in tree.nodes and not is_owned(material, tree.nodes[n])]
    by_target = sorted(names, key=lambda n: record["targets"].get(n, "ALL") not in
                       ("ALL", "CYCLES"))
    return tree.nodes[by_target[0]] if by_target else None


def _sync_role(material: bpy.types.Material, nodes: dict, role: str, bl_idname: str,
               needed: bool, location: tuple[float, float]) -> bpy.types.Node | None:
    """The owned node of ``role``: created if needed and missing, removed if not needed."""
    tree = material.node_tree
    node = nodes.get(role)
    if node is not None and not needed:
        _remove_owned_drivers(material, (node,))
        tree.nodes.remove(node)
        nodes.pop(role)
        return None
    if node is None and needed:
        node = nodes[role] = new_owned(material, role, bl_idname)
        node.location = location
    return node


def _ensure_role(material: bpy.types.Material, nodes: dict, role: str, bl_idname: str,
                 location: tuple[float, float]) -> bpy.types.Node:
    """The owned node of ``role``, created if missing."""
    node = _sync_role(material, nodes, role, bl_idname, True, location)
    assert node is not None
    return node


def apply(material: bpy.types.Material, scene: bpy.types.Scene,
          model_group: bpy.types.NodeTree | None,
          vertex_group: bpy.types.NodeTree | None, keep_own: bool) -> None:
    """Give ``material`` the GL look of ``scene`` (again: update in place): per pixel by
    ``model_group``, per vertex by the colour ``vertex_group`` reads, or both (each object
    as its geometry says); ``keep_own``: objects without the look keep the user's shader."""
    check_editable(material)
    if not is_applied(material):
        _record(material)
        for parameter in MATERIAL_PARAMETERS:
            storage.ensure(material, parameter)
    material[OWNER] = scene
    if not _uses_nodes(material):
        material.use_nodes = True
    tree = material.node_tree
    nodes = owned_nodes(material)
    x = max((n.location.x for n in tree.nodes if not is_owned(material, n)), default=0.0) + 300.0
    # The group node holds the only tree the material needs (so switching the shading keeps
    # the node); the per-vertex colour gets its own node only where both are needed.
    both = model_group is not None and vertex_group is not None
    group = _ensure_role(material, nodes, ROLE_GROUP, "ShaderNodeGroup", (x, 300.0))
    vertex = _sync_role(material, nodes, ROLE_VERTEX, "ShaderNodeGroup", both, (x, 500.0))
    choice = _sync_role(material, nodes, ROLE_CHOICE, "ShaderNodeMix", both, (x + 250.0, 450.0))
    emission = _ensure_role(material, nodes, ROLE_EMISSION, "ShaderNodeEmission",
                            (x + 500.0, 300.0))
    output = _ensure_role(material, nodes, ROLE_OUTPUT, "ShaderNodeOutputMaterial",
                          (x + 1000.0, 300.0))
    own = _own_output(material) if keep_own else None
    linked = {name: own.inputs[name].links[0].from_socket
              for name in ("Surface", "Volume", "Displacement")
              if own.inputs[name].is_linked} if own is not None else {}
    flag = _sync_role(material, nodes, ROLE_FLAG, "ShaderNodeAttribute", own is not None,
                      (x + 500.0, 600.0))
    roles = ((ROLE_OWN_SURFACE, "ShaderNodeMixShader", "Surface"),
             (ROLE_OWN_VOLUME, "ShaderNodeMixShader", "Volume"),
             (ROLE_OWN_DISPLACEMENT, "ShaderNodeMix", "Displacement"))
    mixes = {name: _sync_role(material, nodes, role, bl_idname,
                              own is not None and (name == "Surface" or name in linked),
                              (x + 750.0, 300.0 - 200.0 * i))
             for i, (role, bl_idname, name) in enumerate(roles)}

    # Applied already (re-apply, or a light culled in or out): the drivers, which name the
    # group node's inputs by index, stay valid while the inputs keep their names and order.
    keep_drivers = model_group is not None and _fully_driven(tree, group) \
        and _input_names(group.node_tree) == _input_names(model_group)
    if not keep_drivers:
        _remove_owned_drivers(material, (group,))
    primary = model_group or vertex_group
    if group.node_tree is not primary:
        group.node_tree = primary
    _set(group, "width", 200.0)
    if model_group is not None and not keep_drivers:
        drive_material_sockets(group, material)
    if vertex is not None and vertex.node_tree is not vertex_group:
        vertex.node_tree = vertex_group
    if choice is not None and vertex is not None:  # both, or neither
        color = mix_colors(tree, choice, vertex.outputs[LIT_PER_VERTEX], group.outputs[COLOR],
                           vertex.outputs[COLOR])
    else:
        color = group.outputs[COLOR]
    _link(tree, color, emission.inputs["Color"])
    _set(emission.inputs["Strength"], "default_value", 1.0)
    # An AOV Output per term pass the model group provides (``term_passes``), none else.
    for i, (role, aov_name) in enumerate(AOV_ROLES.items()):
        wanted = model_group is not None and aov_name in group.outputs
        aov = _sync_role(material, nodes, role, "ShaderNodeOutputAOV", wanted,
                         (x + 250.0, 150.0 - 150.0 * i))
        gate = _sync_role(material, nodes, AOV_GATE_ROLES[role], "ShaderNodeVectorMath",
                          wanted and flag is not None, (x + 100.0, 150.0 - 150.0 * i))
        if aov is not None:
            _set(aov, "aov_name", aov_name)
            term = group.outputs[aov_name]
            if gate is not None:
                assert flag is not None  # the gate is synced with it
                _set(gate, "operation", "MULTIPLY")
                _link(tree, term, gate.inputs[0])
                _link(tree, flag.outputs["Fac"], gate.inputs[1])
                term = gate.outputs[0]
            _link(tree, term, aov.inputs["Color"])
    if own is None:
        _link(tree, emission.outputs[0], output.inputs["Surface"])
    else:
        assert flag is not None  # synced with own
        flag.attribute_type, flag.attribute_name = "OBJECT", OBJECT_FLAG
        _route_own(tree, mixes, linked, flag.outputs["Fac"], emission, output)
    for other in tree.nodes:
        if other.bl_idname == "ShaderNodeOutputMaterial" and not is_owned(material, other):
            _set(other, "target", "ALL")
    _set(output, "target", "ALL")
    if ROLE_BAKE_OUTPUT not in nodes:  # a bake on show stays on show (bake_nodes.py)
        _set(output, "is_active_output", True)
    # Cycles would build a light tree over every emissive triangle of the look, which no
    # ray ever samples (the look has no BSDF): same image, about 150 ms less per render.
    _set(material.cycles, "emission_sampling", "NONE")


# An update pass finds most of the material as it would make it. Each edit of the tree
# updates it and everything that uses it, so what already is as wanted is left alone.
def _set(owner: bpy.types.bpy_struct, prop: str, value: object) -> None:
    if getattr(owner, prop) != value:
        setattr(owner, prop, value)


def _link(tree: bpy.types.NodeTree, source: bpy.types.NodeSocket,
          destination: bpy.types.NodeSocket) -> None:
    if not any(link.from_socket == source for link in destination.links):
        tree.links.new(source, destination)


def _route_own(tree: bpy.types.NodeTree, mixes: dict, linked: dict, has_look,
               emission: bpy.types.Node, output: bpy.types.Node) -> None:
    """Objects with the look (flag 1) get the emission and no volume or displacement, as
    everywhere else; the others get what the user's output received."""
    surface = mixes["Surface"]
    tree.links.new(has_look, surface.inputs["Fac"])
    if "Surface" in linked:
        tree.links.new(linked["Surface"], surface.inputs[1])
    tree.links.new(emission.outputs[0], surface.inputs[2])
    tree.links.new(surface.outputs[0], output.inputs["Surface"])
    volume = mixes["Volume"]
    if volume is not None:
        tree.links.new(has_look, volume.inputs["Fac"])
        tree.links.new(linked["Volume"], volume.inputs[1])
        tree.links.new(volume.outputs[0], output.inputs["Volume"])
    displacement = mixes["Displacement"]
    if displacement is not None:
        displacement.data_type = "VECTOR"
        by_id = {s.identifier: s for s in displacement.inputs}
        tree.links.new(has_look, by_id["Factor_Float"])
        tree.links.new(linked["Displacement"], by_id["A_Vector"])
        by_id["B_Vector"].default_value = (0.0, 0.0, 0.0)
        result = next(s for s in displacement.outputs if s.identifier == "Result_Vector")
        tree.links.new(result, output.inputs["Displacement"])


def revert(material: bpy.types.Material) -> None:
    """Remove the GL look and restore exactly what ``apply`` found."""
    record = material.get(BACKUP)
    if record is None:
        return
    check_editable(material)
    tree = material.node_tree
    if tree is not None:
        nodes = list(owned_nodes(material).values())
        _remove_owned_drivers(material, nodes)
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
    sampling = record.get("emission_sampling", "")
    if sampling:
        material.cycles.emission_sampling = sampling
    else:
        material.cycles.property_unset("emission_sampling")
    if _uses_nodes(material) != record["use_nodes"]:
        material.use_nodes = record["use_nodes"]
    # GL values that apply created go again unless the user has tuned them since.
    for parameter in MATERIAL_PARAMETERS:
        if parameter.key in record["created_props"] and storage.is_default(material, parameter):
            material.pop(parameter.key, None)
    material.pop(OWNER, None)
    del material[BACKUP]
