"""Many lights on one material: the look stays exact and within Cycles' SVM stack, and
per vertex the stored colours stay exact.

GL itself stops at 8 lights; the look must not. Cycles compiles a material into SVM code
with a fixed stack (255 floats) and, when a tree needs more, prints "out of SVM stack space"
and renders it wrong. ``exact_render.render`` fails on that message, so each render here
checks both the pixels (against the float64 reference) and that Cycles reported no error.
"""

from __future__ import annotations

import bpy
import exact_render
import numpy as np
import pytest
from many_lights import (
    _many_light_scene,
)
from pass_reference import corner_reference

pytestmark = pytest.mark.blender





@pytest.mark.slow
@pytest.mark.parametrize("count", [32, 64, 128])
def test_many_lights_render_exactly(gl, count):
    s = _many_light_scene(count)
    s.apply()
    render = s.render()  # fails on Cycles' "out of SVM stack space"
    comparison = s.compare(render)
    print(f"{count} lights: max abs error {comparison.max_error:.3g}")
    comparison.assert_matches(tolerance=1e-4, min_pixels=150)
    # The last light shows: leaving it out changes the reference (every light is built).
    lights = s.reference_dicts()[0]
    without = s.reference_image(render, lights=lights[:-1])
    assert np.nanmax(np.abs(comparison.expected - without)) > 1e-3



@pytest.mark.parametrize("count", [32, 64, 128])
def test_many_lights_gouraud_corners_exact(gl, count):
    """Per vertex the lights are the same term and chunk groups, in Geometry Nodes: every
    face corner's stored colour is the float64 reference's."""
    s = _many_light_scene(count, shading="GOURAUD")
    s.apply()
    ball = bpy.data.objects["Ball"]
    got, expected = corner_reference(s, ball, "Ball")
    error = np.abs(got - expected).max()
    print(f"{count} lights, Gouraud: max abs error at the corners {error:.3g}")
    assert error <= 1e-5
    assert np.ptp(expected, axis=0).max() > 0.1  # the corners differ


def test_128_lights_with_an_area_light_black_lights_and_zero_attenuation(gl, capfd):
    """The issue's bad input: among 128 lights an AREA light (no GL counterpart: left out,
    named in a warning), black lights and zero attenuation denominators. Apply finishes,
    per vertex the colours are the reference's (which has no area light), and per pixel the
    render is finite and the reference's."""
    s = _many_light_scene(127, shading="GOURAUD", bad=True)
    panel = bpy.data.objects.new("Panel", bpy.data.lights.new("Panel", "AREA"))
    s.scene.collection.objects.link(panel)
    capfd.readouterr()
    s.apply()
    out = capfd.readouterr().out
    assert "'Panel'" in out and "area" in out.lower(), out
    got, expected = corner_reference(s, bpy.data.objects["Ball"], "Ball")
    assert np.abs(got - expected).max() <= 1e-5
    s.scene.gl_lighting.shading = "PHONG"
    comparison = s.compare(s.render())  # fails on Cycles' "out of SVM stack space"
    comparison.assert_matches(tolerance=1e-4, min_pixels=150)


@pytest.mark.eevee
def test_128_lights_in_eevee_match_the_reference(gl, tmp_path):
    """EEVEE renders the 128-light ball as the float64 reference has it, on interior pixels
    (away from the silhouette, which EEVEE's one sample does not place where Cycles' does),
    within EEVEE's precision (``exact_render.EEVEE_P999`` / ``EEVEE_MAX``). Marked ``eevee``
    (deselected by default): compiling the 128 lights on software OpenGL takes about a
    minute (``./dev.sh test tests/model/test_many_lights.py -m eevee`` runs it)."""
    s = _many_light_scene(128)
    s.apply()
    comparison = s.compare(s.render())  # Cycles: the passes at the pixel centres
    comparison.assert_matches(tolerance=1e-4, min_pixels=150)
    eevee = exact_render.render_eevee(s.scene, tmp_path / "eevee.exr")
    inner = exact_render.interior(comparison.render.covered.astype(int)) & comparison.compared
    assert inner.sum() > 150, inner.sum()
    error = np.abs(eevee[inner] - comparison.expected[inner]).max(axis=-1)
    p999, worst = np.percentile(error, 99.9), error.max()
    print(f"128 lights, EEVEE vs the reference, Blender {bpy.app.version_string}: "
          f"{int(inner.sum())} interior pixels, median {np.median(error):.2g}, "
          f"p99.9 {p999:.2g}, max {worst:.2g}")
    assert p999 <= exact_render.EEVEE_P999 and worst <= exact_render.EEVEE_MAX
