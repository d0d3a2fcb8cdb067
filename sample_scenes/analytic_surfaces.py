"""A sphere and a torus built from their equations, carrying their exact (analytic) normals.

The geometry is plain numpy, usable without Blender; only ``sphere_mesh`` / ``torus_mesh`` /
``mesh_from_surface`` import ``bpy``.  The meshes store the analytic unit normal of every vertex
in the ``FLOAT_VECTOR`` point attribute ``gl_analytic_normal``, which the add-on's
``gl_lighting.set_normals(method='ANALYTIC')`` turns into custom normals, and which
``tools/normals_table.py`` uses to measure how far averaged normals are from the truth.

Each surface has two independent normals that the tests check against each other:

* parametric: ``p_u × p_v`` for the parametrisation ``p(u, v)`` (ordered so it points out);
* implicit: ``∇f`` for the surface ``f(x, y, z) = 0``.

Sphere, radius ``r``: ``p(u, φ) = r (cos u cos φ, sin u cos φ, sin φ)``, ``u`` the longitude,
``φ`` the latitude, so ``p_u × p_φ = r² cos φ · p / r``; ``f = x² + y² + z² − r²``, ``∇f = 2p``.
The parametrisation is singular at the poles (``cos φ = 0``, ``p_u = 0``): there the cross
product vanishes and the normal is its limit, which is ``∇f / |∇f|``; that is what is used,
so no pole ever gets a NaN.

Torus, major radius ``R`` (centre to tube centre), minor radius ``r`` (tube), ``0 < r < R``:
``p(u, v) = ((R + r cos v) cos u, (R + r cos v) sin u, r sin v)``, and
``p_u × p_v = r (R + r cos v) (cos u cos v, sin u cos v, sin v)``, never zero for ``r < R``;
``f = (x² + y² + z² + R² − r²)² − 4R²(x² + y²)``, ``∇f = 4 s (x, y, z) − 8R² (x, y, 0)`` with
``s = x² + y² + z² + R² − r²``.

Mesh layout (faces wound counter-clockwise seen from outside, so Blender's face normals point
out): the sphere is a UV sphere like Blender's, ``segments`` around and ``rings`` bands from
pole to pole, two pole vertices with triangle fans and quads between; the torus is a
``major_segments × minor_segments`` grid of quads.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple

import numpy as np
import numpy.typing as npt

if TYPE_CHECKING:
    import bpy

ANALYTIC_ATTRIBUTE = "gl_analytic_normal"
FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]

# |p_u × p_v| below this × (scale of the surface)² counts as a singular point of the
# parametrisation (the sphere's poles: there it is ~1e-17, elsewhere at least ~1e-4 at any
# resolution anyone meshes).
SINGULAR_RTOL = 1e-9


class Surface(NamedTuple):
    """A mesh as arrays: ``positions`` (V, 3), ``corner_verts`` (C,), ``offsets`` (F + 1,)
    (face ``f`` owns corners ``offsets[f]:offsets[f + 1]``), analytic unit ``normals``
    (V, 3), and the parameters ``uv`` (V, 2) of each vertex."""

    positions: FloatArray
    corner_verts: IntArray
    offsets: IntArray
    normals: FloatArray
    uv: FloatArray

    def faces(self) -> list[list[int]]:
        """Faces as lists of vertex indices (for ``Mesh.from_pydata``)."""
        return [self.corner_verts[a:b].tolist() for a, b in zip(self.offsets[:-1],
                                                                  self.offsets[1:], strict=True)]


def _unit(vectors: FloatArray) -> FloatArray:
    norms = np.linalg.norm(vectors, axis=-1, keepdims=True)
    return vectors / np.where(norms > 0.0, norms, 1.0)


def _unit_or(vectors: FloatArray, fallback: FloatArray, tiny: float) -> FloatArray:
    """``vectors`` normalised, or ``fallback`` normalised where ``vectors`` is shorter than
    ``tiny`` (a singular point of a parametrisation)."""
    vectors, fallback = np.broadcast_arrays(vectors, fallback)
    singular = np.linalg.norm(vectors, axis=-1, keepdims=True) <= tiny
    return np.where(singular, _unit(fallback), _unit(vectors))


# --- sphere ---------------------------------------------------------------------------------

def sphere_point(u: npt.ArrayLike, lat: npt.ArrayLike, radius: float = 1.0) -> FloatArray:
    """``p(u, φ)`` (..., 3): longitude ``u``, latitude ``φ`` in [−π/2, π/2]."""
    u, lat = np.broadcast_arrays(np.asarray(u, float), np.asarray(lat, float))
    return radius * np.stack([np.cos(u) * np.cos(lat), np.sin(u) * np.cos(lat), np.sin(lat)],
                             axis=-1)


def sphere_partials(u: npt.ArrayLike, lat: npt.ArrayLike, radius: float = 1.0
                    ) -> tuple[FloatArray, FloatArray]:
    """``(p_u, p_φ)`` (..., 3) each."""
    u, lat = np.broadcast_arrays(np.asarray(u, float), np.asarray(lat, float))
    p_u = radius * np.stack([-np.sin(u) * np.cos(lat), np.cos(u) * np.cos(lat),
                             np.zeros_like(u)], axis=-1)
    p_lat = radius * np.stack([-np.cos(u) * np.sin(lat), -np.sin(u) * np.sin(lat),
                               np.cos(lat)], axis=-1)
    return p_u, p_lat


def sphere_gradient(points: npt.ArrayLike) -> FloatArray:
    """``∇f`` of ``f = x² + y² + z² − r²`` (the same for every ``r``)."""
    return 2.0 * np.asarray(points, dtype=np.float64)


def sphere_implicit(points: npt.ArrayLike, radius: float = 1.0) -> FloatArray:
    """``f(p)``, zero on the sphere."""
    p = np.asarray(points, dtype=np.float64)
    return np.einsum("...i,...i->...", p, p) - radius**2


def sphere_normal(u: npt.ArrayLike, lat: npt.ArrayLike, radius: float = 1.0) -> FloatArray:
    """Unit parametric normal ``p_u × p_φ``; at the poles its limit, ``∇f / |∇f|``."""
    p_u, p_lat = sphere_partials(u, lat, radius)
    gradient = sphere_gradient(sphere_point(u, lat, radius))
    return _unit_or(np.cross(p_u, p_lat), gradient, SINGULAR_RTOL * radius**2)


def sphere_surface(segments: int, rings: int, radius: float = 1.0) -> Surface:
    """A UV sphere: ``segments`` ≥ 3 around, ``rings`` ≥ 2 bands from the south pole up."""
    if segments < 3 or rings < 2:
        raise ValueError(f"a UV sphere needs segments >= 3 and rings >= 2, got "
                         f"{segments}×{rings}")
    if not radius > 0.0:
        raise ValueError(f"radius must be positive, got {radius}")
    u = 2.0 * np.pi * np.arange(segments) / segments
    lat = -0.5 * np.pi + np.pi * np.arange(1, rings) / rings
    uu, ll = np.meshgrid(u, lat)  # (rings − 1, segments): row i is latitude ring i + 1
    uv_rings = np.stack([uu.ravel(), ll.ravel()], axis=1)
    # The poles get exact coordinates: cos(±π/2) is 6e-17, not 0.
    poles_uv = np.array([[0.0, -0.5 * np.pi], [0.0, 0.5 * np.pi]])
    uv = np.concatenate([poles_uv[:1], uv_rings, poles_uv[1:]])
    positions = sphere_point(uv[:, 0], uv[:, 1], radius)
    positions[0], positions[-1] = (0.0, 0.0, -radius), (0.0, 0.0, radius)
    normals = sphere_normal(uv[:, 0], uv[:, 1], radius)
    corner_verts, offsets = _uv_sphere_faces(segments, rings)
    return Surface(positions, corner_verts, offsets, normals, uv)


def _uv_sphere_faces(segments: int, rings: int) -> tuple[IntArray, IntArray]:
    """Vertex 0 is the south pole, then ``rings − 1`` rings of ``segments``, then the north
    pole.  Corners go +u, then +φ: counter-clockwise seen from outside (p_u × p_φ points out).
    """
    south, north = 0, 1 + (rings - 1) * segments

    def ring(i: int, j: npt.ArrayLike) -> IntArray:  # ring i in 0 .. rings − 2
        return 1 + i * segments + np.asarray(j) % segments

    j = np.arange(segments)
    fans_south = np.stack([np.full(segments, south), ring(0, j + 1), ring(0, j)], axis=1)
    fans_north = np.stack([ring(rings - 2, j), ring(rings - 2, j + 1),
                           np.full(segments, north)], axis=1)
    quads = [np.stack([ring(i, j), ring(i, j + 1), ring(i + 1, j + 1), ring(i + 1, j)], axis=1)
             for i in range(rings - 2)]
    quad_corners = np.concatenate(quads).ravel() if quads else np.zeros(0, np.int64)
    corner_verts = np.concatenate([fans_south.ravel(), quad_corners, fans_north.ravel()])
    sizes = [3] * segments + [4] * (segments * (rings - 2)) + [3] * segments
    return corner_verts.astype(np.int64), np.concatenate(([0], np.cumsum(sizes))).astype(np.int64)


# --- torus ----------------------------------------------------------------------------------

def torus_point(u: npt.ArrayLike, v: npt.ArrayLike, R: float = 1.0, r: float = 0.35
                ) -> FloatArray:
    """``p(u, v)`` (..., 3): ``u`` around the z axis, ``v`` around the tube."""
    u, v = np.broadcast_arrays(np.asarray(u, float), np.asarray(v, float))
    ring = R + r * np.cos(v)
    return np.stack([ring * np.cos(u), ring * np.sin(u), r * np.sin(v)], axis=-1)


def torus_partials(u: npt.ArrayLike, v: npt.ArrayLike, R: float = 1.0, r: float = 0.35
                   ) -> tuple[FloatArray, FloatArray]:
    """``(p_u, p_v)`` (..., 3) each."""
    u, v = np.broadcast_arrays(np.asarray(u, float), np.asarray(v, float))
    ring = R + r * np.cos(v)
    p_u = np.stack([-ring * np.sin(u), ring * np.cos(u), np.zeros_like(u)], axis=-1)
    p_v = np.stack([-r * np.sin(v) * np.cos(u), -r * np.sin(v) * np.sin(u), r * np.cos(v)],
                   axis=-1)
    return p_u, p_v


def torus_implicit(points: npt.ArrayLike, R: float = 1.0, r: float = 0.35) -> FloatArray:
    """``f(p) = (x² + y² + z² + R² − r²)² − 4R²(x² + y²)``, zero on the torus."""
    p = np.asarray(points, dtype=np.float64)
    rho2 = p[..., 0] ** 2 + p[..., 1] ** 2
    return (rho2 + p[..., 2] ** 2 + R**2 - r**2) ** 2 - 4.0 * R**2 * rho2


def torus_gradient(points: npt.ArrayLike, R: float = 1.0, r: float = 0.35) -> FloatArray:
    """``∇f = 4 s (x, y, z) − 8R² (x, y, 0)``, ``s = x² + y² + z² + R² − r²``."""
    p = np.asarray(points, dtype=np.float64)
    s = np.einsum("...i,...i->...", p, p) + R**2 - r**2
    planar = p * np.array([1.0, 1.0, 0.0])
    return 4.0 * s[..., None] * p - 8.0 * R**2 * planar


def torus_normal(u: npt.ArrayLike, v: npt.ArrayLike, R: float = 1.0, r: float = 0.35
                 ) -> FloatArray:
    """Unit parametric normal ``p_u × p_v`` (regular everywhere on a ring torus)."""
    p_u, p_v = torus_partials(u, v, R, r)
    gradient = torus_gradient(torus_point(u, v, R, r), R, r)
    return _unit_or(np.cross(p_u, p_v), gradient, SINGULAR_RTOL * (R * r))


def torus_surface(major_segments: int, minor_segments: int, R: float = 1.0, r: float = 0.35
                  ) -> Surface:
    """A ring torus: ``major_segments`` ≥ 3 around the z axis, ``minor_segments`` ≥ 3 around
    the tube (v = 0 on the outer equator)."""
    if major_segments < 3 or minor_segments < 3:
        raise ValueError(f"a torus needs at least 3×3 segments, got "
                         f"{major_segments}×{minor_segments}")
    if not 0.0 < r < R:
        raise ValueError(f"a ring torus needs 0 < r < R, got R={R}, r={r}")
    u = 2.0 * np.pi * np.arange(major_segments) / major_segments
    v = 2.0 * np.pi * np.arange(minor_segments) / minor_segments
    uu, vv = np.meshgrid(u, v, indexing="ij")  # vertex i * minor_segments + j
    uv = np.stack([uu.ravel(), vv.ravel()], axis=1)
    positions = torus_point(uv[:, 0], uv[:, 1], R, r)
    normals = torus_normal(uv[:, 0], uv[:, 1], R, r)
    corner_verts, offsets = _torus_faces(major_segments, minor_segments)
    return Surface(positions, corner_verts, offsets, normals, uv)


def _torus_faces(major: int, minor: int) -> tuple[IntArray, IntArray]:
    """Quads going +u then +v: counter-clockwise seen from outside (p_u × p_v points out)."""
    i, j = np.meshgrid(np.arange(major), np.arange(minor), indexing="ij")
    i, j = i.ravel(), j.ravel()

    def vert(a: IntArray, b: IntArray) -> IntArray:
        return (a % major) * minor + b % minor

    quads = np.stack([vert(i, j), vert(i + 1, j), vert(i + 1, j + 1), vert(i, j + 1)], axis=1)
    return quads.ravel().astype(np.int64), np.arange(0, 4 * len(quads) + 1, 4, dtype=np.int64)


# --- Blender meshes (bpy imported only here) ------------------------------------------------

def mesh_from_surface(name: str, surface: Surface) -> bpy.types.Mesh:
    """A new mesh data-block with the surface's geometry, all faces smooth, and the analytic
    normals in the ``gl_analytic_normal`` point attribute."""
    import bpy

    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(surface.positions.tolist(), [], surface.faces())
    mesh.validate()
    mesh.shade_smooth()
    attribute = mesh.attributes.new(ANALYTIC_ATTRIBUTE, "FLOAT_VECTOR", "POINT")
    attribute.data.foreach_set("vector", surface.normals.astype(np.float32).ravel())
    mesh.update()
    return mesh


def sphere_mesh(name: str, segments: int, rings: int, radius: float = 1.0) -> bpy.types.Mesh:
    """A UV sphere mesh (see ``sphere_surface``) with its analytic normals."""
    return mesh_from_surface(name, sphere_surface(segments, rings, radius))


def torus_mesh(name: str, major_segments: int, minor_segments: int, R: float = 1.0,
               r: float = 0.35) -> bpy.types.Mesh:
    """A ring torus mesh (see ``torus_surface``) with its analytic normals."""
    return mesh_from_surface(name, torus_surface(major_segments, minor_segments, R, r))
