"""A saved .blend with the GL look is self-contained: it renders the same, pixel for pixel, in
a Blender that does not have the add-on (fresh user folder, auto-run scripts off), its
drivers all work there, and the add-on, installed later, takes the file up again.
"""

from __future__ import annotations

import math

import bpy
import numpy as np
import pytest
import tree_dump as td
from exact_render import read_exr, render, set_up_exact_cycles
from portable import (
    run_without_addon,
)

BACKUP = "gl_lighting_backup"
TAG = "gl_lighting"
GL_GROUP_PREFIXES = ("GL Model · ", "GL Light · ", "GL Scene · ", "GL Vertex Model · ",
                     "GL Vertex Object · ", "GL Attribute Color")
WIDTH, HEIGHT = 24, 18





def build_scene(shading: str) -> bpy.types.Scene:
    """Camera, point + spot + sun lights, user materials with the GL values tuned."""
    scene = td.basic_scene()
    spot = td.add_light(name="Spot", kind="SPOT", location=(-1.5, -3.0, 1.0))
    spot.rotation_euler = (math.radians(70), 0.0, math.radians(-20))
    spot.data.spot_size = math.radians(80)
    spot.data.gl_lighting.spot_exponent = 4.0
    spot.data.gl_lighting.diffuse = (0.3, 0.5, 0.9)
    sun = td.add_light(name="Sun", kind="SUN")
    sun.rotation_euler = (math.radians(60), 0.0, math.radians(30))
    sun.data.gl_lighting.diffuse = (0.2, 0.2, 0.1)
    lamp = bpy.data.lights["Lamp"]
    lamp.gl_lighting.linear_attenuation = 0.1
    scene.gl_lighting.shading = shading
    scene.gl_lighting.global_ambient = (0.1, 0.05, 0.0)

    import bmesh

    mesh = bpy.data.meshes.new("Sphere")
    bm = bmesh.new()
    bmesh.ops.create_uvsphere(bm, u_segments=16, v_segments=8, radius=1.0)
    bm.to_mesh(mesh)
    bm.free()
    for polygon in mesh.polygons:
        polygon.use_smooth = True
    textured, grouped = td.make_textured(), td.make_user_group()
    for material, colour in ((textured, (0.9, 0.3, 0.2)), (grouped, (0.2, 0.8, 0.3))):
        material.gl_lighting.diffuse = colour
        material.gl_lighting.specular = (0.6, 0.6, 0.6)
        material.gl_lighting.shininess = 24.0
    grouped.gl_lighting.emission = (0.05, 0.0, 0.1)
    sphere = td.add_mesh_object("Sphere", textured, grouped, mesh=mesh, location=(-0.6, 0, 0))
    for i, polygon in enumerate(sphere.data.polygons):
        polygon.material_index = (i // 16) % 2
    td.add_mesh_object("Backdrop", td.make_two_outputs(), mesh=td.grid_mesh("Backdrop", 6.0),
                       location=(0.0, 2.0, 0.0))
    set_up_exact_cycles(scene, WIDTH, HEIGHT)
    return scene


def ours(driver: dict) -> bool:
    """A driver the add-on made: in one of its groups, or on one of its material nodes."""
    if driver["kind"] == "GROUP":
        return driver["tree"].startswith(GL_GROUP_PREFIXES)
    return driver["path"].startswith('nodes["GL Lighting')


@pytest.fixture(scope="module", params=("PHONG", "GOURAUD", "FLAT"))
def portable(request, gl, tmp_path_factory):
    """The scene applied and saved, rendered here and in a process without the add-on (once
    per shading mode for the whole module: the results are files, dumps and arrays)."""
    shading = request.param
    tmp_path = tmp_path_factory.mktemp(f"portable-{shading.lower()}")
    bpy.ops.wm.read_homefile(use_empty=True)  # module scope: before the per-test reset
    original = tmp_path / "original.blend"
    blend = tmp_path / "gl.blend"
    scene = build_scene(shading)
    bpy.ops.wm.save_as_mainfile(filepath=str(original))
    bpy.ops.wm.open_mainfile(filepath=str(original))
    td.settle()
    user_dump = td.dump_file()
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    scene = bpy.context.scene
    here = render(scene, tmp_path / "here.exr")
    assert here.covered.sum() > WIDTH * HEIGHT // 2
    applied_dump = td.dump_file()
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    info = run_without_addon(blend, tmp_path / "there.exr", tmp_path / "resaved.blend",
                             tmp_path / "empty-user")
    return {"shading": shading, "here": here, "info": info, "tmp": tmp_path, "blend": blend,
            "user_dump": user_dump, "applied_dump": applied_dump}


def test_renders_the_same_without_the_addon(portable):
    info = portable["info"]
    assert not any("gl_lighting" in a for a in info["addons"]), info["addons"]
    assert not info["registered"]
    assert not info["autoexec"], "the other process must run with auto-run scripts off"
    here = portable["here"]
    there = _combined(read_exr(portable["tmp"] / "there.exr"))
    diff = np.abs(there[..., :3] - here.color)
    assert np.isfinite(there).all()
    np.testing.assert_array_equal(there[..., 3], here.alpha)
    assert diff.max() <= 1e-6, (f"{portable['shading']}: max |diff| {diff.max()} at "
                                f"{np.unravel_index(diff.argmax(), diff.shape)}")


def _combined(channels: dict[str, np.ndarray]) -> np.ndarray:
    found = []
    for c in "RGBA":
        keys = [k for k in channels if k.endswith(f"Combined.{c}")]
        assert keys, sorted(channels)
        found.append(channels[keys[0]])
    return np.stack(found, axis=-1)


def test_drivers_are_valid_and_simple_without_the_addon(portable):
    drivers = portable["info"]["drivers"]
    mine = [d for d in drivers if ours(d)]
    assert mine, "the add-on made no drivers?"
    invalid = [d for d in drivers if not d["valid"]]
    assert not invalid, f"invalid drivers without the add-on: {invalid[:10]}"
    not_simple = [d for d in mine if not d["simple"]]
    assert not not_simple, f"drivers that need Python (auto-run): {not_simple[:10]}"
    assert "Traceback" not in portable["info"]["stderr"], portable["info"]["stderr"][-2000:]


def _material_trees() -> dict:
    return {m.name: td.dump_tree(m.node_tree) for m in bpy.data.materials}


@pytest.mark.parametrize("which", ("saved", "resaved"))
def test_addon_takes_the_file_up_again(portable, which):
    """Opened where the add-on is installed (the file as saved with it, or after a round
    trip through a Blender without it): the GL look is recognised, renders the same, apply
    again updates in place with no duplicates, revert gives back the user's materials."""
    path = portable["blend"] if which == "saved" else portable["tmp"] / "resaved.blend"
    bpy.ops.wm.open_mainfile(filepath=str(path))
    scene = bpy.context.scene
    td.settle()
    applied = td.dump_file()
    materials = [m for m in bpy.data.materials if m.library is None]
    assert all(BACKUP in m for m in materials), [m.name for m in materials if BACKUP not in m]
    again = render(scene, portable["tmp"] / f"{which}-again.exr")
    diff = np.abs(again.color - portable["here"].color)
    assert diff.max() <= 1e-6
    groups = sorted(g.name for g in bpy.data.node_groups)
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    td.settle()
    assert sorted(g.name for g in bpy.data.node_groups) == groups
    td.assert_same(applied, td.dump_file(), "apply on the re-opened file")
    after_apply = render(scene, portable["tmp"] / f"{which}-applied.exr")
    assert np.abs(after_apply.color - portable["here"].color).max() <= 1e-6
    assert bpy.ops.gl_lighting.revert() == {"FINISHED"}
    td.settle()
    td.assert_same(portable["user_dump"], td.dump_file(), "revert on the re-opened file")


@pytest.mark.parametrize("which", ("saved", "resaved"))
def test_is_applied_is_kept(portable, which):
    """The scene's applied flag (a property the add-on registers) after reopening the file,
    as saved, or after a Blender without the add-on saved it again. (Separate, so that it
    does not hide the checks above: revert works from the materials' own records.)"""
    path = portable["blend"] if which == "saved" else portable["tmp"] / "resaved.blend"
    bpy.ops.wm.open_mainfile(filepath=str(path))
    assert bpy.context.scene.gl_lighting.is_applied, (
        f"scene.gl_lighting.is_applied lost ({which}, bpy {bpy.app.version_string})")
