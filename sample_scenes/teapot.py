"""The Utah teapot, tessellated from Newell's 32 bicubic Bézier patches (``teapot_data``),
under the three kinds of GL light: a warm point light (key, front left, attenuation
(0.4, 0.05, 0.02)), a cool spot light (from the right, GL cutoff 24°, exponent 6) and a dim
directional light from above and behind.  Smooth shading, a porcelain-like material, on a
floor so that the spot's cone and the point light's fall-off show (GL casts no shadows).

The patches are evaluated here (Bernstein form, ``SUBDIVISIONS`` quads per side); seams are
welded within the body (rim, body, bottom), the lid, the handle and the spout, but not
between them, so the handle and spout keep their own normals where they meet the body.
"""

from __future__ import annotations

import numpy as np

from . import teapot_data

SUBDIVISIONS = 14  # quads per patch side: 32 × 14² ≈ 6300 quads
SCALE = 0.5  # the data set is about 6.5 × 4 × 3.15 units; this makes it about 1.6 tall


def bernstein(t: np.ndarray) -> np.ndarray:
    """The four cubic Bernstein polynomials at ``t``: shape (len(t), 4)."""
    s = 1.0 - t
    return np.stack([s ** 3, 3.0 * t * s ** 2, 3.0 * t ** 2 * s, t ** 3], axis=-1)


def patch_grid(control: np.ndarray, n: int) -> np.ndarray:
    """Points of the bicubic patch with 4 × 4 ``control`` points (rows: v, columns: u) on
    an (n + 1) × (n + 1) grid: ``result[i, j] = P(u = j / n, v = i / n)``."""
    b = bernstein(np.linspace(0.0, 1.0, n + 1))
    return np.einsum("ia,jb,abk->ijk", b, b, control)


def tessellate(n: int = SUBDIVISIONS, scale: float = SCALE):
    """Vertices, quads and, per part, the vertex indices to weld (seams inside a part are
    shared; the handle and spout stay separate from the body they dip into).  Quads wind
    so that their normals point out of the teapot."""
    points = np.asarray(teapot_data.VERTICES, dtype=np.float64) * scale
    verts: list[np.ndarray] = []
    quads: list[tuple[int, int, int, int]] = []
    groups: dict[str, list[int]] = {}
    side = n + 1
    for part, patches in teapot_data.PARTS.items():
        group = groups.setdefault("body" if part in ("rim", "body", "bottom") else part, [])
        for p in patches:
            control = points[list(teapot_data.PATCHES[p])].reshape(4, 4, 3)
            grid = patch_grid(control, n).reshape(-1, 3)
            base = sum(len(v) for v in verts)
            verts.append(grid)
            group.extend(range(base, base + len(grid)))
            for i in range(n):
                for j in range(n):
                    a = base + i * side + j
                    # (u, then v) is counter-clockwise seen from outside for every patch
                    quads.append((a, a + 1, a + side + 1, a + side))
    return np.concatenate(verts), quads, list(groups.values())


def teapot_mesh(name: str = "Teapot", n: int = SUBDIVISIONS, scale: float = SCALE):
    from . import common

    verts, quads, groups = tessellate(n, scale)
    return common.mesh_from_quads(name, verts.tolist(), quads, groups)


def build(scene) -> None:
    from . import common

    common.dark_world(scene)
    gl = scene.gl_lighting
    gl.global_ambient = (0.2, 0.2, 0.2)

    porcelain = common.gl_material("Teapot", ambient=(0.2, 0.2, 0.2),
                                   diffuse=(0.66, 0.64, 0.6), specular=(1.0, 1.0, 1.0),
                                   shininess=96.0)
    teapot = common.mesh_object(scene, "Teapot", teapot_mesh(), porcelain)
    teapot.rotation_euler = (0.0, 0.0, np.radians(-20.0))

    floor = common.gl_material("Floor", ambient=(0.12, 0.12, 0.13),
                               diffuse=(0.32, 0.32, 0.34), specular=(0.2, 0.2, 0.2),
                               shininess=24.0)
    common.mesh_object(scene, "Floor", common.grid_mesh("Floor", 40.0, 40.0, 80, 80), floor,
                       smooth=False)

    common.camera(scene, (0.0, -6.4, 2.9), (0.0, 0.0, 0.62), lens=42.0)
    common.gl_light(scene, "Point", "POINT", (-2.4, -2.2, 2.4),
                    diffuse=(1.0, 0.8, 0.6), specular=(1.0, 0.92, 0.8),
                    attenuation=(0.4, 0.05, 0.02))
    common.gl_light(scene, "Spot", "SPOT", (2.6, 0.4, 3.6), target=(0.2, 0.0, 0.0),
                    diffuse=(0.35, 0.5, 1.0), specular=(0.6, 0.75, 1.0),
                    spot_cutoff=24.0, spot_exponent=6.0)
    common.gl_light(scene, "Sun", "SUN", (0.0, 4.0, 6.0), target=(0.0, 0.0, 0.0),
                    diffuse=(0.18, 0.18, 0.2), specular=(0.25, 0.25, 0.25))
    common.apply_gl_look(scene)
