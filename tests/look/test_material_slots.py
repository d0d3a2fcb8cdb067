"""Every material slot of an object is lit in every shading mode.

On flat faces under a sun with a diffuse-only Lambert material, GL's colour is constant over
each face, so Flat, Gouraud and Phong shading must all give Cycles' own render of the scene
(the GL look equals Cycles there by construction, tests/support/lambert.py)."""

from __future__ import annotations

import math

import bpy
import exact_render
import lambert
import numpy as np
import pytest

ALBEDOS = [(0.8, 0.2, 0.1), (0.1, 0.7, 0.2), (0.2, 0.3, 0.9), (0.9, 0.8, 0.1)]


def _strip(slots: int) -> bpy.types.Object:
    """A row of ``slots`` flat quads facing the camera, quad k in material slot k."""
    vertices = [(x - slots / 2, 0.0, z) for x in range(slots + 1) for z in (-0.5, 0.5)]
    faces = [(2 * k, 2 * k + 2, 2 * k + 3, 2 * k + 1) for k in range(slots)]
    mesh = bpy.data.meshes.new("Strip")
    mesh.from_pydata(vertices, [], faces)
    obj = bpy.data.objects.new("Strip", mesh)
    bpy.context.scene.collection.objects.link(obj)
    for k in range(slots):
        mesh.materials.append(lambert.material(f"Slot {k}", ALBEDOS[k]))
        mesh.polygons[k].material_index = k
    return obj


@pytest.mark.parametrize("slots", [3, 4])
@pytest.mark.parametrize("shading", ["FLAT", "GOURAUD", "PHONG"])
def test_every_slot_equals_cycles(gl, slots, shading):
    scene = bpy.context.scene
    lambert.camera(location=(0.0, -6.0, 0.0), rotation=(math.radians(90), 0.0, 0.0))
    _strip(slots)
    sun = lambert.light("SUN", rotation=(math.radians(60), 0.0, math.radians(20)))
    lambert.gl_scene_settings(scene)
    exact_render.set_up_exact_cycles(scene, 64, 16)
    cycles = exact_render.render(scene)
    scene.gl_lighting.shading = shading
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    gl_look = exact_render.render(scene)
    # each slot's own colour is in the picture (the last slot too), then every pixel agrees
    colours = cycles.color[cycles.covered]
    hues = colours / np.maximum(colours.max(axis=1, keepdims=True), 1e-9)
    for albedo in ALBEDOS[:slots]:
        hue = np.multiply(albedo, sun.data.color)
        assert np.any(np.all(np.abs(hues - hue / hue.max()) < 1e-3, axis=1)), albedo
    lambert.assert_same_image(gl_look, cycles, min_covered=400)
