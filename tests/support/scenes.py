"""Small test scenes for the pixel tests, and their float64 GL reference.

A :class:`GLScene` builds a Blender scene (camera, smooth UV spheres, open bowls, planes,
lights) through the add-on's scripting API and *records every GL value it sets*, so the
reference (``gl_reference.shade``) is fed from what the test asked for, never from the
add-on's node trees or properties. Geometry the reference needs per light (position, +Z
axis) comes from the light objects' ``matrix_world``; per pixel (position, normal) from the
exact render's Position and Normal passes (``exact_render``).

Which object a covered pixel belongs to is decided from its position (each part knows its
own surface in local coordinates), and whether it is back-facing from the sign of the
Normal pass (which Cycles flips toward the viewer) against the part's analytic outward
normal, so a test can mix front- and back-facing surfaces freely.
"""

from __future__ import annotations

import math
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import bmesh
import bpy
import exact_render
import gl_reference as ref
import numpy as np
from mathutils import Euler, Matrix, Vector

# A pixel whose GL colour jumps (a cone edge, the f_i terminator of a highlight) within this
# distance of the float64 value is not compared: float32 and float64 may fall on either side.
EDGE_EPS = 1e-5
TOLERANCE = 1e-5
# Cycles' Position pass lies on the tessellated surface; a 64x32 sphere's chords are within
# r(1 - cos(pi/64)) ~ 0.0012 r of the true sphere.
_SPHERE_BAND = 0.01

# One folder for every render of the session (each render overwrites the last), removed at exit.
_RENDER_DIR = tempfile.TemporaryDirectory(prefix="gl-pixel-tests-")

_MATERIAL_KEYS = ("emission", "ambient", "diffuse", "specular", "shininess")
_LIGHT_GL_KEYS = {  # reference key -> light.gl_lighting attribute
    "ambient": "ambient", "diffuse": "diffuse", "specular": "specular",
    "constant": "constant_attenuation", "linear": "linear_attenuation",
    "quadratic": "quadratic_attenuation", "spot_exponent": "spot_exponent",
}
_SCENE_KEYS = ("global_ambient", "local_viewer", "two_sided", "specular_model", "clamp")


def _rgb(value: Any) -> tuple[float, float, float]:
    if isinstance(value, (int, float)):
        return (float(value),) * 3
    r, g, b = value
    return float(r), float(g), float(b)


def look_at(origin: Vector, target: Vector, roll_deg: float = 0.0) -> Euler:
    """Rotation that points an object's -Z from origin at target (camera/spot convention)."""
    direction = Vector(target) - Vector(origin)
    quat = direction.to_track_quat("-Z", "Y")
    if roll_deg:
        quat = quat @ Matrix.Rotation(math.radians(roll_deg), 4, "Z").to_quaternion()
    return quat.to_euler()


@dataclass
class Part:
    """A mesh object of the scene and how to recognise its pixels."""

    obj: bpy.types.Object
    material: str
    kind: str  # "sphere" (closed, or an open "bowl") or "plane"
    size: float  # sphere radius / plane half-size

    def _local(self, positions: np.ndarray) -> np.ndarray:
        inverse = np.array(self.obj.matrix_world.inverted(), dtype=np.float64)
        return positions @ inverse[:3, :3].T + inverse[:3, 3]

    def contains(self, positions: np.ndarray) -> np.ndarray:
        p = self._local(positions)
        if self.kind == "plane":
            return (np.abs(p[:, 2]) < 1e-4) & np.all(np.abs(p[:, :2]) <= self.size * 1.0001,
                                                     axis=1)
        r = np.linalg.norm(p, axis=1)
        return (r > self.size * (1 - _SPHERE_BAND)) & (r < self.size * (1 + 1e-4))

    def outward(self, positions: np.ndarray) -> np.ndarray:
        """The analytic front-face (outward) world normal at points of this part."""
        p = self._local(positions)
        local_n = np.broadcast_to([0.0, 0.0, 1.0], p.shape) if self.kind == "plane" else p
        normal_matrix = np.array(self.obj.matrix_world.to_3x3().inverted().transposed(),
                                 dtype=np.float64)
        return ref.normalize(local_n @ normal_matrix.T)


@dataclass
class LightRecord:
    obj: bpy.types.Object
    type: str
    values: dict[str, Any]  # reference keys set by the test (GL values or physical ones)
    spot_cutoff: float = 180.0  # degrees, GL half angle

    def reference(self) -> dict[str, Any]:
        matrix = self.obj.matrix_world
        return ref.light(self.type, position=tuple(matrix.translation),
                         axis=tuple(matrix.col[2][:3]), spot_cutoff=self.spot_cutoff,
                         **self.values)


@dataclass
class Compared:
    """A render next to its reference."""

    render: exact_render.Render
    expected: np.ndarray  # (H, W, 3) reference, NaN off the covered pixels
    compared: np.ndarray  # (H, W) bool: covered and not on a jump edge
    part_masks: dict[str, np.ndarray]  # object name -> (H, W) bool
    backfacing: np.ndarray  # (H, W) bool
    excluded: int  # covered pixels left out because they lie on a jump edge

    @property
    def error(self) -> np.ndarray:
        """Per-pixel max abs error over RGB on compared pixels (0 elsewhere)."""
        diff = np.abs(self.render.color - np.nan_to_num(self.expected))
        return np.where(self.compared, diff.max(axis=-1), 0.0)

    @property
    def max_error(self) -> float:
        return float(self.error.max())

    def assert_matches(self, tolerance: float = TOLERANCE, min_pixels: int = 200) -> None:
        covered = self.render.covered
        n_covered = int(covered.sum())
        assert n_covered > min_pixels, f"only {n_covered} pixels covered"
        assert self.excluded <= max(8, 0.02 * n_covered), (
            f"{self.excluded} of {n_covered} pixels lie on a jump edge: the scene is "
            "ill-conditioned")
        err = self.error
        bad = err > tolerance
        if bad.any():
            y, x = np.unravel_index(int(np.argmax(err)), err.shape)
            raise AssertionError(
                f"{int(bad.sum())} of {int(self.compared.sum())} pixels differ by more than "
                f"{tolerance:g}; max {err.max():.3g} at (row {y}, col {x}): rendered "
                f"{self.render.color[y, x].tolist()}, expected {self.expected[y, x].tolist()}, "
                f"position {self.render.position[y, x].tolist()}, "
                f"backfacing {bool(self.backfacing[y, x])}")


class GLScene:
    """The current (empty) Blender scene, or ``scene``, set up for exact renders, with
    recorded GL values."""

    def __init__(self, width: int = 80, height: int = 60,
                 scene: bpy.types.Scene | None = None) -> None:
        self.scene = scene or bpy.context.scene
        exact_render.set_up_exact_cycles(self.scene, width, height)
        self.settings: dict[str, Any] = {}
        self.materials: dict[str, dict[str, Any]] = {}
        self.parts: list[Part] = []
        self.lights: list[LightRecord] = []

    # --- settings -----------------------------------------------------------------------

    def set_scene(self, **values: Any) -> None:
        """Scene light-model values (``scene.gl_lighting``), recorded for the reference."""
        settings = self.scene.gl_lighting
        for key, value in values.items():
            if key not in _SCENE_KEYS:
                raise KeyError(key)
            if key == "global_ambient":
                value = _rgb(value)
            setattr(settings, key, value)
            self.settings[key] = value

    def camera(self, location, target=(0.0, 0.0, 0.0), lens: float = 50.0,
               roll_deg: float = 0.0, ortho_scale: float | None = None,
               name: str = "Camera") -> bpy.types.Object:
        """A perspective camera (or orthographic with ``ortho_scale``) at ``location`` looking
        at ``target``, made the scene camera."""
        data = bpy.data.cameras.new(name)
        data.lens = lens
        if ortho_scale is not None:
            data.type = "ORTHO"
            data.ortho_scale = ortho_scale
        obj = bpy.data.objects.new(name, data)
        self.scene.collection.objects.link(obj)
        obj.location = location
        obj.rotation_euler = look_at(Vector(location), Vector(target), roll_deg)
        self.scene.camera = obj
        return obj

    def material(self, name: str, **values: Any) -> bpy.types.Material:
        material = bpy.data.materials.new(name)
        if bpy.app.version < (5, 0, 0):
            material.use_nodes = True
        self.set_material(material, **values)
        return material

    def set_material(self, material: bpy.types.Material, **values: Any) -> None:
        record = self.materials.setdefault(material.name, {})
        for key, value in values.items():
            if key not in _MATERIAL_KEYS:
                raise KeyError(key)
            value = float(value) if key == "shininess" else _rgb(value)
            setattr(material.gl_lighting, key, value)
            record[key] = value

    # --- geometry -----------------------------------------------------------------------

    def _mesh_object(self, name: str, bm: bmesh.types.BMesh, material: bpy.types.Material,
                     location, rotation_deg, scale) -> bpy.types.Object:
        mesh = bpy.data.meshes.new(name)
        bm.to_mesh(mesh)
        bm.free()
        for polygon in mesh.polygons:
            polygon.use_smooth = True
        mesh.materials.append(material)
        obj = bpy.data.objects.new(name, mesh)
        self.scene.collection.objects.link(obj)
        obj.location = location
        obj.rotation_euler = [math.radians(a) for a in rotation_deg]
        obj.scale = scale
        return obj

    def sphere(self, name: str, material: bpy.types.Material, location=(0.0, 0.0, 0.0),
               radius: float = 1.0, rotation_deg=(0.0, 0.0, 0.0), scale=(1.0, 1.0, 1.0),
               bowl: bool = False, segments: int = 64, rings: int = 32) -> Part:
        """A smooth UV sphere; ``bowl``: only its lower (local -Z) half, open at the top, so
        that seen from above the camera sees its inside, all back faces."""
        bm = bmesh.new()
        bmesh.ops.create_uvsphere(bm, u_segments=segments, v_segments=rings, radius=radius)
        if bowl:
            bmesh.ops.delete(bm, geom=[v for v in bm.verts if v.co.z > 1e-6], context="VERTS")
        obj = self._mesh_object(name, bm, material, location, rotation_deg, scale)
        part = Part(obj, material.name, "sphere", radius)
        self.parts.append(part)
        return part

    def plane(self, name: str, material: bpy.types.Material, location=(0.0, 0.0, 0.0),
              size: float = 1.0, rotation_deg=(0.0, 0.0, 0.0), scale=(1.0, 1.0, 1.0),
              cuts: int = 8) -> Part:
        """A square of half-size ``size`` in its local XY plane, front face toward local +Z."""
        bm = bmesh.new()
        bmesh.ops.create_grid(bm, x_segments=cuts, y_segments=cuts, size=size)
        obj = self._mesh_object(name, bm, material, location, rotation_deg, scale)
        part = Part(obj, material.name, "plane", size)
        self.parts.append(part)
        return part

    # --- lights -------------------------------------------------------------------------

    def light(self, type: str, location=(0.0, 0.0, 0.0), *, target=None, toward=None,
              cutoff_deg: float | None = None, name: str | None = None,
              scale=(1.0, 1.0, 1.0), **values: Any) -> LightRecord:
        """A CLASSIC light with GL values ``values`` (reference keys: ambient, diffuse,
        specular, constant, linear, quadratic, spot_exponent).

        A SPOT shines from ``location`` at ``target`` with GL cutoff ``cutoff_deg`` (the half
        angle); a SUN's light comes from the direction ``toward`` (its +Z axis)."""
        obj = self._light_object(type, location, target, toward, cutoff_deg, name, scale)
        settings = obj.data.gl_lighting
        settings.mode = "CLASSIC"
        recorded = {}
        for key, value in values.items():
            attribute = _LIGHT_GL_KEYS[key]
            value = _rgb(value) if key in ("ambient", "diffuse", "specular") else float(value)
            setattr(settings, attribute, value)
            recorded[key] = value
        record = LightRecord(obj, type, recorded,
                             cutoff_deg if type == "SPOT" else 180.0)
        self.lights.append(record)
        return record

    def light_instance(self, record: LightRecord, location, *, target=None, toward=None,
                       name: str | None = None) -> LightRecord:
        """Another light object using the same Light data as ``record`` (same GL values)."""
        name = name or f"{record.obj.name}.instance"
        obj = bpy.data.objects.new(name, record.obj.data)
        self.scene.collection.objects.link(obj)
        obj.location = location
        if hasattr(obj, "visible_camera"):
            obj.visible_camera = False
        if record.type == "SPOT":
            obj.rotation_euler = look_at(Vector(location), Vector(target))
        elif record.type == "SUN":
            obj.rotation_euler = Vector(toward).to_track_quat("Z", "Y").to_euler()
        copy = LightRecord(obj, record.type, record.values, record.spot_cutoff)
        self.lights.append(copy)
        return copy

    def physical_light(self, type: str, location=(0.0, 0.0, 0.0), *, color, power: float,
                       target=None, toward=None, cutoff_deg: float | None = None,
                       name: str | None = None) -> LightRecord:
        """A PHYSICAL point or spot light of Blender colour ``color`` and power ``power`` (W):
        GL diffuse = specular = colour * power / (4 pi^2), attenuation (0, 0, 1), no ambient,
        spot exponent 0."""
        if type == "SUN":
            raise ValueError("physical suns are not modelled here")
        obj = self._light_object(type, location, target, toward, cutoff_deg, name,
                                 (1.0, 1.0, 1.0))
        record = LightRecord(obj, type, {}, cutoff_deg if type == "SPOT" else 180.0)
        self.set_physical(record, color, power)
        self.lights.append(record)
        return record

    @staticmethod
    def set_physical(record: LightRecord, color, power: float) -> None:
        """Make a light PHYSICAL with this Blender colour and power, and record its GL
        equivalent."""
        data = record.obj.data
        data.color = _rgb(color)
        data.energy = power
        data.gl_lighting.mode = "PHYSICAL"
        gl_color = tuple(c * power / (4.0 * math.pi ** 2) for c in _rgb(color))
        record.values = {"ambient": 0.0, "diffuse": gl_color, "specular": gl_color,
                         "constant": 0.0, "linear": 0.0, "quadratic": 1.0,
                         "spot_exponent": 0.0}

    def _light_object(self, type, location, target, toward, cutoff_deg, name, scale):
        name = name or f"{type.title()}{len(self.lights)}"
        data = bpy.data.lights.new(name, type)
        if hasattr(data, "shadow_soft_size"):
            data.shadow_soft_size = 0.0
        obj = bpy.data.objects.new(name, data)
        self.scene.collection.objects.link(obj)
        obj.location = location
        obj.scale = scale
        if hasattr(obj, "visible_camera"):
            obj.visible_camera = False
        if type == "SPOT":
            if target is None or cutoff_deg is None:
                raise ValueError("a spot needs a target and a cutoff")
            data.spot_size = math.radians(2.0 * cutoff_deg)
            obj.rotation_euler = look_at(Vector(location), Vector(target))
        elif type == "SUN":
            if toward is None:
                raise ValueError("a sun needs the direction its light comes from")
            obj.rotation_euler = Vector(toward).to_track_quat("Z", "Y").to_euler()
        return obj

    # --- running ------------------------------------------------------------------------

    def apply(self) -> None:
        result = bpy.ops.gl_lighting.apply()
        assert result == {"FINISHED"}, result
        bpy.context.view_layer.update()

    def render(self) -> exact_render.Render:
        self.scene.view_layers[0].update()  # matrix_world of its objects, for the parts
        return exact_render.render(self.scene, Path(_RENDER_DIR.name) / "render.exr")

    def reference_dicts(self, **scene_overrides: Any):
        """(lights, {material name: material}, scene) reference dicts from the recorded
        values; ``scene_overrides`` change the scene dict (to show a setting matters)."""
        lights = [record.reference() for record in self.lights]
        materials = {name: ref.material(**values) for name, values in self.materials.items()}
        return lights, materials, ref.scene(**{**self.settings, **scene_overrides})

    def compare(self, render: exact_render.Render, lights: list[dict] | None = None,
                **scene_overrides: Any) -> Compared:
        """The reference at every covered pixel (from its Position and Normal passes);
        ``lights`` and ``scene_overrides`` replace recorded values (to show they matter)."""
        covered = render.covered
        h, w = covered.shape
        positions = render.position.reshape(-1, 3)
        normals = render.normal.reshape(-1, 3)
        flat_covered = covered.reshape(-1)
        recorded, materials, scene = self.reference_dicts(**scene_overrides)
        lights = recorded if lights is None else lights
        camera = self.scene.camera
        eye = np.array(camera.matrix_world.translation, dtype=np.float64)
        view_axis = np.array(camera.matrix_world.col[2][:3], dtype=np.float64)

        expected = np.full((h * w, 3), np.nan)
        compared = np.zeros(h * w, dtype=bool)
        backfacing = np.zeros(h * w, dtype=bool)
        owner = np.full(h * w, -1)
        part_masks = {}
        excluded = 0
        for index, part in enumerate(self.parts):
            mask = flat_covered & part.contains(positions)
            assert not (owner[mask] >= 0).any(), f"{part.obj.name} overlaps another part"
            owner[mask] = index
            part_masks[part.obj.name] = mask.reshape(h, w)
            if not mask.any():
                continue
            p, n_pass = positions[mask], normals[mask]
            outward = part.outward(p)
            back = np.sum(n_pass * outward, axis=1) < 0.0
            # Sanity: the Normal pass is the smooth normal, close to the analytic one.
            agreement = np.abs(np.sum(n_pass * outward, axis=1))
            assert agreement.min() > 0.99, f"{part.obj.name}: Normal pass off the surface"
            front = np.where(back[:, None], -n_pass, n_pass)
            material = materials[part.material]
            values = ref.shade(p, front, back, eye=eye, view_axis=view_axis, lights=lights,
                               material=material, scene=scene)
            edge = _jump_edges(p, front, back, lights, material, scene)
            expected[mask] = values
            backfacing[mask] = back
            sub = np.flatnonzero(mask)
            compared[sub[~edge]] = True
            excluded += int(edge.sum())
        unexplained = flat_covered & (owner < 0)
        assert not unexplained.any(), (
            f"{int(unexplained.sum())} covered pixels belong to no part, e.g. at "
            f"{positions[np.flatnonzero(unexplained)[0]].tolist()}")
        return Compared(render, expected.reshape(h, w, 3), compared.reshape(h, w),
                        part_masks, backfacing.reshape(h, w), excluded)

    def reference_image(self, render: exact_render.Render, lights: list[dict] | None = None,
                        **scene_overrides: Any) -> np.ndarray:
        """The reference (H, W, 3) on covered pixels (NaN elsewhere) with other lights or
        scene settings, to check that what a test is about changes the picture."""
        return self.compare(render, lights, **scene_overrides).expected


def _jump_edges(positions, normals, backfacing, lights, material, scene) -> np.ndarray:
    """Points within EDGE_EPS of a discontinuity of the GL colour: a spot's cone edge, or the
    f_i terminator (n . l = 0) of a light whose specular term is on."""
    n = ref.normalize(normals)
    if scene["two_sided"]:
        n = np.where(backfacing[:, None], -n, n)
    edge = np.zeros(len(positions), dtype=bool)
    specular_on = np.any(material["specular"] != 0.0)
    for lt in lights:
        if lt["type"] == "SUN":
            l_dir = np.broadcast_to(ref.normalize(lt["axis"]), positions.shape)
        else:
            l_dir = ref.normalize(lt["position"] - positions)
        if specular_on and np.any(lt["specular"] != 0.0):
            edge |= np.abs(np.sum(n * l_dir, axis=1)) < EDGE_EPS
        if lt["type"] == "SPOT" and lt["spot_cutoff"] != 180.0:
            c = np.sum(l_dir * ref.normalize(lt["axis"]), axis=1)
            edge |= np.abs(c - np.cos(np.radians(lt["spot_cutoff"]))) < EDGE_EPS
    return edge

