"""The Geometry Nodes backend run on a hard case (imports bpy when called)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .catalogue import Case, unit
from .error_model import BACK, FRONT, GEOMETRY_NODES, Measured, Setup, has_cone, measure

# --- Blender: Geometry Nodes ------------------------------------------------------------------

_LIGHT_KEYS = {"ambient": "ambient", "diffuse": "diffuse", "specular": "specular",
               "constant": "constant_attenuation", "linear": "linear_attenuation",
               "quadratic": "quadratic_attenuation", "spot_exponent": "spot_exponent"}
_MATERIAL_KEYS = ("emission", "ambient", "diffuse", "specular", "shininess")


def orient(obj, axis) -> None:
    """Point the object's +Z along ``axis``: exactly for ±Z (an identity or a half turn
    about X in quaternion form, whose matrix is exact), else by Blender's track quaternion."""
    from mathutils import Quaternion, Vector

    obj.rotation_mode = "QUATERNION"
    a = unit(axis)
    if np.array_equal(a, [0.0, 0.0, 1.0]):
        obj.rotation_quaternion = Quaternion((1.0, 0.0, 0.0, 0.0))
    elif np.array_equal(a, [0.0, 0.0, -1.0]):
        obj.rotation_quaternion = Quaternion((0.0, 1.0, 0.0, 0.0))
    else:
        obj.rotation_quaternion = Vector(a).to_track_quat("Z", "Y")


def blender_material(name: str, values: dict[str, Any]):
    import bpy

    material = bpy.data.materials.new(name)
    if bpy.app.version < (5, 0, 0):
        material.use_nodes = True
    for key in _MATERIAL_KEYS:
        value = values[key]
        setattr(material.gl_lighting, key, float(value) if key == "shininess"
                else tuple(float(c) for c in value))
    return material


def blender_light(index: int, lt: dict[str, Any], location):
    """A CLASSIC light object with the GL values of ``lt`` (a cutoff-180 spot is a point)."""
    import bpy

    kind = "POINT" if lt["type"] == "SPOT" and not has_cone(lt) else lt["type"]
    data = bpy.data.lights.new(f"L{index}", kind)
    obj = bpy.data.objects.new(f"L{index}", data)
    bpy.context.scene.collection.objects.link(obj)
    obj.location = location
    if kind != "POINT":
        orient(obj, lt["axis"])
    if kind == "SPOT":
        data.spot_size = math.radians(2.0 * lt["spot_cutoff"])
    settings = data.gl_lighting
    settings.mode = "CLASSIC"
    for key, attribute in _LIGHT_KEYS.items():
        value = lt[key]
        setattr(settings, attribute, tuple(float(c) for c in value)
                if key in ("ambient", "diffuse", "specular") else float(value))
    if hasattr(data, "shadow_soft_size"):
        data.shadow_soft_size = 0.0
    if hasattr(obj, "visible_camera"):
        obj.visible_camera = False
    return obj


def blender_camera(location, axis, ortho_scale: float | None = None, lens: float = 50.0):
    import bpy

    data = bpy.data.cameras.new("Camera")
    data.lens = lens
    if ortho_scale is not None:
        data.type, data.ortho_scale = "ORTHO", ortho_scale
    obj = bpy.data.objects.new("Camera", data)
    bpy.context.scene.collection.objects.link(obj)
    obj.location = location
    orient(obj, axis)
    bpy.context.scene.camera = obj
    return obj


def set_scene(values: dict[str, Any], shading: str) -> None:
    import bpy

    settings = bpy.context.scene.gl_lighting
    settings.global_ambient = tuple(float(c) for c in values["global_ambient"])
    settings.local_viewer = values["local_viewer"]
    settings.two_sided = values["two_sided"]
    settings.specular_model = values["specular_model"]
    settings.clamp = values["clamp"]
    settings.shading = shading


def _tangents(normal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """t1, t2 with t1 × t2 along the normal (exact for axis-aligned normals)."""
    length = np.linalg.norm(normal)
    if length == 0.0:
        return np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])
    u = normal / length
    helper = np.eye(3)[int(np.argmin(np.abs(u)))]
    t1 = np.cross(helper, u)
    t1 /= np.linalg.norm(t1)
    return t1, np.cross(u, t1)


def _case_mesh(case: Case):
    """One triangle per case point, its first corner at the point, its plane ⟂ the normal
    (so Blender's face normal is the case's normal); collinear triangles when degenerate."""
    import bpy

    verts, faces = [], []
    for p, n in zip(case.points, case.normals, strict=True):
        t1, t2 = _tangents(n)
        a = case.triangle
        second = p + 2.0 * a * t1 if case.degenerate else p + a * t2
        k = len(verts)
        verts += [tuple(p), tuple(p + a * t1), tuple(second)]
        faces.append((k, k + 1, k + 2))
    mesh = bpy.data.meshes.new(case.name)
    mesh.from_pydata(verts, [], faces)
    for polygon in mesh.polygons:
        polygon.use_smooth = case.smooth
    return mesh


def blender_setup(case_setup: Setup, light_objects, camera) -> Setup:
    """The reference inputs as Blender holds them: positions and axes from matrix_world."""
    lights = []
    for lt, obj in zip(case_setup.lights, light_objects, strict=True):
        m = obj.matrix_world
        lights.append(dict(lt, position=np.array(m.translation, dtype=np.float64),
                           axis=np.array(m.col[2][:3], dtype=np.float64)))
    m = camera.matrix_world
    return Setup(lights, case_setup.material, case_setup.scene,
                 np.array(m.translation, dtype=np.float64),
                 np.array(m.col[2][:3], dtype=np.float64))


def reset_blender() -> None:
    """An empty scene (the add-on stays enabled)."""
    import bpy

    bpy.ops.wm.read_homefile(use_empty=True)


def _float_attribute(mesh, name: str, prop: str, width: int) -> np.ndarray:
    data = mesh.attributes[name].data if prop == "color" else getattr(mesh, name)
    values = np.zeros(len(data) * width, dtype=np.float32)
    data.foreach_get(prop, values)
    return values.reshape(-1, width).astype(np.float64)


def corner_data(obj) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
    """World positions and (inverse-transpose, unnormalized) world normals of the evaluated
    mesh's corners, and its stored colour attributes by name."""
    import bpy

    mesh = obj.evaluated_get(bpy.context.evaluated_depsgraph_get()).data
    vertices = _float_attribute(mesh, "vertices", "co", 3)
    corner_vert = np.zeros(len(mesh.loops), dtype=np.int64)
    mesh.loops.foreach_get("vertex_index", corner_vert)
    normals = _float_attribute(mesh, "corner_normals", "vector", 3)
    m = np.array(obj.matrix_world, dtype=np.float64)
    points = vertices[corner_vert] @ m[:3, :3].T + m[:3, 3]
    world_normals = normals @ np.linalg.inv(m[:3, :3])
    colors = {name: _float_attribute(mesh, name, "color", 4)[:, :3]
              for name in (FRONT, BACK) if name in mesh.attributes}
    return points, world_normals, colors


def build_geometry_nodes_case(case: Case):
    """The case as a Blender scene in GOURAUD mode, applied: (object, lights, camera)."""
    import bpy

    setup = case.world_setup()
    set_scene(case.scene, "GOURAUD")
    camera = blender_camera(tuple(setup.eye), case.view_axis)
    lights = [blender_light(i, lt, tuple(lt["position"])) for i, lt in enumerate(setup.lights)]
    mesh = _case_mesh(case)
    mesh.materials.append(blender_material("Case", case.material))
    obj = bpy.data.objects.new(case.name, mesh)
    bpy.context.scene.collection.objects.link(obj)
    obj.location = case.offset
    obj.rotation_euler = [math.radians(a) for a in case.rotation_deg]
    obj.scale = case.scale
    result = bpy.ops.gl_lighting.apply()
    assert result == {"FINISHED"}, result
    bpy.context.view_layer.update()
    return obj, lights, camera


def run_geometry_nodes_case(case: Case) -> Measured:
    """Build, evaluate the modifier, compare every corner's stored colour (front, and back
    under two-sided lighting) with the reference at that corner."""
    obj, lights, camera = build_geometry_nodes_case(case)
    setup = blender_setup(case.world_setup(), lights, camera)
    points, normals, colors = corner_data(obj)
    parts = []
    for back in case.sides:
        got = colors[BACK if back else FRONT]
        flags = np.full(len(points), back)
        parts.append(measure(case.name, GEOMETRY_NODES, setup, points, normals, flags, got,
                             case.jumps))
    return Measured.combine(parts, case.name, GEOMETRY_NODES)


