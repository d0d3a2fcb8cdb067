"""The inspector: the lighting equation at one point of an object, term by term.

``inspect(context, obj, location)`` finds the point of the object's evaluated surface nearest
``location`` (the BVH of its loop triangles), interpolates the triangle's corner normals
there as Cycles does (world-space unit corner normals, barycentric weights), and
evaluates every factor of every GL light with the numpy evaluator, from the same expression
graph the node trees are built from (``node_groups/equation/model.py``, OpenGL ES 1.1 §2.12.1).

Rule for a location off the surface: it is refused when the nearest surface point is farther
than ``FAR_FRACTION`` of the object's bounding-box diagonal, so a cursor left somewhere else
never silently explains an arbitrary point.
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from dataclasses import asdict, dataclass, field, replace

import bpy
import numpy as np
from mathutils import Matrix, Vector
from mathutils.bvhtree import BVHTree

from ...node_groups.equation import numpy_shading
from ...node_groups.equation.parameters import SCENE_PARAMETERS, by_name
from .. import look
from ..core import drawn, ownership, scene_reader, scene_reading, scene_values, storage
from ..look import culling

FAR_FRACTION = 0.1
_SCENE = by_name(SCENE_PARAMETERS)

RGB = tuple[float, float, float]
Vec3 = tuple[float, float, float]


class InspectionError(Exception):
    """The point cannot be inspected; the message says why. Nothing was changed."""


@dataclass
class LightInspection:
    """One GL light at the point. ``ambient``, ``diffuse`` and ``specular`` are before
    att·spot; ``distance`` is None for a directional light; a culled light (left out of the
    material's tree, ``addon/look/culling.py``) carries the bound it was culled under."""

    name: str
    type: str
    distance: float | None
    att: float
    spot: float
    n_dot_l: float
    cosine: float
    ambient: RGB
    diffuse: RGB
    specular: RGB
    culled: bool = False
    bound: float | None = None

    @property
    def contribution(self) -> RGB:
        """att·spot·(ambient + diffuse + specular): what the light adds to the colour."""
        scale = self.att * self.spot
        red, green, blue = (scale * (a + d + s) for a, d, s in zip(
            self.ambient, self.diffuse, self.specular, strict=True))
        return red, green, blue


@dataclass
class Inspection:
    """The equation at one point. ``total`` is the unclamped sum of the terms of the lights
    the render uses (culled ones left out), ``color`` what the render displays."""

    object: str
    material: str
    point: Vec3
    normal: Vec3  # the unit normal the look lights with (two-sided: reversed on back faces)
    view: Vec3  # the unit vector toward the eye
    emission: RGB
    global_ambient: RGB  # a_m·a_global
    lights: list[LightInspection] = field(default_factory=list)
    total: RGB = (0.0, 0.0, 0.0)
    color: RGB = (0.0, 0.0, 0.0)

    def to_json(self) -> str:
        return json.dumps(asdict(self))

    @classmethod
    def from_json(cls, text: str) -> Inspection:
        data = json.loads(text)
        lights = [LightInspection(**_tuples(light)) for light in data.pop("lights")]
        return cls(**_tuples(data), lights=lights)


def _tuples(data: dict) -> dict:
    """JSON's lists back to the record's tuples."""
    return {k: tuple(v) if isinstance(v, list) else v for k, v in data.items()}


def _floats(values: Iterable[float]) -> Vec3:
    x, y, z = values
    return float(x), float(y), float(z)


@dataclass
class _Hit:
    point: Vector
    smooth_normal: Vector  # world, unit
    face_normal: Vector  # world, unit, the front side
    material: bpy.types.Material | None


def _barycentric(p: Vector, a: Vector, b: Vector, c: Vector) -> tuple[float, float, float]:
    """Weights of a, b, c for the point p of their triangle (Ericson, Real-Time Collision
    Detection §3.4)."""
    v0, v1, v2 = b - a, c - a, p - a
    d00, d01, d11 = v0.dot(v0), v0.dot(v1), v1.dot(v1)
    d20, d21 = v2.dot(v0), v2.dot(v1)
    denominator = d00 * d11 - d01 * d01
    if denominator == 0.0:  # a zero-area triangle: its first corner
        return 1.0, 0.0, 0.0
    v = (d11 * d20 - d01 * d21) / denominator
    w = (d00 * d21 - d01 * d20) / denominator
    return 1.0 - v - w, v, w


def _instanced(obj: bpy.types.Object, depsgraph: bpy.types.Depsgraph) -> bool:
    """Whether Cycles renders the object's mesh as an instance (it moves a geometry only
    one object renders to world space): the object is drawn more than once (itself and
    collection instances, which share its evaluated mesh, modifiers and all), or its data
    is shared and no modifier makes it the object's own."""
    if obj.data.users > 1 and not any(m.show_render for m in obj.modifiers):
        return True
    if obj.as_pointer() not in look.instanced_objects(depsgraph.scene.original):
        return False  # the walk below costs 0.5 ms an object
    return len(drawn.draws([obj], depsgraph)[obj.as_pointer()]) > 1


def _nearest(depsgraph: bpy.types.Depsgraph, obj: bpy.types.Object, location: Vector) -> _Hit:
    evaluated = obj.evaluated_get(depsgraph)
    if not evaluated.is_evaluated:
        raise InspectionError(f"'{obj.name}' is {drawn.NOT_EVALUATED}: enable it "
                              "there to inspect it")
    mesh = evaluated.to_mesh()
    try:
        mesh.calc_loop_triangles()
        if not mesh.loop_triangles:
            raise InspectionError(f"'{obj.name}' has no faces to inspect")
        matrix = evaluated.matrix_world.copy()
        normal_matrix: Matrix = matrix.to_3x3().inverted_safe().transposed()
        world = [matrix @ v.co for v in mesh.vertices]
        tree = BVHTree.FromPolygons(world, [tuple(t.vertices) for t in mesh.loop_triangles],
                                    all_triangles=True)
        point, _, index, distance = tree.find_nearest(location)
        if point is None:
            raise InspectionError(f"'{obj.name}' has no surface near the location")
        low = Vector(tuple(min(v[i] for v in world) for i in range(3)))
        high = Vector(tuple(max(v[i] for v in world) for i in range(3)))
        limit = FAR_FRACTION * (high - low).length
        if distance > limit:
            raise InspectionError(
                f"the location is {distance:.4g} from '{obj.name}' (more than "
                f"{FAR_FRACTION:g} of its size, {limit:.4g}): put the 3D cursor on its surface")
        triangle = mesh.loop_triangles[index]
        weights = _barycentric(point, *(world[i] for i in triangle.vertices))
        corners = [mesh.corner_normals[loop].vector for loop in triangle.loops]
        # Cycles' smooth normal (split normals and flat faces included): a mesh only this
        # object uses is moved to world space for rendering, each corner normal carried by
        # the normal matrix and normalized, then interpolated; an instanced mesh (shared
        # data) is interpolated in object space and then transformed. The two differ under
        # non-uniform scale (measured: 6e-4).
        if _instanced(obj, depsgraph):
            smooth = normal_matrix @ sum((n * w for n, w in zip(corners, weights,
                                                                strict=True)), Vector())
        else:
            smooth = sum(((normal_matrix @ n).normalized() * w
                          for n, w in zip(corners, weights, strict=True)), Vector())
        slots = evaluated.material_slots
        slot = slots[triangle.material_index] if triangle.material_index < len(slots) else None
        material = slot.material.original if slot is not None and slot.material else None
        return _Hit(point.copy(), smooth.normalized(),
                    (normal_matrix @ triangle.normal).normalized(), material)
    finally:
        evaluated.to_mesh_clear()


def _culled(planned: look.LookPlan, material: bpy.types.Material) -> dict[int, float]:
    """The lights the look left out of ``material``'s tree, with their contribution bounds."""
    found = next((m for m in planned.materials if m.reading.material == material), None)
    if found is None or not found.dropped:
        return {}
    users = [o.reading.object for o in planned.objects
             if found.reading.name_full in o.reading.slots]
    box = scene_reading.world_box(users)
    if box is None:
        return {}
    indices = sorted(found.dropped)
    reading = planned.reading
    bounds = culling.contribution_bounds([reading.light_facts[i] for i in indices],
                                         reading.materials[found.reading.name_full],
                                         reading.features, box)
    return dict(zip(indices, bounds, strict=True))


def unavailable(scene: bpy.types.Scene | None, obj: bpy.types.Object | None) -> str | None:
    """Why nothing can be inspected whatever the location (no active mesh, no camera), or
    None."""
    if scene is None:
        return "No scene"
    if obj is None:
        return "No active object: make the mesh to inspect active"
    if obj.type != "MESH":
        return f"'{obj.name}' is a {obj.type.lower()} object, not a mesh"
    if scene.camera is None:
        return "The scene has no camera: the inspector takes the view from the scene camera"
    return None


def inspect(context: bpy.types.Context, obj: bpy.types.Object | None,
            location) -> Inspection:
    """The equation at the point of ``obj``'s evaluated surface nearest ``location``."""
    scene = context.scene
    reason = unavailable(scene, obj)
    if reason is not None:
        raise InspectionError(reason)
    assert obj is not None  # unavailable() says why otherwise
    camera = scene.camera
    hit = _nearest(context.evaluated_depsgraph_get(), obj, Vector(location))
    material = hit.material
    if material is None:
        raise InspectionError(f"'{obj.name}' has no material at that point")
    if not ownership.is_applied(material):
        raise InspectionError(f"material '{material.name}' does not carry the GL look: "
                              "apply it first")
    if obj.as_pointer() not in {o.as_pointer() for o in look.applied_objects(scene)[1]}:
        raise InspectionError(f"'{obj.name}' does not have the GL look (it renders its own "
                              "shader): apply it to the object first")

    settings = scene.gl_lighting
    planned = look.plan_of_update(scene)
    reading = planned.reading
    eye = Vector(camera.matrix_world.translation)
    view_axis = Vector(camera.matrix_world.col[2][:3]).normalized()
    orthographic = camera.type == "CAMERA" and camera.data.type == "ORTHO"
    # Which side the camera sees (Cycles' Backfacing): the front normal against the ray.
    toward_eye = view_axis if orthographic else eye - hit.point
    backfacing = hit.face_normal.dot(toward_eye) < 0.0
    normal = -hit.smooth_normal if settings.two_sided and backfacing else hit.smooth_normal
    view = (eye - hit.point).normalized() if settings.local_viewer else view_axis

    material_values = scene_values.material_values(material)
    global_ambient = storage.get_value(scene, _SCENE["global_ambient"])
    full = scene_reader.FULL_MATERIAL
    features = replace(reading.features, global_ambient=True, clamp=False)
    culled = _culled(planned, material)
    position = np.array([hit.point], dtype=np.float32)
    normals = np.array([normal], dtype=np.float32)

    lights, kept = [], []
    for i, source in enumerate(reading.sources):
        full_light = scene_reader.full_light_features(source.features.type)
        light = numpy_shading.Light(full_light, scene_values.light_values(
            source, full_light.fields(), context.view_layer))
        parts = numpy_shading.light_parts(position, normals, light, full, material_values,
                                          features, eye=tuple(eye),
                                          view_axis=tuple(view_axis))
        if i not in culled:
            kept.append(light)
        distance = parts.get("distance")
        lights.append(LightInspection(
            name=source.name, type=source.features.type,
            distance=None if distance is None else float(distance[0]),
            att=float(parts["attenuation"][0]), spot=float(parts["spot"][0]),
            n_dot_l=float(parts["n_dot_l"][0]), cosine=float(parts["cosine"][0]),
            ambient=_floats(parts["ambient"][0]), diffuse=_floats(parts["diffuse"][0]),
            specular=_floats(parts["specular"][0]),
            culled=i in culled, bound=culled.get(i)))

    total = numpy_shading.shade(position, normals, kept, full, material_values, features,
                                global_ambient=global_ambient, eye=tuple(eye),
                                view_axis=tuple(view_axis))[0]
    color = np.clip(total, 0.0, 1.0) if settings.clamp else total
    a_m = np.asarray(material_values["ambient"], dtype=np.float32)
    return Inspection(
        object=obj.name, material=material.name, point=_floats(hit.point),
        normal=_floats(normal), view=_floats(view),
        emission=_floats(np.asarray(material_values["emission"], dtype=np.float32)),
        global_ambient=_floats(a_m * np.asarray(global_ambient, dtype=np.float32)),
        lights=lights, total=_floats(total), color=_floats(color))


def store(scene: bpy.types.Scene, inspection: Inspection) -> None:
    scene[ownership.INSPECTION_KEY] = inspection.to_json()


def last(scene: bpy.types.Scene) -> Inspection | None:
    """The scene's stored inspection, or None (none yet, or not readable)."""
    text = scene.get(ownership.INSPECTION_KEY)
    if not isinstance(text, str):
        return None
    try:
        return Inspection.from_json(text)
    except (ValueError, TypeError, KeyError):
        return None
