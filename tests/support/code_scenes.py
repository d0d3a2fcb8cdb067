"""A scene as an artist builds it for the code export tests (a rotated, scaled sphere with
two material slots, a point light with attenuation, an aimed spot with an exponent, a sun,
a camera), its points in eye space, the GL calls parsed into the Mesa judge's state, and
the float64 reference's lights and materials from the Blender data."""

from __future__ import annotations

import math

import bpy
import gl_reference as ref
import numpy as np


def build(shading: str = "GOURAUD", **settings) -> dict:
    """The scene, the look applied; ``settings`` go to ``scene.gl_lighting``."""
    scene = bpy.context.scene
    bpy.ops.mesh.primitive_uv_sphere_add(segments=10, ring_count=6, radius=1.0,
                                         location=(0.3, 0.2, 0.1))
    obj = bpy.context.active_object
    obj.name = "Ball"
    obj.rotation_euler = (0.3, -0.2, 0.7)
    obj.scale = (1.2, 0.9, 1.0)
    bpy.ops.object.shade_smooth()
    materials = []
    for name, values in (("Jade", dict(ambient=(0.135, 0.2225, 0.1575),
                                       diffuse=(0.54, 0.89, 0.63),
                                       specular=(0.316228,) * 3, shininess=12.8)),
                         ("Ruby", dict(ambient=(0.1745, 0.01175, 0.01175),
                                       diffuse=(0.61424, 0.04136, 0.04136),
                                       specular=(0.727811, 0.626959, 0.626959),
                                       shininess=25.0, emission=(0.05, 0.0, 0.02)))):
        material = bpy.data.materials.new(name)
        if bpy.app.version < (5, 0, 0):
            material.use_nodes = True
        for key, value in values.items():
            setattr(material.gl_lighting, key, value)
        obj.data.materials.append(material)
        materials.append(material)
    for index, polygon in enumerate(obj.data.polygons):
        polygon.material_index = index % 2

    def light(kind: str, location, rotation, **values) -> bpy.types.Object:
        data = bpy.data.lights.new(f"{kind.title()} light", kind)
        light_object = bpy.data.objects.new(f"{kind.title()}", data)
        scene.collection.objects.link(light_object)
        light_object.location, light_object.rotation_euler = location, rotation
        for key, value in values.items():
            setattr(data.gl_lighting, key, value)
        return light_object

    point = light("POINT", (2.5, -2.0, 2.0), (0, 0, 0), diffuse=(0.9, 0.7, 0.5),
                  specular=(0.8, 0.8, 0.8), ambient=(0.05, 0.05, 0.1),
                  linear_attenuation=0.08, quadratic_attenuation=0.02)
    spot = light("SPOT", (-2.0, -2.5, 3.0), (0, 0, 0), diffuse=(0.4, 0.6, 0.9),
                 specular=(0.6, 0.6, 0.7), spot_exponent=3.0, constant_attenuation=0.9)
    spot.data.spot_size = math.radians(70)
    direction = np.array(obj.location) - np.array(spot.location)
    spot.rotation_euler = _aim(direction)
    sun = light("SUN", (0, 0, 6), (math.radians(-35), math.radians(25), 0),
                diffuse=(0.3, 0.3, 0.35), specular=(0.4, 0.4, 0.4))
    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    scene.collection.objects.link(camera)
    camera.location = (0.6, -6.5, 1.8)
    camera.rotation_euler = (math.radians(78), 0.0, math.radians(4))
    scene.camera = camera
    scene.gl_lighting.shading = shading
    for key, value in settings.items():
        setattr(scene.gl_lighting, key, value)
    scene.gl_lighting.global_ambient = (0.15, 0.12, 0.1)
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    bpy.context.view_layer.update()
    return {"scene": scene, "object": obj, "materials": materials,
            "lights": [point, spot, sun], "camera": camera}


def _aim(direction: np.ndarray):
    """The Euler rotation whose −Z points along ``direction``."""
    from mathutils import Vector
    return Vector(direction).to_track_quat("-Z", "Y").to_euler()


def world_to_eye(camera: bpy.types.Object) -> np.ndarray:
    """The rigid view matrix of the camera (its scale left out)."""
    location, rotation, _ = camera.matrix_world.decompose()
    matrix = np.eye(4)
    matrix[:3, :3] = np.array(rotation.to_matrix())
    matrix[:3, 3] = np.array(location)
    return np.linalg.inv(matrix)


def corners(obj: bpy.types.Object) -> dict[str, np.ndarray]:
    """The evaluated mesh's face corners: object-space points and normals, material index,
    and the look's per-corner colour where the look stored one (Gouraud)."""
    mesh = obj.evaluated_get(bpy.context.evaluated_depsgraph_get()).to_mesh()
    vertices = np.array([v.co for v in mesh.vertices])
    points = vertices[[loop.vertex_index for loop in mesh.loops]]
    normals = np.array([c.vector for c in mesh.corner_normals])
    face = np.repeat(np.arange(len(mesh.polygons)), [p.loop_total for p in mesh.polygons])
    material = np.array([p.material_index for p in mesh.polygons])[face]
    out = {"points": points, "normals": normals, "material": material}
    if "gl_lighting_color" in mesh.attributes:
        attribute = mesh.attributes["gl_lighting_color"]
        values = np.zeros(len(attribute.data) * 4, dtype=np.float32)
        attribute.data.foreach_get("color", values)
        out["color"] = values.reshape(-1, 4)[:, :3].astype(np.float64)
    obj.evaluated_get(bpy.context.evaluated_depsgraph_get()).to_mesh_clear()
    return out


def to_eye(modelview: np.ndarray, points: np.ndarray, normals: np.ndarray
           ) -> tuple[np.ndarray, np.ndarray]:
    """Points and (unit) normals through a modelview matrix, as GL transforms them."""
    eye_points = points @ modelview[:3, :3].T + modelview[:3, 3]
    eye_normals = normals @ np.linalg.inv(modelview[:3, :3])
    return eye_points, eye_normals / np.linalg.norm(eye_normals, axis=1, keepdims=True)


def mesa_state(calls) -> dict:
    """The Mesa judge's state (GL names) from parsed GL calls: what the calls set, made by
    the judge's own glLight / glMaterial / glLightModel calls."""
    lights = [{name: list(values) if len(values) > 1 else values[0]
               for name, values in calls.lights[i].items()} for i in calls.lights_on()]
    model = dict(calls.light_model)
    light_model = {"GL_LIGHT_MODEL_AMBIENT": list(model["GL_LIGHT_MODEL_AMBIENT"]),
                   "GL_LIGHT_MODEL_LOCAL_VIEWER": bool(model["GL_LIGHT_MODEL_LOCAL_VIEWER"][0]),
                   "GL_LIGHT_MODEL_TWO_SIDE": bool(model["GL_LIGHT_MODEL_TWO_SIDE"][0])}
    material = {name: list(values) if len(values) > 1 else values[0]
                for name, values in calls.material.items()}
    return {"lights": lights, "material": material, "light_model": light_model,
            "shade_model": calls.shade_model or "GL_SMOOTH", "enable": ["GL_NORMALIZE"]}


def reference_lights(lights: list[bpy.types.Object]) -> list[dict]:
    out = []
    for obj in sorted(lights, key=lambda o: o.name):  # the look's GL order
        m, gl = obj.matrix_world, obj.data.gl_lighting
        cutoff = math.degrees(obj.data.spot_size / 2) if obj.data.type == "SPOT" else 180.0
        out.append(ref.light(obj.data.type, position=np.array(m.translation),
                             axis=np.array(m.col[2][:3]), ambient=np.array(gl.ambient),
                             diffuse=np.array(gl.diffuse), specular=np.array(gl.specular),
                             constant=gl.constant_attenuation, linear=gl.linear_attenuation,
                             quadratic=gl.quadratic_attenuation, spot_cutoff=cutoff,
                             spot_exponent=gl.spot_exponent))
    return out


def reference_material(material: bpy.types.Material) -> dict:
    gl = material.gl_lighting
    return ref.material(ambient=np.array(gl.ambient), diffuse=np.array(gl.diffuse),
                        specular=np.array(gl.specular), emission=np.array(gl.emission),
                        shininess=gl.shininess)
