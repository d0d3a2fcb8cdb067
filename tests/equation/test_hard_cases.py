"""Numerical hard cases: every backend — numpy, Geometry Nodes (GOURAUD corners),
Cycles (per pixel) — gives GL's answer, or the documented finite limit, on grazing light,
back faces, h = 0, a light at the shading point, extreme shininess and spot exponents, the
spot cutoff, singular attenuation, degenerate normals and scales, scenes far from the origin
and colours out of range; never a NaN or an infinity. Conventions and error bounds:
``tests/hard_cases``; the table of measured errors: ``tools/hard_case_table.py``."""

from __future__ import annotations

import math

import gl_reference as ref
import hard_cases as hc
import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

CASES = hc.point_cases()
NUMPY_CASES = [c for c in CASES if hc.NUMPY in c.backends]
GN_CASES = [c for c in CASES if hc.GEOMETRY_NODES in c.backends]
RENDERS = hc.renders()


def _ids(items) -> list[str]:
    return [item.name for item in items]


# --- the measurement itself -------------------------------------------------------------------


def test_ulps_are_relative_to_the_reference_with_a_floor():
    expected = np.array([1.0, 0.5, 0.0, 1e-6])
    error = np.spacing(np.float32(1.0)) * np.array([3.0, 1.0, 0.0, 0.0]) + [0, 0, 2**-31, 0]
    got = hc.ulps(error, expected)
    np.testing.assert_allclose(got, [3.0, 2.0, 1.0, 0.0])


def test_a_wrong_or_non_finite_answer_is_caught():
    case = hc.case_by_name("spot_exponent_128")
    setup = case.world_setup()
    points, normals = case.world_points()
    back = np.zeros(len(points), bool)
    good = hc.run_numpy(setup, points, normals, back)
    assert hc.measure("x", "numpy", setup, points, normals, back, good).ok
    assert not hc.measure("x", "numpy", setup, points, normals, back, good + 5e-5).ok
    bad = good.copy()
    bad[3, 1] = np.nan
    measured = hc.measure("x", "numpy", setup, points, normals, back, bad)
    assert not measured.ok and measured.nonfinite == 1


def test_the_reference_follows_the_documented_conventions():
    """The float64 reference has the finite results the backends are held to where GL is
    singular: att = 0 for a zero denominator, normalize(0) = 0, n·h = 0 at h = 0."""
    material = ref.material(emission=0.1, ambient=0.2, diffuse=0.8, specular=0.5,
                            shininess=0.0)
    scene = ref.scene(global_ambient=0.5, clamp=False)
    base = 0.1 + 0.2 * 0.5
    at_light = ref.light("POINT", position=(0.0, 0.0, 0.0), constant=0.0, quadratic=1.0,
                         ambient=1.0)
    p = np.zeros((1, 3))
    n = np.array([[0.0, 0.0, 1.0]])
    kwargs = dict(eye=np.array([0.0, 0.0, 5.0]), view_axis=np.array([0.0, 0.0, 1.0]),
                  material=material, scene=scene)
    np.testing.assert_allclose(ref.shade(p, n, [False], lights=[at_light], **kwargs), base)
    sun = ref.light("SUN", axis=(0.0, 0.0, 1.0), ambient=0.3)
    np.testing.assert_allclose(ref.shade(p, np.zeros((1, 3)), [False], lights=[sun], **kwargs),
                               base + 0.2 * 0.3)
    opposite = ref.light("SUN", axis=(0.0, 0.0, -1.0))
    down = np.array([[0.0, 0.0, -1.0]])
    # h = 0: n·h = 0, and 0^0 = 1 with shininess 0: the specular factor is f_i = 1.
    np.testing.assert_allclose(ref.shade(p, down, [False], lights=[opposite], **kwargs),
                               base + 0.8 + 0.5)
    shiny = dict(kwargs, material=dict(material, shininess=16.0))
    np.testing.assert_allclose(ref.shade(p, down, [False], lights=[opposite], **shiny),
                               base + 0.8)


@pytest.mark.parametrize("name, check", [
    # f_i steps: points on both sides of the light's plane, lit and unlit.
    ("grazing_point_s0", lambda e: np.ptp(e[:, 2]) > 0.5),
    # h = 0 with shininess 0: emission + ambient + diffuse + the full specular s_m·s_l.
    ("h_zero_sun_s0", lambda e: np.allclose(e[0], np.minimum(
        np.array([0.05, 0.07, 0.09]) + 0.5 * np.array([0.8, 0.6, 0.4])
        + np.array([0.5, 0.54, 0.56]), 1.0), atol=1e-12)),
    # Lit to saturation at every d > 0 but the farthest, the documented 0 at d = 0.
    ("d_to_zero_quadratic", lambda e: np.all(e[1:-1, 0] == 1.0) and np.all(e[-1] == 0.0)),
    ("spot_cutoff_90_e0", lambda e: np.ptp(e[:, 0]) > 0.3),
    ("spot_cutoff_89.999_e0", lambda e: np.ptp(e[:, 0]) > 0.3),
    ("overflow_noclamp", lambda e: e.max() > 2.0),
    ("overflow_to_inf_noclamp", lambda e: e.max() > 1e38),
    ("zero_normal", lambda e: np.allclose(e, e[0])),
    ("shininess_10000", lambda e: 0.01 < np.median(np.ptp(e, axis=0)) and e.max() > 0.9),
])
def test_cases_exercise_what_they_are_named_after(name, check):
    case = hc.case_by_name(name)
    setup = case.world_setup()
    points, normals = case.world_points()
    assert check(hc.reference(setup, points, normals, np.zeros(len(points), bool)))


# --- the backends on the hard cases ------------------------------------------------------------


@pytest.mark.parametrize("case", NUMPY_CASES, ids=_ids(NUMPY_CASES))
def test_numpy_backend(case):
    measured = hc.run_numpy_case(case)
    print(measured)
    assert measured.ok, measured


@pytest.mark.parametrize("case", GN_CASES, ids=_ids(GN_CASES))
def test_geometry_nodes(gl, case):
    measured = hc.run_geometry_nodes_case(case)
    print(measured)
    assert measured.ok, measured


@pytest.mark.parametrize("spec", RENDERS, ids=_ids(RENDERS))
def test_cycles(gl, spec):
    results = hc.run_render(spec)
    assert results
    for measured in results:
        print(measured)
    failed = [m for m in results if not m.ok]
    assert not failed, "\n".join(map(str, failed))


@pytest.mark.parametrize("view", [False, True], ids=["light_vector", "view_vector"])
def test_cycles_far_from_the_origin(gl, view):
    """The same arrangement translated by 0, 1e3, 1e4, 1e5: the error grows linearly with
    the offset (float32 hit points), within the documented bound; the shader's own
    arithmetic adds nothing (the reference at Cycles' reported hit point)."""
    total, shading, hit = hc.run_far_renders(view)
    for t, s, h in zip(total, shading, hit, strict=True):
        print(t)
        print(f"  hit point off by {h:.3g} ULPs of |P|; at the reported hit point: {s}")
    assert all(m.ok for m in total), "\n".join(str(m) for m in total if not m.ok)
    assert total[0].max_abs <= hc.TOLERANCE
    if view:  # eye − P of two float32 values within a factor 2 is exact (Sterbenz)
        assert all(s.ok and s.max_abs <= hc.TOLERANCE for s in shading)
    # Growth ≈ offset · 2⁻²⁴ · C: measured C ≤ 10 for both vectors (docs/numbers.md, Hard cases).
    for offset, m in zip(hc.OFFSETS[1:], total[1:], strict=True):
        assert m.max_abs <= 16.0 * offset * np.linalg.norm(hc.OFFSET_DIRECTION) * hc.EPS32


def test_gouraud_seam(gl):
    """Two adjacent faces sharing a vertex give it one colour (GOURAUD, smooth shading), and
    rendered pixels on both sides of the shared edges converge to it."""
    seam = hc.run_seam()
    print(seam)
    assert seam.corner_spread == 0.0
    assert seam.corner_error <= hc.TOLERANCE
    assert seam.interpolation_error <= hc.TOLERANCE
    assert seam.vertex_excess <= hc.TOLERANCE
    assert seam.faces_near_centre >= 4 and seam.pixels > 300


# --- property-based: random lights, materials, normals and positions ---------------------------

EDGE_COLORS = [0.0, 1e-3, 0.5, 1.0, 7.0, 1e9]
EDGE_K = [0.0, 1e-9, 1e-3, 0.5, 1.0, 1e3, 1e9]
EDGE_SHININESS = [0.0, 1e-3, 1.0, 128.0, 1000.0, 1e4, 1e5]
EDGE_EXPONENT = [0.0, 1e-3, 1.0, 128.0, 1e4]
EDGE_CUTOFF = [0.5, 89.999, 90.0, 180.0]

color_value = st.one_of(st.sampled_from(EDGE_COLORS), st.floats(0.0, 1.0))
color = st.tuples(color_value, color_value, color_value)
coordinate = st.floats(-2.0, 2.0)
vector = st.tuples(coordinate, coordinate, coordinate)
direction = vector.filter(lambda v: np.linalg.norm(v) > 1e-3)


@st.composite
def gl_lights(draw, points: np.ndarray, kinds=("POINT", "SPOT", "SUN"), edge_k=EDGE_K,
              colors=color, cutoffs=EDGE_CUTOFF):
    kind = draw(st.sampled_from(kinds))
    where = draw(st.sampled_from(["free", "at_point", "near_point"]))
    position = points.mean(axis=0) + np.array(draw(vector)) * 2.0
    if where != "free":  # exactly at a shading point, or just resolvably near one
        position = points[draw(st.integers(0, len(points) - 1))].copy()
        if where == "near_point":
            position = position + hc.unit(draw(direction)) * 1e-5 * max(
                1.0, float(np.abs(position).max()))
    k = [draw(st.one_of(st.sampled_from(edge_k), st.floats(0.0, 2.0))) for _ in range(3)]
    return ref.light(kind, position=position, axis=np.array(draw(direction)),
                     ambient=draw(colors), diffuse=draw(colors), specular=draw(colors),
                     constant=k[0], linear=k[1], quadratic=k[2],
                     spot_cutoff=draw(st.one_of(st.sampled_from(cutoffs),
                                                st.floats(1.0, 89.0)))
                     if kind == "SPOT" else 180.0,
                     spot_exponent=draw(st.one_of(st.sampled_from(EDGE_EXPONENT),
                                                  st.floats(0.0, 64.0)))
                     if kind == "SPOT" else 0.0)


def _f32(x) -> np.ndarray:
    return np.asarray(x, dtype=np.float32).astype(np.float64)


@st.composite
def shading_problem(draw, count: int = 24):
    seed = draw(st.integers(0, 2**31 - 1))
    rng = np.random.default_rng(seed)
    offset = draw(st.sampled_from([0.0, 0.0, 1e2, 1e4])) * hc.OFFSET_DIRECTION
    # float32 positions, as a renderer holds them (far-from-origin rounding: the far cases)
    points = _f32(rng.uniform(-1.5, 1.5, (count, 3)) + offset)
    normals = rng.normal(size=(count, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    normals[rng.random(count) < 0.1] = 0.0  # zero normals
    lights = draw(st.lists(gl_lights(points), min_size=1, max_size=4))
    material = ref.material(
        emission=draw(color), ambient=draw(color), diffuse=draw(color), specular=draw(color),
        shininess=draw(st.one_of(st.sampled_from(EDGE_SHININESS), st.floats(0.0, 200.0))))
    scene = ref.scene(global_ambient=draw(color), local_viewer=draw(st.booleans()),
                      two_sided=draw(st.booleans()),
                      specular_model=draw(st.sampled_from(["BLINN", "PHONG"])),
                      clamp=draw(st.booleans()))
    back = rng.random(count) < 0.5
    eye = np.array(draw(vector)) * 3.0
    view_axis = np.array(draw(direction))
    # Every value as Blender holds it: float32 (a shininess of 1e-100 is 0 there).
    lights = [{k: _f32(v) if k != "type" else v for k, v in lt.items()} for lt in lights]
    material = {k: _f32(v) for k, v in material.items()}
    scene = {k: _f32(v) if k == "global_ambient" else v for k, v in scene.items()}
    setup = hc.Setup(lights, material, scene, _f32(eye + offset), view_axis)
    return setup, points, normals, back


@settings(max_examples=300, deadline=None)
@given(problem=shading_problem())
def test_numpy_backend_property(problem):
    setup, points, normals, back = problem
    got = hc.run_numpy(setup, points, normals, back)
    measured = hc.measure("random", hc.NUMPY, setup, points, normals, back, got)
    assert measured.ok, measured


# Geometry Nodes: a few random triangles per example (not shrunk: a failing Blender example
# is reported as drawn, in a second). Colours in (0, 1e-4] are left to the deterministic
# cases (values_near_0_and_1, tiny_coefficients).
gn_color_value = st.one_of(st.sampled_from([0.0, 0.5, 1.0, 7.0, 1e9]), st.floats(0.01, 1.0))
gn_color = st.tuples(gn_color_value, gn_color_value, gn_color_value)


@st.composite
def geometry_problem(draw):
    rng = np.random.default_rng(draw(st.integers(0, 2**31 - 1)))
    count = 6
    points = rng.uniform(-1.0, 1.0, (count, 3))
    normals = rng.normal(size=(count, 3))
    lights = draw(st.lists(gl_lights(points, edge_k=[0.0, 0.5, 1.0, 1e3, 1e9], colors=gn_color,
                                     cutoffs=[1.0, 90.0, 180.0]), min_size=1, max_size=3))
    material = ref.material(
        emission=draw(gn_color), ambient=draw(gn_color), diffuse=draw(gn_color),
        specular=draw(gn_color),
        shininess=draw(st.one_of(st.sampled_from([0.0, 1.0, 128.0, 1e4]),
                                 st.floats(0.01, 100.0))))
    scene = ref.scene(global_ambient=draw(gn_color), local_viewer=draw(st.booleans()),
                      two_sided=draw(st.booleans()),
                      specular_model=draw(st.sampled_from(["BLINN", "PHONG"])),
                      clamp=draw(st.booleans()))
    scale = draw(st.sampled_from([(1.0, 1.0, 1.0), (1.5, 0.5, 2.0), (-1.0, 1.0, 1.0),
                                  (0.01, 1.0, 3.0)]))
    rotation = tuple(draw(st.floats(-180.0, 180.0)) for _ in range(3))
    view_axis = tuple(hc.unit(draw(direction)))
    return hc.Case("random", "random", lights, material, scene, points, normals,
                   eye=tuple(np.array(draw(vector)) * 3.0 + (0.0, 0.0, 4.0)),
                   view_axis=view_axis, rotation_deg=rotation, scale=scale)


@settings(max_examples=10, deadline=None, phases=[Phase.explicit, Phase.reuse, Phase.generate],
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(case=geometry_problem())
def test_geometry_nodes_property(gl, case):
    hc.reset_blender()
    measured = hc.run_geometry_nodes_case(case)
    assert measured.ok, measured


def test_every_issue_item_has_a_case():
    """The issue's list, by the case names that carry each item."""
    names = {c.name for c in CASES} | {r.name for r in RENDERS}
    wanted = [
        "grazing_point_s0", "grazing_sun", "back_faces_one_sided", "two_sided", "h_zero_sun_s0",
        "h_zero_local", "l_parallel_n", "v_parallel_n", "light_at_vertex", "light_inside_sphere",
        *(f"shininess_{s:g}" for s in hc.SHININESS_SWEEP), "spot_exponent_0",
        "spot_exponent_128", "spot_cutoff_edge", "spot_cutoff_90_e0", "spot_cutoff_89.999_e0",
        "spot_cutoff_180", "attenuation_000", "d_to_zero_quadratic", "huge_coefficients",
        "tiny_coefficients", "zero_normal", "non_unit_normals", "zero_area_faces",
        "scale_nonuniform", "scale_mirrored", *(f"far_light_{o:g}" for o in hc.OFFSETS),
        *(f"far_view_{o:g}" for o in hc.OFFSETS), "overflow_clamp", "overflow_noclamp",
        "huge_light_colours", "tiny_light_colours", "values_near_0_and_1"]
    assert not [n for n in wanted if n not in names]
    assert math.isclose(max(hc.OFFSETS), 1e5)
