"""EEVEE shows the Cycles look: on interior pixels (whose 3×3 neighbourhood is one object),
EEVEE at one sample, the smallest filter and the Raw view equals Cycles' pixel-centre render
to p99.9 ≤ 2e-3 and max ≤ 4e-3 (one 8-bit display step).

Not marked ``eevee`` (deselected by default) on purpose: this one small comparison runs in
CI. EEVEE's first render compiles its shaders on software OpenGL (about 5 s per scene).
"""

from __future__ import annotations

import bpy
import exact_render
import numpy as np
import pytest
from exact_render import interior
from scenes import GLScene

pytestmark = [pytest.mark.blender, pytest.mark.slow]

W, H = 96, 72
P999, MAX = exact_render.EEVEE_P999, exact_render.EEVEE_MAX


def _ball(s: GLScene) -> None:
    """Infinite viewer, a point and a sun light, a rolled wide-angle camera close by."""
    s.camera((1.5, -3.6, 1.8), target=(0.0, 0.0, 0.2), lens=28.0, roll_deg=20.0)
    s.set_scene(local_viewer=False, global_ambient=0.0)
    material = s.material("Mat", ambient=0.0, diffuse=(0.2, 0.1, 0.1),
                          specular=(0.9, 1.0, 0.8), shininess=12.0)
    s.sphere("Ball", material)
    s.light("POINT", (-1.5, -2.5, 2.0), diffuse=0.5, specular=(1.0, 0.8, 0.6))
    s.light("SUN", toward=(1.5, -0.5, 0.5), diffuse=0.3, specular=(0.6, 0.8, 1.0))


def _emerald(s: GLScene) -> None:
    """Local viewer, Kilgard's emerald (shininess 76.8) on a shiny floor, a point light with
    attenuation and a spot."""
    s.camera((0.5, -4.0, 2.5), target=(0.0, 0.0, 0.0), lens=35.0)
    s.set_scene(local_viewer=True, global_ambient=0.1)
    emerald = s.material("Emerald", ambient=(0.0215, 0.1745, 0.0215),
                         diffuse=(0.07568, 0.61424, 0.07568),
                         specular=(0.633, 0.727811, 0.633), shininess=76.8)
    floor = s.material("Floor", diffuse=(0.5, 0.5, 0.5), specular=0.5, shininess=30.0)
    s.sphere("Ball", emerald, radius=0.9)
    s.plane("Floor", floor, location=(0.0, 0.0, -0.9), size=2.5)
    s.light("POINT", (-1.5, -2.5, 2.0), specular=(1.0, 0.9, 0.8), quadratic=0.05)
    s.light("SPOT", (1.5, -1.5, 3.0), target=(0.0, 0.0, -0.5), cutoff_deg=35.0,
            spot_exponent=3.0)


def _orthographic(s: GLScene) -> None:
    """Local viewer through an orthographic camera (the eye at the camera, v = eye − P):
    chrome and a rubber ball under a sun and a point light."""
    s.camera((2.0, -3.0, 2.0), target=(0.0, 0.0, 0.0), ortho_scale=3.6)
    s.set_scene(local_viewer=True, global_ambient=0.2)
    chrome = s.material("Chrome", ambient=0.25, diffuse=0.4, specular=0.774597,
                        shininess=76.8)
    rubber = s.material("Rubber", ambient=(0.05, 0.0, 0.0), diffuse=(0.5, 0.4, 0.4),
                        specular=(0.7, 0.04, 0.04), shininess=10.0)
    s.sphere("Chrome", chrome, location=(-0.6, 0.3, 0.0), radius=0.8)
    s.sphere("Rubber", rubber, location=(0.9, -0.4, -0.2), radius=0.6)
    s.light("SUN", toward=(0.3, -1.0, 1.0), specular=(1.0, 1.0, 0.9))
    s.light("POINT", (1.5, -2.0, 1.0), diffuse=(0.3, 0.3, 0.5), linear=0.1)


SCENES = {"ball": _ball, "emerald": _emerald, "orthographic": _orthographic}


@pytest.mark.parametrize("name", SCENES)
def test_eevee_matches_cycles_on_interior_pixels(gl, tmp_path, name):
    s = GLScene(W, H)
    SCENES[name](s)
    s.apply()
    assert s.scene.render.use_high_quality_normals  # Apply's part of the match
    for i, part in enumerate(s.parts):
        part.obj.pass_index = i + 1
    cycles = exact_render.render_pixel_centres(s.scene, tmp_path / "cycles.exr")
    eevee = exact_render.render_eevee(s.scene, tmp_path / "eevee.exr")
    inner = interior(cycles.object_index)
    assert inner.sum() > 500, inner.sum()
    assert (cycles.color[inner].max(axis=-1) > 0.3).any()  # highlights are in the picture
    error = np.abs(eevee[inner] - cycles.color[inner]).max(axis=-1)
    median, p999, worst = np.median(error), np.percentile(error, 99.9), error.max()
    print(f"EEVEE vs Cycles, {name}, Blender {bpy.app.version_string}: {int(inner.sum())} "
          f"interior pixels, median {median:.2g}, p99.9 {p999:.2g}, max {worst:.2g}")
    assert p999 <= P999 and worst <= MAX, (median, p999, worst)


@pytest.mark.parametrize("user_had_it_on", [False, True])
def test_revert_restores_high_quality_normals(gl, user_had_it_on):
    """Apply turns High Quality Normals on; Revert turns it off only if Apply turned it on."""
    s = GLScene(W, H)
    _ball(s)
    s.scene.render.use_high_quality_normals = user_had_it_on
    keys = set(s.scene.keys())
    s.apply()
    assert s.scene.render.use_high_quality_normals
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}  # again: still recorded as ours
    assert bpy.ops.gl_lighting.revert() == {"FINISHED"}
    assert s.scene.render.use_high_quality_normals == user_had_it_on
    assert set(s.scene.keys()) == keys  # Apply's record of what it turned on is gone
