"""Bake the GL look into the scene's own data: colour attributes (per face corner) or images
(per texel of the active UV map), computed from the evaluated meshes (``bake_compute``),
shown unlit by the materials (``bake_nodes``), undone by Revert (``baked_data``).

Everything is checked first (one report naming every problem, nothing changed), computed
next and written at the end, so an interrupted bake (Esc, a progress callback that raises,
Ctrl-C) leaves no half-written attribute or image. A colour attribute goes into the
object's own mesh, so the evaluated mesh must have the same corners: an object whose
modifiers change the topology is skipped with a warning.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import bpy
import numpy as np
from mathutils import Matrix

from ...node_groups.group_sockets import fit_name
from .. import look
from ..core import baked_data, drawn, ownership, scene_reader, stepped
from ..core.reporting import Outcome
from . import compute, nodes

TARGETS = ("COLOR_ATTRIBUTE", "IMAGE")
COLOR_SPACES = ("AS_IS", "DISPLAY")
IMAGE_SIZES = (8, 16384)
MAX_NAME_BYTES = 67  # the longest attribute name Blender keeps (4.2 and 5.0, measured)
IMAGE_PREFIX = "GL Bake "
BACK_SUFFIX = " Back"
GEOMETRY_TYPES = {"CURVE", "SURFACE", "META", "FONT", "CURVES", "POINTCLOUD", "VOLUME",
                  "GPENCIL", "GREASEPENCIL"}



class BakeError(Exception):
    """The bake cannot run as asked; the message names what is wrong. Nothing was changed."""


@dataclass
class BakeOutcome(Outcome):
    """What a bake did: the objects it baked."""

    objects: list[str] = field(default_factory=list)

    def summary(self, target: str) -> str:
        what = "colour attributes" if target == "COLOR_ATTRIBUTE" else "images"
        text = f"GL Lighting: baked {what} of {len(self.objects)} object(s)"
        if self.skipped:
            text += f"; skipped {len(self.skipped)}"
        return text


def image_name(obj: bpy.types.Object) -> str:
    """``GL Bake <object>``, shortened with a digest where Blender would cut it (found again
    by the same name, never another object's)."""
    return fit_name(IMAGE_PREFIX, obj.name)


def _check_options(target: str, name: str, color_space: str, image_size: int) -> list[str]:
    problems = []
    if target not in TARGETS:
        problems.append(f"target must be one of {', '.join(TARGETS)}, not {target!r}")
    if color_space not in COLOR_SPACES:
        problems.append(f"color_space must be one of {', '.join(COLOR_SPACES)}, "
                        f"not {color_space!r}")
    if target == "COLOR_ATTRIBUTE" and not name.strip():
        problems.append("the attribute name is empty")
    elif target == "COLOR_ATTRIBUTE" and name.startswith("."):
        problems.append(f"the attribute name {name!r} begins with '.', which marks "
                        "Blender's internal attributes (hidden in the interface)")
    elif target == "COLOR_ATTRIBUTE" and len((name + BACK_SUFFIX).encode()) > MAX_NAME_BYTES:
        problems.append(f"the attribute name is too long: with '{BACK_SUFFIX}' (the back "
                        f"side's) it must fit in Blender's {MAX_NAME_BYTES} bytes")
    if target == "IMAGE" and not IMAGE_SIZES[0] <= image_size <= IMAGE_SIZES[1]:
        problems.append(f"image_size {image_size} is out of range "
                        f"({IMAGE_SIZES[0]}–{IMAGE_SIZES[1]})")
    return problems


def _candidates(scene: bpy.types.Scene, selected: list[bpy.types.Object] | None,
                target: str, name: str, skipped: list[str]) -> list[bpy.types.Object]:
    """The lit mesh objects to bake; BakeError naming every one that cannot be. Lit objects
    of other types (curves, text, …) are left out into ``skipped``, unless selected."""
    lit = look.applied_objects(scene)[1]
    problems = []
    if selected is None:
        objects = [o for o in lit if o.type == "MESH" and o.data.polygons]
        skipped += [f"'{o.name}' is a {o.type.lower()} object: convert it to a mesh to bake "
                    "its look" for o in lit if o.type != "MESH"]
        skipped += [f"'{o.name}' has no faces: nothing to bake" for o in lit
                    if o.type == "MESH" and not o.data.polygons]
    else:
        lit_ids = {o.as_pointer() for o in lit}
        objects = []
        for obj in selected:
            if obj.type in GEOMETRY_TYPES:
                problems.append(f"'{obj.name}' is a {obj.type.lower()} object, not a mesh")
            elif obj.type == "MESH" and obj.as_pointer() not in lit_ids:
                problems.append(f"'{obj.name}' has no GL look (apply it first)")
            elif obj.type == "MESH" and not obj.data.polygons:
                problems.append(f"'{obj.name}' has no faces to bake")
            elif obj.type == "MESH":
                objects.append(obj)
    users: dict[int, list[str]] = {}
    for obj in objects:
        mesh = obj.data
        users.setdefault(mesh.as_pointer(), []).append(obj.name)
        if mesh.library is not None or getattr(mesh, "override_library", None) is not None:
            problems.append(f"'{obj.name}': its mesh '{mesh.name}' is linked from a library "
                            "(read-only)")
        elif target == "IMAGE" and mesh.uv_layers.active is None:
            problems.append(f"'{obj.name}' has no UV map to bake an image on")
        elif target == "COLOR_ATTRIBUTE":
            for attribute in (name, name + BACK_SUFFIX):
                if attribute in mesh.attributes and not baked_data.is_ours(mesh, attribute):
                    problems.append(f"'{obj.name}': its mesh already has an attribute "
                                    f"'{attribute}' that no bake made (choose another name)")
        else:
            image = bpy.data.images.get(image_name(obj))
            if image is not None and not baked_data.is_our_image(image):
                problems.append(f"an image '{image.name}' exists that no bake made (rename "
                                "it to bake this object)")
    problems += [f"objects {', '.join(names)} share one mesh: make each single-user "
                 "(Object > Relations), as each is lit where it stands"
                 for names in users.values() if len(names) > 1]
    if target == "IMAGE":
        problems += _shared_materials(objects)
    if problems:
        raise BakeError("Cannot bake: " + "; ".join(problems))
    if not objects:
        raise BakeError("Nothing to bake: no mesh object has the GL look" if selected is None
                        else "Nothing to bake: no lit mesh object is selected")
    return objects


def _shared_materials(objects: list[bpy.types.Object]) -> list[str]:
    """An image per object needs a material per object."""
    users: dict[str, list[str]] = {}
    for obj in objects:
        for material in {s.material.name for s in obj.material_slots if s.material}:
            users.setdefault(material, []).append(obj.name)
    return [f"material '{m}' is used by {', '.join(names)}: each object's image needs its "
            "own material" for m, names in users.items() if len(names) > 1]


def _write_attribute(mesh: bpy.types.Mesh, name: str, rgba: np.ndarray):
    attribute = mesh.attributes.get(name)
    if attribute is not None and (attribute.data_type, attribute.domain) != (
            "FLOAT_COLOR", "CORNER"):
        mesh.attributes.remove(attribute)
        attribute = None
    if attribute is None:
        attribute = mesh.color_attributes.new(name, "FLOAT_COLOR", "CORNER")
    attribute.data.foreach_set("color", rgba.ravel())
    return attribute


def _write_attributes(result: compute.Result, name: str) -> None:
    mesh = result.obj.data
    found = baked_data.record(mesh)
    back = name + BACK_SUFFIX
    _write_attribute(mesh, name, result.front)
    if result.back is not None:
        _write_attribute(mesh, back, result.back)
    elif back in mesh.attributes and baked_data.is_ours(mesh, back):
        mesh.attributes.remove(mesh.attributes[back])  # an earlier two-sided bake's
    written = [name] + ([back] if result.back is not None else [])
    found["attributes"] = sorted({*found["attributes"], *written} & set(mesh.attributes.keys()))
    mesh[baked_data.RECORD] = found
    baked_data.set_color_index(mesh, name, name)


def _write_image(result: compute.Result) -> bpy.types.Image:
    name = image_name(result.obj)
    height, width = result.front.shape[:2]
    image = bpy.data.images.get(name)
    if image is not None and (not image.is_float or tuple(image.size) != (width, height)):
        bpy.data.images.remove(image)  # ours (checked before): replaced, never ``.001``
        image = None
    if image is None:
        image = bpy.data.images.new(name, width, height, alpha=True, float_buffer=True)
    image[baked_data.IMAGE_TAG] = True
    image.pixels.foreach_set(result.front.ravel())
    image.pack()  # saved inside the .blend (as OpenEXR, 32-bit float)
    mesh = result.obj.data
    found = baked_data.record(mesh)
    found["images"] = sorted({*found["images"], name})
    mesh[baked_data.RECORD] = found
    return image


class Bake:
    """One bake: checked when made (BakeError, nothing changed), computed one object per
    :meth:`step`, written by :meth:`write`. A bake dropped before :meth:`write` (Esc,
    Ctrl-C, an error) has changed nothing."""

    def __init__(self, scene: bpy.types.Scene, *, target: str = "COLOR_ATTRIBUTE",
                 name: str = "GL Bake", objects: list[bpy.types.Object] | None = None,
                 color_space: str = "AS_IS", image_size: int = 1024) -> None:
        problems = _check_options(target, name, color_space, image_size)
        if problems:
            raise BakeError("Cannot bake: " + "; ".join(problems))
        if scene != bpy.context.scene:
            raise BakeError(f"Cannot bake scene '{scene.name}': it is not the active scene")
        if not scene.gl_lighting.is_applied:
            raise BakeError("Nothing to bake: apply the GL look first")
        if scene.camera is None:  # the live look follows whichever view draws
            raise BakeError("Cannot bake: the scene has no camera, whose view the bake "
                            "lights (as the render does): add one or make one the scene "
                            "camera")
        self.scene, self.target, self.name = scene, target, name
        self.color_space, self.image_size = color_space, image_size
        self.report = BakeOutcome()
        self.objects = _candidates(scene, objects, target, name, self.report.skipped)
        self.shadings = look.object_shadings(scene, self.objects)[0]
        self.lighting = compute.Lighting.read(scene)
        self.depsgraph = bpy.context.evaluated_depsgraph_get()
        self.copies: dict[int, str] = {}  # object → a warning if baked: drawn several times
        self.matrices = self._placed()
        self.results: list[compute.Result] = []
        self.clamped: list[str] = []
        self.done = 0

    def _placed(self) -> dict[int, Matrix]:
        """Where each object is lit: where it is drawn, as the live look lights each drawn
        copy (an object only a collection instance draws, its collection excluded, is lit
        there). One drawn several times has one set of colours: lit where it stands (or
        its first instance draws it), with a warning (``copies``)."""
        matrices = {o.as_pointer(): o.matrix_world.copy() for o in self.objects}
        instanced = look.instanced_objects(self.scene)
        if not instanced.intersection(matrices):  # the walk below costs 0.5 ms an object
            return matrices
        found = drawn.draws(self.objects, self.depsgraph)
        for obj in self.objects:
            seen = found[obj.as_pointer()]
            own = [d for d in seen if not d.instancer]
            if not seen or own:  # not drawn in the viewport (hidden there) or drawn itself
                chosen = None
            else:
                chosen = seen[0]
                matrices[obj.as_pointer()] = chosen.matrix_world
            if len(seen) > 1:
                by = sorted({d.instancer for d in seen if d.instancer})
                where = "where it stands" if chosen is None else \
                    f"where '{chosen.instancer}' draws it"
                self.copies[obj.as_pointer()] = (
                    f"'{obj.name}' is drawn {len(seen)} times (by "
                    f"{', '.join(repr(n) for n in by)}{' and itself' if own else ''}): its "
                    f"one set of colours is lit {where}, and every copy shows it (make the "
                    "instances real to bake each)")
        return matrices

    @property
    def total(self) -> int:
        return len(self.objects)

    @property
    def next_name(self) -> str:
        return self.objects[self.done].name if self.done < self.total else ""

    @property
    def share_done(self) -> float:
        return self.done / max(self.total, 1)

    def step(self) -> bool:
        """Compute the next object; False once every object is computed."""
        if self.done == self.total:
            return False
        obj = self.objects[self.done]
        result, clamped = compute.compute(obj, self.matrices[obj.as_pointer()],
                                               self.depsgraph, self.lighting,
                                               self.shadings[obj.name_full], self.target,
                                               self.color_space, self.image_size,
                                               self.report.skipped)
        if result is not None:
            self.results.append(result)
            if obj.as_pointer() in self.copies:
                self.report.warnings.append(self.copies[obj.as_pointer()])
        if clamped:
            self.clamped.append(obj.name)
        self.done += 1
        return self.done < self.total

    def cancel(self) -> None:
        """Nothing is written before :meth:`write`: dropping the results undoes the steps."""
        self.results.clear()

    def write(self) -> BakeOutcome:
        """Store what :meth:`step` computed and show it in the materials."""
        while self.step():
            pass
        report, name = self.report, self.name
        if self.clamped:
            report.warnings.append(
                f"clamping is off: colours above 1 were clamped to 1 (glTF's range) on "
                f"{', '.join(repr(n) for n in self.clamped)}")
        baked = {r.obj.as_pointer() for r in self.results}
        materials: dict[str, tuple[bpy.types.Material, compute.Result]] = {}
        for result in self.results:
            if self.target == "COLOR_ATTRIBUTE":
                _write_attributes(result, name)
            else:
                result.image = _write_image(result)
            report.objects.append(result.obj.name)
            for slot in result.obj.material_slots:
                if slot.material is not None and ownership.is_applied(slot.material):
                    materials[slot.material.name_full] = (slot.material, result)
        for material, result in materials.values():
            if self.target == "COLOR_ATTRIBUTE":
                back = name + BACK_SUFFIX if result.back is not None else None
                nodes.show_attribute(material, name, back)
            else:
                nodes.show_image(material, result.image, result.uv_map)
        lit = {o.as_pointer() for o in look.applied_objects(self.scene)[1]}
        sharing = [o for o in scene_reader.scene_objects(self.scene)
                   if o.as_pointer() not in baked and o.type in scene_reader.SURFACE_TYPES
                   and any(s.material and s.material.name_full in materials
                           for s in o.material_slots)]
        unbaked = sorted(o.name for o in sharing if o.as_pointer() in lit)
        if unbaked:
            report.warnings.append(f"{', '.join(repr(n) for n in unbaked)} share a baked "
                                   "material but were not baked: they show it without the "
                                   "bake")
        unlit = sorted(o.name for o in sharing if o.as_pointer() not in lit)
        if unlit:
            report.warnings.append(f"{', '.join(repr(n) for n in unlit)} share a baked "
                                   "material without having the GL look: renders show their "
                                   "own shader, a glTF export the baked material (the "
                                   "exporter reads the active output only)")
        return report


def bake(scene: bpy.types.Scene, *, progress: stepped.Progress | None = None, **options
         ) -> BakeOutcome:
    """Bake the GL look of the scene's lit objects at the current frame (options: those of
    :class:`Bake`). ``progress(done, total, next object)`` is called before each object and
    once at the end; whatever it raises stops the bake with nothing written."""
    return stepped.run(Bake(scene, **options), progress)
