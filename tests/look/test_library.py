"""Library data: objects linked from another .blend, and library overrides of them, are
skipped with a message in every shading mode and never modified; local objects beside them
still get the GL look."""

from __future__ import annotations

import math

import bpy
import pytest

SHADINGS = ("PHONG", "GOURAUD", "FLAT")


@pytest.fixture
def linked_object(tmp_path) -> bpy.types.Object:
    """A mesh object (with its own material) linked from a library .blend."""
    mesh = bpy.data.meshes.new("LibMesh")
    mesh.from_pydata([(0, 0, 0), (1, 0, 0), (0, 1, 0)], [], [(0, 1, 2)])
    material = bpy.data.materials.new("LibMaterial")
    mesh.materials.append(material)
    obj = bpy.data.objects.new("LibObject", mesh)
    path = tmp_path / "library.blend"
    bpy.data.libraries.write(str(path), {obj}, fake_user=True)
    bpy.data.objects.remove(obj)
    bpy.data.meshes.remove(mesh)
    bpy.data.materials.remove(material)
    with bpy.data.libraries.load(str(path), link=True) as (_, target):
        target.objects = ["LibObject"]
    linked = target.objects[0]
    bpy.context.scene.collection.objects.link(linked)
    assert linked.library is not None
    return linked


def _local_scene() -> bpy.types.Object:
    scene = bpy.context.scene
    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    scene.collection.objects.link(camera)
    scene.camera = camera
    camera.location, camera.rotation_euler = (0.0, -5.0, 0.0), (math.radians(90), 0, 0)
    light = bpy.data.objects.new("Key", bpy.data.lights.new("Key", "POINT"))
    scene.collection.objects.link(light)
    bpy.ops.mesh.primitive_cube_add()
    cube = bpy.context.active_object
    material = bpy.data.materials.new("Local")
    if bpy.app.version < (5, 0, 0):
        material.use_nodes = True
    cube.data.materials.append(material)
    return cube


def _state(obj: bpy.types.Object) -> tuple:
    material = obj.material_slots[0].material
    tree = material.node_tree
    return ([m.name for m in obj.modifiers], "gl_lighting_backup" in material,
            sorted(n.name for n in tree.nodes) if tree else None)


@pytest.mark.parametrize("shading", SHADINGS)
def test_linked_object_is_skipped_and_untouched(gl, linked_object, shading, capfd):
    cube = _local_scene()
    bpy.context.scene.gl_lighting.shading = shading
    before = _state(linked_object)
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    out = capfd.readouterr().out
    assert "LibMaterial" in out and "linked" in out.lower(), out
    assert _state(linked_object) == before
    assert "gl_lighting_backup" in cube.material_slots[0].material
    if shading != "PHONG":
        assert [m.name for m in cube.modifiers] == ["GL Lighting"]
    assert bpy.ops.gl_lighting.revert() == {"FINISHED"}
    assert _state(linked_object) == before


@pytest.mark.parametrize("shading", ("PHONG", "GOURAUD"))
def test_library_override_is_skipped_clearly(gl, linked_object, shading, capfd):
    """An override of a linked object keeps its material linked: skipped, with the reason,
    and the override gets no modifier."""
    _local_scene()
    bpy.context.scene.gl_lighting.shading = shading
    override = linked_object.override_create(remap_local_usages=True)
    assert override is not None and override.override_library is not None
    material = override.material_slots[0].material
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    out = capfd.readouterr().out
    assert material.name in out and "linked" in out.lower(), out
    assert "gl_lighting_backup" not in material
    assert list(override.modifiers) == []
