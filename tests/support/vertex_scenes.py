"""Small scenes lit per vertex, and their float64 expectations at the corners and faces
(shared by the shading and bake tests)."""

from __future__ import annotations

import math

import bpy
import gl_reference as ref
import numpy as np


def _material(name: str, **values) -> bpy.types.Material:
    material = bpy.data.materials.new(name)
    if bpy.app.version < (5, 0, 0):
        material.use_nodes = True
    for key, value in values.items():
        setattr(material.gl_lighting, key, value)
    return material


def _link(obj: bpy.types.Object) -> bpy.types.Object:
    bpy.context.scene.collection.objects.link(obj)
    return obj


def _camera() -> bpy.types.Object:
    cam = _link(bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera")))
    cam.location = (0.3, -7.0, 1.2)
    cam.rotation_euler = (math.radians(82), 0.0, math.radians(2))
    bpy.context.scene.camera = cam
    return cam


def _light(kind: str, location, rotation=(0.0, 0.0, 0.0), **values) -> bpy.types.Object:
    obj = _link(bpy.data.objects.new(kind.title(), bpy.data.lights.new(kind.title(), kind)))
    obj.location, obj.rotation_euler = location, rotation
    for key, value in values.items():
        setattr(obj.data.gl_lighting, key, value)
    return obj


def _ref_light(obj: bpy.types.Object, **extra) -> dict:
    m = obj.matrix_world
    cutoff = math.degrees(obj.data.spot_size / 2) if obj.data.type == "SPOT" else 180.0
    gl = obj.data.gl_lighting
    return ref.light(obj.data.type, position=np.array(m.translation), axis=np.array(m.col[2][:3]),
                     ambient=np.array(gl.ambient), diffuse=np.array(gl.diffuse),
                     specular=np.array(gl.specular), constant=gl.constant_attenuation,
                     linear=gl.linear_attenuation, quadratic=gl.quadratic_attenuation,
                     spot_cutoff=cutoff, spot_exponent=gl.spot_exponent, **extra)


def _ref_material(material: bpy.types.Material) -> dict:
    gl = material.gl_lighting
    return ref.material(ambient=np.array(gl.ambient), diffuse=np.array(gl.diffuse),
                        specular=np.array(gl.specular), emission=np.array(gl.emission),
                        shininess=gl.shininess)


def _scene(shading: str, two_sided: bool = False, local_viewer: bool = False):
    """A non-uniformly scaled, rotated low-poly sphere with two materials, lit by a spot,
    a point and a sun light."""
    scene = bpy.context.scene
    cam = _camera()
    bpy.ops.mesh.primitive_uv_sphere_add(segments=12, ring_count=6, radius=1.2)
    obj = bpy.context.active_object
    bpy.ops.object.shade_smooth()
    obj.scale, obj.rotation_euler = (1.4, 1.0, 0.8), (0.3, -0.2, 0.4)
    red = _material("Red", diffuse=(0.8, 0.1, 0.1), specular=(0.9, 0.9, 0.9), shininess=24.0)
    blue = _material("Blue", diffuse=(0.1, 0.2, 0.9), ambient=(0.1, 0.1, 0.3),
                     emission=(0.02, 0.0, 0.05))
    obj.data.materials.append(red)
    obj.data.materials.append(blue)
    for polygon in obj.data.polygons:
        polygon.material_index = int(polygon.center.z > 0)
    lights = [
        _light("SPOT", (2.5, -3.0, 2.5), (math.radians(50), 0, math.radians(40)),
               spot_exponent=3.0, quadratic_attenuation=0.03, ambient=(0.05, 0.05, 0.0)),
        _light("POINT", (-3.0, -2.0, 1.0), linear_attenuation=0.2, diffuse=(0.3, 0.6, 0.3)),
        _light("SUN", (0, 0, 5), (math.radians(-30), math.radians(20), 0),
               diffuse=(0.4, 0.4, 0.5), specular=(0.5, 0.5, 0.5)),
    ]
    settings = scene.gl_lighting
    settings.shading, settings.two_sided, settings.local_viewer = shading, two_sided, local_viewer
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    reference_scene = ref.scene(two_sided=two_sided, local_viewer=local_viewer)
    return obj, cam, lights, {0: red, 1: blue}, reference_scene


def _colors(mesh: bpy.types.Mesh, name: str) -> np.ndarray:
    attribute = mesh.attributes[name]
    values = np.zeros(len(attribute.data) * 4, dtype=np.float32)
    attribute.data.foreach_get("color", values)
    return values.reshape(-1, 4)[:, :3].astype(np.float64)


def _expected(points, normals, material_index, backfacing, cam, lights, materials, scene_ref):
    out = np.zeros_like(points)
    for index, material in materials.items():
        sel = material_index == index
        out[sel] = ref.shade(points[sel], normals[sel], np.full(sel.sum(), backfacing),
                             eye=np.array(cam.matrix_world.translation),
                             view_axis=np.array(cam.matrix_world.col[2][:3]),
                             lights=[_ref_light(o) for o in lights],
                             material=_ref_material(material), scene=scene_ref)
    return out


def _world(obj, points, normals):
    m = np.array(obj.matrix_world)
    world_points = points @ m[:3, :3].T + m[:3, 3]
    world_normals = normals @ np.linalg.inv(m[:3, :3])  # inverse transpose, row vectors
    return world_points, world_normals


def _face_data(mesh):
    """Face centres (the mean of the face's vertices), face normals and material indices."""
    vertices = np.array([v.co for v in mesh.vertices])
    centres = np.array([vertices[list(p.vertices)].mean(axis=0) for p in mesh.polygons])
    normals = np.array([p.normal for p in mesh.polygons])
    material_index = np.array([p.material_index for p in mesh.polygons])
    return centres, normals, material_index


def _corner_data(mesh):
    vertices = np.array([v.co for v in mesh.vertices])
    corner_vert = np.array([loop.vertex_index for loop in mesh.loops])
    normals = np.array([c.vector for c in mesh.corner_normals])
    face_of_corner = np.repeat(np.arange(len(mesh.polygons)),
                               [p.loop_total for p in mesh.polygons])
    material_index = np.array([p.material_index for p in mesh.polygons])[face_of_corner]
    return vertices[corner_vert], normals, material_index
