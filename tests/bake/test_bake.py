"""Baking the GL look (``bpy.ops.gl_lighting.bake``): colour attributes equal the float64
reference at every corner, images at every texel centre; the baked render equals the live
one; Revert restores everything exactly; bad input and interruptions change nothing."""

from __future__ import annotations

import math

import bpy
import exact_render
import gl_reference as ref
import numpy as np
import pytest
import tree_dump as td
from ui_fakes import build_scene, context_for, draw, panel
from vertex_scenes import (
    _camera,
    _colors,
    _corner_data,
    _expected,
    _face_data,
    _light,
    _link,
    _material,
    _ref_light,
    _ref_material,
    _scene,
    _world,
)

TOLERANCE = 1e-5


def srgb_to_linear(c: np.ndarray) -> np.ndarray:
    """IEC 61966-2-1, written here again so the test does not check the code by itself."""
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def _corner_reference(obj, cam, lights, materials, scene_ref, backfacing=False):
    points, normals, material_index = _corner_data(obj.data)
    points, normals = _world(obj, points, normals)
    return _expected(points, normals, material_index, backfacing, cam, lights, materials,
                     scene_ref)


def _color_state(mesh) -> tuple[str, str]:
    colors = mesh.color_attributes
    names = [a.name for a in colors]
    return names[colors.active_color_index], names[colors.render_color_index]


@pytest.mark.parametrize("shading", ["GOURAUD", "PHONG"])
@pytest.mark.parametrize("two_sided", [False, True])
def test_corner_colors_equal_reference(gl, shading, two_sided):
    obj, cam, lights, materials, scene_ref = _scene(shading, two_sided)
    assert bpy.ops.gl_lighting.bake() == {"FINISHED"}
    attribute = obj.data.attributes["GL Bake"]  # in the object's own mesh
    assert (attribute.data_type, attribute.domain) == ("FLOAT_COLOR", "CORNER")
    assert _color_state(obj.data) == ("GL Bake", "GL Bake")
    expected = _corner_reference(obj, cam, lights, materials, scene_ref)
    got = _colors(obj.data, "GL Bake")
    assert np.abs(got - expected).max() <= TOLERANCE
    assert expected.std() > 0.05
    if two_sided:
        back = _corner_reference(obj, cam, lights, materials, scene_ref, backfacing=True)
        assert np.abs(_colors(obj.data, "GL Bake Back") - back).max() <= TOLERANCE
        assert np.abs(back - expected).max() > 0.05
    else:
        assert "GL Bake Back" not in obj.data.attributes


def test_flat_corners_take_their_face_colour_lit_at_its_centre(gl):
    obj, cam, lights, materials, scene_ref = _scene("FLAT")
    assert bpy.ops.gl_lighting.bake(name="Flat") == {"FINISHED"}
    mesh = obj.data
    points, normals, material_index = _face_data(mesh)
    points, normals = _world(obj, points, normals)
    faces = _expected(points, normals, material_index, False, cam, lights, materials,
                      scene_ref)
    expected = np.repeat(faces, [p.loop_total for p in mesh.polygons], axis=0)
    assert np.abs(_colors(mesh, "Flat") - expected).max() <= TOLERANCE


def test_display_color_space_stores_srgb_decoded_values(gl):
    obj, cam, lights, materials, scene_ref = _scene("GOURAUD")
    assert bpy.ops.gl_lighting.bake(color_space="DISPLAY") == {"FINISHED"}
    expected = srgb_to_linear(_corner_reference(obj, cam, lights, materials, scene_ref))
    assert np.abs(_colors(obj.data, "GL Bake") - expected).max() <= TOLERANCE


def _open_towards_camera(obj, cam) -> None:
    """Delete the faces the camera looks at, so that it sees the inside (back faces)."""
    import bmesh

    to_camera = np.array(cam.matrix_world.translation) - np.array(obj.matrix_world.translation)
    m = np.array(obj.matrix_world)
    bm = bmesh.new()
    bm.from_mesh(obj.data)
    facing = [f for f in bm.faces
              if (m[:3, :3] @ np.array(f.calc_center_median())) @ to_camera > 0.4]
    bmesh.ops.delete(bm, geom=facing, context="FACES")
    bm.to_mesh(obj.data)
    bm.free()
    obj.data.update()


@pytest.mark.parametrize("two_sided", [False, True])
def test_baked_render_equals_live_gouraud_render(gl, two_sided):
    obj, cam, *_ = _scene("GOURAUD", two_sided)
    if two_sided:
        _open_towards_camera(obj, cam)
    bpy.context.view_layer.update()
    scene = bpy.context.scene
    exact_render.set_up_exact_cycles(scene, 48, 36)
    live = exact_render.render(scene)
    assert bpy.ops.gl_lighting.bake() == {"FINISHED"}
    baked = exact_render.render(scene)
    covered = live.covered
    assert covered.sum() > 200
    assert np.array_equal(covered, baked.covered)
    assert np.abs(live.color[covered] - baked.color[covered]).max() <= TOLERANCE
    if two_sided:  # the inside shows: back faces, whose outward side faces away
        outward = live.position[covered] - np.array(obj.matrix_world.translation)
        to_eye = np.array(cam.matrix_world.translation) - live.position[covered]
        assert (np.einsum("ij,ij->i", outward, to_eye) < 0).sum() > 50


def _user_colors(obj) -> None:
    """The user's own colour attributes, the second one active and rendered."""
    mesh = obj.data
    for name in ("Paint", "Dirt"):
        mesh.color_attributes.new(name, "BYTE_COLOR", "POINT")
    mesh.color_attributes.active_color_index = 1
    mesh.color_attributes.render_color_index = 1


def test_revert_restores_everything_exactly_and_removes_the_bake(gl):
    td.basic_scene()
    materials = td.interesting_materials(td.COMMON)
    objects = []
    for i, material in enumerate(materials.values()):
        bpy.ops.mesh.primitive_uv_sphere_add(segments=8, ring_count=4,
                                             location=(2.0 * i, 0.0, 0.0))
        obj = bpy.context.active_object
        obj.data.materials.append(material)
        _user_colors(obj)
        objects.append(obj)
    td.settle()
    before = td.dump_file()
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    assert bpy.ops.gl_lighting.bake() == {"FINISHED"}
    assert bpy.ops.gl_lighting.bake(target="IMAGE", image_size=16) == {"FINISHED"}
    assert all("GL Bake" in o.data.attributes for o in objects)
    assert {f"GL Bake {o.name}" for o in objects} <= set(bpy.data.images.keys())
    assert bpy.ops.gl_lighting.revert() == {"FINISHED"}
    td.settle()
    td.assert_same(before, td.dump_file(), "the file after apply, bake, revert")
    assert not any(i.name.startswith("GL Bake") for i in bpy.data.images)
    assert all(_color_state(o.data) == ("Dirt", "Dirt") for o in objects)


def test_revert_keep_baked_keeps_attributes_and_images_as_user_data(gl):
    scene = td.basic_scene()
    material = td.new_material("Kept")
    bpy.ops.mesh.primitive_uv_sphere_add(segments=8, ring_count=4)
    obj = bpy.context.active_object
    obj.data.materials.append(material)
    td.settle()
    before = td.dump_file()["materials"]
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    assert bpy.ops.gl_lighting.bake() == {"FINISHED"}
    assert bpy.ops.gl_lighting.bake(target="IMAGE", image_size=16) == {"FINISHED"}
    baked = _colors(obj.data, "GL Bake")
    assert bpy.ops.gl_lighting.revert(keep_baked=True) == {"FINISHED"}
    td.assert_same(before, td.dump_file()["materials"], "the materials")
    assert np.array_equal(_colors(obj.data, "GL Bake"), baked)
    image = bpy.data.images[f"GL Bake {obj.name}"]
    assert image.use_fake_user and "gl_lighting_bake" not in image
    assert "gl_lighting_bake" not in obj.data
    assert scene.gl_lighting.is_applied is False


def test_baking_twice_replaces(gl):
    obj, *_ = _scene("GOURAUD", two_sided=True)
    obj.data.uv_layers.new(name="UVMap")
    for _ in range(2):
        assert bpy.ops.gl_lighting.bake() == {"FINISHED"}
        assert bpy.ops.gl_lighting.bake(target="IMAGE", image_size=16) == {"FINISHED"}
    assert bpy.ops.gl_lighting.bake(target="IMAGE", image_size=32) == {"FINISHED"}
    bpy.context.scene.gl_lighting.two_sided = False
    assert bpy.ops.gl_lighting.bake() == {"FINISHED"}
    names = [a.name for a in obj.data.attributes]
    assert names.count("GL Bake") == 1 and "GL Bake Back" not in names
    images = [i.name for i in bpy.data.images if i.name.startswith("GL Bake")]
    assert images == [f"GL Bake {obj.name}"]
    assert tuple(bpy.data.images[images[0]].size) == (32, 32)
    for material in (s.material for s in obj.material_slots):
        nodes = [n.name for n in material.node_tree.nodes]
        assert not any(n[-4:-3] == "." and n[-3:].isdigit() for n in nodes), nodes


def test_an_object_with_a_long_name_bakes_one_image_that_revert_removes(gl):
    obj, *_ = _scene("GOURAUD")
    obj.name = "B" * 250  # Blender keeps 63 bytes of it on 4.2, 255 on 5.0
    obj.data.uv_layers.new(name="UVMap")
    for _ in range(2):
        assert bpy.ops.gl_lighting.bake(target="IMAGE", image_size=16) == {"FINISHED"}
    images = [i.name for i in bpy.data.images if i.name.startswith("GL Bake")]
    assert len(images) == 1 and images[0].startswith("GL Bake BBB"), images
    assert bpy.ops.gl_lighting.revert() == {"FINISHED"}
    assert not any(i.name.startswith("GL Bake") for i in bpy.data.images)


def _plane_scene(size: float = 3.0):
    """A rotated, non-uniformly scaled plane whose UV map is its own x, y on [0, 1]², lit by
    a spot and a point light, with a specular material, seen by the camera."""
    cam = _camera()
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=6, y_subdivisions=4, size=size)
    obj = bpy.context.active_object
    obj.rotation_euler = (math.radians(80), 0.0, math.radians(15))
    obj.scale = (1.2, 0.8, 1.0)
    uv = obj.data.uv_layers.active.uv
    for corner, loop in zip(uv, obj.data.loops, strict=True):
        co = obj.data.vertices[loop.vertex_index].co
        corner.vector = (co.x / size + 0.5, co.y / size + 0.5)
    material = _material("Shiny", diffuse=(0.7, 0.5, 0.2), specular=(0.9, 0.9, 0.9),
                         shininess=16.0)
    obj.data.materials.append(material)
    lights = [_light("SPOT", (1.0, -3.0, 1.5), (math.radians(70), 0, math.radians(20)),
                     spot_exponent=4.0, quadratic_attenuation=0.05),
              _light("POINT", (-1.5, -2.0, 0.5), diffuse=(0.2, 0.5, 0.9))]
    bpy.context.scene.gl_lighting.local_viewer = True
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    return obj, cam, lights, material, size


def _plane_reference(obj, cam, lights, material, size, n):
    """The GL look at the texel centres of an n×n image, from the plane's own equation."""
    centres = (np.arange(n) + 0.5) / n
    u, v = np.meshgrid(centres, centres)  # row j = v, bottom row first
    local = np.stack([(u - 0.5) * size, (v - 0.5) * size, np.zeros_like(u)], -1).reshape(-1, 3)
    normals = np.broadcast_to([0.0, 0.0, 1.0], local.shape)
    points, normals = _world(obj, local, normals)
    return ref.shade(points, normals, np.zeros(len(points), bool),
                     eye=np.array(cam.matrix_world.translation),
                     view_axis=np.array(cam.matrix_world.col[2][:3]),
                     lights=[_ref_light(o) for o in lights], material=_ref_material(material),
                     scene=ref.scene(local_viewer=True)).reshape(n, n, 3)


def _pixels(image) -> np.ndarray:
    w, h = image.size
    values = np.empty(w * h * 4, dtype=np.float32)
    image.pixels.foreach_get(values)
    return values.reshape(h, w, 4)


def test_image_equals_reference_at_texel_centres(gl):
    obj, cam, lights, material, size = _plane_scene()
    assert bpy.ops.gl_lighting.bake(target="IMAGE", image_size=48) == {"FINISHED"}
    image = bpy.data.images[f"GL Bake {obj.name}"]
    assert image.is_float and tuple(image.size) == (48, 48)
    assert image.packed_file is not None
    pixels = _pixels(image)
    expected = _plane_reference(obj, cam, lights, material, size, 48)
    assert np.abs(pixels[..., :3] - expected).max() <= TOLERANCE
    assert expected.std() > 0.05
    assert np.all(pixels[..., 3] == 1.0)
    nodes = {n.name: n for n in material.node_tree.nodes}
    assert nodes["GL Bake Image"].image == image
    assert nodes["GL Bake Output"].is_active_output


def test_image_of_a_smooth_mesh_equals_reference_at_texel_centres(gl):
    """A smooth sphere's texels: position and normal interpolated from the UV triangle each
    centre lies in (found here by brute force), lit by the reference."""
    cam = _camera()
    bpy.ops.mesh.primitive_uv_sphere_add(segments=10, ring_count=6, radius=1.3)
    obj = bpy.context.active_object
    bpy.ops.object.shade_smooth()
    obj.scale = (1.2, 0.9, 1.0)
    material = _material("Smooth", diffuse=(0.3, 0.7, 0.4), specular=(0.8, 0.8, 0.8),
                         shininess=10.0)
    obj.data.materials.append(material)
    lights = [_light("POINT", (2.0, -3.0, 2.0), linear_attenuation=0.1),
              _light("SUN", (0, 0, 5), (math.radians(-40), math.radians(10), 0))]
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    size = 24
    assert bpy.ops.gl_lighting.bake(target="IMAGE", image_size=size) == {"FINISHED"}
    got = _pixels(bpy.data.images[f"GL Bake {obj.name}"])[..., :3].reshape(-1, 3)

    mesh = obj.data
    mesh.calc_loop_triangles()
    uv = np.array([d.uv for d in mesh.uv_layers.active.data])
    vertices = np.array([v.co for v in mesh.vertices])
    corner_vertex = np.array([loop.vertex_index for loop in mesh.loops])
    corner_normals = np.array([c.vector for c in mesh.corner_normals])
    triangles = np.array([t.loops[:] for t in mesh.loop_triangles])
    points, normals, texels = [], [], []
    for j in range(size):
        for i in range(size):
            p = np.array([(i + 0.5) / size, (j + 0.5) / size])
            for corners in triangles:
                a, b, c = uv[corners]
                m = np.array([b - a, c - a]).T
                if abs(np.linalg.det(m)) < 1e-12:
                    continue
                w1, w2 = np.linalg.solve(m, p - a)
                weights = np.array([1 - w1 - w2, w1, w2])
                if weights.min() < -1e-6:
                    continue
                points.append(weights @ vertices[corner_vertex[corners]])
                normals.append(weights @ corner_normals[corners])
                texels.append(j * size + i)
                break
    assert len(texels) > size * size // 2
    points, normals = _world(obj, np.array(points), np.array(normals))
    expected = ref.shade(points, normals, np.zeros(len(points), bool),
                         eye=np.array(cam.matrix_world.translation),
                         view_axis=np.array(cam.matrix_world.col[2][:3]),
                         lights=[_ref_light(o) for o in lights],
                         material=_ref_material(material), scene=ref.scene())
    # A centre within rounding of a shared edge may be lit from either triangle: equal
    # there up to the interpolation's rounding.
    assert np.abs(got[texels] - expected).max() <= TOLERANCE
    assert expected.std() > 0.05


def test_image_texels_outside_every_face_are_padded_from_their_neighbours(gl):
    obj, *_ = _plane_scene()
    uv = obj.data.uv_layers.active.uv
    for corner in uv:  # the faces cover the middle of the image only
        corner.vector = 0.25 + 0.5 * np.array(corner.vector)
    assert bpy.ops.gl_lighting.bake(target="IMAGE", image_size=32) == {"FINISHED"}
    rgb = _pixels(bpy.data.images[f"GL Bake {obj.name}"])[..., :3].astype(np.float64)
    inner = rgb[8:24, 8:24]
    assert np.isfinite(rgb).all()
    # The ring just outside is the mean of its covered neighbours (three below each) ...
    below = rgb[8]
    assert np.abs(rgb[7, 9:23] - (below[8:22] + below[9:23] + below[10:24]) / 3).max() < 1e-6
    # ... and far texels lie within the covered range: no black seeps into a mip level.
    low, high = inner.min(axis=(0, 1)), inner.max(axis=(0, 1))
    assert np.all(rgb >= low - 1e-6) and np.all(rgb <= high + 1e-6)
    half = rgb.reshape(16, 2, 16, 2, 3).mean(axis=(1, 3))
    assert np.all(half >= low - 1e-6)


def test_a_modifier_that_changes_topology_skips_the_object_with_a_warning(gl):
    obj, *_ = _scene("GOURAUD")
    other = obj.copy()
    other.data = obj.data.copy()
    _link(other).location.x += 3
    bpy.ops.gl_lighting.apply()
    subdivision = obj.modifiers.new("Subdivision", "SUBSURF")
    subdivision.levels = 1
    obj.modifiers.move(len(obj.modifiers) - 1, 0)  # before the look's own modifier
    report = gl.addon.bake.bake(bpy.context.scene)
    assert report.objects == [other.name]
    assert len(report.skipped) == 1 and obj.name in report.skipped[0]
    assert "topology" in report.skipped[0]
    assert "GL Bake" not in obj.data.attributes


def _snapshot() -> dict:
    return {"file": td.dump_file(), "images": sorted(i.name for i in bpy.data.images),
            "colors": {m.name: (m.color_attributes.active_color_index,
                                m.color_attributes.render_color_index)
                       for m in bpy.data.meshes}}


def _assert_refused(expected_names: list[str], **options) -> None:
    before = _snapshot()
    with pytest.raises(RuntimeError) as error:
        bpy.ops.gl_lighting.bake(**options)
    message = str(error.value)
    for name in expected_names:
        assert name in message, message
    td.assert_same(before, _snapshot(), "the file after a refused bake")


def test_bad_input_is_reported_at_once_and_changes_nothing(gl):
    obj, *_ = _scene("GOURAUD")
    obj.data.uv_layers.new(name="UVMap")
    bpy.ops.mesh.primitive_cube_add(location=(4.0, 0.0, 0.0))
    cube = bpy.context.active_object
    while cube.data.uv_layers:
        cube.data.uv_layers.remove(cube.data.uv_layers[0])
    cube.data.materials.append(_material("Cube"))
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    _assert_refused(["'Cube' has no UV map"], target="IMAGE")
    _assert_refused(["image_size 4 is out of range"], target="IMAGE", image_size=4)
    _assert_refused(["image_size 20000"], target="IMAGE", image_size=20000)
    camera, bpy.context.scene.camera = bpy.context.scene.camera, None
    _assert_refused(["the scene has no camera"])
    bpy.context.scene.camera = camera
    curve = _link(bpy.data.objects.new("Curve", bpy.data.curves.new("Curve", "CURVE")))
    for o in bpy.context.scene.objects:
        o.select_set(o in (curve, cube))
    _assert_refused(["'Curve' is a curve object"], selected_only=True)
    painted = obj.data.color_attributes.new("Paint", "FLOAT_COLOR", "CORNER")
    painted.data[0].color = (0.1, 0.2, 0.3, 1.0)
    _assert_refused(["attribute 'Paint' that no bake made"], name="Paint")
    _assert_refused(["begins with '.'"], name=".hidden")
    _assert_refused(["too long", "67 bytes"], name="é" * 32)  # 64 bytes, 69 with ' Back'
    assert bpy.ops.gl_lighting.bake(name="é" * 31) == {"FINISHED"}  # 67 with ' Back'
    assert "é" * 31 in obj.data.color_attributes


def test_a_linked_mesh_is_refused(gl, tmp_path):
    mesh = td.grid_mesh("Library Quad")
    mesh.materials.append(_material("Library Material"))
    library = tmp_path / "library.blend"
    bpy.data.libraries.write(str(library), {mesh})
    bpy.ops.wm.read_homefile(use_empty=True)
    with bpy.data.libraries.load(str(library), link=True) as (_, target):
        target.meshes = ["Library Quad"]
    linked = _link(bpy.data.objects.new("Linked", target.meshes[0]))
    linked.material_slots[0].link = "OBJECT"  # a local material on the local object
    linked.material_slots[0].material = _material("Local")
    _camera()
    _light("POINT", (1.0, -3.0, 2.0))
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    _assert_refused(["'Linked'", "linked from a library"])


def test_an_interrupted_bake_writes_nothing(gl):
    obj, *_ = _scene("GOURAUD", two_sided=True)
    other = _link(obj.copy())
    other.data = obj.data.copy()
    for i, material in enumerate(other.data.materials):  # an image needs its own material
        other.data.materials[i] = material.copy()
    other.data.uv_layers.new(name="UVMap")
    obj.data.uv_layers.new(name="UVMap")
    other.location.x += 3
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    before = _snapshot()

    def interrupt(done: int, total: int, name: str) -> None:
        if done == 1:  # after the first object's colours were computed
            raise KeyboardInterrupt

    for target in ("COLOR_ATTRIBUTE", "IMAGE"):
        with pytest.raises(KeyboardInterrupt):
            gl.addon.bake.bake(bpy.context.scene, target=target, image_size=16,
                               progress=interrupt)
        td.assert_same(before, _snapshot(), f"the file after an interrupted {target} bake")
    # Esc in the modal operator drops the job between two objects, before any write.
    job = gl.addon.bake.Bake(bpy.context.scene)
    assert job.total == 2 and job.step()
    del job
    td.assert_same(before, _snapshot(), "the file after a cancelled bake")


def test_scene_panel_has_a_bake_box(gl):
    scene_data = build_scene()
    record = draw(panel("SCENE_PT_gl_lighting"), context_for(scene_data.scene, None))
    targets = {c.properties.values.get("target") for c in record.operators
               if c.idname == "gl_lighting.bake"}
    assert targets == {"COLOR_ATTRIBUTE", "IMAGE"}
    assert any(c.idname == "gl_lighting.revert" and c.properties.values.get("keep_baked")
               for c in record.operators)


def test_an_update_of_the_look_keeps_the_bake_on_show(gl):
    obj, *_ = _scene("GOURAUD", two_sided=True)
    assert bpy.ops.gl_lighting.bake() == {"FINISHED"}
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}  # updates in place (a light moved)
    for material in (s.material for s in obj.material_slots):
        nodes = material.node_tree.nodes
        assert nodes["GL Bake Output"].is_active_output
        assert not nodes["GL Lighting Output"].is_active_output
        assert nodes["GL Bake Output (Cycles)"].target == "CYCLES"
        assert nodes["GL Bake Output (EEVEE)"].target == "EEVEE"


def test_selected_only_bakes_the_selection_and_names_unbaked_users(gl):
    obj, *_ = _scene("GOURAUD")
    other = _link(obj.copy())
    other.data = obj.data.copy()
    other.location.x += 3
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    for o in bpy.context.scene.objects:
        o.select_set(o == other)
    report = gl.addon.bake.bake(bpy.context.scene, objects=list(bpy.context.selected_objects))
    assert report.objects == [other.name]
    assert "GL Bake" in other.data.attributes and "GL Bake" not in obj.data.attributes
    assert any(repr(obj.name) in w and "not baked" in w for w in report.warnings)


def test_bake_needs_the_look_applied(gl):
    _camera()
    bpy.ops.mesh.primitive_cube_add()
    with pytest.raises(RuntimeError, match="apply it, then bake"):
        bpy.ops.gl_lighting.bake()
    with pytest.raises(gl.addon.bake.BakeError, match="apply the GL look first"):
        gl.addon.bake.bake(bpy.context.scene)


def test_each_object_bakes_in_its_own_shading_and_curves_are_left_out(gl):
    obj, cam, lights, materials, scene_ref = _scene("GOURAUD")
    flat = _link(obj.copy())
    flat.data = obj.data.copy()
    flat.location.x += 3
    flat.gl_lighting.shading = "FLAT"
    curve = _link(bpy.data.objects.new("Curve", bpy.data.curves.new("Curve", "CURVE")))
    spline = curve.data.splines.new("BEZIER")
    spline.bezier_points.add(1)
    spline.bezier_points[1].co = (1.0, 0.0, 0.0)
    curve.data.extrude = 0.2
    curve.data.materials.append(materials[0])
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    report = gl.addon.bake.bake(bpy.context.scene)
    assert sorted(report.objects) == sorted([obj.name, flat.name])
    assert any("'Curve' is a curve object" in s for s in report.skipped), report.skipped
    expected = _corner_reference(obj, cam, lights, materials, scene_ref)
    assert np.abs(_colors(obj.data, "GL Bake") - expected).max() <= TOLERANCE
    colors = _colors(flat.data, "GL Bake")
    sizes = [p.loop_total for p in flat.data.polygons]
    per_face = np.split(colors, np.cumsum(sizes)[:-1])
    assert all(np.ptp(face, axis=0).max() == 0 for face in per_face)  # one colour a face
    assert np.ptp(colors, axis=0).max() > 0.05


def test_bake_lights_with_the_lights_that_render_at_this_frame_in_this_view_layer(gl):
    """A light keyed hidden from renders at the baked frame, one excluded in the active
    view layer (another view layer renders it) and one whose Diffuse ray visibility is off
    light the bake as they light the render: not at all, and without diffuse."""
    obj, cam, (spot, point, sun), materials, scene_ref = _scene("GOURAUD")
    scene = bpy.context.scene
    spot.hide_render = False
    spot.keyframe_insert("hide_render", frame=1)
    spot.hide_render = True
    spot.keyframe_insert("hide_render", frame=2)
    point.visible_diffuse = False
    suns = bpy.data.collections.new("Suns")
    scene.collection.children.link(suns)
    suns.objects.link(sun)
    scene.collection.objects.unlink(sun)
    scene.view_layers.new("With suns")
    bpy.context.view_layer.layer_collection.children["Suns"].exclude = True
    scene.frame_set(2)
    assert bpy.ops.gl_lighting.bake() == {"FINISHED"}
    no_diffuse = _ref_light(point)
    no_diffuse["diffuse"] = np.zeros(3)
    points, normals, material_index = _corner_data(obj.data)
    points, normals = _world(obj, points, normals)
    expected = np.zeros_like(points)
    for index, material in materials.items():
        chosen = material_index == index
        expected[chosen] = ref.shade(
            points[chosen], normals[chosen], np.zeros(chosen.sum(), dtype=bool),
            eye=np.array(cam.matrix_world.translation),
            view_axis=np.array(cam.matrix_world.col[2][:3]), lights=[no_diffuse],
            material=_ref_material(material), scene=scene_ref)
    assert np.abs(_colors(obj.data, "GL Bake") - expected).max() <= TOLERANCE


def _instanced_asset(obj, location, rotation) -> bpy.types.Object:
    """Move ``obj`` into a collection 'Asset' drawn by an Empty at ``location``."""
    scene = bpy.context.scene
    asset = bpy.data.collections.new("Asset")
    scene.collection.children.link(asset)
    asset.objects.link(obj)
    scene.collection.objects.unlink(obj)
    empty = _link(bpy.data.objects.new("Asset instance", None))
    empty.instance_type, empty.instance_collection = "COLLECTION", asset
    empty.location, empty.rotation_euler = location, rotation
    return empty


def test_an_object_drawn_only_by_a_collection_instance_is_baked_where_it_is_drawn(gl):
    """The asset workflow: the asset's collection is excluded from the view layer and an
    Empty draws it; the live look lights it where the Empty draws it, and so does the bake
    (for GL, each drawn copy is its own vertex array)."""
    obj, cam, lights, materials, scene_ref = _scene("GOURAUD")
    empty = _instanced_asset(obj, (0.4, 1.5, -0.3), (0.0, 0.0, 0.7))
    bpy.context.view_layer.layer_collection.children["Asset"].exclude = True
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    scene = bpy.context.scene
    exact_render.set_up_exact_cycles(scene, 48, 36)
    live = exact_render.render(scene)
    report = gl.addon.bake.bake(scene)
    assert report.objects == [obj.name] and not report.warnings
    baked = exact_render.render(scene)
    assert live.covered.sum() > 200 and np.array_equal(live.covered, baked.covered)
    assert np.abs(live.color[live.covered] - baked.color[live.covered]).max() <= TOLERANCE
    points, normals, material_index = _corner_data(obj.data)
    m = np.array(empty.matrix_world @ obj.matrix_world)
    points = points @ m[:3, :3].T + m[:3, 3]
    normals = normals @ np.linalg.inv(m[:3, :3])
    expected = _expected(points, normals, material_index, False, cam, lights, materials,
                         scene_ref)
    assert np.abs(_colors(obj.data, "GL Bake") - expected).max() <= TOLERANCE
    assert np.abs(expected - _corner_reference(obj, cam, lights, materials, scene_ref)
                  ).max() > 0.05  # lit where it stands, the bake would be wrong


def test_an_object_drawn_twice_is_baked_where_it_stands_with_a_warning(gl):
    obj, cam, lights, materials, scene_ref = _scene("GOURAUD")
    _instanced_asset(obj, (0.4, 1.5, -0.3), (0.0, 0.0, 0.7))
    arrayed = bpy.data.objects.new("Arrayed", obj.data.copy())
    arrayed.modifiers.new("Array", "ARRAY")
    bpy.data.collections["Asset"].objects.link(arrayed)
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    report = gl.addon.bake.bake(bpy.context.scene)
    assert report.objects == [obj.name]
    assert any(f"'{obj.name}' is drawn 2 times (by 'Asset instance' and itself)" in w
               for w in report.warnings), report.warnings
    assert any("'Arrayed': its modifiers change the topology" in s for s in report.skipped)
    assert not any("'Arrayed' is drawn" in w for w in report.warnings)  # skipped: no colours
    expected = _corner_reference(obj, cam, lights, materials, scene_ref)
    assert np.abs(_colors(obj.data, "GL Bake") - expected).max() <= TOLERANCE


def test_a_mesh_without_faces_is_left_out_with_a_note(gl):
    """Edges only (a guide, a wire): nothing to colour, and no UV map to refuse."""
    obj, _cam, _lights, materials, _scene_ref = _scene("GOURAUD")
    obj.data.uv_layers.new(name="UVMap")
    mesh = bpy.data.meshes.new("Wire")
    mesh.from_pydata([(0, 0, 0), (1, 0, 0), (1, 1, 0)], [(0, 1), (1, 2)], [])
    mesh.materials.append(materials[0])
    wire = _link(bpy.data.objects.new("Wire", mesh))
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    for target in ("IMAGE", "COLOR_ATTRIBUTE"):
        report = gl.addon.bake.bake(bpy.context.scene, target=target, image_size=16)
        assert report.objects == [obj.name]
        assert any("'Wire' has no faces" in s for s in report.skipped), report.skipped
    assert "GL Bake" not in mesh.attributes and "gl_lighting_bake" not in mesh
    for o in bpy.context.scene.objects:
        o.select_set(o == wire)
    _assert_refused(["'Wire' has no faces"], selected_only=True)


def test_an_object_disabled_in_viewports_is_left_out_with_a_note(gl):
    """Blender evaluates it for renders only: the viewport's depsgraph has no displaced
    shape to light (the bake lit the undisplaced mesh, 0.24 off the render here)."""
    obj, *_ = _scene("GOURAUD")
    displace = obj.modifiers.new("Displace", "DISPLACE")
    displace.strength = 0.5
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    obj.hide_viewport = True
    report = gl.addon.bake.bake(bpy.context.scene, image_size=16)
    assert report.objects == []
    assert any(f"'{obj.name}' is disabled in viewports" in s for s in report.skipped)
    assert "GL Bake" not in obj.data.attributes



@pytest.mark.parametrize("two_sided", [False, True])
def test_an_object_without_the_look_keeps_its_shader_in_a_baked_material(gl, two_sided):
    """Apply to the selection only: an object without the look that shares the material
    renders the user's shader, before the bake and after it (it turned black: the bake's
    output read a colour attribute it does not have), while the exporter still reads the
    baked colour straight into the active output."""
    obj, *_ = _scene("GOURAUD", two_sided)
    assert bpy.ops.gl_lighting.revert() == {"FINISHED"}
    other = _link(bpy.data.objects.new("Other", obj.data.copy()))  # same materials
    obj.location.x -= 1.3
    other.location.x += 1.3
    for o in bpy.context.scene.objects:
        o.select_set(o == obj)
    assert bpy.ops.gl_lighting.apply(selected_only=True) == {"FINISHED"}
    scene = bpy.context.scene
    exact_render.set_up_exact_cycles(scene, 64, 36)
    live = exact_render.render(scene)
    report = gl.addon.bake.bake(scene)
    assert report.objects == [obj.name]
    assert any("'Other' share a baked material without having the GL look" in w
               for w in report.warnings), report.warnings
    baked = exact_render.render(scene)
    x = live.position[..., 0]
    lit = live.covered & (x < -0.3)
    for side in (lit, live.covered & (x > 0.3)):
        assert side.sum() > 200
        assert np.abs(live.color[side] - baked.color[side]).max() <= TOLERANCE
    bpy.data.objects.remove(other)  # the live update takes the user's shader away again
    td.settle()
    assert np.abs(exact_render.render(scene).color[lit] - live.color[lit]).max() <= TOLERANCE
    for material in (s.material for s in obj.material_slots):
        active = next(n for n in material.node_tree.nodes
                      if n.bl_idname == "ShaderNodeOutputMaterial" and n.is_active_output)
        assert active.target == "ALL"
        assert active.inputs["Surface"].links[0].from_node.bl_idname == "ShaderNodeVertexColor"
