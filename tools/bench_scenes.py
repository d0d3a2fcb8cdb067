"""Scenes for ``tools/benchmark.py``, built headless from scratch with the sample scenes'
helpers (``sample_scenes/common.py``) and the add-on's public API.

Import only after ``sample_scenes.addon_loader.ensure_addon()``: this module imports
``bpy``, and the add-on loader must point Blender's user folder elsewhere first.

Every builder fills the *current, empty* scene (``reset()`` empties it) and leaves the GL
look unapplied unless it says otherwise, so that a benchmark can time ``apply`` itself or
give the objects another look (emission floor, Principled, Workbench) instead.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import bpy

from sample_scenes import common
from sample_scenes.material_table import MATERIALS

# The light mix of tools/benchmark_vertex.py, cycled for any number of lights.
KINDS = ("POINT", "POINT", "POINT", "SPOT", "SPOT", "SPOT", "SUN", "SUN")
WIDTH, HEIGHT = 480, 270
SPHERE_COLUMNS, SPHERE_ROWS, SPHERE_SPACING, SPHERE_RADIUS = 5, 3, 2.2, 0.9


def reset() -> bpy.types.Scene:
    """An empty file (also frees the previous benchmark's data and its GPU shaders)."""
    bpy.ops.wm.read_homefile(use_empty=True)
    return bpy.context.scene


def light_kinds(count: int, kinds: Sequence[str] = KINDS) -> list[str]:
    return [kinds[i % len(kinds)] for i in range(count)]


def _spiral(i: int, count: int, radius: float) -> tuple[float, float, float]:
    """Light positions spread evenly over a half-sphere in front of the spheres (the
    camera's side, -Y), deterministic for any count: a Fibonacci spiral."""
    golden = math.pi * (3.0 - math.sqrt(5.0))
    y = -(i + 0.5) / count  # -1 … 0: in front of the spheres' plane
    r = math.sqrt(max(0.0, 1.0 - y * y))
    angle = golden * i
    return (radius * r * math.cos(angle), radius * y - 2.0, radius * r * math.sin(angle))


def add_lights(scene: bpy.types.Scene, kinds: Sequence[str], *, attenuation: bool = True,
               specular: bool = True, prefix: str = "L") -> list[bpy.types.Object]:
    """GL lights over the spheres; spots aim at the origin (cutoff 45°, wide enough to
    reach every sphere, so that the add-on's culling of lights that add nothing keeps them
    all; exponent 8). The light colours fall as 1/√n so the image stays readable whatever
    the count (values do not change which nodes are built)."""
    count = len(kinds)
    level = min(1.0, 1.6 / math.sqrt(count))
    lights = []
    for i, kind in enumerate(kinds):
        tint = (level, level * (0.85 + 0.15 * (i % 2)), level * (0.8 + 0.2 * (i % 3 == 0)))
        lights.append(common.gl_light(
            scene, f"{prefix}{i:02d}", kind, _spiral(i, count, 7.0), target=(0.0, 0.0, 0.0),
            diffuse=tint, specular=tint if specular else (0.0, 0.0, 0.0),
            attenuation=(1.0, 0.05, 0.01) if attenuation else (1.0, 0.0, 0.0),
            spot_cutoff=45.0, spot_exponent=8.0))
    return lights


def spheres(scene: bpy.types.Scene, lights: int = 8, *, specular: bool = True,
            attenuation: bool = True, kinds: Sequence[str] = KINDS,
            segments: int = 48, rings: int = 24) -> None:
    """15 spheres (5 × 3) with Kilgard's first 15 classic materials (specular off: the
    same colours, specular black), perspective camera, ``lights`` GL lights, 480 × 270."""
    common.dark_world(scene)
    scene.render.resolution_x, scene.render.resolution_y = WIDTH, HEIGHT
    scene.render.resolution_percentage = 100
    scene.gl_lighting.global_ambient = (0.2, 0.2, 0.2)
    for index, entry in enumerate(MATERIALS[:SPHERE_COLUMNS * SPHERE_ROWS]):
        column, row = index % SPHERE_COLUMNS, index // SPHERE_COLUMNS
        location = ((column - (SPHERE_COLUMNS - 1) / 2) * SPHERE_SPACING, 0.0,
                    ((SPHERE_ROWS - 1) / 2 - row) * SPHERE_SPACING)
        material = common.gl_material(
            entry.name, ambient=entry.ambient, diffuse=entry.diffuse,
            specular=entry.specular if specular else (0.0, 0.0, 0.0),
            shininess=entry.shininess if specular else 0.0)
        mesh = common.uv_sphere_mesh(entry.name, SPHERE_RADIUS, segments, rings)
        common.mesh_object(scene, entry.name, mesh, material, location=location)
    common.camera(scene, (0.0, -14.0, 0.0), (0.0, 0.0, 0.0), lens=40.0)
    add_lights(scene, light_kinds(lights, kinds), attenuation=attenuation, specular=specular)


def single_sphere(scene: bpy.types.Scene, kinds: Sequence[str], *, specular: bool,
                  attenuation: bool, clamp: bool = True, two_sided: bool = False) -> None:
    """One sphere with one material under the given lights: the node-count probe."""
    scene.gl_lighting.clamp = clamp
    scene.gl_lighting.two_sided = two_sided
    material = common.gl_material("Probe", specular=(0.5, 0.5, 0.5) if specular else
                                  (0.0, 0.0, 0.0), shininess=32.0 if specular else 0.0)
    common.mesh_object(scene, "Probe", common.uv_sphere_mesh("Probe", 1.0, 16, 8), material)
    common.camera(scene, (0.0, -8.0, 0.0), (0.0, 0.0, 0.0))
    add_lights(scene, kinds, attenuation=attenuation, specular=specular)


def many_objects(scene: bpy.types.Scene, objects: int = 1000, materials: int = 100,
                 lights: int = 8) -> None:
    """``objects`` small spheres (each its own mesh) on a grid, sharing ``materials``
    materials (every other one specular), under ``lights`` GL lights."""
    common.dark_world(scene)
    mats = []
    for i in range(materials):
        entry = MATERIALS[i % len(MATERIALS)]
        specular = i % 2 == 0
        mats.append(common.gl_material(
            f"M{i:03d}", ambient=entry.ambient, diffuse=entry.diffuse,
            specular=entry.specular if specular else (0.0, 0.0, 0.0),
            shininess=entry.shininess if specular else 0.0))
    side = math.ceil(math.sqrt(objects))
    for i in range(objects):
        mesh = common.uv_sphere_mesh(f"O{i:04d}", 0.4, 12, 6)
        location = ((i % side - side / 2) * 1.0, (i // side - side / 2) * 1.0, 0.0)
        common.mesh_object(scene, f"O{i:04d}", mesh, mats[i % materials], location=location)
    common.camera(scene, (0.0, -40.0, 30.0), (0.0, 0.0, 0.0))
    add_lights(scene, light_kinds(lights))


# --- the tolerance scene: many local lights, each object near a few of them -------------

GRID_X, GRID_Y, GRID_SPACING, LIGHT_HEIGHT = 8, 4, 2.0, 1.5


def light_grid(scene: bpy.types.Scene) -> None:
    """32 spot lights on an 8 × 4 grid (spacing 2, 1.5 above the objects) aimed straight
    down: cutoff 85°, so no sphere is outside every cone and culled exactly, but exponent
    16 and attenuation k_q = 0.25, so a spot lights the spheres beside it and adds almost
    nothing to the others ((cos θ)^16 falls below 1e-3 at 65° off its axis). 28 spheres
    (r = 0.45), each midway between two neighbouring spots of a row: every object is near
    2–3 of the 32 lights. Each sphere has its own material (specular, Blinn), so that the
    add-on's per-material culling is per object here."""
    common.dark_world(scene)
    scene.render.resolution_x, scene.render.resolution_y = WIDTH, HEIGHT
    scene.render.resolution_percentage = 100
    scene.gl_lighting.global_ambient = (0.05, 0.05, 0.05)
    x0 = -(GRID_X - 1) * GRID_SPACING / 2
    y0 = -(GRID_Y - 1) * GRID_SPACING / 2
    for j in range(GRID_Y):
        for i in range(GRID_X):
            location = (x0 + i * GRID_SPACING, y0 + j * GRID_SPACING, LIGHT_HEIGHT)
            warm = (i + j) % 2 == 0
            common.gl_light(scene, f"G{j * GRID_X + i:02d}", "SPOT", location,
                            target=(location[0], location[1], -1.0),
                            diffuse=(4.8, 4.2, 3.6) if warm else (3.6, 4.2, 4.8),
                            specular=(2.0, 2.0, 2.0), attenuation=(1.0, 0.0, 0.25),
                            spot_cutoff=85.0, spot_exponent=16.0)
    for j in range(GRID_Y):
        for i in range(GRID_X - 1):
            entry = MATERIALS[(j * GRID_X + i) % len(MATERIALS)]
            name = f"T{j}{i}"
            material = common.gl_material(name, ambient=entry.ambient, diffuse=entry.diffuse,
                                          specular=entry.specular, shininess=entry.shininess)
            location = (x0 + (i + 0.5) * GRID_SPACING, y0 + j * GRID_SPACING, 0.0)
            common.mesh_object(scene, name, common.uv_sphere_mesh(name, 0.45, 32, 16),
                               material, location=location)
    common.camera(scene, (0.0, -9.0, 11.0), (0.0, 0.0, 0.0), lens=30.0)


# --- the other looks of the same scene --------------------------------------------------

def mesh_objects(scene: bpy.types.Scene) -> list[bpy.types.Object]:
    return [o for o in scene.objects if o.type == "MESH"]


def _replace_materials(scene: bpy.types.Scene, make) -> None:
    """Give every mesh a new material made from its GL material by ``make``."""
    made: dict[str, bpy.types.Material] = {}
    for obj in mesh_objects(scene):
        for index, material in enumerate(obj.data.materials):
            if material is None:
                continue
            if material.name not in made:
                made[material.name] = make(material)
            obj.data.materials[index] = made[material.name]


def _material_with(name: str, bl_idname: str) -> tuple[bpy.types.Material, bpy.types.Node]:
    material = bpy.data.materials.new(name)
    if not common.BLENDER_5:
        material.use_nodes = True
    tree = material.node_tree
    tree.nodes.clear()
    output = tree.nodes.new("ShaderNodeOutputMaterial")
    node = tree.nodes.new(bl_idname)
    tree.links.new(node.outputs[0], output.inputs["Surface"])
    return material, node


def use_emission_floor(scene: bpy.types.Scene) -> None:
    """Replace the look by a plain Emission material of the same colour (the GL diffuse):
    the cheapest surface Cycles can shade, Blender's defaults otherwise."""
    def make(gl: bpy.types.Material) -> bpy.types.Material:
        material, node = _material_with(f"Emission {gl.name}", "ShaderNodeEmission")
        node.inputs["Color"].default_value = (*gl.gl_lighting.diffuse, 1.0)
        node.inputs["Strength"].default_value = 1.0
        return material

    _replace_materials(scene, make)


def use_principled(scene: bpy.types.Scene) -> None:
    """Principled BSDFs from the GL values (base colour: diffuse; roughness from the
    shininess s through the Blinn–Beckmann match α = √(2/(s+2)), roughness = √α; no
    specular: IOR level 0), and Blender light powers from the GL diffuse by the add-on's
    PHYSICAL relation inverted (point/spot: P = 4π²·d, sun: S = π·d), so the physically
    based image is close to the GL diffuse image."""
    def make(gl: bpy.types.Material) -> bpy.types.Material:
        material, node = _material_with(f"Principled {gl.name}", "ShaderNodeBsdfPrincipled")
        values = gl.gl_lighting
        node.inputs["Base Color"].default_value = (*values.diffuse, 1.0)
        alpha = math.sqrt(2.0 / (values.shininess + 2.0))
        node.inputs["Roughness"].default_value = math.sqrt(alpha)
        if not any(values.specular):
            node.inputs["Specular IOR Level"].default_value = 0.0
        return material

    _replace_materials(scene, make)
    for obj in scene.objects:
        if obj.type == "LIGHT":
            light = obj.data
            d = max(light.gl_lighting.diffuse)
            light.color = tuple(c / d if d else 0.0 for c in light.gl_lighting.diffuse)
            light.energy = (math.pi if light.type == "SUN" else 4.0 * math.pi ** 2) * d
