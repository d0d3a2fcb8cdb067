"""The GL look of a scene: apply it to objects, update it in place, revert it.

Data flows one way: Blender data -> ``scene_reader`` (plain features) -> ``node_groups``
(model, source and shader groups) -> ``material_tree`` (the material's own tree).
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable
from dataclasses import dataclass, field, replace
from typing import cast

import bpy

from ...node_groups import group_sockets
from ...node_groups.equation.model import MaterialFeatures
from ...node_groups.equation.parameters import (
    LIGHT_PARAMETERS,
    MATERIAL_PARAMETERS,
    SCENE_PARAMETERS,
    Parameter,
)
from ...node_groups.geometry_model import (
    ATTRIBUTE_PREFIX,
    OBJECT_PREFIX,
    VERTEX_PREFIX,
    ObjectGroup,
    Shading,
    build_attribute_group,
    build_object_group,
    build_vertex_model,
)
from ...node_groups.instance_transform import chain_identity
from ...node_groups.shader_model import CHUNK_PREFIX, MODEL_PREFIX, TERM_PREFIX, build_model_group
from ...node_groups.sources import LIGHT_PREFIX, SCENE_PREFIX
from ..core import baked_data, ownership, scene_reader, stepped, storage
from ..core.reporting import Outcome
from ..core.scene_reader import PER_VERTEX_TYPES, SURFACE_TYPES
from ..passes import aovs
from ..shading import eevee_normals, instancers, vertex_shading
from . import culling, legacy_looks, material_tree


class LookError(Exception):
    """The GL look cannot be applied as asked; nothing was changed."""


# The progress bar's weights of Apply's steps, in units of one light's nodes in a group:
# building a model group or vertex model costs about 3 ms per light and 10 to 20 ms besides
# (measured at 8 and 32 lights; less where it finds the lights' term groups built), an
# object's group about 2 ms per material slot, a step whose groups are built 3 to 30 µs.
GROUP_WEIGHT = 5.0
SLOT_WEIGHT = 0.7
STEP_WEIGHT = 0.002

# Lights one material may hold with term passes on and still fit Cycles' SVM stack, measured
# with every term on (tests/passes/test_term_passes.py): 32 fit, 40 do not. Without passes 128 fit.
TERM_PASS_LIGHTS = 32


@dataclass
class LookOutcome(Outcome):
    """What apply, update or revert did: the materials and the number of objects."""

    materials: list[str] = field(default_factory=list)
    objects: int = 0

    def summary(self, verb: str) -> str:
        text = f"GL Lighting: {verb} {len(self.materials)} material(s) on {self.objects} object(s)"
        if self.skipped:
            text += f"; skipped {len(self.skipped)}"
        return text


# Types that draw nothing the look could light, passed over without a word.
_NOT_DRAWN = frozenset({"LIGHT", "CAMERA", "EMPTY", "LIGHT_PROBE", "SPEAKER", "ARMATURE",
                        "LATTICE"})
OBJECT_FLAG = ownership.OBJECT_FLAG
_TYPE_NAMES = {"GPENCIL": "grease pencil", "GREASEPENCIL": "grease pencil",
               "POINTCLOUD": "point cloud", "CURVES": "hair curves"}


def _collect(scene: bpy.types.Scene, objects: Iterable[bpy.types.Object], report: LookOutcome
             ) -> tuple[list[bpy.types.Material], list[bpy.types.Object]]:
    """The editable materials of the given objects, and the objects that get the GL look;
    everything else is reported (object types that cannot take the look in one line)."""
    materials: dict[str, bpy.types.Material] = {}
    lit: list[bpy.types.Object] = []
    refused: list[str] = []
    for obj in objects:
        if obj.type not in SURFACE_TYPES:
            if obj.type not in _NOT_DRAWN:
                refused.append(f"'{obj.name}' ({_TYPE_NAMES.get(obj.type, obj.type.lower())})")
            continue
        slots = [slot.material for slot in obj.material_slots]
        if not any(slots):
            report.skipped.append(f"'{obj.name}' has no material: add one to give it the "
                                  "GL look")
            continue
        editable = []
        for material in filter(None, slots):
            try:
                ownership.check_editable(material)
                _check_owner(scene, material)
            except ownership.MaterialSkipped as error:
                report.skipped.append(str(error))
                continue
            editable.append(material)
            materials[material.name_full] = material
        if editable:
            lit.append(obj)
    if refused:
        report.skipped.append(f"{', '.join(refused)}: no surface the GL look can shade "
                              "(it lights meshes, curves, text, surfaces and metaballs); "
                              "left as they are")
    report.objects = len(lit)
    report.skipped = list(dict.fromkeys(report.skipped))  # a shared material: once
    return list(materials.values()), lit


def _refuse_foreign_groups() -> None:
    """A user's group under one of our names would be emptied, rebuilt or deleted."""
    clashing = [tree.name for tree in bpy.data.node_groups
                if tree.name.startswith(GL_GROUP_PREFIXES) and tree.library is None
                and not group_sockets.is_generated(tree)]
    if clashing:
        raise LookError(f"Node group(s) {', '.join(map(repr, clashing))} are named like GL "
                        "Lighting's own groups but are not: rename them")


def _check_owner(scene: bpy.types.Scene, material: bpy.types.Material) -> None:
    """A material carries one scene's look (its drivers read that scene's lights)."""
    owner = ownership.owner(material)
    if owner is not None and owner != scene and owner.gl_lighting.is_applied:
        raise ownership.MaterialSkipped(
            f"material '{material.name}' has the GL look of scene '{owner.name}' and renders "
            f"with its lights in every scene: revert it there, or give the objects of "
            f"'{scene.name}' a copy of the material")


def instanced_objects(scene: bpy.types.Scene) -> set[int]:
    """Objects (as pointers) the scene draws as instances: of collections, of Geometry Nodes
    or particles. They are drawn elsewhere than where they are, so culling, which bounds
    the objects where they are, leaves their materials alone."""
    shown = scene_reader.scene_objects(scene)
    collections = [o.instance_collection for o in shown
                   if o.instance_type == "COLLECTION" and o.instance_collection is not None]
    found = {obj.as_pointer() for c in collections for obj in c.all_objects}
    # Walking the depsgraph's instances costs about 0.5 ms per object: only when something
    # shown can make instances other than of a collection.
    if scene == bpy.context.scene and any(map(instancers.makes_instances, shown)):
        depsgraph = bpy.context.evaluated_depsgraph_get()
        found |= {instance.object.original.as_pointer()
                  for instance in depsgraph.object_instances
                  if instance.is_instance
                  and instance.object.original != instance.parent.original}
    return found


@dataclass
class ShadingPlan:
    shadings: dict[str, str]  # object → FLAT, GOURAUD or PHONG
    reasons: list[str]  # where FLAT/GOURAUD cannot be had, why it is lit per pixel instead
    placement: instancers.Placement  # the collection instances that draw the per-vertex ones


def shading_plan(scene: bpy.types.Scene, objects: Iterable[bpy.types.Object]) -> ShadingPlan:
    """Each object's shading (its own, or the scene's), and where FLAT/GOURAUD cannot be
    had, why it is lit per pixel instead."""
    objects = list(objects)
    shadings, reasons = {}, []
    for obj in objects:
        shading = obj.gl_lighting.shading
        if shading == "SCENE":
            shading = scene.gl_lighting.shading
        if shading != "PHONG" and obj.type not in PER_VERTEX_TYPES:
            reasons.append(f"'{obj.name}' (a {obj.type.lower()} takes no Geometry Nodes "
                           "modifier)")
            shading = "PHONG"
        shadings[obj.name_full] = shading
    placement = instancers.place(scene, [o for o in objects
                                         if shadings[o.name_full] != "PHONG"])
    for obj in objects:
        reason = placement.unplaced.get(obj.as_pointer())
        if reason is not None:
            reasons.append(f"'{obj.name}' ({reason})")
            shadings[obj.name_full] = "PHONG"
    return ShadingPlan(shadings, reasons, placement)


def object_shadings(scene: bpy.types.Scene, objects: Iterable[bpy.types.Object]
                    ) -> tuple[dict[str, str], list[str]]:
    decided = shading_plan(scene, objects)
    return decided.shadings, decided.reasons


CREATED = "gl_lighting_created"  # custom property: the GL values apply created on this ID


def _ensure_values(scene: bpy.types.Scene, reading: scene_reader.SceneReading) -> None:
    """The custom properties the drivers read must exist before a driver reads them. Which
    ones this creates is recorded on the data-block itself (so a rename keeps the record),
    for revert to take them away again."""
    owners: list[tuple[bpy.types.ID, tuple[Parameter, ...]]] = [(scene, SCENE_PARAMETERS)]
    owners += [(source.object.data, LIGHT_PARAMETERS) for source in reading.sources]
    for id_, parameters in owners:
        if id_.library is not None:  # nothing written here is saved (drive_gl_value)
            continue
        created = [p.key for p in parameters if storage.ensure(id_, p)]
        if created:
            id_[CREATED] = sorted({*id_.get(CREATED, ()), *created})


def unreadable_values(scene: bpy.types.Scene, reading: scene_reader.SceneReading,
                      materials: list[bpy.types.Material]) -> list[str]:
    """One message per GL custom property whose raw value is not of its type (edited by
    hand or by a script): the look uses the default there (``drivers.drive_gl_value``)."""
    owners: list[tuple[bpy.types.ID, tuple[Parameter, ...]]] = [(scene, SCENE_PARAMETERS)]
    owners += [(source.object.data, LIGHT_PARAMETERS) for source in reading.sources]
    owners += [(material, MATERIAL_PARAMETERS) for material in materials]
    return [message for id_, parameters in owners for parameter in parameters
            if (message := storage.problem(id_, parameter))]


def _lights_of_other_applied_scenes(scene: bpy.types.Scene) -> set[int]:
    return {obj.data.as_pointer() for other in bpy.data.scenes
            if other != scene and other.gl_lighting.is_applied
            for obj in [*scene_reader.gl_light_objects(other),
                        *(i.light for i in scene_reader.instanced_lights(other))]}


def _remove_created_values(scene: bpy.types.Scene) -> None:
    """Drop the GL values apply created, unless the user changed them since or another
    applied scene still reads them."""
    keep = _lights_of_other_applied_scenes(scene)
    owners: list[tuple[bpy.types.ID, tuple[Parameter, ...]]] = [(scene, SCENE_PARAMETERS)]
    owners += [(light, LIGHT_PARAMETERS) for light in bpy.data.lights
               if CREATED in light and light.as_pointer() not in keep and light.library is None]
    for id_, parameters in owners:
        created = set(id_.get(CREATED, ()))
        for parameter in parameters:
            if parameter.key in created and storage.is_default(id_, parameter):
                id_.pop(parameter.key, None)
        id_.pop(CREATED, None)


def _users(objects: Iterable[bpy.types.Object]) -> dict[str, list[bpy.types.Object]]:
    users: dict[str, list[bpy.types.Object]] = {}
    for obj in objects:
        for slot in obj.material_slots:
            if slot.material is not None:
                users.setdefault(slot.material.name_full, []).append(obj)
    return users


def tree_contents(scene: bpy.types.Scene, reading: scene_reader.SceneReading,
         materials: list[bpy.types.Material], objects: list[bpy.types.Object],
         shadings: dict[str, str]) -> dict[str, tuple[MaterialFeatures, frozenset[int]]]:
    """What each material's tree holds: its features and, for its users lit per pixel, the
    lights culled from it (``addon/look/culling.py``; never for instanced objects, whose
    instances are elsewhere)."""
    settings = scene.gl_lighting
    users = _users(objects)
    instanced = instanced_objects(scene) if settings.prune else set()
    jobs: list[tuple[bpy.types.Material, list[bpy.types.Object]]] = []
    for material in materials:
        per_pixel = [o for o in users.get(material.name_full, [])
                     if shadings[o.name_full] == "PHONG"]
        if per_pixel and settings.prune and not any(o.as_pointer() in instanced
                                                    for o in per_pixel):
            jobs.append((material, per_pixel))
    dropped = dict(zip((m.name_full for m, _ in jobs),
                       culling.culled(reading, jobs, settings.tolerance), strict=True))
    return {m.name_full: (scene_reader.material_features(m, settings.prune),
                          dropped.get(m.name_full, frozenset())) for m in materials}


def with_users_elsewhere(materials: list[bpy.types.Material],
                          objects: list[bpy.types.Object]) -> set[str]:
    """Materials also used by objects that do not get the look (they keep the user's
    shader)."""
    lit = {o.as_pointer() for o in objects}
    wanted = {m.name_full for m in materials}
    return {name for obj in bpy.data.objects if obj.as_pointer() not in lit
            for name in (s.material.name_full for s in getattr(obj, "material_slots", ())
                         if s.material is not None) if name in wanted}


class Build:
    """One pass of the look over ``materials`` and ``objects`` (a :class:`stepped.Job`):
    each :meth:`step` builds the groups of one material or object, into new groups or fresh
    copies of the groups in use (``group_sockets.ensure_group``), so nothing the file shows
    changes; :meth:`write` puts them into the materials and modifiers; :meth:`cancel` removes
    what the steps built, and takes back ``taken_up`` (the take-up of a 0.1.0 look this
    pass needed). Refused (LookError, nothing changed) when one of the user's groups
    carries one of our names."""

    def __init__(self, scene: bpy.types.Scene, materials: list[bpy.types.Material],
                 objects: list[bpy.types.Object], report: LookOutcome,
                 applying: bool = False, taken_up: legacy_looks.TakeUp | None = None) -> None:
        _refuse_foreign_groups()
        self.scene, self.materials, self.objects, self.report = scene, materials, objects, report
        self.applying = applying  # write also marks the scene applied
        self.taken_up = taken_up
        self._before = {tree.as_pointer() for tree in bpy.data.node_groups}
        self.reading = reading = scene_reader.read_scene(scene)
        report.warnings += reading.warnings + unreadable_values(scene, reading, materials)
        decided = shading_plan(scene, objects)
        self.shadings, reasons, self.placement = (decided.shadings, decided.reasons,
                                                  decided.placement)
        if reasons:
            report.warnings.append("GL Lighting: lit per pixel instead of per vertex or face: "
                                   + ", ".join(reasons))
        report.warnings += [f"'{name}' is also drawn as Geometry Nodes, particle, vertex or "
                            "face instances, which the GL look does not follow: those "
                            "instances light nothing" for name in self.placement.unfollowed_lights]
        self.term_passes = scene.gl_lighting.term_passes
        per_vertex = sorted(o.name for o in objects if self.shadings[o.name_full] != "PHONG")
        if self.term_passes and per_vertex:
            report.warnings.append("Term passes are written by objects lit per pixel only, "
                                   "not by " + ", ".join(f"'{name}'" for name in per_vertex))
        self.cache: dict[str, bpy.types.NodeTree] = {}
        self.planned = tree_contents(scene, reading, materials, objects, self.shadings)
        self.features = {name: f for name, (f, _) in self.planned.items()}
        self.users = _users(objects)
        self.shared = with_users_elsewhere(materials, objects)
        self.models: dict[object, bpy.types.NodeTree] = {}
        self.vertex_models: dict[tuple[MaterialFeatures, str], bpy.types.NodeTree] = {}
        self.attribute_groups: dict[tuple[bool, int], bpy.types.NodeTree] = {}
        self.material_groups: list[tuple[bpy.types.Material, bpy.types.NodeTree | None,
                                         bpy.types.NodeTree | None]] = []
        self.object_groups: list[tuple[bpy.types.Object, bpy.types.NodeTree | None]] = []
        self.object_group_models: dict[object, ObjectGroup] = {}
        self.done = 0
        # Each object's shading and, lit per vertex or face, its slots' features and the key
        # of its group.
        self.object_plans = [self._object_plan(o, self.shadings[o.name_full]) for o in objects]
        self.weights = self._step_weights()
        self._work, self._work_done = sum(self.weights), 0.0

    @property
    def total(self) -> int:
        return len(self.materials) + len(self.objects)

    @property
    def share_done(self) -> float:
        return self._work_done / self._work if self._work else 1.0

    def _step_weights(self) -> list[float]:
        """Each step's work, in units of one light's nodes: a step that builds a group no
        earlier step built weighs it (a model group or vertex model by its lights, an
        object's group by its slots), any other next to nothing (the steps' caches hit)."""
        built: set[object] = set()
        lights = len(self.reading.sources)

        def first(key: object, weight: float) -> float:
            if key in built:
                return 0.0
            built.add(key)
            return weight

        weights = []
        for material in self.materials:
            weight = STEP_WEIGHT
            if "PHONG" in self._modes(material):
                features, dropped = self.planned[material.name_full]
                weight += first(("model", features, dropped),
                                GROUP_WEIGHT + lights - len(dropped))
            weights.append(weight)
        for shading, slots, group in self.object_plans:
            weight = STEP_WEIGHT
            if slots:
                weight += sum(first(("vertex", features, shading), GROUP_WEIGHT + lights)
                              for _, features in slots)
                weight += first(group, SLOT_WEIGHT * len(slots))
            weights.append(weight)
        return weights

    @property
    def next_name(self) -> str:
        if self.done >= self.total:
            return ""
        if self.done < len(self.materials):
            return self.materials[self.done].name
        return self.objects[self.done - len(self.materials)].name

    def step(self) -> bool:
        """Build the groups of the next material, then of the next object; False once all
        are built."""
        if self.done == self.total:
            return False
        if self.done < len(self.materials):
            self._material_step(self.materials[self.done])
        else:
            index = self.done - len(self.materials)
            self._object_step(self.objects[index], *self.object_plans[index])
        self._work_done += self.weights[self.done]
        self.done += 1
        return self.done < self.total

    def _modes(self, material: bpy.types.Material) -> set[str]:
        return {self.shadings[o.name_full] for o in self.users.get(material.name_full, [])}

    def _slot_features(self, obj: bpy.types.Object
                       ) -> list[tuple[bpy.types.Material | None, MaterialFeatures]]:
        """Each slot's material and its features; slots without an editable material light
        with GL's default material."""
        return [(m, self.features[m.name_full]) if m is not None and m.name_full in self.features
                else (None, scene_reader.default_material_features())
                for m in (slot.material for slot in obj.material_slots)]

    def _material_step(self, material: bpy.types.Material) -> None:
        modes = self._modes(material)
        model = None
        if "PHONG" in modes:
            key = self.planned[material.name_full]
            if key not in self.models:
                self.models[key] = self._model_group(material, *key)
            model = self.models[key]
        vertex = None
        if modes - {"PHONG"}:
            users = self.users.get(material.name_full, [])
            instance_slots = max((max(self.placement.slots(o), default=0) for o in users),
                                 default=0)
            kind = (self.reading.features.two_sided, instance_slots)
            if kind not in self.attribute_groups:
                self.attribute_groups[kind] = build_attribute_group(*kind)
            vertex = self.attribute_groups[kind]
        self.material_groups.append((material, model, vertex))

    def _model_group(self, material: bpy.types.Material, material_features: MaterialFeatures,
                     dropped: frozenset[int]) -> bpy.types.NodeTree:
        sources = self.reading.sources
        slots = [i for i in range(len(sources)) if i not in dropped]
        kept = [sources[i] for i in slots]
        lit = replace(self.reading.features, lights=tuple(s.features for s in kept))
        if self.term_passes and len(kept) > TERM_PASS_LIGHTS:
            self.report.warnings.append(
                f"'{material.name}': {len(kept)} lights with term passes on: Cycles may run "
                f"out of shader stack above {TERM_PASS_LIGHTS} (measured: 40 overflow) and "
                "render the material wrong; turn the passes off, or raise the tolerance so "
                "that culling drops lights")
        return build_model_group(self.scene, lit, material_features, kept, self.cache, slots,
                                 self.term_passes)

    def _vertex_model(self, material_features: MaterialFeatures, shading: Shading
                      ) -> bpy.types.NodeTree:
        key = (material_features, shading)
        if key not in self.vertex_models:
            self.vertex_models[key] = build_vertex_model(
                self.scene, self.reading.features, material_features, self.reading.sources,
                shading, self.cache)
        return self.vertex_models[key]

    def _object_plan(self, obj: bpy.types.Object, shading: str
                     ) -> tuple[str, list[tuple[bpy.types.Material | None, MaterialFeatures]],
                                str]:
        """(shading, each slot's material and features, the key of the object's group: its
        slots, their vertex models (one per features and shading) and the instances that
        draw it); lit per pixel, no slots and no key."""
        if shading == "PHONG":
            return shading, [], ""
        slots = self._slot_features(obj)
        return shading, slots, repr((
            [(m.name_full if m else None, features) for m, features in slots], shading,
            [(s, chain_identity(chain)) for s, chain in sorted(self.placement.slots(obj).items())]))

    def _object_step(self, obj: bpy.types.Object, shading: str,
                     slot_features: list[tuple[bpy.types.Material | None, MaterialFeatures]],
                     key: str) -> None:
        if shading == "PHONG":
            self.object_groups.append((obj, None))
            return
        if key not in self.cache:
            mode = cast(Shading, shading)  # not PHONG: FLAT or GOURAUD
            slots = [(m, self._vertex_model(features, mode)) for m, features in slot_features]
            self.cache[key] = build_object_group(slots, mode, self.reading.features.two_sided,
                                                 self.placement.slots(obj),
                                                 self.object_group_models)
        self.object_groups.append((obj, self.cache[key]))

    def cancel(self) -> None:
        """Remove every group the steps made (the fresh copies and the new ones), then undo
        the take-up (which marked 0.1.0's groups generated)."""
        group_sockets.abandon_rebuilds()
        bpy.data.batch_remove([tree for tree in bpy.data.node_groups
                               if tree.as_pointer() not in self._before
                               and group_sockets.is_generated(tree)])
        if self.taken_up is not None:
            self.taken_up.undo()

    def write(self) -> LookOutcome:
        """Build what is left, then give the materials and objects their groups."""
        try:
            while self.step():
                pass
            _ensure_values(self.scene, self.reading)
            instancers.tag(self.scene, self.placement,
                           _shown_by_other_applied_scenes(self.scene))
            for material, model, vertex in self.material_groups:
                material_tree.apply(material, self.scene, model, vertex,
                                    material.name_full in self.shared)
            for obj, group in self.object_groups:
                obj[OBJECT_FLAG] = 1.0
                if group is None:
                    vertex_shading.remove_modifier(obj)
                else:
                    vertex_shading.ensure_modifier(obj, group)
            _take_off_undrawn(self.scene)
        except BaseException:
            group_sockets.abandon_rebuilds()
            raise
        self.report.materials += [m.name for m in self.materials]
        group_sockets.finish_rebuilds(unused_groups)
        aovs.update(self.scene, applied=True)
        if self.applying:
            eevee_normals.turn_on(self.scene)
            self.scene.gl_lighting.is_applied = True
        return self.report


def start_apply(scene: bpy.types.Scene, objects: Iterable[bpy.types.Object] | None = None
                ) -> Build:
    """The pass that gives the objects (default: every object of the scene; a collection
    instance: the objects it draws) the GL look; objects that have it already keep it
    (Apply to Selected adds to them). A look of GL
    Lighting 0.1.0 is taken up first (``legacy_looks``), and taken back if the pass is
    refused or cancelled."""
    taken_up = legacy_looks.take_up(scene)
    try:
        report = LookOutcome()
        candidates = scene_reader.drawn_objects(scene.objects if objects is None else objects)
        materials, lit = _collect(scene, candidates, report)
        if not materials:
            raise LookError("Nothing to light: " + ("; ".join(report.skipped) or (
                "the scene has no objects with a surface" if objects is None
                else "none of the given objects has a surface or draws one")))
        _note_other_scenes(scene, lit, report)
        earlier_materials, earlier = applied_objects(scene)
        materials += [m for m in earlier_materials if m not in materials]
        lit_pointers = {o.as_pointer() for o in lit}
        return Build(scene, materials,
                     lit + [o for o in earlier if o.as_pointer() not in lit_pointers], report,
                     applying=True, taken_up=taken_up)
    except BaseException:
        taken_up.undo()
        raise


def apply(scene: bpy.types.Scene, objects: Iterable[bpy.types.Object] | None = None,
          progress: stepped.Progress | None = None) -> LookOutcome:
    """Give the objects (default: every object of the scene) the GL look (see
    :func:`start_apply`); ``progress`` as for ``stepped.run``."""
    return stepped.run(start_apply(scene, objects), progress)


def _note_other_scenes(scene: bpy.types.Scene, objects: list[bpy.types.Object],
                       report: LookOutcome) -> None:
    """An object is one object in every scene it is linked into: its look (and the lights
    that light it) is this scene's there too. Said once, naming them."""
    others_of: dict[int, list[str]] = {}  # Object.users_scene scans every scene per object
    for other in bpy.data.scenes:
        if other != scene:
            for obj in scene_reader.scene_objects(other):  # its collection instances too
                others_of.setdefault(obj.as_pointer(), []).append(f"'{other.name}'")
    elsewhere = []
    for obj in objects:
        others = others_of.get(obj.as_pointer())
        if others:
            elsewhere.append(f"'{obj.name}' (also in {', '.join(others)})")
    if elsewhere:
        report.warnings.append("GL Lighting: these objects show this scene's look, lit by its "
                               "lights, in their other scenes too: " + ", ".join(elsewhere))


def applied_objects(scene: bpy.types.Scene) -> tuple[list[bpy.types.Material],
                                                   list[bpy.types.Object]]:
    """Materials that carry this scene's GL look, and the scene's objects that have it."""
    seen: dict[str, bpy.types.Material] = {}
    objects = []
    for obj in scene_reader.scene_objects(scene):
        if OBJECT_FLAG not in obj or obj.type not in SURFACE_TYPES:
            continue
        applied = [slot.material for slot in obj.material_slots
                   if slot.material is not None
                   and ownership.owner(slot.material) == scene]
        if applied:
            objects.append(obj)
        seen.update((m.name_full, m) for m in applied)
    return list(seen.values()), objects


def applied_materials(scene: bpy.types.Scene) -> list[bpy.types.Material]:
    return applied_objects(scene)[0]


def update(scene: bpy.types.Scene) -> LookOutcome:
    """Rebuild the GL trees of the scene's applied materials in place (lights or features
    changed, objects no longer drawn)."""
    materials, objects = applied_objects(scene)
    if materials:
        return stepped.run(Build(scene, materials, objects, LookOutcome()))
    _take_off_undrawn(scene)
    instancers.tag(scene, instancers.Placement(), _shown_by_other_applied_scenes(scene))
    remove_unused_groups()
    return LookOutcome()


def _take_off_undrawn(scene: bpy.types.Scene) -> None:
    """Objects neither ``scene`` nor another applied scene draws any more (their collection
    deleted, or unlinked from the Empties) lose what holds only where they were drawn: the
    Flat/Gouraud modifier, whose drivers read the instances that drew them, and a slot tag.
    Their flag and materials stay, so drawn again they get the look back at the next
    update; Revert takes those (``_left_behind``)."""
    marked = [o for o in bpy.data.objects if o.library is None
              and (vertex_shading.RECORD in o or instancers.TAG in o)]
    if not marked:
        return
    drawn = {o.as_pointer() for s in bpy.data.scenes if s == scene or s.gl_lighting.is_applied
             for o in scene_reader.scene_objects(s)}
    for obj in marked:
        if obj.as_pointer() not in drawn:
            vertex_shading.remove_modifier(obj)
            obj.pop(instancers.TAG, None)


def _left_behind(scene: bpy.types.Scene) -> tuple[list[bpy.types.Material],
                                                  list[bpy.types.Object]]:
    """Applied materials, and objects carrying the look's flag or shading modifier, that no
    other applied scene shows: what was swapped off an object, unlinked or orphaned while
    applied."""
    materials: set[int] = set()
    objects: set[int] = set()
    for other in bpy.data.scenes:
        if other != scene and other.gl_lighting.is_applied:
            other_materials, other_objects = applied_objects(other)
            materials.update(m.as_pointer() for m in other_materials)
            objects.update(o.as_pointer() for o in other_objects)
    return ([m for m in bpy.data.materials if m.library is None
             and ownership.is_applied(m) and m.as_pointer() not in materials
             and ownership.owner(m) in (None, scene)],
            [o for o in bpy.data.objects if o.library is None and o.as_pointer() not in objects
             and (OBJECT_FLAG in o or vertex_shading.modifier(o) is not None)])


def revert(scene: bpy.types.Scene, keep_baked: bool = False) -> LookOutcome:
    """Restore every material of the scene as it was before the GL look, and whatever the
    look was given that left the scene since (still applied, shown by no other applied
    scene); remove what bakes made (``keep_baked``: leave it as user data)."""
    legacy_looks.take_up(scene)
    report = LookOutcome()
    materials, objects = applied_objects(scene)
    stray_materials, stray_objects = _left_behind(scene)
    materials += [m for m in stray_materials if m not in materials]
    objects += [o for o in stray_objects if o not in objects]
    report.objects = len(objects)
    baked_data.remove(objects, keep_baked)
    for obj in objects:
        vertex_shading.remove_modifier(obj)
        obj.pop(OBJECT_FLAG, None)
    _untag_instancers(scene)
    for material in materials:
        try:
            material_tree.revert(material)
        except ownership.MaterialSkipped as error:
            report.skipped.append(str(error))
            continue
        report.materials.append(material.name)
    scene.gl_lighting.is_applied = False
    aovs.update(scene, applied=False)
    remove_unused_groups()
    _remove_created_values(scene)
    eevee_normals.restore(scene)
    scene.pop(ownership.INSPECTION_KEY, None)  # an account of the look at a point goes with it
    return report


def _shown_by_other_applied_scenes(scene: bpy.types.Scene) -> set[int]:
    """The objects another applied scene has: their slot tags are that scene's too."""
    return {o.as_pointer() for other in bpy.data.scenes
            if other != scene and other.gl_lighting.is_applied for o in other.objects}


def _untag_instancers(scene: bpy.types.Scene) -> None:
    """The slot tags of every Empty no other applied scene shows."""
    kept = _shown_by_other_applied_scenes(scene)
    instancers.untag(o for o in bpy.data.objects if instancers.TAG in o
                     and o.library is None and o.as_pointer() not in kept)


GL_GROUP_PREFIXES = (MODEL_PREFIX, CHUNK_PREFIX, TERM_PREFIX, LIGHT_PREFIX, SCENE_PREFIX,
                     VERTEX_PREFIX, OBJECT_PREFIX, ATTRIBUTE_PREFIX)


def unused_groups() -> set[bpy.types.NodeTree]:
    """Model and source groups nobody uses any more (a light removed, features changed),
    with the groups only they use (the source groups inside a model group), found at once:
    each removal scans the whole file for users (measured: 1.7 s for the 200 groups a
    switch to Gouraud frees at 128 lights, removed one by one)."""
    ours = [tree for tree in bpy.data.node_groups
            if tree.name.startswith(GL_GROUP_PREFIXES) and tree.library is None
            and group_sockets.is_generated(tree)]
    used_by = {tree.as_pointer(): Counter(node.node_tree.as_pointer() for node in tree.nodes
                                          if getattr(node, "node_tree", None) is not None)
               for tree in ours}
    unused: set[bpy.types.NodeTree] = set()
    freed: Counter[int] = Counter()  # users of each group inside the unused ones
    while True:
        newly = [tree for tree in ours if tree not in unused
                 and tree.users == freed[tree.as_pointer()]]
        if not newly:
            return unused
        unused.update(newly)
        for tree in newly:
            freed.update(used_by[tree.as_pointer()])


def remove_unused_groups() -> None:
    unused = unused_groups()
    if unused:
        bpy.data.batch_remove(list(unused))
