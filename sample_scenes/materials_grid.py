"""The classic OpenGL material spheres: Kilgard's 24 "teapots" materials on a 6 × 4 grid.

One row per family, top to bottom: gems (emerald … turquoise), metals (brass … silver),
plastics and rubbers, in the order of ``material_table.MATERIALS``.  As in Kilgard's
``teapots.c``: one directional light at GL position (0, 3, 3, 0) in eye space (above and
toward the viewer), light ambient 0, diffuse and specular 1, scene ambient 0.2, non-local
viewer, orthographic view; a dark background.  Object and material names are the material
names ("emerald", "black plastic", ...).
"""

from __future__ import annotations

import bpy

from . import common
from .material_table import MATERIALS

COLUMNS, ROWS = 6, 4
SPACING_X, SPACING_Z = 2.55, 2.3
RADIUS = 1.0
BACKGROUND = (0.05, 0.05, 0.06)  # dark, but light enough for black plastic's silhouette


def build(scene: bpy.types.Scene) -> None:
    common.dark_world(scene, BACKGROUND)
    gl = scene.gl_lighting
    gl.global_ambient = (0.2, 0.2, 0.2)
    gl.local_viewer = False

    # Spheres in the XZ plane, viewed from -Y: eye space x → world X, y → Z, z → -Y.
    for index, entry in enumerate(MATERIALS):
        column, row = index % COLUMNS, index // COLUMNS
        x = (column - (COLUMNS - 1) / 2) * SPACING_X
        z = ((ROWS - 1) / 2 - row) * SPACING_Z
        material = common.gl_material(entry.name, ambient=entry.ambient,
                                      diffuse=entry.diffuse, specular=entry.specular,
                                      shininess=entry.shininess)
        mesh = common.uv_sphere_mesh(entry.name, RADIUS, segments=64, rings=32)
        common.mesh_object(scene, entry.name, mesh, material, location=(x, 0.0, z))

    margin = 0.35
    width = COLUMNS * SPACING_X - SPACING_X + 2 * RADIUS + 2 * margin
    height = (ROWS - 1) * SPACING_Z + 2 * RADIUS + 2 * margin
    common.camera(scene, (0.0, -20.0, 0.0), (0.0, 0.0, 0.0),
                  ortho_scale=common.fit_ortho_scale(scene, width, height))
    # GL_POSITION (0, 3, 3, 0) in eye space: from above (+Z) and from the viewer (-Y).
    common.gl_light(scene, "Light", "SUN", (0.0, -6.0, 6.0), target=(0.0, 0.0, 0.0))
    common.apply_gl_look(scene)
