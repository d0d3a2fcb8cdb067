"""Collection instances lit per vertex or face where each instance is.

A Geometry Nodes modifier runs once on the source object, before any collection instance
draws it, so what it stores is lit where the source is. So the modifier lights the object
once more for each collection-instance Empty of the scene that draws it, with the transform
that instance draws it with (``node_groups/instance_transform.py``, live), into a colour
attribute of its own: slot s of the object's colours. The Empty carries its slot in the
custom property ``TAG``, which the material reads with an Attribute node of type Instancer:
Cycles and EEVEE (4.2 and 5.0, measured) read it from the top-level instancer, also through
nested instances, and from the object itself, where it is absent (0, the object's own
colour), when the object is drawn itself.

So one Empty must draw an object through one path only, and the Empties that draw one
object need distinct slots: ``MAX_SLOTS`` at most (EEVEE binds few attributes per
material: two per slot with two-sided lighting). Objects beyond that, and objects drawn as
Geometry Nodes or particle instances (whose transforms live in another object's
evaluation), are lit per pixel.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable
from dataclasses import dataclass, field

import bpy

from ...node_groups.group_sockets import is_generated
from ...node_groups.instance_transform import INSTANCE_TAG as TAG
from ...node_groups.instance_transform import Chain, chain_identity
from ..core import scene_reader

MAX_SLOTS = 4


@dataclass
class Placement:
    """Where the per-vertex objects of a scene are drawn through collection instances."""

    chains: dict[int, dict[int, Chain]] = field(default_factory=dict)  # object → slot → chain
    tags: dict[int, tuple[bpy.types.Object, int]] = field(default_factory=dict)  # Empty → slot
    unplaced: dict[int, str] = field(default_factory=dict)  # object → why it is lit per pixel
    # Lights drawn as Geometry Nodes, particle, vertex or face instances: those instances
    # light nothing (the look's lights are the scene's and its collection instances').
    unfollowed_lights: list[str] = field(default_factory=list)

    def slots(self, obj: bpy.types.Object) -> dict[int, Chain]:
        return self.chains.get(obj.as_pointer(), {})

    def key(self) -> tuple:
        """What the built trees depend on (for the live rebuild's signature)."""
        return (tuple(sorted((empty.name_full, slot) for empty, slot in self.tags.values())),
                tuple(sorted((pointer, slot, chain_identity(chain))
                             for pointer, slots in self.chains.items()
                             for slot, chain in slots.items())))


def _instancers(scene: bpy.types.Scene) -> list[bpy.types.Object]:
    return sorted((o for o in scene.objects if o.instance_type == "COLLECTION"
                   and o.instance_collection is not None), key=lambda o: o.name_full)


def _paths(empty: bpy.types.Object) -> list[tuple[bpy.types.Object, Chain]]:
    """Every object the Empty draws, with the chain of (Empty, collection) it goes through
    (nested instances included; Blender refuses instancing cycles)."""
    found = []
    stack: list[Chain] = [((empty, empty.instance_collection),)]
    while stack:
        chain = stack.pop()
        for obj in chain[-1][1].all_objects:
            found.append((obj, chain))
            if obj.instance_type == "COLLECTION" and obj.instance_collection is not None:
                stack.append((*chain, (obj, obj.instance_collection)))
    return found


def makes_instances(obj: bpy.types.Object) -> bool:
    """Whether the object may instance other objects than by a collection: by its vertices
    or faces, particles, or a Geometry Nodes modifier (GL Lighting's own makes none)."""
    return (obj.instance_type in {"VERTS", "FACES"} or len(obj.particle_systems) > 0
            or any(m.type == "NODES" and not (m.node_group is not None
                                              and is_generated(m.node_group))
                   for m in obj.modifiers))


def _other_instancing(scene: bpy.types.Scene) -> set[int]:
    """Objects the scene draws as instances more often than its collection instances
    explain: Geometry Nodes or particle instances (known for the active scene only, whose
    evaluation this reads). Walking the depsgraph's instances costs about 0.5 ms per
    object: only when something shown can make such instances."""
    if scene != bpy.context.scene or not any(map(makes_instances,
                                                 scene_reader.scene_objects(scene))):
        return set()
    explained = Counter((empty.as_pointer(), obj.original.as_pointer())
                        for empty in _instancers(scene) for obj, _ in _paths(empty))
    drawn = Counter((instance.parent.original.as_pointer(),
                     instance.object.original.as_pointer())
                    for instance in bpy.context.evaluated_depsgraph_get().object_instances
                    if instance.is_instance
                    and instance.object.original != instance.parent.original)
    return {obj for (parent, obj), n in drawn.items() if n > explained[(parent, obj)]}


def place(scene: bpy.types.Scene, objects: Iterable[bpy.types.Object]) -> Placement:
    """Slots for the collection instances that draw ``objects`` (lit per vertex or face),
    and which of them cannot be had, with the reason."""
    wanted = {o.as_pointer(): o for o in objects}
    placement = Placement()
    other = _other_instancing(scene)
    if other:
        placement.unfollowed_lights = sorted(o.name for o in bpy.data.objects
                                             if o.type == "LIGHT" and o.as_pointer() in other)
    for obj in other & wanted.keys():
        placement.unplaced[obj] = "drawn as Geometry Nodes or particle instances, which a " \
                                  "modifier cannot light where each instance is"
    drawn_by: dict[int, dict[int, list[Chain]]] = {}  # Empty → object → chains
    empties = {}
    for empty in _instancers(scene):
        for obj, chain in _paths(empty):
            if obj.as_pointer() in wanted:
                empties[empty.as_pointer()] = empty
                drawn_by.setdefault(empty.as_pointer(), {}).setdefault(
                    obj.as_pointer(), []).append(chain)
    taken: dict[int, set[int]] = {}  # object → slots its Empties hold
    for pointer, drawn in drawn_by.items():
        empty = empties[pointer]
        for obj, chains in drawn.items():
            if len(chains) > 1:
                placement.unplaced.setdefault(
                    obj, f"drawn {len(chains)} times by the instance '{empty.name}'")
        free = [s for s in range(1, MAX_SLOTS + 1)
                if not any(s in taken.get(obj, ()) for obj in drawn)]
        if not free:
            for obj in drawn:
                placement.unplaced.setdefault(obj, (
                    f"drawn by more than {MAX_SLOTS} collection instances"
                    if len(taken.get(obj, ())) == MAX_SLOTS else
                    f"drawn by the instance '{empty.name}' with objects whose instances "
                    f"hold all {MAX_SLOTS} slots"))
            continue
        placement.tags[pointer] = (empty, free[0])
        for obj, chains in drawn.items():
            taken.setdefault(obj, set()).add(free[0])
            placement.chains.setdefault(obj, {})[free[0]] = chains[0]
    for obj in placement.unplaced:
        placement.chains.pop(obj, None)
    placement.tags = {pointer: tagged for pointer, tagged in placement.tags.items()
                      if drawn_by[pointer].keys() - placement.unplaced.keys()}
    return placement


def tag(scene: bpy.types.Scene, placement: Placement, keep: set[int]) -> None:
    """Each Empty carries its slot; the scene's other objects carry none, but for those of
    ``keep`` (shown by another applied scene, which may have tagged them)."""
    for empty in scene.objects:
        slot = placement.tags.get(empty.as_pointer())
        if slot is None:
            if empty.as_pointer() not in keep:
                empty.pop(TAG, None)
        elif empty.get(TAG) != float(slot[1]):
            empty[TAG] = float(slot[1])


def untag(objects: Iterable[bpy.types.Object]) -> None:
    for obj in objects:
        obj.pop(TAG, None)
