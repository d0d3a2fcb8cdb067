"""Computing a bake: the evaluated meshes read in world space, lit by the numpy evaluator
at face corners (Gouraud and Phong: the corner's vertex and normal), faces (Flat: the mean of
the face's corners and the face normal, as geometry_model.py stores) or texel centres of the
active UV map (the per-pixel look), and finished for storing: clamped to glTF's 0..1,
sRGB-decoded for DISPLAY. Nothing here writes Blender data."""

from __future__ import annotations

from dataclasses import dataclass

import bpy
import numpy as np
from mathutils import Matrix

from ...node_groups.equation import bake_math, model, numpy_shading
from ..core import drawn, scene_reader, scene_values


@dataclass
class Lighting:
    """The scene's lights and view at this frame, as the numpy evaluator takes them."""

    features: model.SceneFeatures
    lights: list[numpy_shading.Light]
    view: scene_values.View
    global_ambient: np.ndarray
    prune: bool

    @classmethod
    def read(cls, scene: bpy.types.Scene) -> Lighting:
        reading = scene_reader.read_lights(scene)
        view_layer = bpy.context.view_layer  # the bake's scene is the active one
        return cls(reading.features,
                   [scene_values.light(s, view_layer) for s in reading.sources],
                   scene_values.view(scene), scene_values.global_ambient(scene),
                   scene.gl_lighting.prune)

    def shade(self, obj: bpy.types.Object, slot: np.ndarray, positions: np.ndarray,
              normals: np.ndarray) -> np.ndarray:
        """Colours (N, 3) of points lit with their slot's material (``slot``: (N,))."""
        out = np.zeros(positions.shape, dtype=np.float32)
        materials = [s.material for s in obj.material_slots] or [None]
        slot = np.clip(slot, 0, len(materials) - 1)
        for k, material in enumerate(materials):
            chosen = slot == k
            if not chosen.any():
                continue
            every = bool(chosen.all())  # one material: no copies of the points
            features, values = scene_values.material(material, self.prune)
            colors = numpy_shading.shade(
                positions if every else positions[chosen],
                normals if every else normals[chosen], self.lights, features, values,
                self.features, global_ambient=self.global_ambient, eye=self.view.eye,
                view_axis=self.view.axis)
            if every:
                return colors
            out[chosen] = colors
        return out


@dataclass
class Geometry:
    """An evaluated mesh in world space, per corner (float32, as the renderer and the
    Geometry Nodes transform it)."""

    positions: np.ndarray  # (C, 3) the corner's vertex
    normals: np.ndarray  # (C, 3) the corner's normal (split and custom normals included)
    face_start: np.ndarray  # (F,)
    face_size: np.ndarray  # (F,)
    face_slot: np.ndarray  # (F,)
    mesh: bpy.types.Mesh
    normal_matrix: np.ndarray  # row vectors: n · M⁻¹ = (M⁻ᵀ n)ᵀ

    @classmethod
    def read(cls, mesh: bpy.types.Mesh, matrix_world: Matrix) -> Geometry:
        matrix = np.array(matrix_world, dtype=np.float32)
        linear = matrix[:3, :3]
        try:
            normal_matrix = np.linalg.inv(linear.astype(np.float64)).astype(np.float32)
        except np.linalg.LinAlgError:  # scale 0: no normal, unlit (GL_NORMALIZE of 0)
            normal_matrix = np.zeros((3, 3), dtype=np.float32)
        vertices = _get(mesh.vertices, "co", 3, np.float32) @ linear.T + matrix[:3, 3]
        return cls(
            positions=vertices[_get(mesh.loops, "vertex_index", 1, np.int32)],
            normals=_get(mesh.corner_normals, "vector", 3, np.float32) @ normal_matrix,
            face_start=_get(mesh.polygons, "loop_start", 1, np.int32),
            face_size=_get(mesh.polygons, "loop_total", 1, np.int32),
            face_slot=_get(mesh.polygons, "material_index", 1, np.int32),
            mesh=mesh, normal_matrix=normal_matrix)

    def corner_slot(self) -> np.ndarray:
        return np.repeat(self.face_slot, self.face_size)

    def face_centres(self) -> np.ndarray:
        sums = np.add.reduceat(self.positions, self.face_start, axis=0) if len(
            self.face_start) else np.zeros((0, 3), dtype=np.float32)
        return sums / self.face_size[:, None]

    def face_normals(self) -> np.ndarray:
        return _get(self.mesh.polygon_normals, "vector", 3, np.float32) @ self.normal_matrix


def _get(collection, name: str, width: int, dtype) -> np.ndarray:
    """A property of every item of a collection, as a (count, width) array."""
    values = np.empty(len(collection) * width, dtype=dtype)
    collection.foreach_get(name, values)
    return values.reshape(-1, width) if width > 1 else values


@dataclass
class Result:
    obj: bpy.types.Object
    front: np.ndarray  # RGBA: (C, 4) corners or (H, W, 4) texels
    back: np.ndarray | None = None
    uv_map: str = ""
    image: bpy.types.Image | None = None


def _finish(colors: np.ndarray, color_space: str, clamp: bool) -> tuple[np.ndarray, bool]:
    """RGBA for storing: clamped to glTF's 0..1 (True if that changed a value; with GL's
    clamp on, nothing is out of range), sRGB-decoded for DISPLAY."""
    clamped = np.clip(colors, 0.0, 1.0)
    changed = not clamp and bool(np.any(clamped != colors))
    if color_space == "DISPLAY":
        clamped = bake_math.srgb_decode(clamped)
    alpha = np.ones((*clamped.shape[:-1], 1), dtype=np.float32)
    return np.concatenate([clamped.astype(np.float32), alpha], axis=-1), changed


def _corner_colors(lighting: Lighting, obj: bpy.types.Object, geometry: Geometry,
                   shading: str, two_sided: bool) -> list[np.ndarray]:
    sides = [1.0, -1.0] if two_sided else [1.0]  # back: lit with the reversed normal
    if shading == "FLAT":
        centres = geometry.face_centres()
        return [np.repeat(lighting.shade(obj, geometry.face_slot, centres,
                                         sign * geometry.face_normals()),
                          geometry.face_size, axis=0) for sign in sides]
    slot = geometry.corner_slot()
    return [lighting.shade(obj, slot, geometry.positions, sign * geometry.normals)
            for sign in sides]


def _texel_colors(lighting: Lighting, obj: bpy.types.Object, mesh: bpy.types.Mesh,
                  geometry: Geometry, uv_map: str, size: int) -> np.ndarray:
    uv = _get(mesh.uv_layers[uv_map].uv, "vector", 2, np.float32)
    mesh.calc_loop_triangles()
    triangles = _get(mesh.loop_triangles, "loops", 3, np.int32)
    slots = _get(mesh.loop_triangles, "material_index", 1, np.int32)
    texels = bake_math.rasterize(uv[triangles], size, size)
    positions = bake_math.interpolate(geometry.positions, triangles, texels)
    normals = bake_math.interpolate(geometry.normals, triangles, texels)
    image = np.zeros((size * size, 3), dtype=np.float64)
    image[texels.index] = lighting.shade(obj, slots[texels.triangle], positions, normals)
    covered = np.zeros(size * size, dtype=bool)
    covered[texels.index] = True
    return bake_math.pad(image.reshape(size, size, 3), covered.reshape(size, size))


def compute(obj: bpy.types.Object, matrix_world: Matrix, depsgraph, lighting: Lighting,
            shading: str, target: str, color_space: str, image_size: int,
            skipped: list[str]) -> tuple[Result | None, bool]:
    """One object's colours, lit where ``matrix_world`` draws it, ready to store, or None
    (skipped, with the reason in ``skipped``); and whether clamping to 0..1 changed
    them."""
    evaluated = obj.evaluated_get(depsgraph)
    if not evaluated.is_evaluated:  # its own data: no modifiers, no shape keys
        skipped.append(f"'{obj.name}' is {drawn.NOT_EVALUATED}: enable it there to bake it")
        return None, False
    mesh = evaluated.data
    if target == "COLOR_ATTRIBUTE" and (len(mesh.loops), len(mesh.polygons)) != (
            len(obj.data.loops), len(obj.data.polygons)):
        skipped.append(
            f"'{obj.name}': its modifiers change the topology ({len(obj.data.loops)} → "
            f"{len(mesh.loops)} corners), so the colours have no place in its own mesh; "
            "apply the modifiers or bake to an image")
        return None, False
    uv_map = obj.data.uv_layers.active.name if target == "IMAGE" else ""
    if uv_map and uv_map not in mesh.uv_layers:
        skipped.append(f"'{obj.name}': its modifiers remove the UV map '{uv_map}'")
        return None, False
    geometry = Geometry.read(mesh, matrix_world)
    if target == "IMAGE":
        sides = [_texel_colors(lighting, obj, mesh, geometry, uv_map, image_size)]
    else:
        sides = _corner_colors(lighting, obj, geometry, shading, lighting.features.two_sided)
    finished = [_finish(colors, color_space, lighting.features.clamp) for colors in sides]
    return (Result(obj, finished[0][0], finished[1][0] if len(finished) > 1 else None,
                    uv_map), any(changed for _, changed in finished))
