"""The plan of a pass of the look, decided on the scene reading (``core/scene_reading.py``)
alone: which materials and objects get the look, each object's shading, what each
material's tree holds (its features and the lights culled from it), what each object gets
(its slots' vertex models, the instances that draw it) and how much work each step of the
build is. This module reads no Blender data (it imports no ``bpy``): the build
(``lifecycle.Build``) writes what it says, and the live rebuild compares its
:meth:`LookPlan.signature` with the last one built.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ...node_groups.equation.model import MaterialFeatures
from ..core import scene_reader
from ..core.scene_reader import PER_VERTEX_TYPES, SURFACE_TYPES
from ..core.scene_reading import MaterialReading, ObjectReading, SceneReading
from ..shading import instancers
from . import culling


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

# Types that draw nothing the look could light, passed over without a word.
_NOT_DRAWN = frozenset({"LIGHT", "CAMERA", "EMPTY", "LIGHT_PROBE", "SPEAKER", "ARMATURE",
                        "LATTICE"})
_TYPE_NAMES = {"GPENCIL": "grease pencil", "GREASEPENCIL": "grease pencil",
               "POINTCLOUD": "point cloud", "CURVES": "hair curves"}


@dataclass(frozen=True)
class MaterialPlan:
    """What one material's tree holds."""

    reading: MaterialReading
    features: MaterialFeatures
    dropped: frozenset[int]  # the lights culled from its per-pixel model (indices)
    modes: frozenset[str]  # its users' shadings
    shared: bool  # also used by objects without the look (they keep the user's shader)
    instance_slots: int  # the most collection-instance slots of its per-vertex users

    @property
    def model_key(self) -> tuple[MaterialFeatures, frozenset[int]]:
        """What its per-pixel model group is built from (shared by the materials alike)."""
        return self.features, self.dropped


@dataclass(frozen=True)
class ObjectPlan:
    """What one object gets: lit per pixel, nothing but the flag; per vertex or face, a
    Geometry Nodes group lighting its slots (GL's default material in a slot without the
    look), identified by ``group``."""

    reading: ObjectReading
    shading: str  # FLAT, GOURAUD or PHONG
    slots: tuple[tuple[MaterialReading | None, MaterialFeatures], ...]
    group: str


@dataclass
class LookPlan:
    reading: SceneReading
    materials: list[MaterialPlan]
    objects: list[ObjectPlan]
    placement: instancers.Placement
    warnings: list[str] = field(default_factory=list)
    weights: list[float] = field(default_factory=list)  # each step's work (the progress bar)

    @property
    def shadings(self) -> dict[str, str]:
        return {o.reading.name_full: o.shading for o in self.objects}

    def signature(self) -> object:
        """What the built trees depend on: the live rebuild rebuilds when it changes."""
        reading = self.reading
        settings = reading.settings
        return (reading.features,
                tuple((name, s.mode, s.visibility)
                      for name, s in zip(reading.source_names, reading.sources, strict=True)),
                tuple(sorted(self.shadings.items())), self.placement.key(),
                settings.term_passes,
                # a view layer added later needs the passes' AOVs (``passes.add``)
                settings.view_layers if settings.term_passes else (),
                tuple(sorted((m.reading.name_full, m.model_key) for m in self.materials)),
                tuple(sorted(m.reading.name_full for m in self.materials if m.shared)),
                tuple(_value_problems(reading, [m.reading for m in self.materials])))


def collect(reading: SceneReading) -> tuple[list[MaterialReading], list[ObjectReading],
                                            list[str]]:
    """The editable materials of the objects asked for, the objects that get the GL look,
    and what is skipped, with why (object types that cannot take the look in one line)."""
    materials: dict[str, MaterialReading] = {}
    lit: list[ObjectReading] = []
    skipped: list[str] = []
    refused: list[str] = []
    for obj in reading.objects.asked:
        if obj.type not in SURFACE_TYPES:
            if obj.type not in _NOT_DRAWN:
                refused.append(f"'{obj.name}' ({_TYPE_NAMES.get(obj.type, obj.type.lower())})")
            continue
        if not any(obj.slots):
            skipped.append(f"'{obj.name}' has no material: add one to give it the GL look")
            continue
        editable = False
        for name in filter(None, obj.slots):
            material = reading.objects.materials[name]
            if material.refused is not None:
                skipped.append(material.refused)
                continue
            editable = True
            materials[name] = material
        if editable:
            lit.append(obj)
    if refused:
        skipped.append(f"{', '.join(refused)}: no surface the GL look can shade (it lights "
                       "meshes, curves, text, surfaces and metaballs); left as they are")
    return list(materials.values()), lit, list(dict.fromkeys(skipped))  # a shared material: once


def other_scenes_warning(reading: SceneReading, objects: list[ObjectReading]) -> str | None:
    """An object is one object in every scene it is linked into: its look (and the lights
    that light it) is this scene's there too. Said once, naming them."""
    others_of: dict[int, list[str]] = {}
    for other in reading.others:
        for pointer in other.drawn:
            others_of.setdefault(pointer, []).append(f"'{other.name}'")
    elsewhere = [f"'{obj.name}' (also in {', '.join(others_of[obj.pointer])})"
                 for obj in objects if obj.pointer in others_of]
    if not elsewhere:
        return None
    return ("GL Lighting: these objects show this scene's look, lit by its lights, in their "
            "other scenes too: " + ", ".join(elsewhere))


def plan_apply(reading: SceneReading, objects_given: bool) -> tuple[LookPlan, list[str], int]:
    """The plan of Apply: the objects asked for (``objects_given``: not the whole scene) and
    those that have the look already (Apply to Selected adds to them). Returns the plan,
    what is skipped and how many objects are newly lit; LookError if nothing can be lit."""
    materials, lit, skipped = collect(reading)
    if not materials:
        raise LookError("Nothing to light: " + ("; ".join(skipped) or (
            "none of the given objects has a surface or draws one" if objects_given
            else "the scene has no objects with a surface")))
    warnings = [w for w in [other_scenes_warning(reading, lit)] if w]
    earlier_materials, earlier = reading.objects.applied()
    names = {m.name_full for m in materials}
    materials += [m for m in earlier_materials if m.name_full not in names]
    pointers = {o.pointer for o in lit}
    planned = plan(reading, materials, lit + [o for o in earlier if o.pointer not in pointers])
    planned.warnings[:0] = warnings
    return planned, skipped, len(lit)


def plan_update(reading: SceneReading) -> LookPlan:
    """The plan of a rebuild in place: the scene's applied materials and objects."""
    materials, objects = reading.objects.applied()
    return plan(reading, materials, objects)


def shadings(reading: SceneReading, objects: list[ObjectReading]
             ) -> tuple[dict[str, str], list[str], instancers.Placement]:
    """Each object's shading (its own, or the scene's), where FLAT/GOURAUD cannot be had
    why it is lit per pixel instead, and the collection instances that draw the per-vertex
    ones."""
    found, reasons = {}, []
    for obj in objects:
        shading = obj.shading
        if shading == "SCENE":
            shading = reading.settings.shading
        if shading != "PHONG" and obj.type not in PER_VERTEX_TYPES:
            reasons.append(f"'{obj.name}' (a {obj.type.lower()} takes no Geometry Nodes "
                           "modifier)")
            shading = "PHONG"
        found[obj.name_full] = shading
    placement = instancers.place(reading, [o for o in objects if found[o.name_full] != "PHONG"])
    for obj in objects:
        reason = placement.unplaced.get(obj.pointer)
        if reason is not None:
            reasons.append(f"'{obj.name}' ({reason})")
            found[obj.name_full] = "PHONG"
    return found, reasons, placement


def _users(objects: list[ObjectReading]) -> dict[str, list[ObjectReading]]:
    users: dict[str, dict[int, ObjectReading]] = {}
    for obj in objects:
        for name in filter(None, obj.slots):
            users.setdefault(name, {})[obj.pointer] = obj
    return {name: list(found.values()) for name, found in users.items()}


def _dropped(reading: SceneReading, materials: list[MaterialReading],
             users: dict[str, list[ObjectReading]], shading: dict[str, str]
             ) -> dict[str, frozenset[int]]:
    """The lights culled from each material's tree for its users lit per pixel
    (``culling``; never for instanced objects, whose instances are elsewhere)."""
    if not reading.settings.prune:
        return {}
    jobs: list[tuple[str, list[ObjectReading]]] = []
    for material in materials:
        per_pixel = [o for o in users.get(material.name_full, [])
                     if shading[o.name_full] == "PHONG"]
        if per_pixel and not any(o.pointer in reading.instanced for o in per_pixel):
            jobs.append((material.name_full, per_pixel))
    found = culling.culled(reading.light_facts, reading.features,
                           [(reading.materials[name], [reading.motion[o.pointer] for o in objs])
                            for name, objs in jobs], reading.settings.tolerance)
    return dict(zip((name for name, _ in jobs), found, strict=True))


def _value_problems(reading: SceneReading, materials: list[MaterialReading]) -> list[str]:
    """One message per GL custom property whose raw value is not of its type (edited by
    hand or by a script): the look uses the default there (``drivers.drive_gl_value``)."""
    return reading.value_problems + [p for m in materials
                                     for p in reading.materials[m.name_full].problems]


def plan(reading: SceneReading, materials: list[MaterialReading],
         objects: list[ObjectReading]) -> LookPlan:
    """The plan of a pass of the look over ``materials`` and ``objects``."""
    shading, reasons, placement = shadings(reading, objects)
    users = _users(objects)
    dropped = _dropped(reading, materials, users, shading)
    lit = {o.pointer for o in objects}
    material_plans = []
    for material in materials:
        mine = users.get(material.name_full, [])
        material_plans.append(MaterialPlan(
            material, reading.materials[material.name_full].features,
            dropped.get(material.name_full, frozenset()),
            frozenset(shading[o.name_full] for o in mine),
            bool(reading.users.get(material.name_full, frozenset()) - lit),
            max((max(placement.slots(o.pointer), default=0) for o in mine), default=0)))
    features = {m.reading.name_full: m.features for m in material_plans}
    object_plans = [_object_plan(reading, placement, obj, shading[obj.name_full], features)
                    for obj in objects]
    planned = LookPlan(reading, material_plans, object_plans, placement)
    warnings = planned.warnings
    warnings += reading.warnings + _value_problems(reading, materials)
    if reasons:
        warnings.append("GL Lighting: lit per pixel instead of per vertex or face: "
                        + ", ".join(reasons))
    warnings += [f"'{name}' is also drawn as Geometry Nodes, particle, vertex or face "
                 "instances, which the GL look does not follow: those instances light "
                 "nothing" for name in placement.unfollowed_lights]
    per_vertex = sorted(o.reading.name for o in object_plans if o.shading != "PHONG")
    if reading.settings.term_passes and per_vertex:
        warnings.append("Term passes are written by objects lit per pixel only, not by "
                        + ", ".join(f"'{name}'" for name in per_vertex))
    warnings += _term_pass_warnings(planned)
    planned.weights = _step_weights(planned)
    return planned


def _object_plan(reading: SceneReading, placement: instancers.Placement, obj: ObjectReading,
                 shading: str, features: dict[str, MaterialFeatures]) -> ObjectPlan:
    """Lit per vertex or face: each slot's material and features (slots without an editable
    material light with GL's default material), and the key of the object's group: its
    slots, their vertex models (one per features and shading) and the instances that draw
    it. Lit per pixel: no slots and no key."""
    if shading == "PHONG":
        return ObjectPlan(obj, shading, (), "")
    slots = tuple((reading.objects.materials[m], features[m]) if m is not None and m in features
                  else (None, scene_reader.default_material_features()) for m in obj.slots)
    key = repr(([(m.name_full if m else None, f) for m, f in slots], shading,
                sorted(placement.identities.get(obj.pointer, {}).items())))
    return ObjectPlan(obj, shading, slots, key)


def _term_pass_warnings(planned: LookPlan) -> list[str]:
    """Per model group built (the first material that needs it), where term passes may
    overflow Cycles' stack."""
    if not planned.reading.settings.term_passes:
        return []
    lights = len(planned.reading.sources)
    seen, warnings = set(), []
    for material in planned.materials:
        kept = lights - len(material.dropped)
        if "PHONG" not in material.modes or material.model_key in seen:
            continue
        seen.add(material.model_key)
        if kept > TERM_PASS_LIGHTS:
            warnings.append(
                f"'{material.reading.name}': {kept} lights with term passes on: Cycles may "
                f"run out of shader stack above {TERM_PASS_LIGHTS} (measured: 40 overflow) "
                "and render the material wrong; turn the passes off, or raise the tolerance "
                "so that culling drops lights")
    return warnings


def _step_weights(planned: LookPlan) -> list[float]:
    """Each step's work, in units of one light's nodes: a step that builds a group no
    earlier step built weighs it (a model group or vertex model by its lights, an object's
    group by its slots), any other next to nothing (the steps' caches hit)."""
    built: set[object] = set()
    lights = len(planned.reading.sources)

    def first(key: object, weight: float) -> float:
        if key in built:
            return 0.0
        built.add(key)
        return weight

    weights = []
    for material in planned.materials:
        weight = STEP_WEIGHT
        if "PHONG" in material.modes:
            weight += first(("model", *material.model_key),
                            GROUP_WEIGHT + lights - len(material.dropped))
        weights.append(weight)
    for obj in planned.objects:
        weight = STEP_WEIGHT
        if obj.slots:
            weight += sum(first(("vertex", features, obj.shading), GROUP_WEIGHT + lights)
                          for _, features in obj.slots)
            weight += first(obj.group, SLOT_WEIGHT * len(obj.slots))
        weights.append(weight)
    return weights
