"""The GL look of a scene: apply it to objects, update it in place, revert it.

Data flows one way: Blender data -> ``scene_reader`` (plain features) -> ``node_groups``
(model, source and shader groups) -> ``material_tree`` (the material's own tree).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field, replace

import bpy

from ..node_groups import group_sockets
from ..node_groups.equation.model import MaterialFeatures
from ..node_groups.equation.parameters import LIGHT_PARAMETERS, SCENE_PARAMETERS
from ..node_groups.geometry_model import (
    ATTRIBUTE_PREFIX,
    OBJECT_PREFIX,
    VERTEX_PREFIX,
    build_attribute_group,
    build_object_group,
    build_vertex_model,
)
from ..node_groups.shader_model import MODEL_PREFIX, build_model_group
from ..node_groups.sources import LIGHT_PREFIX, SCENE_PREFIX
from . import (
    baked_data,
    culling,
    eevee_normals,
    material_tree,
    scene_reader,
    storage,
    vertex_shading,
)


class LookError(Exception):
    """The GL look cannot be applied as asked; nothing was changed."""


@dataclass
class Report:
    materials: list[str] = field(default_factory=list)
    objects: int = 0
    skipped: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)

    def summary(self, verb: str) -> str:
        text = f"GL Lighting: {verb} {len(self.materials)} material(s) on {self.objects} object(s)"
        if self.skipped:
            text += f"; skipped {len(self.skipped)}"
        return text


def _collect(objects: Iterable[bpy.types.Object], report: Report
             ) -> tuple[list[bpy.types.Material], list[bpy.types.Object]]:
    """The editable materials of the given mesh objects, and the objects that get the GL
    look; everything else is reported."""
    materials: dict[str, bpy.types.Material] = {}
    lit: list[bpy.types.Object] = []
    for obj in objects:
        if obj.type != "MESH":
            if obj.type not in {"LIGHT", "CAMERA", "EMPTY", "LIGHT_PROBE", "SPEAKER", "ARMATURE",
                                "LATTICE"}:
                report.skipped.append(f"'{obj.name}' is a {obj.type.lower()} object, not a "
                                      "mesh: convert it to a mesh to light it the GL way")
            continue
        slots = [slot.material for slot in obj.material_slots]
        if not any(slots):
            report.skipped.append(f"'{obj.name}' has no material: add one to give it the "
                                  "GL look")
            continue
        editable = []
        for material in filter(None, slots):
            try:
                material_tree.check_editable(material)
            except material_tree.MaterialSkipped as error:
                report.skipped.append(str(error))
                continue
            editable.append(material)
            materials[material.name_full] = material
        if editable:
            lit.append(obj)
    report.objects = len(lit)
    return list(materials.values()), lit


CREATED = "gl_lighting_created"  # custom property: the GL values apply created on this ID


def _ensure_values(scene: bpy.types.Scene, reading: scene_reader.SceneReading) -> None:
    """The custom properties the drivers read must exist before a driver reads them. Which
    ones this creates is recorded on the data-block itself (so a rename keeps the record),
    for revert to take them away again."""
    owners = [(scene, SCENE_PARAMETERS)]
    owners += [(source.object.data, LIGHT_PARAMETERS) for source in reading.sources]
    for id_, parameters in owners:
        created = [p.key for p in parameters if storage.ensure(id_, p)]
        if created:
            id_[CREATED] = sorted({*id_.get(CREATED, ()), *created})


def _lights_of_other_applied_scenes(scene: bpy.types.Scene) -> set[int]:
    return {obj.data.as_pointer() for other in bpy.data.scenes
            if other != scene and other.gl_lighting.is_applied
            for obj in scene_reader.gl_light_objects(other)}


def _remove_created_values(scene: bpy.types.Scene) -> None:
    """Drop the GL values apply created, unless the user changed them since or another
    applied scene still reads them."""
    keep = _lights_of_other_applied_scenes(scene)
    owners = [(scene, SCENE_PARAMETERS)]
    owners += [(light, LIGHT_PARAMETERS) for light in bpy.data.lights
               if CREATED in light and light.as_pointer() not in keep and light.library is None]
    for id_, parameters in owners:
        created = set(id_.get(CREATED, ()))
        for parameter in parameters:
            if parameter.key in created and \
                    storage.get_value(id_, parameter) == parameter.default:
                id_.pop(parameter.key, None)
        id_.pop(CREATED, None)


def plan(scene: bpy.types.Scene, reading: scene_reader.SceneReading,
         materials: list[bpy.types.Material], objects: list[bpy.types.Object]
         ) -> dict[str, tuple[MaterialFeatures, frozenset[int]]]:
    """What each material's tree holds: its features and, under per-pixel shading, the
    lights culled from it (``addon/culling.py``)."""
    settings = scene.gl_lighting
    users: dict[str, list[bpy.types.Object]] = {}
    for obj in objects:
        for slot in obj.material_slots:
            if slot.material is not None:
                users.setdefault(slot.material.name_full, []).append(obj)
    result = {}
    for material in materials:
        features = scene_reader.material_features(material, settings.prune)
        dropped = frozenset()
        if settings.shading == "PHONG" and settings.prune:
            dropped = culling.culled(reading.sources, material,
                                     users.get(material.name_full, []), settings.tolerance)
        result[material.name_full] = (features, dropped)
    return result


def _build(scene: bpy.types.Scene, materials: list[bpy.types.Material],
           objects: list[bpy.types.Object], report: Report) -> None:
    try:
        _build_pass(scene, materials, objects, report)
    except BaseException:
        group_sockets.abandon_rebuilds()
        raise
    group_sockets.finish_rebuilds()
    remove_unused_groups()


def _build_pass(scene: bpy.types.Scene, materials: list[bpy.types.Material],
                objects: list[bpy.types.Object], report: Report) -> None:
    reading = scene_reader.read_scene(scene)
    report.warnings += reading.warnings
    _ensure_values(scene, reading)
    shading = scene.gl_lighting.shading
    cache: dict[str, bpy.types.NodeTree] = {}
    planned = plan(scene, reading, materials, objects)
    features = {name: material_features for name, (material_features, _) in planned.items()}
    if shading == "PHONG":
        models: dict[object, bpy.types.NodeTree] = {}
        for material in materials:
            key = planned[material.name_full]
            if key not in models:
                material_features, dropped = key
                kept = [s for i, s in enumerate(reading.sources) if i not in dropped]
                lit = replace(reading.features,
                                          lights=tuple(s.features for s in kept))
                models[key] = build_model_group(scene, lit, material_features, kept, cache)
            material_tree.apply(material, models[key])
        for obj in objects:
            vertex_shading.remove_modifier(obj)
    else:
        attribute_group = build_attribute_group(reading.features.two_sided)
        for material in materials:
            material_tree.apply(material, attribute_group)
        vertex_models: dict[MaterialFeatures, bpy.types.NodeTree] = {}

        def vertex_model(material_features: MaterialFeatures) -> bpy.types.NodeTree:
            if material_features not in vertex_models:
                vertex_models[material_features] = build_vertex_model(
                    scene, reading.features, material_features, reading.sources, shading,
                    cache)
            return vertex_models[material_features]

        for obj in objects:
            # Slots without an editable material light with GL's default material.
            slots = [(m, vertex_model(features[m.name_full]))
                     if m is not None and m.name_full in features
                     else (None, vertex_model(scene_reader.default_material_features()))
                     for m in (slot.material for slot in obj.material_slots)]
            key = repr([(m.name_full if m else None, group_sockets.final_name(g))
                        for m, g in slots])
            if key not in cache:
                cache[key] = build_object_group(slots, shading, reading.features.two_sided)
            vertex_shading.ensure_modifier(obj, cache[key])
    report.materials += [m.name for m in materials]


def apply(scene: bpy.types.Scene, objects: Iterable[bpy.types.Object] | None = None) -> Report:
    """Give the objects (default: every object of the scene) the GL look."""
    report = Report()
    candidates = scene_reader.scene_objects(scene) if objects is None else objects
    materials, lit = _collect(candidates, report)
    if not materials:
        raise LookError("Nothing to light: " + ("; ".join(report.skipped) or
                                                "the scene has no mesh objects"))
    _build(scene, materials, lit, report)
    eevee_normals.turn_on(scene)
    scene.gl_lighting.is_applied = True
    return report


def applied_objects(scene: bpy.types.Scene) -> tuple[list[bpy.types.Material],
                                                   list[bpy.types.Object]]:
    """Materials of this scene's objects that carry the GL look, and those objects."""
    seen: dict[str, bpy.types.Material] = {}
    objects = []
    for obj in scene_reader.scene_objects(scene):
        applied = [slot.material for slot in getattr(obj, "material_slots", ())
                   if slot.material is not None and material_tree.is_applied(slot.material)]
        if applied and obj.type == "MESH":
            objects.append(obj)
        seen.update((m.name_full, m) for m in applied)
    return list(seen.values()), objects


def applied_materials(scene: bpy.types.Scene) -> list[bpy.types.Material]:
    return applied_objects(scene)[0]


def update(scene: bpy.types.Scene) -> Report:
    """Rebuild the GL trees of the scene's applied materials in place (lights or features
    changed)."""
    report = Report()
    materials, objects = applied_objects(scene)
    if materials:
        _build(scene, materials, objects, report)
    return report


def revert(scene: bpy.types.Scene, keep_baked: bool = False) -> Report:
    """Restore every material of the scene as it was before the GL look, and remove what
    bakes made (``keep_baked``: leave it as user data)."""
    report = Report()
    materials, objects = applied_objects(scene)
    report.objects = len(objects)
    baked_data.remove(objects, keep_baked)
    for obj in objects:
        vertex_shading.remove_modifier(obj)
    for material in materials:
        try:
            material_tree.revert(material)
        except material_tree.MaterialSkipped as error:
            report.skipped.append(str(error))
            continue
        report.materials.append(material.name)
    scene.gl_lighting.is_applied = False
    remove_unused_groups()
    _remove_created_values(scene)
    eevee_normals.restore(scene)
    return report


GL_GROUP_PREFIXES = (MODEL_PREFIX, LIGHT_PREFIX, SCENE_PREFIX, VERTEX_PREFIX, OBJECT_PREFIX,
                     ATTRIBUTE_PREFIX)


def remove_unused_groups() -> None:
    """Model and source groups nobody uses any more (a light removed, features changed)."""
    changed = True
    while changed:  # a model group's removal frees the source groups inside it
        changed = False
        for tree in list(bpy.data.node_groups):
            if tree.name.startswith(GL_GROUP_PREFIXES) and tree.users == 0 \
                    and tree.library is None:
                bpy.data.node_groups.remove(tree)
                changed = True
