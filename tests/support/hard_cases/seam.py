"""The Gouraud seam: shared vertices give one colour to every corner."""

from __future__ import annotations

import math
from dataclasses import dataclass

import gl_reference as ref
import numpy as np

from .catalogue import SHINY, point, unit
from .error_model import CYCLES, FRONT, TOLERANCE, Measured, Setup, reference
from .geometry_nodes import (
    blender_camera,
    blender_light,
    blender_material,
    blender_setup,
    corner_data,
    reset_blender,
    set_scene,
)

# --- the Gouraud seam ------------------------------------------------------------------------


@dataclass
class Seam:
    corner_spread: float  # max over shared vertices of the spread of its corners' colours
    corner_error: float  # max |corner colour − reference| over all corners
    interpolation_error: float  # max |pixel − barycentric interpolation of its corners|
    vertex_excess: float  # max over pixels near a vertex of |c − c_v| − |∇c|·distance
    faces_near_centre: int  # faces with covered pixels within 0.15 of the shared vertex
    pixels: int

    @property
    def measured(self) -> Measured:
        worst = max(self.corner_spread, self.interpolation_error, self.vertex_excess)
        return Measured("gouraud_seam", CYCLES, self.pixels, 0, 0, worst,
                        0.0, worst / TOLERANCE,
                        f"corner spread {self.corner_spread:.3g}, interpolation "
                        f"{self.interpolation_error:.3g}, excess {self.vertex_excess:.3g}")


def run_seam(width: int = 64, height: int = 48) -> Seam:
    """A smooth fan of triangles of very different sizes and slopes around one vertex, in
    GOURAUD mode: every corner at a shared vertex has the same colour, each rendered pixel is
    the barycentric interpolation of its triangle's corners, and pixels on every side of the
    shared vertex converge to its colour: |c − c_v| ≤ |∇c_T|·|P − v| on triangle T."""
    import tempfile
    from pathlib import Path

    import bpy
    import exact_render

    reset_blender()
    scene = bpy.context.scene
    camera = blender_camera((0.15, -0.2, 3.0), (0.0, 0.0, 1.0), lens=30.0)
    angles = np.radians([0.0, 35.0, 50.0, 130.0, 200.0, 290.0])
    radii = [1.2, 0.5, 1.0, 0.3, 1.1, 0.8]
    heights = [0.0, 0.4, -0.2, 0.1, 0.5, -0.3]
    rim = [(r * math.cos(a), r * math.sin(a), z) for a, r, z in zip(angles, radii, heights,
                                                                    strict=True)]
    verts = [(0.0, 0.0, 0.3), *rim]
    faces = [(0, 1 + k, 1 + (k + 1) % len(rim)) for k in range(len(rim))]
    mesh = bpy.data.meshes.new("Fan")
    mesh.from_pydata(verts, [], faces)
    for polygon in mesh.polygons:
        polygon.use_smooth = True
    material = ref.material(**SHINY, shininess=12.0)
    mesh.materials.append(blender_material("Fan", material))
    obj = bpy.data.objects.new("Fan", mesh)
    scene.collection.objects.link(obj)
    lt = point((0.6, -0.4, 1.2), ambient=0.1, diffuse=(1.0, 0.8, 0.6), quadratic=0.3)
    light_obj = blender_light(0, lt, tuple(lt["position"]))
    values = ref.scene(local_viewer=True)
    set_scene(values, "GOURAUD")
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    bpy.context.view_layer.update()

    points, normals, colors = corner_data(obj)
    corner_vert = np.zeros(len(obj.data.loops), dtype=np.int64)
    obj.data.loops.foreach_get("vertex_index", corner_vert)
    setup = blender_setup(Setup([lt], material, values, np.zeros(3), np.zeros(3)),
                          [light_obj], camera)
    color = colors[FRONT]
    expected = reference(setup, points, normals, np.zeros(len(points), bool))
    spread = max(float(np.ptp(color[corner_vert == v], axis=0).max())
                 for v in np.unique(corner_vert))
    first = np.unique(corner_vert, return_index=True)[1]
    vertex_pos, vertex_color = points[first], color[first]

    exact_render.set_up_exact_cycles(scene, width, height)
    image = exact_render.render(scene, Path(tempfile.mkdtemp()) / "seam.exr")
    hits = image.position[image.covered]
    pixel = image.color[image.covered]
    interpolation = np.full(len(hits), np.inf)
    excess = np.full(len(hits), -np.inf)
    face_of = np.full(len(hits), -1)
    for f, (a, b, c) in enumerate(faces):
        p0, e1, e2 = vertex_pos[a], vertex_pos[b] - vertex_pos[a], vertex_pos[c] - vertex_pos[a]
        gram = np.array([[e1 @ e1, e1 @ e2], [e1 @ e2, e2 @ e2]])
        q = hits - p0
        l1, l2 = np.linalg.solve(gram, np.stack([q @ e1, q @ e2]))
        off_plane = np.abs(q @ unit(np.cross(e1, e2)))
        inside = (l1 >= -1e-6) & (l2 >= -1e-6) & (l1 + l2 <= 1 + 1e-6) & (off_plane < 1e-4)
        inside &= face_of < 0
        face_of[inside] = f
        weights = np.stack([1 - l1 - l2, l1, l2], axis=1)[inside]
        interp = weights @ vertex_color[[a, b, c]]
        interpolation[inside] = np.abs(pixel[inside] - interp).max(axis=1)
        # The colour's gradient on this triangle (in its plane), per channel.
        coefficients = np.linalg.solve(gram, np.stack([vertex_color[b] - vertex_color[a],
                                                       vertex_color[c] - vertex_color[a]]))
        gradient = np.linalg.norm(np.outer(coefficients[0], e1) + np.outer(coefficients[1], e2),
                                  axis=1)
        for v in (a, b, c):
            distance = np.linalg.norm(hits[inside] - vertex_pos[v], axis=1)
            gap = np.abs(pixel[inside] - vertex_color[v]) - gradient[None] * distance[:, None]
            close = distance < 0.15
            excess[np.flatnonzero(inside)[close]] = np.maximum(
                excess[np.flatnonzero(inside)[close]], gap[close].max(axis=1))
    assert (face_of >= 0).all(), f"{int((face_of < 0).sum())} pixels on no triangle"
    near_centre = np.linalg.norm(hits - vertex_pos[0], axis=1) < 0.15
    return Seam(spread, float(np.abs(color - expected).max()), float(interpolation.max()),
                float(max(excess.max(), 0.0)), len(np.unique(face_of[near_centre])), len(hits))
