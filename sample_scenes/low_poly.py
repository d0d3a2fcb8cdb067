"""Low poly: a 12 × 6 UV sphere (smooth shaded) and a coarse 6 × 6 plane under one spot
light, to compare the shading modes (``scene.gl_lighting.shading``: FLAT lights each face
once, GOURAUD each vertex, PHONG each pixel).  Render it with e.g.
``python -m sample_scenes.render_main --scene low_poly --shading GOURAUD``.

The shiny red material and the spot's tight cone and exponent are chosen so the classic
per-vertex artefacts show: a highlight that jumps between vertices and a blocky spot pool.
"""

from __future__ import annotations

import bpy

from . import common


def build(scene: bpy.types.Scene) -> None:
    common.dark_world(scene)
    scene.gl_lighting.global_ambient = (0.2, 0.2, 0.2)

    red = common.gl_material("Red Plastic", ambient=(0.1, 0.0, 0.0), diffuse=(0.6, 0.05, 0.05),
                             specular=(0.8, 0.8, 0.8), shininess=40.0)
    common.mesh_object(scene, "Sphere", common.uv_sphere_mesh("Sphere", 1.0, 12, 6), red,
                       location=(0.0, 0.0, 1.0))
    floor = common.gl_material("Floor", ambient=(0.2, 0.2, 0.2), diffuse=(0.7, 0.7, 0.7),
                               specular=(0.3, 0.3, 0.3), shininess=16.0)
    common.mesh_object(scene, "Floor", common.grid_mesh("Floor", 8.0, 8.0, 6, 6), floor,
                       smooth=False)

    # A wide spot for the sphere, and a narrow one aimed at the centre of a floor face: its
    # pool (radius 5·tan 8° = 0.7) falls between the vertices (0.94 away), so per-vertex
    # lighting misses it altogether and per-pixel lighting shows it.
    common.gl_light(scene, "Spot", "SPOT", (-1.0, -1.2, 5.0), target=(0.0, 0.0, 1.0),
                    spot_cutoff=25.0, spot_exponent=10.0)
    common.gl_light(scene, "Pin Spot", "SPOT", (0.667, -2.0, 5.0), target=(0.667, -2.0, 0.0),
                    spot_cutoff=8.0, spot_exponent=2.0)
    common.camera(scene, (0.0, -8.5, 5.5), (0.0, 0.0, 0.5), lens=38.0)
    common.apply_gl_look(scene)
