"""Instances under Flat and Gouraud are lit where each instance is: a
flat-faced cube drawn through two collection instances and another through a Geometry Nodes
instance, each rotated, scaled and moved, equals the float64 reference of the Phong look
(on flat faces under suns and an infinite viewer every mode gives each face one colour)."""

from __future__ import annotations

import math

import bmesh
import bpy
import numpy as np
import pytest
from pass_reference import compare_by_passes
from scenes import GLScene

TOLERANCE = 1e-4


def _cube(name: str, material: bpy.types.Material,
          collection: bpy.types.Collection) -> bpy.types.Object:
    bm = bmesh.new()
    bmesh.ops.create_cube(bm, size=1.0)
    mesh = bpy.data.meshes.new("Cube")
    bm.to_mesh(mesh)
    bm.free()
    mesh.materials.append(material)
    cube = bpy.data.objects.new(name, mesh)
    collection.objects.link(cube)
    return cube


def _geometry_nodes_instance(gls: GLScene, cube: bpy.types.Object) -> bpy.types.Object:
    """An object whose own Geometry Nodes modifier instances the cube and transforms it."""
    tree = bpy.data.node_groups.new("Scatter", "GeometryNodeTree")
    tree.interface.new_socket("Geometry", in_out="INPUT", socket_type="NodeSocketGeometry")
    tree.interface.new_socket("Geometry", in_out="OUTPUT", socket_type="NodeSocketGeometry")
    tree.nodes.new("NodeGroupInput")
    out = tree.nodes.new("NodeGroupOutput")
    info = tree.nodes.new("GeometryNodeObjectInfo")
    info.inputs["Object"].default_value = cube
    info.inputs["As Instance"].default_value = True
    transform = tree.nodes.new("GeometryNodeTransform")
    transform.inputs["Translation"].default_value = (0.0, 1.0, -1.4)
    transform.inputs["Rotation"].default_value = (0.5, 0.9, -0.3)
    transform.inputs["Scale"].default_value = (0.6, 1.1, 0.8)
    tree.links.new(info.outputs["Geometry"], transform.inputs["Geometry"])
    tree.links.new(transform.outputs[0], out.inputs[0])
    scatter = bpy.data.objects.new("Scatter", bpy.data.meshes.new("Scatter"))
    gls.scene.collection.objects.link(scatter)
    scatter.location = (2.2, 0.0, 0.0)
    scatter.modifiers.new("Scatter", "NODES").node_group = tree
    return scatter


@pytest.mark.parametrize("shading", ["FLAT", "GOURAUD"])
def test_instances_are_lit_where_they_are(gl, shading):
    gls = GLScene(96, 64)
    gls.set_scene(two_sided=True, global_ambient=0.05)
    gls.scene.gl_lighting.shading = shading
    gls.camera((1.0, -10.0, 4.0), target=(0.5, 0.0, 0.0), lens=40.0)
    gls.light("SUN", toward=(0.4, -0.8, 0.6), diffuse=(0.8, 0.7, 0.6),
              specular=(0.6, 0.6, 0.6))
    gls.light("SUN", toward=(-0.7, -0.2, -0.3), diffuse=(0.2, 0.3, 0.5))
    material = gls.material("Cube", diffuse=(0.9, 0.6, 0.3), specular=(0.7, 0.7, 0.7),
                            shininess=6.0)
    source = bpy.data.collections.new("Source")  # not in the scene: drawn only as instances
    _cube("Cube", material, source)
    for i, (location, rotation, scale) in enumerate((
            ((-2.5, 0.0, 1.0), (20.0, 35.0, 10.0), (1.4, 0.7, 1.0)),
            ((-0.2, 1.0, -0.5), (-40.0, 10.0, 65.0), (0.9, 1.3, 1.6)))):
        empty = bpy.data.objects.new(f"Instance {i}", None)
        empty.instance_type, empty.instance_collection = "COLLECTION", source
        empty.location = location
        empty.rotation_euler = [math.radians(a) for a in rotation]
        empty.scale = scale
        gls.scene.collection.objects.link(empty)
    # The Geometry Nodes instance is of another cube, in the scene but not rendered itself.
    scattered = _cube("Scattered", material, gls.scene.collection)
    scattered.hide_render = True
    _geometry_nodes_instance(gls, scattered)

    report = gl.addon.look.apply(gls.scene)
    notes = [w for w in report.warnings if "per pixel" in w]
    assert len(notes) == 1 and "instances" in notes[0], notes
    assert "'Cube'" in notes[0] and "'Scattered'" in notes[0], notes
    render = gls.render()
    error, compared = compare_by_passes(gls, render, "Cube")
    assert compared.sum() > 300
    assert error.max() <= TOLERANCE
    assert len(np.unique(render.color[compared].round(3), axis=0)) >= 6  # faces differ
