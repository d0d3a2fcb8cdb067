"""Coming and going cleanly: disabling the extension leaves no classes, properties, handlers
or menu entries behind; the GL trees already in the file keep rendering; re-enabling finds
and updates them. And under load: 1,000 objects, 100 materials, 16 lights through apply,
every shading mode and revert, without an error or a non-finite pixel."""

from __future__ import annotations

import json
import math

import bmesh
import bpy
import exact_render
import numpy as np
from blender_utils import addon_module_name


def _ours(function) -> bool:
    return getattr(function, "__module__", "").startswith(addon_module_name)


def _registered_classes() -> list[str]:
    """Every registered class (operators, panels, menus, property groups) of the add-on."""
    found = {name for name in dir(bpy.types) if _ours(getattr(bpy.types, name, None))}
    for base in (bpy.types.PropertyGroup, bpy.types.Operator, bpy.types.Panel,
                 bpy.types.Menu):
        found |= {cls.__name__ for cls in base.__subclasses__()
                  if _ours(cls) and getattr(cls, "is_registered", False)}
    return sorted(found)


def _leftovers() -> list[str]:
    found = _registered_classes()
    found += [f"{owner.__name__}.gl_lighting" for owner in
              (bpy.types.Scene, bpy.types.Light, bpy.types.Material)
              if hasattr(owner, "gl_lighting")]
    for name in dir(bpy.app.handlers):
        handlers = getattr(bpy.app.handlers, name)
        if isinstance(handlers, list):
            found += [f"handler {name}: {f.__name__}" for f in handlers if _ours(f)]
    for menu_name in ("NODE_MT_shader_node_add_all", "NODE_MT_add"):
        menu = getattr(bpy.types, menu_name, None)
        draw = getattr(menu, "draw", None)
        functions = getattr(draw, "_draw_funcs", ()) if draw is not None else ()
        found += [f"menu {menu_name}: {f.__name__}" for f in functions if _ours(f)]
    return found


def _lit_scene() -> bpy.types.Scene:
    scene = bpy.context.scene
    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    scene.collection.objects.link(camera)
    scene.camera = camera
    camera.location, camera.rotation_euler = (0.0, -6.0, 0.0), (math.radians(90), 0.0, 0.0)
    bpy.ops.mesh.primitive_uv_sphere_add(segments=24, ring_count=12)
    material = bpy.data.materials.new("M")
    if bpy.app.version < (5, 0, 0):
        material.use_nodes = True
    material.gl_lighting.specular = (0.6, 0.6, 0.6)
    material.gl_lighting.shininess = 10.0
    bpy.context.active_object.data.materials.append(material)
    light = bpy.data.objects.new("Key", bpy.data.lights.new("Key", "POINT"))
    scene.collection.objects.link(light)
    light.location = (2.0, -3.0, 2.0)
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    exact_render.set_up_exact_cycles(scene, 32, 24)
    return scene


def test_disable_leaves_nothing_behind_and_the_trees_keep_rendering(gl):
    scene = _lit_scene()
    before = exact_render.render(scene)
    present = _leftovers()  # while enabled: proves the probes see the add-on at all
    assert {"GL_LIGHTING_OT_apply", "SCENE_PT_gl_lighting", "GL_PG_scene"} <= set(present)
    assert any(n.startswith("handler depsgraph_update_post") for n in present)
    assert any(n.startswith("menu") for n in present)
    bpy.ops.preferences.addon_disable(module=addon_module_name)
    try:
        assert _leftovers() == []
        after = exact_render.render(scene)  # the saved look needs no add-on
        assert before.covered.sum() > 100
        assert np.abs(after.color - before.color).max() == 0.0
    finally:
        bpy.ops.preferences.addon_enable(module=addon_module_name)
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}  # re-enabled: finds and updates
    names = [g.name for g in bpy.data.node_groups]
    assert not any(n.endswith((".001", ".002")) for n in names)
    again = exact_render.render(scene)
    assert np.abs(again.color - before.color).max() <= 1e-6


def test_enable_registers_each_handler_once_across_cycles(gl):
    for _ in range(2):
        bpy.ops.preferences.addon_disable(module=addon_module_name)
        bpy.ops.preferences.addon_enable(module=addon_module_name)
    for name in ("depsgraph_update_post", "load_post"):
        ours = [f for f in getattr(bpy.app.handlers, name) if _ours(f)]
        assert len(ours) == 1, (name, ours)


def test_under_load_every_operator_finishes_cleanly(gl, tmp_path):
    scene = bpy.context.scene
    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    scene.collection.objects.link(camera)
    scene.camera = camera
    camera.location, camera.rotation_euler = (20.0, -40.0, 30.0), (math.radians(50), 0, 0)
    cube = bpy.data.meshes.new("Cube")
    bm = bmesh.new()
    bmesh.ops.create_cube(bm, size=0.8)
    bm.to_mesh(cube)
    bm.free()
    materials = []
    for i in range(100):
        material = bpy.data.materials.new(f"M{i}")
        if bpy.app.version < (5, 0, 0):
            material.use_nodes = True
        material.gl_lighting.diffuse = (i / 100, 0.5, 1 - i / 100)
        if i % 2:
            material.gl_lighting.specular = (0.5, 0.5, 0.5)
            material.gl_lighting.shininess = 20.0
        materials.append(material)
    for i in range(1000):
        obj = bpy.data.objects.new(f"O{i}", cube.copy())
        scene.collection.objects.link(obj)
        obj.data.materials.append(materials[i % 100])
        obj.location = (i % 40, i // 40, 0.0)
    for i in range(16):
        kind = ("POINT", "SPOT", "SUN")[i % 3]
        light = bpy.data.objects.new(f"L{i}", bpy.data.lights.new(f"L{i}", kind))
        scene.collection.objects.link(light)
        light.location = (2.5 * i, 12.0, 4.0)
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    exact_render.set_up_exact_cycles(scene, 24, 18)
    for mode in ("GOURAUD", "FLAT", "PHONG"):
        assert bpy.ops.gl_lighting.set_shading(mode=mode) == {"FINISHED"}
        assert np.isfinite(exact_render.render(scene).color).all()
    bpy.data.objects["L0"].location.x += 1.0
    bpy.context.view_layer.update()
    assert bpy.ops.gl_lighting.compare(output_dir=str(tmp_path), size=32, samples="1",
                                       reference_samples=2, shadings={"PHONG"},
                                       specular_models={"BLINN"}) == {"FINISHED"}
    report = json.loads((tmp_path / "report.json").read_text(encoding="utf-8"))
    assert report["renders"] and all(r["nonfinite"] == 0 for r in report["renders"])
    assert bpy.ops.gl_lighting.revert() == {"FINISHED"}
    assert not any(g.name.startswith("GL ") for g in bpy.data.node_groups)
