"""What in the user's data belongs to GL Lighting: the marks the look and the bake leave
(custom properties on materials, nodes and objects) and the questions asked of them.

Shared by the look (which puts its nodes into a material's tree), the bake (its output
nodes), the inspector and the comparison (which only read): a node is ours when it carries
our role tag and the material record's random token, so a user's node with a
``gl_lighting`` property of its own is never ours.
"""

from __future__ import annotations

import bpy

from ...node_groups.shader_model import TERM_PASSES, evaluated_node_count

TAG = "gl_lighting"  # custom property on the nodes this add-on owns: their role
TOKEN = "gl_lighting_owner"  # on the same nodes: the random token of the material's record
BACKUP = "gl_lighting_backup"
OWNER = "gl_lighting_scene"  # custom property: the scene whose lights the look uses
OBJECT_FLAG = "gl_lighting_look"  # custom property: 1 on every object that has the look
# Custom property on an object: the persistent_uid of our Flat/Gouraud modifier
# (``shading/vertex_shading.py``).
MODIFIER_RECORD = "gl_lighting_modifier"
INSPECTION_KEY = "gl_lighting_inspection"  # scene custom property: the last inspection
ROLE_GROUP, ROLE_EMISSION, ROLE_OUTPUT = "model", "emission", "output"
ROLE_VERTEX, ROLE_CHOICE = "vertex", "choice"
ROLE_BAKE_OUTPUT = "bake_output"
ROLE_FLAG, ROLE_OWN_SURFACE, ROLE_OWN_VOLUME, ROLE_OWN_DISPLACEMENT = (
    "flag", "own surface", "own volume", "own displacement")
NODE_NAMES = {ROLE_GROUP: "GL Lighting", ROLE_EMISSION: "GL Lighting Emission",
              ROLE_OUTPUT: "GL Lighting Output", ROLE_VERTEX: "GL Lighting Per Vertex",
              ROLE_CHOICE: "GL Lighting Per Vertex or Pixel",
              ROLE_FLAG: "GL Lighting Object Has Look",
              ROLE_OWN_SURFACE: "GL Lighting or Own Surface",
              ROLE_OWN_VOLUME: "GL Lighting or Own Volume",
              ROLE_OWN_DISPLACEMENT: "GL Lighting or Own Displacement",
              ROLE_BAKE_OUTPUT: "GL Bake Output"}
# AOV Output nodes of the term passes, one per pass: role "aov <field>".
AOV_ROLES = {f"aov {field}": name for field, name in TERM_PASSES.items()}
NODE_NAMES |= {role: f"{name} AOV" for role, name in AOV_ROLES.items()}
# Where objects without the look share the material: each pass times the look's flag, so
# their pixels stay 0 in it, as everywhere the look does not light (role "aov gate <field>").
AOV_GATE_ROLES = {role: role.replace("aov", "aov gate", 1) for role in AOV_ROLES}
NODE_NAMES |= {gate: f"{AOV_ROLES[role]} Where Lit" for role, gate in AOV_GATE_ROLES.items()}
NODE_COLOR = (0.55, 0.35, 0.15)


class MaterialSkipped(Exception):
    """The material cannot be given the GL look; the message says why."""


def is_applied(material: bpy.types.Material) -> bool:
    return BACKUP in material


def is_legacy(material: bpy.types.Material) -> bool:
    """Whether the material carries a look of GL Lighting 0.1.0 (a record without a token)
    that ``legacy_looks`` has not taken up."""
    record = material.get(BACKUP)
    return record is not None and "token" not in record


def owner(material: bpy.types.Material) -> bpy.types.Scene | None:
    """The scene whose lights light the material's look (None: not applied, or that scene
    is gone)."""
    scene = material.get(OWNER) if is_applied(material) else None
    return scene if isinstance(scene, bpy.types.Scene) else None


def is_owned(material: bpy.types.Material, node: bpy.types.Node) -> bool:
    record = material.get(BACKUP)
    token = record.get("token") if record is not None else None
    return token is not None and node.get(TOKEN) == token and isinstance(node.get(TAG), str)


def owned_nodes(material: bpy.types.Material) -> dict[str, bpy.types.Node]:
    tree = material.node_tree
    return {node[TAG]: node for node in tree.nodes if is_owned(material, node)} if tree else {}


def check_editable(material: bpy.types.Material) -> None:
    if material.library is not None:
        raise MaterialSkipped(f"material '{material.name}' is linked from "
                              f"'{material.library.filepath}' (read-only)")
    if getattr(material, "override_library", None) is not None:
        raise MaterialSkipped(f"material '{material.name}' is a library override")
    if material.is_grease_pencil:
        raise MaterialSkipped(f"material '{material.name}' is a Grease Pencil material")
    if is_legacy(material):
        raise MaterialSkipped(f"material '{material.name}' has a look of GL Lighting 0.1.0 "
                              "whose nodes were edited since: left as it is (revert it "
                              "with 0.1.0)")


def new_owned(material: bpy.types.Material, role: str, bl_idname: str,
              name: str = "") -> bpy.types.Node:
    """A node of ours: tagged with its role and the record's token, so that revert removes
    it."""
    node = material.node_tree.nodes.new(bl_idname)
    node[TAG], node[TOKEN] = role, material[BACKUP]["token"]
    node.name = node.label = name or NODE_NAMES[role]
    node.use_custom_color, node.color = True, NODE_COLOR
    return node


def node_count(material: bpy.types.Material) -> int:
    """Nodes the GL look evaluates in this material (0 when it is not applied)."""
    tree = material.node_tree
    if tree is None or not is_applied(material):
        return 0
    nodes = owned_nodes(material)
    output = nodes.get(ROLE_OUTPUT)
    if output is None:
        return 0
    return evaluated_node_count(tree, output, *(nodes[r] for r in AOV_ROLES if r in nodes))
