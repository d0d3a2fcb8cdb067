"""The GL look of a scene: apply it to objects, update it in place, revert it.

Apply reads, plans, then builds: Blender data -> ``core/scene_reading`` (read once, into
plain records) -> ``plan`` (what each material's tree holds and what each object gets,
decided on the reading alone) -> :class:`Build` (the model, source and vertex groups from
``node_groups``, then ``material_tree``: the material's own tree, and the modifiers).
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
from ...node_groups.shader_model import CHUNK_PREFIX, MODEL_PREFIX, TERM_PREFIX, build_model_group
from ...node_groups.sources import LIGHT_PREFIX, SCENE_PREFIX
from ..core import baked_data, ownership, scene_reader, scene_reading, stepped, storage
from ..core.reporting import Outcome
from ..core.scene_reading import SceneReading
from ..passes import aovs
from ..shading import eevee_normals, instancers, vertex_shading
from . import legacy_looks, material_tree
from .plan import (
    TERM_PASS_LIGHTS,
    LookError,
    LookPlan,
    MaterialPlan,
    ObjectPlan,
    plan_apply,
    plan_update,
)
from .plan import shadings as plan_shadings

__all__ = ["TERM_PASS_LIGHTS", "LookError"]  # re-exported: scripts and tests name them here

GL_GROUP_PREFIXES = (MODEL_PREFIX, CHUNK_PREFIX, TERM_PREFIX, LIGHT_PREFIX, SCENE_PREFIX,
                     VERTEX_PREFIX, OBJECT_PREFIX, ATTRIBUTE_PREFIX)
OBJECT_FLAG = ownership.OBJECT_FLAG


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


def read(scene: bpy.types.Scene, objects: Iterable[bpy.types.Object] | None = None
         ) -> SceneReading:
    """The scene reading a pass of the look plans on."""
    return scene_reading.read(scene, objects, GL_GROUP_PREFIXES)


def instanced_objects(scene: bpy.types.Scene) -> frozenset[int]:
    return scene_reading.instanced_objects(scene)


def object_shadings(scene: bpy.types.Scene, objects: Iterable[bpy.types.Object]
                    ) -> tuple[dict[str, str], list[str]]:
    """Each object's shading (its own, or the scene's), and where FLAT/GOURAUD cannot be
    had, why it is lit per pixel instead."""
    objects = list(objects)
    reading = read(scene, objects)
    wanted = {o.as_pointer() for o in objects}
    found, reasons, _ = plan_shadings(reading, [o for o in reading.objects.asked
                                                if o.pointer in wanted])
    return found, reasons


def plan_of_update(scene: bpy.types.Scene) -> LookPlan:
    """What an update of the scene's look would build (the live rebuild's signature)."""
    return plan_update(read(scene))


CREATED = "gl_lighting_created"  # custom property: the GL values apply created on this ID


def _ensure_values(reading: SceneReading) -> None:
    """The custom properties the drivers read must exist before a driver reads them. Which
    ones this creates is recorded on the data-block itself (so a rename keeps the record),
    for revert to take them away again."""
    owners: list[tuple[bpy.types.ID, tuple[Parameter, ...]]] = [(reading.scene,
                                                                 SCENE_PARAMETERS)]
    owners += [(source.object.data, LIGHT_PARAMETERS) for source in reading.sources]
    for id_, parameters in owners:
        if id_.library is not None:  # nothing written here is saved (drive_gl_value)
            continue
        created = [p.key for p in parameters if storage.ensure(id_, p)]
        if created:
            id_[CREATED] = sorted({*id_.get(CREATED, ()), *created})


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


class Build:
    """One pass of the look as ``planned`` (a :class:`stepped.Job`): each :meth:`step`
    builds the groups of one material or object, into new groups or fresh copies of the
    groups in use (``group_sockets.ensure_group``), so nothing the file shows changes;
    :meth:`write` puts them into the materials and modifiers; :meth:`cancel` removes what
    the steps built, and takes back ``taken_up`` (the take-up of a 0.1.0 look this pass
    needed). Refused (LookError, nothing changed) when one of the user's groups carries one
    of our names."""

    def __init__(self, planned: LookPlan, report: LookOutcome, applying: bool = False,
                 taken_up: legacy_looks.TakeUp | None = None) -> None:
        reading = planned.reading
        if reading.foreign_groups:  # they would be emptied, rebuilt or deleted
            raise LookError(f"Node group(s) {', '.join(map(repr, reading.foreign_groups))} "
                            "are named like GL Lighting's own groups but are not: rename them")
        self.plan, self.reading, self.report = planned, reading, report
        self.scene = reading.scene  # what the source groups' drivers read
        self.applying = applying  # write also marks the scene applied
        self.taken_up = taken_up
        self._before = {tree.as_pointer() for tree in bpy.data.node_groups}
        report.warnings += planned.warnings
        self.cache: dict[str, bpy.types.NodeTree] = {}
        self.models: dict[object, bpy.types.NodeTree] = {}
        self.vertex_models: dict[tuple[MaterialFeatures, str], bpy.types.NodeTree] = {}
        self.attribute_groups: dict[tuple[bool, int], bpy.types.NodeTree] = {}
        self.material_groups: list[tuple[MaterialPlan, bpy.types.NodeTree | None,
                                         bpy.types.NodeTree | None]] = []
        self.object_groups: list[tuple[bpy.types.Object, bpy.types.NodeTree | None]] = []
        self.object_group_models: dict[object, ObjectGroup] = {}
        self.done = 0
        self._work, self._work_done = sum(planned.weights), 0.0

    @property
    def total(self) -> int:
        return len(self.plan.materials) + len(self.plan.objects)

    @property
    def share_done(self) -> float:
        return self._work_done / self._work if self._work else 1.0

    @property
    def next_name(self) -> str:
        if self.done >= self.total:
            return ""
        materials = self.plan.materials
        if self.done < len(materials):
            return materials[self.done].reading.name
        return self.plan.objects[self.done - len(materials)].reading.name

    def step(self) -> bool:
        """Build the groups of the next material, then of the next object; False once all
        are built."""
        if self.done == self.total:
            return False
        materials = self.plan.materials
        if self.done < len(materials):
            self._material_step(materials[self.done])
        else:
            self._object_step(self.plan.objects[self.done - len(materials)])
        self._work_done += self.plan.weights[self.done]
        self.done += 1
        return self.done < self.total

    def _material_step(self, material: MaterialPlan) -> None:
        model = None
        if "PHONG" in material.modes:
            key = material.model_key
            if key not in self.models:
                self.models[key] = self._model_group(*key)
            model = self.models[key]
        vertex = None
        if material.modes - {"PHONG"}:
            kind = (self.reading.features.two_sided, material.instance_slots)
            if kind not in self.attribute_groups:
                self.attribute_groups[kind] = build_attribute_group(*kind)
            vertex = self.attribute_groups[kind]
        self.material_groups.append((material, model, vertex))

    def _model_group(self, material_features: MaterialFeatures, dropped: frozenset[int]
                     ) -> bpy.types.NodeTree:
        sources = self.reading.sources
        slots = [i for i in range(len(sources)) if i not in dropped]
        kept = [sources[i] for i in slots]
        lit = replace(self.reading.features, lights=tuple(s.features for s in kept))
        return build_model_group(self.scene, lit, material_features, kept, self.cache, slots,
                                 self.reading.settings.term_passes)

    def _vertex_model(self, material_features: MaterialFeatures, shading: Shading
                      ) -> bpy.types.NodeTree:
        key = (material_features, shading)
        if key not in self.vertex_models:
            self.vertex_models[key] = build_vertex_model(
                self.scene, self.reading.features, material_features, self.reading.sources,
                shading, self.cache)
        return self.vertex_models[key]

    def _object_step(self, obj: ObjectPlan) -> None:
        if obj.shading == "PHONG":
            self.object_groups.append((obj.reading.object, None))
            return
        if obj.group not in self.cache:
            mode = cast(Shading, obj.shading)  # not PHONG: FLAT or GOURAUD
            slots = [(m.material if m else None, self._vertex_model(features, mode))
                     for m, features in obj.slots]
            self.cache[obj.group] = build_object_group(
                slots, mode, self.reading.features.two_sided,
                self.plan.placement.slots(obj.reading.pointer), self.object_group_models)
        self.object_groups.append((obj.reading.object, self.cache[obj.group]))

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
        reading = self.reading
        try:
            while self.step():
                pass
            _ensure_values(reading)
            instancers.tag((o.object for o in reading.objects.drawn if o.direct),
                           self.plan.placement, _shown_by_other_applied_scenes(reading.others))
            for material, model, vertex in self.material_groups:
                material_tree.apply(material.reading.material, self.scene, model, vertex,
                                    material.shared)
            for obj, group in self.object_groups:
                obj[OBJECT_FLAG] = 1.0
                if group is None:
                    vertex_shading.remove_modifier(obj)
                else:
                    vertex_shading.ensure_modifier(obj, group)
            _take_off_undrawn(reading, (o for o, group in self.object_groups if group))
        except BaseException:
            group_sockets.abandon_rebuilds()
            raise
        self.report.materials += [m.reading.name for m in self.plan.materials]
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
    (Apply to Selected adds to them). A look of GL Lighting 0.1.0 is taken up first
    (``legacy_looks``), and taken back if the pass is refused or cancelled."""
    taken_up = legacy_looks.take_up(scene)
    try:
        planned, skipped, lit = plan_apply(read(scene, objects), objects is not None)
        report = LookOutcome(skipped=skipped, objects=lit)
        return Build(planned, report, applying=True, taken_up=taken_up)
    except BaseException:
        taken_up.undo()
        raise


def apply(scene: bpy.types.Scene, objects: Iterable[bpy.types.Object] | None = None,
          progress: stepped.Progress | None = None) -> LookOutcome:
    """Give the objects (default: every object of the scene) the GL look (see
    :func:`start_apply`); ``progress`` as for ``stepped.run``."""
    return stepped.run(start_apply(scene, objects), progress)


def applied_objects(scene: bpy.types.Scene) -> tuple[list[bpy.types.Material],
                                                   list[bpy.types.Object]]:
    """Materials that carry this scene's GL look, and the scene's objects that have it."""
    materials, objects = scene_reading.read_objects(scene).applied()
    return [m.material for m in materials], [o.object for o in objects]


def applied_materials(scene: bpy.types.Scene) -> list[bpy.types.Material]:
    return applied_objects(scene)[0]


def update(scene: bpy.types.Scene, planned: LookPlan | None = None) -> LookOutcome:
    """Rebuild the GL trees of the scene's applied materials in place (lights or features
    changed, objects no longer drawn); ``planned``: its plan, when already made
    (:func:`plan_of_update`)."""
    planned = planned or plan_of_update(scene)
    if planned.materials:
        return stepped.run(Build(planned, LookOutcome()))
    reading = planned.reading
    _take_off_undrawn(reading)
    instancers.tag((o.object for o in reading.objects.drawn if o.direct),
                   instancers.Placement(), _shown_by_other_applied_scenes(reading.others))
    remove_unused_groups()
    return LookOutcome()


def _take_off_undrawn(reading: SceneReading, given: Iterable[bpy.types.Object] = ()) -> None:
    """Objects neither the scene nor another applied scene draws any more (their collection
    deleted, or unlinked from the Empties) lose what holds only where they were drawn: the
    Flat/Gouraud modifier, whose drivers read the instances that drew them, and a slot tag.
    Their flag and materials stay, so drawn again they get the look back at the next
    update; Revert takes those (``_left_behind``). ``given``: the objects this pass gave a
    modifier (marked since the reading)."""
    marked = [*reading.marked, *given]
    if not marked:
        return
    drawn = {o.pointer for o in reading.objects.drawn}
    drawn.update(*(other.drawn for other in reading.others if other.applied))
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


def _shown_by_other_applied_scenes(others: list[scene_reading.OtherScene]) -> set[int]:
    """The objects another applied scene has: their slot tags are that scene's too."""
    return {pointer for other in others if other.applied for pointer in other.direct}


def _untag_instancers(scene: bpy.types.Scene) -> None:
    """The slot tags of every Empty no other applied scene shows."""
    kept = _shown_by_other_applied_scenes(scene_reading.other_scenes(scene))
    instancers.untag(o for o in bpy.data.objects if instancers.TAG in o
                     and o.library is None and o.as_pointer() not in kept)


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
