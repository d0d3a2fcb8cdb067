"""Baked sample scenes exported with Blender's own glTF exporter (default options) pass the
Khronos glTF Validator with 0 errors, and what the file holds is the GL look: COLOR_0 at
each exported vertex equals the float64 reference there (clamped to glTF's 0..1 with
clamping off), the baked texture's bytes equal the reference at the texel centres."""

from __future__ import annotations

import os
import subprocess
import sys

import bpy
import gl_reference as ref
import numpy as np
import pytest
from glb import Glb, export, validate
from paths import REPO_ROOT
from test_bake import _plane_reference, _plane_scene
from vertex_scenes import _ref_light, _ref_material, _world

from sample_scenes import SCENES

TOLERANCE = 1e-5


def _export(path) -> Glb:
    glb = export(path)
    issues = validate(path)["issues"]
    errors = [m for m in issues["messages"] if m["severity"] == 0]
    assert issues["numErrors"] == 0, errors
    return glb


def _blender_from_y_up(v: np.ndarray) -> np.ndarray:
    """glTF is +Y up: Blender's (x, y, z) is glTF's (x, z, −y)."""
    return np.stack([v[:, 0], -v[:, 2], v[:, 1]], axis=-1)


def _corners_of(points: np.ndarray, normals: np.ndarray, mesh) -> np.ndarray:
    """The corner of ``mesh`` each exported vertex came from: the corner of the nearest
    vertex whose normal is nearest (the exporter rounds normals to 1e-4 and merges equal
    vertices, so the colour is compared where it was baked)."""
    vertices = np.array([v.co for v in mesh.vertices])
    corner_vertex = np.array([loop.vertex_index for loop in mesh.loops])
    corner_normals = np.array([c.vector for c in mesh.corner_normals])
    found = np.empty(len(points), dtype=np.int64)
    for k, (p, n) in enumerate(zip(points, normals, strict=True)):
        vertex = np.argmin(((vertices - p) ** 2).sum(axis=1))
        candidates = np.flatnonzero(corner_vertex == vertex)
        found[k] = candidates[np.argmin(((corner_normals[candidates] - n) ** 2).sum(axis=1))]
        assert np.abs(vertices[vertex] - p).max() < 1e-5
        assert np.abs(corner_normals[found[k]] - n).max() < 1e-3
    return found


def _check_colors(glb: Glb, scene, clamp_to_unit: bool) -> int:
    """COLOR_0 of every primitive against the reference at the corners its vertices came
    from; the number of vertices checked."""
    camera = scene.camera
    lights = [_ref_light(o) for o in scene.objects if o.type == "LIGHT"]
    settings = scene.gl_lighting
    scene_ref = ref.scene(local_viewer=settings.local_viewer, clamp=settings.clamp,
                          specular_model=settings.specular_model)
    checked = 0
    for node in glb.gltf["nodes"]:
        if "mesh" not in node:
            continue
        obj = bpy.data.objects[node["name"]]
        mesh = obj.data
        for primitive in glb.gltf["meshes"][node["mesh"]]["primitives"]:
            attributes = primitive["attributes"]
            assert "COLOR_0" in attributes, f"no COLOR_0 on a primitive of {obj.name}"
            material = glb.gltf["materials"][primitive["material"]]
            assert "KHR_materials_unlit" in material.get("extensions", {})
            corners = _corners_of(_blender_from_y_up(glb.accessor(attributes["POSITION"])),
                                  _blender_from_y_up(glb.accessor(attributes["NORMAL"])),
                                  mesh)
            vertices = np.array([v.co for v in mesh.vertices])
            points = vertices[[mesh.loops[c].vertex_index for c in corners]]
            normals = np.array([mesh.corner_normals[c].vector for c in corners])
            points, normals = _world(obj, points, normals)
            expected = ref.shade(points, normals, np.zeros(len(points), bool),
                                 eye=np.array(camera.matrix_world.translation),
                                 view_axis=np.array(camera.matrix_world.col[2][:3]),
                                 lights=lights,
                                 material=_ref_material(bpy.data.materials[material["name"]]),
                                 scene=scene_ref)
            if clamp_to_unit:
                expected = np.clip(expected, 0.0, 1.0)
            got = glb.accessor(attributes["COLOR_0"])
            assert np.abs(got[:, :3] - expected).max() <= TOLERANCE, obj.name
            assert np.all(got >= 0.0) and np.all(got <= 1.0)
            checked += len(points)
    return checked


@pytest.mark.parametrize("variant", ["gouraud", "two_sided", "clamp_off"])
def test_baked_vertex_colors_export_valid_and_equal_the_reference(gl, tmp_path, variant):
    scene = bpy.context.scene
    scene.gl_lighting.shading = "GOURAUD"
    SCENES["low_poly"](scene)
    if variant == "two_sided":
        scene.gl_lighting.two_sided = True
    if variant == "clamp_off":
        scene.gl_lighting.clamp = False
        for obj in scene.objects:
            if obj.type == "LIGHT":
                obj.data.gl_lighting.diffuse = (4.0, 3.0, 2.0)
    report = gl.addon.bake.bake(scene)
    if variant == "clamp_off":
        assert any("clamped" in w and "'Floor'" in w for w in report.warnings), \
            report.warnings
    else:
        assert not report.warnings
    glb = _export(tmp_path / f"{variant}.glb")
    assert "KHR_materials_unlit" in glb.gltf["extensionsUsed"]
    checked = _check_colors(glb, scene, clamp_to_unit=variant == "clamp_off")
    assert checked > 50


def test_baked_scene_of_many_objects_exports_valid(gl, tmp_path):
    scene = bpy.context.scene
    SCENES["materials_grid"](scene)  # 24 spheres, 24 materials, per-pixel shading
    assert bpy.ops.gl_lighting.bake() == {"FINISHED"}
    glb = _export(tmp_path / "grid.glb")
    assert len(glb.gltf["meshes"]) == 24
    assert _check_colors(glb, scene, clamp_to_unit=False) > 24 * 50


def test_baked_texture_exports_as_unlit_base_color_texture(gl, tmp_path):
    obj, cam, lights, material, size = _plane_scene()
    assert bpy.ops.gl_lighting.bake(target="IMAGE", image_size=32) == {"FINISHED"}
    glb = _export(tmp_path / "texture.glb")
    exported = glb.gltf["materials"][0]
    assert "KHR_materials_unlit" in exported["extensions"]
    texture = exported["pbrMetallicRoughness"]["baseColorTexture"]
    image_index = glb.gltf["textures"][texture["index"]]["source"]
    png = tmp_path / "texture.png"
    png.write_bytes(glb.image_bytes(image_index))
    image = bpy.data.images.load(str(png))
    image.colorspace_settings.name = "Non-Color"  # the bytes themselves, /255
    w, h = image.size
    pixels = np.array(image.pixels[:], dtype=np.float64).reshape(h, w, 4)[..., :3]
    expected = np.clip(_plane_reference(obj, cam, lights, material, size, 32), 0.0, 1.0)
    # Blender writes the float image's values as the PNG's bytes: 8-bit rounding.
    assert np.abs(pixels - expected).max() <= 0.5 / 255 + TOLERANCE


def _bake_main(*args: str, env_dir) -> subprocess.CompletedProcess:
    env = os.environ | {"BLENDER_USER_RESOURCES": str(env_dir)}
    return subprocess.run([sys.executable, "-m", "sample_scenes.bake_main", *args],
                          capture_output=True, text=True, timeout=600, env=env,
                          cwd=REPO_ROOT)


def test_headless_pipeline_opens_applies_bakes_and_exports(gl, tmp_path):
    _plane_scene()
    bpy.ops.gl_lighting.revert()  # the pipeline applies the file itself
    blend = tmp_path / "plane.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend), copy=True)
    out = tmp_path / "plane.glb"
    done = _bake_main("--blend", str(blend), "--target", "IMAGE", "--image-size", "16",
                      "--gltf", str(out), env_dir=tmp_path)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "[1/1] Grid" in done.stdout
    assert validate(out)["issues"]["numErrors"] == 0
    material = Glb.read(out).gltf["materials"][0]
    assert "baseColorTexture" in material["pbrMetallicRoughness"]

    refused = _bake_main("--scene", "low_poly", "--target", "IMAGE", "--gltf",
                         str(tmp_path / "refused.glb"), env_dir=tmp_path)
    assert refused.returncode == 1
    assert "'Floor' has no UV map" in refused.stderr and "'Sphere'" in refused.stderr
    assert not (tmp_path / "refused.glb").exists()
