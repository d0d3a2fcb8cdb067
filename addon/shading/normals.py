"""Operators that choose a mesh's normals, and give back exactly the ones it had.

``gl_lighting.set_normals(method=...)`` works on the selected mesh objects (or the active one):

* ``FLAT``: every face flat (``sharp_face``), no custom normals;
* ``SMOOTH``: Blender's own smooth normals: every face smooth, no sharp edges, no custom normals;
* ``SMOOTH_BY_ANGLE``: smooth, with exactly the edges sharper than ``angle`` marked sharp;
* ``MEAN`` / ``AREA`` / ``ANGLE``: vertex normals computed by ``normals_math`` (plain mean,
  area-weighted, angle-weighted) written as custom normals, every face smooth, no sharp edges;
* ``ANALYTIC``: the exact normals the mesh carries in its ``gl_analytic_normal`` point
  attribute (``sample_scenes/analytic_surfaces.py`` makes such meshes), written the same way.

``gl_lighting.restore_normals()`` gives back what the mesh had before its first
``set_normals``: custom normals, ``sharp_edge`` and ``sharp_face`` (values, and whether the
attribute existed at all).  The first change backs them up *in the mesh* (hidden attributes
``.gl_normals_backup.*`` and the custom property ``gl_normals_backup``), so the backup is saved
with the file and survives reloading; later changes keep that first backup.

Exactness of the custom normals: where they are an attribute (``custom_normal`` in Blender
4.5+, encoded as two int16 per corner relative to Blender's own "corner fan" spaces) the raw
attribute is copied back bit for bit.  Before that (Blender 4.2) they are hidden from Python,
so the decoded corner normals are kept and written back with ``normals_split_custom_set``;
re-encoding a decoded normal often lands one int16 step off, so the input is searched for
until every corner normal reads back bit-identical (see ``_set_corner_normals_exactly``); in
the rare case the search gives up, the restore reports how many degrees are left (~1e-5°).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import cast

import bpy
import numpy as np

from ..core import checks
from ..core.reporting import Outcome, send_notes
from . import normals_math

ANALYTIC_ATTRIBUTE = "gl_analytic_normal"
BACKUP_KEY = "gl_normals_backup"
BACKUP_PREFIX = ".gl_normals_backup."
CUSTOM_NORMAL = "custom_normal"  # Blender 4.5+: custom normals are this corner attribute
SHARP_ATTRIBUTES = (("sharp_edge", "EDGE"), ("sharp_face", "FACE"))
_FORMAT = 1
# Blender 4.2 re-encoding of custom normals: half-error nudges, then float32-ulp search; in
# tests all corners of 59 meshes in 60 came back bit-identical within 14 tries.
_NUDGES = 4
_EXACT_TRIES = 40

METHODS = (
    ("FLAT", "Flat", "Every face flat: one normal per face (GL_FLAT look)"),
    ("SMOOTH", "Smooth", "Blender's own smooth normals (angle-weighted), no sharp edges"),
    ("SMOOTH_BY_ANGLE", "Smooth by Angle",
     "Smooth, with the edges sharper than the angle marked sharp"),
    ("MEAN", "Mean", "Custom normals: normalised plain mean of the adjacent face normals"),
    ("AREA", "Area Weighted", "Custom normals: face normals weighted by face area"),
    ("ANGLE", "Angle Weighted",
     "Custom normals: face normals weighted by corner angle (as Blender computes them)"),
    ("ANALYTIC", "Analytic",
     f"Custom normals: the exact normals stored in the '{ANALYTIC_ATTRIBUTE}' point attribute"),
)
_CUSTOM_METHODS = {"MEAN", "AREA", "ANGLE", "ANALYTIC"}

# data_type -> (foreach key, components, numpy dtype) for attributes we copy bit for bit
_ATTRIBUTE_LAYOUT = {
    "BOOLEAN": ("value", 1, np.bool_),
    "INT16_2D": ("value", 2, np.int16),
    "INT32_2D": ("value", 2, np.int32),
    "INT": ("value", 1, np.int32),
    "FLOAT": ("value", 1, np.float32),
    "FLOAT2": ("vector", 2, np.float32),
    "FLOAT_VECTOR": ("vector", 3, np.float32),
}


class NormalsError(RuntimeError):
    """A mesh cannot be given the normals asked for; the message says why."""


@dataclass
class NormalsOutcome(Outcome):
    """What a normals operation did: the meshes it changed."""

    changed: list[str] = field(default_factory=list)


# --- which meshes ---------------------------------------------------------------------------

def _users_by_mesh() -> dict[int, list[bpy.types.Object]]:
    users: dict[int, list[bpy.types.Object]] = {}
    for obj in bpy.data.objects:
        if obj.type == "MESH":
            users.setdefault(obj.data.as_pointer(), []).append(obj)
    return users


def target_meshes(objects: Iterable[bpy.types.Object], report: NormalsOutcome
                  ) -> list[tuple[bpy.types.Mesh, bpy.types.Object]]:
    """Each editable mesh of ``objects`` once, with one object using it; the rest reported."""
    found: dict[int, tuple[bpy.types.Mesh, bpy.types.Object]] = {}
    users_by_mesh = _users_by_mesh()
    for obj in objects:
        if obj.type != "MESH":
            report.skipped.append(f"'{obj.name}' is not a mesh object ({obj.type.lower()})")
            continue
        mesh = obj.data
        if mesh.as_pointer() in found:
            continue
        if mesh.library is not None or not mesh.is_editable:
            where = mesh.library.filepath if mesh.library is not None else "a library"
            report.skipped.append(f"mesh '{mesh.name}' of '{obj.name}' is linked from {where} "
                                  "and cannot be edited")
            continue
        found[mesh.as_pointer()] = (mesh, obj)
        users = users_by_mesh.get(mesh.as_pointer(), [obj])
        if len(users) > 1:
            names = ", ".join(f"'{user.name}'" for user in users)
            report.warnings.append(f"mesh '{mesh.name}' is shared by {names}: its normals "
                                   "change for all of them")
    return list(found.values())


# --- attribute helpers ----------------------------------------------------------------------

def _domain_size(mesh: bpy.types.Mesh, domain: str) -> int:
    return {"POINT": len(mesh.vertices), "EDGE": len(mesh.edges),
            "FACE": len(mesh.polygons), "CORNER": len(mesh.loops)}[domain]


def _read_attribute(mesh: bpy.types.Mesh, name: str) -> np.ndarray:
    attribute = mesh.attributes[name]
    key, width, dtype = _ATTRIBUTE_LAYOUT[attribute.data_type]
    values = np.empty(_domain_size(mesh, attribute.domain) * width, dtype=dtype)
    attribute.data.foreach_get(key, values)
    return values


def _remove_attribute(mesh: bpy.types.Mesh, name: str) -> None:
    attribute = mesh.attributes.get(name)
    if attribute is not None:
        mesh.attributes.remove(attribute)


def _write_attribute(mesh: bpy.types.Mesh, name: str, data_type: str, domain: str,
                     values: np.ndarray) -> None:
    """(Re)create attribute ``name`` with exactly this type, domain and raw values."""
    attribute = mesh.attributes.get(name)
    if attribute is not None and (attribute.data_type, attribute.domain) != (data_type, domain):
        mesh.attributes.remove(attribute)
        attribute = None
    if attribute is None:
        attribute = mesh.attributes.new(name, data_type, domain)
    attribute.data.foreach_set(_ATTRIBUTE_LAYOUT[data_type][0], values)


def _copyable(mesh: bpy.types.Mesh, name: str) -> bool:
    attribute = mesh.attributes.get(name)
    return attribute is not None and attribute.data_type in _ATTRIBUTE_LAYOUT


# --- mesh arrays ----------------------------------------------------------------------------

def mesh_arrays(mesh: bpy.types.Mesh) -> tuple[np.ndarray, normals_math.Polygons]:
    """Vertex positions (V, 3) and the polygons, for ``normals_math``."""
    positions = np.empty(len(mesh.vertices) * 3, dtype=np.float32)
    mesh.vertices.foreach_get("co", positions)
    corner_verts = np.empty(len(mesh.loops), dtype=np.int32)
    mesh.loops.foreach_get("vertex_index", corner_verts)
    sizes = np.empty(len(mesh.polygons), dtype=np.int32)
    mesh.polygons.foreach_get("loop_total", sizes)
    offsets = np.concatenate(([0], np.cumsum(sizes, dtype=np.int64)))
    return positions.reshape(-1, 3), normals_math.Polygons(corner_verts.astype(np.int64),
                                                           offsets)


def corner_normals(mesh: bpy.types.Mesh) -> np.ndarray:
    """``Mesh.corner_normals`` as float32 (C, 3)."""
    values = np.empty(len(mesh.loops) * 3, dtype=np.float32)
    mesh.corner_normals.foreach_get("vector", values)
    return values.reshape(-1, 3)


def _counts(mesh: bpy.types.Mesh) -> list[int]:
    return [len(mesh.vertices), len(mesh.edges), len(mesh.polygons), len(mesh.loops)]


# --- backup ---------------------------------------------------------------------------------

def has_backup(mesh: bpy.types.Mesh) -> bool:
    return BACKUP_KEY in mesh


def _backup(mesh: bpy.types.Mesh) -> None:
    """Keep the mesh's normal state before its first change (a later change keeps this)."""
    if has_backup(mesh):
        return
    info: dict[str, object] = {"format": _FORMAT, "counts": _counts(mesh)}
    for name, domain in SHARP_ATTRIBUTES:
        present = _copyable(mesh, name)
        info[name] = int(present)
        if present:
            _write_attribute(mesh, BACKUP_PREFIX + name, "BOOLEAN", domain,
                             _read_attribute(mesh, name))
    if not mesh.has_custom_normals:
        info["custom"] = "NONE"
    elif _copyable(mesh, CUSTOM_NORMAL):  # raw, bit for bit
        attribute = mesh.attributes[CUSTOM_NORMAL]
        info.update(custom="ATTRIBUTE", custom_type=attribute.data_type,
                    custom_domain=attribute.domain)
        _write_attribute(mesh, BACKUP_PREFIX + CUSTOM_NORMAL, attribute.data_type,
                         attribute.domain, _read_attribute(mesh, CUSTOM_NORMAL))
    else:  # Blender 4.2: only the decoded corner normals are reachable
        info["custom"] = "CORNER_NORMALS"
        _write_attribute(mesh, BACKUP_PREFIX + "corner_normal", "FLOAT_VECTOR", "CORNER",
                         corner_normals(mesh).ravel())
    mesh[BACKUP_KEY] = info


def _drop_backup(mesh: bpy.types.Mesh) -> None:
    for name in (*(n for n, _ in SHARP_ATTRIBUTES), CUSTOM_NORMAL, "corner_normal"):
        _remove_attribute(mesh, BACKUP_PREFIX + name)
    del mesh[BACKUP_KEY]


# --- the normal state -----------------------------------------------------------------------

def clear_custom_normals(mesh: bpy.types.Mesh, obj: bpy.types.Object) -> None:
    if CUSTOM_NORMAL in mesh.attributes:
        _remove_attribute(mesh, CUSTOM_NORMAL)
    if mesh.has_custom_normals:  # Blender 4.2: not an attribute, only the operator clears it
        with bpy.context.temp_override(object=obj, active_object=obj,
                                       selected_objects=[obj], selected_editable_objects=[obj]):
            bpy.ops.mesh.customdata_custom_splitnormals_clear()


def _smooth_everywhere(mesh: bpy.types.Mesh, obj: bpy.types.Object) -> None:
    clear_custom_normals(mesh, obj)
    mesh.shade_smooth()
    _remove_attribute(mesh, "sharp_edge")


def _vertex_normals(mesh: bpy.types.Mesh, method: str) -> np.ndarray:
    if method == "ANALYTIC":
        attribute = mesh.attributes.get(ANALYTIC_ATTRIBUTE)
        if attribute is None:
            raise NormalsError(f"mesh '{mesh.name}' has no '{ANALYTIC_ATTRIBUTE}' attribute "
                               "with analytic normals")
        if (attribute.data_type, attribute.domain) != ("FLOAT_VECTOR", "POINT"):
            raise NormalsError(f"'{ANALYTIC_ATTRIBUTE}' of mesh '{mesh.name}' is "
                               f"{attribute.data_type} on {attribute.domain}, not a "
                               "FLOAT_VECTOR point attribute")
        values = _read_attribute(mesh, ANALYTIC_ATTRIBUTE).reshape(-1, 3)
        if not np.isfinite(values).all():
            raise NormalsError(f"'{ANALYTIC_ATTRIBUTE}' of mesh '{mesh.name}' is not finite")
        return normals_math.normalized(values)  # zero: "no normal", keeps Blender's default
    positions, polygons = mesh_arrays(mesh)
    # the other _CUSTOM_METHODS are the weightings of normals_math
    return normals_math.vertex_normals(positions, polygons, cast(normals_math.Method, method))


def apply_method(mesh: bpy.types.Mesh, obj: bpy.types.Object, method: str,
                 angle: float = math.radians(30.0)) -> None:
    """Give ``mesh`` the normals of ``method`` (backing up its state first)."""
    normals = _vertex_normals(mesh, method) if method in _CUSTOM_METHODS else None
    _backup(mesh)
    if method == "FLAT":
        clear_custom_normals(mesh, obj)
        mesh.shade_flat()
    elif method == "SMOOTH":
        _smooth_everywhere(mesh, obj)
    elif method == "SMOOTH_BY_ANGLE":
        _smooth_everywhere(mesh, obj)
        mesh.set_sharp_from_angle(angle=angle)
    elif normals is not None:
        _smooth_everywhere(mesh, obj)
        mesh.normals_split_custom_set_from_vertices(normals.astype(np.float32))
    else:
        raise ValueError(f"unknown normals method {method!r}")
    mesh.update()


# --- restore --------------------------------------------------------------------------------

def _restore_sharp(mesh: bpy.types.Mesh, info) -> None:
    for name, domain in SHARP_ATTRIBUTES:
        if info[name]:
            _write_attribute(mesh, name, "BOOLEAN", domain,
                             _read_attribute(mesh, BACKUP_PREFIX + name))
        else:
            _remove_attribute(mesh, name)


def _fan_groups(mesh: bpy.types.Mesh, wanted: np.ndarray) -> np.ndarray:
    """A label per corner, equal for corners of one vertex with the same wanted normal (so
    every corner of a smooth fan gets the same input and Blender splits no fan)."""
    corner_verts = np.empty(len(mesh.loops), dtype=np.int32)
    mesh.loops.foreach_get("vertex_index", corner_verts)
    keys = np.column_stack([corner_verts.astype(np.float64), wanted])
    return np.unique(keys, axis=0, return_inverse=True)[1].reshape(-1)


def _ulp_jitter(centre: np.ndarray, groups: np.ndarray, rng: np.random.Generator,
                width: int) -> np.ndarray:
    """``centre`` (float32) moved by up to ``width`` float32 ulps per component, per group."""
    steps = rng.integers(-width, width + 1, (int(groups.max()) + 1, 3))[groups]
    return (centre + steps * np.spacing(np.abs(centre))).astype(np.float64)


def _set_corner_normals_exactly(mesh: bpy.types.Mesh, wanted: np.ndarray) -> None:
    """Custom normals that decode to exactly ``wanted`` (C, 3) float32, if the search gets
    there (``_deviation`` tells how close it got).

    Blender re-encodes in float32: decoding then encoding often lands one int16 step off
    (mostly one below), so first nudge the input by half the error.  Close to a fan's own normal the
    float32 dot product resolves angles more coarsely than int16 steps, so some steps are hit
    only by inputs a few float32 ulps apart: then try random ulp offsets (seeded, so a
    restore is reproducible), leaving corners that already read back right alone.
    """
    groups = _fan_groups(mesh, wanted)
    rng = np.random.default_rng(0)
    given = wanted.astype(np.float64)
    centre = None
    for attempt in range(_EXACT_TRIES):
        mesh.normals_split_custom_set(given)
        got = corner_normals(mesh)
        off = (got != wanted).any(axis=1)
        if not off.any():
            return
        if attempt < _NUDGES:
            given[off] += 0.5 * (wanted[off].astype(np.float64) - got[off])
            continue
        if centre is None:
            centre = given.astype(np.float32)
        width = 1 + (attempt - _NUDGES) // 8
        given[off] = _ulp_jitter(centre[off], groups[off], rng, width)


def _restore_custom(mesh: bpy.types.Mesh, obj: bpy.types.Object, info) -> None:
    kind = info["custom"]
    clear_custom_normals(mesh, obj)
    if kind == "ATTRIBUTE":
        _write_attribute(mesh, CUSTOM_NORMAL, info["custom_type"], info["custom_domain"],
                         _read_attribute(mesh, BACKUP_PREFIX + CUSTOM_NORMAL))
    elif kind == "CORNER_NORMALS":
        _set_corner_normals_exactly(mesh, _backed_up_corner_normals(mesh))


def _backed_up_corner_normals(mesh: bpy.types.Mesh) -> np.ndarray:
    return _read_attribute(mesh, BACKUP_PREFIX + "corner_normal").reshape(-1, 3)


def _deviation(mesh: bpy.types.Mesh, info) -> float:
    """Degrees the restored corner normals are off the backed-up ones (0.0 when bit-equal);
    only the 4.2 way can be off, the attribute copy is exact by construction."""
    if info["custom"] != "CORNER_NORMALS":
        return 0.0
    got, wanted = corner_normals(mesh), _backed_up_corner_normals(mesh)
    if np.array_equal(got, wanted):
        return 0.0
    return max(float(normals_math.angular_error_deg(got, wanted).max()), 1e-12)


def restore(mesh: bpy.types.Mesh, obj: bpy.types.Object) -> float | None:
    """Give back the backed-up normal state and drop the backup; ``None`` if there was no
    backup, else the worst angle (degrees) a custom normal is still off, 0.0 when exact."""
    if not has_backup(mesh):
        return None
    info = mesh[BACKUP_KEY]
    if info.get("format") != _FORMAT:
        raise NormalsError(f"mesh '{mesh.name}' has a normals backup of an unknown format")
    if list(info["counts"]) != _counts(mesh):
        raise NormalsError(f"mesh '{mesh.name}' changed its geometry since its normals were "
                           "backed up; not restored (the backup is kept)")
    _restore_sharp(mesh, info)  # first: 4.2 encodes custom normals relative to sharpness
    _restore_custom(mesh, obj, info)
    _restore_sharp(mesh, info)  # setting custom normals may have added a "sharp_edge" layer
    worst = _deviation(mesh, info)
    _drop_backup(mesh)
    mesh.update()
    return worst


# --- whole operations -----------------------------------------------------------------------

def set_normals(objects: Iterable[bpy.types.Object], method: str,
                angle: float = math.radians(30.0)) -> NormalsOutcome:
    report = NormalsOutcome()
    for mesh, obj in target_meshes(objects, report):
        try:
            apply_method(mesh, obj, method, angle)
        except NormalsError as error:
            report.skipped.append(str(error))
            continue
        report.changed.append(mesh.name)
    return report


def restore_normals(objects: Iterable[bpy.types.Object]) -> NormalsOutcome:
    report = NormalsOutcome()
    for mesh, obj in target_meshes(objects, report):
        try:
            worst = restore(mesh, obj)
        except NormalsError as error:
            report.skipped.append(str(error))
            continue
        if worst is None:
            continue
        if worst > 0.0:
            report.warnings.append(f"mesh '{mesh.name}': custom normals restored to within "
                                   f"{worst:.2g}°, not bit for bit")
        report.changed.append(mesh.name)
    return report


def _context_objects(context: bpy.types.Context) -> list[bpy.types.Object]:
    """The selected objects, or the active one when nothing is selected."""
    selected = list(context.selected_objects)
    if selected:
        return selected
    return [context.active_object] if context.active_object is not None else []


class _ObjectMode:
    """Run in Object Mode: edit-mode meshes keep their data in BMesh, which would overwrite
    what is written to the mesh; go back to Edit Mode afterwards."""

    def __init__(self, context: bpy.types.Context) -> None:
        self.was_editing = context.mode == "EDIT_MESH"

    def __enter__(self) -> None:
        if self.was_editing:
            bpy.ops.object.mode_set(mode="OBJECT")

    def __exit__(self, *exc) -> None:
        if self.was_editing:
            bpy.ops.object.mode_set(mode="EDIT")


def _mesh_list(names: list[str]) -> str:
    shown = ", ".join(f"'{name}'" for name in names[:5])
    return shown + (f" and {len(names) - 5} more" if len(names) > 5 else "")


class GL_LIGHTING_OT_set_normals(bpy.types.Operator):
    """Set the normals of the selected meshes: flat, smooth, or vertex normals computed by a
    chosen averaging (the first change backs up the original normals for Restore Normals)"""

    bl_idname = "gl_lighting.set_normals"
    bl_label = "Set Normals"
    bl_options = {"REGISTER", "UNDO"}

    method: bpy.props.EnumProperty(name="Method", items=METHODS, default="SMOOTH")
    angle: bpy.props.FloatProperty(
        name="Angle", subtype="ANGLE", default=math.radians(30.0), min=0.0, max=math.pi,
        description="Smooth by Angle: edges between faces at a larger angle are sharp")

    @classmethod
    def poll(cls, context: bpy.types.Context) -> bool:
        objects = list(context.selected_objects) or [context.active_object]
        return checks.allowed(cls, None if any(o is not None and o.type == "MESH" for o in objects)
                              else "Select a mesh object: normals are set on the selected meshes")

    def draw(self, context: bpy.types.Context) -> None:
        self.layout.prop(self, "method")
        if self.method == "SMOOTH_BY_ANGLE":
            self.layout.prop(self, "angle")

    def execute(self, context: bpy.types.Context) -> set[str]:
        objects = _context_objects(context)
        with _ObjectMode(context):
            report = set_normals(objects, self.method, self.angle)
        send_notes(self, report)
        if not report.changed:
            if report.skipped:
                self.report({"ERROR"}, "GL Lighting: no normals changed: "
                                       + "; ".join(report.skipped))
            else:
                self.report({"WARNING"}, "GL Lighting: no mesh object selected")
            return {"CANCELLED"}
        label = dict((key, name) for key, name, _ in METHODS)[self.method]
        self.report({"INFO"}, f"GL Lighting: {label} normals on {len(report.changed)} mesh(es): "
                              f"{_mesh_list(report.changed)}")
        return {"FINISHED"}


class GL_LIGHTING_OT_restore_normals(bpy.types.Operator):
    """Give the selected meshes back the normals, sharp edges and face smoothing they had
    before their first Set Normals"""

    bl_idname = "gl_lighting.restore_normals"
    bl_label = "Restore Normals"
    bl_options = {"REGISTER", "UNDO"}

    all_meshes: bpy.props.BoolProperty(
        name="All Meshes", default=False,
        description="Every mesh object of the file whose normals were changed, not only the "
                    "selected ones")

    def execute(self, context: bpy.types.Context) -> set[str]:
        if self.all_meshes:
            objects = [obj for obj in bpy.data.objects
                       if obj.type == "MESH" and has_backup(obj.data)]
        else:
            objects = _context_objects(context)
        with _ObjectMode(context):
            report = restore_normals(objects)
        send_notes(self, report)
        if not report.changed:
            self.report({"INFO"}, "GL Lighting: no normals to restore")
            return {"CANCELLED"}
        self.report({"INFO"}, f"GL Lighting: restored the normals of {len(report.changed)} "
                              f"mesh(es): {_mesh_list(report.changed)}")
        return {"FINISHED"}


classes = (GL_LIGHTING_OT_set_normals, GL_LIGHTING_OT_restore_normals)

register, unregister = bpy.utils.register_classes_factory(classes)
