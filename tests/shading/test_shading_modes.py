"""FLAT and GOURAUD shading: the stored colours equal the float64 reference at the face
centres / face corners, a rendered Gouraud pixel is the barycentric interpolation of its
triangle's corner colours, the colours follow a moving light, and switching back to PHONG
removes what the per-vertex modes added."""

from __future__ import annotations

import math

import bpy
import exact_render
import gl_reference as ref
import numpy as np
import pytest
import tree_dump as td
from vertex_scenes import (
    _camera,
    _colors,
    _corner_data,
    _expected,
    _face_data,
    _light,
    _link,
    _material,
    _scene,
    _world,
)

TOLERANCE = 1e-5
















def _evaluated_mesh(obj: bpy.types.Object) -> bpy.types.Mesh:
    return obj.evaluated_get(bpy.context.evaluated_depsgraph_get()).data












@pytest.mark.parametrize("two_sided", [False, True])
@pytest.mark.parametrize("local_viewer", [False, True])
def test_gouraud_corner_colors_equal_reference(gl, two_sided, local_viewer):
    obj, cam, lights, materials, scene_ref = _scene("GOURAUD", two_sided, local_viewer)
    mesh = _evaluated_mesh(obj)
    assert mesh.attributes["gl_lighting_color"].domain == "CORNER"
    points, normals, material_index = _corner_data(mesh)
    points, normals = _world(obj, points, normals)
    expected = _expected(points, normals, material_index, False, cam, lights, materials,
                         scene_ref)
    got = _colors(mesh, "gl_lighting_color")
    assert np.isfinite(got).all()
    assert np.abs(got - expected).max() <= TOLERANCE
    assert expected.std() > 0.05  # the lighting varies: the comparison means something
    if two_sided:
        back = _expected(points, normals, material_index, True, cam, lights, materials,
                         scene_ref)
        assert np.abs(_colors(mesh, "gl_lighting_color_back") - back).max() <= TOLERANCE
        assert np.abs(back - expected).max() > 0.05
    else:
        assert "gl_lighting_color_back" not in mesh.attributes


def test_flat_face_colors_equal_reference_at_face_centres(gl):
    obj, cam, lights, materials, scene_ref = _scene("FLAT")
    mesh = _evaluated_mesh(obj)
    assert mesh.attributes["gl_lighting_color"].domain == "FACE"
    points, normals, material_index = _face_data(mesh)
    points, normals = _world(obj, points, normals)
    expected = _expected(points, normals, material_index, False, cam, lights, materials,
                         scene_ref)
    assert np.abs(_colors(mesh, "gl_lighting_color") - expected).max() <= TOLERANCE


def test_colors_follow_a_moving_light_without_an_operator(gl):
    obj, cam, lights, materials, scene_ref = _scene("GOURAUD")
    lights[0].location = (-2.0, -3.0, -1.0)
    lights[2].rotation_euler = (math.radians(40), 0.0, 0.0)
    materials[0].gl_lighting.diffuse = (0.2, 0.9, 0.2)
    bpy.context.view_layer.update()
    mesh = _evaluated_mesh(obj)
    points, normals, material_index = _corner_data(mesh)
    points, normals = _world(obj, points, normals)
    expected = _expected(points, normals, material_index, False, cam, lights, materials,
                         scene_ref)
    assert np.abs(_colors(mesh, "gl_lighting_color") - expected).max() <= TOLERANCE


def test_objects_whose_materials_differ_only_in_values_each_read_their_own(gl):
    """Object groups that differ only in their materials are copies of the first one built
    (``geometry_model.build_object_group``): each reads its own materials, live."""
    cam = _camera()
    lights = [_light("POINT", (-3.0, -2.0, 1.0), linear_attenuation=0.2),
              _light("SUN", (0, 0, 5), (math.radians(-30), math.radians(20), 0),
                     specular=(0.5, 0.5, 0.5))]
    objects = []
    for i in range(3):
        bpy.ops.mesh.primitive_uv_sphere_add(segments=8, ring_count=4, radius=0.8,
                                             location=(2.0 * i - 2.0, 0.0, 0.0))
        obj = bpy.context.active_object
        top = _material(f"Top{i}", diffuse=(0.2 + 0.3 * i, 0.5, 0.1),
                        specular=(0.5, 0.5, 0.5), shininess=10.0 + 5.0 * i)
        bottom = _material(f"Bottom{i}", diffuse=(0.1, 0.2 + 0.3 * i, 0.9),
                           specular=(0.3, 0.2, 0.3), shininess=8.0)
        obj.data.materials.append(top)
        obj.data.materials.append(bottom)
        for polygon in obj.data.polygons:
            polygon.material_index = int(polygon.center.z > 0)
        objects.append((obj, {0: top, 1: bottom}))
    bpy.context.scene.gl_lighting.shading = "GOURAUD"
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    assert len({obj.modifiers["GL Lighting"].node_group for obj, _ in objects}) == 3
    objects[2][1][1].gl_lighting.diffuse = (0.9, 0.9, 0.1)  # a value of a copy's material
    bpy.context.view_layer.update()
    for obj, materials in objects:
        mesh = _evaluated_mesh(obj)
        points, normals, material_index = _corner_data(mesh)
        points, normals = _world(obj, points, normals)
        expected = _expected(points, normals, material_index, False, cam, lights, materials,
                             ref.scene())
        assert np.abs(_colors(mesh, "gl_lighting_color") - expected).max() <= TOLERANCE, \
            obj.name


def test_switching_back_to_phong_removes_the_modifier_and_vertex_groups(gl):
    obj, *_ = _scene("GOURAUD")
    modifiers_before = [m.name for m in obj.modifiers]
    assert modifiers_before == ["GL Lighting"]
    assert bpy.ops.gl_lighting.set_shading(mode="FLAT") == {"FINISHED"}
    assert [m.name for m in obj.modifiers] == ["GL Lighting"]
    assert bpy.ops.gl_lighting.set_shading(mode="PHONG") == {"FINISHED"}
    assert list(obj.modifiers) == []
    names = [g.name for g in bpy.data.node_groups]
    assert not any(n.startswith(("GL Vertex", "GL Attribute Color")) for n in names)
    assert any(n.startswith("GL Model") for n in names)
    assert not any(n.endswith((".001", ".002")) for n in names)


def test_switching_to_phong_and_back_leaves_the_materials_as_they_were(gl):
    """Phong drives the model group's inputs in the material tree, Gouraud does not: the
    round trip (as Compare makes it) leaves no empty animation data on the trees."""
    import tree_dump as td

    _scene("GOURAUD")
    td.settle()
    before = td.dump_file()["materials"]
    assert bpy.ops.gl_lighting.set_shading(mode="PHONG") == {"FINISHED"}
    assert bpy.ops.gl_lighting.set_shading(mode="GOURAUD") == {"FINISHED"}
    td.settle()
    td.assert_same(before, td.dump_file()["materials"], "the materials after Phong and back")


def test_rendered_gouraud_pixel_is_barycentric_interpolation(gl):
    """Cycles interpolates the corner colours linearly over each triangle: the pixel at
    hit point P equals Σ λ_k c_k with λ the barycentric coordinates of P."""
    scene = bpy.context.scene
    _camera()
    mesh = bpy.data.meshes.new("Tri")
    mesh.from_pydata([(-2.0, 0.0, -1.5), (2.2, 0.3, -1.2), (0.1, -0.4, 2.0)], [], [(0, 1, 2)])
    obj = _link(bpy.data.objects.new("Tri", mesh))
    obj.data.materials.append(_material("M", specular=(1, 1, 1), shininess=8.0))
    _light("POINT", (0.5, -2.0, 0.5), quadratic_attenuation=0.3)
    scene.gl_lighting.shading = "GOURAUD"
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    exact_render.set_up_exact_cycles(scene, 64, 48)
    render = exact_render.render(scene)
    covered = render.covered
    assert covered.sum() > 300
    evaluated = _evaluated_mesh(obj)
    corners = _colors(evaluated, "gl_lighting_color")
    corner_vert = [loop.vertex_index for loop in evaluated.loops]
    m = np.array(obj.matrix_world)
    tri = np.array([evaluated.vertices[i].co for i in corner_vert]) @ m[:3, :3].T + m[:3, 3]
    p = render.position[covered]
    # Barycentric coordinates of each hit point in the triangle's plane.
    e1, e2, q = tri[1] - tri[0], tri[2] - tri[0], p - tri[0]
    d11, d12, d22 = e1 @ e1, e1 @ e2, e2 @ e2
    qa, qb = q @ e1, q @ e2
    det = d11 * d22 - d12 * d12
    l1 = (d22 * qa - d12 * qb) / det
    l2 = (d11 * qb - d12 * qa) / det
    weights = np.stack([1 - l1 - l2, l1, l2], axis=-1)
    expected = weights @ corners
    assert np.abs(render.color[covered] - expected).max() <= TOLERANCE
    assert np.ptp(corners, axis=0).max() > 0.1  # the corners differ: interpolation shows


def test_switching_modes_and_back_builds_the_same_groups(gl):
    """Groups built again are built the same, node labels included (a node another group's
    graph shares once carried that group's label into the rebuild)."""
    _scene("GOURAUD")
    before = td.dump_file()
    for mode in ("PHONG", "FLAT", "GOURAUD"):
        assert bpy.ops.gl_lighting.set_shading(mode=mode) == {"FINISHED"}
    td.assert_same(before, td.dump_file(), "the file after Gouraud → Phong → Flat → Gouraud")
