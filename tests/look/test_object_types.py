"""Every object that renders a surface takes the GL look: curves (bevel,
extrude), text, NURBS surfaces and metaballs, per pixel exactly like meshes; under Flat and
Gouraud the ones a Geometry Nodes modifier runs on (curves, text) are lit per vertex, the
others per pixel with one note; a material shared across them renders right on each."""

from __future__ import annotations

import math

import bpy
import numpy as np
import pytest
from pass_reference import compare_by_passes, stored_and_reference
from scenes import GLScene

PIXEL_TOLERANCE = 1e-4
CORNER_TOLERANCE = 1e-5
# A glyph's faces are n-gons of dozens of corners; Geometry Nodes lights each at the float32
# mean of its corners with a float32 Newell normal (measured: 1.2e-5 off on one face of "G").
NGON_TOLERANCE = 2e-5
SLOTS = {"Curve": -4.5, "Text": -1.5, "Surface": 1.5, "Metaball": 4.5}  # object: world x


def _link(gls: GLScene, name: str, data, material) -> bpy.types.Object:
    data.materials.append(material)
    obj = bpy.data.objects.new(name, data)
    gls.scene.collection.objects.link(obj)
    obj.location.x = SLOTS[name]
    return obj


def _objects(gls: GLScene, materials: dict[str, bpy.types.Material]) -> dict:
    curve = bpy.data.curves.new("Curve", "CURVE")
    curve.dimensions, curve.bevel_depth, curve.use_fill_caps = "3D", 0.35, True
    curve.extrude = 0.2
    spline = curve.splines.new("BEZIER")
    spline.bezier_points.add(1)
    for point, co in zip(spline.bezier_points, ((0.0, 0.0, -1.0), (0.2, 0.3, 1.0)),
                         strict=True):
        point.co, point.handle_left_type, point.handle_right_type = co, "AUTO", "AUTO"
    text = bpy.data.curves.new("Text", "FONT")
    text.body, text.size, text.extrude, text.bevel_depth = "G", 2.0, 0.3, 0.05
    text.align_x, text.align_y = "CENTER", "CENTER"
    objects = {"Curve": _link(gls, "Curve", curve, materials["Curve"]),
               "Text": _link(gls, "Text", text, materials["Text"])}
    objects["Text"].rotation_euler = (math.radians(70), 0.0, math.radians(10))
    bpy.ops.surface.primitive_nurbs_surface_sphere_add(radius=1.0, location=(SLOTS["Surface"],
                                                                               0.0, 0.0))
    surface = bpy.context.active_object
    surface.name = "Surface"
    surface.data.materials.append(materials["Surface"])
    metaball = bpy.data.metaballs.new("Metaball")
    for offset in (-0.4, 0.4):
        element = metaball.elements.new()
        element.co, element.radius = (0.0, 0.0, offset), 0.8
    objects["Surface"] = surface
    objects["Metaball"] = _link(gls, "Metaball", metaball, materials["Metaball"])
    return objects


def _scene(shading: str, shared: bool = False):
    gls = GLScene(128, 48)
    gls.set_scene(two_sided=True, global_ambient=0.1)
    gls.scene.gl_lighting.shading = shading
    gls.camera((0.0, -14.0, 3.0), target=(0.0, 0.0, 0.0), lens=45.0)
    gls.light("SUN", toward=(0.3, -1.0, 0.8), diffuse=(0.7, 0.6, 0.5),
              specular=(0.5, 0.5, 0.5))
    gls.light("POINT", (-2.0, -5.0, 2.0), diffuse=(0.3, 0.4, 0.6), specular=(0.8, 0.8, 0.8),
              linear=0.05)
    one = gls.material("Shared", diffuse=(0.8, 0.3, 0.2), specular=(0.6, 0.6, 0.6),
                       shininess=20.0)
    materials = {name: one if shared else gls.material(
        name, diffuse=(0.2 + 0.2 * k, 0.5, 0.9 - 0.2 * k), specular=(0.5, 0.5, 0.5),
        shininess=10.0 + 5 * k) for k, name in enumerate(SLOTS)}
    return gls, _objects(gls, materials), materials


def _mask(render, name: str) -> np.ndarray:
    return np.abs(render.position[..., 0] - SLOTS[name]) < 1.4


def _apply(gls: GLScene):
    report = gl_look().apply(gls.scene)
    bpy.context.view_layer.update()
    return report


def gl_look():
    import blender_utils

    return blender_utils.module().addon.look


def test_every_surface_type_gets_the_phong_look_like_a_mesh(gl):
    gls, objects, materials = _scene("PHONG")
    report = _apply(gls)
    assert not report.skipped, report.skipped
    render = gls.render()
    for name in SLOTS:
        error, compared = compare_by_passes(gls, render, materials[name].name,
                                            _mask(render, name))
        assert compared.sum() > 40, name
        assert error.max() <= PIXEL_TOLERANCE, (name, error.max())
        assert render.color[compared].std() > 0.02  # lit, not flat or black


@pytest.mark.parametrize(("shading", "shared"), [("GOURAUD", False), ("GOURAUD", True),
                                                 ("FLAT", True)])
def test_flat_and_gouraud_light_curves_and_text_per_vertex_the_rest_per_pixel(gl, shading,
                                                                               shared):
    gls, objects, materials = _scene(shading, shared)
    report = _apply(gls)
    notes = [w for w in report.warnings if "per pixel" in w]
    assert len(notes) == 1, report.warnings  # said once, naming both
    assert "'Surface'" in notes[0] and "'Metaball'" in notes[0], notes
    assert "'Curve'" not in notes[0] and "'Text'" not in notes[0], notes
    for name in ("Curve", "Text"):
        got, expected = stored_and_reference(gls, objects[name], materials[name].name,
                                             shading)
        tolerance = NGON_TOLERANCE if (shading, name) == ("FLAT", "Text") else CORNER_TOLERANCE
        assert np.abs(got - expected).max() <= tolerance, name
        assert np.ptp(expected, axis=0).max() > 0.1  # per-vertex/face colours differ
    render = gls.render()
    for name in ("Surface", "Metaball"):  # never black: the per-pixel model where no colour
        error, compared = compare_by_passes(gls, render, materials[name].name,
                                            _mask(render, name))
        assert compared.sum() > 40, name
        assert error.max() <= PIXEL_TOLERANCE, (name, error.max())
    for name in ("Curve", "Text"):  # lit from the stored colours, not black either
        assert render.color[render.covered & _mask(render, name)].max() > 0.2, name
