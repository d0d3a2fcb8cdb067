"""Face and vertex normals of a polygon mesh, in numpy only (no ``bpy``), for unit tests and tools.

A mesh is given the way Blender stores it: vertex ``positions`` (V, 3) and a ``Polygons``
(``corner_verts``: the vertex of each face corner, faces one after another; ``offsets``: where
each face starts, plus the total, so face ``f`` owns corners ``offsets[f]:offsets[f + 1]``).

Face normals
    The unnormalised normal of a face is ``Σ (p_i − p_0) × (p_{i+1} − p_0)`` over its corners.
    For a triangle that is exactly ``(p1 − p0) × (p2 − p0)`` (the other two terms are crosses
    with the zero vector).  For an n-gon it is Newell's method: Newell's sum ``Σ p_i × p_{i+1}``
    (in components ``n_x = Σ (y_i − y_{i+1})(z_i + z_{i+1})`` …) does not change when the
    polygon is translated, so we evaluate it with ``p_0`` moved to the origin, which keeps the
    products small (no cancellation far from the origin).  Its length is twice the area of the
    polygon (of its projection, for a non-planar one) and it is right for concave polygons.

Vertex normals, the normalised sum over the faces around a vertex of
    * ``MEAN``: the unit face normals (the textbook "average of the adjacent face normals");
    * ``AREA``: the unit face normals times the face areas (= the unnormalised normals above);
    * ``ANGLE``: the unit face normals times the face's corner angle at the vertex (Blender's
      own vertex normals, Thürmer and Wüthrich's "normal vector based on angle").

Degenerate faces (zero area, up to rounding) have no direction: their unit normal is the zero
vector, so they add nothing to any vertex.  A vertex with no usable face around it (only
degenerate faces, a loose vertex, or faces whose normals cancel) gets ``fallback``, by default
the zero vector: "no normal", which Blender's ``normals_split_custom_set_from_vertices`` reads
as "keep the default normal" (Blender itself falls back to the normalised position there).
Nothing here ever returns NaN or infinity for finite input.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
Method = Literal["MEAN", "AREA", "ANGLE"]
METHODS: tuple[Method, ...] = ("MEAN", "AREA", "ANGLE")

# A face is degenerate when |unnormalised normal| <= this × perimeter²: an exactly flat face
# gives 0, and float64 rounding of a collinear one stays around 1e-16 × perimeter².
DEGENERATE_RTOL = 1e-12
ZERO = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class Polygons:
    """Face connectivity in Blender's layout (see the module docstring)."""

    corner_verts: IntArray
    offsets: IntArray

    def __post_init__(self) -> None:
        corner_verts = np.asarray(self.corner_verts, dtype=np.int64).reshape(-1)
        offsets = np.asarray(self.offsets, dtype=np.int64).reshape(-1)
        if offsets.size == 0 or offsets[0] != 0 or offsets[-1] != corner_verts.size:
            raise ValueError("offsets must start at 0 and end at the number of corners")
        if np.any(np.diff(offsets) < 3):
            raise ValueError("every face needs at least 3 corners")
        object.__setattr__(self, "corner_verts", corner_verts)
        object.__setattr__(self, "offsets", offsets)

    @classmethod
    def from_loops(cls, corner_verts: npt.ArrayLike, loop_start: npt.ArrayLike,
                   loop_total: npt.ArrayLike) -> Polygons:
        """From Blender's ``MeshPolygon.loop_start`` / ``loop_total`` (faces in corner order)."""
        loop_start = np.asarray(loop_start, dtype=np.int64).reshape(-1)
        loop_total = np.asarray(loop_total, dtype=np.int64).reshape(-1)
        if np.any(loop_start != np.concatenate(([0], np.cumsum(loop_total)[:-1]))):
            raise ValueError("faces must be stored one after another, as Blender does")
        return cls(np.asarray(corner_verts, dtype=np.int64),
                   np.concatenate(([0], np.cumsum(loop_total))))

    @classmethod
    def from_faces(cls, faces: Iterable[Sequence[int]]) -> Polygons:
        """From a list of faces, each a list of vertex indices in winding order."""
        faces = [list(face) for face in faces]
        sizes = [len(face) for face in faces]
        corner_verts = [v for face in faces for v in face]
        return cls(np.array(corner_verts, dtype=np.int64),
                   np.concatenate(([0], np.cumsum(sizes, dtype=np.int64))))

    @property
    def face_count(self) -> int:
        return self.offsets.size - 1

    @property
    def sizes(self) -> IntArray:
        return np.diff(self.offsets)

    def corner_faces(self) -> IntArray:
        """The face of each corner."""
        return np.repeat(np.arange(self.face_count), self.sizes)

    def next_corners(self) -> IntArray:
        """The next corner of the same face, wrapping around."""
        corners = np.arange(self.corner_verts.size)
        nxt = corners + 1
        ends = self.offsets[1:] - 1
        nxt[ends] = self.offsets[:-1]
        return nxt

    def prev_corners(self) -> IntArray:
        """The previous corner of the same face, wrapping around."""
        corners = np.arange(self.corner_verts.size)
        prv = corners - 1
        prv[self.offsets[:-1]] = self.offsets[1:] - 1
        return prv


def _positions(positions: npt.ArrayLike) -> FloatArray:
    """float64 (V, 3): Blender's float32 positions are widened before any arithmetic."""
    return np.asarray(positions, dtype=np.float64).reshape(-1, 3)


def _face_sum(values: FloatArray, polygons: Polygons) -> FloatArray:
    """Sum per-corner rows over each face (faces are contiguous and never empty)."""
    if polygons.face_count == 0:
        return np.zeros((0, *values.shape[1:]))
    return np.add.reduceat(values, polygons.offsets[:-1], axis=0)


def _norms(vectors: FloatArray) -> FloatArray:
    return np.sqrt(np.einsum("...i,...i->...", vectors, vectors))


def normalized(vectors: npt.ArrayLike, fallback: npt.ArrayLike = ZERO,
               tiny: float = 0.0) -> FloatArray:
    """Unit vectors along ``vectors``; ``fallback`` where the length is <= ``tiny``."""
    vectors = np.asarray(vectors, dtype=np.float64)
    norms = _norms(vectors)
    ok = norms > tiny
    safe = np.where(ok, norms, 1.0)[..., None]  # never divide by zero, even masked out
    return np.where(ok[..., None], vectors / safe, np.asarray(fallback, dtype=np.float64))


def face_normals_raw(positions: npt.ArrayLike, polygons: Polygons) -> FloatArray:
    """Unnormalised face normals (F, 3), twice the vector area: (p1−p0)×(p2−p0) for
    triangles, Newell's method about p0 for n-gons (see the module docstring)."""
    p = _positions(positions)
    first = np.repeat(polygons.offsets[:-1], polygons.sizes)
    origin = p[polygons.corner_verts[first]]
    here = p[polygons.corner_verts] - origin
    there = p[polygons.corner_verts[polygons.next_corners()]] - origin
    return _face_sum(np.cross(here, there), polygons)


def face_perimeters(positions: npt.ArrayLike, polygons: Polygons) -> FloatArray:
    p = _positions(positions)
    edges = p[polygons.corner_verts[polygons.next_corners()]] - p[polygons.corner_verts]
    return _face_sum(_norms(edges), polygons)


def degenerate_faces(positions: npt.ArrayLike, polygons: Polygons) -> npt.NDArray[np.bool_]:
    """Faces with (numerically) zero area, which have no normal."""
    raw = _norms(face_normals_raw(positions, polygons))
    return raw <= DEGENERATE_RTOL * face_perimeters(positions, polygons) ** 2


def face_areas(positions: npt.ArrayLike, polygons: Polygons) -> FloatArray:
    """Face areas (F,): half the length of the unnormalised normal; 0 for degenerate faces."""
    areas = 0.5 * _norms(face_normals_raw(positions, polygons))
    return np.where(degenerate_faces(positions, polygons), 0.0, areas)


def face_normals(positions: npt.ArrayLike, polygons: Polygons) -> FloatArray:
    """Unit face normals (F, 3); the zero vector for degenerate faces."""
    unit = normalized(face_normals_raw(positions, polygons))
    return np.where(degenerate_faces(positions, polygons)[:, None], 0.0, unit)


def corner_angles(positions: npt.ArrayLike, polygons: Polygons) -> FloatArray:
    """The interior angle of each corner (C,), in [0, π] radians, between the edges to the
    previous and next corners; 0 where an edge has zero length.

    ``atan2(|a×b|, a·b)`` rather than ``acos`` of normalised vectors: accurate for tiny and
    near-straight angles, and needs no division.
    """
    p = _positions(positions)
    here = p[polygons.corner_verts]
    to_prev = p[polygons.corner_verts[polygons.prev_corners()]] - here
    to_next = p[polygons.corner_verts[polygons.next_corners()]] - here
    return np.arctan2(_norms(np.cross(to_prev, to_next)),
                      np.einsum("ij,ij->i", to_prev, to_next))


def _corner_weights(positions: npt.ArrayLike, polygons: Polygons, method: Method) -> FloatArray:
    """How much each corner's (unit) face normal counts towards its vertex normal."""
    if method == "MEAN":
        return np.ones(polygons.corner_verts.size)
    if method == "AREA":
        return face_areas(positions, polygons)[polygons.corner_faces()]
    if method == "ANGLE":
        return corner_angles(positions, polygons)
    raise ValueError(f"unknown vertex normal method {method!r}; use one of {METHODS}")


def _vertex_sums(positions: npt.ArrayLike, polygons: Polygons, method: Method
                 ) -> tuple[FloatArray, FloatArray]:
    """The weighted sums (V, 3) of unit face normals around each vertex, and the sums (V,)
    of the weights of the faces that have a normal."""
    p = _positions(positions)
    unit = face_normals(p, polygons)[polygons.corner_faces()]
    weights = _corner_weights(p, polygons, method) * _norms(unit)  # degenerate faces: 0
    contributions = weights[:, None] * unit
    sums = np.stack([np.bincount(polygons.corner_verts, contributions[:, axis],
                                 minlength=p.shape[0]) for axis in range(3)],
                    axis=1).astype(np.float64, copy=False)
    return sums, np.bincount(polygons.corner_verts, weights,
                             minlength=p.shape[0]).astype(np.float64, copy=False)


def vertex_normals(positions: npt.ArrayLike, polygons: Polygons, method: Method = "ANGLE",
                   fallback: npt.ArrayLike = ZERO) -> FloatArray:
    """Unit vertex normals (V, 3) by ``method`` (see the module docstring); ``fallback``
    for vertices with no usable face around them."""
    sums, weights = _vertex_sums(positions, polygons, method)
    # A sum many orders below its weights is cancellation (e.g. two back-to-back faces): no
    # direction.  Relative per vertex, so it does not depend on the mesh's units.
    lengths = _norms(sums)
    ok = lengths > 1e-12 * weights
    return np.where(ok[:, None], normalized(sums), np.asarray(fallback, dtype=np.float64))


def corner_values(per_vertex: npt.ArrayLike, polygons: Polygons) -> FloatArray:
    """Per-vertex rows spread to the corners, e.g. to compare with ``Mesh.corner_normals``."""
    return np.asarray(per_vertex, dtype=np.float64)[polygons.corner_verts]


def angular_error_deg(a: npt.ArrayLike, b: npt.ArrayLike) -> FloatArray:
    """The angle between ``a`` and ``b`` (..., 3) in degrees, in [0, 180]; need not be unit.

    Computed as ``atan2(|â×b̂|, â·b̂)``, which is accurate at 0° and 180° where ``acos`` of
    a clipped dot product loses half the digits, and cannot leave its domain.  A zero vector
    ("no normal") is counted as 90° off anything, never NaN.
    """
    a, b = np.broadcast_arrays(np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64))
    a_unit, b_unit = normalized(a), normalized(b)
    sine = _norms(np.cross(a_unit, b_unit))
    cosine = np.clip(np.einsum("...i,...i->...", a_unit, b_unit), -1.0, 1.0)
    missing = (_norms(a) == 0.0) | (_norms(b) == 0.0)
    return np.where(missing, 90.0, np.degrees(np.arctan2(sine, cosine)))
