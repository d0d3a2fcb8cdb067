"""Apply reads, plans, then builds: the Blender data is read once into the scene reading
(``addon/core/scene_reading.py``), the plan decides on that reading alone
(``addon/look/plan.py`` and culling read no Blender data), and the build writes."""

from __future__ import annotations

import ast

import bpy
import tree_dump as td
from paths import REPO_ROOT

_BLENDER = {"bpy", "mathutils", "bmesh", "gpu"}


def _imports(path) -> set[str]:
    found = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            found.update(alias.name.split(".")[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            found.add(node.module.split(".")[0])
    return found


def test_the_plan_and_culling_import_no_blender():
    for name in ("plan.py", "culling.py"):
        path = REPO_ROOT / "addon" / "look" / name
        assert path.exists(), path
        assert not _imports(path) & _BLENDER, f"{name} imports {_imports(path) & _BLENDER}"


def _scene() -> bpy.types.Scene:
    scene = bpy.context.scene
    for i in range(3):
        bpy.ops.mesh.primitive_uv_sphere_add(location=(3.0 * i, 0.0, 0.0))
        obj = bpy.context.active_object
        obj.data.materials.append(bpy.data.materials.new(f"M{i}"))
    shelf = bpy.data.collections.new("Shelf")
    shelf.objects.link(bpy.context.active_object)
    empty = bpy.data.objects.new("Shelf Instance", None)
    empty.instance_type, empty.instance_collection = "COLLECTION", shelf
    scene.collection.objects.link(empty)
    td.add_light(scene, "Key")
    return scene


def test_apply_and_a_live_rebuild_walk_the_scene_objects_once(gl, monkeypatch):
    scene = _scene()
    reader = gl.addon.core.scene_reader
    walks = []
    walk = reader.scene_objects

    def counted(of):
        walks.append(of.name)
        return walk(of)

    monkeypatch.setattr(reader, "scene_objects", counted)
    gl.addon.look.apply(scene)
    assert walks == [scene.name]
    gl.addon.look.sync.remember(scene)
    walks.clear()
    td.add_light(scene, "Fill")  # the trees must be rebuilt
    assert gl.addon.look.sync.refresh(scene)
    assert walks == [scene.name], "the rebuild plans on the reading its check made"
