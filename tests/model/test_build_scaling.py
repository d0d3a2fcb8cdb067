"""The build stays linear in the lights and updates touch only what changed (structure, not
time: the timings are in ``./dev.sh bench``).

Blender updates a whole node tree on every node and link added from Python, so the cost of
building a tree grows with its size: no tree may grow with the light count. And a group
that a pass would build exactly as it is must be kept, not rebuilt.
"""

from __future__ import annotations

import math

import bpy
import pytest

pytestmark = pytest.mark.blender

GL_PREFIX = "GL "


def _scene(lights: int) -> None:
    scene = bpy.context.scene
    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    scene.collection.objects.link(camera)
    camera.location = (0.0, -10.0, 0.0)
    scene.camera = camera
    for i, x in enumerate((-3.0, 3.0)):
        mesh = bpy.data.meshes.new(f"Ball{i}")
        obj = bpy.data.objects.new(f"Ball{i}", mesh)
        scene.collection.objects.link(obj)
        obj.location = (x, 0.0, 0.0)
        material = bpy.data.materials.new(f"M{i}")
        if bpy.app.version < (5, 0, 0):
            material.use_nodes = True
        material.gl_lighting.specular = (0.5, 0.5, 0.5)
        mesh.from_pydata([(-1, -1, 0), (1, -1, 0), (0, 1, 0)], [], [(0, 1, 2)])
        mesh.materials.append(material)
    for i in range(lights):
        kind = ("POINT", "SPOT", "SUN")[i % 3]
        obj = bpy.data.objects.new(f"L{i:03d}", bpy.data.lights.new(f"L{i:03d}", kind))
        scene.collection.objects.link(obj)
        angle = 2.0 * math.pi * i / lights
        obj.location = (8.0 * math.cos(angle), -6.0, 8.0 * math.sin(angle))
        if kind == "SPOT":
            obj.data.spot_size = math.radians(170.0)
            obj.rotation_euler = (math.radians(90.0), 0.0, 0.0)  # toward +Y: both balls
    bpy.context.view_layer.update()


def _gl_groups() -> dict[str, int]:
    return {g.name: g.as_pointer() for g in bpy.data.node_groups if g.name.startswith(GL_PREFIX)}


def _largest_tree() -> int:
    return max(len(g.nodes) for g in bpy.data.node_groups if g.name.startswith(GL_PREFIX))


@pytest.mark.parametrize("shading", ["PHONG", "GOURAUD"])
def test_no_tree_grows_with_the_light_count(gl, shading):
    sizes = {}
    for lights in (8, 64):
        bpy.ops.wm.read_homefile(use_empty=True)
        _scene(lights)
        bpy.context.scene.gl_lighting.shading = shading
        assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
        if shading == "PHONG":
            assert bpy.data.materials["M0"].gl_lighting.node_count > 10 * lights  # all built
        else:  # every light's term node, in the Geometry Nodes copies of the chunks
            assert sum(n.bl_idname == "GeometryNodeGroup" and n.node_tree.name.startswith(
                "GL Term · ") for g in bpy.data.node_groups if g.name.startswith("GL Sum · ")
                for n in g.nodes) == lights
        sizes[lights] = _largest_tree()
    # 8× the lights: the model group gains one chunk node per 8 lights, nothing else grows.
    assert sizes[64] <= sizes[8] + 64 // 8, sizes


def test_reapply_with_nothing_changed_rebuilds_nothing(gl):
    _scene(20)
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    before = _gl_groups()
    assert len(before) > 20
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    assert _gl_groups() == before  # the same groups, none rebuilt into a fresh tree


def test_a_light_culled_out_rebuilds_only_what_held_it(gl):
    _scene(20)
    spot = bpy.data.objects["L001"]
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    before = _gl_groups()
    models = {m: bpy.data.materials[m].node_tree.nodes["GL Lighting"].node_tree.name
              for m in ("M0", "M1")}
    # A narrow cone on the left ball only: culled from the right ball's material.
    spot.data.spot_size = math.radians(10.0)
    spot.location = (-3.0, -6.0, 0.0)
    spot.rotation_euler = (math.radians(90.0), 0.0, 0.0)
    bpy.context.view_layer.update()
    after = _gl_groups()
    left = bpy.data.materials["M0"].node_tree.nodes["GL Lighting"].node_tree.name
    right = bpy.data.materials["M1"].node_tree.nodes["GL Lighting"].node_tree.name
    assert left == models["M0"] and right != models["M1"]  # only M1's light set changed
    rebuilt = {name for name, pointer in after.items() if before.get(name) != pointer}
    # The right material's new model group and the one chunk that lost the spot.
    assert len(rebuilt) <= 2, sorted(rebuilt)


def test_a_node_editor_showing_a_rebuilt_group_shows_its_replacement(gl):
    # A rebuilt group nobody uses any more is not remapped (a scan of the whole file), but
    # one a node editor shows is, so the editor follows.
    _scene(3)
    bpy.context.scene.gl_lighting.shading = "GOURAUD"
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    ball = bpy.data.objects["Ball0"]
    shown = ball.modifiers["GL Lighting"].node_group
    editor = next(space for screen in bpy.data.screens for area in screen.areas
                  for space in area.spaces if space.type == "NODE_EDITOR")
    editor.tree_type, editor.pin = "GeometryNodeTree", True
    editor.node_tree = shown
    name, pointer = shown.name, shown.as_pointer()
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}  # rebuilds the object groups
    group = ball.modifiers["GL Lighting"].node_group
    assert group.as_pointer() != pointer and group.name == name
    assert editor.node_tree == group
