"""A light counts exactly when Cycles lets it light the scene in the view layer and at the
frame being rendered.

Each case renders the same scene with Cycles' own Lambert materials and with the GL look,
which agree by construction (tests/support/lambert.py), and also Cycles without the light in
question, to show that the case really is one where the light does or does not count.
"""

from __future__ import annotations

import random

import bpy
import exact_render
import lambert
import numpy as np
import pytest
from light_visibility import (
    _judge,
    _scene,
)


def _collection(name: str, parent: bpy.types.Collection | None = None) -> bpy.types.Collection:
    collection = bpy.data.collections.new(name)
    (parent or bpy.context.scene.collection).children.link(collection)
    return collection


def _move(obj: bpy.types.Object, collection: bpy.types.Collection) -> None:
    for old in list(obj.users_collection):
        old.objects.unlink(obj)
    collection.objects.link(obj)


def _layer(name: str) -> bpy.types.LayerCollection:
    return bpy.context.view_layer.layer_collection.children[name]


def _excluded(probe):
    _move(probe, _collection("Lights"))
    _layer("Lights").exclude = True


def _render_disabled(probe):
    _move(probe, _collection("Lights"))
    bpy.data.collections["Lights"].hide_render = True


def _nested_in_excluded(probe):
    _move(probe, _collection("Inner", _collection("Outer")))
    _layer("Outer").exclude = True


def _also_in_a_shown_collection(probe):
    _excluded(probe)
    _collection("Shown").objects.link(probe)


def _hidden(probe):
    probe.hide_render = True


def _diffuse_rays_off(probe):
    """Alone: with a second light, one Cycles sample picks one of them, and a pick of the
    probe then gives nothing, which is noise, not the answer."""
    bpy.data.objects.remove(bpy.data.objects["Key"])
    probe.visible_diffuse = False


def _camera_rays_off(probe):
    probe.visible_camera = False


CASES = {  # case: whether Cycles lets the probe light the quad
    "shown": (lambda probe: None, True),
    "hidden": (_hidden, False),
    "excluded collection": (_excluded, False),
    "render-disabled collection": (_render_disabled, False),
    "nested in an excluded collection": (_nested_in_excluded, False),
    "also in a shown collection": (_also_in_a_shown_collection, True),
    "diffuse rays off": (_diffuse_rays_off, False),
    "camera rays off": (_camera_rays_off, True),
}




@pytest.mark.parametrize("case", list(CASES))
def test_light_counts_as_cycles_counts_it(gl, case):
    scene, probe = _scene()
    arrange, lit = CASES[case]
    arrange(probe)
    _judge(scene, probe, lit)


@pytest.mark.parametrize("rendered", ["Without", "With"])
def test_light_only_on_another_view_layer(gl, rendered):
    """Two view layers: the probe's collection is excluded from 'Without', included in
    'With'. One look serves both: each layer renders as Cycles renders it."""
    scene, probe = _scene()
    _move(probe, _collection("Lights"))
    first = scene.view_layers[0]
    first.name = "Without"
    second = scene.view_layers.new("With")
    first.layer_collection.children["Lights"].exclude = True
    for layer in scene.view_layers:
        layer.use = layer.name == rendered
        layer.use_pass_position = layer.use_pass_normal = True
    _judge(scene, probe, rendered == "With")
    assert second.layer_collection.children["Lights"].exclude is False


@pytest.mark.parametrize("hidden_first", [True, False])
def test_keyed_hide_render_follows_the_frame(gl, hidden_first):
    """``hide_render`` keyed on (or off) at frame 2: an animation render (no editing handler
    runs, as on a farm without the add-on) shows the probe exactly on the frames Cycles
    does."""
    scene, probe = _scene()
    for frame, hidden in ((1, hidden_first), (2, not hidden_first)):
        probe.hide_render = hidden
        probe.keyframe_insert("hide_render", frame=frame)
    scene.frame_set(1)
    cycles = [exact_render.render_animation_frame(scene, frame) for frame in (1, 2)]
    brighter = cycles[0].color.sum() > cycles[1].color.sum()
    assert brighter != hidden_first  # the probe lights exactly the frame it is shown
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    for frame, expected in zip((1, 2), cycles, strict=True):
        lambert.assert_same_image(exact_render.render_animation_frame(scene, frame), expected)


def test_negative_power_subtracts_as_in_cycles(gl, capfd):
    """Cycles takes a light of negative power away; GL does not clamp light colours, so the
    look's negative colour subtracts the same, with no warning. Alone: one Cycles sample
    picks among lights by the size of their light, so beside a positive light its
    negative one is exact only on average."""
    scene, probe = _scene()
    bpy.data.objects.remove(bpy.data.objects["Key"])
    probe.data.energy = -300.0
    capfd.readouterr()
    _judge(scene, probe, True)
    assert "negative power" not in capfd.readouterr().out


def test_light_linking_is_named_once(gl, capfd):
    """Light linking, which the look cannot follow: a warning per light, once, however many
    times the light is instanced."""
    scene, probe = _scene()
    if not hasattr(probe, "light_linking"):
        pytest.skip("this Blender has no light linking")
    probe.light_linking.receiver_collection = _collection("Receivers")
    lamps = bpy.data.collections.new("Lamps")
    lamps.objects.link(probe)
    for name in ("Lamp Instance", "Another Instance"):
        instancer = bpy.data.objects.new(name, None)
        instancer.instance_type, instancer.instance_collection = "COLLECTION", lamps
        scene.collection.objects.link(instancer)
    capfd.readouterr()
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    out = capfd.readouterr().out
    assert out.count("'Probe' uses light linking") == 1, out


def test_fuzz_visibility_combinations(gl):
    """Random (seeded) collection nestings, exclusions, render switches and keyed
    ``hide_render`` of the probe: every animation-rendered frame equals Cycles'."""
    rng = random.Random(20261216)
    scene, probe = _scene()
    probe.data.energy, energy = 0.0, probe.data.energy
    unlit = exact_render.render(scene)
    probe.data.energy = energy
    outer = _collection("Outer")
    inner, side = _collection("Inner", outer), _collection("Side")
    outcomes = set()
    for round_ in range(5):
        for collection in (outer, inner, side):
            collection.hide_render = rng.random() < 0.3
        for name in ("Outer", "Side"):
            _layer(name).exclude = rng.random() < 0.3
        _layer("Outer").children["Inner"].exclude = rng.random() < 0.3
        homes = rng.sample([scene.collection, outer, inner, side], rng.randint(1, 2))
        _move(probe, homes[0])
        for home in homes[1:]:
            home.objects.link(probe)
        probe.animation_data_clear()
        probe.hide_render = rng.random() < 0.3
        if rng.random() < 0.5:
            probe.keyframe_insert("hide_render", frame=1)
            probe.hide_render = not probe.hide_render
            probe.keyframe_insert("hide_render", frame=2)
        cycles = [exact_render.render_animation_frame(scene, frame) for frame in (1, 2)]
        outcomes |= {bool(np.abs(c.color - unlit.color).max() > 1e-3) for c in cycles}
        assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
        for frame, expected in zip((1, 2), cycles, strict=True):
            lambert.assert_same_image(exact_render.render_animation_frame(scene, frame),
                                      expected)
        assert bpy.ops.gl_lighting.revert() == {"FINISHED"}, round_
    assert outcomes == {True, False}  # the rounds both showed and hid the probe
