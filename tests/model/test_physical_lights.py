"""'PHYSICAL' lights: the GL look equals Cycles' own physically based render where the two
models agree by construction: a Lambert material (Diffuse BSDF of albedo ρ, GL diffuse ρ,
no ambient, no specular), direct light only, a point light of radius 0, a spot of blend 0,
a sun of angle 0. Then a point light of power P gives radiance ρ·P·cosθ/(4π²d²), GL's
diffuse term with attenuation (0, 0, 1) and L_d = P/(4π²)."""

from __future__ import annotations

import math

import bpy
import exact_render
import lambert
import numpy as np
import pytest
from pass_reference import stored_and_reference
from scenes import GLScene


def _scene(kind: str):
    scene = bpy.context.scene
    lambert.camera()
    bpy.ops.mesh.primitive_uv_sphere_add(segments=64, ring_count=32, radius=1.3)
    sphere = bpy.context.active_object
    bpy.ops.object.shade_smooth()
    sphere.scale = (1.3, 1.0, 0.8)
    sphere.data.materials.append(lambert.material("Lambert", (0.7, 0.45, 0.2)))
    lambert.gl_scene_settings(scene)
    if kind == "SUN":
        lambert.light(kind, rotation=(math.radians(-40), math.radians(25), 0.0))
    elif kind == "POINT":
        lambert.light(kind, location=(2.0, -3.0, 2.5))
    else:
        lambert.light(kind, location=(2.0, -3.0, 2.5),
                      rotation=(math.radians(50), 0.0, math.radians(33.7)))
    return scene


@pytest.mark.parametrize("kind", ["POINT", "SPOT", "SUN"])
def test_gl_look_equals_cycles_for_lambert_and_physical_lights(gl, kind):
    scene = _scene(kind)
    exact_render.set_up_exact_cycles(scene, 80, 60)
    physically_based = exact_render.render(scene)
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    gl_look = exact_render.render(scene)
    lit = lambert.lit_fraction(physically_based) * physically_based.covered.sum()
    assert lit > 300  # the light really reaches the sphere
    if kind == "SPOT":
        assert physically_based.covered.sum() - lit > 100  # and the cone really cuts it off
    lambert.assert_same_image(gl_look, physically_based, min_covered=1000)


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
    assert physically_based.color.max() > 0.1
    lambert.assert_same_image(gl_look, physically_based)


def test_negative_power_subtracts_per_vertex_as_the_reference_says(gl):
    """Per vertex too (where Cycles is no judge, the corners are interpolated): a Physical
    point light of negative power gives every corner the reference's colour with the
    light's GL colour colour·P/(4π²) < 0, beside a positive one."""
    gls = GLScene(16, 12)
    gls.camera((0.0, -6.0, 0.0))
    gls.set_scene(global_ambient=(0.1, 0.1, 0.1), clamp=False)
    gls.scene.gl_lighting.shading = "GOURAUD"
    material = gls.material("Mat", diffuse=(0.7, 0.5, 0.3), specular=(0.3, 0.3, 0.3),
                            shininess=10.0)
    ball = gls.sphere("Ball", material, radius=1.0, segments=24, rings=12)
    gls.physical_light("POINT", (2.0, -3.0, 1.0), color=(1.0, 0.9, 0.8), power=400.0)
    gls.physical_light("POINT", (-2.0, -3.0, 0.5), color=(0.6, 0.8, 1.0), power=-250.0)
    gls.apply()
    stored, expected = stored_and_reference(gls, ball.obj, "Mat", "GOURAUD")
    assert expected.min() < -0.05  # the negative light wins somewhere
    assert np.abs(stored - expected).max() < 1e-5
