"""Analytic normals: a sphere and a torus built from their equations (parametric p(u, v),
normal p_u × p_v, checked against the implicit ∇f), each carrying its exact normals as the
``gl_analytic_normal`` attribute and lit with them (``gl_lighting.set_normals`` method
ANALYTIC), beside the same meshes with Blender's own averaged normals. At this coarse
resolution the highlights differ visibly: averaging is where the Gouraud artefacts start.
"""

from __future__ import annotations

import bpy

from . import analytic_surfaces, common


def build(scene: bpy.types.Scene) -> None:
    common.dark_world(scene)
    chrome = common.gl_material("Chrome", ambient=(0.25, 0.25, 0.25), diffuse=(0.4, 0.4, 0.4),
                                specular=(0.774597,) * 3, shininess=76.8)
    gold = common.gl_material("Gold", ambient=(0.24725, 0.1995, 0.0745),
                              diffuse=(0.75164, 0.60648, 0.22648),
                              specular=(0.628281, 0.555802, 0.366065), shininess=51.2)
    analytic = []
    for row, normals in enumerate(("analytic", "averaged")):
        z = 1.3 - 2.6 * row  # analytic above, averaged below
        sphere = common.mesh_object(
            scene, f"Sphere ({normals})", analytic_surfaces.sphere_mesh(
                f"Sphere ({normals})", 12, 6), chrome, location=(-1.4, 0.0, z))
        torus = common.mesh_object(
            scene, f"Torus ({normals})", analytic_surfaces.torus_mesh(
                f"Torus ({normals})", 16, 8), gold, location=(1.6, 0.0, z))
        if normals == "analytic":
            analytic += [sphere, torus]
    common.gl_light(scene, "Key", "POINT", (-2.5, -6.0, 3.0))
    common.camera(scene, (0.0, -9.0, 0.0), (0.0, 0.0, 0.0), lens=33.0)
    bpy.context.view_layer.update()  # newly linked objects get their bases (selectable) here
    for obj in bpy.context.view_layer.objects:
        obj.select_set(obj in analytic)
    bpy.context.view_layer.objects.active = analytic[0]
    bpy.ops.gl_lighting.set_normals(method="ANALYTIC")
    common.apply_gl_look(scene)
