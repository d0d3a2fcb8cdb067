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

from collections.abc import Iterable
from dataclasses import dataclass, field

import bpy

from ...node_groups.instance_transform import INSTANCE_TAG as TAG
from ...node_groups.instance_transform import Chain
from ..core.scene_reading import ObjectReading, SceneReading

MAX_SLOTS = 4


@dataclass(frozen=True)
class Tagged:
    """A collection-instance Empty and the slot it carries."""

    empty: bpy.types.Object
    name_full: str
    slot: int


@dataclass
class Placement:
    """Where the per-vertex objects of a scene are drawn through collection instances."""

    chains: dict[int, dict[int, Chain]] = field(default_factory=dict)  # object → slot → chain
    # object → slot → the chain by names (``instance_transform.chain_identity``)
    identities: dict[int, dict[int, tuple]] = field(default_factory=dict)
    tags: dict[int, Tagged] = field(default_factory=dict)  # Empty → its slot
    unplaced: dict[int, str] = field(default_factory=dict)  # object → why it is lit per pixel
    # Lights drawn as Geometry Nodes, particle, vertex or face instances: those instances
    # light nothing (the look's lights are the scene's and its collection instances').
    unfollowed_lights: list[str] = field(default_factory=list)

    def slots(self, pointer: int) -> dict[int, Chain]:
        return self.chains.get(pointer, {})

    def key(self) -> tuple:
        """What the built trees depend on (for the live rebuild's signature)."""
        return (tuple(sorted((t.name_full, t.slot) for t in self.tags.values())),
                tuple(sorted((pointer, slot, identity)
                             for pointer, slots in self.identities.items()
                             for slot, identity in slots.items())))


def place(reading: SceneReading, objects: Iterable[ObjectReading]) -> Placement:
    """Slots for the collection instances that draw ``objects`` (lit per vertex or face),
    and which of them cannot be had, with the reason."""
    wanted = {o.pointer for o in objects}
    placement = Placement()
    other = reading.other_instancing
    if other:
        placement.unfollowed_lights = list(reading.unfollowed_lights)
    for obj in other & wanted:
        placement.unplaced[obj] = "drawn as Geometry Nodes or particle instances, which a " \
                                  "modifier cannot light where each instance is"
    drawn_by: dict[int, dict[int, list[tuple[Chain, tuple]]]] = {}  # Empty → object → chains
    empties = {}
    for empty in reading.instancers:
        for obj, chain, identity in empty.paths:
            if obj in wanted:
                empties[empty.pointer] = empty
                drawn_by.setdefault(empty.pointer, {}).setdefault(obj, []).append(
                    (chain, identity))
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
        placement.tags[pointer] = Tagged(empty.empty, empty.name_full, free[0])
        for obj, chains in drawn.items():
            taken.setdefault(obj, set()).add(free[0])
            placement.chains.setdefault(obj, {})[free[0]] = chains[0][0]
            placement.identities.setdefault(obj, {})[free[0]] = chains[0][1]
    for obj in placement.unplaced:
        placement.chains.pop(obj, None)
        placement.identities.pop(obj, None)
    placement.tags = {pointer: tagged for pointer, tagged in placement.tags.items()
                      if drawn_by[pointer].keys() - placement.unplaced.keys()}
    return placement


def tag(objects: Iterable[bpy.types.Object], placement: Placement, keep: set[int]) -> None:
    """Each Empty of ``objects`` (a scene's) carries its slot; the others carry none, but
    for those of ``keep`` (shown by another applied scene, which may have tagged them)."""
    for empty in objects:
        tagged = placement.tags.get(empty.as_pointer())
        if tagged is None:
            if empty.as_pointer() not in keep:
                empty.pop(TAG, None)
        elif empty.get(TAG) != float(tagged.slot):
            empty[TAG] = float(tagged.slot)


def untag(objects: Iterable[bpy.types.Object]) -> None:
    for obj in objects:
        obj.pop(TAG, None)
