"""The terms of the equation side by side: emission, ambient, diffuse, specular and their sum
(columns) for Blinn's half vector (top row) and Phong's mirror vector (bottom row).

Each column's material keeps only its term (the others' GL values are 0), the last one has
them all, so no special code is needed: the picture is the equation taken apart
(OpenGL ES 1.1 §2.12.1). The specular model is a scene setting, so the Phong row lives in a
second scene, "<scene> · Phong", which is the first one's background set (Scene > Background
Scene): Blender renders its objects in the same image with the same camera and render
settings, and each row keeps the look its own scene applied.

Render it (``docs/terms.png``: out/terms.png) with
``python -m sample_scenes.render_main --scene terms --resolution 640 280 --samples 16``.
"""

from __future__ import annotations

import bpy

from . import common

COLUMNS = ("emission", "ambient", "diffuse", "specular", "sum")
SPACING = 2.4
ROW_GAP = 2.5
RADIUS = 1.0
# One palette: a warm orange, with a white highlight.
EMISSION = (0.25, 0.1, 0.02)
AMBIENT = (0.6, 0.35, 0.15)
DIFFUSE = (0.75, 0.4, 0.15)
SPECULAR = (0.8, 0.8, 0.8)
SHININESS = 12.0
LABEL = (0.85, 0.85, 0.85)


def _material(name: str, column: str) -> bpy.types.Material:
    """The palette's material with only ``column``'s term left (all of them for "sum")."""
    keep = set(COLUMNS[:4]) if column == "sum" else {column}
    zero = (0.0, 0.0, 0.0)
    return common.gl_material(
        name, emission=EMISSION if "emission" in keep else zero,
        ambient=AMBIENT if "ambient" in keep else zero,
        diffuse=DIFFUSE if "diffuse" in keep else zero,
        specular=SPECULAR if "specular" in keep else zero, shininess=SHININESS)


def _label(scene: bpy.types.Scene, text: str, location, size: float = 0.45) -> None:
    """``text`` as a mesh (a font object is not lit), standing in the XZ plane toward -Y, in
    an emission-only GL material."""
    curve = bpy.data.curves.new(f"Label {text}", "FONT")
    curve.body, curve.size, curve.align_x, curve.align_y = text, size, "CENTER", "CENTER"
    font = bpy.data.objects.new(f"Label {text}", curve)
    bpy.context.scene.collection.objects.link(font)  # evaluated in the context's depsgraph
    depsgraph = bpy.context.evaluated_depsgraph_get()
    mesh = bpy.data.meshes.new_from_object(font.evaluated_get(depsgraph))
    bpy.data.objects.remove(font)
    bpy.data.curves.remove(curve)
    material = common.gl_material(f"Label {text}", emission=LABEL, ambient=(0.0, 0.0, 0.0),
                                  diffuse=(0.0, 0.0, 0.0))
    obj = common.mesh_object(scene, f"Label {text}", mesh, material, location=location,
                             smooth=False)
    obj.rotation_euler = (1.5707963267948966, 0.0, 0.0)


def _row(scene: bpy.types.Scene, model: str, z: float, suffix: str) -> None:
    """One row of spheres under the same lights, lit with ``model``."""
    settings = scene.gl_lighting
    settings.global_ambient = (0.25, 0.25, 0.3)
    settings.specular_model = model
    settings.local_viewer = False  # GL's default
    for i, column in enumerate(COLUMNS):
        x = (i - (len(COLUMNS) - 1) / 2) * SPACING
        material = _material(f"{column}{suffix}", column)
        mesh = common.uv_sphere_mesh(f"{column}{suffix}", RADIUS, segments=64, rings=32)
        common.mesh_object(scene, f"{column}{suffix}", mesh, material, location=(x, 0.0, z))
        if z > 0.0:
            _label(scene, column, (x, 0.0, z + RADIUS + 0.45))
    _label(scene, model.title(), (-(len(COLUMNS) / 2) * SPACING - 0.6, 0.0, z), size=0.4)
    common.gl_light(scene, f"Key{suffix}", "POINT", (-4.0, -6.0, z + 4.0),
                    ambient=(0.15, 0.15, 0.15), attenuation=(1.0, 0.0, 0.004))
    common.gl_light(scene, f"Rim{suffix}", "SUN", (6.0, 1.0, z + 1.5), target=(0.0, 0.0, z),
                    diffuse=(0.2, 0.22, 0.3), specular=(0.0, 0.0, 0.0))


def build(scene: bpy.types.Scene) -> None:
    common.dark_world(scene)
    # The frame: row labels on the left (x ≈ -7.3), column labels on top (z ≈ 2.9).
    width, height, center = 13.6, 5.6, (-0.75, 0.35)
    camera_location = (center[0], -20.0, center[1])
    target = (center[0], 0.0, center[1])
    common.camera(scene, camera_location, target,
                  ortho_scale=common.fit_ortho_scale(scene, width, height))
    _row(scene, "BLINN", ROW_GAP / 2, "")
    common.apply_gl_look(scene)

    phong = bpy.data.scenes.new(f"{scene.name} · Phong")
    common.camera(phong, camera_location, target, ortho_scale=1.0)
    _row(phong, "PHONG", -ROW_GAP / 2, " · Phong")
    common.apply_gl_look(phong)
    scene.background_set = phong
