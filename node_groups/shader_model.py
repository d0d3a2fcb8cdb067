"""Per-pixel (Phong-shaded) model groups: the pruned equation of :mod:`model` as a shader
node group, shared by every material with the same features in the same scene.
"""

from __future__ import annotations

import hashlib

import bpy

from .equation import model, terms
from .equation.expr import VECTOR, Expr, dot, input_, inputs_of, labelled, less_than, normalize
from .group_sockets import SocketSpec, ensure_group, group_io
from .node_builder import connect, emit
from .sources import SHADER_TREE, LightSource, bind_sources

MODEL_PREFIX = "GL Model · "
COLOR = "Color"
FEATURES_KEY = "gl_lighting_features"  # custom property: the features a model group encodes


def _material_sockets(names: set[str]) -> list[SocketSpec]:
    specs = []
    for field, kind in model.MATERIAL_FIELDS.items():
        if f"m_{field}" in names:
            specs.append(SocketSpec(field.capitalize(), "color" if kind == VECTOR else "float",
                                    f"GL_{field.upper()} of the material"))
    return specs


def model_group_name(scene: bpy.types.Scene, scene_features: model.SceneFeatures,
                     material_features: model.MaterialFeatures,
                     sources: list[LightSource]) -> str:
    """A stable name: the same scene, lights and features give the same group."""
    identity = repr((scene.name_full, scene_features, material_features,
                     [s.object.name_full for s in sources], [s.mode for s in sources]))
    digest = hashlib.sha1(identity.encode()).hexdigest()[:6]
    terms_present = "".join(letter for letter, on in (
        ("E", material_features.emission), ("A", material_features.ambient),
        ("D", material_features.diffuse), ("S", material_features.specular)) if on)
    return f"{MODEL_PREFIX}{len(sources)} lights · {terms_present or '-'} · {digest}"


# |Incoming − view axis|² below this: the view is orthographic (its rays are parallel, so
# Incoming is the axis itself, up to rounding); a perspective ray is that close to the axis
# only within 1e-5 rad of the image centre, where both forms below agree anyway.
_PARALLEL_RAYS = 1e-10


def _local_view(position: Expr) -> Expr:
    """The local viewer's v, the unit vector from the point to the eye (§2.12.1), chosen at
    render time for the view that draws: through a perspective view the ray's own direction,
    Geometry > Incoming (exact at any distance from the origin, where eye − P loses the
    hit point's rounding); through an orthographic view, whose rays are all parallel,
    normalize(eye − P) with the eye at the view's position, as GL does."""
    incoming, axis = input_("incoming", VECTOR), input_("view_axis", VECTOR)
    from_eye = normalize(input_("eye", VECTOR) - position)
    offset = incoming - axis
    orthographic = labelled(less_than(dot(offset, offset), _PARALLEL_RAYS), "orthographic")
    return labelled(incoming + (from_eye - incoming) * orthographic, "v")


def build_model_group(scene: bpy.types.Scene, scene_features: model.SceneFeatures,
                      material_features: model.MaterialFeatures,
                      sources: list[LightSource], cache: dict[str, bpy.types.NodeTree]
                      ) -> bpy.types.NodeTree:
    """Get or rebuild the model group for these features. ``cache`` holds the source
    groups already built in this pass."""
    surface = model.Surface()
    raw_normal = input_("raw_normal", VECTOR)
    backfacing = input_("backfacing", "float")
    surface.normal = terms.lighting_normal(raw_normal, backfacing, scene_features.two_sided)
    surface.view = (_local_view(surface.position) if scene_features.local_viewer
                    else input_("view_axis", VECTOR))
    color = model.material_color(scene_features, material_features, surface)
    needed = inputs_of([color])

    inputs = _material_sockets(needed)
    name = model_group_name(scene, scene_features, material_features, sources)
    tree = ensure_group(name, SHADER_TREE, inputs, [SocketSpec(COLOR, "color", "GL lit colour")])
    tree[FEATURES_KEY] = repr((scene_features, material_features))
    group_in, group_out = group_io(tree, 0.0)
    group_in.location = (-600.0, 300.0)
    bind: dict[str, object] = {f"m_{spec.name.lower()}": group_in.outputs[spec.name]
                               for spec in inputs}

    if needed & {"position", "raw_normal", "backfacing", "incoming"}:
        geometry = tree.nodes.new("ShaderNodeNewGeometry")
        geometry.location = (-600.0, 0.0)
        bind.update(position=geometry.outputs["Position"],
                    raw_normal=geometry.outputs["Normal"],
                    backfacing=geometry.outputs["Backfacing"],
                    incoming=geometry.outputs["Incoming"])

    bind.update(bind_sources(tree, scene, sources, needed, cache))

    emitted = emit(tree, [color], bind, origin=(-400.0, 0.0))
    right = max((n.location.x for n in emitted.nodes), default=0.0)
    group_out.location = (right + 250.0, 0.0)
    connect(tree, emitted.sources[0], group_out.inputs[COLOR])
    return tree


def evaluated_node_count(tree: bpy.types.NodeTree, node: bpy.types.Node) -> int:
    """How many nodes the renderer evaluates for ``node``'s result: ``node`` and everything
    linked upstream of it, group nodes expanded through the outputs actually used (an
    unlinked node is never evaluated). Group Input/Output and reroutes are not counted."""
    seen: set[tuple] = set()
    # NodeSocket.links scans every link of the tree on each call: index each tree once.
    links_into: dict[int, dict[tuple[str, str], list]] = {}

    def follow(tree, socket, path) -> None:
        index = links_into.get(tree.as_pointer())
        if index is None:
            index = links_into[tree.as_pointer()] = {}
            for link in tree.links:
                if link.is_valid and not link.is_muted:
                    key = (link.to_node.name, link.to_socket.identifier)
                    index.setdefault(key, []).append(link)
        for link in index.get((socket.node.name, socket.identifier), ()):
            visit(tree, link.from_node, link.from_socket, path)

    def visit(tree, node, out_socket, path) -> None:
        key = (path, node.name, out_socket.identifier if out_socket else "")
        if key in seen:
            return
        seen.add(key)
        if node.bl_idname == "NodeReroute":
            follow(tree, node.inputs[0], path)
        elif node.bl_idname == "NodeGroupInput":
            parent_tree, group_node = path[-1]
            parent_socket = next(s for s in group_node.inputs
                                 if s.identifier == out_socket.identifier)
            follow(parent_tree, parent_socket, path[:-1])
        elif node.bl_idname.endswith("NodeGroup") and node.node_tree is not None:
            inner = node.node_tree
            output = next((n for n in inner.nodes if n.bl_idname == "NodeGroupOutput"
                           and n.is_active_output), None)
            if output is not None:
                socket = next(s for s in output.inputs if s.identifier == out_socket.identifier)
                follow(inner, socket, (*path, (tree, node)))
        else:
            counted.add((tuple(n.name for _, n in path), node.name))
            for socket in node.inputs:
                follow(tree, socket, path)

    counted: set[tuple] = set()
    visit(tree, node, None, ())
    return len(counted)
