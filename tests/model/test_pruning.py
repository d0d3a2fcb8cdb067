"""Model only what a scene needs: no nodes for features the scene does not use, and the
trees rebuild by themselves when that changes (a light added or removed, a colour leaving
black, attenuation leaving (1, 0, 0))."""

from __future__ import annotations

import math

import bpy


def _operations(material: bpy.types.Material) -> list[str]:
    """Math / Vector Math operations evaluated for the material, groups expanded."""
    found: list[str] = []

    def walk(tree: bpy.types.NodeTree) -> None:
        for node in tree.nodes:
            if node.bl_idname in ("ShaderNodeMath", "ShaderNodeVectorMath"):
                found.append(node.operation)
            elif node.bl_idname == "ShaderNodeGroup" and node.node_tree is not None:
                walk(node.node_tree)

    group = material.node_tree.nodes["GL Lighting"]
    walk(group.node_tree)
    return found


def _scene_with(kind: str, **material_values) -> tuple[bpy.types.Material, bpy.types.Object]:
    scene = bpy.context.scene
    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    scene.collection.objects.link(camera)
    scene.camera = camera
    bpy.ops.mesh.primitive_uv_sphere_add()
    material = bpy.data.materials.new("M")
    if bpy.app.version < (5, 0, 0):
        material.use_nodes = True
    for key, value in material_values.items():
        setattr(material.gl_lighting, key, value)
    bpy.context.active_object.data.materials.append(material)
    light = bpy.data.objects.new("Light", bpy.data.lights.new("Light", kind))
    scene.collection.objects.link(light)
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    return material, light


def _add_light(kind: str, name: str) -> bpy.types.Object:
    light = bpy.data.objects.new(name, bpy.data.lights.new(name, kind))
    bpy.context.scene.collection.objects.link(light)
    light.location = (1.0, -2.0, 3.0)
    bpy.context.view_layer.update()
    return light


def test_diffuse_directional_has_no_spot_attenuation_or_specular_nodes(gl):
    material, _ = _scene_with("SUN")
    ops = _operations(material)
    assert "LESS_THAN" not in ops  # no cone
    assert "DIVIDE" not in ops and "LENGTH" not in ops  # no attenuation
    assert "POWER" not in ops and "GREATER_THAN" not in ops  # no specular
    # Geometry, the light's axis and colour, the scene's ambient, 9 operations (8 Math, 1
    # Mix), Emission and the Output: the "at most 15 nodes" of a diffuse material under one
    # directional light. (The diffuse SCALE is not fused into the sum: see node_builder.)
    assert len(ops) == 8  # and the clamp (a Mix node)
    assert ops.count("MULTIPLY_ADD") == 1  # the front-face sign
    assert material.gl_lighting.node_count == 15


def test_adding_and_removing_a_spot_light_rebuilds_the_tree(gl):
    material, _ = _scene_with("POINT")
    assert "LESS_THAN" not in _operations(material)
    before = material.gl_lighting.node_count
    spot = _add_light("SPOT", "Spot")
    spot.data.spot_size = math.radians(40)
    assert "LESS_THAN" in _operations(material)  # the cone appeared without an operator
    assert any(g.name == "GL Light · Spot" for g in bpy.data.node_groups)
    grown = material.gl_lighting.node_count
    assert before < grown <= before + 30  # one light adds at most 30 nodes
    bpy.data.objects.remove(spot)
    bpy.context.view_layer.update()
    assert "LESS_THAN" not in _operations(material)
    assert material.gl_lighting.node_count == before
    assert not any(g.name.startswith("GL Light · Spot") for g in bpy.data.node_groups)


def test_specular_nodes_appear_when_the_specular_colour_leaves_black(gl):
    material, _ = _scene_with("POINT")
    assert "POWER" not in _operations(material)
    material.gl_lighting.specular = (0.5, 0.5, 0.5)
    material.gl_lighting.shininess = 20.0
    assert "POWER" in _operations(material)
    material.gl_lighting.specular = (0.0, 0.0, 0.0)
    assert "POWER" not in _operations(material)


def test_attenuation_nodes_only_for_non_unit_attenuation(gl):
    material, light = _scene_with("POINT")
    assert "DIVIDE" not in _operations(material)
    light.data.gl_lighting.linear_attenuation = 0.5
    ops = _operations(material)
    assert "DIVIDE" in ops and "LENGTH" in ops
    light.data.gl_lighting.quadratic_attenuation = 0.25
    both = _operations(material)
    # k_c + d (k_l + k_q d): one multiply-add more, on d, and no d²
    assert both.count("MULTIPLY_ADD") == ops.count("MULTIPLY_ADD") + 1
    assert both.count("DOT_PRODUCT") == ops.count("DOT_PRODUCT")
    light.data.gl_lighting.linear_attenuation = 0.0
    quadratic = _operations(material)
    assert "LENGTH" not in quadratic  # k_c + k_q d² needs d² = VP·VP, not d
    assert quadratic.count("DOT_PRODUCT") == ops.count("DOT_PRODUCT") + 1
    light.data.gl_lighting.quadratic_attenuation = 0.0
    assert "DIVIDE" not in _operations(material)


def test_animated_values_are_never_pruned(gl):
    material, light = _scene_with("POINT")
    light.data["gl_linear_attenuation"] = 0.0
    light.data.keyframe_insert('["gl_linear_attenuation"]', frame=1)
    bpy.ops.gl_lighting.apply()
    assert "DIVIDE" in _operations(material)  # zero now, but animated: kept live


def test_material_values_stay_live_without_a_rebuild(gl):
    material, _ = _scene_with("SUN")
    group = material.node_tree.nodes["GL Lighting"].node_tree
    material.gl_lighting.diffuse = (0.3, 0.6, 0.9)
    bpy.context.view_layer.update()
    assert material.node_tree.nodes["GL Lighting"].node_tree is group  # same tree, no rebuild
    value = tuple(material.node_tree.nodes["GL Lighting"].inputs["Diffuse"].default_value)[:3]
    assert all(abs(a - b) < 1e-6 for a, b in zip(value, (0.3, 0.6, 0.9), strict=True))


def test_full_tree_renders_the_same_image_with_more_nodes(gl):
    import exact_render
    import numpy as np

    material, light = _scene_with("SPOT", specular=(0.5, 0.5, 0.5), shininess=12.0)
    scene = bpy.context.scene
    scene.camera.location, scene.camera.rotation_euler = (0, -6, 0), (math.radians(90), 0, 0)
    light.location, light.rotation_euler = (1.0, -3.0, 2.0), (math.radians(60), 0, 0)
    exact_render.set_up_exact_cycles(scene, 48, 36)
    pruned_count = material.gl_lighting.node_count
    pruned = exact_render.render(scene)
    scene.gl_lighting.prune = False
    full_count = material.gl_lighting.node_count
    full = exact_render.render(scene)
    assert full_count > pruned_count + 5
    assert pruned.covered.sum() > 200 and pruned.color.max() > 0.1
    assert np.abs(full.color - pruned.color).max() <= 1e-6
