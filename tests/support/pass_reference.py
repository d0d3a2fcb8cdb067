"""The float64 reference at every covered pixel of an exact render, for surfaces the test
has no analytic form of (curves, text, NURBS, metaballs, instances), and at the corners of
an object lit per vertex or face.

With two-sided lighting GL lights a back face with its normal reversed (ES 1.1 §2.12.1),
which is the normal facing the viewer: exactly what Cycles' Normal pass holds on either
side. So the reference needs no outward normal: shade(P, N_pass) as a front face.
"""

from __future__ import annotations

import bpy
import exact_render
import gl_reference as ref
import numpy as np
from scenes import GLScene, _jump_edges


def compare_by_passes(gls: GLScene, render: exact_render.Render, material: str,
                      mask: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(|rendered − reference| per compared pixel, the compared mask): covered pixels (of
    ``mask``) lit with ``material``, away from colour discontinuities."""
    assert gls.settings.get("two_sided"), "the pass normal is the lit one only two-sided"
    lights, materials, scene = gls.reference_dicts()
    selected = render.covered if mask is None else render.covered & mask
    p, n = render.position[selected], render.normal[selected]
    camera = gls.scene.camera.matrix_world
    front = np.zeros(len(p), dtype=bool)
    expected = ref.shade(p, n, front, eye=np.array(camera.translation),
                         view_axis=np.array(camera.col[2][:3]), lights=lights,
                         material=materials[material], scene=scene)
    edge = _jump_edges(p, n, front, lights, materials[material], scene)
    compared = np.zeros_like(selected)
    compared[selected] = ~edge
    error = np.abs(render.color[selected] - expected).max(axis=1)
    return error[~edge], compared


def _stored(mesh, domain: str, name: str) -> np.ndarray:
    attribute = mesh.attributes[name]
    assert attribute.domain == domain
    got = np.zeros(len(attribute.data) * 4, dtype=np.float32)
    attribute.data.foreach_get("color", got)
    return got.reshape(-1, 4)[:, :3].astype(np.float64)


def stored_and_reference(gls: GLScene, obj: bpy.types.Object, material: str, shading: str,
                         matrix=None, attribute: str = "gl_lighting_color",
                         lights: list[dict] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(stored colour ``attribute``, reference) of ``obj``'s evaluated mesh lit as a front
    face at the world ``matrix`` (default: the object's own): at every face corner with its
    corner normal (GOURAUD), or at every face centre, the mean of its corners, with the
    face normal (FLAT); ``lights`` replace the recorded ones."""
    mesh = obj.evaluated_get(bpy.context.evaluated_depsgraph_get()).to_mesh()
    vertices = np.array([v.co for v in mesh.vertices])
    if shading == "GOURAUD":
        points = vertices[[c.vertex_index for c in mesh.loops]]
        normals = np.array([c.vector for c in mesh.corner_normals])
    else:
        points = np.array([vertices[list(p.vertices)].mean(axis=0) for p in mesh.polygons])
        normals = np.array([p.normal for p in mesh.polygons])
    m = np.array(obj.matrix_world if matrix is None else matrix)
    points = points @ m[:3, :3].T + m[:3, 3]
    normals = normals @ np.linalg.inv(m[:3, :3])  # inverse transpose, row vectors
    recorded, materials, scene = gls.reference_dicts()
    lights = recorded if lights is None else lights
    camera = gls.scene.camera.matrix_world
    expected = ref.shade(points, normals, np.zeros(len(points), dtype=bool),
                         eye=np.array(camera.translation), view_axis=np.array(camera.col[2][:3]),
                         lights=lights, material=materials[material], scene=scene)
    return _stored(mesh, "CORNER" if shading == "GOURAUD" else "FACE", attribute), expected


def corner_reference(gls: GLScene, obj: bpy.types.Object, material: str
                     ) -> tuple[np.ndarray, np.ndarray]:
    """(stored GOURAUD colour, reference) at every face corner of ``obj``."""
    return stored_and_reference(gls, obj, material, "GOURAUD")


def interpolated(obj: bpy.types.Object, corners: np.ndarray, points: np.ndarray,
                 matrix=None) -> np.ndarray:
    """Σ λ_k c_k at each point, with λ its barycentric coordinates in the triangle of the
    (planar-faced) object at world ``matrix`` (default: its own) that holds it: what Gouraud
    shading draws. NaN where no triangle holds the point."""
    mesh = obj.evaluated_get(bpy.context.evaluated_depsgraph_get()).to_mesh()
    m = np.array(obj.matrix_world if matrix is None else matrix)
    world = np.array([v.co for v in mesh.vertices]) @ m[:3, :3].T + m[:3, 3]
    out = np.full((len(points), 3), np.nan)
    for triangle in mesh.loop_triangles:
        loops = list(triangle.loops)
        a, b, c = world[[mesh.loops[i].vertex_index for i in loops]]
        e1, e2, q = b - a, c - a, points - a
        d11, d12, d22 = e1 @ e1, e1 @ e2, e2 @ e2
        det = d11 * d22 - d12 * d12
        l1 = (d22 * (q @ e1) - d12 * (q @ e2)) / det
        l2 = (d11 * (q @ e2) - d12 * (q @ e1)) / det
        weights = np.stack([1 - l1 - l2, l1, l2], axis=-1)
        normal = np.cross(e1, e2) / np.linalg.norm(np.cross(e1, e2))
        inside = (weights >= -1e-6).all(axis=1) & np.isnan(out[:, 0]) \
            & (np.abs(q @ normal) < 1e-4)
        out[inside] = weights[inside] @ corners[loops]
    return out
