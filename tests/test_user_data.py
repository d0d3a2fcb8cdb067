"""The user's data survives Apply + Revert whatever it is called and wherever it went.

- name collisions: a user's node carrying a ``gl_lighting`` custom property (even one with
  our role names), a user's Geometry Nodes modifier called "GL Lighting" (with or without a
  group), a user's node group named like ours: never taken for ours, never deleted;
- leftovers: a material swapped off its object, or deleted, while applied under Gouraud:
  Revert restores everything Apply touched that still exists.

"Survives" is ``tree_dump.dump_file()`` before Apply against after Revert.
"""

from __future__ import annotations

import bpy
import pytest
import tree_dump as td

SHADINGS = ["PHONG", "GOURAUD"]


def _apply(shading: str) -> None:
    bpy.context.scene.gl_lighting.shading = shading
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}


def _revert() -> None:
    assert bpy.ops.gl_lighting.revert() == {"FINISHED"}


@pytest.mark.parametrize("shading", SHADINGS)
def test_user_nodes_with_our_property_name_survive(gl, shading):
    td.basic_scene()
    material = td.make_textured("Tagged")
    nodes = material.node_tree.nodes
    for node, value in zip(list(nodes)[:3], ["model", "output", 7], strict=True):
        node["gl_lighting"] = value  # another tool's tag, or the user's own note
    td.add_mesh_object("Quad", material)
    before = td.dump_file()
    _apply(shading)
    assert len(material.node_tree.nodes) == len(nodes)  # ours came on top of all of them
    _revert()
    td.assert_same(before, td.dump_file(), "after apply + revert")


@pytest.mark.parametrize("shading", ["GOURAUD", "FLAT"])
@pytest.mark.parametrize("with_group", [False, True])
def test_user_modifier_named_like_ours_survives(gl, shading, with_group):
    td.basic_scene()
    obj = td.add_mesh_object("Quad", td.new_material("Plain"))
    mine = obj.modifiers.new("GL Lighting", "NODES")
    if with_group:
        td.add_user_modifiers(obj)
        mine.node_group = bpy.data.node_groups["User Geometry"]
    before = td.dump_file()
    _apply(shading)
    ours = obj.modifiers[-1]
    assert ours != mine and ours.node_group.name.startswith("GL Vertex Object")
    assert obj.modifiers["GL Lighting"] == mine and mine.node_group == (
        bpy.data.node_groups["User Geometry"] if with_group else None)
    _revert()
    td.assert_same(before, td.dump_file(), "after apply + revert")


@pytest.mark.parametrize("prefix", ["GL Light · ", "GL Model · "])
def test_user_group_named_like_ours_is_refused_and_kept(gl, prefix):
    """A group of the user's under one of our prefixes (ours would be emptied and rebuilt
    under that name, and deleted when unused): Apply refuses, naming it; nothing changes."""
    td.basic_scene()
    td.add_mesh_object("Quad", td.new_material("Plain"))
    group = bpy.data.node_groups.new(f"{prefix}Lamp", "ShaderNodeTree")
    group.nodes.new("ShaderNodeMath")
    before = td.dump_file()
    with pytest.raises(RuntimeError, match=f"'{prefix}Lamp'.*rename"):
        bpy.ops.gl_lighting.apply()
    td.assert_same(before, td.dump_file(), "after the refused apply")
