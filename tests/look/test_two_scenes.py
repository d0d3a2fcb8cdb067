"""Two scenes, one material: a material's look reads one scene's lights,
so applying in a second scene leaves it to the first and says so; every scene's state stays
true (nothing reports applied that is not, no scene's objects silently render another
scene's lights, and Revert in one scene never strips the look from the other)."""

from __future__ import annotations

import bpy
import numpy as np
import pytest
from scenes import GLScene

TOLERANCE = 1e-4


def _own_shader(material: bpy.types.Material) -> None:
    """A noise-free user shader (the normal as an emitted colour): its pixels compare
    exactly."""
    tree = material.node_tree
    output = next(n for n in tree.nodes if n.type == "OUTPUT_MATERIAL")
    emission = tree.nodes.new("ShaderNodeEmission")
    tree.links.new(tree.nodes.new("ShaderNodeNewGeometry").outputs["Normal"],
                   emission.inputs["Color"])
    tree.links.new(emission.outputs[0], output.inputs["Surface"])


def _two_scenes():
    """Scene A (a point light) and scene B (a sun and a coloured point light), each with its
    own sphere, both spheres using material 'Shared'."""
    a = GLScene(64, 48)
    b = GLScene(64, 48, scene=bpy.data.scenes.new("B"))
    shared = a.material("Shared", diffuse=(0.8, 0.5, 0.3), specular=(0.6, 0.6, 0.6),
                        shininess=10.0)
    b.set_material(shared, **a.materials["Shared"])
    _own_shader(shared)
    for gls, location in ((a, (2.0, -3.0, 2.0)), (b, (-2.0, -2.0, 1.0))):
        gls.camera((0.0, -6.0, 1.0))
        gls.sphere("Sphere " + gls.scene.name, shared, radius=1.0, segments=32, rings=16)
        gls.light("POINT", location, diffuse=(0.9, 0.9, 0.9), specular=(1.0, 1.0, 1.0))
    b.light("SUN", toward=(0.0, -1.0, -1.0), diffuse=(0.1, 0.4, 0.2))
    return a, b, shared


def _max_error(gls: GLScene) -> float:
    render = gls.render()
    compared = gls.compare(render)
    assert compared.compared.sum() > 200
    return float(np.abs(render.color - compared.expected).max(axis=-1)[compared.compared].max())


def test_a_material_with_another_scenes_look_is_left_to_it_and_said_so(gl):
    look = gl.addon.look
    a, b, shared = _two_scenes()
    own_a, own_b = a.render(), b.render()
    look.apply(a.scene)
    assert _max_error(a) <= TOLERANCE
    after = b.render()  # B's sphere keeps its own shader: not lit by A's light
    assert np.abs(after.color - own_b.color).max() <= 1e-6

    with pytest.raises(look.LookError, match="'Shared' has the GL look of scene 'Scene'"):
        look.apply(b.scene)
    assert not b.scene.gl_lighting.is_applied
    assert not look.applied_objects(b.scene)[0]
    look.revert(b.scene)  # nothing of B's to revert: A keeps its look
    assert a.scene.gl_lighting.is_applied and look.applied_objects(a.scene)[0] == [shared]
    assert _max_error(a) <= TOLERANCE

    look.revert(a.scene)  # now B may take the material, with its own lights
    look.apply(b.scene)
    assert _max_error(b) <= TOLERANCE
    assert np.abs(a.render().color - own_a.color).max() <= 1e-6  # A's sphere: its own shader
    assert not a.scene.gl_lighting.is_applied


def test_applying_in_a_second_scene_takes_only_its_own_materials(gl):
    look = gl.addon.look
    a, b, shared = _two_scenes()
    own = b.material("Own", diffuse=(0.2, 0.3, 0.9))
    b.plane("Floor", own, location=(0.0, 0.0, -1.5), size=3.0)
    own_b = b.render()
    look.apply(a.scene)
    report = look.apply(b.scene)
    assert report.materials == ["Own"]
    assert any("'Shared'" in s and "'Scene'" in s for s in report.skipped), report.skipped
    assert b.scene.gl_lighting.is_applied
    render = b.render()  # B's sphere keeps its own shader, not A's look
    sphere = b.compare(render).part_masks["Sphere B"]
    assert sphere.sum() > 200
    assert np.abs(render.color[sphere] - own_b.color[sphere]).max() <= 1e-6
    reverted = look.revert(b.scene)
    assert reverted.materials == ["Own"]
    assert look.applied_objects(a.scene)[0] == [shared]
    assert _max_error(a) <= TOLERANCE


def test_an_object_in_both_scenes_is_named_when_applied(gl):
    look = gl.addon.look
    a, b, shared = _two_scenes()
    b.scene.collection.objects.link(a.scene.objects["Sphere Scene"])
    report = look.apply(a.scene)
    notes = [w for w in report.warnings if "other scenes" in w]
    assert len(notes) == 1 and "'Sphere Scene' (also in 'B')" in notes[0], report.warnings
    assert "'Sphere B'" not in notes[0]


def test_an_object_another_scene_draws_through_a_collection_instance_is_named(gl):
    look = gl.addon.look
    a, b, shared = _two_scenes()
    kit = bpy.data.collections.new("Kit")
    kit.objects.link(a.scene.objects["Sphere Scene"])
    empty = bpy.data.objects.new("Kit in B", None)
    empty.instance_type, empty.instance_collection = "COLLECTION", kit
    b.scene.collection.objects.link(empty)
    report = look.apply(a.scene)
    notes = [w for w in report.warnings if "other scenes" in w]
    assert len(notes) == 1 and "'Sphere Scene' (also in 'B')" in notes[0], report.warnings
    assert "'Sphere B'" not in notes[0]
