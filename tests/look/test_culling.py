"""Per-material light culling: a light whose largest possible contribution over the objects
of a material is below ``scene.gl_lighting.tolerance`` leaves that material's tree, one that
contributes exactly nothing always does, the image error stays below the tolerance, and
moving or animating things never leaves a wrong tree behind."""

from __future__ import annotations

import math

import bpy
import exact_render
import numpy as np


def _material(name: str) -> bpy.types.Material:
    material = bpy.data.materials.new(name)
    if bpy.app.version < (5, 0, 0):
        material.use_nodes = True
    material.gl_lighting.specular = (0.5, 0.5, 0.5)
    material.gl_lighting.shininess = 16.0
    return material


def _sphere(name: str, location) -> bpy.types.Object:
    bpy.ops.mesh.primitive_uv_sphere_add(segments=32, ring_count=16, radius=0.8,
                                         location=location)
    obj = bpy.context.active_object
    obj.name = name
    bpy.ops.object.shade_smooth()
    obj.data.materials.append(_material(name))
    return obj


def _light(name: str, kind: str, location, rotation=(0.0, 0.0, 0.0)) -> bpy.types.Object:
    obj = bpy.data.objects.new(name, bpy.data.lights.new(name, kind))
    bpy.context.scene.collection.objects.link(obj)
    obj.location, obj.rotation_euler = location, rotation
    return obj


def _camera() -> None:
    scene = bpy.context.scene
    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    scene.collection.objects.link(camera)
    scene.camera = camera
    camera.location, camera.rotation_euler = (0.0, -14.0, 0.0), (math.radians(90), 0.0, 0.0)


def _light_names(material: bpy.types.Material) -> set[str]:
    """The light source groups the material's model group uses, at any depth."""
    found: set[str] = set()
    trees = [material.node_tree.nodes["GL Lighting"].node_tree]
    while trees:
        for node in trees.pop().nodes:
            if node.bl_idname == "ShaderNodeGroup" and node.node_tree is not None:
                found.add(node.node_tree.name)
                trees.append(node.node_tree)
    return {name for name in found if name.startswith("GL Light · ")}


def test_a_spot_that_misses_an_object_leaves_its_tree_and_the_image_is_exact(gl):
    _camera()
    left, right = _sphere("Left", (-3.0, 0.0, 0.0)), _sphere("Right", (3.0, 0.0, 0.0))
    spot = _light("Spot", "SPOT", (-3.0, -2.0, 3.0), (math.radians(35), 0.0, 0.0))
    spot.data.spot_size = math.radians(30)
    _light("Sun", "SUN", (0.0, 0.0, 5.0), (math.radians(-30), 0.0, 0.0))
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    assert "GL Light · Spot" in _light_names(left.active_material)
    assert "GL Light · Spot" not in _light_names(right.active_material)
    scene = bpy.context.scene
    exact_render.set_up_exact_cycles(scene, 128, 40)
    culled = exact_render.render(scene)
    scene.gl_lighting.prune = False  # the full tree: every light everywhere
    assert "GL Light · Spot" in _light_names(right.active_material)
    full = exact_render.render(scene)
    assert culled.covered.sum() > 200
    assert np.abs(culled.color - full.color).max() <= 1e-6


def test_moving_the_spot_onto_the_object_brings_the_light_back(gl):
    _camera()
    _sphere("Left", (-3.0, 0.0, 0.0))
    right = _sphere("Right", (3.0, 0.0, 0.0))
    spot = _light("Spot", "SPOT", (-3.0, -2.0, 3.0), (math.radians(35), 0.0, 0.0))
    spot.data.spot_size = math.radians(30)
    bpy.ops.gl_lighting.apply()
    assert "GL Light · Spot" not in _light_names(right.active_material)
    spot.location.x = 3.0
    bpy.context.view_layer.update()
    assert "GL Light · Spot" in _light_names(right.active_material)


def test_tolerance_drops_far_lights_and_the_error_stays_below_it(gl):
    _camera()
    scene = bpy.context.scene
    scene.camera.location.y = -30.0
    spheres = [_sphere(f"S{i}", (8.0 * (i - 1), 0.0, 0.0)) for i in range(3)]
    for i in range(6):  # two strongly attenuated lights near each sphere
        light = _light(f"L{i}", "POINT", (8.0 * (i // 2 - 1) + (i % 2 - 0.5), -1.5, 1.0))
        light.data.gl_lighting.quadratic_attenuation = 10.0
        light.data.gl_lighting.constant_attenuation = 0.5
    bpy.ops.gl_lighting.apply()
    exact_render.set_up_exact_cycles(scene, 128, 40)
    exact = exact_render.render(scene)
    exact_counts = [s.active_material.gl_lighting.node_count for s in spheres]
    tolerance = 1.0 / 256
    scene.gl_lighting.tolerance = tolerance
    approximate = exact_render.render(scene)
    counts = [s.active_material.gl_lighting.node_count for s in spheres]
    assert all(c < e for c, e in zip(counts, exact_counts, strict=True))
    assert all(len(_light_names(s.active_material)) < 6 for s in spheres)
    error = np.abs(approximate.color - exact.color).max()
    assert 0.0 < error < tolerance  # something was dropped, and it cost less than allowed


def test_animated_lights_are_never_culled(gl):
    _camera()
    _sphere("Left", (-3.0, 0.0, 0.0))
    right = _sphere("Right", (3.0, 0.0, 0.0))
    spot = _light("Spot", "SPOT", (-3.0, -2.0, 3.0), (math.radians(35), 0.0, 0.0))
    spot.data.spot_size = math.radians(30)
    spot.keyframe_insert("location", frame=1)
    bpy.ops.gl_lighting.apply()
    assert "GL Light · Spot" in _light_names(right.active_material)
