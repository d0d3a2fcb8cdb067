"""Looks applied with GL Lighting 0.1.0, taken up so that Revert and Apply treat them as this
version's own.

0.1.0 recorded less. A material's record (``gl_lighting_backup``, the same keys otherwise)
had no token and its nodes only their role (``gl_lighting``); the material did not name its
scene, objects had no flag, the Gouraud/Flat modifier was known by its name ("GL Lighting")
and the groups by theirs. It added exactly three nodes to a material, chained: a group node
(role "model") into an Emission (role "emission") into a Material Output (role "output").

Three nodes are taken for 0.1.0's only all together: one of each role, of those types, with
0.1.0's names, linked so, the group one of 0.1.0's, and none of them a node the record names
as the user's (their outputs, their active node). The record then gets a token and the three
nodes carry it, as this version's Apply makes them; the material names the scene whose
objects use it, and those objects get the flag. A modifier is 0.1.0's where it is the one
Geometry Nodes modifier with 0.1.0's name and an object group of 0.1.0's names. The groups
those nodes and modifiers use, and the groups inside them under 0.1.0's names, get the
generated mark, so they go once unused. A user's node with a ``gl_lighting`` property, a
user's modifier called "GL Lighting" and a user's group under these names are never taken.
"""

from __future__ import annotations

import secrets
from dataclasses import dataclass, field
from typing import Any

import bpy

from ...node_groups.geometry_model import ATTRIBUTE_PREFIX, OBJECT_PREFIX, VERTEX_PREFIX
from ...node_groups.group_sockets import GENERATED_KEY, GENERATED_MARK
from ...node_groups.shader_model import MODEL_PREFIX
from ...node_groups.sources import LIGHT_PREFIX, SCENE_PREFIX
from ..core import scene_reader
from ..core.ownership import (
    BACKUP,
    NODE_NAMES,
    OBJECT_FLAG,
    OWNER,
    ROLE_EMISSION,
    ROLE_GROUP,
    ROLE_OUTPUT,
    TAG,
    TOKEN,
    is_legacy,
)
from ..shading import vertex_shading

_NODE_TYPES = {ROLE_GROUP: "ShaderNodeGroup", ROLE_EMISSION: "ShaderNodeEmission",
               ROLE_OUTPUT: "ShaderNodeOutputMaterial"}
_MATERIAL_GROUPS = (MODEL_PREFIX, ATTRIBUTE_PREFIX)  # what 0.1.0's group node held
_GROUPS = (MODEL_PREFIX, LIGHT_PREFIX, SCENE_PREFIX, VERTEX_PREFIX, OBJECT_PREFIX,
           ATTRIBUTE_PREFIX)  # every group name 0.1.0 made


_ABSENT = object()


@dataclass
class TakeUp:
    """What a take-up wrote, each custom property with the value it had, so that
    :meth:`undo` puts the file back as it was (an Apply cancelled before it wrote)."""

    written: list[tuple[Any, str, Any]] = field(default_factory=list)  # (owner, key, before)

    def set(self, owner: Any, key: str, value: Any) -> None:
        before = owner.get(key, _ABSENT)
        if before is _ABSENT or before != value:
            self.written.append((owner, key, before))
            owner[key] = value

    def undo(self) -> None:
        for owner, key, before in reversed(self.written):
            if before is _ABSENT:
                del owner[key]
            else:
                owner[key] = before
        self.written.clear()


def _fed_by(socket: bpy.types.NodeSocket, node: bpy.types.Node) -> bool:
    return socket.is_linked and socket.links[0].from_node == node


def _nodes(material: bpy.types.Material) -> list[bpy.types.Node] | None:
    """0.1.0's group, Emission and Output nodes in the material, or None if they are not
    all there exactly as 0.1.0 made them."""
    tree, record = material.node_tree, material[BACKUP]
    if tree is None:
        return None
    users = {*record.get("active_outputs", ()), *record.get("targets", {}),
             record.get("active_node", "")}
    found: dict[str, list[bpy.types.Node]] = {}
    for node in tree.nodes:
        role = node.get(TAG)
        if (isinstance(role, str) and _NODE_TYPES.get(role) == node.bl_idname
                and TOKEN not in node and node.name not in users
                and node.name.startswith(NODE_NAMES[role])):
            found.setdefault(role, []).append(node)
    if any(len(found.get(role, ())) != 1 for role in _NODE_TYPES):
        return None
    group, emission, output = (found[role][0] for role in (ROLE_GROUP, ROLE_EMISSION,
                                                           ROLE_OUTPUT))
    chained = (group.node_tree is not None and group.node_tree.name.startswith(_MATERIAL_GROUPS)
               and _fed_by(emission.inputs["Color"], group)
               and _fed_by(output.inputs["Surface"], emission))
    return [group, emission, output] if chained else None


def _mark_groups(tree: bpy.types.NodeTree | None, taken: TakeUp) -> None:
    """Mark ``tree`` and the groups under 0.1.0's names inside it as generated."""
    if tree is None or tree.library is not None or not tree.name.startswith(_GROUPS):
        return
    taken.set(tree, GENERATED_KEY, GENERATED_MARK)
    for node in tree.nodes:
        if getattr(node, "node_tree", None) is not None:
            _mark_groups(node.node_tree, taken)


def _take_up_material(material: bpy.types.Material, taken: TakeUp) -> bool:
    nodes = _nodes(material)
    if nodes is None:
        return False
    token = secrets.token_hex(8)
    for node in nodes:
        taken.set(node, TOKEN, token)
    taken.set(material[BACKUP], "token", token)
    _mark_groups(nodes[0].node_tree, taken)
    return True


def _legacy_modifier(obj: bpy.types.Object) -> bpy.types.Modifier | None:
    found = [m for m in obj.modifiers if m.type == "NODES"
             and m.name.startswith(vertex_shading.MODIFIER_NAME) and m.node_group is not None
             and m.node_group.name.startswith(OBJECT_PREFIX)]
    return found[0] if len(found) == 1 else None


def take_up(scene: bpy.types.Scene) -> TakeUp:
    """Take up every 0.1.0 look of the file, and give each applied scene (``scene`` first)
    the materials and objects of it that its objects show: a scene left without them would
    have its look reverted by another scene's Revert as left behind. A material whose 0.1.0
    nodes were edited since stays as it is (``ownership.check_editable`` says so).
    Returns what it wrote, to undo."""
    written = TakeUp()
    taken = {m.as_pointer() for m in bpy.data.materials
             if m.library is None and is_legacy(m) and _take_up_material(m, written)}
    modified = set()
    for obj in bpy.data.objects:
        modifier = _legacy_modifier(obj) if obj.library is None \
            and vertex_shading.RECORD not in obj else None
        if modifier is not None:
            written.set(obj, vertex_shading.RECORD, modifier.persistent_uid)
            _mark_groups(modifier.node_group, written)
            modified.add(obj.as_pointer())
    if taken or modified:  # else there is nothing to give
        for applied in sorted(bpy.data.scenes, key=lambda s: s != scene):
            if applied.gl_lighting.is_applied:
                _give(applied, taken, modified, written)
    return written


def _give(scene: bpy.types.Scene, taken: set[int], modified: set[int], written: TakeUp
          ) -> None:
    """The scene owns the taken-up materials its objects show (unless another scene took
    them first); those objects, and the ones with a taken-up modifier, get the flag."""
    for obj in scene_reader.scene_objects(scene):
        shown = [slot.material for slot in getattr(obj, "material_slots", ())
                 if slot.material is not None and slot.material.as_pointer() in taken
                 and slot.material.get(OWNER, scene) == scene]
        for material in shown:
            written.set(material, OWNER, scene)
        if shown or obj.as_pointer() in modified:
            written.set(obj, OBJECT_FLAG, 1.0)
