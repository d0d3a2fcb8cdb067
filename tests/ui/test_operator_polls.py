"""Buttons that cannot work are greyed out with the reason (``poll`` with
``poll_message_set``), and a failed live rebuild reaches the user instead of only the
console."""

from __future__ import annotations

import bpy
import pytest
import tree_dump as td


def _lit_scene() -> bpy.types.Scene:
    scene = td.basic_scene()
    td.add_mesh_object("Quad", td.new_material("Red"))
    return scene


def test_revert_is_greyed_out_until_the_look_is_applied(gl):
    _lit_scene()
    assert not bpy.ops.gl_lighting.revert.poll()
    with pytest.raises(RuntimeError, match="not applied"):
        bpy.ops.gl_lighting.revert()
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    assert bpy.ops.gl_lighting.revert.poll()
    assert bpy.ops.gl_lighting.revert() == {"FINISHED"}
    assert not bpy.ops.gl_lighting.revert.poll()


def test_compare_is_greyed_out_without_a_camera(gl):
    scene = _lit_scene()
    assert bpy.ops.gl_lighting.compare.poll()
    scene.camera = None
    assert not bpy.ops.gl_lighting.compare.poll()
    with pytest.raises(RuntimeError, match="no camera"):
        bpy.ops.gl_lighting.compare(output_dir="//never")


def test_set_normals_needs_a_mesh_in_the_selection(gl):
    scene = _lit_scene()
    lamp = next(o for o in scene.objects if o.type == "LIGHT")
    for obj in scene.objects:
        obj.select_set(False)
    lamp.select_set(True)
    bpy.context.view_layer.objects.active = lamp
    assert not bpy.ops.gl_lighting.set_normals.poll()
    with pytest.raises(RuntimeError, match="Select a mesh"):
        bpy.ops.gl_lighting.set_normals(method="FLAT")
    quad = scene.objects["Quad"]
    quad.select_set(True)
    assert bpy.ops.gl_lighting.set_normals.poll()


def test_a_failed_live_rebuild_is_reported_once_and_shown_until_one_succeeds(
        gl, monkeypatch, capfd):
    sync, look = gl.addon.look.sync, gl.addon.look.lifecycle
    scene = _lit_scene()
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    assert sync.failure(scene) is None

    def refuse(_scene, _planned=None):
        raise look.LookError("the test refuses to rebuild")

    monkeypatch.setattr(look, "update", refuse)
    capfd.readouterr()
    td.add_light(scene, "Second")  # a new light: the look must be rebuilt
    assert not sync.refresh(scene)
    assert not sync.refresh(scene)
    message = sync.failure(scene)
    assert message is not None and "refuses to rebuild" in message and scene.name in message
    assert capfd.readouterr().err.count("refuses to rebuild") == 1

    labels = []

    class Layout:
        def __getattr__(self, name):
            if name == "label":
                return lambda text="", icon="NONE", **_: labels.append((text, icon))
            return lambda *args, **kwargs: Layout()

        def __setattr__(self, name, value):
            pass

    panel = bpy.types.SCENE_PT_gl_lighting
    panel.draw(type("Panel", (), {"layout": Layout()})(), bpy.context)
    assert (message, "ERROR") in labels

    monkeypatch.undo()
    assert sync.refresh(scene)
    assert sync.failure(scene) is None
