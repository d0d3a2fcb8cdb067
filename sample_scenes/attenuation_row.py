"""Attenuation: three rows of equal spheres at increasing distance from a light, one row
each for constant, linear and quadratic attenuation (top to bottom).

GL's att = 1 / (k_c + k_l·d + k_q·d²) with (k_c, k_l, k_q) = (1, 0, 0), (0, 1/d₀, 0) and
(0, 0, 1/d₀²), so all three rows start at full strength at the first sphere (d₀ = 2) and
fall off as 1, d₀/d and (d₀/d)² up to d = 9.

Every GL light lights every object, so a row's light is a spot with spot exponent 0 (inside
its cone exactly a point light) lying on the row's axis and aimed along it, with a cutoff of
14.5°: just wide enough for its own row, too narrow to reach the others.  A small emissive
sphere marks each light.  The camera is orthographic, so far spheres are not drawn smaller.
"""

from __future__ import annotations

import math

import bpy

from . import common

NEAREST = 2.0
DISTANCES = (2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0)
RADIUS = 0.45
ROW_SPACING = 3.2
CUTOFF = 14.5  # degrees: asin(RADIUS / NEAREST) = 13° plus a margin
ROWS = (
    ("constant", (1.0, 0.0, 0.0)),
    ("linear", (0.0, 1.0 / NEAREST, 0.0)),
    ("quadratic", (0.0, 0.0, 1.0 / NEAREST ** 2)),
)


def build(scene: bpy.types.Scene) -> None:
    common.dark_world(scene)
    scene.gl_lighting.global_ambient = (0.2, 0.2, 0.2)

    sphere_material = common.gl_material("Sphere", ambient=(0.2, 0.2, 0.2),
                                         diffuse=(0.8, 0.8, 0.8), specular=(0.5, 0.5, 0.5),
                                         shininess=32.0)
    marker_material = common.gl_material("Light Marker", emission=(1.0, 0.9, 0.6),
                                         ambient=(0.0, 0.0, 0.0), diffuse=(0.0, 0.0, 0.0))
    for row, (name, attenuation) in enumerate(ROWS):
        z = (1 - row) * ROW_SPACING
        common.gl_light(scene, f"Light {name}", "SPOT", (0.0, 0.0, z),
                        target=(DISTANCES[-1], 0.0, z), attenuation=attenuation,
                        spot_cutoff=CUTOFF, spot_exponent=0.0)
        common.mesh_object(scene, f"Marker {name}",
                           common.uv_sphere_mesh(f"Marker {name}", 0.12, 16, 8),
                           marker_material, location=(0.0, 0.0, z))
        for d in DISTANCES:
            label = f"{name} d={d:g}"
            common.mesh_object(scene, label, common.uv_sphere_mesh(label, RADIUS, 48, 24),
                               sphere_material, location=(d, 0.0, z))

    # Orthographic, from the front and a little from the lights' side, so the lit
    # hemispheres (facing -X) are in view.
    centre = (0.5 * (DISTANCES[-1] + RADIUS - 0.2), 0.0, 0.0)
    azimuth = math.radians(35.0)
    eye = (centre[0] - 30.0 * math.sin(azimuth), -30.0 * math.cos(azimuth), 3.0)
    width = (DISTANCES[-1] + 1.0) * math.cos(azimuth) + 1.2
    height = 2 * ROW_SPACING + 2 * RADIUS + 1.2
    common.camera(scene, eye, centre, ortho_scale=common.fit_ortho_scale(scene, width, height))
    common.apply_gl_look(scene)
