"""Every sample scene builds and renders headless with a finite, non-black image; and the
classic demonstration holds: on the coarse plane of ``low_poly`` Gouraud shading misses the
spot's highlight that Phong shading shows, and flat shading gives each face one colour."""

from __future__ import annotations

import bpy
import exact_render
import numpy as np
import pytest

from sample_scenes import DESCRIPTIONS, SCENES  # noqa: E402


def _render(name: str, shading: str = "PHONG", size=(48, 27)) -> exact_render.Render:
    scene = bpy.context.scene
    scene.gl_lighting.shading = shading
    SCENES[name](scene)
    exact_render.set_up_exact_cycles(scene, *size)
    return exact_render.render(scene)


@pytest.mark.parametrize("name", sorted(DESCRIPTIONS))
def test_sample_scene_renders(gl, name):
    render = _render(name)
    assert np.isfinite(render.color).all()
    assert render.covered.mean() > 0.05
    assert render.color[render.covered].max() > 0.1


def _plane(render: exact_render.Render) -> np.ndarray:
    """Pixels of the floor (z = 0) of low_poly."""
    return render.covered & (np.abs(render.position[..., 2]) < 1e-4)


def test_gouraud_misses_the_spot_highlight_that_phong_shows(gl):
    size = (160, 90)
    phong = _render("low_poly", "PHONG", size)
    bpy.ops.wm.read_homefile(use_empty=True)
    gouraud = _render("low_poly", "GOURAUD", size)
    plane = _plane(phong) & _plane(gouraud)
    assert plane.sum() > 1000
    phong_peak = phong.color[plane].max()
    gouraud_peak = gouraud.color[plane].max()
    assert phong_peak > gouraud_peak + 0.1, (phong_peak, gouraud_peak)


def test_flat_shading_gives_each_face_of_the_plane_one_colour(gl):
    render = _render("low_poly", "FLAT", (160, 90))
    plane = _plane(render)
    # The 6×6 plane spans 8×8 units centred on the origin: each cell is one face.
    cell = np.floor((render.position[..., :2] + 4.0) / (8.0 / 6)).astype(int)
    colors: dict[tuple[int, int], set] = {}
    for (x, y), color in zip(cell[plane], render.color[plane], strict=True):
        colors.setdefault((x, y), set()).add(tuple(np.round(color, 5)))
    assert len(colors) >= 12
    assert all(len(c) == 1 for c in colors.values()), {k: len(v) for k, v in colors.items()}
