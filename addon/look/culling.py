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

It decides on the scene reading (``core/scene_reading.py``: the lights' and materials' facts,
the objects' boxes and motion) and reads no Blender data itself.
"""

from __future__ import annotations

from collections.abc import Sequence

from ...node_groups.equation import bounds
from ...node_groups.equation.model import LightFeatures, MaterialFeatures, SceneFeatures
from ...node_groups.sources import LightSource
from ..core.scene_reading import Box, LightFacts, MaterialFacts, Motion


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


def union(boxes: Sequence[Box]) -> Box:
    """The box around ``boxes`` (at least one)."""
    return ([min(box[0][i] for box in boxes) for i in range(3)],
            [max(box[1][i] for box in boxes) for i in range(3)])


def culled(lights: Sequence[LightFacts], scene: SceneFeatures,
           jobs: Sequence[tuple[MaterialFacts, Sequence[Motion]]],
           tolerance: float) -> list[frozenset[int]]:
    """For each (material, the motion of the objects lit per pixel with it), the indices of
    the lights to leave out of the material's tree."""
    if not jobs:
        return []
    still = [i for i, fact in enumerate(lights) if not fact.animated]
    boxed: list[tuple[int, MaterialFacts, Box]] = []
    for j, (material, objects) in enumerate(jobs):
        if not objects or material.animated or any(o.animated for o in objects):
            continue
        boxes = [o.box for o in objects if o.box is not None]
        if boxes:
            boxed.append((j, material, union(boxes)))
    tables = contribution_bounds_per_material([lights[i] for i in still],
                                              [(m, box) for _, m, box in boxed], scene)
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
    return tolerance > 0.0 or any(s.features.type == "SPOT" for s in sources)
