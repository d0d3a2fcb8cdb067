"""Three Lambert spheres under one 'PHYSICAL' light: the case where the GL look and Cycles
agree by construction (GL diffuse only, no ambient, no specular, no global ambient, clamp
off; a spot of blend 0 and radius 0 without soft falloff; a black world).

``gl_lighting.compare`` with ``max_bounces=0`` shows it: the GL look equals Cycles' direct
light to 1e-4 relative at every covered pixel. One light, because Cycles picks one light per
sample, which would be noise. ``build(scene, kind='POINT' | 'SPOT' | 'SUN')`` chooses it;
the spot's cone cuts across the outer spheres. The spheres stand side by side with the light
in front, so no shadow (which GL does not have) falls where the camera looks.
"""

from __future__ import annotations

import math

import bpy

from . import common

ALBEDOS = ((0.8, 0.8, 0.8), (0.7, 0.45, 0.2), (0.25, 0.5, 0.75))
SPACING = 2.7
LIGHT_AT = (0.6, -5.0, 4.0)
POWER = 1300.0  # W: about 0.5 at the nearest point of the middle sphere
SUN_STRENGTH = 2.0
SPOT_CUTOFF = 22.0  # degrees (GL's half angle): the cone edge crosses the outer spheres


def build(scene: bpy.types.Scene, kind: str = "SPOT") -> None:
    common.dark_world(scene, (0.0, 0.0, 0.0))
    gl = scene.gl_lighting
    gl.global_ambient = (0.0, 0.0, 0.0)
    gl.clamp = False  # Cycles does not clamp
    gl.local_viewer = False

    for index, albedo in enumerate(ALBEDOS):
        name = f"Lambert {index + 1}"
        material = common.gl_material(name, ambient=(0.0, 0.0, 0.0), diffuse=albedo,
                                      specular=(0.0, 0.0, 0.0), shininess=0.0)
        mesh = common.uv_sphere_mesh(name, 1.0, segments=48, rings=24)
        obj = common.mesh_object(scene, name, mesh, material,
                                 location=((index - 1) * SPACING, 0.0, 0.0))
        if index == 1:
            obj.scale = (1.15, 1.0, 0.85)  # a non-uniform scale: normals must follow

    common.camera(scene, (0.0, -9.0, 1.0), (0.0, 0.0, 0.0), lens=40.0)

    data = bpy.data.lights.new("Light", kind)
    data.color = (1.0, 0.92, 0.8)
    data.gl_lighting.mode = "PHYSICAL"
    if kind == "SUN":
        data.energy, data.angle = SUN_STRENGTH, 0.0
    else:
        data.energy, data.shadow_soft_size = POWER, 0.0
        if hasattr(data, "use_soft_falloff"):
            data.use_soft_falloff = False
    if kind == "SPOT":
        data.spot_size, data.spot_blend = math.radians(2.0 * SPOT_CUTOFF), 0.0
    obj = common.link(scene, bpy.data.objects.new("Light", data))
    obj.location = LIGHT_AT
    common.look_at(obj, (0.0, 0.0, 0.0))
    obj.visible_camera = False
    common.apply_gl_look(scene)
