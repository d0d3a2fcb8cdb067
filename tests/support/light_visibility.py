"""A scene with a probe object and a light, and the judge of whether the light lights the
probe."""

from __future__ import annotations

import math

import bpy
import exact_render
import lambert
import numpy as np


def _scene() -> tuple[bpy.types.Scene, bpy.types.Object]:
    """A triangle facing the camera (one face: Cycles' shadow rays leave some points on an
    inner edge dark), lit by a sun that always counts and by 'Probe', a point light in the
    scene's collection (the cases move it)."""
    scene = bpy.context.scene
    lambert.camera(location=(0.0, -6.0, 0.0), rotation=(math.radians(90), 0.0, 0.0))
    mesh = bpy.data.meshes.new("Triangle")
    mesh.from_pydata([(-3, 0, -2), (3, 0, -2), (0, 0, 2.5)], [], [(0, 1, 2)])
    mesh.materials.append(lambert.material("Lambert", (0.7, 0.45, 0.2)))
    scene.collection.objects.link(bpy.data.objects.new("Triangle", mesh))
    lambert.light("SUN", "Key", rotation=(math.radians(70), 0.0, 0.0), energy=0.5)
    probe = lambert.light("POINT", "Probe", location=(1.0, -2.0, 0.5), energy=300.0)
    lambert.gl_scene_settings(scene)
    exact_render.set_up_exact_cycles(scene, 32, 24)
    return scene, probe


def _judge(scene, probe, expected_lit: bool, render=exact_render.render) -> None:
    """Cycles with and without the probe, then the GL look: equal to Cycles with it."""
    cycles = render(scene)
    energy, probe.data.energy = probe.data.energy, 0.0
    without = render(scene)
    probe.data.energy = energy
    differs = np.abs(cycles.color - without.color).max() > 1e-3
    assert differs == expected_lit, "the case is not what it says for Cycles"
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    lambert.assert_same_image(render(scene), cycles)
