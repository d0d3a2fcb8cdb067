"""Source groups: one node group per light and one per scene, whose outputs carry the
light's and the scene's live values (transforms, GL colours, attenuation, cone) into every
material through drivers. Moving a light or editing a value re-evaluates one group's
drivers, not one driver per material.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import bpy

from .drivers import Var, drive, prop_path
from .equation.model import LIGHT_FIELDS, LightFeatures
from .equation.parameters import LIGHT_PARAMETERS, SCENE_PARAMETERS, by_name
from .equation.physical import gl_color_driver_expression
from .group_sockets import SocketSpec, ensure_group, fit_name, group_io

SHADER_TREE = "ShaderNodeTree"
GEOMETRY_TREE = "GeometryNodeTree"
LIGHT_PREFIX = "GL Light · "
SCENE_PREFIX = "GL Scene · "
# Geometry node trees cannot hold shader groups: per-vertex shading gets its own copies.
_KIND_SUFFIX = {SHADER_TREE: "", GEOMETRY_TREE: " (vertex)"}
OWNER_KEY = "gl_lighting_source"  # custom property naming the object/scene a group serves

_LIGHT = by_name(LIGHT_PARAMETERS)
_SCENE = by_name(SCENE_PARAMETERS)


@dataclass(frozen=True)
class LightSource:
    """A Blender light object as a GL light: what to build and where values come from."""

    object: bpy.types.Object
    features: LightFeatures
    mode: Literal["CLASSIC", "PHYSICAL"] = "CLASSIC"


def light_group_name(obj: bpy.types.Object, tree_type: str = SHADER_TREE) -> str:
    return fit_name(LIGHT_PREFIX, obj.name, _KIND_SUFFIX[tree_type])


def scene_group_name(scene: bpy.types.Scene, tree_type: str = SHADER_TREE) -> str:
    return fit_name(SCENE_PREFIX, scene.name, _KIND_SUFFIX[tree_type])


def _socket_kind(field: str) -> str:
    if field in ("ambient", "diffuse", "specular"):
        return "color"
    return "vector" if LIGHT_FIELDS[field] == "vector" else "float"


def _combine(tree: bpy.types.NodeTree, y: float, label: str) -> bpy.types.Node:
    node = tree.nodes.new("ShaderNodeCombineXYZ")
    node.location, node.label = (0.0, y), label
    return node


def _value(tree: bpy.types.NodeTree, y: float, label: str) -> bpy.types.Node:
    node = tree.nodes.new("ShaderNodeValue")
    node.location, node.label = (0.0, y), label
    return node


def _drive_unit_axis(node: bpy.types.Node, obj: bpy.types.Object) -> None:
    """Drive a Combine XYZ with the object's unit world +Z axis. matrix_world is stored
    column-major, so ``matrix_world[2][i]`` is row i of column 2. Normalizing in the driver
    (a simple expression) spares every material a Normalize node per light; a zero axis
    (scale 0) gives the zero vector, never NaN."""
    names = "abc"
    variables = [Var(n, obj, f"matrix_world[2][{i}]") for i, n in enumerate(names)]
    for i, name in enumerate(names):
        drive(node.inputs[i], "default_value", -1,
              f"{name}/max(sqrt(a*a+b*b+c*c),1e-30)", variables)


def _color_driver(source: LightSource, field: str, node: bpy.types.Node) -> None:
    """Drive a Combine XYZ with the light's GL colour (CLASSIC), or with the colour that
    makes GL's diffuse term equal Cycles' direct Lambert lighting (PHYSICAL, converted by
    ``equation.physical``)."""
    light = source.object.data
    for i in range(3):
        if source.mode == "PHYSICAL":
            with_exposure = hasattr(light, "exposure")  # Blender 5.0
            variables = [Var("c", light, f"color[{i}]"), Var("e", light, "energy")]
            if with_exposure:
                variables.append(Var("x", light, "exposure"))
            drive(node.inputs[i], "default_value", -1,
                  gl_color_driver_expression(light.type, with_exposure), variables)
        else:
            drive(node.inputs[i], "default_value", -1, "v",
                  [Var("v", light, prop_path(_LIGHT[field].key, i))])


def build_light_group(source: LightSource, tree_type: str = SHADER_TREE) -> bpy.types.NodeTree:
    """The source group of one light, with one output per field its terms read."""
    obj, light = source.object, source.object.data
    fields = source.features.fields()
    outputs = [SocketSpec(f, _socket_kind(f)) for f in fields]  # type: ignore[arg-type]
    tree = ensure_group(light_group_name(obj, tree_type), tree_type, [], outputs)
    tree[OWNER_KEY] = obj.name
    _, group_out = group_io(tree, 200.0)
    for row, field in enumerate(fields):
        y = -row * 160.0
        socket = group_out.inputs[field]
        if field == "position":
            node = _combine(tree, y, "light position")
            for i, axis in enumerate("XYZ"):
                drive(node.inputs[i], "default_value", -1, "v",
                      [Var("v", obj, transform=f"LOC_{axis}")])
            tree.links.new(node.outputs[0], socket)
        elif field == "axis":
            node = _combine(tree, y, "light +Z axis")
            _drive_unit_axis(node, obj)
            tree.links.new(node.outputs[0], socket)
        elif field in ("ambient", "diffuse", "specular"):
            node = _combine(tree, y, f"light {field}")
            _color_driver(source, field, node)
            tree.links.new(node.outputs[0], socket)
        elif field == "cos_cutoff":
            # GL_SPOT_CUTOFF is the half angle; Blender's spot_size the full cone.
            node = _value(tree, y, "cos(spot cutoff)")
            drive(node.outputs[0], "default_value", -1, "cos(v*0.5)",
                  [Var("v", light, "spot_size")])
            tree.links.new(node.outputs[0], socket)
        else:  # attenuation coefficients, spot exponent
            node = _value(tree, y, _LIGHT[field].label)
            if source.mode == "PHYSICAL":  # (0, 0, 1): the inverse-square law
                node.outputs[0].default_value = 1.0
            else:
                drive(node.outputs[0], "default_value", -1, "v",
                      [Var("v", light, prop_path(_LIGHT[field].key))])
            tree.links.new(node.outputs[0], socket)
    return tree


SCENE_OUTPUTS = [SocketSpec("global_ambient", "color"), SocketSpec("view_axis", "vector"),
                 SocketSpec("eye", "vector")]


def build_scene_group(scene: bpy.types.Scene, tree_type: str = SHADER_TREE) -> bpy.types.NodeTree:
    """The scene's source group: GL_LIGHT_MODEL_AMBIENT and the non-local viewer's
    direction, the camera's +Z axis (eye-space (0, 0, 1) in GL, §2.12.1), and the local
    viewer's eye, the camera's position (eye-space (0, 0, 0, 1))."""
    tree = ensure_group(scene_group_name(scene, tree_type), tree_type, [], SCENE_OUTPUTS)
    tree[OWNER_KEY] = scene.name
    _, group_out = group_io(tree, 200.0)
    ambient = _combine(tree, 0.0, "global ambient")
    key = _SCENE["global_ambient"].key
    for i in range(3):
        drive(ambient.inputs[i], "default_value", -1, "v", [Var("v", scene, prop_path(key, i))])
    tree.links.new(ambient.outputs[0], group_out.inputs["global_ambient"])
    axis = _combine(tree, -160.0, "camera +Z axis (view vector)")
    if scene.camera is not None:
        _drive_unit_axis(axis, scene.camera)
    tree.links.new(axis.outputs[0], group_out.inputs["view_axis"])
    eye = _combine(tree, -320.0, "camera position")
    if scene.camera is not None:
        for i, axis_name in enumerate("XYZ"):
            drive(eye.inputs[i], "default_value", -1, "v",
                  [Var("v", scene.camera, transform=f"LOC_{axis_name}")])
    tree.links.new(eye.outputs[0], group_out.inputs["eye"])
    return tree


_GROUP_NODE = {SHADER_TREE: "ShaderNodeGroup", GEOMETRY_TREE: "GeometryNodeGroup"}


def bind_sources(tree: bpy.types.NodeTree, scene: bpy.types.Scene, sources: list[LightSource],
                 needed: set[str], cache: dict[str, bpy.types.NodeTree]) -> dict[str, object]:
    """Add the scene's and the lights' source group nodes to ``tree`` (only those the
    expression reads) and return the model's input names bound to their sockets. ``cache``
    holds the source groups already built in this pass, by name."""
    tree_type = tree.bl_idname

    def group_node(group: bpy.types.NodeTree, label: str, y: float) -> bpy.types.Node:
        node = tree.nodes.new(_GROUP_NODE[tree_type])
        node.node_tree = group
        node.location, node.label = (-600.0, y), label
        return node

    def cached(name: str, build) -> bpy.types.NodeTree:
        if name not in cache:
            cache[name] = build()
        return cache[name]

    bind: dict[str, object] = {}
    scene_fields = {s.name for s in SCENE_OUTPUTS}
    if needed & scene_fields:
        group = cached(scene_group_name(scene, tree_type),
                       lambda: build_scene_group(scene, tree_type))
        node = group_node(group, "GL Scene", -350.0)
        bind.update({s.name: s for s in node.outputs})
    for i, source in enumerate(sources):
        if not any(name.startswith(f"L{i}_") for name in needed):
            continue
        group = cached(light_group_name(source.object, tree_type),
                       lambda source=source: build_light_group(source, tree_type))
        node = group_node(group, source.object.name, -550.0 - 300.0 * i)
        bind.update({f"L{i}_{s.name}": s for s in node.outputs})
    return bind
