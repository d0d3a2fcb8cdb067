"""The physically based side of a comparison: materials and lights made from the GL values
(``node_groups.equation.physical``), put in place temporarily.

A derived material is a few recorded nodes added to the material's own tree (Diffuse,
Glossy, Emission, Add Shader, a Material Output made active), the same way the GL look adds
its own; the user's nodes are not touched beyond the recorded output flags. With
``materials='OWN'`` the material's own shader renders instead: where the GL look is applied,
the output the user had active (as the look recorded it) is made active again for the
duration.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import bpy
from mathutils import Vector

from ...node_groups.equation import physical
from ...node_groups.equation.parameters import LIGHT_PARAMETERS, MATERIAL_PARAMETERS, by_name
from ...node_groups.instance_transform import chain_matrix
from ..core import ownership, scene_reader, storage
from .restore import Restorer

_LIGHT = by_name(LIGHT_PARAMETERS)
_MATERIAL = by_name(MATERIAL_PARAMETERS)
NODE_TAG = "gl_lighting_compare"  # on the temporary nodes, so a crash leaves them findable


@dataclass
class PbrMapping:
    lights: list[dict] = field(default_factory=list)
    materials: list[dict] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)


def scene_materials(scene: bpy.types.Scene) -> list[bpy.types.Material]:
    """The editable materials of the scene's mesh objects, each once, in a stable order."""
    found: dict[str, bpy.types.Material] = {}
    for obj in scene_reader.scene_objects(scene):
        if obj.type != "MESH":
            continue
        for slot in obj.material_slots:
            material = slot.material
            if material is None or material.name_full in found:
                continue
            try:
                ownership.check_editable(material)
            except ownership.MaterialSkipped:
                continue
            found[material.name_full] = material
    return [found[name] for name in sorted(found)]


def lit_center(scene: bpy.types.Scene) -> Vector:
    """Centre of the world bounding box of the scene's mesh objects."""
    corners = [obj.matrix_world @ Vector(c) for obj in scene_reader.scene_objects(scene)
               if obj.type == "MESH" for c in obj.bound_box]
    if not corners:
        return Vector((0.0, 0.0, 0.0))
    low = Vector(tuple(min(c[i] for c in corners) for i in range(3)))
    high = Vector(tuple(max(c[i] for c in corners) for i in range(3)))
    return (low + high) / 2


def _outputs(tree: bpy.types.NodeTree) -> list[bpy.types.Node]:
    return [n for n in tree.nodes if n.bl_idname == "ShaderNodeOutputMaterial"]


def _remember_active_outputs(tree: bpy.types.NodeTree, restorer: Restorer) -> None:
    """On restore, make the outputs that are active now active again (by name)."""
    active = [n.name for n in _outputs(tree) if n.is_active_output]

    def undo() -> None:
        for name in active:
            node = tree.nodes.get(name)
            if node is not None:
                node.is_active_output = True

    restorer.on_restore(undo)


def _uses_nodes(material: bpy.types.Material) -> bool:
    return True if bpy.app.version >= (5, 0, 0) else material.use_nodes


def _derived_material(material: bpy.types.Material, restorer: Restorer) -> dict:
    if not _uses_nodes(material):
        restorer.set(material, "use_nodes", True)
    tree = material.node_tree
    _remember_active_outputs(tree, restorer)
    for node in _outputs(tree):
        restorer.set(node, "target", "ALL")  # an exact-target output would win otherwise

    def new(bl_idname: str, x: float, y: float) -> bpy.types.Node:
        node = restorer.new_node(tree, bl_idname)
        node[NODE_TAG] = True
        node.location = (x, y)
        node.label = "GL → PBR"
        return node

    right = max((n.location.x for n in tree.nodes), default=0.0) + 300.0
    shaders = []
    diffuse, specular, emission = (storage.get_color(material, _MATERIAL[n])
                                   for n in ("diffuse", "specular", "emission"))
    shininess = storage.get_float(material, _MATERIAL["shininess"])
    if any(diffuse):
        node = new("ShaderNodeBsdfDiffuse", right, -600.0)
        node.inputs["Color"].default_value = (*diffuse, 1.0)
        node.inputs["Roughness"].default_value = 0.0  # Lambert
        shaders.append(node)
    glossy = physical.glossy_color(specular, shininess)
    roughness = physical.roughness_from_shininess(shininess)
    if any(glossy):
        node = new("ShaderNodeBsdfGlossy", right, -800.0)
        node.distribution = "BECKMANN"
        node.inputs["Color"].default_value = (*glossy, 1.0)
        node.inputs["Roughness"].default_value = roughness
        shaders.append(node)
    if any(emission):
        node = new("ShaderNodeEmission", right, -1000.0)
        node.inputs["Color"].default_value = (*emission, 1.0)
        node.inputs["Strength"].default_value = 1.0
        shaders.append(node)
    output = new("ShaderNodeOutputMaterial", right + 500.0, -700.0)
    output.target = "ALL"
    socket = None
    for i, shader in enumerate(shaders):
        if socket is None:
            socket = shader.outputs[0]
            continue
        add = new("ShaderNodeAddShader", right + 250.0, -600.0 - 200.0 * i)
        tree.links.new(socket, add.inputs[0])
        tree.links.new(shader.outputs[0], add.inputs[1])
        socket = add.outputs[0]
    if socket is not None:  # nothing at all: an empty output renders black, as GL would
        tree.links.new(socket, output.inputs["Surface"])
    output.is_active_output = True
    return {"material": material.name, "base_color": list(diffuse),
            "glossy_color": list(glossy), "roughness": roughness,
            "emission": list(emission),
            "gl_ambient": list(storage.get_color(material, _MATERIAL["ambient"]))}


def _own_material(material: bpy.types.Material, restorer: Restorer,
                  notes: PbrMapping) -> dict:
    record = material.get(ownership.BACKUP)
    if record is None:  # the GL look is not in this material: it renders as it is
        return {"material": material.name, "shader": "own"}
    tree = material.node_tree
    _remember_active_outputs(tree, restorer)
    for name, target in record["targets"].items():
        if name in tree.nodes:
            restorer.set(tree.nodes[name], "target", target)
    active = [n for n in record["active_outputs"] if n in tree.nodes]
    if not active:
        notes.warnings.append(f"material '{material.name}' had no active output of its own "
                              "before the GL look: it renders black in the physically "
                              "based images")
        owned = ownership.owned_nodes(material).get(ownership.ROLE_OUTPUT)
        if owned is not None:  # keep the GL look out of the physically based render
            silent = restorer.new_node(tree, "ShaderNodeOutputMaterial")
            silent[NODE_TAG] = True
            silent.is_active_output = True
    for name in active:
        tree.nodes[name].is_active_output = True
    return {"material": material.name, "shader": "own"}


def _derived_light(obj: bpy.types.Object, position: Vector, center: Vector,
                   restorer: Restorer) -> dict:
    light = obj.data
    diffuse = storage.get_color(light, _LIGHT["diffuse"])
    coefficients = (storage.get_float(light, _LIGHT["constant_attenuation"]),
                    storage.get_float(light, _LIGHT["linear_attenuation"]),
                    storage.get_float(light, _LIGHT["quadratic_attenuation"]))
    distance = (position - center).length
    color, energy = physical.light_power(light.type, diffuse, coefficients, distance)
    restorer.set(light, "color", color)
    restorer.set(light, "energy", energy)
    for name, neutral in (("use_temperature", False), ("exposure", 0.0)):  # 5.0 lights
        if hasattr(light, name):
            restorer.set(light, name, neutral)
    note = {"light": obj.name, "type": light.type, "mode": "CLASSIC", "color": list(color),
            "energy": energy, "distance": distance}
    ignored = [p.gl_name for p in (_LIGHT["ambient"], _LIGHT["spot_exponent"])
               if storage.get_value(light, p) not in (0.0, (0.0, 0.0, 0.0))]
    if storage.get_value(light, _LIGHT["specular"]) != diffuse:
        ignored.append("GL_SPECULAR (the light's colour serves both)")
    if ignored:
        note["no_counterpart"] = ignored
    return note


def put_in_place(scene: bpy.types.Scene, restorer: Restorer, materials_mode: str) -> PbrMapping:
    """Make the scene render physically based: derived (or the materials' own) shaders, and
    Blender light powers from the GL values of 'CLASSIC' lights."""
    notes = PbrMapping()
    for material in scene_materials(scene):
        if materials_mode == "DERIVED":
            notes.materials.append(_derived_material(material, restorer))
        else:
            notes.materials.append(_own_material(material, restorer, notes))
    center = lit_center(scene)
    # A light instanced several times shares one Light: converted once, where it first is.
    placed = [(obj, obj.matrix_world.translation) for obj in scene_reader.gl_light_objects(scene)]
    placed += [(i.light, chain_matrix(i.light, i.instancers).translation)
               for i in scene_reader.instanced_lights(scene)]
    seen = set()
    for obj, position in placed:
        if obj.as_pointer() in seen:
            continue
        seen.add(obj.as_pointer())
        light = obj.data
        if light.type not in scene_reader.GL_TYPES:
            notes.warnings.append(f"'{obj.name}': {light.type.lower()} lights light the "
                                  "physically based images only (GL has no counterpart)")
            continue
        mode = light.gl_lighting.mode
        if materials_mode == "DERIVED" and mode == "CLASSIC":
            notes.lights.append(_derived_light(obj, position, center, restorer))
            continue
        notes.lights.append({"light": obj.name, "type": light.type, "mode": mode,
                             "color": list(light.color), "energy": light.energy})
        if mode == "PHYSICAL" and (getattr(light, "use_temperature", False)
                                   or getattr(light, "exposure", 0.0) != 0.0):
            notes.warnings.append(f"'{obj.name}': the light's temperature/exposure is not "
                                  "part of the GL look's Physical mode (colour × power)")
    return notes
