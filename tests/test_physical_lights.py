"""'PHYSICAL' lights: the GL look equals Cycles' own physically based render where the two
models agree by construction: a Lambert material (Diffuse BSDF of albedo ρ, GL diffuse ρ,
no ambient, no specular), direct light only, a point light of radius 0, a spot of blend 0,
a sun of angle 0. Then a point light of power P gives radiance ρ·P·cosθ/(4π²d²), GL's
diffuse term with attenuation (0, 0, 1) and L_d = P/(4π²)."""

from __future__ import annotations

import math

import bpy
import exact_render
import numpy as np
import pytest

RELATIVE = 1e-4


def _scene(kind: str):
    scene = bpy.context.scene
    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    scene.collection.objects.link(camera)
    scene.camera = camera
    camera.location, camera.rotation_euler = (0.0, -6.0, 0.8), (math.radians(83), 0.0, 0.0)
    bpy.ops.mesh.primitive_uv_sphere_add(segments=64, ring_count=32, radius=1.3)
    sphere = bpy.context.active_object
    bpy.ops.object.shade_smooth()
    sphere.scale = (1.3, 1.0, 0.8)
    albedo = (0.7, 0.45, 0.2)
    material = bpy.data.materials.new("Lambert")
    if bpy.app.version < (5, 0, 0):
        material.use_nodes = True
    tree = material.node_tree
    tree.nodes.clear()
    bsdf = tree.nodes.new("ShaderNodeBsdfDiffuse")
    bsdf.inputs["Color"].default_value = (*albedo, 1.0)
    bsdf.inputs["Roughness"].default_value = 0.0
    output = tree.nodes.new("ShaderNodeOutputMaterial")
    tree.links.new(bsdf.outputs[0], output.inputs["Surface"])
    sphere.data.materials.append(material)
    material.gl_lighting.diffuse = albedo
    material.gl_lighting.ambient = (0.0, 0.0, 0.0)
    scene.gl_lighting.global_ambient = (0.0, 0.0, 0.0)
    scene.gl_lighting.clamp = False  # Cycles does not clamp

    light = bpy.data.lights.new("Light", kind)
    obj = bpy.data.objects.new("Light", light)
    scene.collection.objects.link(obj)
    light.color = (1.0, 0.9, 0.7)
    light.gl_lighting.mode = "PHYSICAL"
    if kind == "SUN":
        light.energy, light.angle = 3.0, 0.0
        obj.rotation_euler = (math.radians(-40), math.radians(25), 0.0)
    else:
        light.energy, light.shadow_soft_size = 900.0, 0.0
        if hasattr(light, "use_soft_falloff"):
            light.use_soft_falloff = False
        obj.location = (2.0, -3.0, 2.5)
    if kind == "SPOT":
        light.spot_size, light.spot_blend = math.radians(35), 0.0
        obj.rotation_euler = (math.radians(50), 0.0, math.radians(33.7))
    return scene


@pytest.mark.parametrize("kind", ["POINT", "SPOT", "SUN"])
def test_gl_look_equals_cycles_for_lambert_and_physical_lights(gl, kind):
    scene = _scene(kind)
    exact_render.set_up_exact_cycles(scene, 80, 60)
    physically_based = exact_render.render(scene)
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    gl_look = exact_render.render(scene)
    covered = physically_based.covered & gl_look.covered
    assert covered.sum() > 1000
    reference = physically_based.color[covered]
    lit = reference.max(axis=1) > 1e-3
    assert lit.sum() > 300  # the light really reaches the sphere
    if kind == "SPOT":
        assert (~lit).sum() > 100  # and the cone really cuts it off
    error = np.abs(gl_look.color[covered] - reference)
    relative = error / np.maximum(reference, 1e-2)
    worst = np.unravel_index(relative.argmax(), relative.shape)[0]
    assert relative.max() <= RELATIVE, (reference[worst], gl_look.color[covered][worst])


def test_physical_light_follows_exposure_where_blender_has_it(gl):
    scene = _scene("POINT")
    light = bpy.data.lights["Light"]
    if not hasattr(light, "exposure"):
        pytest.skip("this Blender has no light exposure")
    light.exposure = 1.5
    exact_render.set_up_exact_cycles(scene, 48, 36)
    physically_based = exact_render.render(scene)
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    gl_look = exact_render.render(scene)
    covered = physically_based.covered & gl_look.covered
    reference = physically_based.color[covered]
    assert reference.max() > 0.1
    relative = np.abs(gl_look.color[covered] - reference) / np.maximum(reference, 1e-2)
    assert relative.max() <= RELATIVE
