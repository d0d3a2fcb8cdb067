"""Small helpers the sample scenes share: camera, GL lights, GL materials, meshes, world.

Everything here goes through the add-on's public scripting API (``X.gl_lighting``) and
plain ``bpy``; nothing reaches into the add-on's modules.  The GL values are set before
``bpy.ops.gl_lighting.apply()``, which :func:`apply_gl_look` calls last.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

import bmesh
import bpy
from mathutils import Vector

RGB = tuple[float, float, float]
Vec3 = tuple[float, float, float]

BLENDER_5 = bpy.app.version >= (5, 0, 0)


# --- data-blocks -----------------------------------------------------------------------------

def link(scene: bpy.types.Scene, obj: bpy.types.Object) -> bpy.types.Object:
    scene.collection.objects.link(obj)
    return obj


def look_at(obj: bpy.types.Object, target: Vec3, up_axis: str = "Y") -> None:
    """Point the object's -Z axis (cameras, spots, suns) at ``target``."""
    direction = Vector(target) - obj.location
    obj.rotation_euler = direction.to_track_quat("-Z", up_axis).to_euler()


def camera(scene: bpy.types.Scene, location: Vec3, target: Vec3, *, lens: float = 50.0,
           ortho_scale: float | None = None, name: str = "Camera") -> bpy.types.Object:
    """A perspective camera (or orthographic with ``ortho_scale``) made the scene camera."""
    data = bpy.data.cameras.new(name)
    if ortho_scale is not None:
        data.type = "ORTHO"
        data.ortho_scale = ortho_scale
    else:
        data.lens = lens
    data.clip_start, data.clip_end = 0.05, 500.0
    obj = link(scene, bpy.data.objects.new(name, data))
    obj.location = location
    look_at(obj, target)
    scene.camera = obj
    return obj


def fit_ortho_scale(scene: bpy.types.Scene, width: float, height: float) -> float:
    """The orthographic scale that shows a width × height rectangle whole at the scene's
    render aspect (Blender's automatic sensor fit puts the scale on the longer side)."""
    render = scene.render
    aspect = (render.resolution_x * render.pixel_aspect_x) / \
        (render.resolution_y * render.pixel_aspect_y)
    return max(width, height * aspect) if aspect >= 1.0 else max(height, width / aspect)


def gl_light(scene: bpy.types.Scene, name: str, kind: str, location: Vec3, *,
             target: Vec3 | None = None, ambient: RGB = (0.0, 0.0, 0.0),
             diffuse: RGB = (1.0, 1.0, 1.0), specular: RGB = (1.0, 1.0, 1.0),
             attenuation: Vec3 = (1.0, 0.0, 0.0), spot_cutoff: float = 45.0,
             spot_exponent: float = 0.0) -> bpy.types.Object:
    """A CLASSIC-mode GL light: ``kind`` is POINT, SPOT or SUN (directional: it shines from
    its object's +Z axis, so ``target`` aims it like a spot).  ``spot_cutoff`` is GL's
    half-angle in degrees (the Blender spot size is twice that)."""
    data = bpy.data.lights.new(name, kind)
    if kind == "SPOT":
        data.spot_size = math.radians(2.0 * spot_cutoff)
        data.spot_blend = 0.0
        data.show_cone = True
    if hasattr(data, "shadow_soft_size"):
        data.shadow_soft_size = 0.0
    gl = data.gl_lighting
    gl.mode = "CLASSIC"
    gl.ambient, gl.diffuse, gl.specular = ambient, diffuse, specular
    if kind != "SUN":
        (gl.constant_attenuation, gl.linear_attenuation,
         gl.quadratic_attenuation) = attenuation
    if kind == "SPOT":
        gl.spot_exponent = spot_exponent
    obj = link(scene, bpy.data.objects.new(name, data))
    obj.location = location
    if target is not None:
        look_at(obj, target)
    obj.visible_camera = False  # the GL look is all emission: keep light shapes unseen
    return obj


def gl_material(name: str, *, ambient: RGB = (0.2, 0.2, 0.2), diffuse: RGB = (0.8, 0.8, 0.8),
                specular: RGB = (0.0, 0.0, 0.0), shininess: float = 0.0,
                emission: RGB = (0.0, 0.0, 0.0)) -> bpy.types.Material:
    """A material carrying GL values (defaults: GL's)."""
    material = bpy.data.materials.new(name)
    if not BLENDER_5:
        material.use_nodes = True  # 5.0 always uses nodes and deprecates the switch
    # the viewport colour follows the GL diffuse so the solid view is a fair preview
    material.diffuse_color = (*diffuse, 1.0)
    gl = material.gl_lighting
    gl.emission, gl.ambient, gl.diffuse, gl.specular = emission, ambient, diffuse, specular
    gl.shininess = shininess
    return material


def mesh_object(scene: bpy.types.Scene, name: str, mesh: bpy.types.Mesh,
                material: bpy.types.Material | None = None, *,
                location: Vec3 = (0.0, 0.0, 0.0), smooth: bool = True) -> bpy.types.Object:
    if material is not None:
        mesh.materials.append(material)
    if smooth:
        mesh.shade_smooth()
    else:
        mesh.shade_flat()
    obj = link(scene, bpy.data.objects.new(name, mesh))
    obj.location = location
    return obj


def _to_mesh(bm: bmesh.types.BMesh, name: str) -> bpy.types.Mesh:
    mesh = bpy.data.meshes.new(name)
    bm.to_mesh(mesh)
    bm.free()
    return mesh


def uv_sphere_mesh(name: str, radius: float = 1.0, segments: int = 48,
                   rings: int = 24) -> bpy.types.Mesh:
    bm = bmesh.new()
    bmesh.ops.create_uvsphere(bm, u_segments=segments, v_segments=rings, radius=radius)
    return _to_mesh(bm, name)


def grid_mesh(name: str, size_x: float, size_y: float, cuts_x: int,
              cuts_y: int) -> bpy.types.Mesh:
    """A flat rectangle in the XY plane, centred, normal +Z, cuts_x × cuts_y quads."""
    verts = [((i / cuts_x - 0.5) * size_x, (j / cuts_y - 0.5) * size_y, 0.0)
             for j in range(cuts_y + 1) for i in range(cuts_x + 1)]
    row = cuts_x + 1
    faces = [(j * row + i, j * row + i + 1, (j + 1) * row + i + 1, (j + 1) * row + i)
             for j in range(cuts_y) for i in range(cuts_x)]
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(verts, [], faces)
    mesh.update()
    return mesh


def mesh_from_quads(name: str, verts: Sequence[Vec3], quads: Iterable[Sequence[int]],
                    weld_groups: Iterable[Sequence[int]] = (),
                    weld_distance: float = 1e-5) -> bpy.types.Mesh:
    """A mesh from vertices and quads, with coincident vertices merged within each group
    of vertex indices (so that seams between patches are shared and shade smoothly)."""
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(list(verts), [], [tuple(q) for q in quads])
    bm = bmesh.new()
    bm.from_mesh(mesh)
    bm.verts.ensure_lookup_table()
    groups = [[bm.verts[i] for i in group] for group in weld_groups]  # before any merge
    for group in groups:
        bmesh.ops.remove_doubles(bm, verts=group, dist=weld_distance)
    # quads with a collapsed edge (at the poles of the lid and the bottom) are now triangles
    # or zero-area faces; drop the zero-area ones so they do not disturb smooth normals
    bmesh.ops.dissolve_degenerate(bm, dist=weld_distance, edges=bm.edges[:])
    bm.to_mesh(mesh)
    bm.free()
    mesh.update()
    return mesh


# --- scene --------------------------------------------------------------------------------

def dark_world(scene: bpy.types.Scene, color: RGB = (0.012, 0.012, 0.016)) -> None:
    """A plain dark background (the camera sees it; with no bounces it lights nothing)."""
    world = bpy.data.worlds.new("GL Background")
    world.color = color
    if BLENDER_5:
        tree = world.node_tree
        background = tree.nodes.get("Background") if tree is not None else None
        if background is not None:
            background.inputs["Color"].default_value = (*color, 1.0)
            background.inputs["Strength"].default_value = 1.0
    else:
        world.use_nodes = False
    scene.world = world


def apply_gl_look(scene: bpy.types.Scene) -> None:
    """``bpy.ops.gl_lighting.apply()`` on ``scene``; raises if the add-on refuses."""
    if scene == bpy.context.scene:
        result = bpy.ops.gl_lighting.apply()
    else:
        with bpy.context.temp_override(scene=scene):
            result = bpy.ops.gl_lighting.apply()
    if result != {"FINISHED"}:
        raise RuntimeError(f"bpy.ops.gl_lighting.apply() returned {result} on scene "
                           f"'{scene.name}'")
