"""Source groups: one node group per light and one per scene, whose outputs carry the
light's and the scene's live values (transforms, GL colours, attenuation, cone) into every
material through drivers. Moving a light or editing a value re-evaluates one group's
drivers, not one driver per material. The view (the eye) needs no driver: the scene group
reads it from whatever view draws (Camera space; the active camera per vertex).
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from typing import Literal

import bpy
from mathutils import Matrix

from .drivers import Var, drive, drive_gl_value
from .equation.model import LIGHT_FIELDS, LightFeatures
from .equation.parameters import LIGHT_PARAMETERS, SCENE_PARAMETERS, by_name
from .equation.physical import gl_color_driver_expression
from .group_sockets import (
    SocketKind,
    SocketSpec,
    built,
    ensure_group,
    fit_name,
    group_io,
    mark_built,
)
from .instance_transform import Chain, chain_identity, chain_matrix, drive_factor_entry
from .visibility import Visibility, factor

SHADER_TREE = "ShaderNodeTree"
GEOMETRY_TREE = "GeometryNodeTree"
LIGHT_PREFIX = "GL Light · "
SCENE_PREFIX = "GL Scene · "
# Geometry node trees cannot hold shader groups: per-vertex shading gets its own copies.
KIND_SUFFIX = {SHADER_TREE: "", GEOMETRY_TREE: " (vertex)"}
OWNER_KEY = "gl_lighting_source"  # custom property naming the object/scene a group serves

_LIGHT = by_name(LIGHT_PARAMETERS)
_SCENE = by_name(SCENE_PARAMETERS)


@dataclass(frozen=True)
class LightSource:
    """A Blender light object as a GL light: what to build and where values come from."""

    object: bpy.types.Object
    features: LightFeatures
    mode: Literal["CLASSIC", "PHYSICAL"] = "CLASSIC"
    visibility: Visibility = Visibility()
    # The collection instances it is seen through, outermost (the Empty in the scene) first;
    # () for a light of the scene itself.
    instancers: Chain = ()
    # Empties and collections on the way that must not be hidden from renders for it to
    # render (``visibility.factor``).
    gates: tuple[bpy.types.ID, ...] = ()

    @property
    def name(self) -> str:
        """The light's name; an instance's also names the Empties it is seen through."""
        return " in ".join([self.object.name,
                            *(empty.name for empty, _ in reversed(self.instancers))])

    @property
    def matrix_world(self) -> Matrix:
        """Where the light renders."""
        return chain_matrix(self.object, self.instancers)


def light_group_name(source: LightSource, tree_type: str = SHADER_TREE) -> str:
    """The light's name; an instance's also carries a digest of its objects' names, since
    a light of the scene may well be called "Lamp in Empty" itself."""
    name = source.name
    if source.instancers:
        names = (source.object.name_full, chain_identity(source.instancers))
        name += " · " + hashlib.sha1(repr(names).encode()).hexdigest()[:6]
    return fit_name(LIGHT_PREFIX, name, KIND_SUFFIX[tree_type])


def scene_group_name(scene: bpy.types.Scene, tree_type: str = SHADER_TREE) -> str:
    return fit_name(SCENE_PREFIX, scene.name, KIND_SUFFIX[tree_type])


def _socket_kind(field: str) -> SocketKind:
    if field in ("ambient", "diffuse", "specular"):
        return "color"
    return "vector" if LIGHT_FIELDS[field] == "vector" else "float"


def _combine(tree: bpy.types.NodeTree, y: float, label: str, x: float = 0.0) -> bpy.types.Node:
    node = tree.nodes.new("ShaderNodeCombineXYZ")
    node.location, node.label = (x, y), label
    return node


def _value(tree: bpy.types.NodeTree, y: float, label: str) -> bpy.types.Node:
    node = tree.nodes.new("ShaderNodeValue")
    node.location, node.label = (0.0, y), label
    return node


# Where a driver writes one light value: (owner, index) of ``owner.default_value[index]``
# (-1: a float socket, or one input of a Combine XYZ): one target for a float field, three
# for a vector.
Targets = list[tuple[bpy.types.bpy_struct, int]]


def _drive_unit_axis(targets: Targets, obj: bpy.types.Object) -> None:
    """Drive the object's unit world +Z axis. matrix_world is stored column-major, so
    ``matrix_world[2][i]`` is row i of column 2. Normalizing in the driver (a simple
    expression) spares every material a Normalize node per light; a zero axis (scale 0)
    gives the zero vector, never NaN."""
    names = "abc"
    variables = [Var(n, obj, f"matrix_world[2][{i}]") for i, n in enumerate(names)]
    for (owner, index), name in zip(targets, names, strict=True):
        drive(owner, "default_value", index, f"{name}/max(sqrt(a*a+b*b+c*c),1e-30)",
              variables)


def _color_driver(source: LightSource, field: str, targets: Targets) -> None:
    """Drive the light's GL colour (CLASSIC), or the colour that makes GL's diffuse term
    equal Cycles' direct Lambert lighting (PHYSICAL, converted by ``equation.physical``);
    either times whether the light renders (``visibility.factor``)."""
    light = source.object.data
    renders = factor(source.object, source.visibility, field, source.gates)
    for i, (owner, index) in enumerate(targets):
        if source.mode == "PHYSICAL":
            with_exposure = hasattr(light, "exposure")  # Blender 5.0
            variables = [Var("c", light, f"color[{i}]"), Var("e", light, "energy")]
            if with_exposure:
                variables.append(Var("x", light, "exposure"))
            expression = gl_color_driver_expression(light.type, with_exposure)
            drive(owner, "default_value", index, f"({expression})*{renders[0]}",
                  variables + renders[1])
        else:
            drive_gl_value(owner, "default_value", index, light, _LIGHT[field], i, renders)


def _drive_vector(targets: Targets, id_: bpy.types.ID, path: str) -> None:
    """Drive ``path[0..2]`` of ``id_``."""
    for i, (owner, index) in enumerate(targets):
        drive(owner, "default_value", index, "v", [Var("v", id_, f"{path}[{i}]")])


def drive_light_field(source: LightSource, field: str, targets: Targets) -> None:
    """Drive one field of a light of the scene itself (not an instance, whose position and
    axis :func:`build_light_group` composes through its Empties) into ``targets``."""
    obj, light = source.object, source.object.data
    if field == "position":
        for (owner, index), axis in zip(targets, "XYZ", strict=True):
            drive(owner, "default_value", index, "v", [Var("v", obj, transform=f"LOC_{axis}")])
    elif field == "axis":
        _drive_unit_axis(targets, obj)
    elif field in ("ambient", "diffuse", "specular"):
        _color_driver(source, field, targets)
    elif field == "cos_cutoff":
        # GL_SPOT_CUTOFF is the half angle; Blender's spot_size the full cone.
        (owner, index), = targets
        drive(owner, "default_value", index, "cos(v*0.5)", [Var("v", light, "spot_size")])
    else:  # attenuation coefficients, spot exponent
        (owner, index), = targets
        if source.mode == "PHYSICAL":  # (0, 0, 1): the inverse-square law
            owner.default_value = 1.0
        else:
            drive_gl_value(owner, "default_value", index, light, _LIGHT[field])


def socket_targets(socket: bpy.types.NodeSocket) -> Targets:
    """The targets of a group node's input: its components, or the float itself."""
    if isinstance(socket.default_value, float):
        return [(socket, -1)]
    return [(socket, i) for i in range(3)]


def _math(tree: bpy.types.NodeTree, operation: str, x: float, y: float) -> bpy.types.Node:
    node = tree.nodes.new("ShaderNodeVectorMath")
    node.operation, node.location = operation, (x, y)
    return node


def _rotated(tree: bpy.types.NodeTree, rows: list[bpy.types.Node], vector: bpy.types.NodeSocket,
             x: float, y: float) -> bpy.types.NodeSocket:
    """The 3×3 part of a matrix (its ``rows``, Combine XYZ) times ``vector``."""
    combine = _combine(tree, y, "", x + 200.0)
    for r, row in enumerate(rows):
        dot = _math(tree, "DOT_PRODUCT", x, y - 40.0 * r)
        tree.links.new(row.outputs[0], dot.inputs[0])
        tree.links.new(vector, dot.inputs[1])
        tree.links.new(dot.outputs["Value"], combine.inputs[r])
    return combine.outputs[0]


def _rows(tree: bpy.types.NodeTree, empty: bpy.types.Object, collection: bpy.types.Collection,
          x: float, y: float) -> list[bpy.types.Node]:
    """The rows of the 3×3 part of one level's factor (``instance_transform``)."""
    rows = []
    for r in range(3):
        row = _combine(tree, y - 40.0 * r, f"{empty.name} row {r}", x)
        for c in range(3):
            drive_factor_entry(row.inputs[c], empty, collection, r, c)
        rows.append(row)
    return rows


def _instance_position(tree: bpy.types.NodeTree, source: LightSource,
                       rows: list[list[bpy.types.Node]], position: bpy.types.NodeSocket,
                       y: float) -> bpy.types.NodeSocket:
    """``source.matrix_world``'s translation, composed level by level from the innermost
    instance out: p ← M·p + (t − M·offset), each level's factor as ``instance_transform``
    drives it (shader trees have no matrix sockets). Every input is a driven constant, so
    Cycles folds the chain to one constant when it compiles the material (measured: neither
    SVM stack nor render time; README)."""
    for level, (empty, collection) in enumerate(reversed(source.instancers)):
        x = 800.0 * level
        placed = _rotated(tree, rows[level], position, x + 200.0, y)
        translation = _combine(tree, y - 120.0, f"{empty.name} translation − offset",
                               x + 400.0)
        for r in range(3):
            drive_factor_entry(translation.inputs[r], empty, collection, r, 3)
        add = _math(tree, "ADD", x + 600.0, y)
        tree.links.new(placed, add.inputs[0])
        tree.links.new(translation.outputs[0], add.inputs[1])
        position = add.outputs[0]
    return position


def _instance_axis(tree: bpy.types.NodeTree, rows: list[list[bpy.types.Node]],
                   axis: bpy.types.NodeSocket, y: float) -> bpy.types.NodeSocket:
    """The light's +Z axis through every Empty's 3×3 part, innermost first, normalized (0
    stays 0)."""
    for level, level_rows in enumerate(rows):
        axis = _rotated(tree, level_rows, axis, 800.0 * level + 200.0, y)
    unit = _math(tree, "NORMALIZE", 800.0 * len(rows), y)
    tree.links.new(axis, unit.inputs[0])
    return unit.outputs[0]


def light_signature(source: LightSource) -> str:
    """What a light's source group is built from: its features and mode, and the object and
    Light data its drivers read (by name, which a saved file keeps), and the Empties and
    collections an instance is placed by."""
    obj = source.object
    return repr((source.features, source.mode, source.visibility, obj.name_full,
                 obj.data.name_full, chain_identity(source.instancers),
                 [g.name_full for g in source.gates]))


def reads_only(tree: bpy.types.NodeTree, ids: tuple[bpy.types.ID, ...]) -> bool:
    """Whether ``tree``'s drivers still read ``ids`` and nothing that was deleted since the
    group was built (a light replaced by another of the same name is rebuilt)."""
    if tree.animation_data is None:
        return False
    read = [target.id for fcurve in tree.animation_data.drivers
            for variable in fcurve.driver.variables for target in variable.targets
            if variable.type != "CONTEXT_PROP"]
    return None not in read and all(any(r == id_ for r in read) for id_ in ids)


_VECTOR_LABELS = {"axis": "light +Z axis"}


def build_light_group(source: LightSource, tree_type: str = SHADER_TREE) -> bpy.types.NodeTree:
    """The source group of one light, with one output per field its terms read (reused
    when it was built from the same signature)."""
    obj, light = source.object, source.object.data
    name, signature = light_group_name(source, tree_type), light_signature(source)
    existing = built(name, tree_type, signature)
    empties = tuple(empty for empty, _ in source.instancers)
    if existing is not None and reads_only(existing, (obj, light, *empties)):
        return existing
    fields = source.features.fields()
    outputs = [SocketSpec(f, _socket_kind(f)) for f in fields]
    tree = ensure_group(name, tree_type, [], outputs)
    tree[OWNER_KEY] = obj.name
    _, group_out = group_io(tree, 200.0)
    rows = [_rows(tree, empty, collection, 800.0 * level, 400.0)
            for level, (empty, collection) in enumerate(reversed(source.instancers))]
    for row, field in enumerate(fields):
        y = -row * 160.0
        socket = group_out.inputs[field]
        if LIGHT_FIELDS[field] == "vector":
            node = _combine(tree, y, _VECTOR_LABELS.get(field, f"light {field}"))
            targets = [(node.inputs[i], -1) for i in range(3)]
        else:
            node = _value(tree, y, _LIGHT[field].label if field in _LIGHT
                          else "cos(spot cutoff)")
            targets = [(node.outputs[0], -1)]
        result = node.outputs[0]
        if rows and field == "position":  # the light's matrix_world, read as the Empties' are
            _drive_vector(targets, obj, "matrix_world[3]")
            result = _instance_position(tree, source, rows, result, y)
        elif rows and field == "axis":
            _drive_unit_axis(targets, obj)
            result = _instance_axis(tree, rows, result, y)
        else:
            drive_light_field(source, field, targets)
        tree.links.new(result, socket)
    mark_built(tree, signature)
    return tree


def scene_signature(scene: bpy.types.Scene) -> str:
    """What a scene's source group is built from: the scene its drivers read (the view
    comes from whichever camera renders, so the camera is not part of it)."""
    return repr(scene.name_full)


SCENE_OUTPUTS = [SocketSpec("global_ambient", "color"), SocketSpec("view_axis", "vector"),
                 SocketSpec("eye", "vector")]


def _view_transform(tree: bpy.types.NodeTree, y: float, label: str, vector_type: str,
                    vector: tuple[float, float, float]) -> bpy.types.Node:
    """Camera → World of ``vector``. Camera space is the view that draws the image: the
    active camera of a render at that frame (markers included), the viewport's view in
    Material Preview and Rendered. The view looks along +Z in it (measured: Camera → World
    of (0, 0, 1) is the camera's world −Z), so (0, 0, −1) points towards the viewer."""
    node = tree.nodes.new("ShaderNodeVectorTransform")
    node.location, node.label = (0.0, y), label
    node.vector_type, node.convert_from, node.convert_to = vector_type, "CAMERA", "WORLD"
    node.inputs[0].default_value = vector
    return node


def _active_camera(tree: bpy.types.NodeTree) -> tuple[bpy.types.NodeSocket,
                                                    bpy.types.NodeSocket]:
    """(view axis, eye) for per-vertex shading, which has no view to read: Geometry Nodes
    evaluate once for every view, so they take the scene's active camera, whichever it is at
    the frame (the node tracks it, markers included). Without one, Object Info gives the
    identity transform: GL's default eye at the origin looking along −Z (identity
    modelview, §2.12.1), axis (0, 0, 1). The axis is the matrix's column normalized, free of
    the camera's scale as Camera space is (exact to rounding, unlike a trip through its
    rotation)."""
    camera = tree.nodes.new("GeometryNodeInputActiveCamera")
    camera.location = (-600.0, -240.0)
    info = tree.nodes.new("GeometryNodeObjectInfo")
    info.location, info.transform_space = (-400.0, -240.0), "ORIGINAL"
    tree.links.new(camera.outputs[0], info.inputs["Object"])
    column = tree.nodes.new("FunctionNodeTransformDirection")
    column.location = (-200.0, -160.0)
    column.inputs["Direction"].default_value = (0.0, 0.0, 1.0)
    tree.links.new(info.outputs["Transform"], column.inputs["Transform"])
    axis = tree.nodes.new("ShaderNodeVectorMath")
    axis.location, axis.label = (0.0, -160.0), "active camera +Z axis (view vector)"
    axis.operation = "NORMALIZE"
    tree.links.new(column.outputs[0], axis.inputs[0])
    return axis.outputs["Vector"], info.outputs["Location"]


def build_scene_group(scene: bpy.types.Scene, tree_type: str = SHADER_TREE) -> bpy.types.NodeTree:
    """The scene's source group: GL_LIGHT_MODEL_AMBIENT, the non-local viewer's direction
    (eye-space (0, 0, 1) in GL, §2.12.1: towards the viewer) and the local viewer's eye
    (eye-space (0, 0, 0, 1)), both taken from the view that draws the image."""
    name, signature = scene_group_name(scene, tree_type), scene_signature(scene)
    existing = built(name, tree_type, signature)
    if existing is not None and reads_only(existing, (scene,)):
        return existing
    tree = ensure_group(name, tree_type, [], SCENE_OUTPUTS)
    tree[OWNER_KEY] = scene.name
    _, group_out = group_io(tree, 200.0)
    ambient = _combine(tree, 0.0, "global ambient")
    for i in range(3):
        drive_gl_value(ambient.inputs[i], "default_value", -1, scene, _SCENE["global_ambient"], i)
    tree.links.new(ambient.outputs[0], group_out.inputs["global_ambient"])
    if tree_type == SHADER_TREE:
        axis = _view_transform(tree, -160.0, "view +Z axis (view vector)", "VECTOR",
                               (0.0, 0.0, -1.0)).outputs[0]
        eye = _view_transform(tree, -320.0, "view position (eye)", "POINT",
                              (0.0, 0.0, 0.0)).outputs[0]
    else:
        axis, eye = _active_camera(tree)
    tree.links.new(axis, group_out.inputs["view_axis"])
    tree.links.new(eye, group_out.inputs["eye"])
    mark_built(tree, signature)
    return tree


GROUP_NODE = {SHADER_TREE: "ShaderNodeGroup", GEOMETRY_TREE: "GeometryNodeGroup"}


def bind_sources(tree: bpy.types.NodeTree, scene: bpy.types.Scene, sources: list[LightSource],
                 needed: set[str], cache: dict[str, bpy.types.NodeTree]) -> dict[str, object]:
    """Add the scene's and the lights' source group nodes to ``tree`` (only those the
    expression reads) and return the model's input names bound to their sockets. ``cache``
    holds the source groups already built in this pass, by name."""
    tree_type = tree.bl_idname

    def group_node(group: bpy.types.NodeTree, label: str, y: float) -> bpy.types.Node:
        node = tree.nodes.new(GROUP_NODE[tree_type])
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
        group = cached(light_group_name(source, tree_type),
                       lambda source=source: build_light_group(source, tree_type))
        node = group_node(group, source.name, -550.0 - 300.0 * i)
        bind.update({f"L{i}_{s.name}": s for s in node.outputs})
    return bind
