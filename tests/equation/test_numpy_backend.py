"""The numpy backend of the expression graph against the float64 reference written from
the spec: random lights, materials, normals and positions (hypothesis), every light type
and both specular models, in float64 (exact to rounding) and float32 (the renderer's
precision). Needs no Blender."""

from __future__ import annotations

import gl_reference as ref
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from load_model import node_groups

node_groups()
from node_groups.equation import model, numpy_shading  # noqa: E402

unit = st.floats(0.0, 1.0)
color = st.tuples(unit, unit, unit)
coordinate = st.floats(-5.0, 5.0)
point = st.tuples(coordinate, coordinate, coordinate)
direction = point.filter(lambda v: np.linalg.norm(v) > 1e-3)


@st.composite
def gl_light(draw):
    kind = draw(st.sampled_from(["POINT", "SPOT", "SUN"]))
    return ref.light(
        kind, position=np.array(draw(point)), axis=np.array(draw(direction)),
        ambient=np.array(draw(color)), diffuse=np.array(draw(color)),
        specular=np.array(draw(color)), constant=draw(st.floats(0.1, 2.0)),
        linear=draw(st.floats(0.0, 1.0)), quadratic=draw(st.floats(0.0, 1.0)),
        spot_cutoff=draw(st.floats(1.0, 90.0)) if kind == "SPOT" else 180.0,
        spot_exponent=draw(st.sampled_from([0.0, 1.0, 7.5, 128.0])) if kind == "SPOT" else 0.0)


def _model_light(light: dict) -> numpy_shading.Light:
    kind = light["type"]
    features = model.LightFeatures(
        kind, ambient=True, attenuation=None if kind == "SUN" else (True, True, True),
        cone=kind == "SPOT", spot_exponent=kind == "SPOT")
    axis = light["axis"] / np.linalg.norm(light["axis"])
    values = {"position": light["position"], "axis": axis, "ambient": light["ambient"],
              "diffuse": light["diffuse"], "specular": light["specular"],
              "constant_attenuation": light["constant"], "linear_attenuation": light["linear"],
              "quadratic_attenuation": light["quadratic"],
              "cos_cutoff": np.cos(np.radians(light["spot_cutoff"])),
              "spot_exponent": light["spot_exponent"]}
    return numpy_shading.Light(features, values)


def _compare(lights, material, scene, positions, normals, eye, view_axis, dtype):
    expected = ref.shade(positions, normals, np.zeros(len(positions), bool), eye=eye,
                         view_axis=view_axis, lights=lights, material=material, scene=scene)
    unit_normals = normals / np.linalg.norm(normals, axis=1, keepdims=True)
    features = model.SceneFeatures(local_viewer=scene["local_viewer"],
                                   specular_model=scene["specular_model"], clamp=scene["clamp"])
    got = numpy_shading.shade(
        positions, unit_normals, [_model_light(light) for light in lights],
        model.MaterialFeatures(emission=True, specular=True, shininess=True),
        {k: material[k] for k in ("emission", "ambient", "diffuse", "specular", "shininess")},
        features, global_ambient=scene["global_ambient"],
        eye=eye, view_axis=view_axis / np.linalg.norm(view_axis), dtype=dtype)
    assert np.isfinite(got).all()
    return np.abs(got - expected).max()


@settings(max_examples=60, deadline=None)
@given(lights=st.lists(gl_light(), min_size=1, max_size=9),
       diffuse=color, specular=color, shininess=st.sampled_from([0.0, 1e-3, 1.0, 13.7, 128.0]),
       local_viewer=st.booleans(), specular_model=st.sampled_from(["BLINN", "PHONG"]),
       clamp=st.booleans(), seed=st.integers(0, 2**31))
def test_numpy_backend_matches_reference(lights, diffuse, specular, shininess, local_viewer,
                                         specular_model, clamp, seed):
    rng = np.random.default_rng(seed)
    positions = rng.uniform(-2, 2, (64, 3))
    normals = rng.normal(size=(64, 3))
    material = ref.material(diffuse=np.array(diffuse), specular=np.array(specular),
                            shininess=shininess, emission=np.array([0.01, 0.02, 0.03]))
    scene = ref.scene(local_viewer=local_viewer, specular_model=specular_model, clamp=clamp)
    eye, view_axis = np.array([0.3, -6.0, 1.0]), np.array([0.1, -1.0, 0.2])
    error64 = _compare(lights, material, scene, positions, normals, eye, view_axis, np.float64)
    scale = max(1.0, float(np.abs(ref.shade(
        positions, normals, np.zeros(64, bool), eye=eye, view_axis=view_axis, lights=lights,
        material=material, scene=scene)).max()))
    assert error64 <= 1e-9 * scale
    error32 = _compare(lights, material, scene, positions, normals, eye, view_axis, np.float32)
    assert error32 <= 2e-5 * scale


@pytest.mark.parametrize("chunk", [7, 1000])
def test_chunking_does_not_change_the_result(chunk):
    rng = np.random.default_rng(1)
    lights = [ref.light("POINT", position=np.array([1.0, -2, 1]), quadratic=0.1),
              ref.light("SUN", axis=np.array([0.0, -1, 1]))]
    positions, normals = rng.uniform(-1, 1, (100, 3)), rng.normal(size=(100, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    args = ([_model_light(light) for light in lights], model.MaterialFeatures(),
            {"ambient": (0.2,) * 3, "diffuse": (0.8,) * 3}, model.SceneFeatures())
    whole = numpy_shading.shade(positions, normals, *args, chunk=100)
    parts = numpy_shading.shade(positions, normals, *args, chunk=chunk)
    np.testing.assert_array_equal(whole, parts)


def test_shade_evaluates_the_models_material_color(monkeypatch):
    """A term added to ``model.material_color`` reaches numpy with no change there."""
    lights = [_model_light(ref.light("SUN", axis=np.array([0.0, 0.3, 1.0])))]
    positions, normals = np.zeros((4, 3)), np.tile([0.0, 0.0, 1.0], (4, 1))
    args = (lights, model.MaterialFeatures(), {"ambient": (0.2,) * 3, "diffuse": (0.3,) * 3},
            model.SceneFeatures(clamp=False))
    before = numpy_shading.shade(positions, normals, *args, dtype=np.float64)
    original = model.material_color
    monkeypatch.setattr(model, "material_color",
                        lambda *a, **k: original(*a, **k) + (0.25, 0.5, 0.125))
    after = numpy_shading.shade(positions, normals, *args, dtype=np.float64)
    np.testing.assert_allclose(after - before, np.tile([0.25, 0.5, 0.125], (4, 1)))


def test_a_label_belongs_to_the_group_build_that_gave_it() -> None:
    """A node shared by two graphs (hash-consing) keeps no label from the first one's build
    in the second: a label is the group build's, not the node's."""
    from node_groups.equation import expr

    shared = expr.length(expr.input_("to_light", expr.VECTOR))

    @expr.labels_scoped
    def labels_it() -> str | None:
        expr.labelled(shared, "d")
        expr.labelled(shared, "distance")  # the first label given wins
        return expr.label_of(shared)

    @expr.labels_scoped
    def uses_it() -> str | None:
        return expr.label_of(expr.length(expr.input_("to_light", expr.VECTOR)))

    assert labels_it() == "d"
    assert uses_it() is None
