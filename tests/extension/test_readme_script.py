"""The README's ten-line script does what its comments say, on a scene with the light and the
material it names: the values land, Apply gives the material the look, Gouraud and the
bake write their colours, Revert takes them away again."""

from __future__ import annotations

import re
from pathlib import Path

import bpy

README = Path(__file__).resolve().parents[2] / "README.md"


def readme_script() -> list[str]:
    blocks = re.findall(r"^```python\n(.*?)^```", README.read_text(encoding="utf-8"),
                        re.S | re.M)
    assert len(blocks) == 1, "the README has one Python script"
    return blocks[0].splitlines()


def _scene_the_script_names() -> bpy.types.Object:
    scene = bpy.context.scene
    spot = bpy.data.objects.new("Spot", bpy.data.lights.new("Spot", "SPOT"))
    scene.collection.objects.link(spot)
    spot.location = (0.0, 0.0, 3.0)
    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    scene.collection.objects.link(camera)
    scene.camera, camera.location = camera, (0.0, -4.0, 2.0)
    bpy.ops.mesh.primitive_uv_sphere_add(segments=8, ring_count=4)
    sphere = bpy.context.active_object
    sphere.data.materials.append(bpy.data.materials.new("Gold"))
    return sphere


def test_the_readme_script_is_ten_lines_and_does_what_it_says(gl):
    lines = readme_script()
    assert len(lines) <= 10
    assert lines[-1].strip() == "bpy.ops.gl_lighting.revert()"
    sphere = _scene_the_script_names()
    gold = bpy.data.materials["Gold"]
    namespace: dict = {}
    exec("\n".join(lines[:-1]), namespace)

    scene = bpy.context.scene
    assert scene.gl_lighting.local_viewer and scene.gl_lighting.shading == "GOURAUD"
    assert bpy.data.lights["Spot"].gl_lighting.spot_exponent == 8.0
    assert tuple(gold.gl_lighting.specular) == tuple(map(_f32, (0.63, 0.56, 0.37)))
    assert gl.addon.core.ownership.is_applied(gold)
    assert "GL Bake" in sphere.data.attributes

    exec(lines[-1], namespace)
    assert not gl.addon.core.ownership.is_applied(gold)
    assert "GL Bake" not in sphere.data.attributes


def _f32(value: float) -> float:
    """The value as Blender's float property stores it."""
    import numpy as np

    return float(np.float32(value))
