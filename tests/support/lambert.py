"""Scenes where the GL look equals Cycles by construction, so Cycles can judge it.

A Lambert material (a Diffuse BSDF of albedo ρ with GL diffuse ρ, no ambient, no specular,
no global ambient, clamp off) under 'PHYSICAL' lights of zero size (spot blend 0, sun angle
0), direct light only: a point light of power P gives ρ·P·cosθ/(4π²d²) in both. Whatever
decides whether a light reaches a surface (collections, view layers, instances, animation)
can then be checked by rendering the same scene with Cycles' own materials and with the GL
look, pixel by pixel.
"""

from __future__ import annotations

import math

import bpy
import exact_render
import numpy as np

RELATIVE = 1e-4


def material(name: str, albedo: tuple[float, float, float]) -> bpy.types.Material:
    """A Diffuse BSDF material whose GL values give the same image."""
    result = bpy.data.materials.new(name)
    if bpy.app.version < (5, 0, 0):
        result.use_nodes = True
    tree = result.node_tree
    tree.nodes.clear()
    bsdf = tree.nodes.new("ShaderNodeBsdfDiffuse")
    bsdf.inputs["Color"].default_value = (*albedo, 1.0)
    bsdf.inputs["Roughness"].default_value = 0.0
    output = tree.nodes.new("ShaderNodeOutputMaterial")
    tree.links.new(bsdf.outputs[0], output.inputs["Surface"])
    result.gl_lighting.diffuse = albedo
    result.gl_lighting.ambient = (0.0, 0.0, 0.0)
    return result


def light(kind: str, name: str = "Light", collection: bpy.types.Collection | None = None,
          location=(0.0, 0.0, 0.0), rotation=(0.0, 0.0, 0.0),
          energy: float | None = None) -> bpy.types.Object:
    """A 'PHYSICAL' light of zero size, linked to ``collection`` (the scene's by default)."""
    data = bpy.data.lights.new(name, kind)
    data.color = (1.0, 0.9, 0.7)
    data.gl_lighting.mode = "PHYSICAL"
    if kind == "SUN":
        data.energy, data.angle = 3.0 if energy is None else energy, 0.0
    else:
        data.energy, data.shadow_soft_size = 900.0 if energy is None else energy, 0.0
        if hasattr(data, "use_soft_falloff"):
            data.use_soft_falloff = False
    if kind == "SPOT":
        data.spot_size, data.spot_blend = math.radians(35), 0.0
    obj = bpy.data.objects.new(name, data)
    (collection or bpy.context.scene.collection).objects.link(obj)
    obj.location, obj.rotation_euler = location, rotation
    return obj


_CAMERA_TILT = (math.radians(83), 0.0, 0.0)


def camera(location=(0.0, -6.0, 0.8), rotation=_CAMERA_TILT) -> bpy.types.Object:
    scene = bpy.context.scene
    obj = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    scene.collection.objects.link(obj)
    scene.camera = obj
    obj.location, obj.rotation_euler = location, rotation
    return obj


def gl_scene_settings(scene: bpy.types.Scene) -> None:
    scene.gl_lighting.global_ambient = (0.0, 0.0, 0.0)
    scene.gl_lighting.clamp = False  # Cycles does not clamp


def assert_same_image(gl_look: exact_render.Render, cycles: exact_render.Render,
                      min_covered: int = 200) -> None:
    """Every pixel both cover agrees to RELATIVE (of the value, or of 0.01 near black)."""
    covered = gl_look.covered & cycles.covered
    assert covered.sum() >= min_covered
    reference = cycles.color[covered]
    got = gl_look.color[covered]
    relative = np.abs(got - reference) / np.maximum(reference, 1e-2)
    worst = np.unravel_index(relative.argmax(), relative.shape)[0]
    assert relative.max() <= RELATIVE, (
        f"{int((relative.max(axis=1) > RELATIVE).sum())} of {int(covered.sum())} pixels "
        f"differ; worst: Cycles {reference[worst]}, GL look {got[worst]}")


def lit_fraction(image: exact_render.Render) -> float:
    """Share of the covered pixels that some light reaches."""
    return float((image.color[image.covered].max(axis=1) > 1e-3).mean())
