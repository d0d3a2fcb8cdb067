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


def _assert_nothing_of_ours_left() -> None:
    for material in bpy.data.materials:
        assert "gl_lighting_backup" not in material, material.name
        if material.node_tree is not None:
            assert not [n.name for n in material.node_tree.nodes if "gl_lighting" in n]
    assert not [g.name for g in bpy.data.node_groups if g.name.startswith("GL ")]
    for obj in bpy.data.objects:
        assert not [m.name for m in obj.modifiers if m.type == "NODES" and m.node_group
                    and m.node_group.name.startswith("GL ")], obj.name
        assert "gl_lighting_modifier" not in obj, obj.name


@pytest.mark.parametrize("shading", ["PHONG", "GOURAUD"])
@pytest.mark.parametrize("slot_link", ["DATA", "OBJECT"])
def test_material_swapped_off_while_applied_is_reverted(gl, shading, slot_link):
    """The object's material replaced by another while applied; the old one lives on
    (a fake user, another object in no scene): Revert restores it and the object."""
    td.basic_scene()
    lit, other = td.make_textured("Lit"), td.new_material("Other")
    obj = td.add_mesh_object("Quad", lit)
    obj.material_slots[0].link = slot_link
    obj.material_slots[0].material = lit
    lit.use_fake_user = True
    before = td.dump_file()
    _apply(shading)
    obj.material_slots[0].material = other
    td.settle()
    _revert()
    _assert_nothing_of_ours_left()
    obj.material_slots[0].material = lit
    td.assert_same(before, td.dump_file(), "after apply, swap, revert, swap back")


@pytest.mark.parametrize("shading", ["PHONG", "GOURAUD"])
def test_material_deleted_while_applied_leaves_nothing(gl, shading):
    td.basic_scene()
    td.add_mesh_object("Kept", td.make_two_outputs("Keep"), location=(1.5, 0.0, 0.0))
    doomed = td.new_material("Doomed")
    obj = td.add_mesh_object("Quad", doomed)
    td.add_user_modifiers(obj)
    _apply(shading)
    bpy.data.materials.remove(doomed)
    td.settle()
    _revert()
    _assert_nothing_of_ours_left()
    assert [m.name for m in obj.modifiers] == ["Subdivision", "GL Lighting (mine)"]


def test_object_unlinked_while_applied_is_reverted(gl):
    """An object (and so its material) taken out of the scene while applied under Gouraud,
    kept in the file: Revert still takes the look off both."""
    td.basic_scene()
    material = td.new_material("Plain")
    obj = td.add_mesh_object("Quad", material)
    obj.use_fake_user = True
    before = td.dump_file()
    _apply("GOURAUD")
    bpy.context.scene.collection.objects.unlink(obj)
    td.settle()
    _revert()
    _assert_nothing_of_ours_left()
    bpy.context.scene.collection.objects.link(obj)
    td.assert_same(before, td.dump_file(), "after apply, unlink, revert, link")
