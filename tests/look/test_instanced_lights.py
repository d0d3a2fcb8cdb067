"""Lights inside collection instances light as Cycles lets them: one GL light per instance,
placed by its Empties (moved, rotated, scaled, nested, less each collection's
``instance_offset``), and following an Empty that moves after Apply in an animation render,
where no editing handler runs (as on a farm without the add-on).

The instance's place in the references comes from Blender's depsgraph
(``object_instances``), never from the add-on.
"""

from __future__ import annotations

import json
import math

import bpy
import exact_render
import gl_reference as ref
import lambert
import numpy as np
import pytest
from blender_utils import addon_module_name
from light_visibility import _judge as judge
from light_visibility import _scene as light_visibility_scene
from many_lights import _many_light_scene
from pass_reference import stored_and_reference
from scenes import GLScene
from term_passes import _check_passes


def _instancer(name: str, collection: bpy.types.Collection,
               home: bpy.types.Collection) -> bpy.types.Object:
    empty = bpy.data.objects.new(name, None)
    empty.instance_type, empty.instance_collection = "COLLECTION", collection
    home.objects.link(empty)
    return empty


def _key(obj: bpy.types.Object, frame: int, location, rotation_deg, scale) -> None:
    obj.location, obj.scale = location, scale
    obj.rotation_euler = [math.radians(a) for a in rotation_deg]
    for path in ("location", "rotation_euler", "scale"):
        obj.keyframe_insert(path, frame=frame)


def _rig(scene: bpy.types.Scene, lights: list[bpy.types.Object]) -> bpy.types.Object:
    """``lights`` moved into 'Lamps' (in no scene), seen twice: through 'Single' (in the
    scene) and through 'Inner', an Empty inside 'Outer', seen through 'Rig' (in the scene).
    Both collections have an instance offset; 'Rig' is keyed to another place, turn and
    scale at frame 2. Returns 'Rig'."""
    lamps = bpy.data.collections.new("Lamps")
    for obj in lights:
        for old in list(obj.users_collection):
            old.objects.unlink(obj)
        lamps.objects.link(obj)
    lamps.instance_offset = (0.3, 0.2, -0.1)
    outer = bpy.data.collections.new("Outer")
    outer.instance_offset = (0.0, 0.4, 0.2)
    inner = _instancer("Inner", lamps, outer)
    inner.location, inner.rotation_euler = (0.2, -0.3, 0.1), (0.0, 0.0, math.radians(15))
    single = _instancer("Single", lamps, scene.collection)
    single.location = (-1.6, 0.5, 0.6)
    rig = _instancer("Rig", outer, scene.collection)
    _key(rig, 1, (0.8, -0.2, 0.3), (5, -10, 20), (1.2, 0.9, 1.1))
    _key(rig, 2, (0.2, 0.4, -0.4), (-15, 10, -25), (0.8, 1.1, 1.3))
    return rig


def _instance_matrices(scene: bpy.types.Scene, frame: int) -> dict[tuple[str, str], np.ndarray]:
    """(light, outermost Empty) -> the instance's world matrix, as Blender places it."""
    scene.frame_set(frame)
    depsgraph = bpy.context.evaluated_depsgraph_get()
    return {(i.object.original.name, i.parent.original.name): np.array(i.matrix_world)
            for i in depsgraph.object_instances
            if i.is_instance and i.object.type == "LIGHT"}


def test_instanced_lights_equal_cycles_and_follow_their_empty(gl):
    """A Lambert plane under two instances of a Physical point light: the GL look equals
    Cycles at both keyed places of 'Rig', with the add-on disabled after Apply, and Cycles
    shows that both the instances and the move change the picture."""
    scene = bpy.context.scene
    lambert.camera(location=(0.0, -6.0, 0.0), rotation=(math.radians(90), 0.0, 0.0))
    bpy.ops.mesh.primitive_plane_add(size=5.0, location=(0.0, 0.5, 0.0),
                                     rotation=(math.radians(90), 0.0, 0.0))
    plane = bpy.context.active_object
    plane.data.materials.append(lambert.material("Lambert", (0.7, 0.45, 0.2)))
    bulb = lambert.light("POINT", "Bulb", location=(0.4, -1.2, 0.3), energy=200.0)
    _rig(scene, [bulb])
    lambert.gl_scene_settings(scene)
    exact_render.set_up_exact_cycles(scene, 32, 24)
    cycles = [exact_render.render_animation_frame(scene, frame) for frame in (1, 2)]
    assert np.abs(cycles[0].color - cycles[1].color).max() > 1e-2  # the move shows
    bulb.data.energy, energy = 0.0, bulb.data.energy
    assert exact_render.render_animation_frame(scene, 1).color.max() < 1e-6  # no other light
    bulb.data.energy = energy
    scene.frame_set(1)
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    assert len([g for g in bpy.data.node_groups if g.name.startswith("GL Light · Bulb")]) == 2
    bpy.ops.preferences.addon_disable(module=addon_module_name)  # drivers alone
    try:
        for frame, expected in zip((1, 2), cycles, strict=True):
            lambert.assert_same_image(exact_render.render_animation_frame(scene, frame),
                                      expected)
    finally:
        bpy.ops.preferences.addon_enable(module=addon_module_name)


def test_instanced_spot_against_the_reference(gl):
    """A CLASSIC spot (exponent 8, so its axis shows on every pixel) and a point light,
    both instanced through the nested and the single instance, on a sphere: the float64
    reference with each instance's position and axis, at both keyed places of 'Rig', per
    pixel and (at every face corner) per vertex."""
    gls = GLScene(48, 36)
    gls.camera((0.0, -7.0, 1.5))
    gls.set_scene(global_ambient=(0.05, 0.05, 0.05))
    material = gls.material("Shiny", diffuse=(0.7, 0.6, 0.5), specular=(0.4, 0.4, 0.4),
                            shininess=30.0, ambient=(0.2, 0.2, 0.2))
    ball = gls.sphere("Ball", material, radius=1.2)
    spot = gls.light("SPOT", (0.5, -3.0, 1.5), target=(0.0, 0.0, 0.0), cutoff_deg=40.0,
                     spot_exponent=8.0, diffuse=(0.9, 0.8, 0.7), specular=(0.6, 0.6, 0.6),
                     ambient=(0.1, 0.1, 0.1), name="Beam")
    point = gls.light("POINT", (-1.0, -2.5, -0.5), diffuse=(0.2, 0.3, 0.5), linear=0.2,
                      name="Glow")
    _rig(gls.scene, [spot.obj, point.obj])
    gls.lights.clear()  # the instances stand for them, placed per frame below
    gls.scene.frame_set(1)
    gls.apply()

    def placed(frame: int) -> list[dict]:
        lights = []
        for (name, _), matrix in sorted(_instance_matrices(gls.scene, frame).items()):
            record = spot if name == "Beam" else point
            lights.append(ref.light(record.type, position=tuple(matrix[:3, 3]),
                                    axis=tuple(matrix[:3, 2]), spot_cutoff=record.spot_cutoff,
                                    **record.values))
        assert len(lights) == 4
        return lights

    for frame in (1, 2):
        render = exact_render.render_animation_frame(gls.scene, frame)
        lights = placed(frame)
        compared = gls.compare(render, lights)
        compared.assert_matches()
        # Where the lights were placed by the light's own matrix, the picture is another.
        own = [ref.light(r.type, position=tuple(r.obj.matrix_world.translation),
                         axis=tuple(r.obj.matrix_world.col[2][:3]),
                         spot_cutoff=r.spot_cutoff, **r.values) for r in (spot, point)]
        unplaced = gls.reference_image(render, own)
        assert np.nanmax(np.abs(unplaced - compared.expected)) > 0.05
    gls.scene.gl_lighting.shading = "GOURAUD"
    gls.apply()
    for frame in (1, 2):
        lights = placed(frame)  # sets the frame: the modifier evaluates there
        stored, expected = stored_and_reference(gls, ball.obj, "Shiny", "GOURAUD",
                                                 lights=lights)
        assert np.abs(stored - expected).max() < 1e-5


def test_culling_and_the_inspector_place_each_instance(gl):
    """One spot aimed at the ball, instanced by 'Near' (where the light stands) and by
    'Far' (moved aside, so its cone misses): the look culls 'Far''s instance alone, the
    image equals the reference with 'Near''s, and the inspector names both, 'Far''s culled,
    with the colour of the reference."""
    gls = GLScene(40, 30)
    gls.camera((0.0, -7.0, 1.5))
    gls.set_scene(global_ambient=(0.0, 0.0, 0.0))
    material = gls.material("Mat", diffuse=(0.7, 0.6, 0.5), ambient=(0.0, 0.0, 0.0))
    ball = gls.sphere("Ball", material, radius=1.2)
    spot = gls.light("SPOT", (0.5, -3.0, 1.5), target=(0.0, 0.0, 0.0), cutoff_deg=25.0,
                     spot_exponent=2.0, diffuse=(0.9, 0.8, 0.7), specular=(0.0, 0.0, 0.0),
                     name="Beam")
    lamps = bpy.data.collections.new("Lamps")
    gls.scene.collection.objects.unlink(spot.obj)
    lamps.objects.link(spot.obj)
    _instancer("Near", lamps, gls.scene.collection)
    _instancer("Far", lamps, gls.scene.collection).location = (12.0, 0.0, 0.0)
    gls.scene.gl_lighting.tolerance = 1e-6
    gls.apply()
    def groups(name: str) -> list[int]:
        return [g.as_pointer() for g in bpy.data.node_groups
                if g.name.startswith(f"GL Light · {name} · ")]

    near = groups("Beam in Near")
    assert len(near) == 1
    assert not groups("Beam in Far")  # culled: no tree reads it
    gls.apply()  # unchanged: the instance's group is reused, not rebuilt
    assert groups("Beam in Near") == near
    render = gls.render()
    gls.compare(render).assert_matches()  # 'Near' stands where the light does

    covered = np.flatnonzero(render.covered.reshape(-1))
    index = covered[len(covered) // 2]
    bpy.context.view_layer.objects.active = ball.obj
    point = render.position.reshape(-1, 3)[index]
    assert bpy.ops.gl_lighting.inspect(location=tuple(point)) == {"FINISHED"}
    result = json.loads(gls.scene["gl_lighting_inspection"])
    lights = {light["name"]: light for light in result["lights"]}
    assert set(lights) == {"Beam in Near", "Beam in Far"}
    assert lights["Beam in Far"]["culled"] and not lights["Beam in Near"]["culled"]
    assert lights["Beam in Near"]["spot"] > 0.0
    assert np.abs(np.array(result["color"]) - render.color.reshape(-1, 3)[index]).max() < 1e-4


def _through_instance(scene, probe, linked: bool = False) -> bpy.types.Object:
    """The probe moved into 'Lamps' (linked into the scene if ``linked``), shown by 'Rig'."""
    lamps = bpy.data.collections.new("Lamps")
    if linked:
        scene.collection.children.link(lamps)
    scene.collection.objects.unlink(probe)
    lamps.objects.link(probe)
    rig = _instancer("Rig", lamps, scene.collection)
    rig.location = (-0.5, -0.3, 0.2)
    return rig


def _source_excluded(scene, probe):
    _through_instance(scene, probe, linked=True)
    bpy.context.view_layer.layer_collection.children["Lamps"].exclude = True


def _source_render_disabled(scene, probe):
    _through_instance(scene, probe, linked=True)
    bpy.data.collections["Lamps"].hide_render = True


def _light_hidden(scene, probe):
    _through_instance(scene, probe)
    probe.hide_render = True


def _empty_hidden(scene, probe):
    _through_instance(scene, probe).hide_render = True


def _empty_excluded(scene, probe):
    rig = _through_instance(scene, probe)
    home = bpy.data.collections.new("Rigs")
    scene.collection.children.link(home)
    scene.collection.objects.unlink(rig)
    home.objects.link(rig)
    bpy.context.view_layer.layer_collection.children["Rigs"].exclude = True


INSTANCE_CASES = {  # case: whether Cycles lets the instanced probe light the triangle
    "instanced": (_through_instance, True),
    "source collection excluded": (_source_excluded, True),
    "source collection render-disabled": (_source_render_disabled, False),
    "light hidden": (_light_hidden, False),
    "empty hidden": (_empty_hidden, False),
    "empty's collection excluded": (_empty_excluded, False),
}


@pytest.mark.parametrize("case", list(INSTANCE_CASES))
def test_instanced_light_counts_as_cycles_counts_it(gl, case):
    scene, probe = light_visibility_scene()
    arrange, lit = INSTANCE_CASES[case]
    arrange(scene, probe)
    judge(scene, probe, lit)


def test_the_comparison_derives_an_instanced_light_where_it_renders(gl):
    """The physically based image of the comparison gives a CLASSIC light only seen through
    an instance the power that matches GL at the distance of the instance (not of the
    light's own place) from the lit objects; restoring gives the light back."""
    gls = GLScene(16, 12)
    gls.sphere("Ball", gls.material("Mat"), radius=1.0)
    lamp = gls.light("POINT", (0.0, -2.0, 0.0), diffuse=(0.5, 0.4, 0.2), linear=0.5,
                     name="Lamp")
    lamps = bpy.data.collections.new("Lamps")
    gls.scene.collection.objects.unlink(lamp.obj)
    lamps.objects.link(lamp.obj)
    _instancer("Far", lamps, gls.scene.collection).location = (0.0, -3.0, 0.0)
    bpy.context.view_layer.update()
    energy = lamp.obj.data.energy
    pbr = gl.addon.compare.pbr
    restorer = gl.addon.compare.restore.Restorer()
    notes = pbr.put_in_place(gls.scene, restorer, "DERIVED")
    (note,) = notes.lights
    assert note["light"] == "Lamp" and abs(note["distance"] - 5.0) < 1e-6
    distance = 5.0
    expected = 4.0 * math.pi ** 2 * distance ** 2 / (1.0 + 0.5 * distance) * 0.5
    assert abs(lamp.obj.data.energy - expected) < 1e-4 * expected
    assert not restorer.restore() and lamp.obj.data.energy == energy


def test_a_light_named_like_an_instance_is_another_light(gl):
    """'Lamp in Empty', a light of the scene, and 'Lamp' seen through 'Empty': two lights,
    two groups, each lighting as the reference says."""
    gls = GLScene(40, 30)
    gls.camera((0.0, -7.0, 1.5))
    gls.set_scene(global_ambient=(0.0, 0.0, 0.0))
    gls.sphere("Ball", gls.material("Mat", ambient=(0.0, 0.0, 0.0)), radius=1.2)
    own = gls.light("POINT", (2.0, -3.0, 1.0), diffuse=(0.6, 0.2, 0.1), name="Lamp in Empty")
    lamp = gls.light("POINT", (-2.0, -3.0, 0.0), diffuse=(0.1, 0.3, 0.6), name="Lamp")
    lamps = bpy.data.collections.new("Lamps")
    gls.scene.collection.objects.unlink(lamp.obj)
    lamps.objects.link(lamp.obj)
    _instancer("Empty", lamps, gls.scene.collection).location = (0.0, 0.0, 1.0)
    gls.apply()
    assert len([g for g in bpy.data.node_groups if g.name.startswith("GL Light · Lamp")]) == 2
    placed = ref.light("POINT", position=(-2.0, -3.0, 1.0), **lamp.values)
    gls.compare(gls.render(), [own.reference(), placed]).assert_matches()


@pytest.mark.slow
def test_instanced_lights_fit_the_svm_stack_as_lights_of_the_scene_do(gl, tmp_path):
    """The 32 mixed lights that fit Cycles' SVM stack with term passes (40 do not), each
    moved into a collection of its own and instanced where it stood: every pass still
    exact, and no overflow (``exact_render`` fails on it)."""
    s = _many_light_scene(32)
    for i, record in enumerate(s.lights):
        lamps = bpy.data.collections.new(f"Lamps {i}")
        s.scene.collection.objects.unlink(record.obj)
        lamps.objects.link(record.obj)
        _instancer(f"Rig {i}", lamps, s.scene.collection)
    s.scene.gl_lighting.term_passes = True
    s.apply()
    assert len([g for g in bpy.data.node_groups if " in Rig " in g.name]) == 32
    _check_passes(s, "Ball", tmp_path, min_pixels=150)


def test_lights_drawn_by_vertex_instancing_are_named(gl):
    """A light drawn at a mesh's vertices (Cycles renders one light per vertex) is not
    followed: Apply names it once, and names no light that is only collection-instanced."""
    gls = GLScene(16, 12)
    gls.sphere("Ball", gls.material("Mat"), radius=1.0)
    spray = gls.light("POINT", (0.0, 0.0, 0.0), diffuse=(0.5, 0.4, 0.2), name="Spray")
    kept = gls.light("POINT", (0.0, -2.0, 0.0), diffuse=(0.2, 0.4, 0.5), name="Kept")
    lamps = bpy.data.collections.new("Lamps")
    gls.scene.collection.objects.unlink(kept.obj)
    lamps.objects.link(kept.obj)
    _instancer("Holder", lamps, gls.scene.collection)
    mesh = bpy.data.meshes.new("Points")
    mesh.from_pydata([(1.0, -2.0, 0.0), (-1.0, -2.0, 0.5)], [], [])
    emitter = bpy.data.objects.new("Emitter", mesh)
    gls.scene.collection.objects.link(emitter)
    emitter.instance_type = "VERTS"
    spray.obj.parent = emitter
    bpy.context.view_layer.update()
    drawn = [i for i in bpy.context.evaluated_depsgraph_get().object_instances
             if i.is_instance and i.object.original.name == "Spray"]
    assert len(drawn) == 2  # Blender draws the light at both vertices
    report = gl.addon.look.apply(gls.scene)
    named = [w for w in report.warnings if "instances light nothing" in w]
    assert len(named) == 1 and "'Spray'" in named[0], report.warnings


def test_a_light_linked_from_a_library_renders_the_same_after_reopening(gl, tmp_path):
    """The artist's asset: a collection holding a CLASSIC spot, linked from another file
    and instanced. Its GL values left at their defaults have no property in the library,
    and one written here would not be saved: the look equals the reference, adds nothing
    to the linked light, and renders the same once the file is saved and reopened (as on
    a farm)."""
    gls = GLScene(32, 24)
    gls.camera((0.0, -6.0, 1.0))
    material = gls.material("Floor", diffuse=(0.7, 0.6, 0.5), specular=(0.5, 0.5, 0.5),
                            shininess=20.0)
    gls.plane("Floor", material, location=(0.0, 1.0, 0.0), rotation_deg=(90, 0, 0), size=3.0)
    spot = gls.light("SPOT", (0.3, -1.5, 0.8), target=(0.0, 1.0, 0.0), cutoff_deg=50.0,
                     spot_exponent=2.0, diffuse=(0.9, 0.8, 0.7), linear=0.3, name="Beam")
    lamps = bpy.data.collections.new("Lamps")
    lamps.objects.link(spot.obj)
    library = tmp_path / "lamps.blend"
    bpy.data.libraries.write(str(library), {lamps}, fake_user=True)
    gls.lights.clear()  # the instance stands for it, placed below
    bpy.data.objects.remove(spot.obj)
    bpy.data.collections.remove(lamps)
    bpy.data.lights.remove(bpy.data.lights["Beam"])
    with bpy.data.libraries.load(str(library), link=True) as (_, linked):
        linked.collections = ["Lamps"]
    _instancer("Lamps", linked.collections[0], gls.scene.collection)
    light = bpy.data.lights["Beam"]
    assert light.library is not None
    keys = set(light.keys())
    gls.apply()
    assert set(light.keys()) == keys
    here = gls.render()
    placed = [ref.light("SPOT", position=tuple(m[:3, 3]), axis=tuple(m[:3, 2]),
                        spot_cutoff=spot.spot_cutoff, **spot.values)
              for m in _instance_matrices(gls.scene, 1).values()]
    assert len(placed) == 1
    gls.compare(here, placed).assert_matches(min_pixels=100)
    blend = tmp_path / "linked.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    bpy.ops.wm.open_mainfile(filepath=str(blend))
    there = exact_render.render(bpy.context.scene, tmp_path / "there.exr")
    np.testing.assert_array_equal(there.alpha, here.alpha)
    assert np.abs(there.color - here.color).max() <= 1e-6

