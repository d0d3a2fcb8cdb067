"""Mesa's llvmpipe (tests/support/mesa.py) against the float64 reference and the spec.

The lighting of random points and states through Mesa's feedback equals
tests/support/gl_reference.py: two independent readings of the spec (GL 1.5 2.14.1) that
agree prove the harness and the reference at once. Then the facts mesa.py documents, each
measured here: what feedback returns under GL_SEPARATE_SPECULAR_COLOR, which clamps the
float framebuffer leaves out, the texture environments, fog and the GLSL runner, with the
expected values worked out from the spec's formulas. No bpy: Mesa runs in its own process.
"""

from __future__ import annotations

import math

import gl_reference as ref
import numpy as np
import pytest

EYE = np.zeros(3)  # eye space: the eye at the origin looking down -Z
VIEW_AXIS = np.array([0.0, 0.0, 1.0])


def close(gl: np.ndarray, expected: np.ndarray, tolerance: float = 1e-5) -> None:
    """Within `tolerance`, relative where the expected value is above 1."""
    error = np.abs(gl - expected) / np.maximum(1.0, np.abs(expected))
    assert error.max() <= tolerance, f"off by {error.max():.3g} (relative above 1)"


def rgba(rgb: np.ndarray) -> list[float]:
    return [*map(float, rgb), 1.0]


def gl_state(lights: list[dict], material: dict, scene: dict) -> dict:
    """The reference's lights, material and light model as GL state, in eye space."""
    gl_lights = []
    for light in lights:
        axis = ref.normalize(light["axis"])
        entry = {"GL_AMBIENT": rgba(light["ambient"]), "GL_DIFFUSE": rgba(light["diffuse"]),
                 "GL_SPECULAR": rgba(light["specular"])}
        if light["type"] == "SUN":  # w = 0: GL_POSITION is the direction toward the light
            entry["GL_POSITION"] = [*axis, 0.0]
        else:
            entry |= {"GL_POSITION": [*light["position"], 1.0],
                      "GL_CONSTANT_ATTENUATION": light["constant"],
                      "GL_LINEAR_ATTENUATION": light["linear"],
                      "GL_QUADRATIC_ATTENUATION": light["quadratic"]}
        if light["type"] == "SPOT":  # the reference's spot shines down -axis
            entry |= {"GL_SPOT_DIRECTION": list(-axis), "GL_SPOT_CUTOFF": light["spot_cutoff"],
                      "GL_SPOT_EXPONENT": light["spot_exponent"]}
        gl_lights.append(entry)
    return {
        "lights": gl_lights,
        "material": {"GL_AMBIENT": rgba(material["ambient"]),
                     "GL_DIFFUSE": rgba(material["diffuse"]),
                     "GL_SPECULAR": rgba(material["specular"]),
                     "GL_EMISSION": rgba(material["emission"]),
                     "GL_SHININESS": material["shininess"]},
        "light_model": {"GL_LIGHT_MODEL_AMBIENT": rgba(scene["global_ambient"]),
                        "GL_LIGHT_MODEL_LOCAL_VIEWER": scene["local_viewer"],
                        "GL_LIGHT_MODEL_TWO_SIDE": scene["two_sided"]},
        # the reference normalises n; GL does only under GL_NORMALIZE (2.11.3)
        "enable": ["GL_NORMALIZE"],
        "clamp_color": {"GL_CLAMP_VERTEX_COLOR": scene["clamp"]},
    }


def random_case(seed: int) -> tuple[dict, dict, dict, np.ndarray, np.ndarray, np.ndarray]:
    """1-8 lights of every type with attenuation and spots, a material with a highlight, the
    light model's switches, and 64 points in front of the eye, some of them back-facing."""
    rng = np.random.default_rng(seed)
    colour = lambda: rng.uniform(0.0, 1.0, 3)  # noqa: E731
    lights = []
    for _ in range(rng.integers(1, 9)):
        kind = str(rng.choice(ref.LIGHT_TYPES))
        extra = {}
        if kind == "SPOT":
            extra = {"spot_cutoff": rng.uniform(10.0, 90.0), "spot_exponent": rng.uniform(0, 50)}
        lights.append(ref.light(
            kind, position=rng.uniform(-4.0, 4.0, 3) + [0.0, 0.0, -4.0],
            axis=rng.normal(size=3), ambient=0.3 * colour(), diffuse=colour(),
            specular=colour(), constant=rng.uniform(0.5, 2.0), linear=rng.uniform(0.0, 0.5),
            quadratic=rng.uniform(0.0, 0.3), **extra))
    material = ref.material(ambient=colour(), diffuse=colour(), specular=colour(),
                            emission=0.2 * colour(), shininess=rng.uniform(0.0, 128.0))
    scene = ref.scene(global_ambient=0.3 * colour(), local_viewer=bool(rng.integers(2)),
                      two_sided=bool(rng.integers(2)), clamp=bool(seed % 2))
    count = 64
    positions = rng.uniform([-3.0, -3.0, -9.0], [3.0, 3.0, -1.0], (count, 3))
    normals = ref.normalize(rng.normal(size=(count, 3)))
    backfacing = rng.integers(0, 2, count).astype(bool)
    return lights, material, scene, positions, normals, backfacing


@pytest.mark.parametrize("seed", range(16))
def test_fixed_function_lighting_equals_the_reference(mesa, seed):
    lights, material, scene, positions, normals, backfacing = random_case(seed)
    gl = mesa.light_vertices(gl_state(lights, material, scene), positions, normals,
                             backfacing=backfacing)["primary"]
    expected = ref.shade(positions, normals, backfacing, eye=EYE, view_axis=VIEW_AXIS,
                         lights=lights, material=material, scene=scene)
    close(gl[:, :3], expected)
    # the lit alpha is the diffuse material's (GL 1.5 2.14.1)
    np.testing.assert_array_equal(gl[:, 3], 1.0)


def test_the_cases_reach_every_branch():
    """The random states cover what the comparison claims to prove."""
    cases = [random_case(seed) for seed in range(16)]
    kinds = {light["type"] for case in cases for light in case[0]}
    assert kinds == set(ref.LIGHT_TYPES)
    assert {case[2]["local_viewer"] for case in cases} == {False, True}
    assert {case[2]["two_sided"] for case in cases} == {False, True}
    assert {case[2]["clamp"] for case in cases} == {False, True}
    # unclamped values above 1 are compared, not only clamped ones
    lights, material, scene, p, n, back = next(c for c in cases if not c[2]["clamp"])
    lit = ref.shade(p, n, back, eye=EYE, view_axis=VIEW_AXIS, lights=lights,
                    material=material, scene=scene)
    assert lit.max() > 1.0


SUN_UP = {"GL_POSITION": [0.0, 0.0, 1.0, 0.0]}  # GL_LIGHT0's default colours: white
SPECULAR_STATE = {
    "lights": [SUN_UP],
    "material": {"GL_DIFFUSE": [0.9, 0.6, 0.3, 1.0], "GL_SPECULAR": [0.7, 0.5, 0.25, 1.0],
                 "GL_SHININESS": 1.0},
    "light_model": {"GL_LIGHT_MODEL_COLOR_CONTROL": "GL_SEPARATE_SPECULAR_COLOR"},
}
# n = l = h = +Z: primary = a_m a_global + d_m = 0.2 * 0.2 + d_m; secondary = s_m (2.14.1)
PRIMARY = np.array([0.04 + 0.9, 0.04 + 0.6, 0.04 + 0.3])
SECONDARY = np.array([0.7, 0.5, 0.25])


def test_feedback_returns_the_primary_colour_and_the_secondary_apart(mesa):
    lit = mesa.light_vertices(SPECULAR_STATE, [[0.0, 0.0, -2.0]], [[0.0, 0.0, 1.0]])
    close(lit["primary"][0, :3], PRIMARY, 1e-6)
    close(lit["secondary"][0], SECONDARY, 1e-6)
    single = {**SPECULAR_STATE, "light_model": {}}  # GL_SINGLE_COLOR: the sum, clamped
    summed = mesa.light_vertices(single, [[0.0, 0.0, -2.0]], [[0.0, 0.0, 1.0]])
    close(summed["primary"][0, :3], np.minimum(PRIMARY + SECONDARY, 1.0), 1e-6)
    assert "secondary" not in summed


# glColorMaterial (GL 1.5 2.14.3): the current colour stands for these material colours
TRACKED = {"GL_AMBIENT_AND_DIFFUSE": ("ambient", "diffuse"), "GL_AMBIENT": ("ambient",),
           "GL_DIFFUSE": ("diffuse",), "GL_SPECULAR": ("specular",),
           "GL_EMISSION": ("emission",)}


@pytest.mark.parametrize("mode", sorted(TRACKED))
def test_color_material_lights_each_vertex_with_its_colour(mesa, mode):
    """Per-vertex colours standing for a material colour, with separate specular: both
    colours equal the reference lit with that vertex's material."""
    lights, material, scene, positions, normals, backfacing = random_case(3)
    scene["clamp"] = False
    rng = np.random.default_rng(11)
    colors = rng.uniform(0.0, 1.0, (len(positions), 3))
    state = gl_state(lights, material, scene)
    state["color_material"] = mode
    state["light_model"]["GL_LIGHT_MODEL_COLOR_CONTROL"] = "GL_SEPARATE_SPECULAR_COLOR"
    lit = mesa.light_vertices(state, positions, normals, colors=colors, backfacing=backfacing)
    # the secondary colour is the specular term alone (2.14.1): no ambient, diffuse, emission
    no_specular = {"specular": 0.0, "shininess": material["shininess"]}
    only_specular = {"ambient": 0.0, "diffuse": 0.0, "emission": 0.0}
    for k in range(len(positions)):
        own = {**material, **{name: colors[k] for name in TRACKED[mode]}}
        point = (positions[k:k + 1], normals[k:k + 1], backfacing[k:k + 1])
        common = {"eye": EYE, "view_axis": VIEW_AXIS, "lights": lights}
        primary = ref.shade(*point, **common, material={**own, **no_specular}, scene=scene)
        secondary = ref.shade(*point, **common, material={**own, **only_specular},
                              scene={**scene, "global_ambient": np.zeros(3)})
        close(lit["primary"][k, :3], primary[0])
        close(lit["secondary"][k], secondary[0])


def test_lit_vertex_colours_are_clamped_unless_asked(mesa):
    bright = {"lights": [{**SUN_UP, "GL_DIFFUSE": [3.0, 3.0, 3.0, 1.0]}]}
    point = ([[0.0, 0.0, -2.0]], [[0.0, 0.0, 1.0]])
    assert mesa.light_vertices(bright, *point)["primary"][0, 0] == 1.0
    unclamped = {**bright, "clamp_color": {"GL_CLAMP_VERTEX_COLOR": False}}
    close(mesa.light_vertices(unclamped, *point)["primary"][0, :3], np.full(3, 0.04 + 2.4))


# A quad over the whole viewport (identity matrices), its texture one texel.
QUAD = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, -1, 0], [1, 1, 0], [-1, 1, 0]], float)
UV = (QUAD[:, :2] + 1.0) / 2.0
FRAGMENT = np.array([0.7, 0.5, 0.25, 0.6])  # Cf, Af: the unlit vertex colour
TEXEL = np.array([0.8, 0.4, 0.2, 0.5])  # Ct, At
ENV_COLOR = np.array([0.1, 0.2, 0.3, 0.4])  # Cc, Ac
# GL 1.5 table 3.22 (RGBA texture; ADD from GL 1.3): the colour and alpha of each environment
ENVIRONMENTS = {
    "GL_REPLACE": [*TEXEL[:3], TEXEL[3]],
    "GL_MODULATE": [*(FRAGMENT[:3] * TEXEL[:3]), FRAGMENT[3] * TEXEL[3]],
    "GL_DECAL": [*(FRAGMENT[:3] * (1 - TEXEL[3]) + TEXEL[:3] * TEXEL[3]), FRAGMENT[3]],
    "GL_BLEND": [*(FRAGMENT[:3] * (1 - TEXEL[:3]) + ENV_COLOR[:3] * TEXEL[:3]),
                 FRAGMENT[3] * TEXEL[3]],
    # Cv = Cf + Ct: (1.5, 0.9, 0.45), clamped (Mesa clamps it, in the float buffer too)
    "GL_ADD": [*np.minimum(FRAGMENT[:3] + TEXEL[:3], 1.0), FRAGMENT[3] * TEXEL[3]],
}


def centre(image: np.ndarray) -> np.ndarray:
    return image[image.shape[0] // 2, image.shape[1] // 2]


@pytest.mark.parametrize("mode", sorted(ENVIRONMENTS))
def test_texture_environments_follow_the_table(mesa, mode):
    state = {"texture_env": {"GL_TEXTURE_ENV_MODE": mode, "GL_TEXTURE_ENV_COLOR": ENV_COLOR}}
    vertices = {"vertex": QUAD, "color": np.tile(FRAGMENT, (6, 1)), "tex_coord": UV}
    image = mesa.render(state, vertices, 4, 4, texture=TEXEL.reshape(1, 1, 4))
    close(centre(image), np.array(ENVIRONMENTS[mode]), 1e-6)


def test_a_byte_texel_counts_b_over_255(mesa):
    texture = np.array([[[51, 128, 255, 1]]], np.uint8)
    state = {"texture_env": {"GL_TEXTURE_ENV_MODE": "GL_REPLACE"}}
    image = mesa.render(state, {"vertex": QUAD, "tex_coord": UV}, 2, 2, texture=texture)
    close(centre(image), np.array([51, 128, 255, 1]) / 255.0, 1e-6)


def test_the_float_framebuffer_leaves_the_colour_sum_unclamped(mesa):
    """GL 1.5 3.9 clamps primary + secondary to [0, 1]; llvmpipe's float buffer does not,
    and glClampColor(GL_CLAMP_FRAGMENT_COLOR, GL_TRUE) does not change that."""
    state = {**SPECULAR_STATE, "texture_env": {"GL_TEXTURE_ENV_MODE": "GL_MODULATE"}}
    vertices = {"vertex": QUAD, "normal": np.tile([0.0, 0.0, 1.0], (6, 1)), "tex_coord": UV}
    white = np.ones((1, 1, 4))
    summed = PRIMARY + SECONDARY  # (1.64, 1.14, 0.59)
    close(centre(mesa.render(state, vertices, 2, 2, texture=white))[:3], summed, 1e-6)
    asked = {**state, "clamp_color": {"GL_CLAMP_FRAGMENT_COLOR": True}}
    close(centre(mesa.render(asked, vertices, 2, 2, texture=white))[:3], summed, 1e-6)
    # REPLACE by a black texel leaves the secondary colour alone: the feedback's secondary
    black = {**state, "texture_env": {"GL_TEXTURE_ENV_MODE": "GL_REPLACE"}}
    image = mesa.render(black, vertices, 2, 2, texture=np.array([[[0.0, 0.0, 0.0, 1.0]]]))
    close(centre(image)[:3], SECONDARY, 1e-6)


FOG_COLOR = np.array([0.2, 0.4, 0.6, 1.0])


@pytest.mark.parametrize("mode, parameters, factor", [
    # GL 1.5 3.10: f = (e - z) / (e - s), exp(-d z), exp(-(d z)^2), clamped to [0, 1]
    ("GL_LINEAR", {"GL_FOG_START": 1.0, "GL_FOG_END": 5.0}, (5.0 - 2.0) / 4.0),
    ("GL_LINEAR", {"GL_FOG_START": 1.0, "GL_FOG_END": 1.5}, 0.0),
    ("GL_EXP", {"GL_FOG_DENSITY": 0.3}, math.exp(-0.6)),
    ("GL_EXP2", {"GL_FOG_DENSITY": 0.3}, math.exp(-0.36)),
])
def test_fog_blends_by_its_factor_at_the_fog_coordinate(mesa, mode, parameters, factor):
    state = {"fog": {"GL_FOG_MODE": mode, "GL_FOG_COLOR": FOG_COLOR, **parameters}}
    vertices = {"vertex": QUAD, "color": np.tile(FRAGMENT, (6, 1)), "fog_coord": np.full(6, 2.0)}
    image = mesa.render(state, vertices, 2, 2)
    # C = f Cr + (1 - f) Cf on the colour; alpha untouched
    expected = [*(factor * FRAGMENT[:3] + (1 - factor) * FOG_COLOR[:3]), FRAGMENT[3]]
    close(centre(image), np.array(expected), 1e-6)


VERTEX_SHADER = """#version 120
uniform vec3 u_scale;
attribute float a_offset;
varying vec4 v_colour;
void main() {
    v_colour = vec4(normalize(gl_NormalMatrix * gl_Normal) * u_scale + vec3(a_offset), 2.5);
    gl_Position = gl_ModelViewProjectionMatrix * gl_Vertex;
}
"""
FRAGMENT_SHADER = """#version 120
uniform float u_bias;
varying vec4 v_colour;
void main() { gl_FragColor = v_colour + vec4(u_bias); }
"""


def test_a_glsl_program_runs_once_per_point_unclamped(mesa):
    rng = np.random.default_rng(7)
    count = 300  # more than one row of the target
    normals, offsets = rng.normal(size=(count, 3)), rng.uniform(size=count)
    modelview = np.diag([2.0, 2.0, 2.0, 1.0])  # gl_NormalMatrix = (M^-1)^T: the normal x 0.5
    out = mesa.run_glsl(VERTEX_SHADER, FRAGMENT_SHADER, count,
                        uniforms={"u_scale": [1.0, 2.0, 3.0], "u_bias": 0.5},
                        attributes={"gl_Vertex": rng.normal(size=(count, 3)),
                                    "gl_Normal": normals, "a_offset": offsets},
                        modelview=modelview)
    rgb = ref.normalize(normals) * [1.0, 2.0, 3.0] + offsets[:, None] + 0.5
    close(out, np.concatenate([rgb, np.full((count, 1), 3.0)], axis=1), 1e-6)


def test_the_glsl_runner_names_what_is_wrong(mesa):
    run = lambda uniforms, fragment=FRAGMENT_SHADER: mesa.run_glsl(  # noqa: E731
        VERTEX_SHADER, fragment, 1, uniforms=uniforms,
        attributes={"gl_Normal": [[0.0, 0.0, 1.0]], "a_offset": [0.0]})
    with pytest.raises(mesa.MesaError, match=r"active but not given: \['u_bias'\]"):
        run({"u_scale": [1.0, 1.0, 1.0]})
    with pytest.raises(mesa.MesaError, match="the fragment shader does not compile"):
        run({"u_scale": [1.0, 1.0, 1.0]}, FRAGMENT_SHADER.replace(";", "", 1))


def test_a_state_key_gl_does_not_have_is_an_error(mesa):
    with pytest.raises(mesa.MesaError, match=r"unknown state key\(s\) \['lamps'\]"):
        mesa.light_vertices({"lamps": []}, [[0.0, 0.0, -1.0]], [[0.0, 0.0, 1.0]])
    with pytest.raises(mesa.MesaError, match="GL_DIFUSE is not a GL enum"):
        mesa.light_vertices({"lights": [{"GL_DIFUSE": [1, 1, 1, 1]}]}, [[0.0, 0.0, -1.0]],
                            [[0.0, 0.0, 1.0]])
