"""Collection instances under Flat and Gouraud are lit per face / per vertex where each
instance is: a flat-faced cube drawn by collection instances (one nested, through a
collection with an instance offset), rotated, scaled and moved, stores for each instance the
float64 reference's colours at that instance's transform, equals the Phong look under suns
and an infinite viewer (where every mode gives a face one colour), and under a point light
draws the interpolation of its own corner colours, which is not the Phong look. Moving an
Empty relights without Apply, the file renders the same without the add-on, Revert leaves
the user's data exactly as it was. Geometry Nodes instances, and objects drawn by more
instances than there are slots, stay lit per pixel and Apply says so."""

from __future__ import annotations

import math

import bmesh
import bpy
import exact_render
import numpy as np
import pytest
import tree_dump as td
from exact_render import EEVEE_MAX as MAX
from exact_render import EEVEE_P999 as P999
from exact_render import interior
from pass_reference import compare_by_passes, interpolated, stored_and_reference
from portable import run_without_addon
from scenes import GLScene

PIXEL_TOLERANCE = 1e-4
CORNER_TOLERANCE = 1e-5
SLOTS = 4  # addon/shading/instancers.py MAX_SLOTS, as docs/guide.md states it
TAG = "_gl_lighting_instance"


def _cube(name: str, material: bpy.types.Material,
          collection: bpy.types.Collection) -> bpy.types.Object:
    bm = bmesh.new()
    bmesh.ops.create_cube(bm, size=1.0)
    mesh = bpy.data.meshes.new(name)
    bm.to_mesh(mesh)
    bm.free()
    mesh.materials.append(material)
    cube = bpy.data.objects.new(name, mesh)
    collection.objects.link(cube)
    return cube


def _empty(name: str, collection: bpy.types.Collection, into: bpy.types.Collection,
           location, rotation_deg, scale) -> bpy.types.Object:
    empty = bpy.data.objects.new(name, None)
    empty.instance_type, empty.instance_collection = "COLLECTION", collection
    empty.location = location
    empty.rotation_euler = [math.radians(a) for a in rotation_deg]
    empty.scale = scale
    into.objects.link(empty)
    return empty


def _instances(gls: GLScene, material: bpy.types.Material
               ) -> tuple[bpy.types.Object, dict[str, bpy.types.Object]]:
    """A cube in collection 'Source' (not in the scene), drawn by two Empties and, nested,
    by an Empty of collection 'Nested' (instance offset set) drawn by a third."""
    source = bpy.data.collections.new("Source")
    cube = _cube("Cube", material, source)
    cube.location, cube.rotation_euler = (0.3, -0.2, 0.1), (0.2, 0.0, 0.4)
    nested = bpy.data.collections.new("Nested")
    nested.instance_offset = (0.4, -0.3, 0.5)
    _empty("Inner", source, nested, (0.5, 0.0, 0.2), (0.0, 30.0, 0.0), (1.0, 1.0, 0.7))
    top = gls.scene.collection
    empties = {
        "A": _empty("A", source, top, (-2.5, 0.0, 1.0), (20.0, 35.0, 10.0), (1.4, 0.7, 1.0)),
        "B": _empty("B", source, top, (-0.2, 1.0, -0.5), (-40.0, 10.0, 65.0),
                    (0.9, 1.3, 1.6)),
        "C": _empty("C", nested, top, (2.0, 0.5, 1.2), (10.0, -25.0, 40.0), (0.8, 0.8, 1.2)),
    }
    return cube, empties


ITSELF = "itself"  # the cube drawn where it is, not as an instance


def _instance_matrices(cube: bpy.types.Object) -> dict[str, np.ndarray]:
    """Where Blender draws the cube, by its top-level instancer (or ``ITSELF``)."""
    depsgraph = bpy.context.evaluated_depsgraph_get()
    return {i.parent.original.name if i.is_instance else ITSELF: np.array(i.matrix_world)
            for i in depsgraph.object_instances if i.object.original == cube}


def _inside(matrix: np.ndarray, points: np.ndarray, edge: float = 0.0) -> np.ndarray:
    """Points on the unit cube drawn at ``matrix`` (``edge``: not within that of two faces,
    where a pixel's face is ambiguous)."""
    local = np.abs((points - matrix[:3, 3]) @ np.linalg.inv(matrix[:3, :3]).T)
    on_cube = (local <= 0.5 + 1e-4).all(axis=-1)
    return on_cube & ((local > 0.5 - edge).sum(axis=-1) <= 1) if edge else on_cube


def _check_corners(gls, cube, shading: str, empties) -> dict[str, np.ndarray]:
    """Each instance's stored colours (and those of the cube drawn itself, if it is) are the
    reference's at its transform; returns them."""
    matrices = _instance_matrices(cube)
    assert set(matrices) - {ITSELF} == set(empties)
    references = {}
    for name, matrix in matrices.items():
        slot = 0 if name == ITSELF else int(empties[name][TAG])
        attribute = "gl_lighting_color" + (f"_{slot}" if slot else "")
        got, expected = stored_and_reference(gls, cube, "Cube", shading, matrix, attribute)
        assert np.abs(got - expected).max() <= CORNER_TOLERANCE, name
        references[name] = expected
    return references


def _geometry_nodes_instance(gls: GLScene, cube: bpy.types.Object) -> bpy.types.Object:
    """An object whose own Geometry Nodes modifier instances the cube and transforms it."""
    tree = bpy.data.node_groups.new("Scatter", "GeometryNodeTree")
    tree.interface.new_socket("Geometry", in_out="INPUT", socket_type="NodeSocketGeometry")
    tree.interface.new_socket("Geometry", in_out="OUTPUT", socket_type="NodeSocketGeometry")
    tree.nodes.new("NodeGroupInput")
    out = tree.nodes.new("NodeGroupOutput")
    info = tree.nodes.new("GeometryNodeObjectInfo")
    info.inputs["Object"].default_value = cube
    info.inputs["As Instance"].default_value = True
    transform = tree.nodes.new("GeometryNodeTransform")
    transform.inputs["Translation"].default_value = (0.0, 1.0, -1.4)
    transform.inputs["Rotation"].default_value = (0.5, 0.9, -0.3)
    transform.inputs["Scale"].default_value = (0.6, 1.1, 0.8)
    tree.links.new(info.outputs["Geometry"], transform.inputs["Geometry"])
    tree.links.new(transform.outputs[0], out.inputs[0])
    scatter = bpy.data.objects.new("Scatter", bpy.data.meshes.new("Scatter"))
    gls.scene.collection.objects.link(scatter)
    scatter.location = (4.2, 0.0, -1.0)
    scatter.modifiers.new("Scatter", "NODES").node_group = tree
    return scatter


def _scene(width: int = 96, height: int = 64) -> GLScene:
    gls = GLScene(width, height)
    gls.set_scene(two_sided=True, global_ambient=0.05)
    gls.camera((1.0, -12.0, 4.0), target=(0.7, 0.0, 0.3), lens=40.0)
    return gls


@pytest.mark.parametrize("shading", ["FLAT", "GOURAUD"])
def test_collection_instances_are_lit_where_they_are(gl, shading):
    gls = _scene()
    gls.scene.gl_lighting.shading = shading
    gls.light("SUN", toward=(0.4, -0.8, 0.6), diffuse=(0.8, 0.7, 0.6),
              specular=(0.6, 0.6, 0.6))
    gls.light("SUN", toward=(-0.7, -0.2, -0.3), diffuse=(0.2, 0.3, 0.5))
    material = gls.material("Cube", diffuse=(0.9, 0.6, 0.3), specular=(0.7, 0.7, 0.7),
                            shininess=6.0)
    cube, empties = _instances(gls, material)
    # Another cube, in the scene itself too, drawn where it is and by a Geometry Nodes
    # instance (which stays per pixel).
    scattered = _cube("Scattered", material, gls.scene.collection)
    scattered.location = (0.8, 2.5, 2.4)
    _geometry_nodes_instance(gls, scattered)

    report = gl.addon.look.apply(gls.scene)
    notes = [w for w in report.warnings if "per pixel" in w]
    assert len(notes) == 1 and "'Scattered' (drawn as Geometry Nodes" in notes[0], notes
    assert "'Cube'" not in notes[0]
    assert sorted(int(e[TAG]) for e in empties.values()) == [1, 2, 3]
    _check_corners(gls, cube, shading, empties)
    render = gls.render()
    error, compared = compare_by_passes(gls, render, "Cube")
    assert compared.sum() > 300
    assert error.max() <= PIXEL_TOLERANCE
    points = render.position[compared]
    for name, matrix in _instance_matrices(cube).items():
        assert _inside(matrix, points).sum() > 20, name  # each instance is in the image
    assert len(np.unique(render.color[compared].round(3), axis=0)) >= 8  # faces differ


def _point_lit_scene(two_sided: bool = True, itself: bool = False
                     ) -> tuple[GLScene, bpy.types.Object, dict[str, bpy.types.Object]]:
    """``itself``: the source collection is in the scene too, so the cube is also drawn
    where it is."""
    gls = _scene(72, 48)
    gls.set_scene(two_sided=two_sided)
    gls.scene.gl_lighting.shading = "GOURAUD"
    gls.light("POINT", (0.5, -4.0, 2.5), diffuse=(0.9, 0.8, 0.7), specular=(1.0, 1.0, 1.0),
              quadratic=0.02)
    material = gls.material("Cube", diffuse=(0.7, 0.5, 0.4), specular=(0.8, 0.8, 0.8),
                            shininess=10.0)
    cube, empties = _instances(gls, material)
    source = bpy.data.collections["Source"]
    source.instance_offset = (0.2, 0.1, -0.3)
    if itself:
        gls.scene.collection.children.link(source)
    return gls, cube, empties


def _check_gouraud(gls, cube, empties) -> None:
    """Every instance's pixels are the interpolation of its own reference corner colours,
    not the per-pixel look."""
    references = _check_corners(gls, cube, "GOURAUD", empties)
    render = gls.render()
    if gls.settings["two_sided"]:  # (the pass reference needs it)
        error, compared = compare_by_passes(gls, render, "Cube")
        assert error.max() > 1e-3  # per vertex is not per pixel here
    covered = render.covered
    for name, matrix in _instance_matrices(cube).items():
        mask = covered & _inside(matrix, render.position, edge=1e-3)
        assert mask.sum() > 20, name
        drawn = interpolated(cube, references[name], render.position[mask], matrix)
        assert not np.isnan(drawn).any(), name
        assert np.abs(render.color[mask] - drawn).max() <= CORNER_TOLERANCE, name


@pytest.mark.parametrize(("two_sided", "itself"), [(True, False), (False, True)])
def test_gouraud_instances_are_lit_per_vertex_and_follow_a_moved_empty(gl, two_sided, itself):
    gls, cube, empties = _point_lit_scene(two_sided, itself)
    gl.addon.look.apply(gls.scene)
    assert (ITSELF in _instance_matrices(cube)) == itself
    _check_gouraud(gls, cube, empties)
    empties["A"].location.x += 0.7  # no Apply: the drivers carry it
    empties["C"].rotation_euler.z += 0.5
    bpy.data.collections["Nested"].instance_offset.z -= 0.4
    _check_gouraud(gls, cube, empties)


def test_an_empty_added_after_apply_gets_its_slot_at_the_rebuild(gl):
    gls, cube, empties = _point_lit_scene()
    gl.addon.look.apply(gls.scene)
    gl.addon.look.sync.remember(gls.scene)
    empties["D"] = _empty("D", bpy.data.collections["Source"], gls.scene.collection,
                          (1.0, -1.0, -1.0), (5.0, 50.0, 0.0), (0.6, 0.6, 0.6))
    gl.addon.look.sync.refresh(gls.scene)  # (or the update handler, which evaluation runs)
    assert sorted(int(e[TAG]) for e in empties.values()) == [1, 2, 3, 4]
    _check_corners(gls, cube, "GOURAUD", empties)


def test_apply_to_selected_instance_lights_what_it_draws(gl):
    """An artist selects a collection-instance Empty and applies to the selection: the
    objects it draws get the look, lit where each instance is."""
    gls, cube, empties = _point_lit_scene()
    for obj in bpy.data.objects:
        obj.select_set(False)
    empties["A"].select_set(True)
    assert bpy.ops.gl_lighting.apply(selected_only=True) == {"FINISHED"}
    assert gl.addon.shading.vertex_shading.modifier(cube) is not None
    _check_corners(gls, cube, "GOURAUD", empties)
    with pytest.raises(gl.addon.look.LookError,
                       match="none of the given objects has a surface or draws one"):
        gl.addon.look.apply(gls.scene, [gls.scene.camera])


def test_applying_a_scene_that_shares_the_instance_keeps_its_slot(gl):
    """Empty 'A' is in a 'Set' collection linked into a second scene, which the artist
    applies after the first: the cube is the first scene's (its material says so), so the
    second leaves A's slot alone and the first still shows A's colours; each Revert then
    leaves no slot behind."""
    gls, cube, empties = _point_lit_scene()
    first = gls.scene
    shared = bpy.data.collections.new("Set")
    first.collection.children.link(shared)
    first.collection.objects.unlink(empties["A"])
    shared.objects.link(empties["A"])
    second = bpy.data.scenes.new("Second")
    second.collection.children.link(shared)
    second.gl_lighting.shading = "GOURAUD"
    _cube("Own", gls.material("Own"), second.collection)
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    bpy.context.window.scene = second
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    bpy.context.window.scene = first
    _check_corners(gls, cube, "GOURAUD", empties)
    for scene in (first, second):
        gl.addon.look.revert(scene)
    assert not [o.name for o in bpy.data.objects if TAG in o]


def test_instances_reapply_render_without_the_addon_and_revert_exactly(gl, tmp_path):
    gls, cube, empties = _point_lit_scene()
    td.settle()
    before = td.dump_file()
    gl.addon.look.apply(gls.scene)
    td.settle()
    applied = td.dump_file()
    gl.addon.look.apply(gls.scene)
    td.settle()
    td.assert_same(applied, td.dump_file(), "apply again")
    here = exact_render.render(gls.scene, tmp_path / "here.exr")
    blend = tmp_path / "instances.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    info = run_without_addon(blend, tmp_path / "there.exr", tmp_path / "resaved.blend",
                             tmp_path / "empty-user")
    assert not info["registered"]
    assert all(d["valid"] and d["simple"] for d in info["drivers"]), info["drivers"]
    assert any(d["tree"].startswith("GL Vertex Object") and d["expression"].startswith("t-")
               for d in info["drivers"])  # an instance's translation, offset included
    there = exact_render.read_render(tmp_path / "there.exr")
    np.testing.assert_array_equal(there.alpha, here.alpha)
    assert np.abs(there.color - here.color).max() <= 1e-6
    gl.addon.look.revert(bpy.context.scene)
    td.settle()
    td.assert_same(before, td.dump_file(), "revert")
    assert not [o.name for o in bpy.data.objects if TAG in o]


def test_more_instances_than_slots_are_lit_per_pixel(gl):
    gls = _scene(48, 32)
    gls.scene.gl_lighting.shading = "FLAT"
    gls.light("POINT", (0.5, -4.0, 2.5), diffuse=(0.9, 0.8, 0.7))
    material = gls.material("Cube", diffuse=(0.7, 0.5, 0.4))
    source = bpy.data.collections.new("Source")
    cube = _cube("Cube", material, source)
    alone = _cube("Alone", material, gls.scene.collection)
    alone.location = (0.5, 2.0, 2.6)
    for i in range(SLOTS + 1):
        _empty(f"E{i}", source, gls.scene.collection, (1.6 * i - 2.6, 0.0, 0.0),
               (0.0, 0.0, 10.0 * i), (0.9, 0.9, 0.9))
    report = gl.addon.look.apply(gls.scene)
    notes = [w for w in report.warnings if "per pixel" in w]
    assert len(notes) == 1 and f"'Cube' (drawn by more than {SLOTS}" in notes[0], notes
    modifier = gl.addon.shading.vertex_shading.modifier
    assert modifier(cube) is None and modifier(alone) is not None
    assert not [o.name for o in bpy.data.objects if TAG in o]  # no slot is in use
    render = gls.render()
    error, compared = compare_by_passes(gls, render, "Cube",
                                        mask=render.position[..., 2] < 1.5)
    assert compared.sum() > 100
    assert error.max() <= PIXEL_TOLERANCE


def test_an_object_drawn_once_with_one_that_holds_every_slot_is_named_so(gl):
    """'Shared' is drawn by SLOTS Empties and, with 'Once', by one more: that Empty finds
    no slot free, and the message says why for each (not 'more than SLOTS' for 'Once')."""
    gls = _scene(32, 24)
    gls.scene.gl_lighting.shading = "FLAT"
    gls.light("SUN", toward=(0.4, -0.8, 0.6))
    material = gls.material("Cube")
    kit, pair = bpy.data.collections.new("Kit"), bpy.data.collections.new("Pair")
    shared = _cube("Shared", material, kit)
    pair.objects.link(shared)
    _cube("Once", material, pair)
    for i in range(SLOTS):
        _empty(f"E{i}", kit, gls.scene.collection, (1.6 * i, 0.0, 0.0), (0.0, 0.0, 0.0),
               (1.0, 1.0, 1.0))
    _empty("Last", pair, gls.scene.collection, (0.0, 3.0, 0.0), (0.0, 0.0, 0.0),
           (1.0, 1.0, 1.0))
    report = gl.addon.look.apply(gls.scene)
    notes = [w for w in report.warnings if "per pixel" in w]
    assert len(notes) == 1, notes
    assert f"'Shared' (drawn by more than {SLOTS} collection instances)" in notes[0]
    assert (f"'Once' (drawn by the instance 'Last' with objects whose instances hold all "
            f"{SLOTS} slots)") in notes[0]


def test_an_object_one_empty_draws_twice_is_lit_per_pixel(gl):
    """Through two nested Empties one top-level Empty draws the cube twice: the instancer's
    tag cannot tell the two apart."""
    gls = _scene(32, 24)
    gls.scene.gl_lighting.shading = "GOURAUD"
    gls.light("SUN", toward=(0.4, -0.8, 0.6))
    source = bpy.data.collections.new("Source")
    cube = _cube("Cube", gls.material("Cube"), source)
    pair = bpy.data.collections.new("Pair")
    for x in (-1.0, 1.0):
        _empty(f"Inner {x}", source, pair, (x, 0.0, 0.0), (0.0, 0.0, 0.0), (1.0, 1.0, 1.0))
    _empty("Top", pair, gls.scene.collection, (0.0, 0.0, 0.0), (0.0, 0.0, 30.0),
           (1.0, 1.0, 1.0))
    report = gl.addon.look.apply(gls.scene)
    notes = [w for w in report.warnings if "per pixel" in w]
    assert len(notes) == 1 and "'Cube' (drawn 2 times by the instance 'Top')" in notes[0]
    assert gl.addon.shading.vertex_shading.modifier(cube) is None
    assert not [o.name for o in bpy.data.objects if TAG in o]


@pytest.mark.slow
def test_eevee_reads_the_slot_of_every_instance(gl, tmp_path):
    """EEVEE binds each slot's two colours (two-sided) up to the last slot and reads each
    Empty's tag: on interior pixels it equals Cycles' pixel-centre render within the bound
    of ``test_eevee_match`` (its film is half float). Small, so it runs in CI."""
    gls = _scene(80, 48)
    gls.scene.gl_lighting.shading = "GOURAUD"
    gls.light("POINT", (0.5, -4.0, 2.5), diffuse=(0.9, 0.8, 0.7), specular=(1.0, 1.0, 1.0))
    material = gls.material("Cube", diffuse=(0.7, 0.5, 0.4), specular=(0.8, 0.8, 0.8),
                            shininess=10.0)
    source = bpy.data.collections.new("Source")
    _cube("Cube", material, source).pass_index = 1
    for i in range(SLOTS):
        _empty(f"E{i}", source, gls.scene.collection, (2.0 * i - 2.6, 0.0, 0.3 * i),
               (15.0 * i, 0.0, 25.0 * i), (1.3, 1.2, 1.4))
    gl.addon.look.apply(gls.scene)
    assert sorted(int(o[TAG]) for o in bpy.data.objects if TAG in o) == [1, 2, 3, 4]
    cycles = exact_render.render_pixel_centres(gls.scene, tmp_path / "cycles.exr")
    eevee = exact_render.render_eevee(gls.scene, tmp_path / "eevee.exr")
    inner = interior(cycles.object_index)
    assert inner.sum() > 300, inner.sum()
    error = np.abs(eevee[inner] - cycles.color[inner]).max(axis=-1)
    print(f"EEVEE vs Cycles, {SLOTS} instance slots, Blender {bpy.app.version_string}: "
          f"{int(inner.sum())} interior pixels, p99.9 {np.percentile(error, 99.9):.2g}, "
          f"max {error.max():.2g}")
    assert np.percentile(error, 99.9) <= P999 and error.max() <= MAX
