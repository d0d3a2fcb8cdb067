"""Term passes (``Scene.gl_lighting.term_passes``): the four AOVs against the float64
reference at every pixel, and what Apply, toggling and Revert do to view layers and trees.

The reference of a pass is the reference of the material with only that term's GL values
left (the equation is linear in them, §2.12.1): GL Emission is e_m alone, GL Ambient
a_m·a_global + Σ att·spot·a_m·a_i, and so on; it is evaluated unclamped."""

from __future__ import annotations

import bpy
import exact_render
import numpy as np
import pytest
import tree_dump as td
from many_lights import _many_light_scene
from scenes import GLScene
from term_passes import (
    MATERIAL,
    PASSES,
    _aov,
    _check_passes,
    _only,
)

pytestmark = pytest.mark.blender

ADDED = "gl_lighting_aovs"


def _scene(local_viewer: bool, two_sided: bool, clamp: bool, specular_model: str,
           engine_size=(80, 60)) -> GLScene:
    """A ball and an open bowl (its inside is back faces) under two lights of each type."""
    s = GLScene(*engine_size)
    s.camera((0.0, -5.5, 4.0), target=(0.0, 0.0, -0.2), lens=45.0)
    s.set_scene(global_ambient=(0.15, 0.1, 0.2), local_viewer=local_viewer,
                two_sided=two_sided, clamp=clamp, specular_model=specular_model)
    material = s.material("Mat", **MATERIAL)
    s.sphere("Ball", material, location=(-1.2, 0.0, 0.0), radius=0.9, segments=48, rings=24)
    s.sphere("Bowl", material, location=(1.2, 0.0, 0.0), radius=0.9, bowl=True, segments=48,
             rings=24)
    common = dict(ambient=(0.1, 0.08, 0.05), specular=(0.9, 0.9, 0.8))
    s.light("POINT", (2.5, -3.0, 2.5), diffuse=(0.9, 0.7, 0.5), linear=0.1, **common)
    s.light("POINT", (-3.0, -1.0, 3.0), diffuse=(0.4, 0.5, 0.9), quadratic=0.05, **common)
    s.light("SPOT", (0.0, -3.0, 4.0), target=(-1.2, 0.0, 0.0), cutoff_deg=20.0,
            spot_exponent=5.0, diffuse=(0.8, 0.8, 0.6), constant=0.7, **common)
    s.light("SPOT", (1.2, 0.5, 4.0), target=(1.2, 0.0, -0.5), cutoff_deg=30.0,
            diffuse=(0.5, 0.9, 0.5), **common)
    s.light("SUN", toward=(1.0, -1.0, 1.0), diffuse=(0.5, 0.4, 0.3), **common)
    s.light("SUN", toward=(-1.0, -0.5, 2.0), diffuse=(0.3, 0.3, 0.5), **common)
    s.scene.gl_lighting.term_passes = True
    s.apply()
    return s








CASES = {
    "local-two_sided-clamp-blinn": (True, True, True, "BLINN"),
    "infinite-one_sided-noclamp-phong": (False, False, False, "PHONG"),
}


@pytest.mark.parametrize("case", list(CASES))
def test_every_pass_equals_the_reference_at_every_pixel(gl, case, tmp_path):
    s = _scene(*CASES[case])
    render, comparisons = _check_passes(s, "Mat", tmp_path)
    total = np.zeros_like(render.color)
    for name, comparison in comparisons.items():
        assert np.nanmax(comparison.expected) > 0.04, f"{name} shows nothing"
        total += comparison.render.color
    covered = render.covered
    combined = render.color[covered]
    if CASES[case][2]:
        assert (total[covered] > 1.0).any(), "nothing to clamp: the case tests nothing"
        assert np.abs(np.clip(total[covered], 0, 1) - combined).max() < 1e-5
    else:
        assert np.abs(total[covered] - combined).max() < 1e-5
    back = s.compare(render).backfacing
    assert back.sum() > 100, "no back faces in view"


@pytest.mark.eevee
def test_passes_in_eevee(gl, tmp_path):
    """EEVEE writes the same passes: each against the reference at EEVEE's own Position and
    Normal passes, within its half-float film (2^-11 steps at 0.5-1, positions included)."""
    s = _scene(True, True, False, "BLINN", engine_size=(48, 36))
    s.scene.render.engine = "BLENDER_EEVEE" if bpy.app.version >= (5, 0, 0) \
        else "BLENDER_EEVEE_NEXT"
    s.scene.eevee.taa_render_samples = 1  # one sample: no pixel mixes two surfaces
    s.scene.render.filter_size = 0.0
    path = tmp_path / "eevee.exr"
    s.scene.render.filepath = str(path)
    bpy.ops.render.render(write_still=True)
    channels = exact_render.read_exr(path)
    position, normal = (np.stack([channels[f"ViewLayer.{name}.{c}"] for c in "XYZ"], -1)
                        for name in ("Position", "Normal"))
    alpha = channels["ViewLayer.Combined.A"]
    for term, name in PASSES.items():
        s.materials["Mat"] = _only(term)
        comparison = s.compare(exact_render.Render(_aov(channels, name), alpha, position,
                                                   normal), clamp=False)
        print(f"{name}: max abs error {comparison.max_error:.3g}")
        comparison.assert_matches(tolerance=2 ** -9, min_pixels=150)


@pytest.mark.slow
def test_passes_with_32_lights_stay_exact_and_within_the_svm_stack(gl, tmp_path):
    s = _many_light_scene(32)
    s.scene.gl_lighting.term_passes = True
    s.apply()
    _check_passes(s, "Ball", tmp_path, min_pixels=150)


@pytest.mark.parametrize("extra, warned", [(0, False), (1, True)])
def test_passes_over_the_measured_light_limit_are_warned_about(gl, extra, warned):
    look = gl.addon.look
    count = gl.addon.look.lifecycle.TERM_PASS_LIGHTS + extra
    s = _many_light_scene(count)
    s.scene.gl_lighting.term_passes = True
    report = look.apply(s.scene)
    said = [w for w in report.warnings if "term passes on" in w]
    assert bool(said) == warned, (count, report.warnings)
    if warned:
        assert f"{count} lights" in said[0] and "Ball" in said[0], said


# --- view layers and trees ---------------------------------------------------------------


def _simple_scene() -> GLScene:
    s = GLScene(16, 12)
    s.camera((0.0, -6.0, 0.8))
    s.sphere("Ball", s.material("Mat", **MATERIAL), segments=16, rings=8)
    s.light("POINT", (3.0, -2.5, 1.5))
    return s


def _aovs(layer: bpy.types.ViewLayer) -> list[tuple[str, str]]:
    return [(aov.name, aov.type) for aov in layer.aovs]


def _aov_nodes(material: bpy.types.Material) -> list[str]:
    return sorted(n.aov_name for n in material.node_tree.nodes
                  if n.bl_idname == "ShaderNodeOutputAOV")


def test_apply_toggle_and_revert_touch_only_their_own_aovs(gl):
    s = _simple_scene()
    scene = s.scene
    second = scene.view_layers.new("Second")
    first = scene.view_layers[0]
    for layer, name, kind in ((first, "My Pass", "VALUE"), (second, "GL Diffuse", "COLOR")):
        aov = layer.aovs.add()
        aov.name, aov.type = name, kind
    user = {layer.name: _aovs(layer) for layer in scene.view_layers}
    before = td.dump_file()

    scene.gl_lighting.term_passes = True  # not applied yet: nothing happens
    assert {layer.name: _aovs(layer) for layer in scene.view_layers} == user
    s.apply()
    for layer in scene.view_layers:
        names = [name for name, _ in _aovs(layer)]
        assert set(PASSES.values()) <= set(names) and len(names) == len(set(names))
        assert all(kind == "COLOR" for name, kind in _aovs(layer) if name in PASSES.values())
    assert _aovs(first)[0] == ("My Pass", "VALUE")
    assert list(second[ADDED]) == ["GL Ambient", "GL Emission", "GL Specular"]
    assert _aov_nodes(bpy.data.materials["Mat"]) == sorted(PASSES.values())

    scene.gl_lighting.term_passes = False  # toggled while applied: off again
    assert {layer.name: _aovs(layer) for layer in scene.view_layers} == user
    assert _aov_nodes(bpy.data.materials["Mat"]) == []
    assert all(ADDED not in layer for layer in scene.view_layers)
    scene.gl_lighting.term_passes = True
    assert _aov_nodes(bpy.data.materials["Mat"]) == sorted(PASSES.values())
    assert len(first.aovs) == 5

    assert bpy.ops.gl_lighting.revert() == {"FINISHED"}
    assert {layer.name: _aovs(layer) for layer in scene.view_layers} == user
    assert all(ADDED not in layer for layer in scene.view_layers)
    scene.gl_lighting.term_passes = False
    td.settle()
    td.assert_same(before, td.dump_file())


def test_a_view_layer_added_while_applied_gets_the_passes(gl):
    """A view layer made for compositing after Apply renders the passes too (the material
    writes them by name: a view layer without the AOVs drops them)."""
    s = _simple_scene()
    scene = s.scene
    scene.gl_lighting.term_passes = True
    s.apply()
    later = scene.view_layers.new("Later")
    bpy.context.view_layer.update()
    assert set(PASSES.values()) <= {name for name, _ in _aovs(later)}
    assert bpy.ops.gl_lighting.revert() == {"FINISHED"}
    assert _aovs(later) == [] and ADDED not in later


def test_an_object_without_the_look_writes_no_passes(gl, tmp_path):
    """Apply to the selection only: an object sharing the material renders the user's
    shader, and its pixels stay 0 in the passes (they held the GL terms)."""
    s = _simple_scene()
    ball = s.parts[0].obj
    ball.location.x = -1.2
    other = bpy.data.objects.new("Other", ball.data)
    other.location.x = 1.2
    s.scene.collection.objects.link(other)
    s.scene.gl_lighting.term_passes = True
    for obj in s.scene.objects:
        obj.select_set(obj == ball)
    assert bpy.ops.gl_lighting.apply(selected_only=True) == {"FINISHED"}
    path = tmp_path / "passes.exr"
    render = exact_render.render(s.scene, path)
    channels = exact_render.read_exr(path)
    x = render.position[..., 0]
    lit, unlit = render.covered & (x < -0.3), render.covered & (x > 0.3)
    assert lit.sum() > 20 and unlit.sum() > 20
    for name in PASSES.values():
        values = _aov(channels, name)
        assert values[lit].max() > 0.05, name
        assert values[unlit].max() == 0.0, name


def test_passes_off_leave_the_tree_as_without_them(gl):
    s = _simple_scene()
    s.apply()
    td.settle()
    without = td.dump_file()
    groups = sorted(g.name for g in bpy.data.node_groups)
    material = bpy.data.materials["Mat"]
    nodes = material.gl_lighting.node_count
    s.scene.gl_lighting.term_passes = True
    assert sorted(g.name for g in bpy.data.node_groups) != groups
    assert material.gl_lighting.node_count > nodes + 4  # the AOV outputs and their sums
    s.scene.gl_lighting.term_passes = False
    td.settle()
    td.assert_same(without, td.dump_file())
    assert sorted(g.name for g in bpy.data.node_groups) == groups


def test_objects_lit_per_vertex_write_no_passes(gl):
    s = _simple_scene()
    s.scene.gl_lighting.term_passes = True
    s.scene.gl_lighting.shading = "GOURAUD"
    s.apply()
    assert {aov.name for aov in s.scene.view_layers[0].aovs} == set(PASSES.values())
    assert _aov_nodes(bpy.data.materials["Mat"]) == []
    s.scene.gl_lighting.shading = "PHONG"
    assert _aov_nodes(bpy.data.materials["Mat"]) == sorted(PASSES.values())
