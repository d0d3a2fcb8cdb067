"""Per-material light culling: drop a light from a material's tree where its largest possible
contribution over the bounds of the objects using that material is below the scene's
``tolerance`` — and always where it is exactly 0 (a spot cone that misses them all,
attenuation (0, 0, 0)).

The bound is the light's term of the equation (OpenGL ES 1.1 §2.12.1) evaluated on ranges
(``node_groups/equation/bounds.py``): positions in the box around the objects, every normal
and view direction; so every cosine is at most 1, the attenuation is at most the one at the
box's nearest point and the spot factor is 0 where the cone misses the box. Lights are
dropped cheapest first while the dropped bounds sum to less than the tolerance, so the error
of the whole image stays below it. Anything animated (the light, its data, the material, or
an object using it) is never culled: the bound would not hold on another frame. Nor is
anything whose geometry can change from frame to frame (a modifier, animated shape keys or
mesh data: an armature, a wave, a keyed shape key can carry a surface into a spot's cone at
any frame).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

import bpy
from mathutils import Vector
from numpy.typing import ArrayLike

from ...node_groups.equation import bounds
from ...node_groups.equation.model import LightFeatures, MaterialFeatures, SceneFeatures
from ...node_groups.equation.numpy_shading import Light
from ...node_groups.sources import LightSource
from ..core import scene_reader, scene_values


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


Box = tuple[list[float], list[float]]


def world_box(objects: Iterable[bpy.types.Object]) -> Box | None:
    """The lowest and highest corner of the world-space bounding boxes of the objects."""
    corners = [obj.matrix_world @ Vector(corner) for obj in objects for corner in obj.bound_box]
    if not corners:
        return None
    return ([min(c[i] for c in corners) for i in range(3)],
            [max(c[i] for c in corners) for i in range(3)])


@dataclass(frozen=True)
class LightFacts:
    """What the bound reads of one light, read once per pass rather than once per
    material (the values live in custom properties, which are slow to read)."""

    light: Light  # its features and values, as its source group drives them
    animated: bool


def light_facts(source: LightSource) -> LightFacts:
    return LightFacts(scene_values.light(source),
                      any(map(_animated, (source.object, source.object.data,
                                          *(empty for empty, _ in source.instancers)))))


@dataclass(frozen=True)
class MaterialFacts:
    """What the bound reads of one material, read once for all its lights."""

    features: MaterialFeatures
    values: Mapping[str, ArrayLike]


def material_facts(material: bpy.types.Material) -> MaterialFacts:
    return MaterialFacts(scene_reader.material_features(material),
                         scene_values.material_values(material))


def contribution_bounds(lights: Sequence[LightFacts], material: MaterialFacts,
                        scene: SceneFeatures, box: Box) -> list[float]:
    """The largest value each light can add to any channel of the material within the
    box: the bound of its term of the equation (``bounds.light_term_bounds``, once for all
    the lights of the same features)."""
    return contribution_bounds_per_material(lights, [(material, box)], scene)[0]


def contribution_bounds_per_material(lights: Sequence[LightFacts],
                                     materials: Sequence[tuple[MaterialFacts, Box]],
                                     scene: SceneFeatures) -> list[list[float]]:
    """:func:`contribution_bounds` of several materials, each within its box: one
    evaluation per kind of light and kind of material, not one per material."""
    found = [[0.0] * len(lights) for _ in materials]
    by_features: dict[MaterialFeatures, list[int]] = {}
    for m, (material, _) in enumerate(materials):
        by_features.setdefault(material.features, []).append(m)
    groups: dict[LightFeatures, list[int]] = {}
    for i, facts in enumerate(lights):
        groups.setdefault(facts.light.features, []).append(i)
    for material_features, rows in by_features.items():
        lit = [(materials[m][0].values, *materials[m][1]) for m in rows]
        for features, members in groups.items():
            table = bounds.light_term_bounds_per_material(
                features, material_features, scene, [lights[i].light.values for i in members],
                lit)
            for m, row in zip(rows, table, strict=True):
                for i, bound in zip(members, row, strict=True):
                    found[m][i] = bound
    return found


def culled(reading: scene_reader.SceneReading,
           jobs: Sequence[tuple[bpy.types.Material, list[bpy.types.Object]]],
           tolerance: float) -> list[frozenset[int]]:
    """For each (material, the objects lit per pixel with it), the indices of the lights to
    leave out of the material's tree."""
    if not jobs:
        return []
    facts = [light_facts(s) for s in reading.sources]
    still = [i for i, fact in enumerate(facts) if not fact.animated]
    boxed: list[tuple[int, MaterialFacts, Box]] = []
    for j, (material, objects) in enumerate(jobs):
        if not objects or _animated(material) or any(_animated(o) for o in objects):
            continue
        box = world_box(objects)
        if box is not None:
            boxed.append((j, material_facts(material), box))
    tables = contribution_bounds_per_material([facts[i] for i in still],
                                              [(m, box) for _, m, box in boxed],
                                              reading.features)
    result = [frozenset[int]()] * len(jobs)
    for (j, _, _), table in zip(boxed, tables, strict=True):
        dropped, budget = [], tolerance
        for bound, i in sorted(zip(table, still, strict=True)):
            if bound == 0.0:
                dropped.append(i)
            elif bound < budget:
                dropped.append(i)
                budget -= bound
        result[j] = frozenset(dropped)
    return result


def may_cull_on_move(sources: list[LightSource], tolerance: float) -> bool:
    """Whether moving something can change what is culled (spot cones, or a tolerance)."""
    return tolerance > 0.0 or any(s.object.data.type == "SPOT" for s in sources)
