"""Bounds of the expression graph (``node_groups/equation/bounds.py``), what light culling
drops lights by: every operation of ``expr`` has a rule, each rule holds every value the
numpy evaluator computes on inputs in the ranges, a light's bound is at least what the
float64 reference (written from the spec) gives anywhere in the box, for every normal and
view, and it is as tight as culling needs (the cosines' 1, the attenuation at the nearest
point, exactly 0 for a spot cone that misses). Needs no Blender."""

from __future__ import annotations

import math

import gl_reference as ref
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from load_model import node_groups
from test_backend_coverage import FLOATS, VECTORS, _operations
from test_numpy_backend import _model_light, color, gl_light

node_groups()
from node_groups.equation import bounds, model, numpy_backend  # noqa: E402
from node_groups.equation import expr as pure_expr  # noqa: E402


def test_every_operation_has_a_bound_rule() -> None:
    assert set(pure_expr.FLOAT_OPS) <= set(bounds.FLOAT_RULES)
    assert set(pure_expr.VECTOR_OPS) | {pure_expr.CLAMP01} <= set(bounds.VECTOR_RULES)


def _samples(rng: np.random.Generator, low: np.ndarray, high: np.ndarray, count: int):
    """Points of the box [low, high], its corners first."""
    corners = np.array([[(high if (k >> i) & 1 else low)[i] for i in range(len(low))]
                        for k in range(2 ** len(low))])
    return np.concatenate([corners, rng.uniform(low, high, (count, len(low)))])


@pytest.mark.parametrize("seed", range(40))
def test_each_rule_holds_what_numpy_computes(seed: int) -> None:
    rng = np.random.default_rng(seed)
    env, samples = {}, {}
    for name in FLOATS:
        lo, hi = np.sort(rng.choice([0.0, 1.0, -1.0, 2.5]) + rng.uniform(-2, 2, 2))
        if rng.random() < 0.2:
            lo = hi  # a point
        env[name] = bounds.Interval(lo, hi)
        samples[name] = _samples(rng, np.array([lo]), np.array([hi]), 200)[:, 0]
    for name in VECTORS:
        low = rng.uniform(-2, 2, 3)
        high = low + rng.uniform(0, 2, 3) * (rng.random() < 0.8)
        env[name] = bounds.box(low, high)
        samples[name] = _samples(rng, low, high, 200)
    count = min(len(v) for v in samples.values())
    values = {k: v[:count] for k, v in samples.items()}
    for key, e in _operations(pure_expr).items():
        (bound,) = bounds.bounds([e], env)
        (got,) = numpy_backend.evaluate([e], values, dtype=np.float64)
        if isinstance(bound, bounds.Interval):
            intervals = [bound]
            got = got[:, None]
        else:
            intervals = list(bound.box)
            lengths = np.linalg.norm(got, axis=1)
            assert np.all(lengths >= bound.norm.lo - 1e-9), key
            assert np.all(lengths <= bound.norm.hi + 1e-9), key
        for i, interval in enumerate(intervals):
            assert np.all(got[:, i] >= interval.lo - 1e-9), (key, interval, got[:, i].min())
            assert np.all(got[:, i] <= interval.hi + 1e-9), (key, interval, got[:, i].max())


def _unit_rows(rng: np.random.Generator, count: int) -> np.ndarray:
    v = rng.normal(size=(count, 3))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


@settings(max_examples=80, deadline=None)
@given(light=gl_light(), ambient=color, diffuse=color, specular=color,
       shininess=st.sampled_from([0.0, 1.0, 16.0, 128.0]),
       specular_model=st.sampled_from(["BLINN", "PHONG"]), seed=st.integers(0, 2**31))
def test_a_lights_bound_holds_the_reference_anywhere_in_the_box(
        light, ambient, diffuse, specular, shininess, specular_model, seed):
    rng = np.random.default_rng(seed)
    low = rng.uniform(-3, 3, 3)
    high = low + rng.uniform(0, 1.5, 3)
    material = ref.material(ambient=np.array(ambient), diffuse=np.array(diffuse),
                            specular=np.array(specular), shininess=shininess,
                            emission=np.zeros(3))
    scene = ref.scene(specular_model=specular_model, clamp=False, global_ambient=np.zeros(3))
    points = _samples(rng, low, high, 56)
    normals = _unit_rows(rng, len(points))
    largest = max(float(ref.shade(points, normals, np.zeros(len(points), bool),
                                  eye=np.zeros(3), view_axis=view, lights=[light],
                                  material=material, scene=scene).max())
                  for view in _unit_rows(rng, 8))
    lit = _model_light(light)
    (bound,) = bounds.light_term_bounds(
        lit.features, model.MaterialFeatures(specular=True, shininess=True),
        model.SceneFeatures(specular_model=specular_model), [lit.values],
        {k: material[k] for k in ("ambient", "diffuse", "specular", "shininess")}, low, high)
    assert largest <= bound * (1 + 1e-9) + 1e-12


def _bound(light: dict, low, high, specular_model: str = "BLINN") -> float:
    lit = _model_light(light)
    (bound,) = bounds.light_term_bounds(
        lit.features, model.MaterialFeatures(specular=True, shininess=True),
        model.SceneFeatures(specular_model=specular_model), [lit.values],
        {"ambient": (0.2,) * 3, "diffuse": (0.8, 0.5, 0.1), "specular": (0.5,) * 3,
         "shininess": 16.0}, low, high)
    return bound


def test_the_bound_is_the_sum_of_the_colours_with_every_cosine_at_one():
    sun = ref.light("SUN", axis=np.array([0.0, 0.0, 1.0]), ambient=np.full(3, 0.5),
                    diffuse=np.ones(3), specular=np.ones(3))
    for specular_model in ("BLINN", "PHONG"):
        assert _bound(sun, (-1, -1, -1), (1, 1, 1), specular_model) == pytest.approx(
            0.2 * 0.5 + 0.8 + 0.5, rel=1e-12)


def test_the_attenuation_is_the_one_at_the_nearest_point():
    point = ref.light("POINT", position=np.array([0.0, 0.0, 5.0]), diffuse=np.ones(3),
                      specular=np.zeros(3), constant=0.5, linear=0.25, quadratic=10.0)
    nearest = 5.0 - 1.0
    assert _bound(point, (-1, -1, -1), (1, 1, 1)) == pytest.approx(
        0.8 / (0.5 + 0.25 * nearest + 10.0 * nearest**2), rel=1e-9)


def test_a_spot_cone_that_misses_the_box_bounds_to_zero_and_one_that_touches_does_not():
    # A spot of cutoff 15°, 5 above the centre of a box that spans 20.3° around the
    # downward direction seen from it: aimed down, then tilted 60° aside.
    spot = dict(position=np.array([0.0, 0.0, 5.0]), diffuse=np.ones(3), spot_cutoff=15.0,
                spot_exponent=2.0)
    down = ref.light("SPOT", axis=np.array([0.0, 0.0, 1.0]), **spot)  # shines along -Z
    assert _bound(down, (-1, -1, -1), (1, 1, 1)) > 0.0
    aside = ref.light("SPOT", axis=np.array([math.sin(math.radians(60)), 0.0,
                                             math.cos(math.radians(60))]), **spot)
    assert _bound(aside, (-1, -1, -1), (1, 1, 1)) == 0.0


def test_a_term_added_to_the_model_is_bounded_with_no_change_to_the_bounds(monkeypatch):
    sun = ref.light("SUN", axis=np.array([0.0, 0.0, 1.0]), diffuse=np.ones(3),
                    specular=np.zeros(3))
    before = _bound(sun, (-1, -1, -1), (1, 1, 1))
    original = model.light_term
    monkeypatch.setattr(model, "light_term",
                        lambda *a, **k: original(*a, **k) + (0.25, 0.25, 0.25))
    caches = (bounds._light_term, bounds._light_term_bounds)
    for cache in caches:
        cache.cache_clear()
    try:
        after = _bound(sun, (-1, -1, -1), (1, 1, 1))
    finally:
        monkeypatch.undo()
        for cache in caches:
            cache.cache_clear()
    assert after == pytest.approx(before + 0.25, rel=1e-12)


@settings(max_examples=20, deadline=None)
@given(lights=st.lists(gl_light(), min_size=2, max_size=6))
def test_lights_bounded_together_get_the_bounds_they_get_alone(lights):
    material = {"ambient": (0.2,) * 3, "diffuse": (0.8, 0.5, 0.1), "specular": (0.5,) * 3,
                "shininess": 16.0}
    args = (model.MaterialFeatures(specular=True, shininess=True), model.SceneFeatures())
    for kind in ("POINT", "SPOT", "SUN"):
        same = [_model_light(light) for light in lights if light["type"] == kind]
        if not same:
            continue
        together = bounds.light_term_bounds(same[0].features, *args, [lit.values for lit in same],
                                            material, (-1, -1, -1), (1, 2, 1))
        alone = [bounds.light_term_bounds(lit.features, *args, [lit.values], material,
                                          (-1, -1, -1), (1, 2, 1))[0] for lit in same]
        np.testing.assert_allclose(together, alone, rtol=1e-12)


@settings(max_examples=20, deadline=None)
@given(lights=st.lists(gl_light(), min_size=1, max_size=4),
       shifts=st.lists(st.tuples(*[st.floats(-6.0, 6.0)] * 3), min_size=2, max_size=5),
       diffuse=st.floats(0.0, 1.0))
def test_materials_bounded_together_get_the_bounds_they_get_alone(lights, shifts, diffuse):
    """One evaluation for several materials, each over its own box (how a pass culls every
    material), gives each the bounds it gets on its own."""
    args = (model.MaterialFeatures(specular=True, shininess=True), model.SceneFeatures())
    materials = [({"ambient": (0.2,) * 3, "diffuse": (diffuse, 0.5, 0.1 * k),
                   "specular": (0.5,) * 3, "shininess": 4.0 + k},
                  np.array(shift) - 1.0, np.array(shift) + (1.0, 2.0, 0.5))
                 for k, shift in enumerate(shifts)]
    for kind in ("POINT", "SPOT", "SUN"):
        same = [_model_light(light) for light in lights if light["type"] == kind]
        if not same:
            continue
        values = [lit.values for lit in same]
        together = bounds.light_term_bounds_per_material(same[0].features, *args, values,
                                                         materials)
        alone = [bounds.light_term_bounds(same[0].features, *args, values, *material)
                 for material in materials]
        np.testing.assert_allclose(together, alone, rtol=1e-12)
