"""The view is the eye: the look reads the direction and position of the view that draws
the image, so it is applied without a camera, follows a camera added later or switched by a
timeline marker, and is never re-applied for any of this. Cycles renders against the
float64 reference (tests/gl_reference.py) at the camera active at the rendered frame.

The viewport (Material Preview, Rendered) cannot be drawn headless; it reaches the look
through the same nodes (Vector Transform, Camera space), which these renders exercise.
"""

from __future__ import annotations

import bpy
import exact_render
import gl_reference as ref
import numpy as np
import pytest
from scenes import GLScene

pytestmark = pytest.mark.blender

W, H = 64, 48
CAMERAS = {"perspective": dict(lens=40.0), "orthographic": dict(ortho_scale=3.2)}
VIEWERS = {"infinite_viewer": False, "local_viewer": True}


def _shiny_ball(local_viewer: bool) -> GLScene:
    s = GLScene(W, H)
    s.set_scene(local_viewer=local_viewer, global_ambient=0.0)
    material = s.material("Mat", ambient=0.0, diffuse=(0.2, 0.15, 0.1),
                          specular=(1.0, 0.9, 0.8), shininess=10.0)
    s.sphere("Ball", material)
    s.light("POINT", (-2.0, -2.5, 2.0), specular=(1.0, 0.9, 0.7))
    s.light("SUN", toward=(1.5, -1.0, 0.5), diffuse=0.3, specular=(0.5, 0.7, 1.0))
    return s


def _render_and_check(s: GLScene, capfd) -> tuple[exact_render.Render, np.ndarray]:
    """Render, check every covered pixel against the reference at the scene's current camera,
    return the render and the reference image."""
    render = s.render()
    exact_render.assert_no_svm_overflow(capfd)
    comparison = s.compare(render)
    comparison.assert_matches(min_pixels=150)
    return render, comparison.expected


def _stale(s: GLScene, render: exact_render.Render, camera: bpy.types.Object) -> np.ndarray:
    """The reference as another camera would shade this picture."""
    current = s.scene.camera
    s.scene.camera = camera
    try:
        return s.reference_image(render)
    finally:
        s.scene.camera = current


@pytest.mark.parametrize("viewer", VIEWERS)
@pytest.mark.parametrize("projection", CAMERAS)
def test_apply_without_camera_then_add_one(gl, capfd, projection, viewer):
    """Apply needs no camera; a camera added afterwards is the eye at once, perspective
    and orthographic, local and infinite viewer, without a re-apply."""
    s = _shiny_ball(VIEWERS[viewer])
    assert s.scene.camera is None
    s.apply()
    groups = {g.name: g.as_pointer() for g in bpy.data.node_groups}
    s.camera((1.5, -3.5, 1.6), target=(0.0, 0.0, 0.1), **CAMERAS[projection])
    render, expected = _render_and_check(s, capfd)
    assert {g.name: g.as_pointer() for g in bpy.data.node_groups} == groups, "re-applied"
    other = s.reference_image(render, local_viewer=not VIEWERS[viewer])
    assert np.nanmax(np.abs(expected - other)) > 0.05  # the viewer shows in this picture


@pytest.mark.parametrize("viewer", VIEWERS)
def test_camera_switched_by_marker(gl, capfd, viewer):
    """Timeline markers bind a second camera at frame 10: frame 10 renders its specular,
    not the first camera's, with nothing re-applied."""
    s = _shiny_ball(VIEWERS[viewer])
    front = s.camera((0.0, -4.5, 1.0), target=(0.0, 0.0, 0.0), lens=40.0, name="Front")
    side = s.camera((3.2, -2.2, 2.4), target=(0.0, 0.0, 0.0), ortho_scale=3.2, name="Side")
    s.scene.timeline_markers.new("front", frame=1).camera = front
    s.scene.timeline_markers.new("side", frame=10).camera = side
    s.scene.frame_set(1)
    assert s.scene.camera == front
    s.apply()
    _render_and_check(s, capfd)
    s.scene.frame_set(10)
    assert s.scene.camera == side
    render, expected = _render_and_check(s, capfd)
    assert np.nanmax(np.abs(expected - _stale(s, render, front))) > 0.1


def _corner_colors(obj: bpy.types.Object) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """World positions, world normals and stored colours of the evaluated mesh's corners."""
    mesh = obj.evaluated_get(bpy.context.evaluated_depsgraph_get()).data
    m = np.array(obj.matrix_world)
    corner_vert = np.array([loop.vertex_index for loop in mesh.loops])
    points = np.array([v.co for v in mesh.vertices])[corner_vert] @ m[:3, :3].T + m[:3, 3]
    normals = np.array([c.vector for c in mesh.corner_normals]) @ np.linalg.inv(m[:3, :3])
    attribute = mesh.attributes["gl_lighting_color"]
    colors = np.zeros(len(attribute.data) * 4, dtype=np.float32)
    attribute.data.foreach_get("color", colors)
    return points, normals, colors.reshape(-1, 4)[:, :3].astype(np.float64)


def _corner_reference(s: GLScene, points, normals, eye, view_axis) -> np.ndarray:
    lights, materials, scene = s.reference_dicts()
    return ref.shade(points, normals, np.zeros(len(points), dtype=bool), eye=eye,
                     view_axis=view_axis, lights=lights, material=materials["Mat"], scene=scene)


def _camera_eye(camera: bpy.types.Object) -> tuple[np.ndarray, np.ndarray]:
    m = camera.matrix_world
    return np.array(m.translation), np.array(m.col[2][:3])


@pytest.mark.parametrize("viewer", VIEWERS)
def test_gouraud_follows_the_active_camera(gl, viewer):
    """Per-vertex shading has no view of its own: it is lit for the scene's active camera
    at the frame (GL's default eye, the origin looking along −Z, while there is none)."""
    s = _shiny_ball(VIEWERS[viewer])
    s.scene.gl_lighting.shading = "GOURAUD"
    s.apply()
    obj = s.parts[0].obj
    points, normals, got = _corner_colors(obj)
    default_eye = _corner_reference(s, points, normals, np.zeros(3), np.array([0.0, 0.0, 1.0]))
    assert np.abs(got - default_eye).max() <= 1e-5
    front = s.camera((0.0, -4.5, 1.0), lens=40.0, name="Front")
    side = s.camera((3.2, -2.2, 2.4), lens=40.0, name="Side")
    s.scene.timeline_markers.new("front", frame=1).camera = front
    s.scene.timeline_markers.new("side", frame=10).camera = side
    for frame, camera, other in ((1, front, side), (10, side, front)):
        s.scene.frame_set(frame)
        assert s.scene.camera == camera
        points, normals, got = _corner_colors(obj)
        expected = _corner_reference(s, points, normals, *_camera_eye(camera))
        assert np.abs(got - expected).max() <= 1e-5, frame
        stale = _corner_reference(s, points, normals, *_camera_eye(other))
        assert np.abs(expected - stale).max() > 0.05
