"""Spot exponents: five spot lights side by side over a finely subdivided white plane, with
GL spot exponents 0, 2, 8, 32 and 128 (left to right).

Each spot points straight down from 2 units with a cutoff of 40°, no attenuation; inside the
cone GL scales the light by (−l·s_dir)^exponent, so the pools go from a hard-edged disc
(exponent 0, only the n·l falloff) to a small hot spot (128).  The plane is subdivided
(0.1-unit quads) so the same scene serves per-vertex (Gouraud) shading.
"""

from __future__ import annotations

import bpy

from . import common

EXPONENTS = (0.0, 2.0, 8.0, 32.0, 128.0)
HEIGHT = 2.0
CUTOFF = 40.0
SPACING = 3.7


def build(scene: bpy.types.Scene) -> None:
    common.dark_world(scene)
    scene.gl_lighting.global_ambient = (0.2, 0.2, 0.2)

    width = SPACING * len(EXPONENTS)
    depth = width  # at least as deep as the picture for any usual aspect
    plane = common.gl_material("Plane", ambient=(0.2, 0.2, 0.2), diffuse=(0.8, 0.8, 0.8),
                               specular=(0.0, 0.0, 0.0))
    common.mesh_object(scene, "Plane",
                       common.grid_mesh("Plane", width, depth, int(width * 10), int(depth * 10)),
                       plane, smooth=False)
    for i, exponent in enumerate(EXPONENTS):
        x = (i - (len(EXPONENTS) - 1) / 2) * SPACING
        common.gl_light(scene, f"Spot exponent {exponent:g}", "SPOT", (x, 0.0, HEIGHT),
                        target=(x, 0.0, 0.0), spot_cutoff=CUTOFF, spot_exponent=exponent)

    # straight down, orthographic: the pools are true circles
    common.camera(scene, (0.0, 0.0, 20.0), (0.0, 0.0, 0.0),
                  ortho_scale=common.fit_ortho_scale(scene, width, 2.0 * SPACING))
    common.apply_gl_look(scene)
