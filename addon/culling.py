"""Per-material light culling: drop a light from a material's tree where its largest possible
contribution over the bounds of the objects using that material is below the scene's
``tolerance`` — and always where it is exactly 0 (a spot cone that misses them all,
attenuation (0, 0, 0)).

The bound follows the equation term by term (OpenGL ES 1.1 §2.12.1): every cosine factor is
at most 1, so light i adds at most att_max · spot_max · (a_m·a_i + d_m·d_i + s_m·s_i) to any
channel, with att_max the attenuation at the bounds' nearest point and spot_max the spot
factor at the bounds' point closest to the cone's axis. Lights are dropped cheapest first
while the dropped bounds sum to less than the tolerance, so the error of the whole image
stays below it. Anything animated (the light, its data, the material, or an object using it)
is never culled: the bound would not hold on another frame. Nor is anything whose geometry
can change from frame to frame (a modifier, animated shape keys or mesh data: an armature,
a wave, a keyed shape key can carry a surface into a spot's cone at any frame).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import bpy
from mathutils import Vector

from ..node_groups.equation.parameters import LIGHT_PARAMETERS, MATERIAL_PARAMETERS, by_name
from ..node_groups.equation.physical import gl_color_from_physical
from ..node_groups.sources import LightSource
from . import storage

_LIGHT = by_name(LIGHT_PARAMETERS)
_MATERIAL = by_name(MATERIAL_PARAMETERS)
CONE_MARGIN = 1e-6  # keep a light whose cone touches the bounds within rounding


def _animated(id_: bpy.types.ID | None) -> bool:
    if id_ is None:
        return False
    anim = getattr(id_, "animation_data", None)
    if anim is not None and (anim.action is not None or len(anim.drivers) > 0
                             or len(anim.nla_tracks) > 0):
        return True
    if isinstance(id_, bpy.types.Object):
        return bool(id_.constraints) or _animated(id_.parent) or _may_deform(id_)
    return False


def _may_deform(obj: bpy.types.Object) -> bool:
    """Whether the object's geometry can differ at another frame (any modifier may read
    the time or an animated object; shape keys and mesh data may be keyed or driven)."""
    data = obj.data if isinstance(obj.data, bpy.types.ID) else None
    return bool(obj.modifiers) or _animated(data) or _animated(
        getattr(data, "shape_keys", None))


def world_sphere(objects: Iterable[bpy.types.Object]) -> tuple[Vector, float] | None:
    """A sphere around the world-space bounding boxes of the objects."""
    corners = [obj.matrix_world @ Vector(corner) for obj in objects for corner in obj.bound_box]
    if not corners:
        return None
    low = Vector(tuple(min(c[i] for c in corners) for i in range(3)))
    high = Vector(tuple(max(c[i] for c in corners) for i in range(3)))
    return (low + high) / 2, (high - low).length / 2


@dataclass(frozen=True)
class LightFacts:
    """What the bound reads of one light, read once per pass rather than once per
    material (the values live in custom properties, which are slow to read)."""

    colors: tuple[tuple[float, ...], ...]  # GL ambient, diffuse, specular
    attenuation: tuple[float, float, float] | None  # k_c, k_l, k_q; None for a sun
    spot_exponent: float
    animated: bool


def light_facts(source: LightSource) -> LightFacts:
    light = source.object.data
    if source.mode == "PHYSICAL":
        value = gl_color_from_physical(light.type, tuple(light.color), light.energy,
                                       getattr(light, "exposure", 0.0))
        colors: tuple = ((0.0, 0.0, 0.0), value, value)
        k: tuple | None = (0.0, 0.0, 1.0)
        exponent = 0.0
    else:
        colors = tuple(storage.get_value(light, _LIGHT[n])
                       for n in ("ambient", "diffuse", "specular"))
        k = tuple(storage.get_value(light, _LIGHT[n]) for n in (
            "constant_attenuation", "linear_attenuation", "quadratic_attenuation"))
        exponent = storage.get_value(light, _LIGHT["spot_exponent"])
    return LightFacts(colors, None if light.type == "SUN" else k, exponent,  # type: ignore[arg-type]
                      any(map(_animated, (source.object, light,
                                          *(empty for empty, _ in source.instancers)))))


def _attenuation_max(facts: LightFacts, distance: float) -> float:
    """1 / (k_c + k_l d + k_q d²) at the nearest distance; 0 where GL's denominator is 0
    everywhere (Blender's DIVIDE by 0), infinity where it only vanishes at the light."""
    k = facts.attenuation
    if k is None:
        return 1.0
    if not any(k):
        return 0.0
    denominator = k[0] + k[1] * distance + k[2] * distance * distance
    return math.inf if denominator <= 0.0 else 1.0 / denominator


def _spot_max(source: LightSource, facts: LightFacts, center: Vector, radius: float) -> float:
    """The spot factor's maximum over the sphere (0 where the cone misses it)."""
    light = source.object.data
    if light.type != "SPOT":
        return 1.0
    matrix = source.matrix_world
    to_center = center - matrix.translation
    distance = to_center.length
    if distance <= radius:
        return 1.0
    spot_direction = -(matrix.to_3x3() @ Vector((0.0, 0.0, 1.0)))
    if spot_direction.length == 0.0:
        return 1.0
    cos_center = max(-1.0, min(1.0, to_center.dot(spot_direction.normalized()) / distance))
    angle = max(math.acos(cos_center) - math.asin(radius / distance), 0.0)
    cos_max = math.cos(angle)
    if cos_max < math.cos(light.spot_size / 2) - CONE_MARGIN:
        return 0.0
    exponent = facts.spot_exponent
    return max(cos_max, 0.0) ** exponent if exponent else 1.0


def contribution_bound(source: LightSource, facts: LightFacts, colors: list,
                       center: Vector, radius: float) -> float:
    """The largest value light ``source`` can add to any channel of a material with these
    (ambient, diffuse, specular) colours within the sphere."""
    spot = _spot_max(source, facts, center, radius)
    if spot == 0.0:
        return 0.0
    nearest = max((center - source.matrix_world.translation).length - radius, 0.0)
    att = _attenuation_max(facts, nearest)
    if att == 0.0:
        return 0.0
    # |…|: a light of negative power (Physical) must not raise the budget of the others
    reflected = max(abs(sum(m[c] * lc[c] for m, lc in zip(colors, facts.colors,
                                                          strict=True))) for c in range(3))
    return att * spot * reflected


def material_colors(material: bpy.types.Material) -> list:
    """The material's GL ambient, diffuse and specular colours, as the bound reads them."""
    return [storage.get_value(material, _MATERIAL[n]) for n in ("ambient", "diffuse", "specular")]


def culled(sources: list[LightSource], material: bpy.types.Material,
           objects: list[bpy.types.Object], tolerance: float,
           facts: list[LightFacts] | None = None) -> frozenset[int]:
    """Indices of the lights to leave out of ``material``'s tree. ``facts``: the sources'
    ``light_facts``, when the caller culls many materials."""
    if not objects or _animated(material) or any(_animated(o) for o in objects):
        return frozenset()
    sphere = world_sphere(objects)
    if sphere is None:
        return frozenset()
    facts = facts if facts is not None else [light_facts(s) for s in sources]
    colors = material_colors(material)
    bounds = []
    for i, (source, fact) in enumerate(zip(sources, facts, strict=True)):
        if fact.animated:
            continue
        bounds.append((contribution_bound(source, fact, colors, *sphere), i))
    dropped, budget = [], tolerance
    for bound, i in sorted(bounds):
        if bound == 0.0:
            dropped.append(i)
        elif bound < budget:
            dropped.append(i)
            budget -= bound
    return frozenset(dropped)


def may_cull_on_move(sources: list[LightSource], tolerance: float) -> bool:
    """Whether moving something can change what is culled (spot cones, or a tolerance)."""
    return tolerance > 0.0 or any(s.object.data.type == "SPOT" for s in sources)
