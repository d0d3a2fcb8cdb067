"""Live sync while editing: rebuild a scene's GL trees when what they must contain changes.

Values (colours, transforms, attenuation) reach the trees through drivers and need nothing
from here. What does: a light added, removed or retyped, a term switched on or off (a
colour leaving or reaching black), a scene switch. The check compares a cheap signature of
the scene's features with the last one built. Only edits run this; renders never do, so a
file renders the same where the add-on is absent. It waits while a modal Apply or bake runs
(``stepped``): a rebuild under the job would change what its cancel must leave as it was.
"""

from __future__ import annotations

import functools
import sys

import bpy
from bpy.app.handlers import persistent

from ..core import property_callbacks, scene_reader, stepped
from . import culling, lifecycle

_signatures: dict[int, object] = {}
_failures: dict[int, str] = {}  # the last rebuild that failed, per scene, until one succeeds
_busy = False
# Updates of these data-block types can change which terms a scene needs.
_STRUCTURAL = (bpy.types.Light, bpy.types.Material, bpy.types.Scene, bpy.types.Collection)


def signature(scene: bpy.types.Scene) -> object:
    return lifecycle.plan_of_update(scene).signature()


def remember(scene: bpy.types.Scene) -> None:
    _signatures[scene.as_pointer()] = signature(scene)


def forget(scene: bpy.types.Scene) -> None:
    _signatures.pop(scene.as_pointer(), None)
    _failures.pop(scene.as_pointer(), None)


def failure(scene: bpy.types.Scene) -> str | None:
    """Why the last automatic rebuild of the scene's look failed (None: it did not)."""
    return _failures.get(scene.as_pointer())


def _report_failure(scene: bpy.types.Scene, message: str) -> None:
    """Tell the user once per failure, not on every depsgraph update: on stderr, in the
    status bar and Info log (through an operator's report, from a timer, since a handler
    has no operator to report with), and in the Scene panel until a rebuild succeeds."""
    if _failures.get(scene.as_pointer()) == message:
        return
    _failures[scene.as_pointer()] = message
    print(message, file=sys.stderr)
    if not bpy.app.background:
        bpy.app.timers.register(functools.partial(_show, message), first_interval=0.0)


def _show(message: str) -> None:
    bpy.ops.gl_lighting.report_failure(message=message)


def refresh(scene: bpy.types.Scene) -> bool:
    """Rebuild the scene's GL trees if their features changed; True if it rebuilt."""
    global _busy
    if _busy or not scene.gl_lighting.is_applied:
        return False
    planned = lifecycle.plan_of_update(scene)
    current = planned.signature()
    if _signatures.get(scene.as_pointer()) == current:
        return False
    _busy = True
    try:
        lifecycle.update(scene, planned)
    except lifecycle.LookError as error:
        _report_failure(scene, f"GL Lighting: the look of scene '{scene.name}' was not "
                               f"updated: {error}")
        return False
    finally:
        _busy = False
    _signatures[scene.as_pointer()] = current
    _failures.pop(scene.as_pointer(), None)
    return True


def values_changed(id_: bpy.types.ID) -> None:
    """A GL value or switch of ``id_`` was set: refresh the scenes it may belong to."""
    if isinstance(id_, bpy.types.Scene):
        refresh(id_)
        return
    for scene in bpy.data.scenes:
        if scene.gl_lighting.is_applied:
            refresh(scene)


@persistent
def _on_depsgraph_update(scene: bpy.types.Scene, depsgraph: bpy.types.Depsgraph) -> None:
    if _busy or stepped.modal_job_running() or not scene.gl_lighting.is_applied:
        return
    scene = scene.original if scene.is_evaluated else scene
    moves_matter = None  # whether a move can change culling: found out only when needed
    for update in depsgraph.updates:
        id_ = update.id
        if isinstance(id_, _STRUCTURAL) or (isinstance(id_, bpy.types.Object)
                                            and not update.is_updated_transform):
            refresh(scene)
            return
        if isinstance(id_, bpy.types.Object) and update.is_updated_transform:
            if moves_matter is None:
                moves_matter = culling.may_cull_on_move(
                    scene_reader.read_lights(scene).sources, scene.gl_lighting.tolerance)
            if moves_matter:
                refresh(scene)
                return


@persistent
def _on_load(*_args) -> None:
    _signatures.clear()
    _failures.clear()


def register() -> None:
    property_callbacks.CHANGE_LISTENERS.append(values_changed)
    bpy.app.handlers.depsgraph_update_post.append(_on_depsgraph_update)
    bpy.app.handlers.load_post.append(_on_load)


def unregister() -> None:
    if values_changed in property_callbacks.CHANGE_LISTENERS:
        property_callbacks.CHANGE_LISTENERS.remove(values_changed)
    for handlers, handler in ((bpy.app.handlers.depsgraph_update_post, _on_depsgraph_update),
                              (bpy.app.handlers.load_post, _on_load)):
        if handler in handlers:
            handlers.remove(handler)
    _signatures.clear()
    _failures.clear()
