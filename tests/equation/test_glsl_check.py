"""glslang (tests/support/glsl_check.py) passes a correct GLSL ES shader and names the error
in a broken one: the judge of the generated GLSL ES text. No bpy."""

from __future__ import annotations

import pytest

FRAGMENT = """#version 100
precision mediump float;
uniform vec3 u_material_diffuse;
varying vec3 v_normal;
void main() {
    gl_FragColor = vec4(u_material_diffuse * max(normalize(v_normal).z, 0.0), 1.0);
}
"""
VERTEX = """#version 100
attribute vec3 position;
attribute vec3 normal;
uniform mat4 modelViewMatrix;
uniform mat4 projectionMatrix;
uniform mat3 normalMatrix;
varying vec3 v_normal;
void main() {
    v_normal = normalMatrix * normal;
    gl_Position = projectionMatrix * modelViewMatrix * vec4(position, 1.0);
}
"""


def test_a_correct_shader_passes(glslang):
    assert glslang.errors(FRAGMENT, "frag") == []
    assert glslang.errors(VERTEX, "vert") == []


def test_a_broken_shader_fails_with_its_message(glslang):
    undeclared = FRAGMENT.replace("v_normal).z", "v_norml).z")
    assert glslang.errors(undeclared, "frag") == ["ERROR: 0:6: 'v_norml' : undeclared identifier"]


def test_es_rules_hold(glslang):
    """GLSL ES 1.00 wants a default float precision in a fragment shader; desktop 1.20 not."""
    imprecise = FRAGMENT.replace("precision mediump float;\n", "")
    found = glslang.errors(imprecise, "frag")
    assert found and "type requires declaration of default precision qualifier" in found[0]
    assert glslang.errors(imprecise.replace("#version 100", "#version 120"), "frag") == []


def test_a_stage_it_does_not_know_is_an_error(glslang):
    with pytest.raises(ValueError, match="stage must be one of"):
        glslang.errors(FRAGMENT, "fragment")
