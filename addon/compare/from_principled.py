"""GL values from an existing Cycles scene: each material's Principled BSDF gives its GL
diffuse, ambient, specular, shininess and emission through the inverse of the comparison's
mapping (``physical.gl_from_principled``), so that an artist's own scene can be compared."""

from __future__ import annotations

from dataclasses import dataclass, field

import bpy

from ...node_groups.equation import physical
from ..core import ownership
from ..core.reporting import Outcome
from . import pbr

PRINCIPLED = "ShaderNodeBsdfPrincipled"
_PASS_THROUGH = {"NodeReroute"}


@dataclass
class ConversionOutcome(Outcome):
    """What Set From Principled did: the materials it set."""

    materials: list[str] = field(default_factory=list)


def _active_output(material: bpy.types.Material) -> bpy.types.Node | None:
    """The output the user's own shader renders through (as recorded when the GL look is
    applied, which made its own output active)."""
    tree = material.node_tree
    outputs = [n for n in tree.nodes if n.bl_idname == "ShaderNodeOutputMaterial"
               and not ownership.is_owned(material, n) and pbr.NODE_TAG not in n]
    record = material.get(ownership.BACKUP)
    if record is not None:
        names = list(record["active_outputs"])
        return next((n for n in outputs if n.name in names), None)
    return next((n for n in outputs if n.is_active_output), outputs[0] if outputs else None)


def principled_node(material: bpy.types.Material) -> bpy.types.Node | None:
    """The Principled BSDF feeding the active output's Surface (through reroutes), or the
    tree's only Principled BSDF."""
    tree = material.node_tree
    if tree is None:
        return None
    output = _active_output(material)
    if output is not None and output.inputs["Surface"].is_linked:
        node = output.inputs["Surface"].links[0].from_node
        while node.bl_idname in _PASS_THROUGH and node.inputs[0].is_linked:
            node = node.inputs[0].links[0].from_node
        if node.bl_idname == PRINCIPLED:
            return node
    found = [n for n in tree.nodes if n.bl_idname == PRINCIPLED]
    return found[0] if len(found) == 1 else None


def _value(node: bpy.types.Node, name: str, linked: list[str]):
    socket = node.inputs.get(name)
    if socket is None:
        return None
    if socket.is_linked:
        linked.append(name)
    value = socket.default_value
    return tuple(value[:3]) if hasattr(value, "__len__") else float(value)


def gl_values(node: bpy.types.Node) -> tuple[dict[str, object], list[str]]:
    """The GL material values for a Principled BSDF, and the inputs that are linked (their
    unlinked value is used)."""
    linked: list[str] = []
    tint = _value(node, "Specular Tint", linked)
    strength = _value(node, "Emission Strength", linked) or 0.0
    red, green, blue = _value(node, "Emission Color", linked) or (0.0, 0.0, 0.0)
    values = physical.gl_from_principled(
        base_color=_value(node, "Base Color", linked),
        metallic=_value(node, "Metallic", linked),
        roughness=_value(node, "Roughness", linked),
        ior=_value(node, "IOR", linked) or 1.5,
        ior_level=_value(node, "Specular IOR Level", linked) or 0.5,
        tint=tint if isinstance(tint, tuple) else (1.0, 1.0, 1.0),
        emission=(red * strength, green * strength, blue * strength),
    )
    return values, linked


def set_from_principled(materials: list[bpy.types.Material]) -> ConversionOutcome:
    outcome = ConversionOutcome()
    for material in materials:
        node = principled_node(material)
        if node is None:
            outcome.skipped.append(f"'{material.name}' has no Principled BSDF feeding its "
                                   "output")
            continue
        values, linked = gl_values(node)
        settings = material.gl_lighting
        for name, value in values.items():
            setattr(settings, name, value)
        if linked:
            outcome.warnings.append(f"'{material.name}': {', '.join(linked)} "
                                    f"{'is' if len(linked) == 1 else 'are'} linked; the "
                                    "socket's own value was used")
        outcome.materials.append(material.name)
    return outcome


def physical_lights(scene: bpy.types.Scene) -> int:
    """Switch the scene's point, spot and sun lights to 'PHYSICAL'; how many changed."""
    changed = 0
    for light in {o.data.as_pointer(): o.data for o in scene.objects
                  if o.type == "LIGHT" and o.data.type in {"POINT", "SPOT", "SUN"}}.values():
        if light.gl_lighting.mode != "PHYSICAL":
            light.gl_lighting.mode = "PHYSICAL"
            changed += 1
    return changed
