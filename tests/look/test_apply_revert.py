"""Data safety of Apply / Revert: revert gives back exactly what apply found, apply never
duplicates anything, and every way a material can reach an object is handled once.

"Exactly" is ``tree_dump.dump_file()``: every node with all its plain properties, sockets,
links, drivers, custom properties, ``use_nodes``, every object's material slots and modifier
stack, and the names of all node groups.

Undo: ``bpy.ops.ed.undo()`` works headless (bpy module, background) once the undo stack holds
a step to go back to, so it is tested for real, plus the operators' 'UNDO' option.
"""

from __future__ import annotations

import re

import bpy
import numpy as np
import pytest
import tree_dump as td
from exact_render import render, set_up_exact_cycles

SUFFIX = re.compile(r"\.\d{3}$")
BACKUP = "gl_lighting_backup"
TAG = "gl_lighting"


def apply(**kwargs) -> None:
    assert bpy.ops.gl_lighting.apply(**kwargs) == {"FINISHED"}


def revert() -> None:
    assert bpy.ops.gl_lighting.revert() == {"FINISHED"}


def owned(material) -> list[bpy.types.Node]:
    return [n for n in material.node_tree.nodes if TAG in n]


def assert_applied(material) -> None:
    assert BACKUP in material, f"{material.name} was not given the GL look"
    roles = sorted(n[TAG] for n in owned(material))
    assert roles == ["emission", "model", "output"], (material.name, roles)
    outputs = [n for n in material.node_tree.nodes
               if n.bl_idname == "ShaderNodeOutputMaterial" and n.is_active_output]
    assert [n[TAG] for n in outputs if TAG in n] == ["output"]


def assert_shading_modifier(obj, shading: str) -> None:
    """GOURAUD/FLAT: the add-on's Geometry Nodes modifier, last; PHONG: none of it."""
    ours = [m for m in obj.modifiers if m.type == "NODES" and m.node_group is not None
            and m.node_group.name.startswith("GL Vertex Object")]
    if shading == "PHONG":
        assert not ours
    else:
        assert len(ours) == 1 and obj.modifiers[-1] == ours[0], list(obj.modifiers)


def assert_lit_objects(shading: str, per_pixel: tuple[str, ...] = ()) -> None:
    """Every mesh object showing a GL material carries the shading modifier iff GOURAUD/FLAT,
    except those named lit per pixel whatever the shading."""
    for obj in bpy.data.objects:
        if obj.type == "MESH" and any(s.material is not None and BACKUP in s.material
                                      for s in obj.material_slots):
            assert_shading_modifier(obj, "PHONG" if obj.name in per_pixel else shading)


def assert_no_duplicate_names() -> None:
    """No data-block, and no node in a material's tree, got a '.001' / '.002' name: apply
    reused what it had made. (Nodes inside the GL groups are free to be 'Math.001'.)"""
    names = [g.name for g in bpy.data.node_groups] + [m.name for m in bpy.data.materials]
    names += [i.name for i in bpy.data.images] + [t.name for t in bpy.data.textures]
    for material in bpy.data.materials:
        if material.node_tree is not None:
            names += [f"{material.name}/{n.name}" for n in material.node_tree.nodes]
    dupes = [n for n in names if SUFFIX.search(n)]
    assert not dupes, f"duplicated names: {dupes}"


def gl_groups() -> list[str]:
    return sorted(g.name for g in bpy.data.node_groups if g.name.startswith("GL "))


def material_trees() -> dict:
    return {m.name: td.dump_tree(m.node_tree) for m in bpy.data.materials}


def snapshot() -> dict:
    td.settle()
    return td.dump_file()


SHADINGS = ("PHONG", "GOURAUD", "FLAT")


def _interesting_scene(key: str, shading: str = "PHONG") -> bpy.types.Material:
    scene = td.basic_scene()
    scene.gl_lighting.shading = shading
    material = td.MAKERS[key]()
    obj = td.add_mesh_object("Object", material)
    td.add_user_modifiers(obj)
    return material


def _check_no_tree_42(before: dict, after: dict, name: str) -> None:
    """4.2, a material without a node tree: apply must turn nodes on, so a tree comes to
    exist and Python cannot remove an embedded tree again. Everything else must be as it was,
    and the leftover tree must not change what the user gets: switching Use Nodes on must give
    Blender's default nodes, as it would have before."""
    material = bpy.data.materials[name]
    assert before["materials"][name]["tree"] is None
    assert after["materials"][name]["use_nodes"] is False
    for dump in (before, after):
        dump["materials"][name]["tree"] = None
    td.assert_same(before, after)
    fresh = bpy.data.materials.new("Fresh")
    fresh.use_nodes = True
    material.use_nodes = True
    expected = sorted(n.bl_idname for n in fresh.node_tree.nodes)
    got = sorted(n.bl_idname for n in material.node_tree.nodes)
    assert got == expected, ("after revert, Use Nodes gives this tree instead of the default: "
                             f"{got}")


# --- apply -> revert restores exactly ------------------------------------------------------


@pytest.mark.parametrize("shading", SHADINGS)
@pytest.mark.parametrize("key", td.INTERESTING)
def test_revert_restores_exactly(gl, key, shading):
    material = _interesting_scene(key, shading)
    name = material.name
    before = snapshot()
    apply()
    assert_applied(material)
    assert td.use_nodes(material)
    assert_shading_modifier(bpy.data.objects["Object"], shading)
    revert()
    after = snapshot()
    assert BACKUP not in bpy.data.materials[name]
    if key == "no_nodes" and not td.IS_5:
        _check_no_tree_42(before, after, name)
    else:
        td.assert_same(before, after)


def test_revert_restores_all_interesting_materials_at_once(gl):
    td.basic_scene()
    materials = td.interesting_materials(td.COMMON)
    for i, (key, material) in enumerate(sorted(materials.items())):
        td.add_mesh_object(f"Object {key}", material, location=(i * 1.5, 0.0, 0.0))
    before = snapshot()
    apply()
    for material in materials.values():
        assert_applied(material)
    revert()
    td.assert_same(before, snapshot())


@pytest.mark.parametrize("shading", ("PHONG", "GOURAUD"))
@pytest.mark.parametrize("key", td.INTERESTING)
def test_revert_after_save_and_reload(gl, key, shading, tmp_path):
    material = _interesting_scene(key, shading)
    name = material.name
    original = tmp_path / "original.blend"
    applied = tmp_path / "applied.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(original))
    bpy.ops.wm.open_mainfile(filepath=str(original))
    before = snapshot()  # what the user has, as a saved file gives it back
    apply()
    applied_dump = snapshot()
    bpy.ops.wm.save_as_mainfile(filepath=str(applied))
    bpy.ops.wm.open_mainfile(filepath=str(applied))
    reloaded = snapshot()
    td.assert_same(applied_dump, reloaded, "the applied file after save/reload")
    assert_applied(bpy.data.materials[name])
    revert()
    after = snapshot()
    if key == "no_nodes" and not td.IS_5:
        _check_no_tree_42(before, after, name)
    else:
        td.assert_same(before, after)


def test_switching_shading_while_applied_then_revert(gl):
    material = _interesting_scene("textured", "PHONG")
    obj = bpy.data.objects["Object"]
    before = snapshot()
    apply()
    for shading in ("GOURAUD", "FLAT", "PHONG", "FLAT"):
        bpy.context.scene.gl_lighting.shading = shading  # rebuilds in place (live sync)
        assert_applied(material)
        assert_shading_modifier(obj, shading)
        assert_no_duplicate_names()
        apply()
        assert_shading_modifier(obj, shading)
    revert()
    td.assert_same(before, snapshot())


def test_user_node_named_like_ours_is_kept(gl):
    """A user's own node called 'GL Lighting' is not the add-on's: kept, ours named apart."""
    td.basic_scene()
    material = td.new_material("Clash")
    frame = material.node_tree.nodes.new("ShaderNodeValue")
    frame.name = "GL Lighting"
    fc = frame.outputs[0].driver_add("default_value")
    fc.driver.expression = "0.5"
    td.add_mesh_object("Object", material)
    before = snapshot()
    apply()
    apply()
    assert_applied(material)
    assert "GL Lighting" in material.node_tree.nodes
    assert TAG not in material.node_tree.nodes["GL Lighting"]
    revert()
    td.assert_same(before, snapshot())


def test_revert_keeps_values_the_user_set(gl):
    """GL values set before apply, or tuned after it, are the user's: revert keeps them;
    values apply created and nobody touched go again."""
    td.basic_scene()
    material = td.new_material("Tuned")
    td.add_mesh_object("Object", material)
    material.gl_lighting.diffuse = (0.1, 0.2, 0.3)
    apply()
    material.gl_lighting.shininess = 12.0
    revert()
    assert tuple(material.gl_lighting.diffuse) == pytest.approx((0.1, 0.2, 0.3))
    assert material["gl_shininess"] == pytest.approx(12.0)
    assert {k for k in td.dump_material(material)["custom"] if k.startswith("gl_")} == {
        "gl_diffuse", "gl_shininess"}


def test_revert_removes_untouched_scene_and_light_values(gl):
    """Apply creates the scene's and every light's GL values (drivers read them); revert must
    take away those nobody set, like it does for materials, so the file is as it was."""
    td.basic_scene()
    td.add_mesh_object("Object", td.new_material("M"))
    before = td.dump_values()
    apply()
    revert()
    td.assert_same(before, td.dump_values(), "scene and light custom properties")


# --- apply again: update in place, never duplicate -----------------------------------------


def test_apply_twice_changes_nothing(gl):
    td.basic_scene()
    materials = td.interesting_materials()
    for key, material in materials.items():
        td.add_mesh_object(f"Object {key}", material)
    apply()
    once = snapshot()
    apply()
    twice = snapshot()
    td.assert_same(once, twice, "a second apply")
    assert_no_duplicate_names()


def _changes_then_fresh(change) -> tuple[dict, list[str], dict, list[str]]:
    """(trees, groups) after apply + change + apply, and after a revert + fresh apply."""
    td.basic_scene()
    for key, material in td.interesting_materials(td.COMMON).items():
        td.add_mesh_object(f"Object {key}", material)
    n_materials = len(bpy.data.materials)
    apply()
    change()
    apply()
    assert len(bpy.data.materials) == n_materials
    assert_no_duplicate_names()
    updated = (material_trees(), gl_groups())
    for material in bpy.data.materials:
        if BACKUP in material:
            assert_applied(material)
    revert()
    apply()
    fresh = (material_trees(), gl_groups())
    return (*updated, *fresh)


def test_apply_after_changing_values_updates_in_place(gl):
    def change():
        for material in bpy.data.materials:
            material.gl_lighting.specular = (0.5, 0.5, 0.5)
            material.gl_lighting.shininess = 20.0
        bpy.data.lights["Lamp"].gl_lighting.ambient = (0.1, 0.1, 0.1)
        bpy.context.scene.gl_lighting.specular_model = "PHONG"

    trees, groups, fresh_trees, fresh_groups = _changes_then_fresh(change)
    assert groups == fresh_groups, "stale or duplicate GL groups after the update"
    td.assert_same(fresh_trees, trees, "materials updated in place vs applied afresh")


def test_apply_after_adding_and_removing_lights(gl):
    def change():
        td.add_light(name="Sun", kind="SUN")
        td.add_light(name="Spot", kind="SPOT", location=(-2.0, -3.0, 2.0))
        bpy.data.objects.remove(bpy.data.objects["Lamp"])

    trees, groups, fresh_trees, fresh_groups = _changes_then_fresh(change)
    assert groups == fresh_groups
    assert not any("Lamp" in g for g in groups), groups
    assert sum(g.startswith("GL Light · ") for g in groups) == 2, groups
    td.assert_same(fresh_trees, trees, "materials updated in place vs applied afresh")


# --- the ways a material reaches objects ---------------------------------------------------


def _one_set_of_nodes(material) -> None:
    assert_applied(material)
    assert len(owned(material)) == 3


@pytest.mark.parametrize("shading", ("PHONG", "GOURAUD"))
def test_material_shared_by_several_objects(gl, shading):
    scene = td.basic_scene()
    scene.gl_lighting.shading = shading
    material = td.make_textured("Shared")
    for i in range(3):
        td.add_mesh_object(f"User {i}", material, location=(i, 0, 0))
    before = snapshot()
    apply()
    assert_lit_objects(shading)
    _one_set_of_nodes(material)
    apply()
    _one_set_of_nodes(material)
    revert()
    td.assert_same(before, snapshot())


@pytest.mark.parametrize("shading", ("PHONG", "GOURAUD"))
def test_object_with_several_slots_and_an_empty_one(gl, shading):
    scene = td.basic_scene()
    scene.gl_lighting.shading = shading
    a, b = td.make_textured("Slot A"), td.make_two_outputs("Slot B")
    obj = td.add_mesh_object("Multi", a, b)
    obj.data.materials.append(None)  # an empty slot
    obj.data.materials.append(a)  # the same material twice
    other = td.make_user_group("Only Object Link")
    obj.data.materials.append(td.new_material("Hidden By Object Link"))
    obj.material_slots[4].link = "OBJECT"
    obj.material_slots[4].material = other
    before = snapshot()
    apply()
    assert_lit_objects(shading)
    for material in (a, b, other):
        _one_set_of_nodes(material)
    # The mesh's material under an OBJECT-linked slot is not what this object shows.
    assert BACKUP not in bpy.data.materials["Hidden By Object Link"]
    assert obj.material_slots[2].material is None
    revert()
    td.assert_same(before, snapshot())


@pytest.mark.parametrize("shading", ("PHONG", "GOURAUD"))
def test_objects_sharing_mesh_data_and_linked_duplicates(gl, shading):
    scene = td.basic_scene()
    scene.gl_lighting.shading = shading
    material = td.make_textured("Data")
    first = td.add_mesh_object("First", material)
    td.add_mesh_object("Second", mesh=first.data, location=(2, 0, 0))
    for obj in bpy.context.scene.objects:
        obj.select_set(False)
    first.select_set(True)
    bpy.context.view_layer.objects.active = first
    assert bpy.ops.object.duplicate(linked=True) == {"FINISHED"}
    assert sum(o.data == first.data for o in bpy.data.objects) == 3
    before = snapshot()
    apply()
    assert_lit_objects(shading)
    _one_set_of_nodes(material)
    assert len(bpy.data.materials) == 1
    revert()
    td.assert_same(before, snapshot())


def test_selected_only_touches_only_the_selected_objects_materials(gl):
    td.basic_scene()
    chosen, other = td.make_textured("Chosen"), td.make_two_outputs("Other")
    a = td.add_mesh_object("A", chosen)
    td.add_mesh_object("B", other)
    for obj in bpy.context.scene.objects:
        obj.select_set(obj == a)
    before = snapshot()
    apply(selected_only=True)
    _one_set_of_nodes(chosen)
    assert BACKUP not in other
    td.assert_same(before["materials"]["Other"], td.dump_file()["materials"]["Other"])
    revert()
    td.assert_same(before, snapshot())


@pytest.mark.parametrize("shading", ("PHONG", "GOURAUD"))
def test_instanced_collection(gl, shading):
    """Objects shown through a collection instance render in the scene: their materials get
    the GL look too (once, even if the collection is also in the scene), lit per vertex
    for each instance (the Empties carry their slots), and revert restores them."""
    scene = td.basic_scene()
    scene.gl_lighting.shading = shading
    instanced = td.make_textured("Instanced")
    props = bpy.data.collections.new("Props")
    td.add_mesh_object("Prop", instanced, collection=props)
    for i in range(2):
        empty = bpy.data.objects.new(f"Instancer {i}", None)
        empty.instance_type = "COLLECTION"
        empty.instance_collection = props
        empty.location = (i * 2.0, 0.0, 0.0)
        scene.collection.objects.link(empty)
    plain = td.new_material("Plain")
    td.add_mesh_object("Plain", plain)
    before = snapshot()
    apply()
    assert_lit_objects(shading)
    slots = sorted(o.get("_gl_lighting_instance", 0) for o in bpy.data.objects)
    assert slots == ([0] * 4 + [1, 2] if shading == "GOURAUD" else [0] * 6), slots
    _one_set_of_nodes(plain)
    _one_set_of_nodes(instanced)
    revert()
    td.assert_same(before, snapshot())


@pytest.mark.parametrize("shading", ("PHONG", "GOURAUD"))
def test_collection_both_linked_and_instanced(gl, shading):
    scene = td.basic_scene()
    scene.gl_lighting.shading = shading
    material = td.make_user_group("Both")
    props = bpy.data.collections.new("Props")
    scene.collection.children.link(props)
    td.add_mesh_object("Prop", material, collection=props)
    empty = bpy.data.objects.new("Instancer", None)
    empty.instance_type = "COLLECTION"
    empty.instance_collection = props
    scene.collection.objects.link(empty)
    before = snapshot()
    apply()
    assert_lit_objects(shading)
    _one_set_of_nodes(material)
    revert()
    td.assert_same(before, snapshot())


# --- undo ----------------------------------------------------------------------------------


def test_operators_are_undoable(gl):
    operators = gl.addon.look.operators
    for cls in (operators.GL_LIGHTING_OT_apply, operators.GL_LIGHTING_OT_revert):
        assert {"REGISTER", "UNDO"} <= set(cls.bl_options), cls.bl_idname


def test_undo_of_apply_and_of_revert(gl):
    """bpy.ops.ed.undo works headless once the undo stack has a step to go back to."""
    td.basic_scene()
    for key, material in td.interesting_materials(td.COMMON).items():
        td.add_mesh_object(f"Object {key}", material)
    bpy.ops.ed.undo_push(message="set-up")
    before = snapshot()
    apply()
    bpy.ops.ed.undo_push(message="GL apply")
    applied = snapshot()
    assert bpy.ops.ed.undo() == {"FINISHED"}
    td.assert_same(before, snapshot(), "undo of apply")
    assert not bpy.context.scene.gl_lighting.is_applied
    assert bpy.ops.ed.redo() == {"FINISHED"}
    td.assert_same(applied, snapshot(), "redo of apply")
    revert()
    bpy.ops.ed.undo_push(message="GL revert")
    assert bpy.ops.ed.undo() == {"FINISHED"}
    td.assert_same(applied, snapshot(), "undo of revert")
    assert bpy.context.scene.gl_lighting.is_applied
    # and the add-on still works on the restored data
    revert()
    apply()
    td.assert_same(applied, snapshot(), "apply after undo")


def test_revert_after_renaming_and_deleting_lights(gl):
    """Renamed or deleted lights and a renamed scene between apply and revert: revert still
    works and leaves no GL values nobody set."""
    scene = td.basic_scene()
    td.add_light(name="Second", kind="SUN")
    td.add_mesh_object("Object", td.make_textured())
    before = td.dump_values()
    before_file = snapshot()
    apply()
    bpy.data.lights["Lamp"].name = "Renamed Lamp"
    bpy.data.objects["Lamp"].name = "Renamed Lamp"
    scene.name = "Renamed Scene"
    sun = bpy.data.objects["Second"]
    sun_data = sun.data
    bpy.data.objects.remove(sun)
    revert()
    after = td.dump_values()
    after["lights"]["Lamp"] = after["lights"].pop("Renamed Lamp")
    after["scenes"]["Scene"] = after["scenes"].pop("Renamed Scene")
    assert sun_data.name == "Second"
    td.assert_same(before, after, "scene and light custom properties")
    after_file = snapshot()
    for dump in (before_file, after_file):
        dump["objects"] = {k: v for k, v in dump["objects"].items() if v["type"] == "MESH"}
    td.assert_same(before_file, after_file)


def test_the_dump_sees_what_a_careless_revert_would_change(gl):
    """The comparison is only as good as the dump: small edits to every kind of user data
    must show up in it."""
    td.basic_scene()
    material = td.make_textured()
    grouped = td.make_user_group()
    obj = td.add_mesh_object("Object", material, grouped)
    td.add_user_modifiers(obj)
    nodes = material.node_tree.nodes
    edits = [
        lambda: setattr(nodes["Color Ramp"].color_ramp.elements[1], "position", 0.5),
        lambda: setattr(nodes["RGB Curves"].mapping.curves[3].points[1], "location",
                        (0.3, 0.7)),
        lambda: setattr(nodes["Mix"], "blend_type", "ADD"),
        lambda: setattr(nodes["Principled BSDF"].inputs["Alpha"], "hide", False),
        lambda: setattr(nodes["Noise Texture"], "select", True),
        lambda: setattr(nodes["Material Output"], "target", "EEVEE"),
        lambda: setattr(nodes, "active", nodes["Mix"]),
        lambda: setattr(nodes["Image Texture"], "parent", None),
        lambda: setattr(nodes["Unused Value"], "label", "x"),
        lambda: nodes["Unused Value"].__setitem__("user_note", "changed"),
        lambda: material.node_tree.links.remove(material.node_tree.links[0]),
        lambda: setattr(grouped.node_tree.animation_data.drivers[0].driver, "expression",
                        "frame"),
        lambda: grouped.node_tree.animation_data.drivers[1].driver.variables.remove(
            grouped.node_tree.animation_data.drivers[1].driver.variables[0]),
        lambda: setattr(obj.modifiers[1], "show_viewport", True),
        lambda: obj.modifiers.move(1, 0),
        lambda: setattr(obj.material_slots[1], "link", "OBJECT"),
        lambda: setattr(material, "blend_method", "BLEND"),
        lambda: material.__setitem__("gl_diffuse", (0.8, 0.8, 0.8)),
    ]
    for i, edit in enumerate(edits):
        before = td.dump_file()
        edit()
        assert td.diff(before, td.dump_file()), f"edit {i} went unseen"


def test_two_scenes_sharing_a_light(gl, tmp_path):
    """Scenes A and B (own cameras and global ambient, one light object linked into both),
    each with its own material: applying or reverting in one leaves the other's GL look as
    it was, and reverting both gives back the file."""
    a = bpy.context.scene
    a.name = "A"
    td.add_camera(a, "Camera A")
    lamp = td.add_light(a, "Lamp")
    td.add_mesh_object("Object A", td.make_textured("Material A"), mesh=td.grid_mesh("A", 3.0))
    b = bpy.data.scenes.new("B")
    b.collection.objects.link(lamp)
    camera_b = td.add_camera(b, "Camera B")
    camera_b.location.z = 1.0
    camera_b.rotation_euler.x = 1.4
    td.add_mesh_object("Object B", td.make_two_outputs("Material B"),
                       mesh=td.grid_mesh("B", 3.0), collection=b.collection)
    for scene, ambient in ((a, (0.5, 0.0, 0.0)), (b, (0.0, 0.5, 0.0))):
        set_up_exact_cycles(scene, 16, 12)
        scene.gl_lighting.global_ambient = ambient
    window = bpy.context.window
    before = snapshot()

    window.scene = a
    apply()
    a_lit = render(a, tmp_path / "a.exr").color
    window.scene = b
    apply()
    b_lit = render(b, tmp_path / "b.exr").color
    changed_a = np.abs(render(a, tmp_path / "a2.exr").color - a_lit).max()
    window.scene = a
    revert()
    changed_b = np.abs(render(b, tmp_path / "b2.exr").color - b_lit).max()
    window.scene = b
    revert()
    assert (changed_a, changed_b) == (0.0, 0.0), (
        f"applying in B changed A's render by {changed_a}; reverting A changed B's by "
        f"{changed_b}")
    td.assert_same(before, snapshot())


@pytest.mark.parametrize("before", ["FRONT", None])
def test_emission_sampling_is_off_while_applied_and_restored_after(gl, before):
    """The look turns Cycles' emission sampling off (nothing samples it: same image, no light
    tree to build) and revert gives back the user's setting, set or unset."""
    td.basic_scene()
    material = td.new_material("Sampled")
    td.add_mesh_object("Object", material)
    if before is not None:
        material.cycles.emission_sampling = before
    was_set = material.cycles.is_property_set("emission_sampling")
    value = material.cycles.emission_sampling
    apply()
    assert material.cycles.emission_sampling == "NONE"
    revert()
    assert material.cycles.emission_sampling == value
    assert material.cycles.is_property_set("emission_sampling") == was_set
