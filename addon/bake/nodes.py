"""Showing a bake in the material: the baked colours straight into an active Material Output,
unlit, as Blender renders a colour in a shader socket (emission of strength 1) and as the glTF
exporter recognises ``KHR_materials_unlit`` (with ``COLOR_0`` when the colour is a Color
Attribute, ``baseColorTexture`` when it is an Image Texture).

The nodes are tagged like Apply's (``material_tree``), so Revert removes them and restores
the outputs Apply recorded. Where the renderers must show more than the exporter's colour,
they read outputs of their own target (an output of the exact target wins over an All
output): with two-sided lighting the front or back colour by facing, and on objects
without the look that share the material the user's own shader, as the live look shows
them. The exporter reads only the active output, which shows the front colour (glTF has
one colour per vertex).
"""

from __future__ import annotations

import bpy

from ...node_groups.node_builder import mix_colors
from ..core import ownership
from ..core.ownership import ROLE_BAKE_OUTPUT, is_owned, new_owned, owned_nodes

ROLE_FRONT, ROLE_BACK, ROLE_FACING, ROLE_MIX = "bake_front", "bake_back", "bake_facing", "bake_mix"
ROLE_IMAGE, ROLE_UV, ROLE_OWN = "bake_image", "bake_uv", "bake_own"
RENDER_TARGETS = {"bake_output_cycles": "CYCLES", "bake_output_eevee": "EEVEE"}
_NAMES = {ROLE_FRONT: "GL Bake Color", ROLE_BACK: "GL Bake Back Color",
          ROLE_FACING: "GL Bake Facing", ROLE_MIX: "GL Bake Front or Back",
          ROLE_IMAGE: "GL Bake Image", ROLE_UV: "GL Bake UV",
          ROLE_OWN: "GL Bake or Own Surface",
          "bake_output_cycles": "GL Bake Output (Cycles)",
          "bake_output_eevee": "GL Bake Output (EEVEE)"}


def is_bake_role(role: str) -> bool:
    return role.startswith("bake_")


def remove(material: bpy.types.Material) -> None:
    """Take a bake off the material: the live look's output is active again."""
    tree = material.node_tree
    for role, node in owned_nodes(material).items():
        if is_bake_role(role):
            tree.nodes.remove(node)
    output = owned_nodes(material).get(ownership.ROLE_OUTPUT)
    if output is not None:
        output.is_active_output = True


def _node(material: bpy.types.Material, role: str, bl_idname: str, x: float, y: float):
    node = new_owned(material, role, bl_idname, _NAMES.get(role, ""))
    node.location = (x, y)
    return node


def _origin(material: bpy.types.Material) -> tuple[float, float]:
    right = max((n.location.x for n in material.node_tree.nodes
                 if not is_owned(material, n)), default=0.0)
    return right + 300.0, -200.0


def _show(material: bpy.types.Material, color: bpy.types.NodeSocket, x: float,
          y: float) -> None:
    output = _node(material, ROLE_BAKE_OUTPUT, "ShaderNodeOutputMaterial", x + 500.0, y)
    output.target = "ALL"
    material.node_tree.links.new(color, output.inputs["Surface"])
    output.is_active_output = True


def _render_outputs(material: bpy.types.Material, color: bpy.types.NodeSocket, x: float,
                    y: float) -> None:
    """Cycles' and EEVEE's outputs: ``color`` on objects with the look; where objects
    without it share the material, what the look's output gives them (the user's shader)."""
    tree = material.node_tree
    nodes = owned_nodes(material)
    own, look_output = nodes.get(ownership.ROLE_OWN_SURFACE), nodes[ownership.ROLE_OUTPUT]
    surface = color
    if own is not None:
        mix = _node(material, ROLE_OWN, "ShaderNodeMixShader", x + 250.0, y - 450.0)
        mix.inputs["Fac"].default_value = 1.0  # the bake, once no object lacks the look
        tree.links.new(nodes[ownership.ROLE_FLAG].outputs["Fac"], mix.inputs["Fac"])
        if own.inputs[1].is_linked:
            tree.links.new(own.inputs[1].links[0].from_socket, mix.inputs[1])
        tree.links.new(color, mix.inputs[2])
        surface = mix.outputs[0]
    for k, (role, target) in enumerate(RENDER_TARGETS.items()):
        output = _node(material, role, "ShaderNodeOutputMaterial", x + 500.0, y - 150.0 * (k + 1))
        output.target = target
        tree.links.new(surface, output.inputs["Surface"])
        for name in ("Volume", "Displacement"):  # the user's, on objects without the look
            if look_output.inputs[name].is_linked:
                tree.links.new(look_output.inputs[name].links[0].from_socket,
                               output.inputs[name])
    # A new output may have taken the active flag: the exporter reads the active one.
    owned_nodes(material)[ROLE_BAKE_OUTPUT].is_active_output = True


def _keeps_own(material: bpy.types.Material) -> bool:
    """Whether objects without the look share the material (they show the user's shader)."""
    return ownership.ROLE_OWN_SURFACE in owned_nodes(material)


def show_attribute(material: bpy.types.Material, front: str, back: str | None) -> None:
    """The colour attribute ``front`` (``back`` on back faces, if given), unlit."""
    remove(material)
    tree = material.node_tree
    x, y = _origin(material)
    front_node = _node(material, ROLE_FRONT, "ShaderNodeVertexColor", x, y)
    front_node.layer_name = front
    _show(material, front_node.outputs["Color"], x, y)
    if back is None:
        if _keeps_own(material):
            _render_outputs(material, front_node.outputs["Color"], x, y)
        return
    back_node = _node(material, ROLE_BACK, "ShaderNodeVertexColor", x, y - 150.0)
    back_node.layer_name = back
    facing = _node(material, ROLE_FACING, "ShaderNodeNewGeometry", x, y + 250.0)
    mix = _node(material, ROLE_MIX, "ShaderNodeMix", x + 250.0, y - 150.0)
    result = mix_colors(tree, mix, facing.outputs["Backfacing"], front_node.outputs["Color"],
                        back_node.outputs["Color"])
    _render_outputs(material, result, x, y)


def show_image(material: bpy.types.Material, image: bpy.types.Image, uv_map: str) -> None:
    """The baked image on the UV map it was baked on, unlit."""
    remove(material)
    tree = material.node_tree
    x, y = _origin(material)
    uv = _node(material, ROLE_UV, "ShaderNodeUVMap", x - 200.0, y)
    uv.uv_map = uv_map
    texture = _node(material, ROLE_IMAGE, "ShaderNodeTexImage", x, y)
    texture.image = image
    texture.interpolation = "Linear"
    tree.links.new(uv.outputs["UV"], texture.inputs["Vector"])
    _show(material, texture.outputs["Color"], x, y)
    if _keeps_own(material):
        _render_outputs(material, texture.outputs["Color"], x, y)
