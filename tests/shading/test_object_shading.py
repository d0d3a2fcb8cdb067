"""Shading per object: ``Object.gl_lighting.shading`` picks FLAT, GOURAUD
or PHONG for one object ('SCENE': the scene's); one material shared by a Gouraud and a
Phong object renders each right; ``set_shading`` still sets the scene's; Apply to Selected
never changes how an unselected object renders."""

from __future__ import annotations

import bpy
import numpy as np
from pass_reference import corner_reference, interpolated
from scenes import GLScene

CORNER_TOLERANCE = 1e-5
PIXEL_TOLERANCE = 1e-4


def _scene() -> tuple[GLScene, bpy.types.Material, object, object]:
    """A plane and a sphere sharing one material, a point light with specular (so Gouraud
    and Phong differ on the plane) and a sun."""
    gls = GLScene(96, 48)
    gls.camera((0.0, -9.0, 2.0), target=(0.0, 0.0, 0.0), lens=40.0)
    gls.light("POINT", (1.0, -3.0, 2.0), diffuse=(0.9, 0.8, 0.7), specular=(1.0, 1.0, 1.0),
              quadratic=0.05)
    gls.light("SUN", toward=(-0.5, -1.0, 0.3), diffuse=(0.2, 0.3, 0.4))
    material = gls.material("Shared", diffuse=(0.7, 0.4, 0.3), specular=(0.8, 0.8, 0.8),
                            shininess=12.0)
    plane = gls.plane("Plane", material, location=(-1.8, 0.0, 0.0), size=1.5,
                      rotation_deg=(80.0, 0.0, 20.0), cuts=2)
    sphere = gls.sphere("Sphere", material, location=(1.8, 0.0, 0.0), radius=1.2)
    return gls, material, plane, sphere


def _pixels(part, render) -> np.ndarray:
    h, w = render.covered.shape
    return render.covered & part.contains(render.position.reshape(-1, 3)).reshape(h, w)


def _check_gouraud(gls: GLScene, part, render) -> np.ndarray:
    """The stored corner colours are the reference's, and each pixel their interpolation;
    returns the pixels."""
    got, expected = corner_reference(gls, part.obj, part.material)
    assert np.abs(got - expected).max() <= CORNER_TOLERANCE
    assert np.ptp(expected, axis=0).max() > 0.1  # the corners differ
    mask = _pixels(part, render)
    assert mask.sum() > 200
    drawn = interpolated(part.obj, expected, render.position[mask])
    assert not np.isnan(drawn).any()
    assert np.abs(render.color[mask] - drawn).max() <= CORNER_TOLERANCE
    return drawn


def test_one_material_renders_gouraud_and_phong_objects_each_right(gl):
    gls, material, plane, sphere = _scene()
    plane.obj.gl_lighting.shading = "GOURAUD"
    gls.apply()
    assert sphere.obj.gl_lighting.shading == "SCENE"
    render = gls.render()
    compared = gls.compare(render)
    drawn = _check_gouraud(gls, plane, render)
    # ... which is not the per-pixel look: the test tells the two apart
    assert np.abs(compared.expected[compared.part_masks["Plane"]] - drawn).max() > 1e-3
    sphere_only = compared.compared & compared.part_masks["Sphere"]
    assert sphere_only.sum() > 200
    error = np.abs(render.color - compared.expected).max(axis=-1)[sphere_only]
    assert error.max() <= PIXEL_TOLERANCE


def _domain(obj: bpy.types.Object) -> str | None:
    mesh = obj.evaluated_get(bpy.context.evaluated_depsgraph_get()).data
    attribute = mesh.attributes.get("gl_lighting_color")
    return attribute.domain if attribute is not None else None


def test_set_shading_sets_the_scene_and_objects_with_their_own_keep_it(gl):
    gls, material, plane, sphere = _scene()
    plane.obj.gl_lighting.shading = "GOURAUD"
    gls.apply()
    assert (_domain(plane.obj), _domain(sphere.obj)) == ("CORNER", None)
    assert bpy.ops.gl_lighting.set_shading(mode="FLAT") == {"FINISHED"}
    assert gls.scene.gl_lighting.shading == "FLAT"
    assert (_domain(plane.obj), _domain(sphere.obj)) == ("CORNER", "FACE")
    sphere.obj.gl_lighting.shading = "PHONG"  # the object's own switch rebuilds at once
    assert (_domain(plane.obj), _domain(sphere.obj)) == ("CORNER", None)
    render = gls.render()
    compared = gls.compare(render)
    _check_gouraud(gls, plane, render)
    mask = compared.compared & compared.part_masks["Sphere"]
    assert np.abs(render.color - compared.expected).max(axis=-1)[mask].max() <= PIXEL_TOLERANCE


def _select_only(obj: bpy.types.Object) -> None:
    for other in bpy.context.view_layer.objects:
        other.select_set(other == obj)
    bpy.context.view_layer.objects.active = obj


def _own_shader(material: bpy.types.Material) -> None:
    """The user's surface: the normal as an emitted colour, and a displacement on the same
    output (a noise-free shader, so that pixels can be compared exactly)."""
    tree = material.node_tree
    output = next(n for n in tree.nodes if n.type == "OUTPUT_MATERIAL")
    geometry = tree.nodes.new("ShaderNodeNewGeometry")
    emission = tree.nodes.new("ShaderNodeEmission")
    tree.links.new(geometry.outputs["Normal"], emission.inputs["Color"])
    tree.links.new(emission.outputs[0], output.inputs["Surface"])
    displacement = tree.nodes.new("ShaderNodeDisplacement")  # bumps the normal it shows
    displacement.inputs["Scale"].default_value = 0.3
    tree.links.new(tree.nodes.new("ShaderNodeTexNoise").outputs["Fac"],
                   displacement.inputs["Height"])
    tree.links.new(displacement.outputs[0], output.inputs["Displacement"])


def test_apply_to_selected_never_changes_an_unselected_object(gl):
    """Scene in Gouraud; the plane and the sphere share a material with the user's own
    shader. Applying to the plane leaves the sphere's pixels as they were; applying to the
    sphere next leaves the plane's; Revert gives back the user's pixels."""
    gls, material, plane, sphere = _scene()
    gls.scene.gl_lighting.shading = "GOURAUD"
    _own_shader(material)
    own = gls.render()
    assert own.color[own.covered].max() > 0.05  # the user's shader shows

    _select_only(plane.obj)
    assert bpy.ops.gl_lighting.apply(selected_only=True) == {"FINISHED"}
    first = gls.render()
    sphere_pixels = _pixels(sphere, first)
    assert sphere_pixels.sum() > 200
    assert np.abs(first.color[sphere_pixels] - own.color[sphere_pixels]).max() <= 1e-6
    # the bump stays: its own displacement
    assert np.abs(first.normal[sphere_pixels] - own.normal[sphere_pixels]).max() <= 1e-6
    _check_gouraud(gls, plane, first)

    _select_only(sphere.obj)
    sphere.obj.gl_lighting.shading = "PHONG"
    assert bpy.ops.gl_lighting.apply(selected_only=True) == {"FINISHED"}
    second = gls.render()
    compared = gls.compare(second)
    plane_pixels = _pixels(plane, second)
    assert np.abs(second.color[plane_pixels] - first.color[plane_pixels]).max() <= 1e-6
    mask = compared.compared & compared.part_masks["Sphere"]
    assert np.abs(second.color - compared.expected).max(axis=-1)[mask].max() <= PIXEL_TOLERANCE

    assert bpy.ops.gl_lighting.revert() == {"FINISHED"}
    back = gls.render()
    assert np.abs(back.color - own.color).max() <= 1e-6
    assert "gl_lighting_look" not in plane.obj and "gl_lighting_look" not in sphere.obj


def test_an_object_given_the_material_later_renders_its_own_shader_not_black(gl):
    """All users of the material are Gouraud (no per-pixel tree in it); a new object gets
    the material after Apply: the live update gives it the user's shader."""
    gls, material, plane, sphere = _scene()
    gls.scene.gl_lighting.shading = "GOURAUD"
    _own_shader(material)
    own = gls.render()
    slot = sphere.obj.material_slots[0]
    slot.link, slot.material = "OBJECT", None  # not a user while the look is applied
    _select_only(plane.obj)
    assert bpy.ops.gl_lighting.apply(selected_only=True) == {"FINISHED"}
    slot.material = material
    bpy.context.view_layer.update()
    render = gls.render()
    pixels = _pixels(sphere, render)
    assert pixels.sum() > 200
    assert np.abs(render.color[pixels] - own.color[pixels]).max() <= 1e-6
