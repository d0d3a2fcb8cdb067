"""The look as code, judged by Mesa's llvmpipe (tests/support/mesa.py) and glslang:

- the GL_CALLS export, parsed and executed as GL calls by Mesa's fixed-function pipeline,
  lights the object's face corners as the look's Gouraud modifier does (1e-5);
- the generated GLSL 1.20, compiled and run by Mesa over the same corners with the uniforms
  of its .json, equals Mesa's fixed-function lighting of the same state (1e-5), per vertex
  and per pixel, and the float64 reference where GL has no counterpart (Phong r·v, no
  clamp, local viewer);
- the GLSL ES (three.js ShaderMaterial) text passes glslangValidator with what three.js
  declares before it, the Godot shader Godot 4's own compiler (tests/support/godot.py)."""

from __future__ import annotations

import json

import bpy
import code_scenes
import gl_reference as ref
import numpy as np
import pytest


def close(got: np.ndarray, expected: np.ndarray, tolerance: float = 1e-5) -> None:
    """Within ``tolerance``, relative where the expected value is above 1."""
    error = np.abs(got - expected) / np.maximum(1.0, np.abs(expected))
    assert error.max() <= tolerance, f"off by {error.max():.3g} (relative above 1)"


def _eye_corners(built: dict) -> tuple[dict, np.ndarray, np.ndarray, np.ndarray]:
    obj = built["object"]
    corners = code_scenes.corners(obj)
    modelview = code_scenes.world_to_eye(built["camera"]) @ np.array(obj.matrix_world)
    points, normals = code_scenes.to_eye(modelview, corners["points"], corners["normals"])
    return corners, modelview, points, normals


def _states_by_material(gl, text: str, materials: list) -> dict[int, dict]:
    """Mesa's state for each material slot: the calls up to the block of the next material,
    as a GL program calls them before drawing that material's faces."""
    parse = gl.node_groups.equation.gl_calls_parser.parse
    marker = "/* before drawing what uses"
    pieces = text.split(marker)
    states = {}
    for index, _ in enumerate(materials):
        prefix = marker.join(pieces[:index + 1])
        states[index] = code_scenes.mesa_state(parse(prefix))
    return states


def test_gl_calls_light_the_corners_as_the_look_does(gl, mesa):
    built = code_scenes.build("GOURAUD")
    corners, _, points, normals = _eye_corners(built)
    text = gl.addon.code.generate(built["scene"], "GL_CALLS").files[".c"]
    states = _states_by_material(gl, text, built["materials"])
    for index, state in states.items():
        chosen = corners["material"] == index
        lit = mesa.light_vertices(state, points[chosen], normals[chosen])["primary"][:, :3]
        assert lit.std() > 0.05, "a lit sphere varies"
        close(lit, corners["color"][chosen])


def _program(files: dict[str, str], material: str) -> tuple[str, str, dict]:
    suffix = f"_{material}"
    return (files[suffix + ".vert"], files[suffix + ".frag"],
            json.loads(files[suffix + ".json"])["uniforms"])


@pytest.mark.parametrize("shading", ["GOURAUD", "PHONG"])
def test_glsl_equals_mesa_fixed_function(gl, mesa, shading):
    built = code_scenes.build(shading)
    corners, modelview, points, normals = _eye_corners(built)
    code = gl.addon.code
    calls = code.generate(built["scene"], "GL_CALLS").files[".c"]
    states = _states_by_material(gl, calls, built["materials"])
    files = code.generate(built["scene"], "GLSL").files
    for index, material in enumerate(built["materials"]):
        vertex, fragment, uniforms = _program(files, material.name)
        assert ("varying vec3 v_normal" in vertex) == (shading == "PHONG")
        chosen = corners["material"] == index
        count = int(chosen.sum())
        got = mesa.run_glsl(vertex, fragment, count, uniforms=uniforms, modelview=modelview,
                            attributes={"gl_Vertex": corners["points"][chosen],
                                        "gl_Normal": corners["normals"][chosen]})
        fixed = mesa.light_vertices(states[index], points[chosen], normals[chosen])
        close(got[:, :3], fixed["primary"][:, :3])


def test_glsl_equals_the_reference_where_gl_has_no_counterpart(gl, mesa):
    """Phong's r·v, no clamp, a local viewer, two-sided: the reference in world space."""
    built = code_scenes.build("PHONG", specular_model="PHONG", clamp=False, local_viewer=True,
                              two_sided=True)
    for light in built["lights"]:
        light.data.gl_lighting.diffuse = (2.5, 2.0, 1.5)  # above 1 where nothing clamps
    bpy.ops.gl_lighting.apply()
    corners, modelview, _, _ = _eye_corners(built)
    camera = built["camera"].matrix_world
    obj = np.array(built["object"].matrix_world)
    world_points = corners["points"] @ obj[:3, :3].T + obj[:3, 3]
    world_normals = corners["normals"] @ np.linalg.inv(obj[:3, :3])
    scene_reference = ref.scene(specular_model="PHONG", clamp=False, local_viewer=True,
                                two_sided=True, global_ambient=(0.15, 0.12, 0.1))
    files = gl.addon.code.generate(built["scene"], "GLSL").files
    peak = 0.0
    for index, material in enumerate(built["materials"]):
        vertex, fragment, uniforms = _program(files, material.name)
        chosen = corners["material"] == index
        got = mesa.run_glsl(vertex, fragment, int(chosen.sum()), uniforms=uniforms,
                            modelview=modelview,
                            attributes={"gl_Vertex": corners["points"][chosen],
                                        "gl_Normal": corners["normals"][chosen]})
        expected = ref.shade(world_points[chosen], world_normals[chosen],
                             np.zeros(int(chosen.sum()), dtype=bool),
                             eye=np.array(camera.translation),
                             view_axis=np.array(camera.col[2][:3]),
                             lights=code_scenes.reference_lights(built["lights"]),
                             material=code_scenes.reference_material(material),
                             scene=scene_reference)
        close(got[:, :3], expected)
        peak = max(peak, float(expected.max()))
    assert peak > 1.0, "the scene must reach above 1 for the unclamped case to count"


# What three.js's ShaderMaterial declares before the text (WebGLProgram's prefixes).
THREE_VERTEX_PREFIX = """#version 100
precision highp float;
uniform mat4 modelViewMatrix;
uniform mat4 projectionMatrix;
uniform mat3 normalMatrix;
attribute vec3 position;
attribute vec3 normal;
"""
THREE_FRAGMENT_PREFIX = "#version 100\nprecision highp float;\n"


@pytest.mark.parametrize("shading", ["GOURAUD", "PHONG"])
@pytest.mark.parametrize("two_sided", [False, True])
def test_glsl_es_and_glsl_pass_glslang(gl, glslang, shading, two_sided):
    built = code_scenes.build(shading, two_sided=two_sided, local_viewer=two_sided)
    for target in ("GLSL_ES", "GLSL"):
        files = gl.addon.code.generate(built["scene"], target).files
        shaders = {name: text for name, text in files.items() if name.endswith(("vert",
                                                                                 "frag"))}
        assert len(shaders) == 4  # two materials, two stages
        for name, text in shaders.items():
            stage = name.rsplit(".", 1)[1]
            if target == "GLSL_ES":
                text = (THREE_VERTEX_PREFIX if stage == "vert" else THREE_FRAGMENT_PREFIX) + text
            assert glslang.errors(text, stage) == [], f"{target}{name}:\n{text}"


def test_glslang_refuses_the_es_text_without_what_three_js_declares(gl, glslang):
    """The control: the prefix is what makes the text valid ES."""
    built = code_scenes.build("PHONG")
    files = gl.addon.code.generate(built["scene"], "GLSL_ES").files
    assert any("undeclared identifier" in e
               for e in glslang.errors("#version 100\n" + files["_Jade.vert"], "vert"))


def test_godot_compiles_every_variant_and_refuses_a_broken_one(gl, godot):
    """Godot 4.6's own compiler (tests/support/godot.py) on the export of a scene lit per
    pixel and per vertex, one- and two-sided, flat, local viewer; a shader reading an
    undeclared uniform is the control that the judge can fail."""
    built = code_scenes.build("PHONG")
    settings = built["scene"].gl_lighting
    shaders = []
    for shading, two_sided in (("PHONG", False), ("PHONG", True), ("GOURAUD", False),
                               ("GOURAUD", True), ("FLAT", True)):
        settings.shading, settings.two_sided, settings.local_viewer = shading, two_sided, \
            two_sided
        files = gl.addon.code.generate(built["scene"], "GODOT").files
        shaders += [text for name, text in sorted(files.items()) if name.endswith(".gdshader")]
    assert len(shaders) == 10 and "varying flat vec3 v_color;" in shaders[-1]
    broken = shaders[0].replace("u_material_diffuse *", "u_material_difuse *", 1)
    assert broken != shaders[0]
    *errors, refused = godot.compile_shaders([*shaders, broken])
    assert errors == [[]] * len(shaders)
    assert any("u_material_difuse" in line for line in refused), refused


def test_godot_shader_holds_the_current_values(gl):
    built = code_scenes.build("GOURAUD")
    godot_files = gl.addon.code.generate(built["scene"], "GODOT").files
    for material in built["materials"]:
        text = godot_files[f"_{material.name}.gdshader"]
        values = json.loads(godot_files[f"_{material.name}.json"])["uniforms"]
        assert values["u_material_shininess"] == pytest.approx(material.gl_lighting.shininess)
        for name, value in values.items():
            shown = (f"vec{len(value)}(" + ", ".join(repr(float(v)) for v in value) + ")"
                     if isinstance(value, list) else repr(float(value)))
            assert f" {name} = {shown};" in text, name
