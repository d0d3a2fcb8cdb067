"""The shaders hold only what the material uses: the code backend prints the pruned graph, so
a term the features rule out has no uniform, no helper and no statement in any target."""

from __future__ import annotations

import re

import pytest
from load_model import node_groups

node_groups()
from node_groups.equation import model, shader_code  # noqa: E402


def _uniforms(text: str) -> set[str]:
    return set(re.findall(r"uniform \w+ (u_\w+)", text))


@pytest.mark.parametrize("target", shader_code.TARGETS)
def test_what_the_material_does_not_use_is_not_in_the_shader(target):
    sun = model.LightFeatures("SUN", ambient=False, specular=True)
    lambert = model.MaterialFeatures(ambient=False, diffuse=True, specular=False)
    scene = model.SceneFeatures(lights=(sun,), global_ambient=False)
    files = shader_code.shader(target, scene, lambert, per_pixel=True).files
    text = "\n".join(files.values())
    assert _uniforms(text) == {"u_material_diffuse", "u_light0_diffuse", "u_light0_position"}
    assert "safe_power" not in text and "safe_normalize" not in text  # no highlight, no h

    shiny = model.MaterialFeatures(ambient=True, diffuse=True, specular=True, shininess=True,
                                   emission=True)
    spot = model.LightFeatures("SPOT", ambient=True, attenuation=(True, False, True),
                               cone=True, spot_exponent=True)
    full = model.SceneFeatures(lights=(spot,), local_viewer=True)
    text = "\n".join(shader_code.shader(target, full, shiny, per_pixel=True).files.values())
    assert _uniforms(text) == {
        "u_light_model_ambient", "u_material_ambient", "u_material_diffuse",
        "u_material_emission", "u_material_specular", "u_material_shininess",
        "u_light0_ambient", "u_light0_diffuse", "u_light0_specular", "u_light0_position",
        "u_light0_constant_attenuation", "u_light0_quadratic_attenuation",
        "u_light0_spot_direction", "u_light0_spot_cutoff", "u_light0_spot_exponent"}
    assert "safe_power" in text and "u_light0_linear_attenuation" not in text


def test_a_constant_colour_prints_without_lights():
    scene = model.SceneFeatures(lights=(), global_ambient=False)
    emissive = model.MaterialFeatures(emission=True, ambient=False, diffuse=False)
    files = shader_code.shader("GLSL", scene, emissive, per_pixel=False).files
    assert _uniforms(files[".vert"]) == {"u_material_emission"}
    assert "clamp(u_material_emission, 0.0, 1.0)" in files[".vert"]
    with pytest.raises(ValueError, match="unknown shader target 'HLSL'"):
        shader_code.shader("HLSL", scene, emissive, per_pixel=False)
