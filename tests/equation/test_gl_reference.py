"""Checks of tests/support/gl_reference.py against closed-form values worked out by hand.

Every expected number below is derived in the comment next to it from the GL lighting equation,
not by calling the reference twice, so a wrong formula in the reference fails here.
No bpy: this module runs anywhere numpy and pytest do.
"""

from __future__ import annotations

import math
import os
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import gl_reference as ref

UP = (0.0, 0.0, 1.0)
DOWN = (0.0, 0.0, -1.0)
# Default material + scene, no light: emission 0 + a_m * a_global = 0.2 * 0.2.
AMBIENT_ONLY = 0.04


def shade(
    positions,
    normals,
    backfacing=None,
    *,
    lights,
    mat=None,
    scn=None,
    eye=(0.0, 0.0, 5.0),
    view_axis=UP,
):
    """Call the reference with GL defaults for whatever the test leaves out."""
    positions = np.atleast_2d(np.asarray(positions, dtype=np.float64))
    normals = np.atleast_2d(np.asarray(normals, dtype=np.float64))
    if backfacing is None:
        backfacing = np.zeros(len(positions), dtype=bool)
    with np.errstate(all="raise"):  # any divide-by-zero / invalid op inside is a failure
        return ref.shade(
            positions,
            normals,
            np.atleast_1d(np.asarray(backfacing, dtype=bool)),
            eye=np.asarray(eye, dtype=np.float64),
            view_axis=np.asarray(view_axis, dtype=np.float64),
            lights=lights,
            material=mat if mat is not None else ref.material(),
            scene=scn if scn is not None else ref.scene(),
        )


def grey(value: float, n: int = 1) -> np.ndarray:
    return np.full((n, 3), value, dtype=np.float64)


# Specular-only material and an unlit, unclamped scene: the output is just the specular factor.
SPEC_ONLY = {"ambient": 0.0, "diffuse": 0.0, "specular": 1.0}
BARE_SCENE = {"global_ambient": 0.0, "clamp": False}


# --- defaults and helpers -------------------------------------------------------------------


def test_defaults_are_gl_initial_state():
    m, s, lt = ref.material(), ref.scene(), ref.light("POINT")
    np.testing.assert_array_equal(m["ambient"], [0.2] * 3)
    np.testing.assert_array_equal(m["diffuse"], [0.8] * 3)
    np.testing.assert_array_equal(m["specular"], [0.0] * 3)
    np.testing.assert_array_equal(m["emission"], [0.0] * 3)
    assert m["shininess"] == 0.0
    np.testing.assert_array_equal(s["global_ambient"], [0.2] * 3)
    assert (s["local_viewer"], s["two_sided"], s["specular_model"], s["clamp"]) == (
        False, False, "BLINN", True)
    np.testing.assert_array_equal(lt["ambient"], [0.0] * 3)
    np.testing.assert_array_equal(lt["diffuse"], [1.0] * 3)
    np.testing.assert_array_equal(lt["specular"], [1.0] * 3)
    assert (lt["constant"], lt["linear"], lt["quadratic"]) == (1.0, 0.0, 0.0)
    assert (lt["spot_cutoff"], lt["spot_exponent"]) == (180.0, 0.0)
    for arr in (m["diffuse"], s["global_ambient"], lt["position"], lt["axis"]):
        assert arr.dtype == np.float64 and arr.shape == (3,)
    assert ref.GL_DEFAULTS["material"]["shininess"] == 0.0


def test_helpers_copy_and_validate():
    m = ref.material(diffuse=(1.0, 0.5, 0.25))
    m["diffuse"][0] = 9.0  # mutating a result must not leak into the defaults
    assert ref.material()["diffuse"][0] == 0.8
    assert ref.light("SPOT", spot_cutoff=30)["spot_cutoff"] == 30.0
    assert ref.light("SUN")["type"] == "SUN"
    with pytest.raises(ValueError):
        ref.light("AREA")
    with pytest.raises(KeyError):
        ref.material(shine=3.0)


# --- ambient and diffuse --------------------------------------------------------------------


def test_sun_overhead_default_material():
    # a_m * a_global + (n.l) d_m d_l = 0.2*0.2 + 1 * 0.8 * 1 = 0.84
    out = shade([0, 0, 0], UP, lights=[ref.light("SUN", axis=UP)])
    np.testing.assert_allclose(out, grey(0.84), rtol=0, atol=1e-12)


def test_sun_at_60_degrees_and_unnormalized_inputs():
    # l at 60 degrees from n: n.l = cos 60 = 0.5 -> 0.04 + 0.8 * 0.5 = 0.44.
    # Axis and normal given unnormalized (x3, x5) must give the same result.
    axis = 3.0 * np.array([math.sin(math.radians(60)), 0.0, 0.5])
    out = shade([0, 0, 0], (0, 0, 5.0), lights=[ref.light("SUN", axis=axis)])
    np.testing.assert_allclose(out, grey(0.44), atol=1e-12)


def test_light_behind_surface_gives_only_ambient():
    # n.l = -1 -> max(n.l, 0) = 0; and f = 0 so no specular even with a specular material.
    mat = ref.material(specular=1.0, shininess=10.0)
    out = shade([0, 0, 0], UP, lights=[ref.light("SUN", axis=DOWN)], mat=mat)
    np.testing.assert_allclose(out, grey(AMBIENT_ONLY), atol=1e-12)


def test_colours_multiply_per_channel_and_lights_sum():
    # Two suns overhead: d_m * d_l per channel, summed; light ambient adds a_m * a_l.
    mat = ref.material(diffuse=(0.8, 0.6, 0.4), ambient=(0.5, 0.5, 0.5))
    l1 = ref.light("SUN", axis=UP, diffuse=(1.0, 0.5, 0.0), ambient=(0.2, 0.0, 0.0))
    l2 = ref.light("SUN", axis=UP, diffuse=(0.0, 0.0, 0.5))
    scn = ref.scene(global_ambient=0.0, clamp=False)
    out = shade([0, 0, 0], UP, lights=[l1, l2], mat=mat, scn=scn)
    expected = [0.8 * 1.0 + 0.5 * 0.2, 0.6 * 0.5, 0.4 * 0.5]
    np.testing.assert_allclose(out, [expected], atol=1e-12)


def test_emission_is_added_unlit():
    mat = ref.material(emission=(0.1, 0.2, 0.3))
    out = shade([0, 0, 0], UP, lights=[], mat=mat)
    np.testing.assert_allclose(out, [[0.14, 0.24, 0.34]], atol=1e-12)


# --- attenuation ----------------------------------------------------------------------------


def test_point_light_attenuation_distance_two():
    # Light straight above at d = 2: 1 / (1 + 0.5*2 + 0.25*4) = 1/3.
    # Light ambient 0.5 is attenuated too: 0.04 + (0.2*0.5 + 1*0.8) / 3 = 0.34.
    lt = ref.light("POINT", position=(0, 0, 2), linear=0.5, quadratic=0.25, ambient=0.5)
    out = shade([0, 0, 0], UP, lights=[lt])
    np.testing.assert_allclose(out, grey(0.04 + 0.9 / 3.0), atol=1e-12)


def test_point_light_off_axis_quadratic():
    # Light at (1.2, 0, 1.6): d = 2, l = (0.6, 0, 0.8), n.l = 0.8,
    # att = 1 / (1 + 0.75*4) = 0.25 -> 0.04 + 0.25 * 0.8 * 0.8 = 0.2.
    lt = ref.light("POINT", position=(1.2, 0, 1.6), quadratic=0.75)
    out = shade([0, 0, 0], UP, lights=[lt])
    np.testing.assert_allclose(out, grey(0.2), atol=1e-12)


def test_sun_is_never_attenuated():
    # Attenuation coefficients are ignored for a directional light (att = 1): still 0.84.
    lt = ref.light("SUN", axis=UP, constant=0.0, linear=3.0, quadratic=7.0,
                   position=(0, 0, 100))
    out = shade([0, 0, 0], UP, lights=[lt])
    np.testing.assert_allclose(out, grey(0.84), atol=1e-12)


def test_vectorized_over_points():
    # Points at distance 1, 2, 4 below a point light with linear attenuation 1: att = 1/(1+d).
    pts = np.array([[0, 0, -1.0], [0, 0, -2.0], [0, 0, -4.0]])
    lt = ref.light("POINT", position=(0, 0, 0), linear=1.0)
    out = shade(pts, np.tile(UP, (3, 1)), lights=[lt])
    expected = 0.04 + 0.8 / (1.0 + np.array([1.0, 2.0, 4.0]))
    assert out.shape == (3, 3) and out.dtype == np.float64
    np.testing.assert_allclose(out, np.repeat(expected[:, None], 3, axis=1), atol=1e-12)


# --- specular -------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "model, expected",
    [
        # l at 60 deg, v = +Z: h bisects at 30 deg, n.h = cos 30 = sqrt(3)/2 -> (3/4)^2 = 9/16.
        ("BLINN", (math.sqrt(3.0) / 2.0) ** 4),
        # r = 2(n.l)n - l = (-sqrt(3)/2, 0, 1/2), r.v = cos 60 = 1/2 -> 1/16.
        ("PHONG", 0.5**4),
    ],
)
def test_blinn_vs_phong_at_60_degrees(model, expected):
    mat = ref.material(**SPEC_ONLY, shininess=4.0)
    scn = ref.scene(**BARE_SCENE, specular_model=model)
    axis = (math.sin(math.radians(60)), 0.0, 0.5)
    out = shade([0, 0, 0], UP, lights=[ref.light("SUN", axis=axis)], mat=mat, scn=scn)
    np.testing.assert_allclose(out, grey(expected), atol=1e-12)


def test_local_viewer_changes_half_vector():
    # l = (0.6, 0, 0.8). Local eye at (-3, 0, 4): v = (-0.6, 0, 0.8), h = +Z, n.h = 1 -> 1.
    # Infinite viewer v = +Z: h ~ (0.6, 0, 1.8), (n.h)^2 = 3.24/3.6 = 0.9 -> (n.h)^10 = 0.9^5.
    mat = ref.material(**SPEC_ONLY, shininess=10.0)
    lt = ref.light("SUN", axis=(0.6, 0, 0.8))
    kw = {"eye": (-3.0, 0.0, 4.0), "lights": [lt], "mat": mat}
    local = shade([0, 0, 0], UP, scn=ref.scene(**BARE_SCENE, local_viewer=True), **kw)
    infinite = shade([0, 0, 0], UP, scn=ref.scene(**BARE_SCENE), **kw)
    np.testing.assert_allclose(local, grey(1.0), atol=1e-12)
    np.testing.assert_allclose(infinite, grey(0.9**5), atol=1e-12)


def test_specular_colours_multiply():
    # Sun overhead, v = +Z: n.h = 1, so spec = s_m * s_l per channel.
    mat = ref.material(ambient=0.0, diffuse=0.0, specular=(1.0, 0.5, 0.25), shininess=50.0)
    lt = ref.light("SUN", axis=UP, specular=(0.5, 1.0, 0.0))
    out = shade([0, 0, 0], UP, lights=[lt], mat=mat, scn=ref.scene(**BARE_SCENE))
    np.testing.assert_allclose(out, [[0.5, 0.5, 0.0]], atol=1e-12)


def test_shininess_zero_is_one_where_lit_and_zero_where_not():
    lt = ref.light("SUN", axis=(0.6, 0, 0.8))
    scn = ref.scene(**BARE_SCENE)
    normals = [
        UP,  # n.l = 0.8 > 0
        DOWN,  # n.l = -0.8: f = 0
        (0.0, 1.0, 0.0),  # n.l = 0 exactly: f = 0
    ]
    out = shade(np.zeros((3, 3)), normals, lights=[lt],
                mat=ref.material(**SPEC_ONLY, shininess=0.0), scn=scn)
    np.testing.assert_allclose(out, np.array([[1.0] * 3, [0.0] * 3, [0.0] * 3]), atol=1e-12)

    # Viewer axis -Z: l + v = (0.6, 0, -0.2), so n.h < 0 while n.l > 0.
    # max(n.h, 0)^0 = 0^0 = 1 with shininess 0, but 0^1 = 0 with shininess 1.
    for shininess, expected in ((0.0, 1.0), (1.0, 0.0)):
        out = shade([0, 0, 0], UP, lights=[lt], view_axis=DOWN, scn=scn,
                    mat=ref.material(**SPEC_ONLY, shininess=shininess))
        np.testing.assert_allclose(out, grey(expected), atol=1e-12)


# --- spot lights ----------------------------------------------------------------------------


def _spot(**kw):
    # Spot 2 units above the origin pointing down (-axis = -Z), light ambient 0.5.
    return ref.light("SPOT", position=(0, 0, 2), axis=UP, ambient=0.5, **kw)


def test_spot_inside_and_outside_cone():
    # Point (1,0,0): l = (-1,0,2)/sqrt5, c = l.axis = 2/sqrt5 = 0.894 > cos 45 -> inside,
    #   spot = c^2 = 0.8, n.l = 2/sqrt5 -> 0.04 + 0.8 * (0.2*0.5 + 0.8 * 2/sqrt5).
    # Point (3,0,0): c = 2/sqrt13 = 0.555 < cos 45 -> outside: only the global ambient
    #   (the light's own ambient is masked by spot = 0 as well).
    pts = [[1.0, 0, 0], [3.0, 0, 0]]
    lt = _spot(spot_cutoff=45.0, spot_exponent=2.0)
    out = shade(pts, [UP, UP], lights=[lt])
    inside = 0.04 + 0.8 * (0.1 + 0.8 * 2.0 / math.sqrt(5.0))
    np.testing.assert_allclose(out, np.array([[inside] * 3, [AMBIENT_ONLY] * 3]), atol=1e-12)


def test_spot_axis_is_normalized_and_exponent_zero_is_flat():
    # Unnormalized axis; exponent 0 -> spot = c^0 = 1 inside: 0.04 + 0.1 + 0.8 * 2/sqrt5.
    lt = ref.light("SPOT", position=(0, 0, 2), axis=(0, 0, 4.0), ambient=0.5, spot_cutoff=45.0)
    out = shade([1.0, 0, 0], UP, lights=[lt])
    np.testing.assert_allclose(out, grey(0.14 + 0.8 * 2.0 / math.sqrt(5.0)), atol=1e-12)


def test_spot_exactly_at_cutoff_is_inside():
    # Cutoff 0: cos = 1 exactly; the point on the axis has c = 1 >= 1 -> spot = 1,
    #   giving 0.04 + 0.1 + 0.8 = 0.94; a point slightly off the axis is outside -> 0.04.
    out = shade([[0, 0, 0], [1e-3, 0, 0]], [UP, UP], lights=[_spot(spot_cutoff=0.0)])
    np.testing.assert_allclose(out, np.array([[0.94] * 3, [AMBIENT_ONLY] * 3]), atol=1e-12)

    # Cutoff 90: a point level with the light has c = 0 >= cos 90 = 0 -> inside, spot = 0^0 = 1.
    # Normal facing the light (-X): n.l = 1 -> 0.94. A point just behind the light's plane
    # (z > 2) has c < 0 -> outside -> 0.04.
    facing = (-1.0, 0, 0)
    out = shade([[1.0, 0, 2.0], [1.0, 0, 2.01]], [facing, facing],
                lights=[_spot(spot_cutoff=90.0)])
    np.testing.assert_allclose(out, np.array([[0.94] * 3, [AMBIENT_ONLY] * 3]), atol=1e-12)


def test_spot_cutoff_180_is_omnidirectional():
    # Behind the spot (above it, normal facing down at it): cutoff 180 -> spot = 1 -> 0.94;
    # the same point with cutoff 90 is outside the cone -> 0.04.
    out180 = shade([0, 0, 4.0], DOWN, lights=[_spot(spot_cutoff=180.0, spot_exponent=50.0)])
    out90 = shade([0, 0, 4.0], DOWN, lights=[_spot(spot_cutoff=90.0)])
    np.testing.assert_allclose(out180, grey(0.94), atol=1e-12)
    np.testing.assert_allclose(out90, grey(AMBIENT_ONLY), atol=1e-12)


# --- two-sided lighting ---------------------------------------------------------------------


@pytest.mark.parametrize(
    "two_sided, axis, expected",
    [
        # One-sided: the back face keeps the front normal +Z.
        (False, UP, 0.84),  # light above: n.l = 1
        (False, DOWN, AMBIENT_ONLY),  # light below: n.l = -1
        # Two-sided: the back face uses -n = -Z.
        (True, UP, AMBIENT_ONLY),
        (True, DOWN, 0.84),
    ],
)
def test_back_face_one_sided_vs_two_sided(two_sided, axis, expected):
    out = shade([0, 0, 0], UP, [True], lights=[ref.light("SUN", axis=axis)],
                scn=ref.scene(two_sided=two_sided))
    np.testing.assert_allclose(out, grey(expected), atol=1e-12)


def test_two_sided_leaves_front_faces_alone():
    out = shade([0, 0, 0], UP, [False], lights=[ref.light("SUN", axis=UP)],
                scn=ref.scene(two_sided=True))
    np.testing.assert_allclose(out, grey(0.84), atol=1e-12)


# --- clamping -------------------------------------------------------------------------------


def test_clamp_on_and_off():
    # Emission (0.5, 0, -1) + 0.84 from the overhead sun = (1.34, 0.84, -0.16).
    mat = ref.material(emission=(0.5, 0.0, -1.0))
    lt = [ref.light("SUN", axis=UP)]
    clamped = shade([0, 0, 0], UP, lights=lt, mat=mat, scn=ref.scene(clamp=True))
    hdr = shade([0, 0, 0], UP, lights=lt, mat=mat, scn=ref.scene(clamp=False))
    np.testing.assert_allclose(clamped, [[1.0, 0.84, 0.0]], atol=1e-12)
    np.testing.assert_allclose(hdr, [[1.34, 0.84, -0.16]], atol=1e-12)


# --- singular cases -------------------------------------------------------------------------


def test_point_light_at_the_shading_point():
    # d = 0: l = 0, so n.l = 0 (no diffuse, f = 0); att = 1/k_c = 1 keeps the light ambient:
    # 0.04 + 0.2 * 0.5 = 0.14. Specular material must not contribute either.
    mat = ref.material(specular=1.0, shininess=0.0)
    lt = ref.light("POINT", position=(0, 0, 0), ambient=0.5)
    out = shade([0, 0, 0], UP, lights=[lt], mat=mat)
    np.testing.assert_allclose(out, grey(0.14), atol=1e-12)

    # Zero denominator (k_c = 0, d = 0): att = 0 by the divide-by-zero = 0 convention.
    lt = ref.light("POINT", position=(0, 0, 0), ambient=0.5, constant=0.0, linear=1.0)
    out = shade([0, 0, 0], UP, lights=[lt], mat=mat)
    np.testing.assert_allclose(out, grey(AMBIENT_ONLY), atol=1e-12)


def test_half_vector_zero():
    # l = -v (sun shining up, viewer axis +Z) with n = -Z so n.l = 1 and f = 1: h = 0 -> s = 0.
    # Diffuse 0.5 * 1 lands, specular is 0^5 = 0 (shininess 5) or 0^0 = 1 (shininess 0).
    scn = ref.scene(**BARE_SCENE)
    lt = [ref.light("SUN", axis=DOWN)]
    for shininess, spec in ((5.0, 0.0), (0.0, 1.0)):
        mat = ref.material(ambient=0.0, diffuse=0.5, specular=1.0, shininess=shininess)
        out = shade([0, 0, 0], DOWN, lights=lt, mat=mat, scn=scn)
        np.testing.assert_allclose(out, grey(0.5 + spec), atol=1e-12)


def test_zero_normal_gets_ambient_only():
    # n = 0 stays 0: no diffuse or specular, light ambient still counts: 0.04 + 0.2*0.5 = 0.14.
    mat = ref.material(specular=1.0, shininess=0.0)
    lt = ref.light("SUN", axis=UP, ambient=0.5)
    for model in ("BLINN", "PHONG"):
        out = shade([0, 0, 0], (0, 0, 0), lights=[lt], mat=mat,
                    scn=ref.scene(specular_model=model))
        assert np.all(np.isfinite(out))
        np.testing.assert_allclose(out, grey(0.14), atol=1e-12)


def test_local_viewer_at_the_point_is_finite():
    # Eye exactly at the point: v = 0, h = normalize(l) = +Z -> n.h = 1 -> specular 1 at any
    # shininess; plus the diffuse 0.8 from the overhead sun (unclamped): 0.8 + 1 = 1.8.
    mat = ref.material(ambient=0.0, specular=1.0, shininess=20.0)
    out = shade([0, 0, 0], UP, eye=(0, 0, 0), lights=[ref.light("SUN", axis=UP)], mat=mat,
                scn=ref.scene(**BARE_SCENE, local_viewer=True))
    np.testing.assert_allclose(out, grey(1.8), atol=1e-12)
