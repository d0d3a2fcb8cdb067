"""The teaching scene (``sample_scenes/terms.py``): every sphere of both rows equals the
float64 reference of its own material under its own row's lights and specular model — the
Blinn row from the scene itself, the Phong row from its background set — and each column
shows only its term."""

from __future__ import annotations

import bpy
import exact_render
import gl_reference as ref
import numpy as np
import pytest
from scenes import _jump_edges

from sample_scenes import SCENES, terms  # noqa: E402

pytestmark = pytest.mark.blender


def _gl_light(obj: bpy.types.Object) -> dict:
    """The reference light from the GL values the scene script set (read back as set)."""
    gl = obj.data.gl_lighting
    matrix = obj.matrix_world
    values = dict(position=tuple(matrix.translation), axis=tuple(matrix.col[2][:3]),
                  ambient=tuple(gl.ambient), diffuse=tuple(gl.diffuse),
                  specular=tuple(gl.specular))
    if obj.data.type != "SUN":
        values.update(constant=gl.constant_attenuation, linear=gl.linear_attenuation,
                      quadratic=gl.quadratic_attenuation)
    return ref.light(obj.data.type, **values)


def _gl_material(material: bpy.types.Material) -> dict:
    gl = material.gl_lighting
    return ref.material(emission=tuple(gl.emission), ambient=tuple(gl.ambient),
                        diffuse=tuple(gl.diffuse), specular=tuple(gl.specular),
                        shininess=gl.shininess)


def test_both_rows_equal_the_reference(gl):
    scene = bpy.context.scene
    SCENES["terms"](scene)
    exact_render.set_up_exact_cycles(scene, 96, 40)
    render = exact_render.render(scene)
    phong = scene.background_set
    assert phong is not None and phong.gl_lighting.specular_model == "PHONG"
    assert scene.gl_lighting.specular_model == "BLINN"

    covered = render.covered.reshape(-1)
    positions = render.position.reshape(-1, 3)
    normals = render.normal.reshape(-1, 3)
    colors = render.color.reshape(-1, 3)
    camera = scene.camera.matrix_world
    eye, view_axis = np.array(camera.translation), np.array(camera.col[2][:3])
    checked = 0
    for row in (scene, phong):
        settings = row.gl_lighting
        model = ref.scene(global_ambient=tuple(settings.global_ambient),
                          specular_model=settings.specular_model, local_viewer=False)
        lights = [_gl_light(o) for o in row.objects if o.type == "LIGHT"]
        assert len(lights) == 2
        for column in terms.COLUMNS:
            obj = next(o for o in row.objects if o.name.startswith(column)
                       and o.type == "MESH")
            center = np.array(obj.matrix_world.translation)
            mask = covered & (np.abs(np.linalg.norm(positions - center, axis=1) - 1.0) < 0.01)
            assert mask.sum() > 40, obj.name
            p, n = positions[mask], normals[mask]
            material = _gl_material(obj.active_material)
            expected = ref.shade(p, n, np.zeros(len(p), bool), eye=eye, view_axis=view_axis,
                                 lights=lights, material=material, scene=model)
            edge = _jump_edges(p, n, np.zeros(len(p), bool), lights, material, model)
            error = np.abs(colors[mask] - expected).max(axis=1)[~edge]
            assert error.max() < 1e-5, (obj.name, error.max())
            spread = expected.max(axis=0) - expected.min(axis=0)
            if column in ("emission", "ambient"):
                assert spread.max() < 0.05, obj.name  # flat-ish: no n·l in these terms
            else:
                assert spread.max() > 0.3, obj.name
            checked += int(mask.sum())
    assert checked > 500
