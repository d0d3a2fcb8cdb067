"""Per-pixel (Phong-shaded) model groups: the pruned equation of :mod:`model` as a shader
node group, shared by every material with the same features in the same scene.
"""

from __future__ import annotations

import hashlib

import bpy

from . import model, terms
from .expr import VECTOR, input_, inputs_of
from .interface import SocketSpec, ensure_group, group_io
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


def model_group_name(scene_features: model.SceneFeatures,
                     material_features: model.MaterialFeatures,
                     sources: list[LightSource]) -> str:
    """A stable name: the same scene, lights and features give the same group."""
    identity = repr((scene_features, material_features, [s.object.name for s in sources],
                     [s.mode for s in sources]))
    digest = hashlib.sha1(identity.encode()).hexdigest()[:6]
    terms_present = "".join(letter for letter, on in (
        ("E", material_features.emission), ("A", material_features.ambient),
        ("D", material_features.diffuse), ("S", material_features.specular)) if on)
    return f"{MODEL_PREFIX}{len(sources)} lights · {terms_present or '-'} · {digest}"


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
    if scene_features.local_viewer:
        surface.view = input_("incoming", VECTOR)
    else:
        surface.view = input_("view_axis", VECTOR)
    color = model.material_color(scene_features, material_features, surface)
    needed = inputs_of([color])

    inputs = _material_sockets(needed)
    name = model_group_name(scene_features, material_features, sources)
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


_NOT_COUNTED = {"NodeGroupInput", "NodeGroupOutput", "NodeFrame", "NodeReroute"}


def node_count(tree: bpy.types.NodeTree) -> int:
    """Nodes evaluated per shading point: group nodes count as the nodes inside them."""
    total = 0
    for node in tree.nodes:
        if node.bl_idname in _NOT_COUNTED:
            continue
        if node.bl_idname == "ShaderNodeGroup" and node.node_tree is not None:
            total += node_count(node.node_tree)
        else:
            total += 1
    return total
