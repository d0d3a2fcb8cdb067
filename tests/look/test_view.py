"""The view is the eye: the look reads the direction and position of the view that draws
the image, so it is applied without a camera, follows a camera added later or switched by a
timeline marker, and is never re-applied for any of this. Cycles renders against the
float64 reference (tests/support/gl_reference.py) at the camera active at the rendered frame.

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


def _render_and_check(s: GLScene) -> tuple[exact_render.Render, np.ndarray]:
    """Render, check every covered pixel against the reference at the scene's current camera,
    return the render and the reference image."""
    render = s.render()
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
def test_apply_without_camera_then_add_one(gl, projection, viewer):
    """Apply needs no camera; a camera added afterwards is the eye at once, perspective
    and orthographic, local and infinite viewer, without a re-apply."""
    s = _shiny_ball(VIEWERS[viewer])
    assert s.scene.camera is None
    s.apply()
    groups = {g.name: g.as_pointer() for g in bpy.data.node_groups}
    s.camera((1.5, -3.5, 1.6), target=(0.0, 0.0, 0.1), **CAMERAS[projection])
    render, expected = _render_and_check(s)
    assert {g.name: g.as_pointer() for g in bpy.data.node_groups} == groups, "re-applied"
    other = s.reference_image(render, local_viewer=not VIEWERS[viewer])
    assert np.nanmax(np.abs(expected - other)) > 0.05  # the viewer shows in this picture


@pytest.mark.parametrize("viewer", VIEWERS)
def test_camera_switched_by_marker(gl, viewer):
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
    _render_and_check(s)
    s.scene.frame_set(10)
    assert s.scene.camera == side
    render, expected = _render_and_check(s)
    assert np.nanmax(np.abs(expected - _stale(s, render, front))) > 0.1


def test_marker_switch_renders_without_the_addon(gl, tmp_path):
    """Saved at frame 10, where a marker binds the second camera, the file renders that
    camera's specular in a Blender without the add-on."""
    from portable import run_without_addon

    s = _shiny_ball(local_viewer=True)
    front = s.camera((0.0, -4.5, 1.0), lens=40.0, name="Front")
    side = s.camera((3.2, -2.2, 2.4), ortho_scale=3.2, name="Side")
    s.scene.timeline_markers.new("front", frame=1).camera = front
    s.scene.timeline_markers.new("side", frame=10).camera = side
    s.scene.frame_set(1)
    s.apply()
    s.scene.frame_set(10)
    blend = tmp_path / "markers.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    info = run_without_addon(blend, tmp_path / "there.exr", tmp_path / "resaved.blend",
                             tmp_path / "empty-user")
    assert not info["registered"]
    render = exact_render.read_render(tmp_path / "there.exr")
    assert s.scene.camera == side
    s.compare(render).assert_matches(min_pixels=150)
    assert np.nanmax(np.abs(s.reference_image(render) - _stale(s, render, front))) > 0.1


def _face_colors(obj: bpy.types.Object) -> tuple[np.ndarray, np.ndarray]:
    """World face centres and the FLAT colours stored on the evaluated plane's faces."""
    mesh = obj.evaluated_get(bpy.context.evaluated_depsgraph_get()).data
    vertices = np.array([v.co for v in mesh.vertices])
    centres = np.array([vertices[list(p.vertices)].mean(axis=0) for p in mesh.polygons])
    m = np.array(obj.matrix_world)
    attribute = mesh.attributes["gl_lighting_color"]
    colors = np.zeros(len(attribute.data) * 4, dtype=np.float32)
    attribute.data.foreach_get("color", colors)
    return centres @ m[:3, :3].T + m[:3, 3], colors.reshape(-1, 4)[:, :3].astype(np.float64)


def _face_reference(s: GLScene, centres: np.ndarray, camera: bpy.types.Object | None
                    ) -> np.ndarray:
    """GL at the face centres of the up-facing plane, for this camera's eye (GL's default
    eye, the origin looking along −Z, for None)."""
    lights, materials, scene = s.reference_dicts()
    if camera is None:
        eye, view_axis = np.zeros(3), np.array([0.0, 0.0, 1.0])
    else:
        eye, view_axis = np.array(camera.matrix_world.translation), \
            np.array(camera.matrix_world.col[2][:3])
    up = np.broadcast_to([0.0, 0.0, 1.0], centres.shape)
    return ref.shade(centres, up, np.zeros(len(centres), dtype=bool), eye=eye,
                     view_axis=view_axis, lights=lights, material=materials["Mat"], scene=scene)


def _pixel_faces(render: exact_render.Render, centres: np.ndarray, cell: float
                 ) -> tuple[np.ndarray, np.ndarray]:
    """Per covered pixel away from face edges: its index in the render and its face."""
    hit = render.position[render.covered]
    offset = np.abs(hit[:, None, :2] - centres[None, :, :2]).max(axis=-1)
    face = offset.argmin(axis=1)
    inside = offset[np.arange(len(face)), face] < 0.5 * cell - 1e-3
    return np.flatnonzero(render.covered.reshape(-1))[inside], face[inside]


@pytest.mark.parametrize("viewer", VIEWERS)
def test_flat_follows_the_active_camera(gl, viewer):
    """Per-vertex and per-face shading have no view of their own: they are lit for the
    scene's active camera at the rendered frame (markers included, a camera added after
    Apply included), and for GL's default eye while there is none."""
    s = GLScene(W, H)
    s.set_scene(local_viewer=VIEWERS[viewer], global_ambient=0.0)
    s.scene.gl_lighting.shading = "FLAT"
    material = s.material("Mat", ambient=0.0, diffuse=(0.2, 0.15, 0.1),
                          specular=(1.0, 0.9, 0.8), shininess=10.0)
    size, cuts = 2.0, 8
    obj = s.plane("Floor", material, size=size, cuts=cuts).obj
    s.light("POINT", (0.3, 0.5, 1.5), specular=(1.0, 0.9, 0.7))
    s.apply()
    centres, got = _face_colors(obj)
    assert np.abs(got - _face_reference(s, centres, None)).max() <= 1e-5
    front = s.camera((0.0, -4.0, 3.0), lens=35.0, name="Front")
    side = s.camera((3.5, 1.0, 3.0), lens=35.0, name="Side")
    s.scene.timeline_markers.new("front", frame=1).camera = front
    s.scene.timeline_markers.new("side", frame=10).camera = side
    cell = 2.0 * size / (len(centres) ** 0.5)
    for frame, camera, other in ((1, front, side), (10, side, front)):
        s.scene.frame_set(frame)
        render = s.render()
        pixels, faces = _pixel_faces(render, centres, cell)
        assert len(pixels) > 300, len(pixels)
        rendered = render.color.reshape(-1, 3)[pixels]
        expected = _face_reference(s, centres, camera)[faces]
        assert np.abs(rendered - expected).max() <= 1e-5, frame
        stale = _face_reference(s, centres, other)[faces]
        assert np.abs(expected - stale).max() > 0.05
