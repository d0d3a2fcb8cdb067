"""The GLSL ES export pasted into three.js: the object exported by Blender's glTF exporter,
each material replaced by a ShaderMaterial of the exported shader and its .json uniforms,
rendered by three.js in headless Chromium (tests/support/threejs.py), shows what Cycles
renders of the look, per vertex and per pixel.

three.js writes a ShaderMaterial's gl_FragColor to the canvas as it is (no colour space
conversion, no tone mapping), so a pixel is GL's value in bytes; Cycles' exact render
(tests/support/exact_render.py) gives the look's value, its ray anywhere in the pixel, so
each pixel may differ by how much the colour changes to its neighbours, plus a byte's
rounding (measured: median 0.0015 per vertex, 0.0022 per pixel; 95th percentile 0.0021 and
0.0089)."""

from __future__ import annotations

import json
import math

import bmesh
import bpy
import code_scenes
import exact_render
import numpy as np
import pytest
from glb import export

WIDTH, HEIGHT = 160, 120
JUMP = 0.1  # a change to a neighbouring pixel above this is an edge in the colour


def _gltf(v) -> list[float]:
    """Blender's +Z up to glTF's +Y up."""
    return [float(v[0]), float(v[2]), -float(v[1])]


def _camera(camera: bpy.types.Object) -> dict:
    """The camera as the viewer takes it (glTF space; Blender's horizontal fit)."""
    matrix = camera.matrix_world
    position = matrix.translation
    forward = -matrix.col[2].xyz
    yfov = 2.0 * math.atan(math.tan(camera.data.angle * 0.5) * HEIGHT / WIDTH)
    return {"position": _gltf(position), "target": _gltf(position + forward),
            "up": _gltf(matrix.col[1].xyz), "yfov": math.degrees(yfov),
            "near": camera.data.clip_start, "far": camera.data.clip_end}


def _shaders(gl, scene, materials) -> dict:
    files = gl.addon.code.generate(scene, "GLSL_ES").files
    return {m.name: {"name": m.name, "vertex": files[f"_{m.name}.vert"],
                     "fragment": files[f"_{m.name}.frag"],
                     "uniforms": json.loads(files[f"_{m.name}.json"])["uniforms"]}
            for m in materials}


def _errors(shown: np.ndarray, look: exact_render.Render) -> tuple[np.ndarray, np.ndarray]:
    """Per interior pixel: |three.js − Cycles| and what the sampling position may explain
    (the largest change to a neighbouring pixel, plus half a byte)."""
    color = look.color
    covered = look.covered
    inner = covered.copy()
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            inner[1:-1, 1:-1] &= covered[1 + dy:HEIGHT - 1 + dy, 1 + dx:WIDTH - 1 + dx]
    inner[[0, -1], :] = inner[:, [0, -1]] = False
    slack = np.zeros(color.shape[:2])
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            shifted = np.roll(np.roll(color, dy, axis=0), dx, axis=1)
            slack = np.maximum(slack, np.abs(shifted - color).max(axis=2))
    three = shown[::-1, :, :3].astype(np.float64) / 255.0  # row 0 the top, as the EXR
    error = np.abs(three - np.clip(color, 0.0, 1.0)).max(axis=2)
    return error[inner], slack[inner] + 0.5 / 255.0 + 1e-6


@pytest.mark.parametrize("shading", ["GOURAUD", "PHONG"])
def test_three_js_shows_the_shader_as_cycles_renders_the_look(gl, threejs, tmp_path, shading):
    built = code_scenes.build(shading)
    mesh = built["object"].data
    triangles = bmesh.new()  # the same triangles in both renderers: Gouraud's colours
    triangles.from_mesh(mesh)  # interpolate along whichever diagonal splits a quad
    bmesh.ops.triangulate(triangles, faces=triangles.faces[:])
    triangles.to_mesh(mesh)
    triangles.free()
    scene = built["scene"]
    exact_render.set_up_exact_cycles(scene, WIDTH, HEIGHT)
    look = exact_render.render(scene, tmp_path / "look.exr")
    assert look.covered.sum() > 1000
    export(tmp_path / "ball.glb")
    camera = _camera(built["camera"])
    shaders = _shaders(gl, scene, built["materials"])

    shown = threejs.render(tmp_path / "ball.glb", WIDTH, HEIGHT, camera, shaders)
    error, slack = _errors(shown, look)
    assert len(error) > 2000
    # Where the colour jumps (a material's edge, the spot's cone), a ray on the other side
    # of it is all the difference: those pixels are left to the percentiles below.
    smooth = slack < JUMP
    assert smooth.mean() > 0.7  # the two materials alternate face by face
    off = error[smooth] > slack[smooth]
    assert not off.any(), f"{off.sum()} pixels off, worst {error[smooth].max():.4f}"
    assert np.median(error) <= 1.0 / 255.0 and np.percentile(error, 95) <= 3.0 / 255.0

    # the control: the lights' positions in world space instead of eye space
    for shader in shaders.values():
        for name, value in shader["uniforms"].items():
            if name.endswith("_position"):
                shader["uniforms"][name] = [value[0], -value[2], value[1], value[3]]
    wrong, slack = _errors(threejs.render(tmp_path / "ball.glb", WIDTH, HEIGHT, camera,
                                          shaders), look)
    assert np.mean(wrong > slack) > 0.3, np.mean(wrong > slack)
