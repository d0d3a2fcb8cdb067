"""Pixel tests: Cycles renders of the GL look against the float64 reference, pixel by pixel.

Every scene is rendered with ``exact_render`` (one camera ray per pixel, Position and Normal
passes); the material is pure Emission of the GL colour, so at every covered pixel the
rendered colour must equal ``gl_reference.shade`` evaluated at that pixel's position and
normal, within 1e-5. The reference is fed from the values each test sets (``scenes``), never
from the add-on's node trees. Each test also checks that what it is about actually shows in
the picture (a term is non-zero, a setting changes the reference), so a scene that cannot
tell right from wrong fails rather than passes.
"""

from __future__ import annotations

import math

import bpy
import gl_reference as ref
import numpy as np
import pytest
from scenes import GLScene, look_at

pytestmark = pytest.mark.blender

W, H = 80, 60


def _check(s: GLScene, min_pixels: int = 200):
    """Render, compare every covered pixel with the reference, return (render, comparison)."""
    render = s.render()
    comparison = s.compare(render)
    print(f"max abs error {comparison.max_error:.3g} over {int(comparison.compared.sum())} "
          f"pixels ({comparison.excluded} on jump edges)")
    comparison.assert_matches(min_pixels=min_pixels)
    return render, comparison


def _spread(image: np.ndarray) -> float:
    """max - min over the covered (non-NaN) pixels of an (H, W, 3) image, over all channels."""
    values = image.reshape(-1, 3)
    values = values[~np.isnan(values).any(axis=-1)]
    return float(values.max() - values.min())


def _differs(a: np.ndarray, b: np.ndarray) -> float:
    """Largest difference of two reference images where both are defined."""
    return float(np.nanmax(np.abs(a - b)))


def _ball_scene(camera=(0.0, -6.0, 1.5)) -> GLScene:
    s = GLScene(W, H)
    s.camera(camera, lens=55.0)
    return s


# --- every term on its own, and all together --------------------------------------------------

TERMS = {
    "emission": dict(
        material=dict(emission=(0.3, 0.5, 0.7), ambient=0.0, diffuse=0.0),
        scene=dict(global_ambient=0.0), light={}),
    "global_ambient": dict(
        material=dict(ambient=(0.9, 0.6, 0.3), diffuse=0.0),
        scene=dict(global_ambient=(0.5, 0.4, 0.8)), light={}),
    "light_ambient": dict(
        material=dict(ambient=(0.9, 0.6, 0.3), diffuse=0.0),
        scene=dict(global_ambient=0.0), light=dict(ambient=(0.4, 0.7, 0.2))),
    "diffuse": dict(
        material=dict(ambient=0.0, diffuse=(0.9, 0.5, 0.2)),
        scene=dict(global_ambient=0.0), light=dict(diffuse=(0.8, 1.0, 0.6))),
    "specular": dict(
        material=dict(ambient=0.0, diffuse=0.0, specular=(1.0, 0.8, 0.6), shininess=30.0),
        scene=dict(global_ambient=0.0), light=dict(specular=(1.0, 1.0, 0.5))),
    "specular_shininess_0": dict(
        material=dict(ambient=0.0, diffuse=0.0, specular=(0.6, 0.4, 0.9), shininess=0.0),
        scene=dict(global_ambient=0.0), light=dict(specular=(1.0, 0.5, 1.0))),
    "all": dict(
        material=dict(emission=(0.05, 0.02, 0.0), ambient=(0.3, 0.4, 0.5),
                      diffuse=(0.6, 0.5, 0.4), specular=(0.7, 0.7, 0.9), shininess=18.0),
        scene=dict(global_ambient=(0.1, 0.15, 0.2)),
        light=dict(ambient=(0.2, 0.1, 0.1), diffuse=(0.9, 0.8, 0.7), specular=(1.0, 0.9, 0.8))),
}


@pytest.mark.parametrize("term", list(TERMS))
def test_term(gl, term):
    case = TERMS[term]
    s = _ball_scene()
    s.set_scene(**case["scene"])
    material = s.material("Mat", **case["material"])
    s.sphere("Ball", material)
    s.light("POINT", (2.5, -3.0, 2.5), **case["light"])
    s.apply()
    _, comparison = _check(s)
    expected = comparison.expected
    assert np.nanmax(expected) > 0.2, "the term under test adds nothing"
    if term in ("diffuse", "specular", "specular_shininess_0", "all"):
        assert _spread(expected) > 0.2, "the term under test does not vary over the ball"


# --- light types ------------------------------------------------------------------------------

LIGHT_VALUES = dict(ambient=(0.2, 0.1, 0.3), diffuse=(1.0, 0.9, 0.7), specular=(0.9, 0.9, 1.0))


@pytest.mark.parametrize("light_type", ["POINT", "SPOT", "SPOT_90", "SUN"])
def test_light_type(gl, light_type):
    s = _ball_scene()
    s.set_scene(global_ambient=0.1)
    material = s.material("Mat", emission=0.02, ambient=(0.3, 0.2, 0.1),
                          diffuse=(0.7, 0.6, 0.5), specular=0.8, shininess=25.0)
    s.sphere("Ball", material)
    if light_type == "POINT":
        s.light("POINT", (2.5, -3.0, 2.5), **LIGHT_VALUES)
    elif light_type == "SPOT":
        # The cone edge crosses the ball: some pixels inside the cone, some outside.
        s.light("SPOT", (1.5, -4.0, 3.0), target=(0.4, 0.0, 0.3), cutoff_deg=10.0,
                spot_exponent=6.0, **LIGHT_VALUES)
    elif light_type == "SPOT_90":
        # The widest GL cone (spot_size 180 degrees): a half space, here with a falloff.
        s.light("SPOT", (0.5, -2.5, 0.5), target=(0.5, 0.0, 3.0), cutoff_deg=90.0,
                spot_exponent=2.0, **LIGHT_VALUES)
    else:
        s.light("SUN", toward=(1.0, -1.0, 1.5), **LIGHT_VALUES)
    s.apply()
    render, comparison = _check(s)
    if light_type == "SPOT":
        lt = s.lights[0].reference()
        p = render.position[render.covered]
        c = ref.normalize(lt["position"] - p) @ ref.normalize(lt["axis"])
        inside = c >= math.cos(math.radians(10.0))
        assert inside.sum() > 100 and (~inside).sum() > 100, "the cone edge misses the ball"
    assert _spread(comparison.expected) > 0.3


def test_spot_cone_scales_light_ambient(gl):
    """GL multiplies the light's ambient term by spot_i too: outside the cone it vanishes."""
    s = _ball_scene()
    s.set_scene(global_ambient=0.0)
    material = s.material("Mat", ambient=(0.8, 0.9, 1.0), diffuse=0.0)
    s.sphere("Ball", material)
    s.light("SPOT", (0.0, -5.0, 0.0), target=(0.5, 0.0, 0.5), cutoff_deg=9.0,
            spot_exponent=20.0, ambient=(0.9, 0.6, 0.3), diffuse=0.0, specular=0.0)
    s.apply()
    _, comparison = _check(s)
    expected = comparison.expected[comparison.render.covered]
    assert (expected.max(axis=-1) == 0.0).sum() > 50, "no pixel outside the cone"
    assert expected.max() > 0.3


# --- specular models and the viewer -----------------------------------------------------------


@pytest.mark.parametrize("specular_model", ["BLINN", "PHONG"])
@pytest.mark.parametrize("local_viewer", [False, True], ids=["infinite_viewer", "local_viewer"])
def test_specular_model_and_viewer(gl, specular_model, local_viewer):
    s = GLScene(W, H)
    # Close, wide and rolled: the view direction varies a lot over the ball.
    s.camera((1.5, -3.6, 1.8), target=(0.0, 0.0, 0.2), lens=28.0, roll_deg=20.0)
    s.set_scene(specular_model=specular_model, local_viewer=local_viewer, global_ambient=0.0)
    material = s.material("Mat", ambient=0.0, diffuse=(0.2, 0.1, 0.1),
                          specular=(0.9, 1.0, 0.8), shininess=12.0)
    s.sphere("Ball", material)
    s.light("POINT", (-1.5, -2.5, 2.0), diffuse=0.5, specular=(1.0, 0.8, 0.6))
    s.light("SUN", toward=(1.5, -0.5, 0.5), diffuse=0.3, specular=(0.6, 0.8, 1.0))
    s.apply()
    render, comparison = _check(s)
    # Both switches change this picture, so a wrong one cannot pass.
    other_viewer = s.reference_image(render, local_viewer=not local_viewer)
    other_model = s.reference_image(render, specular_model=(
        "PHONG" if specular_model == "BLINN" else "BLINN"))
    assert _differs(comparison.expected, other_viewer) > 0.05
    assert _differs(comparison.expected, other_model) > 0.05


def test_infinite_viewer_follows_camera_tilt(gl):
    """Non-local viewer: v is the camera's +Z axis everywhere, and it is live: tilting the
    camera after apply moves the highlight as the reference says."""
    s = GLScene(W, H)
    s.camera((2.5, -4.5, 3.0), target=(0.3, 0.0, 0.0), lens=45.0)
    s.set_scene(global_ambient=0.0, local_viewer=False)
    material = s.material("Mat", ambient=0.0, diffuse=0.1, specular=1.0, shininess=6.0)
    s.sphere("Ball", material)
    s.light("SUN", toward=(-1.0, -1.0, 0.3))
    s.apply()
    _check(s)
    old_axis = np.array(s.scene.camera.matrix_world.col[2][:3])
    s.scene.camera.rotation_euler.z += math.radians(8.0)
    s.scene.camera.rotation_euler.x -= math.radians(5.0)
    render, comparison = _check(s)
    # The tilt matters: the old axis would shade this picture visibly differently.
    stale = ref.shade(render.position[render.covered], render.normal[render.covered],
                      np.zeros(int(render.covered.sum()), dtype=bool),
                      eye=np.array(s.scene.camera.matrix_world.translation), view_axis=old_axis,
                      lights=s.reference_dicts()[0], material=ref.material(
                          **s.materials["Mat"]), scene=ref.scene(**s.settings))
    assert np.abs(stale - comparison.expected[render.covered]).max() > 0.05


@pytest.mark.parametrize("local_viewer", [False, True], ids=["infinite_viewer", "local_viewer"])
def test_orthographic_camera(gl, local_viewer):
    """GL's local viewer looks from the eye point (the eye-space origin, the camera's
    position) whatever the projection; the infinite viewer along the camera's +Z."""
    s = GLScene(W, H)
    s.camera((1.0, -3.0, 1.2), target=(0.0, 0.0, 0.0), ortho_scale=3.0)
    s.set_scene(local_viewer=local_viewer, global_ambient=0.0)
    material = s.material("Mat", ambient=0.0, diffuse=0.2, specular=(1.0, 0.9, 0.8),
                          shininess=10.0)
    s.sphere("Ball", material)
    s.light("POINT", (-2.0, -2.0, 2.0))
    s.apply()
    render, comparison = _check(s)
    other = s.reference_image(render, local_viewer=not local_viewer)
    assert _differs(comparison.expected, other) > 0.05


def test_camera_switch_after_apply(gl):
    """The infinite viewer's axis follows the scene camera when it is switched."""
    s = GLScene(W, H)
    s.camera((0.0, -6.0, 1.5), lens=55.0, name="Front")
    s.set_scene(global_ambient=0.0)
    material = s.material("Mat", ambient=0.0, diffuse=0.1, specular=1.0, shininess=8.0)
    s.sphere("Ball", material)
    s.light("SUN", toward=(1.0, -1.0, 1.0))
    s.apply()
    _check(s)
    s.camera((4.0, -4.0, 3.0), lens=55.0, name="Side")
    _check(s)


# --- one- and two-sided lighting --------------------------------------------------------------


@pytest.mark.parametrize("local_viewer", [False, True], ids=["infinite_viewer", "local_viewer"])
@pytest.mark.parametrize("two_sided", [False, True], ids=["one_sided", "two_sided"])
def test_two_sided(gl, two_sided, local_viewer):
    s = GLScene(W, H)
    s.camera((0.3, -3.0, 4.5), target=(0.5, 0.2, -0.3), lens=35.0)
    s.set_scene(two_sided=two_sided, local_viewer=local_viewer, global_ambient=0.1)
    inside = s.material("Bowl", ambient=(0.3, 0.3, 0.6), diffuse=(0.9, 0.6, 0.3),
                        specular=(0.6, 0.6, 0.6), shininess=10.0)
    outside = s.material("Ball", diffuse=(0.3, 0.8, 0.5), specular=0.5, shininess=20.0)
    back_plane = s.material("Card", diffuse=(0.7, 0.7, 0.2), ambient=(0.5, 0.2, 0.2))
    # An open bowl seen from above: mostly its inside, i.e. back faces.
    s.sphere("Bowl", inside, location=(0.0, 0.0, 0.0), bowl=True)
    s.sphere("Ball", outside, location=(2.0, 1.2, -0.4), radius=0.6)
    # A card turned over (its front faces down, away from the camera).
    s.plane("Card", back_plane, location=(-1.7, 1.0, -0.5), size=0.6,
            rotation_deg=(180.0 - 20.0, 0.0, 15.0))
    s.light("POINT", (0.5, -0.8, 1.6), diffuse=(1.0, 0.9, 0.8), specular=1.0)
    s.light("SUN", toward=(0.3, 0.4, -1.0), diffuse=(0.4, 0.5, 1.0), specular=(0.5, 0.5, 1.0))
    s.light("SPOT", (-1.0, 2.5, 2.5), target=(0.0, 0.0, -0.5), cutoff_deg=30.0,
            spot_exponent=2.0, diffuse=(0.2, 1.0, 0.2))
    s.apply()
    render, comparison = _check(s)
    back = comparison.backfacing & render.covered
    assert back.sum() > 200, f"only {back.sum()} back-facing pixels"
    assert (comparison.backfacing & comparison.part_masks["Card"]).sum() > 50
    assert (~comparison.backfacing & render.covered).sum() > 100
    other = s.reference_image(render, two_sided=not two_sided)
    assert _differs(comparison.expected[back], other[back]) > 0.1
    front = ~comparison.backfacing & render.covered
    np.testing.assert_array_equal(comparison.expected[front], other[front])


# --- clamping ---------------------------------------------------------------------------------


@pytest.mark.parametrize("clamp", [True, False], ids=["clamp", "no_clamp"])
def test_clamp(gl, clamp):
    s = _ball_scene()
    s.set_scene(clamp=clamp, global_ambient=(0.6, 0.3, 0.3))
    material = s.material("Mat", emission=(0.3, 0.1, 0.0), ambient=0.5,
                          diffuse=(1.5, 1.0, 0.5), specular=1.0, shininess=8.0)
    s.sphere("Ball", material)
    s.light("POINT", (2.5, -3.0, 2.5), diffuse=2.0, specular=(2.0, 1.5, 1.0))
    s.light("SUN", toward=(-1.0, -0.5, 0.2), diffuse=(0.3, 0.6, 1.2), specular=0.5)
    s.apply()
    render, _ = _check(s)
    color = render.color[render.covered]
    unclamped = s.reference_image(render, clamp=False)[render.covered]
    assert (unclamped > 1.0).any(axis=-1).sum() > 100, "the scene does not overflow"
    if clamp:
        assert color.max() <= 1.0
        assert (color == 1.0).any(axis=-1).sum() > 100
    else:
        assert color.max() > 1.5


# --- geometry: non-uniform scale --------------------------------------------------------------


@pytest.mark.parametrize("scale, rotation", [
    ((1.5, 1.0, 0.6), (30.0, 20.0, 45.0)),
    ((-1.4, 0.7, 1.1), (-15.0, 35.0, 10.0)),  # mirrored: negative determinant
], ids=["squashed", "mirrored"])
def test_non_uniformly_scaled_rotated_sphere(gl, scale, rotation):
    s = _ball_scene(camera=(0.5, -6.0, 2.0))
    s.set_scene(global_ambient=0.05)
    material = s.material("Mat", ambient=0.2, diffuse=(0.8, 0.5, 0.3), specular=0.9,
                          shininess=40.0)
    part = s.sphere("Egg", material, scale=scale, rotation_deg=rotation)
    s.light("POINT", (3.0, -3.0, 1.0), specular=(1.0, 0.9, 0.8))
    s.light("SPOT", (-2.0, -3.5, 3.0), target=(0.0, 0.0, 0.0), cutoff_deg=20.0,
            spot_exponent=3.0, diffuse=(0.3, 0.5, 1.0), specular=(0.4, 0.6, 1.0))
    s.apply()
    render, comparison = _check(s)
    assert not comparison.backfacing[render.covered].any(), "the outside must face the camera"
    # The scale matters: normals that ignored it (M @ p instead of the inverse transpose)
    # would be far off, so a model that got the normals wrong could not pass.
    p = render.position[render.covered]
    matrix = np.array(part.obj.matrix_world, dtype=np.float64)
    local = (p - matrix[:3, 3]) @ np.linalg.inv(matrix[:3, :3]).T
    naive = ref.normalize(local @ matrix[:3, :3].T)
    assert (1.0 - np.sum(naive * render.normal[render.covered], axis=1)).max() > 0.1


# --- attenuation ------------------------------------------------------------------------------

ATTENUATIONS = {
    "constant": dict(constant=2.5),
    "linear": dict(constant=0.5, linear=0.6),
    "quadratic": dict(constant=0.3, quadratic=0.25),
    "all": dict(constant=0.4, linear=0.3, quadratic=0.2),
    "quadratic_only": dict(constant=0.0, quadratic=1.0),
}


@pytest.mark.parametrize("attenuation", list(ATTENUATIONS))
def test_attenuation(gl, attenuation):
    k = ATTENUATIONS[attenuation]
    s = _ball_scene()
    s.set_scene(global_ambient=0.0, clamp=False)
    material = s.material("Mat", ambient=(0.5, 0.4, 0.3), diffuse=(0.8, 0.7, 0.6),
                          specular=0.6, shininess=15.0)
    s.sphere("Ball", material)
    # Close to the ball, so the distance (and the attenuation) varies a lot over it.
    s.light("POINT", (1.0, -1.2, 1.0), ambient=(0.3, 0.2, 0.1), diffuse=(1.5, 1.2, 1.0), **k)
    s.light("SPOT", (-1.5, -2.0, 0.5), target=(0.0, 0.0, 0.0), cutoff_deg=35.0,
            spot_exponent=1.5, ambient=(0.0, 0.1, 0.2), diffuse=(0.3, 0.6, 1.2), **k)
    s.apply()
    render, comparison = _check(s)
    # The attenuation under test changes the picture: compare with unit attenuation.
    unit = [dict(lt, constant=1.0, linear=0.0, quadratic=0.0) for lt in s.reference_dicts()[0]]
    assert _differs(comparison.expected, s.reference_image(render, lights=unit)) > 0.1


# --- many lights ------------------------------------------------------------------------------


def test_ten_mixed_lights(gl):
    s = GLScene(96, 72)
    s.camera((0.0, -7.0, 2.5), target=(0.0, 0.0, 0.0), lens=40.0)
    s.set_scene(global_ambient=(0.05, 0.1, 0.15), clamp=False)
    shiny = s.material("Shiny", emission=(0.02, 0.0, 0.02), ambient=(0.3, 0.3, 0.3),
                       diffuse=(0.5, 0.5, 0.5), specular=(0.8, 0.8, 0.8), shininess=30.0)
    matte = s.material("Matte", ambient=(0.4, 0.2, 0.1), diffuse=(0.9, 0.7, 0.5),
                       specular=(0.2, 0.2, 0.2), shininess=4.0)
    s.sphere("Ball", shiny, location=(-1.3, 0.0, 0.0))
    s.sphere("Egg", matte, location=(1.4, 0.3, 0.0), scale=(0.8, 1.2, 1.3),
             rotation_deg=(10.0, -25.0, 30.0))
    red, green, blue = (0.6, 0.05, 0.05), (0.05, 0.6, 0.05), (0.05, 0.05, 0.6)
    s.light("POINT", (-3.0, -3.0, 2.0), diffuse=red, specular=red, linear=0.1)
    s.light("POINT", (3.0, -2.5, 3.0), diffuse=green, specular=green, quadratic=0.05,
            ambient=(0.05, 0.05, 0.0))
    s.light("POINT", (0.0, -1.5, -2.5), diffuse=blue, specular=(0.3, 0.3, 0.9),
            constant=0.8)
    s.light("SPOT", (-1.3, -3.0, 3.0), target=(-1.3, 0.0, 0.0), cutoff_deg=15.0,
            spot_exponent=4.0, diffuse=(0.7, 0.7, 0.0), specular=(0.7, 0.7, 0.0))
    s.light("SPOT", (1.4, -3.0, -2.0), target=(1.4, 0.3, 0.0), cutoff_deg=25.0,
            spot_exponent=0.0, diffuse=(0.0, 0.6, 0.6), scale=(2.0, 0.5, 3.0))
    s.light("SPOT", (0.0, -4.0, 0.5), target=(0.0, 0.0, 0.0), cutoff_deg=40.0,
            spot_exponent=10.0, diffuse=(0.6, 0.0, 0.6), specular=(1.0, 0.0, 1.0),
            linear=0.2, ambient=(0.0, 0.0, 0.1))
    s.light("SUN", toward=(1.0, -1.0, 1.0), diffuse=(0.3, 0.15, 0.0), specular=(0.3, 0.2, 0.0))
    s.light("SUN", toward=(-1.0, -0.2, -0.5), diffuse=(0.0, 0.15, 0.3), scale=(3.0, 3.0, 3.0))
    s.light("SUN", toward=(0.0, 1.0, 0.2), diffuse=(0.2, 0.2, 0.2), specular=(0.5, 0.5, 0.5),
            ambient=(0.05, 0.0, 0.0))
    # A tenth light object sharing the first spot's Light data: its own position and axis.
    s.light_instance(s.lights[3], (-3.5, -1.5, 1.5), target=(-1.3, 0.0, 0.2))
    # A spot parented to a rotated, scaled empty: GL sees its world position and axis.
    pivot = bpy.data.objects.new("Pivot", None)
    s.scene.collection.objects.link(pivot)
    pivot.location, pivot.rotation_euler, pivot.scale = (0.5, -0.5, 0.5), (0.3, -0.4, 0.8), \
        (1.5, 0.7, 1.2)
    bpy.context.view_layer.update()
    spot = s.lights[5].obj
    spot.parent = pivot
    spot.matrix_parent_inverse = pivot.matrix_world.inverted()
    pivot.rotation_euler.z += math.radians(4.0)
    # A light hidden from renders is no GL light (it is not recorded for the reference).
    hidden = bpy.data.objects.new("Hidden", bpy.data.lights.new("Hidden", "SUN"))
    s.scene.collection.objects.link(hidden)
    hidden.hide_render = True
    assert len(s.lights) == 10 and len({lt["type"] for lt in s.reference_dicts()[0]}) == 3
    s.apply()
    _, comparison = _check(s, min_pixels=1000)
    for name in ("Ball", "Egg"):
        assert comparison.part_masks[name].sum() > 300
    # Every light shows: leaving any one out changes the reference somewhere.
    lights = s.reference_dicts()[0]
    for i, lt in enumerate(lights):
        without = s.reference_image(comparison.render, lights=lights[:i] + lights[i + 1:])
        assert _differs(comparison.expected, without) > 0.02, f"light {i} ({lt['type']}) " \
            "does not show"


# --- physical mode ----------------------------------------------------------------------------


def test_physical_point_light(gl):
    s = _ball_scene()
    s.set_scene(global_ambient=0.05)
    material = s.material("Mat", ambient=0.3, diffuse=(0.8, 0.7, 0.6), specular=0.5,
                          shininess=20.0)
    s.sphere("Ball", material)
    light = s.physical_light("POINT", (2.0, -2.5, 2.0), color=(1.0, 0.6, 0.3), power=500.0)
    # Values in the CLASSIC fields are ignored in PHYSICAL mode.
    settings = light.obj.data.gl_lighting
    settings.ambient = (0.5, 0.5, 0.5)
    settings.diffuse = (0.1, 0.2, 0.3)
    settings.constant_attenuation = 3.0
    s.apply()
    _, comparison = _check(s)
    assert np.nanmax(comparison.expected) > 0.5
    # Colour and power are live; CLASSIC brings the GL values back.
    s.set_physical(light, color=(0.2, 0.5, 1.0), power=800.0)
    _check(s)
    settings.mode = "CLASSIC"
    light.values = dict(ambient=(0.5, 0.5, 0.5), diffuse=(0.1, 0.2, 0.3), constant=3.0)
    _check(s)


# --- edits after apply ------------------------------------------------------------------------


def test_edits_after_apply_are_rendered(gl):
    """Values and switches changed from Python after apply reach the render (the add-on
    rebuilds what it must: a term appearing, a new light, another specular model)."""
    s = _ball_scene()
    s.set_scene(global_ambient=0.0)
    material = s.material("Mat", diffuse=(0.6, 0.6, 0.6))
    s.sphere("Ball", material)
    point = s.light("POINT", (2.5, -3.0, 2.5))
    s.apply()
    _check(s)

    s.set_material(material, specular=(0.9, 0.8, 0.7), shininess=12.0, emission=(0.0, 0.05, 0.1))
    s.set_scene(global_ambient=(0.3, 0.1, 0.1), specular_model="PHONG")
    settings = point.obj.data.gl_lighting
    settings.ambient = (0.1, 0.2, 0.0)
    settings.quadratic_attenuation = 0.04
    point.values.update(ambient=(0.1, 0.2, 0.0), quadratic=0.04)
    point.obj.location = (-2.0, -3.0, 1.0)
    s.light("SPOT", (1.5, -4.0, 3.0), target=(0.4, 0.0, 0.3), cutoff_deg=12.0,
            spot_exponent=5.0, diffuse=(0.2, 0.4, 1.0))
    render, comparison = _check(s)
    assert _spread(comparison.expected) > 0.3


def test_light_retyped_after_apply(gl):
    """A light changing type after apply is rebuilt as the new GL light type."""
    s = _ball_scene()
    material = s.material("Mat", diffuse=(0.7, 0.6, 0.5), specular=0.6, shininess=15.0)
    s.sphere("Ball", material)
    first = s.light("POINT", (1.5, -4.0, 3.0), diffuse=(1.0, 0.8, 0.6), spot_exponent=5.0)
    second = s.light("SUN", toward=(-1.0, -1.0, 0.5), diffuse=(0.2, 0.4, 0.8))
    s.apply()
    _check(s)
    first.obj.data.type = "SPOT"
    first.obj.data.spot_size = math.radians(2 * 11.0)
    first.obj.rotation_euler = look_at((1.5, -4.0, 3.0), (0.4, 0.0, 0.3))
    first.type, first.spot_cutoff = "SPOT", 11.0
    second.obj.data.type = "POINT"
    second.obj.location = (-2.0, -2.5, 1.0)
    second.type = "POINT"
    _, comparison = _check(s)
    assert (comparison.expected[comparison.render.covered].sum(axis=-1) < 0.2).sum() > 50


def test_revert_removes_the_look(gl):
    """After revert the material renders as before (its default surface, lit by Cycles, not
    the GL emission colour); after applying again the GL colour is back."""
    s = _ball_scene()
    material = s.material("Mat", emission=(0.9, 0.1, 0.1), ambient=0.0, diffuse=0.0)
    s.sphere("Ball", material)
    s.light("POINT", (2.5, -3.0, 2.5))
    s.apply()
    _check(s)
    assert material.gl_lighting.node_count > 0
    assert bpy.ops.gl_lighting.revert() == {"FINISHED"}
    render = s.render()
    assert material.gl_lighting.node_count == 0
    assert np.abs(render.color[render.covered] - (0.9, 0.1, 0.1)).max() > 0.1
    s.apply()
    _check(s)
