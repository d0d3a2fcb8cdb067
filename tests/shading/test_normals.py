"""Normals: the numpy maths against hand-computed cases, the analytic surfaces against their
implicit equations, convergence of the averaged normals, and the set/restore operators giving
back exactly the normals a mesh had (also across save and reload).

The pure tests load ``addon/shading/normals_math.py`` straight from its file (it needs no Blender);
the Blender tests use the installed add-on's ``addon.shading.normals``.
"""

from __future__ import annotations

import importlib
import importlib.util
import math
import sys
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from paths import REPO_ROOT

from sample_scenes import analytic_surfaces as surfaces


def _load(name: str, path: Path) -> ModuleType:
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # dataclasses look their module up here
    spec.loader.exec_module(module)
    return module


nm = _load("gl_lighting_normals_math", REPO_ROOT / "addon" / "shading" / "normals_math.py")
METHODS = ("FLAT", "SMOOTH", "SMOOTH_BY_ANGLE", "MEAN", "AREA", "ANGLE", "ANALYTIC")
R3 = 1.0 / math.sqrt(3.0)
NO_SILENT_NAN = {"divide": "raise", "invalid": "raise", "over": "raise", "under": "ignore"}


def polys(*faces: list[int]):
    return nm.Polygons.from_faces(faces)


def unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


# --- normals_math: hand-computed cases ------------------------------------------------------

CUBE_POSITIONS = np.array([[x, y, z] for z in (0, 1) for y in (0, 1) for x in (0, 1)], float)
CUBE = polys([0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5])


def test_cube_faces_are_axis_aligned_unit_squares():
    normals = nm.face_normals(CUBE_POSITIONS, CUBE)
    expected = [[0, 0, -1], [0, 0, 1], [0, -1, 0], [0, 1, 0], [-1, 0, 0], [1, 0, 0]]
    np.testing.assert_array_equal(normals, expected)
    np.testing.assert_array_equal(nm.face_areas(CUBE_POSITIONS, CUBE), np.ones(6))
    np.testing.assert_allclose(nm.corner_angles(CUBE_POSITIONS, CUBE), np.pi / 2, rtol=1e-15)


@pytest.mark.parametrize("method", nm.METHODS)
def test_cube_corner_normal_is_the_diagonal(method):
    normals = nm.vertex_normals(CUBE_POSITIONS, CUBE, method)
    # every corner of the cube: three faces, equal areas and angles -> (±1, ±1, ±1)/√3
    np.testing.assert_allclose(normals, (2 * CUBE_POSITIONS - 1) * R3, atol=1e-15)


# Three right triangles around the origin, right angle at the origin, legs 2, 1, 1:
#   O,(2,0,0),(0,1,0): +z, area 1;  O,(0,1,0),(0,0,1): +x, area 1/2;  O,(0,0,1),(2,0,0): +y, 1
RIGHT_FAN_POSITIONS = np.array([[0, 0, 0], [2, 0, 0], [0, 1, 0], [0, 0, 1]], float)
RIGHT_FAN = polys([0, 1, 2], [0, 2, 3], [0, 3, 1])


def test_right_triangle_fan_faces():
    np.testing.assert_array_equal(nm.face_normals_raw(RIGHT_FAN_POSITIONS, RIGHT_FAN),
                                  [[0, 0, 2], [1, 0, 0], [0, 2, 0]])
    np.testing.assert_array_equal(nm.face_areas(RIGHT_FAN_POSITIONS, RIGHT_FAN), [1, 0.5, 1])
    angles = nm.corner_angles(RIGHT_FAN_POSITIONS, RIGHT_FAN)
    np.testing.assert_allclose(angles[[0, 3, 6]], np.pi / 2, rtol=1e-15)


@pytest.mark.parametrize(("method", "expected"), [
    ("MEAN", [R3, R3, R3]),  # equal weights
    ("ANGLE", [R3, R3, R3]),  # three right angles
    ("AREA", [1 / 3, 2 / 3, 2 / 3]),  # (1/2, 1, 1) / 1.5
])
def test_right_triangle_fan_vertex_normal(method, expected):
    normals = nm.vertex_normals(RIGHT_FAN_POSITIONS, RIGHT_FAN, method)
    np.testing.assert_allclose(normals[0], expected, atol=1e-15)


# Two triangles at the origin with different angles and areas:
#   O,(1,0,0),(1,1,0): +z, area 1/2, angle π/4;  O,(1,1,0),(0,0,1): (1,−1,0)/√2, area √2/2, π/2
SKEW_FAN_POSITIONS = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 0, 1]], float)
SKEW_FAN = polys([0, 1, 2], [0, 2, 3])


@pytest.mark.parametrize(("method", "expected"), [
    ("MEAN", [0.5, -0.5, 1 / math.sqrt(2)]),  # (0,0,1) + (1,−1,0)/√2, normalised
    ("AREA", [R3, -R3, R3]),  # ½(0,0,1) + (√2/2)(1,−1,0)/√2
    ("ANGLE", np.array([math.sqrt(2), -math.sqrt(2), 1]) / math.sqrt(5)),  # π/4 and π/2
])
def test_skew_fan_vertex_normal(method, expected):
    normals = nm.vertex_normals(SKEW_FAN_POSITIONS, SKEW_FAN, method)
    np.testing.assert_allclose(normals[0], expected, atol=1e-15)
    np.testing.assert_allclose(nm.corner_angles(SKEW_FAN_POSITIONS, SKEW_FAN)[[0, 3]],
                               [np.pi / 4, np.pi / 2], rtol=1e-15)


def test_triangle_normal_is_the_plain_cross_product():
    p = np.array([[0.1, 0.2, 0.3], [1.7, -0.4, 0.9], [-0.3, 2.2, 1.1]])
    np.testing.assert_array_equal(nm.face_normals_raw(p, polys([0, 1, 2]))[0],
                                  np.cross(p[1] - p[0], p[2] - p[0]))


def test_newell_concave_ngon():
    # an L-shaped hexagon of area 3 in the plane z = 5, counter-clockwise from above
    p = np.array([[0, 0, 5], [2, 0, 5], [2, 1, 5], [1, 1, 5], [1, 2, 5], [0, 2, 5]], float)
    face = polys([0, 1, 2, 3, 4, 5])
    np.testing.assert_allclose(nm.face_normals_raw(p, face), [[0, 0, 6]], atol=1e-14)
    np.testing.assert_allclose(nm.face_areas(p, face), [3.0])
    angles = nm.corner_angles(p, face)
    np.testing.assert_allclose(angles, np.pi / 2, rtol=1e-15)  # the reflex one reads as π/2
    # Newell's own component formula gives the same vector
    q, r = p, np.roll(p, -1, axis=0)
    newell = np.array([np.sum((q[:, 1] - r[:, 1]) * (q[:, 2] + r[:, 2])),
                       np.sum((q[:, 2] - r[:, 2]) * (q[:, 0] + r[:, 0])),
                       np.sum((q[:, 0] - r[:, 0]) * (q[:, 1] + r[:, 1]))])
    np.testing.assert_allclose(nm.face_normals_raw(p, face)[0], newell, atol=1e-13)


def test_non_planar_quad_normal_is_the_diagonals_cross():
    p = np.array([[0, 0, 0], [1, 0, 0.3], [1, 1, 0], [0, 1, 0.3]])
    expected = 2 * 0.5 * np.cross(p[2] - p[0], p[3] - p[1])  # twice the vector area
    np.testing.assert_allclose(nm.face_normals_raw(p, polys([0, 1, 2, 3]))[0], expected,
                               atol=1e-15)


def test_from_loops_matches_from_faces():
    a = nm.Polygons.from_loops([0, 1, 2, 0, 2, 3, 4], [0, 3], [3, 4])
    b = polys([0, 1, 2], [0, 2, 3, 4])
    np.testing.assert_array_equal(a.offsets, b.offsets)
    np.testing.assert_array_equal(a.corner_verts, b.corner_verts)
    with pytest.raises(ValueError):
        nm.Polygons.from_loops([0, 1, 2, 0, 2, 3], [3, 0], [3, 3])
    with pytest.raises(ValueError):
        polys([0, 1])


# --- degenerate input never gives NaN --------------------------------------------------------

DEGENERATE_POSITIONS = np.array([
    [0, 0, 0], [1, 0, 0], [0, 1, 0],  # a good triangle 0,1,2
    [2, 0, 0], [3, 0, 0],  # collinear with 1: triangle 1,3,4 has zero area
    [5, 5, 5],  # only in faces with a repeated vertex
    [9, 9, 9],  # loose
], float)
DEGENERATE = polys([0, 1, 2], [1, 3, 4], [5, 5, 5], [5, 6, 5, 5])


@pytest.mark.parametrize("method", nm.METHODS)
def test_degenerate_faces_contribute_nothing_and_never_nan(method):
    with np.errstate(**NO_SILENT_NAN):  # not even a hidden 0/0
        areas = nm.face_areas(DEGENERATE_POSITIONS, DEGENERATE)
        faces = nm.face_normals(DEGENERATE_POSITIONS, DEGENERATE)
        normals = nm.vertex_normals(DEGENERATE_POSITIONS, DEGENERATE, method)
        angles = nm.corner_angles(DEGENERATE_POSITIONS, DEGENERATE)
    assert np.isfinite(normals).all() and np.isfinite(angles).all()
    np.testing.assert_array_equal(areas, [0.5, 0, 0, 0])
    np.testing.assert_array_equal(faces[1:], 0.0)
    np.testing.assert_array_equal(normals[:3], [[0, 0, 1]] * 3)  # vertex 1: only the good one
    np.testing.assert_array_equal(normals[3:], 0.0)  # the documented fallback: zero


def test_fallback_and_cancelling_faces():
    fallback = (0.0, 0.0, 1.0)
    normals = nm.vertex_normals(DEGENERATE_POSITIONS, DEGENERATE, "AREA", fallback=fallback)
    np.testing.assert_array_equal(normals[3:], [fallback] * 4)
    # a double-sided triangle: the two normals cancel at every vertex
    p = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float)
    np.testing.assert_array_equal(nm.vertex_normals(p, polys([0, 1, 2], [0, 2, 1])), 0.0)


def test_no_faces():
    empty = nm.Polygons(np.zeros(0, int), [0])
    assert nm.face_normals(np.zeros((2, 3)), empty).shape == (0, 3)
    np.testing.assert_array_equal(nm.vertex_normals(np.zeros((2, 3)), empty), 0.0)


def test_angular_error_deg():
    x, y = np.array([1.0, 0, 0]), np.array([0, 1.0, 0])
    assert nm.angular_error_deg(x, 3 * x) == 0.0
    assert nm.angular_error_deg(x, -x) == 180.0
    assert nm.angular_error_deg(x, y) == pytest.approx(90.0, abs=1e-13)
    tiny = 1e-9  # radians: acos(cos) would read 0 or ~1e-6 here
    got = nm.angular_error_deg(x, [math.cos(tiny), math.sin(tiny), 0])
    assert got == pytest.approx(math.degrees(tiny), rel=1e-6)
    # dot products a hair above 1 from rounding: finite, ~0
    v = np.array([0.1, 0.2, 0.3]) / np.linalg.norm([0.1, 0.2, 0.3]) * (1 + 1e-15)
    assert 0.0 <= nm.angular_error_deg(v, v) < 1e-6
    assert nm.angular_error_deg(np.zeros(3), x) == 90.0  # "no normal": never NaN
    assert nm.angular_error_deg(np.zeros((4, 3)), x).shape == (4,)


finite = st.floats(-100, 100, allow_nan=False, allow_infinity=False, width=64)


@settings(max_examples=200, deadline=None)
@given(hnp.arrays(np.float64, (6, 3), elements=finite), hnp.arrays(np.float64, 3, elements=finite))
def test_properties_of_random_polygons(points, shift):
    face = polys([0, 1, 2, 3, 4, 5])
    tri = polys([0, 1, 2])
    with np.errstate(**NO_SILENT_NAN):
        raw = nm.face_normals_raw(points, face)
        shifted = nm.face_normals_raw(points + shift, face)  # Newell: translation invariant
        normals = nm.vertex_normals(points, polys([0, 1, 2], [0, 2, 3], [3, 4, 5]), "ANGLE")
        tri_normal = nm.face_normals(points, tri)[0]
    np.testing.assert_allclose(shifted, raw, atol=1e-8 * (1 + np.abs(points).max() ** 2))
    lengths = np.linalg.norm(normals, axis=1)
    assert np.all((np.abs(lengths - 1) < 1e-12) | (lengths == 0))
    if np.any(tri_normal):  # a triangle's normal is orthogonal to its edges
        edges = points[[1, 2]] - points[0]
        scale = np.linalg.norm(edges, axis=1).max()
        np.testing.assert_allclose(edges @ tri_normal, 0, atol=1e-9 * scale)


# --- analytic surfaces -----------------------------------------------------------------------

def test_sphere_parametric_normal_is_the_gradient():
    u, lat = np.meshgrid(np.linspace(0, 2 * np.pi, 25), np.linspace(-np.pi / 2, np.pi / 2, 13))
    for radius in (0.5, 1.0, 3.0):
        points = surfaces.sphere_point(u, lat, radius)
        np.testing.assert_allclose(surfaces.sphere_implicit(points, radius), 0, atol=1e-12)
        p_u, p_lat = surfaces.sphere_partials(u, lat, radius)
        parametric = surfaces.sphere_normal(u, lat, radius)
        implicit = surfaces.sphere_gradient(points)
        assert np.isfinite(parametric).all()  # the poles included
        assert nm.angular_error_deg(parametric, implicit).max() < 1e-10
        regular = np.abs(np.cos(lat)) > 1e-6  # p_u × p_φ = r² cos φ · n there, pointing out
        np.testing.assert_allclose(np.cross(p_u, p_lat)[regular],
                                   (radius**2 * np.cos(lat)[..., None] * parametric)[regular],
                                   atol=1e-12 * radius**2)


def test_sphere_poles_are_exact():
    normals = surfaces.sphere_normal([0.0, 1.0, 0.0, 2.0], [-np.pi / 2] * 2 + [np.pi / 2] * 2)
    np.testing.assert_allclose(normals, [[0, 0, -1]] * 2 + [[0, 0, 1]] * 2, atol=1e-15)
    s = surfaces.sphere_surface(8, 4)
    np.testing.assert_array_equal(s.positions[[0, -1]], [[0, 0, -1], [0, 0, 1]])
    np.testing.assert_allclose(s.normals[[0, -1]], [[0, 0, -1], [0, 0, 1]], atol=1e-15)


@pytest.mark.parametrize(("R", "r"), [(1.0, 0.35), (2.0, 0.5), (1.0, 0.9)])
def test_torus_parametric_normal_is_the_gradient(R, r):
    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 31), np.linspace(0, 2 * np.pi, 17))
    points = surfaces.torus_point(u, v, R, r)
    np.testing.assert_allclose(surfaces.torus_implicit(points, R, r), 0, atol=1e-12)
    p_u, p_v = surfaces.torus_partials(u, v, R, r)
    parametric = surfaces.torus_normal(u, v, R, r)
    assert nm.angular_error_deg(np.cross(p_u, p_v), surfaces.torus_gradient(points, R, r)
                                ).max() < 1e-10
    assert nm.angular_error_deg(parametric, surfaces.torus_gradient(points, R, r)).max() < 1e-10
    # outward: away from the tube's centre circle
    centre = np.stack([R * np.cos(u), R * np.sin(u), np.zeros_like(u)], axis=-1)
    assert np.all(np.einsum("...i,...i->...", parametric, points - centre) > 0)


def test_torus_gradient_by_finite_differences():
    p = np.array([1.2, -0.3, 0.2])
    h = 1e-6
    numeric = [(surfaces.torus_implicit(p + h * e) - surfaces.torus_implicit(p - h * e)) / (2 * h)
               for e in np.eye(3)]
    np.testing.assert_allclose(surfaces.torus_gradient(p), numeric, rtol=1e-8)


def test_bad_surface_arguments():
    with pytest.raises(ValueError):
        surfaces.sphere_surface(2, 4)
    with pytest.raises(ValueError):
        surfaces.torus_surface(8, 8, R=1.0, r=1.0)


def _surface(kind: str, a: int, b: int):
    return surfaces.sphere_surface(a, b) if kind == "sphere" else surfaces.torus_surface(a, b)


@pytest.mark.parametrize(("kind", "a", "b"), [("sphere", 8, 4), ("sphere", 7, 5),
                                              ("torus", 12, 6), ("torus", 5, 3)])
def test_surfaces_are_closed_and_wound_outwards(kind, a, b):
    s = _surface(kind, a, b)
    polygons = nm.Polygons(s.corner_verts, s.offsets)
    # every directed edge appears once and its reverse once: closed and consistently wound
    edges = np.stack([polygons.corner_verts, polygons.corner_verts[polygons.next_corners()]], 1)
    assert len({tuple(e) for e in edges.tolist()}) == len(edges)
    assert {tuple(e) for e in edges.tolist()} == {tuple(e) for e in edges[:, ::-1].tolist()}
    faces = nm.face_normals(s.positions, polygons)
    assert np.all(np.linalg.norm(faces, axis=1) > 0.99)
    near = np.add.reduceat(nm.corner_values(s.normals, polygons), polygons.offsets[:-1])
    assert np.all(np.einsum("ij,ij->i", faces, near) > 0)
    np.testing.assert_allclose(np.linalg.norm(s.normals, axis=1), 1, atol=1e-15)


@pytest.mark.parametrize("kind", ["sphere", "torus"])
@pytest.mark.parametrize("method", nm.METHODS)
def test_error_shrinks_with_resolution(kind, method):
    errors = []
    # (the 8×4 torus is too symmetric: its square tube makes the plain mean exact)
    for n in (8, 16, 32, 64) if kind == "sphere" else (12, 24, 48, 96):
        s = _surface(kind, n, n // 2)
        polygons = nm.Polygons(s.corner_verts, s.offsets)
        normals = nm.vertex_normals(s.positions, polygons, method)
        errors.append(nm.angular_error_deg(normals, s.normals))
    maxima = [e.max() for e in errors]
    means = [e.mean() for e in errors]
    assert all(a > b for a, b in zip(maxima, maxima[1:], strict=False)), maxima
    assert all(a > b for a, b in zip(means, means[1:], strict=False)), means
    assert maxima[-1] < 0.25 * maxima[0]


# --- Blender: the operators -------------------------------------------------------------------

@pytest.fixture
def normals(gl: ModuleType) -> ModuleType:
    """The installed add-on's ``addon.shading.normals``, its operators registered for the test (the
    add-on's own ``register()`` may not list the module yet)."""
    import bpy

    module = importlib.import_module(f"{gl.__name__}.addon.shading.normals")
    registered_here = not hasattr(bpy.types, "GL_LIGHTING_OT_set_normals")
    if registered_here:
        module.register()
    yield module
    if registered_here:
        module.unregister()


def _link(mesh, name: str | None = None):
    import bpy

    obj = bpy.data.objects.new(name or mesh.name, mesh)
    bpy.context.scene.collection.objects.link(obj)
    return obj


def _select(*objects) -> None:
    import bpy

    for obj in bpy.context.view_layer.objects:
        obj.select_set(obj in objects)
    bpy.context.view_layer.objects.active = objects[0] if objects else None


def _corner_normals(mesh) -> np.ndarray:
    values = np.empty(len(mesh.loops) * 3, np.float32)
    mesh.corner_normals.foreach_get("vector", values)
    return values.reshape(-1, 3)


def _vertex_normals(mesh) -> np.ndarray:
    values = np.empty(len(mesh.vertices) * 3, np.float32)
    mesh.vertex_normals.foreach_get("vector", values)
    return values.reshape(-1, 3)


def _attribute(mesh, name: str) -> np.ndarray | None:
    attribute = mesh.attributes.get(name)
    if attribute is None:
        return None
    key, width, dtype = {"BOOLEAN": ("value", 1, bool), "INT16_2D": ("value", 2, np.int16),
                         "FLOAT_VECTOR": ("vector", 3, np.float32)}[attribute.data_type]
    size = {"EDGE": len(mesh.edges), "FACE": len(mesh.polygons), "CORNER": len(mesh.loops),
            "POINT": len(mesh.vertices)}[attribute.domain]
    values = np.empty(size * width, dtype)
    attribute.data.foreach_get(key, values)
    return values


def state(mesh) -> dict:
    """Everything a normals backup must give back, and the traces it must not leave."""
    return {
        "corner_normals": _corner_normals(mesh),
        "has_custom_normals": mesh.has_custom_normals,
        "sharp_edge": _attribute(mesh, "sharp_edge"),
        "sharp_face": _attribute(mesh, "sharp_face"),
        "custom_normal": _attribute(mesh, "custom_normal"),  # Blender 4.5+: the raw int16s
        "attributes": sorted((a.name, a.data_type, a.domain) for a in mesh.attributes),
        "properties": sorted(mesh.keys()),
    }


def assert_same_state(got: dict, want: dict) -> None:
    assert got.keys() == want.keys()
    for key, value in want.items():
        if isinstance(value, np.ndarray):
            assert isinstance(got[key], np.ndarray), key
            assert got[key].dtype == value.dtype and got[key].shape == value.shape, key
            assert np.array_equal(got[key], value), f"{key} differs"
        else:
            assert got[key] == value, key


def prepared_mesh(name: str = "Prepared"):
    """An analytic sphere with some flat faces, some sharp edges and custom normals of its own
    (perturbed per corner, so Blender also splits fans with extra sharp edges)."""
    mesh = surfaces.sphere_mesh(name, 12, 6)
    flat = np.zeros(len(mesh.polygons), bool)
    flat[::5] = True
    mesh.attributes.new("sharp_face", "BOOLEAN", "FACE").data.foreach_set("value", flat)
    sharp = np.zeros(len(mesh.edges), bool)
    sharp[::7] = True
    mesh.attributes.new("sharp_edge", "BOOLEAN", "EDGE").data.foreach_set("value", sharp)
    rng = np.random.default_rng(7)
    custom = _corner_normals(mesh) + rng.normal(0.0, 0.15, (len(mesh.loops), 3))
    mesh.normals_split_custom_set(custom / np.linalg.norm(custom, axis=1)[:, None])
    mesh.update()
    assert mesh.has_custom_normals
    return mesh


def set_normals(method: str, **kwargs) -> None:
    import bpy

    assert bpy.ops.gl_lighting.set_normals(method=method, **kwargs) == {"FINISHED"}


def restore_normals(**kwargs) -> set[str]:
    import bpy

    return bpy.ops.gl_lighting.restore_normals(**kwargs)


@pytest.mark.parametrize("method", METHODS)
def test_set_then_restore_gives_back_exactly(normals, method):
    obj = _link(prepared_mesh())
    _select(obj)
    before = state(obj.data)
    set_normals(method)
    changed = state(obj.data)
    assert not np.array_equal(changed["corner_normals"], before["corner_normals"])
    assert normals.has_backup(obj.data)
    assert restore_normals() == {"FINISHED"}
    assert_same_state(state(obj.data), before)


@pytest.mark.parametrize("method", METHODS)
def test_restore_after_save_and_reload(normals, method, tmp_path):
    import bpy

    obj = _link(prepared_mesh())
    _select(obj)
    before = state(obj.data)
    set_normals(method)
    path = tmp_path / "normals.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    bpy.ops.wm.read_homefile(use_empty=True)
    bpy.ops.wm.open_mainfile(filepath=str(path))
    obj = bpy.data.objects["Prepared"]
    _select(obj)
    assert restore_normals() == {"FINISHED"}
    assert_same_state(state(obj.data), before)


def test_restore_plain_mesh_removes_what_was_added(normals):
    obj = _link(surfaces.torus_mesh("Plain", 12, 6))
    _select(obj)
    before = state(obj.data)
    assert before["sharp_edge"] is None and before["sharp_face"] is None
    assert not before["has_custom_normals"]
    for method in ("ANGLE", "FLAT", "SMOOTH_BY_ANGLE"):  # later changes keep the first backup
        set_normals(method)
    assert restore_normals() == {"FINISHED"}
    assert_same_state(state(obj.data), before)


def test_restore_without_backup_and_twice_is_a_no_op(normals):
    obj = _link(prepared_mesh())
    _select(obj)
    before = state(obj.data)
    assert restore_normals() == {"CANCELLED"}
    assert_same_state(state(obj.data), before)
    set_normals("MEAN")
    assert restore_normals() == {"FINISHED"}
    assert restore_normals() == {"CANCELLED"}
    assert_same_state(state(obj.data), before)
    assert normals.restore_normals([obj]).changed == []


def test_restore_all_meshes(normals):
    a, b = _link(prepared_mesh("A")), _link(surfaces.sphere_mesh("B", 8, 4))
    before = {obj.name: state(obj.data) for obj in (a, b)}
    _select(a, b)
    set_normals("FLAT")
    _select()
    assert restore_normals(all_meshes=True) == {"FINISHED"}
    for obj in (a, b):
        assert_same_state(state(obj.data), before[obj.name])


def test_flat(normals):
    obj = _link(prepared_mesh())
    _select(obj)
    set_normals("FLAT")
    mesh = obj.data
    assert _attribute(mesh, "sharp_face").all() and not mesh.has_custom_normals
    positions, polygons = normals.mesh_arrays(mesh)
    faces = nm.face_normals(positions, polygons)[polygons.corner_faces()]
    assert nm.angular_error_deg(_corner_normals(mesh), faces).max() < 1e-3


def test_smooth_is_blenders_vertex_normals(normals):
    obj = _link(prepared_mesh())
    _select(obj)
    set_normals("SMOOTH")
    mesh = obj.data
    assert not mesh.has_custom_normals
    assert _attribute(mesh, "sharp_edge") is None
    assert _attribute(mesh, "sharp_face") is None or not _attribute(mesh, "sharp_face").any()
    positions, polygons = normals.mesh_arrays(mesh)
    np.testing.assert_array_equal(_corner_normals(mesh),
                                  _vertex_normals(mesh)[polygons.corner_verts])


@pytest.mark.parametrize(("degrees", "sharp"), [(30.0, 12), (100.0, 0)])
def test_smooth_by_angle(normals, degrees, sharp):
    import bpy

    bpy.ops.mesh.primitive_cube_add()
    obj = bpy.context.object
    set_normals("SMOOTH_BY_ANGLE", angle=math.radians(degrees))
    values = _attribute(obj.data, "sharp_edge")
    assert (0 if values is None else int(values.sum())) == sharp
    assert _attribute(obj.data, "sharp_face") is None


@pytest.mark.parametrize("method", ["MEAN", "AREA", "ANGLE"])
def test_averaged_custom_normals(normals, method):
    obj = _link(prepared_mesh())
    _select(obj)
    set_normals(method)
    mesh = obj.data
    positions, polygons = normals.mesh_arrays(mesh)
    wanted = nm.corner_values(nm.vertex_normals(positions, polygons, method), polygons)
    assert mesh.has_custom_normals
    assert nm.angular_error_deg(_corner_normals(mesh), wanted).max() < 0.02  # int16 encoding


def test_analytic_custom_normals(normals):
    obj = _link(prepared_mesh())
    _select(obj)
    set_normals("ANALYTIC")
    mesh = obj.data
    analytic = _attribute(mesh, surfaces.ANALYTIC_ATTRIBUTE).reshape(-1, 3)
    _, polygons = normals.mesh_arrays(mesh)
    got = _corner_normals(mesh)
    assert nm.angular_error_deg(got, analytic[polygons.corner_verts]).max() < 0.02


def test_analytic_without_attribute_is_an_error(normals):
    import bpy

    bpy.ops.mesh.primitive_cube_add()
    mesh = bpy.context.object.data
    before = state(mesh)
    with pytest.raises(RuntimeError, match="gl_analytic_normal"):
        bpy.ops.gl_lighting.set_normals(method="ANALYTIC")
    assert_same_state(state(mesh), before)  # not even a backup


@pytest.mark.parametrize("kind", ["sphere", "torus", "cylinder"])
def test_angle_weighting_is_blenders(normals, kind):
    import bpy

    if kind == "cylinder":  # n-gon caps
        bpy.ops.mesh.primitive_cylinder_add(vertices=9, end_fill_type="NGON")
        mesh = bpy.context.object.data
    else:
        mesh = (surfaces.sphere_mesh if kind == "sphere" else surfaces.torus_mesh)(kind, 16, 8)
    positions, polygons = normals.mesh_arrays(mesh)
    ours = nm.vertex_normals(positions, polygons, "ANGLE")
    assert nm.angular_error_deg(ours, _vertex_normals(mesh)).max() < 1e-3


def test_skips_and_shared_meshes_are_reported(normals):
    import bpy

    mesh = surfaces.sphere_mesh("Shared", 8, 4)
    a, b = _link(mesh, "A"), _link(mesh, "B")
    empty = bpy.data.objects.new("Empty", None)
    bpy.context.scene.collection.objects.link(empty)
    report = normals.set_normals([a, b, empty], "MEAN")
    assert report.changed == ["Shared"]  # once, though two objects use it
    assert any("'Empty' is not a mesh" in message for message in report.skipped)
    assert any("shared by 'A', 'B'" in message for message in report.warnings)
    _select(a, b, empty)
    set_normals("FLAT")  # the operator goes through with what it can do


def test_linked_mesh_is_skipped(normals, tmp_path):
    import bpy

    library = tmp_path / "library.blend"
    surfaces.sphere_mesh("LibraryMesh", 8, 4).use_fake_user = True
    bpy.ops.wm.save_as_mainfile(filepath=str(library))
    bpy.ops.wm.read_homefile(use_empty=True)
    with bpy.data.libraries.load(str(library), link=True) as (_, into):
        into.meshes = ["LibraryMesh"]
    obj = _link(bpy.data.meshes["LibraryMesh"], "Linked")
    report = normals.set_normals([obj], "MEAN")
    assert report.changed == []
    assert any("linked from" in message for message in report.skipped)
    _select(obj)
    with pytest.raises(RuntimeError, match="linked"):
        bpy.ops.gl_lighting.set_normals(method="MEAN")


def test_edit_mode(normals):
    import bpy

    obj = _link(prepared_mesh())
    _select(obj)
    before = state(obj.data)
    bpy.ops.object.mode_set(mode="EDIT")
    set_normals("FLAT")
    assert bpy.context.mode == "EDIT_MESH"
    bpy.ops.object.mode_set(mode="OBJECT")
    assert _attribute(obj.data, "sharp_face").all()
    bpy.ops.object.mode_set(mode="EDIT")
    assert restore_normals() == {"FINISHED"}
    bpy.ops.object.mode_set(mode="OBJECT")
    got = state(obj.data)
    # an edit-mode round trip itself may drop all-false layers and select flags; the normals
    # and sharpness are what must come back
    for key in ("corner_normals", "has_custom_normals", "sharp_edge", "sharp_face"):
        assert_same_state({key: got[key]}, {key: before[key]})
