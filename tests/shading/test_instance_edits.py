"""Editing collection instances while the Gouraud look is live: a collection deleted or
unlinked from its Empties, an Empty deleted, the collection linked back, a deletion
undone. The look updates as for any other edit: what nothing draws any more keeps no
modifier or driver on deleted data and no Empty a slot it does not use, what is still drawn
is lit where each instance is (the float64 reference), and Revert leaves the file as the
same edit leaves it without the look."""

from __future__ import annotations

from collections.abc import Callable

import bpy
import pytest
import tree_dump as td
from test_instances import TAG, _check_corners, _cube, _empty, _point_lit_scene


def _scene(gl, shading: str = "GOURAUD") -> tuple:
    """``_point_lit_scene``'s cube (collection 'Source', drawn by A, B and, through
    'Nested', C) and a second cube 'Kept' of collection 'Kept', drawn by Empty K."""
    gls, cube, empties = _point_lit_scene()
    gls.scene.gl_lighting.shading = shading
    kit = bpy.data.collections.new("Kept")
    kept = _cube("Kept", bpy.data.materials["Cube"], kit)
    kept.location = (0.2, 0.3, -0.2)
    k = _empty("K", kit, gls.scene.collection, (1.0, -1.5, -1.3), (0.0, 25.0, 15.0),
               (0.8, 1.1, 0.9))
    return gls, cube, kept, empties, k


def _delete_collection(name: str) -> Callable[[], None]:
    return lambda: bpy.data.collections.remove(bpy.data.collections[name])


def _delete_empty() -> None:
    bpy.data.objects.remove(bpy.data.objects["A"])


def _unlink_source() -> None:
    for obj in bpy.data.objects:
        if obj.instance_collection == bpy.data.collections["Source"]:
            obj.instance_collection = None


# Each edit, and the Empties that still draw the cube after it.
EDITS = {
    "collection deleted": (_delete_collection("Source"), set()),
    "nested collection deleted": (_delete_collection("Nested"), {"A", "B"}),
    "empty deleted": (_delete_empty, {"B", "C"}),
    "collection unlinked": (_unlink_source, set()),
}


def _dangling_drivers() -> list[str]:
    """Drivers anywhere in the file with a target that is gone."""
    owners = [*bpy.data.node_groups, *(m.node_tree for m in bpy.data.materials if m.node_tree),
              *bpy.data.objects, *bpy.data.scenes]
    return [f"{owner.name}: {fcurve.data_path}"
            for owner in owners if owner.animation_data is not None
            for fcurve in owner.animation_data.drivers
            for variable in fcurve.driver.variables if variable.type != "CONTEXT_PROP"
            for target in list(variable.targets)[:1 + (variable.type.endswith("_DIFF"))]
            if target.id is None]


def _tagged() -> set[str]:
    return {o.name for o in bpy.data.objects if TAG in o}


@pytest.mark.parametrize("shading", ["FLAT", "GOURAUD"])
@pytest.mark.parametrize("edit", EDITS)
def test_the_look_follows_an_instance_edit_and_reverts_exactly(gl, edit, shading):
    change, drawing = EDITS[edit]
    _scene(gl, shading)
    change()
    td.settle()
    expected = td.dump_file()  # the same edit on the file without the look
    bpy.ops.wm.read_homefile(use_empty=True)

    gls, cube, kept, empties, k = _scene(gl, shading)
    gl.addon.look.apply(gls.scene)
    gl.addon.look.sync.remember(gls.scene)
    assert not _dangling_drivers()
    change()
    td.settle()  # the update handler rebuilds the look
    assert not _dangling_drivers(), _dangling_drivers()
    assert _tagged() == drawing | {"K"}
    if drawing:
        _check_corners(gls, cube, shading, {name: empties[name] for name in drawing})
    else:
        assert gl.addon.shading.vertex_shading.modifier(cube) is None
    _check_corners(gls, kept, shading, {"K": k})
    gl.addon.look.revert(gls.scene)
    td.settle()
    td.assert_same(expected, td.dump_file(), f"revert after the {edit}")


def test_a_collection_linked_back_is_lit_again(gl):
    """Unlinked from every Empty the cube is drawn nowhere; linked back, each Empty's
    instance is lit where it is again, and Revert gives back the file as it was."""
    gls, cube, kept, empties, k = _scene(gl)
    td.settle()
    before = td.dump_file()
    source = bpy.data.collections["Source"]
    drew = [o for o in bpy.data.objects if o.instance_collection == source]
    gl.addon.look.apply(gls.scene)
    gl.addon.look.sync.remember(gls.scene)
    _unlink_source()
    td.settle()
    assert gl.addon.shading.vertex_shading.modifier(cube) is None
    for obj in drew:
        obj.instance_collection = source
    td.settle()
    assert _tagged() == {"A", "B", "C", "K"}
    _check_corners(gls, cube, "GOURAUD", empties)
    _check_corners(gls, kept, "GOURAUD", {"K": k})
    gl.addon.look.revert(gls.scene)
    td.settle()
    td.assert_same(before, td.dump_file(), "revert after linking the collection back")


def test_undoing_the_deletion_brings_the_look_back(gl):
    """Ctrl-Z after deleting 'Source': the cube's instances are lit where they are again
    (the look's live state is restored with the file), and Revert gives the file back."""
    gls = _scene(gl)[0]
    td.settle()
    before = td.dump_file()
    gl.addon.look.apply(gls.scene)
    gl.addon.look.sync.remember(gls.scene)
    lights = [record.obj.name for record in gls.lights]
    assert bpy.ops.ed.undo_push(message="Apply GL Look") == {"FINISHED"}
    _delete_collection("Source")()
    td.settle()
    assert bpy.ops.ed.undo_push(message="Delete") == {"FINISHED"}
    assert bpy.ops.ed.undo() == {"FINISHED"}
    td.settle()
    gls.scene = bpy.context.scene  # undo gives the file's data-blocks anew
    for record, name in zip(gls.lights, lights, strict=True):
        record.obj = bpy.data.objects[name]
    objects = bpy.data.objects
    assert _tagged() == {"A", "B", "C", "K"} and not _dangling_drivers()
    _check_corners(gls, objects["Cube"], "GOURAUD", {name: objects[name] for name in "ABC"})
    _check_corners(gls, objects["Kept"], "GOURAUD", {"K": objects["K"]})
    gl.addon.look.revert(gls.scene)
    td.settle()
    td.assert_same(before, td.dump_file(), "revert after undoing the deletion")
