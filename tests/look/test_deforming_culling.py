"""Culling never drops a light that deformation can bring into reach.

A spot's cone misses a quad at frame 1; a keyed shape key, or an armature whose bone is
keyed, carries the quad into the cone by frame 10. The GL look's animation render of frame
10 (no editing handler runs there, as on a farm without the add-on) must equal Cycles' own
render of that frame (the models agree by construction, tests/support/lambert.py), so the spot
must not have been culled at Apply on frame 1."""

from __future__ import annotations

import math

import bpy
import exact_render
import lambert
import pytest

SHIFT = (0.0, 0.0, -3.0)  # how far the quad travels into the cone by frame 10


def _quad() -> bpy.types.Object:
    mesh = bpy.data.meshes.new("Quad")
    mesh.from_pydata([(-1, 0, 2), (1, 0, 2), (1, 0, 4), (-1, 0, 4)], [], [(0, 1, 2, 3)])
    obj = bpy.data.objects.new("Quad", mesh)
    bpy.context.scene.collection.objects.link(obj)
    mesh.materials.append(lambert.material("Lambert", (0.7, 0.45, 0.2)))
    return obj


def _shape_key(obj: bpy.types.Object) -> None:
    obj.shape_key_add(name="Basis")
    moved = obj.shape_key_add(name="Moved")
    for point in moved.data:
        point.co = point.co + type(point.co)(SHIFT)
    for frame, value in ((1, 0.0), (10, 1.0)):
        moved.value = value
        moved.keyframe_insert("value", frame=frame)


def _armature(obj: bpy.types.Object) -> None:
    armature = bpy.data.armatures.new("Rig")
    rig = bpy.data.objects.new("Rig", armature)
    bpy.context.scene.collection.objects.link(rig)
    bpy.context.view_layer.objects.active = rig
    bpy.ops.object.mode_set(mode="EDIT")
    bone = armature.edit_bones.new("Bone")
    bone.head, bone.tail = (0.0, 0.0, 3.0), (0.0, 0.0, 3.5)
    bpy.ops.object.mode_set(mode="OBJECT")
    group = obj.vertex_groups.new(name="Bone")
    group.add(range(len(obj.data.vertices)), 1.0, "REPLACE")
    obj.modifiers.new("Armature", "ARMATURE").object = rig
    pose_bone = rig.pose.bones["Bone"]
    for frame, z in ((1, 0.0), (10, SHIFT[2])):
        pose_bone.location = (0.0, z, 0.0)  # the bone's +Y is world +Z
        pose_bone.keyframe_insert("location", frame=frame)


@pytest.mark.parametrize("deform", [_shape_key, _armature], ids=["shape key", "armature"])
def test_spot_reached_only_at_a_later_frame_is_kept(gl, deform):
    scene = bpy.context.scene
    lambert.camera(location=(0.0, -8.0, 1.0), rotation=(math.radians(90), 0.0, 0.0))
    deform(_quad())
    lambert.light("SPOT", location=(0.0, -3.0, 0.0), rotation=(math.radians(90), 0.0, 0.0))
    lambert.gl_scene_settings(scene)
    exact_render.set_up_exact_cycles(scene, 48, 48)
    scene.frame_set(1)
    first = exact_render.render(scene)
    assert first.covered.sum() > 50 and lambert.lit_fraction(first) == 0.0  # cone misses
    scene.frame_set(10)
    cycles = exact_render.render(scene)
    assert lambert.lit_fraction(cycles) > 0.5  # and reaches the quad at frame 10
    scene.frame_set(1)
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    gl_look = exact_render.render_animation_frame(scene, 10)
    lambert.assert_same_image(gl_look, cycles, min_covered=50)
