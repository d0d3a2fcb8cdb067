"""Per-vertex (Gouraud) and per-face (flat) shading: the same equation as the shader groups,
emitted into a Geometry Nodes group that stores the lit colour as an attribute.

GL_SMOOTH lights every vertex and interpolates the colours across the primitive; GL_FLAT
gives each primitive one colour (OpenGL ES 1.1 §2.12.7 "Flatshading"). Here GOURAUD stores
``gl_lighting_color`` on the face-corner domain (a corner takes its vertex's position and
its own, possibly split, normal), FLAT on the face domain (position: the mean of the face's
corners; normal: the face normal). With two-sided lighting ``gl_lighting_color_back`` holds
the colour lit with the reversed normal, and the material picks by facing.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from typing import Literal

import bpy

from .drivers import drives
from .equation import model
from .equation.expr import (
    VECTOR,
    Expr,
    input_,
    inputs_of,
    labelled,
    labels_scoped,
    length,
    normalize,
)
from .group_sockets import (
    SocketSpec,
    built,
    copy_group,
    ensure_group,
    final_name,
    group_io,
    mark_built,
)
from .instance_transform import INSTANCE_TAG, Chain, chain_identity, chain_transform
from .material_sockets import PARAMETERS, drive_material_sockets, material_sockets
from .node_builder import connect, emit, mix_colors
from .shader_model import COLOR, SUM, chunk_group, light_chunks
from .sources import (
    GEOMETRY_TREE,
    SHADER_TREE,
    LightSource,
    bind_sources,
    light_signature,
    scene_signature,
)

VERTEX_PREFIX = "GL Vertex Model · "
OBJECT_PREFIX = "GL Vertex Object · "
ATTRIBUTE_PREFIX = "GL Attribute Color"
FRONT, BACK = "gl_lighting_color", "gl_lighting_color_back"
# 1 on every face the modifier lit (absent, 0, elsewhere): where a material is shared by
# objects lit per vertex and per pixel, each pixel picks by it.
LIT_PER_VERTEX = "gl_lighting_lit_per_vertex"
Shading = Literal["FLAT", "GOURAUD"]
DOMAIN = {"FLAT": "FACE", "GOURAUD": "CORNER"}
TRANSFORM = "Transform"  # the vertex model's input: the object-to-world matrix it lights at
GEOMETRY = "Geometry"


def slot_attribute(name: str, slot: int) -> str:
    """The colour attribute of instance slot ``slot`` (0: the object where it is itself;
    ``addon/shading/instancers.py``)."""
    return name if slot == 0 else f"{name}_{slot}"


def _digest(identity: object) -> str:
    return hashlib.sha1(repr(identity).encode()).hexdigest()[:6]


def _corner_normal(tree: bpy.types.NodeTree) -> bpy.types.NodeSocket:
    """The normal of a face corner. Blender 5.0's Normal field gives it on the corner domain
    (split and custom normals included); 4.2's gives the face normal there, so on 4.2 a
    smooth face takes its vertices' normals and a flat face its own (sharp edges and custom
    normals are not seen on 4.2)."""
    normal = tree.nodes.new("GeometryNodeInputNormal")
    if bpy.app.version >= (5, 0, 0):
        return normal.outputs[0]
    on_points = tree.nodes.new("GeometryNodeFieldOnDomain")
    on_points.data_type, on_points.domain = "FLOAT_VECTOR", "POINT"
    tree.links.new(normal.outputs[0], on_points.inputs[0])
    smooth = tree.nodes.new("GeometryNodeInputShadeSmooth")
    switch = tree.nodes.new("GeometryNodeSwitch")
    switch.input_type = "VECTOR"
    tree.links.new(smooth.outputs[0], switch.inputs["Switch"])
    tree.links.new(normal.outputs[0], switch.inputs["False"])
    tree.links.new(on_points.outputs[0], switch.inputs["True"])
    for i, node in enumerate((normal, on_points, smooth, switch)):
        node.location = (-1400.0 + 150.0 * i, -500.0)
    return switch.outputs[0]


def _world_surface(tree: bpy.types.NodeTree, shading: Shading,
                   transform: bpy.types.NodeSocket) -> dict[str, object]:
    """World-space position and normal of the evaluated point: the object-to-world
    ``transform`` M for positions, its inverse transpose for normals (so non-uniform and
    negative scale come out right)."""
    position = tree.nodes.new("GeometryNodeInputPosition")
    if shading == "GOURAUD":
        normal = _corner_normal(tree)
    else:
        normal = tree.nodes.new("GeometryNodeInputNormal").outputs[0]
    to_world = tree.nodes.new("FunctionNodeTransformPoint")
    tree.links.new(position.outputs[0], to_world.inputs[0])
    tree.links.new(transform, to_world.inputs[1])
    inverse = tree.nodes.new("FunctionNodeInvertMatrix")
    transpose = tree.nodes.new("FunctionNodeTransposeMatrix")
    tree.links.new(transform, inverse.inputs[0])
    tree.links.new(inverse.outputs[0], transpose.inputs[0])
    normal_to_world = tree.nodes.new("FunctionNodeTransformDirection")
    tree.links.new(normal, normal_to_world.inputs[0])
    tree.links.new(transpose.outputs[0], normal_to_world.inputs[1])
    for i, node in enumerate((position, to_world, inverse, transpose, normal_to_world)):
        node.location = (-1400.0 + 150.0 * (i % 4), 400.0 - 200.0 * (i // 4))
    return {"position": to_world.outputs[0],
            "world_normal": _divided_by_largest_component(tree, normal_to_world.outputs[0])}


def _own_transform(tree: bpy.types.NodeTree) -> bpy.types.NodeSocket:
    """The self object's world matrix."""
    self_object = tree.nodes.new("GeometryNodeSelfObject")
    info = tree.nodes.new("GeometryNodeObjectInfo")
    info.transform_space = "ORIGINAL"
    tree.links.new(self_object.outputs[0], info.inputs["Object"])
    self_object.location, info.location = (-600.0, 300.0), (-400.0, 300.0)
    return info.outputs["Transform"]


def _divided_by_largest_component(tree: bpy.types.NodeTree, vector) -> bpy.types.NodeSocket:
    """v / max|v_i|: the same direction with its largest component ±1, so that NORMALIZE
    neither overflows nor underflows |v|² (an object scaled by 1e-20 along one axis has
    inverse-transpose normals of length 1e20)."""
    absolute = tree.nodes.new("ShaderNodeVectorMath")
    absolute.operation = "ABSOLUTE"
    tree.links.new(vector, absolute.inputs[0])
    separate = tree.nodes.new("ShaderNodeSeparateXYZ")
    tree.links.new(absolute.outputs[0], separate.inputs[0])
    largest = None
    for axis in ("Y", "Z"):
        node = tree.nodes.new("ShaderNodeMath")
        node.operation = "MAXIMUM"
        tree.links.new(largest or separate.outputs["X"], node.inputs[0])
        tree.links.new(separate.outputs[axis], node.inputs[1])
        largest = node.outputs[0]
    inverse = tree.nodes.new("ShaderNodeMath")
    inverse.operation, inverse.inputs[0].default_value = "DIVIDE", 1.0  # 1/0 = 0: stays zero
    tree.links.new(largest, inverse.inputs[1])
    scaled = tree.nodes.new("ShaderNodeVectorMath")
    scaled.operation = "SCALE"
    tree.links.new(vector, scaled.inputs[0])
    tree.links.new(inverse.outputs[0], scaled.inputs["Scale"])
    for i, node in enumerate((absolute, separate, inverse, scaled)):
        node.location = (-1400.0 + 150.0 * i, -800.0)
    return scaled.outputs[0]


def _bounds(tree: bpy.types.NodeTree, geometry: bpy.types.NodeSocket,
            position: bpy.types.NodeSocket) -> dict[str, bpy.types.NodeSocket]:
    """The sphere around the box of the world positions lit: single values, which let the
    terms skip a spot whose cone misses it (``model.cone_reaches_sphere``)."""
    statistic = tree.nodes.new("GeometryNodeAttributeStatistic")
    statistic.data_type, statistic.domain = "FLOAT_VECTOR", "POINT"
    statistic.location = (-1000.0, 800.0)
    tree.links.new(geometry, statistic.inputs["Geometry"])
    enabled = [s for s in statistic.inputs if s.name == "Attribute" and s.enabled]
    tree.links.new(position, enabled[0])
    low, high = input_("min", VECTOR), input_("max", VECTOR)
    sphere = emit(tree, [labelled((low + high) * 0.5, "centre"),
                         labelled(length(high - low) * 0.5, "radius")],
                  {n: next(s for s in statistic.outputs if s.name == n.title() and s.enabled)
                   for n in ("min", "max")}, origin=(-800.0, 800.0))
    return dict(zip((model.BOUNDS_CENTER, model.BOUNDS_RADIUS), sphere.sources, strict=True))


def _select_by_material(tree: bpy.types.NodeTree, colors: list, x: float):
    """One colour per face by its material index (Index Switch), or the only colour."""
    if len(colors) == 1:
        return colors[0]
    switch = tree.nodes.new("GeometryNodeIndexSwitch")
    switch.data_type = "RGBA"
    while len(switch.index_switch_items) < len(colors):  # inputs also hold an empty extend socket
        switch.index_switch_items.new()
    index = tree.nodes.new("GeometryNodeInputMaterialIndex")
    tree.links.new(index.outputs[0], switch.inputs[0])
    for k, color in enumerate(colors):
        connect(tree, color, switch.inputs[k + 1])
    switch.location, index.location = (x, 0.0), (x - 200.0, 200.0)
    return switch.outputs[0]


@labels_scoped
def build_vertex_model(scene: bpy.types.Scene, scene_features: model.SceneFeatures,
                       material_features: model.MaterialFeatures,
                       sources: list[LightSource], shading: Shading,
                       cache: dict[str, bpy.types.NodeTree]) -> bpy.types.NodeTree:
    """The lighting of one kind of material, per vertex (GOURAUD) or face (FLAT), as a
    Geometry Nodes group: material values in, colour fields out (front, and back when
    two-sided). Shared by every object and material with these features, like the shader
    model groups; the per-object wrapper (:func:`build_object_group`) feeds the values.
    The lights are the shader side's chunk and term groups in their geometry copies
    (``shader_model.light_chunks``), chained once per side, so no tree grows with the
    light count; a group built from the same signature is reused."""
    name = (f"{VERTEX_PREFIX}{shading.lower()} · {len(sources)} lights · "
            + _digest((scene.name_full, scene_features, material_features,
                       [(s.object.name_full, s.name, s.mode) for s in sources], shading)))
    signature = repr((scene_signature(scene), scene_features, material_features,
                      [light_signature(s) for s in sources], shading))
    existing = built(name, GEOMETRY_TREE, signature)
    if existing is not None:
        return existing
    chunks = light_chunks(sources, list(range(len(sources))), scene_features,
                          material_features, cache, GEOMETRY_TREE)
    term_inputs = {n for chunk in chunks for _, _, names in chunk for n in names}
    front_n = labelled(normalize(input_("world_normal", VECTOR)), "n")
    sides: list[tuple[str, Expr]] = [(FRONT, front_n)]
    if scene_features.two_sided:
        sides.append((BACK, labelled(-front_n, "−n")))
    position = input_("position", VECTOR)
    if scene_features.local_viewer:
        view = labelled(normalize(input_("eye", VECTOR) - position), "v")
    else:
        view = input_("view_axis", VECTOR)
    base = model.base_color(scene_features, material_features)
    point = {"position": position, "view": view}
    used_point = [n for n in point if n in term_inputs]
    normals = [n for _, n in sides] if "normal" in term_inputs else []
    needed = inputs_of([base, *(point[n] for n in used_point), *normals])
    needed |= {f"m_{n[len('material '):]}" for n in term_inputs if n.startswith("material ")}

    bounded = bool(term_inputs & model.BOUNDS_FIELDS.keys())
    if bounded:
        needed.add("position")
    inputs = [*material_sockets(needed), SocketSpec(TRANSFORM, "matrix", "object to world")]
    if bounded:
        inputs.append(SocketSpec(GEOMETRY, "geometry", "the geometry lit (for its bounds)"))
    tree = ensure_group(name, GEOMETRY_TREE, inputs,
                        [SocketSpec(attribute, "color") for attribute, _ in sides])
    group_in, group_out = group_io(tree, 0.0)
    group_in.location = (-1600.0, 600.0)
    bind: dict[str, object] = {f"m_{spec.name.lower()}": group_in.outputs[spec.name]
                               for spec in inputs if spec.name not in (TRANSFORM, GEOMETRY)}
    if needed & {"position", "world_normal"}:
        bind.update(_world_surface(tree, shading, group_in.outputs[TRANSFORM]))
    bind.update(bind_sources(tree, scene, [], needed, cache))  # the scene's source group
    shared = emit(tree, [base, *(point[n] for n in used_point), *normals], bind,
                  origin=(-400.0, 0.0))
    values = {f"material {n[2:]}": bind[n] for n in needed if n.startswith("m_")}
    values.update(zip(used_point, shared.sources[1:1 + len(used_point)], strict=True))
    if bounded:
        values.update(_bounds(tree, group_in.outputs[GEOMETRY], bind["position"]))
    side_normals = shared.sources[1 + len(used_point):] or [None] * len(sides)
    x = max((n.location.x for n in shared.nodes), default=0.0) + 250.0
    for s, ((attribute, _), normal) in enumerate(zip(sides, side_normals, strict=True)):
        color = shared.sources[0]
        for i, chunk in enumerate(chunks):
            node = tree.nodes.new("GeometryNodeGroup")
            node.node_tree = chunk_group(scene, chunk, cache)
            node.label = ", ".join(source.name for source, _, _ in chunk)
            node.location = (x + 250.0 * i, -300.0 * s)
            for socket in node.inputs:
                connect(tree, color if socket.name == SUM else normal
                        if socket.name == "normal" else values[socket.name], socket)
            color = node.outputs[COLOR]
        if scene_features.clamp:
            color = emit(tree, [model.finished(scene_features, input_("sum", VECTOR))],
                         {"sum": color}, origin=(x + 250.0 * len(chunks), -300.0 * s)).sources[0]
        connect(tree, color, group_out.inputs[attribute])
    group_out.location.x = x + 250.0 * len(chunks) + 500.0
    mark_built(tree, signature)
    return tree


def _lit_by_material(tree: bpy.types.NodeTree,
                     slots: list[tuple[bpy.types.Material | None, bpy.types.NodeTree]],
                     transform: bpy.types.NodeSocket, geometry: bpy.types.NodeSocket,
                     sides: list[str], y: float,
                     fed: list[tuple[bpy.types.Node, bpy.types.Material | None]]
                     ) -> dict[str, list]:
    """Each material slot's vertex model lit at ``transform``: its colour fields per side,
    in slot order. Each node and the material whose live values it is to be fed with go
    to ``fed``."""
    colors: dict[str, list] = {side: [] for side in sides}
    for k, (material, vertex_model) in enumerate(slots):
        node = tree.nodes.new("GeometryNodeGroup")
        node.node_tree, node.location = vertex_model, (0.0, y - 250.0 * k)
        node.label = _label(material)
        tree.links.new(transform, node.inputs[TRANSFORM])
        if GEOMETRY in node.inputs:
            tree.links.new(geometry, node.inputs[GEOMETRY])
        fed.append((node, material))
        for side in sides:
            colors[side].append(node.outputs[side])
    return colors


Slots = list[tuple[bpy.types.Material | None, bpy.types.NodeTree]]


@dataclass
class ObjectGroup:
    """An object group built in this pass: groups that differ from it only in their
    materials' names and values are copies of it, their drivers turned to their materials
    (one data-block copy instead of every node, link and driver)."""

    tree: bpy.types.NodeTree
    slots: Slots
    labelled: list[tuple[str, int]]  # each vertex model node's name and its slot


def _label(material: bpy.types.Material | None) -> str:
    return material.name if material else "GL default material"


def _structure(slots: Slots, shading: Shading, two_sided: bool,
               placements: list[tuple[int, tuple[tuple[str, str], ...]]]) -> object:
    """What an object group is built from but its materials' names and values: for each
    slot its vertex model, which GL values of its material are driven (the others are
    defaults: ``drivers.drives``) and the first slot with the same material."""
    materials = [m for m, _ in slots]
    return (shading, two_sided, tuple(placements), tuple(
        (final_name(g), m and tuple(drives(m, p) for p in PARAMETERS.values()),
         materials.index(m)) for m, g in slots))


def _copy_of(model: ObjectGroup, name: str, slots: Slots) -> bpy.types.NodeTree:
    tree = copy_group(name, model.tree)
    for node_name, k in model.labelled:
        tree.nodes[node_name].label = _label(slots[k][0])
    turned = {m.as_pointer(): material
              for (m, _), (material, _) in zip(model.slots, slots, strict=True) if m is not None}
    for fcurve in tree.animation_data.drivers if tree.animation_data else ():
        for variable in fcurve.driver.variables:
            target = variable.targets[0]
            if target.id is not None and target.id.as_pointer() in turned:
                target.id = turned[target.id.as_pointer()]
    return tree


def build_object_group(slots: Slots, shading: Shading, two_sided: bool,
                       instances: dict[int, Chain],
                       built_before: dict[object, ObjectGroup]) -> bpy.types.NodeTree:
    """The modifier's group for a mesh whose material slots hold ``slots`` (material, its
    vertex model): each slot's model fed with that material's live values (drivers of its
    ``gl_*`` custom properties; None: GL's default material), chosen per face by material
    index, and stored as ``gl_lighting_color`` (and ``_back``), marked ``LIT_PER_VERTEX``;
    lit again for each collection instance (slot s → chain) that draws the object, at the
    transform it draws it with, into the slot's own attributes (:func:`slot_attribute`).
    ``built_before``: this pass's object groups by :func:`_structure`."""
    identity = [(m.name_full if m else None, final_name(g)) for m, g in slots]
    placements = sorted((s, chain_identity(chain)) for s, chain in instances.items())
    name = (f"{OBJECT_PREFIX}{shading.lower()} · {len(slots)} slots · "
            f"{_digest((identity, two_sided, placements))}")
    structure = _structure(slots, shading, two_sided, placements)
    model = built_before.get(structure)
    if model is not None:
        return _copy_of(model, name, slots)
    geometry = SocketSpec("Geometry", "geometry")
    tree = ensure_group(name, GEOMETRY_TREE, [geometry], [geometry])
    group_in, group_out = group_io(tree, 0.0)
    own = _own_transform(tree)
    transforms = {0: own}
    for row, (slot, chain) in enumerate(sorted(instances.items())):
        transforms[slot] = chain_transform(tree, chain, own, (-1200.0, -600.0 * (row + 1)))
    sides = [FRONT, BACK] if two_sided else [FRONT]
    geometry_socket = group_in.outputs["Geometry"]
    fed: list[tuple[bpy.types.Node, bpy.types.Material | None]] = []
    for row, (slot, transform) in enumerate(transforms.items()):
        colors = _lit_by_material(tree, slots, transform, group_in.outputs["Geometry"], sides,
                                  -250.0 * len(slots) * row, fed)
        for s, side in enumerate(sides):
            store = tree.nodes.new("GeometryNodeStoreNamedAttribute")
            store.data_type, store.domain = "FLOAT_COLOR", DOMAIN[shading]
            store.inputs["Name"].default_value = slot_attribute(side, slot)
            store.location = (600.0 + 200.0 * s, -250.0 * len(slots) * row)
            tree.links.new(geometry_socket, store.inputs["Geometry"])
            connect(tree, _select_by_material(tree, colors[side], 400.0),
                    store.inputs["Value"])
            geometry_socket = store.outputs["Geometry"]
    marker = tree.nodes.new("GeometryNodeStoreNamedAttribute")
    marker.data_type, marker.domain = "FLOAT", "FACE"
    marker.inputs["Name"].default_value = LIT_PER_VERTEX
    marker.inputs["Value"].default_value = 1.0
    marker.location = (600.0 + 200.0 * len(sides), 0.0)
    tree.links.new(geometry_socket, marker.inputs["Geometry"])
    tree.links.new(marker.outputs["Geometry"], group_out.inputs["Geometry"])
    group_out.location = (1100.0, 0.0)
    # Drivers last: once a tree has one, Blender takes every edit of it for a change of its
    # output and scans every node tree of the file for its users (measured: an edit costs
    # 2× with 300 other groups in the file).
    for node, material in fed:
        drive_material_sockets(node, material)
    built_before[structure] = ObjectGroup(tree, slots, [(node.name, k % len(slots))
                                                        for k, (node, _) in enumerate(fed)])
    return tree


def _instance_colors(tree: bpy.types.NodeTree, name: str, slots: int,
                     y: float) -> bpy.types.NodeSocket:
    """The stored colour ``name`` of the slot the instancer's tag names (0 where the object
    is drawn itself: the instancer's property falls back to the object's, absent)."""
    own = tree.nodes.new("ShaderNodeAttribute")
    own.attribute_type, own.attribute_name = "GEOMETRY", name
    own.location = (0.0, y)
    color = own.outputs["Color"]
    if not slots:
        return color
    tag = tree.nodes.new("ShaderNodeAttribute")
    tag.attribute_type, tag.attribute_name = "INSTANCER", INSTANCE_TAG
    tag.location = (-200.0, y)
    for slot in range(1, slots + 1):
        stored = tree.nodes.new("ShaderNodeAttribute")
        stored.attribute_type, stored.attribute_name = "GEOMETRY", slot_attribute(name, slot)
        is_slot = tree.nodes.new("ShaderNodeMath")
        is_slot.operation = "COMPARE"
        tree.links.new(tag.outputs["Fac"], is_slot.inputs[0])
        is_slot.inputs[1].default_value, is_slot.inputs[2].default_value = slot, 0.5
        mix = tree.nodes.new("ShaderNodeMix")
        color = mix_colors(tree, mix, is_slot.outputs[0], color, stored.outputs["Color"])
        for i, node in enumerate((stored, is_slot, mix)):
            node.location = (200.0 * slot, y - 150.0 * (i + 1))
    return color


def build_attribute_group(two_sided: bool, instance_slots: int = 0) -> bpy.types.NodeTree:
    """The shader side of GOURAUD/FLAT: the stored colour (of the instance's slot, for
    ``instance_slots`` slots), front or back by facing, and whether the geometry carries it
    (1) or not (0)."""
    name = (ATTRIBUTE_PREFIX + (" · two-sided" if two_sided else "")
            + (f" · {instance_slots} instance slots" if instance_slots else ""))
    tree = ensure_group(name, SHADER_TREE, [], [
        SocketSpec("Color", "color", "GL lit colour"),
        SocketSpec(LIT_PER_VERTEX, "float", "1 where the geometry carries the colour")])
    _, group_out = group_io(tree, 400.0 + 200.0 * instance_slots)
    marker = tree.nodes.new("ShaderNodeAttribute")
    marker.attribute_type, marker.attribute_name = "GEOMETRY", LIT_PER_VERTEX
    marker.location = (0.0, -500.0)
    tree.links.new(marker.outputs["Fac"], group_out.inputs[LIT_PER_VERTEX])
    front = _instance_colors(tree, FRONT, instance_slots, 0.0)
    if not two_sided:
        tree.links.new(front, group_out.inputs["Color"])
        return tree
    back = _instance_colors(tree, BACK, instance_slots, -250.0 - 450.0 * instance_slots)
    geometry = tree.nodes.new("ShaderNodeNewGeometry")
    mix = tree.nodes.new("ShaderNodeMix")
    result = mix_colors(tree, mix, geometry.outputs["Backfacing"], front, back)
    tree.links.new(result, group_out.inputs["Color"])
    geometry.location = (0.0, 250.0)
    mix.location = (220.0 + 200.0 * instance_slots, 0.0)
    return tree
