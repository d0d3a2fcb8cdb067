"""The scene reading: every fact of the Blender data that Apply and the live rebuild plan on,
read once, into plain records.

Apply reads (this module), then plans on what was read (``look/plan.py``, which reads no
Blender data), then builds (``look/lifecycle.Build``, which writes). The records keep the
data-blocks themselves only as handles for the build to write into and for drivers to
target; what the plan decides on is read into fields here. A new per-material fact (a
texture, a colour attribute) is a field of :class:`MaterialFacts` read in
:func:`_material_facts`; a new per-object one a field of :class:`ObjectReading` read in
:func:`_read_object`.

Two depths: :func:`read_objects` (the scene's objects, their materials and whose look
these carry: cheap, for panels and the other features' questions) and :func:`read` (all
the plan needs: lights, instancing, culling's values, other scenes, the file's groups).
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field

import bpy
from mathutils import Vector
from numpy.typing import ArrayLike

from ...node_groups.equation.model import MaterialFeatures, SceneFeatures
from ...node_groups.equation.numpy_shading import Light
from ...node_groups.equation.parameters import (
    LIGHT_PARAMETERS,
    MATERIAL_PARAMETERS,
    SCENE_PARAMETERS,
    Parameter,
)
from ...node_groups.group_sockets import is_generated
from ...node_groups.instance_transform import INSTANCE_TAG, Chain, chain_identity
from ...node_groups.sources import LightSource
from . import ownership, scene_reader, scene_values, storage
from .scene_reader import SURFACE_TYPES

Box = tuple[list[float], list[float]]  # the lowest and highest world-space corner


@dataclass(frozen=True)
class MaterialReading:
    """A material of the scene's objects, and whose look it carries."""

    material: bpy.types.Material  # the handle the build writes into
    name: str
    name_full: str
    applied: bool  # carries a GL look (of any scene)
    owned: bool  # carries this scene's look
    refused: str | None  # why the look cannot go on it (read-only, another scene's, …)


@dataclass(frozen=True)
class ObjectReading:
    """An object the scene draws (itself or through a collection instance)."""

    object: bpy.types.Object  # the handle the build writes into
    pointer: int
    name: str
    name_full: str
    type: str
    slots: tuple[str | None, ...]  # each material slot's material (name_full), or None
    shading: str  # its own ``gl_lighting.shading`` (SCENE: the scene's)
    flagged: bool  # carries the look's flag (``ownership.OBJECT_FLAG``)
    direct: bool  # linked into the scene itself, not only drawn through an instance
    makes_instances: bool  # by vertices, faces, particles or a Geometry Nodes modifier


@dataclass
class ObjectsReading:
    """The objects a scene draws and the materials in their slots."""

    scene: bpy.types.Scene
    drawn: list[ObjectReading]  # as ``scene_reader.scene_objects`` orders them
    asked: list[ObjectReading]  # the objects asked for and those they draw (default: drawn)
    materials: dict[str, MaterialReading]  # by name_full, of every object above

    def applied(self) -> tuple[list[MaterialReading], list[ObjectReading]]:
        """The materials that carry this scene's look, and the scene's objects that have
        it (flagged, with a surface, one of those materials in a slot)."""
        seen: dict[str, MaterialReading] = {}
        objects = []
        for obj in self.drawn:
            if not obj.flagged or obj.type not in SURFACE_TYPES:
                continue
            owned = [self.materials[m] for m in obj.slots
                     if m is not None and self.materials[m].owned]
            if owned:
                objects.append(obj)
            seen.update((m.name_full, m) for m in owned)
        return list(seen.values()), objects


@dataclass(frozen=True)
class MaterialFacts:
    """What the equation and culling's bound read of one material."""

    features: MaterialFeatures  # pruned as the scene's Prune says
    values: Mapping[str, ArrayLike]  # its GL values by ``model.MATERIAL_FIELDS`` name
    animated: bool
    problems: tuple[str, ...]  # GL custom properties whose raw value is not of its type


@dataclass(frozen=True)
class LightFacts:
    """What the bound reads of one light (its values live in custom properties, which are
    slow to read: once per pass rather than once per material)."""

    light: Light  # its features and values, as its source group drives them
    animated: bool


@dataclass(frozen=True)
class Motion:
    """Culling's facts of an object: whether it may move or deform, and where it is."""

    animated: bool
    box: Box | None


@dataclass(frozen=True)
class InstancerReading:
    """A collection-instance Empty of the scene and every object it draws, with the chain
    of (Empty, collection) it draws it through."""

    empty: bpy.types.Object
    pointer: int
    name: str
    name_full: str
    # (object, chain, the chain by names: ``instance_transform.chain_identity``)
    paths: tuple[tuple[int, Chain, tuple[tuple[str, str], ...]], ...]


@dataclass(frozen=True)
class OtherScene:
    name: str
    applied: bool
    drawn: frozenset[int]  # every object it draws (``scene_objects``)
    direct: frozenset[int]  # its own objects (``scene.objects``)


@dataclass(frozen=True)
class Settings:
    """The scene's switches that decide what the trees hold."""

    shading: str
    prune: bool
    tolerance: float
    term_passes: bool
    view_layers: tuple[str, ...]


@dataclass
class SceneReading:
    """Everything Apply and the live rebuild plan on (see the module's docstring)."""

    objects: ObjectsReading
    settings: Settings
    lights: scene_reader.LightReading
    light_facts: list[LightFacts]  # as ``lights.sources``; empty without Prune
    materials: dict[str, MaterialFacts]  # by name_full
    motion: dict[int, Motion]  # surface objects (by pointer); empty without Prune
    instancers: list[InstancerReading]  # by name_full
    instanced: frozenset[int]  # objects drawn as instances (of collections, GN, particles)
    other_instancing: frozenset[int]  # drawn as instances more often than collections say
    unfollowed_lights: list[str]  # lights among those
    others: list[OtherScene]
    users: dict[str, frozenset[int]]  # the file's objects using each material
    marked: list[bpy.types.Object]  # the file's objects with a Flat/Gouraud modifier or tag
    foreign_groups: list[str]  # the user's groups named like ours
    value_problems: list[str]  # of the scene's and the lights' GL values
    source_names: list[str]  # as ``lights.sources``
    warnings: list[str] = field(default_factory=list)

    @property
    def scene(self) -> bpy.types.Scene:
        return self.objects.scene

    @property
    def features(self) -> SceneFeatures:
        return self.lights.features

    @property
    def sources(self) -> list[LightSource]:
        return self.lights.sources


def _read_object(obj: bpy.types.Object, direct: bool) -> ObjectReading:
    surface = obj.type in SURFACE_TYPES
    return ObjectReading(
        obj, obj.as_pointer(), obj.name, obj.name_full, obj.type,
        tuple(s.material.name_full if s.material is not None else None
              for s in obj.material_slots) if surface else (),
        obj.gl_lighting.shading, ownership.OBJECT_FLAG in obj, direct, makes_instances(obj))


def makes_instances(obj: bpy.types.Object) -> bool:
    """Whether the object may instance other objects than by a collection: by its vertices
    or faces, particles, or a Geometry Nodes modifier (GL Lighting's own makes none)."""
    return (obj.instance_type in {"VERTS", "FACES"} or len(obj.particle_systems) > 0
            or any(m.type == "NODES" and not (m.node_group is not None
                                              and is_generated(m.node_group))
                   for m in obj.modifiers))


def _read_material(material: bpy.types.Material, scene: bpy.types.Scene) -> MaterialReading:
    owner = ownership.owner(material)
    refused = None
    try:
        ownership.check_editable(material)
    except ownership.MaterialSkipped as error:
        refused = str(error)
    if refused is None and owner is not None and owner != scene and owner.gl_lighting.is_applied:
        # A material carries one scene's look (its drivers read that scene's lights).
        refused = (f"material '{material.name}' has the GL look of scene '{owner.name}' and "
                   f"renders with its lights in every scene: revert it there, or give the "
                   f"objects of '{scene.name}' a copy of the material")
    return MaterialReading(material, material.name, material.name_full,
                           ownership.is_applied(material), owner == scene, refused)


def read_objects(scene: bpy.types.Scene, objects: Iterable[bpy.types.Object] | None = None
                 ) -> ObjectsReading:
    """The objects the scene draws and, with ``objects``, the objects asked for and those
    they draw through collection instances."""
    direct = {o.as_pointer() for o in scene.objects}
    drawn = [_read_object(o, o.as_pointer() in direct)
             for o in scene_reader.scene_objects(scene)]
    asked = drawn
    if objects is not None:
        known = {o.pointer: o for o in drawn}
        asked = [known.get(o.as_pointer()) or _read_object(o, False)
                 for o in scene_reader.drawn_objects(objects)]
    materials: dict[str, MaterialReading] = {}
    for obj in {o.pointer: o for o in (*drawn, *asked)}.values():
        for slot in obj.object.material_slots if obj.slots else ():
            material = slot.material
            if material is not None and material.name_full not in materials:
                materials[material.name_full] = _read_material(material, scene)
    return ObjectsReading(scene, drawn, asked, materials)


def animated(id_: bpy.types.ID | None) -> bool:
    """Whether the data-block may be otherwise at another frame: keyed, driven, in the NLA;
    an object also when constrained, parented to such, or its geometry may change."""
    if id_ is None:
        return False
    anim = getattr(id_, "animation_data", None)
    if anim is not None and (anim.action is not None or len(anim.drivers) > 0
                             or len(anim.nla_tracks) > 0):
        return True
    if isinstance(id_, bpy.types.Object):
        return bool(id_.constraints) or animated(id_.parent) or _may_deform(id_)
    return False


def _may_deform(obj: bpy.types.Object) -> bool:
    """Whether the object's geometry can differ at another frame (any modifier may read
    the time or an animated object; shape keys and mesh data may be keyed or driven)."""
    data = obj.data if isinstance(obj.data, bpy.types.ID) else None
    return bool(obj.modifiers) or animated(data) or animated(getattr(data, "shape_keys", None))


def world_box(objects: Iterable[bpy.types.Object]) -> Box | None:
    """The lowest and highest corner of the world-space bounding boxes of the objects."""
    corners = [obj.matrix_world @ Vector(corner) for obj in objects for corner in obj.bound_box]
    if not corners:
        return None
    return ([min(c[i] for c in corners) for i in range(3)],
            [max(c[i] for c in corners) for i in range(3)])


def light_facts(source: LightSource) -> LightFacts:
    return LightFacts(scene_values.light(source),
                      any(map(animated, (source.object, source.object.data,
                                         *(empty for empty, _ in source.instancers)))))


def _problems(id_: bpy.types.ID, parameters: tuple[Parameter, ...]) -> list[str]:
    return [message for p in parameters if (message := storage.problem(id_, p))]


def _material_facts(material: bpy.types.Material, prune: bool) -> MaterialFacts:
    return MaterialFacts(scene_reader.material_features(material, prune),
                         scene_values.material_values(material), animated(material),
                         tuple(_problems(material, MATERIAL_PARAMETERS)))


def material_facts(material: bpy.types.Material) -> MaterialFacts:
    """The facts of one material, pruned (the inspector's question)."""
    return _material_facts(material, True)


def _instancers(scene: bpy.types.Scene) -> list[InstancerReading]:
    empties = sorted((o for o in scene.objects if o.instance_type == "COLLECTION"
                      and o.instance_collection is not None), key=lambda o: o.name_full)
    return [InstancerReading(e, e.as_pointer(), e.name, e.name_full, tuple(_paths(e)))
            for e in empties]


def _paths(empty: bpy.types.Object) -> list[tuple[int, Chain, tuple[tuple[str, str], ...]]]:
    """Every object the Empty draws, with the chain of (Empty, collection) it goes through
    (nested instances included; Blender refuses instancing cycles)."""
    found = []
    stack: list[Chain] = [((empty, empty.instance_collection),)]
    while stack:
        chain = stack.pop()
        identity = chain_identity(chain)
        for obj in chain[-1][1].all_objects:
            found.append((obj.as_pointer(), chain, identity))
            if obj.instance_type == "COLLECTION" and obj.instance_collection is not None:
                stack.append((*chain, (obj, obj.instance_collection)))
    return found


def _instancing(scene: bpy.types.Scene, drawn: list[ObjectReading],
                instancers: list[InstancerReading]) -> tuple[frozenset[int], frozenset[int]]:
    """(the objects the scene draws as instances: of collections, of Geometry Nodes or
    particles; those drawn as instances more often than its collection instances explain).
    The second is known for the active scene only, whose evaluation this reads: walking the
    depsgraph's instances costs about 0.5 ms per object, so only when something shown can
    make instances other than of a collection."""
    instanced = {pointer for i in instancers for pointer, _, _ in i.paths}
    if scene != bpy.context.scene or not any(o.makes_instances for o in drawn):
        return frozenset(instanced), frozenset()
    drawn_as = Counter((instance.parent.original.as_pointer(),
                        instance.object.original.as_pointer())
                       for instance in bpy.context.evaluated_depsgraph_get().object_instances
                       if instance.is_instance
                       and instance.object.original != instance.parent.original)
    explained = Counter((i.pointer, pointer) for i in instancers for pointer, _, _ in i.paths)
    instanced |= {obj for _, obj in drawn_as}
    return (frozenset(instanced),
            frozenset(obj for (parent, obj), n in drawn_as.items() if n > explained[(parent, obj)]))


def instanced_objects(scene: bpy.types.Scene) -> frozenset[int]:
    """Objects (as pointers) the scene draws as instances: of collections, of Geometry Nodes
    or particles. They are drawn elsewhere than where they are, so culling, which bounds
    the objects where they are, leaves their materials alone; the bake and the inspector
    look for their instances."""
    drawn = read_objects(scene).drawn
    return _instancing(scene, drawn, _instancers(scene))[0]


def other_scenes(scene: bpy.types.Scene) -> list[OtherScene]:
    return [OtherScene(other.name, other.gl_lighting.is_applied,
                       frozenset(o.as_pointer() for o in scene_reader.scene_objects(other)),
                       frozenset(o.as_pointer() for o in other.objects))
            for other in bpy.data.scenes if other != scene]


def _file_objects(materials: Iterable[str], lights: frozenset[int]
                  ) -> tuple[dict[str, frozenset[int]], list[bpy.types.Object], list[str]]:
    """One walk of the file's objects: the users of each of ``materials``, the objects
    carrying a Flat/Gouraud modifier or an instance tag, the names of the ``lights``."""
    wanted = set(materials)
    users: dict[str, set[int]] = {name: set() for name in wanted}
    marked, named = [], []
    for obj in bpy.data.objects:
        for slot in obj.material_slots:
            if slot.material is not None and slot.material.name_full in wanted:
                users[slot.material.name_full].add(obj.as_pointer())
        if obj.library is None and (ownership.MODIFIER_RECORD in obj or INSTANCE_TAG in obj):
            marked.append(obj)
        if lights and obj.type == "LIGHT" and obj.as_pointer() in lights:
            named.append(obj.name)
    return {name: frozenset(found) for name, found in users.items()}, marked, sorted(named)


def foreign_groups(prefixes: tuple[str, ...]) -> list[str]:
    """The user's node groups named like ours (they would be emptied, rebuilt or deleted)."""
    return [tree.name for tree in bpy.data.node_groups
            if tree.name.startswith(prefixes) and tree.library is None
            and not is_generated(tree)]


def read(scene: bpy.types.Scene, objects: Iterable[bpy.types.Object] | None = None,
         group_prefixes: tuple[str, ...] = ()) -> SceneReading:
    """Everything the look plans on, for the scene and the objects asked for (default:
    every object it draws); ``group_prefixes``: the names of the look's groups."""
    settings = scene.gl_lighting
    found = read_objects(scene, objects)
    lights = scene_reader.read_lights(scene)
    prune = settings.prune
    instancers = _instancers(scene)
    instanced, other = _instancing(scene, found.drawn, instancers)
    users, marked, unfollowed = _file_objects(found.materials, other)
    motion = {}
    if prune:
        for obj in {o.pointer: o for o in (*found.drawn, *found.asked)
                    if o.type in SURFACE_TYPES}.values():
            moving = animated(obj.object)
            motion[obj.pointer] = Motion(moving, None if moving else world_box([obj.object]))
    problems = _problems(scene, SCENE_PARAMETERS)
    problems += [m for s in lights.sources for m in _problems(s.object.data, LIGHT_PARAMETERS)]
    return SceneReading(
        objects=found,
        settings=Settings(settings.shading, prune, settings.tolerance, settings.term_passes,
                          tuple(layer.name for layer in scene.view_layers)),
        lights=lights,
        light_facts=[light_facts(s) for s in lights.sources] if prune else [],
        materials={name: _material_facts(m.material, prune)
                   for name, m in found.materials.items()},
        motion=motion, instancers=instancers, instanced=instanced, other_instancing=other,
        unfollowed_lights=unfollowed, others=other_scenes(scene), users=users, marked=marked,
        foreign_groups=foreign_groups(group_prefixes) if group_prefixes else [],
        value_problems=problems, source_names=[s.name for s in lights.sources],
        warnings=list(lights.warnings))
