"""Driving a modal operator headless: a stand-in for the window manager's event loop."""

from __future__ import annotations

from types import SimpleNamespace

import bpy
import tree_dump as td


class FakeModal:
    """GL_LIGHTING_OT_apply's modal methods on a plain object, with its job started as
    ``invoke`` starts it."""

    def __init__(self, gl, scene: bpy.types.Scene) -> None:
        cls = bpy.types.GL_LIGHTING_OT_apply
        self._timer, self.what = None, cls.what
        self.reports: list[tuple[set, str]] = []
        for name in ("modal", "cancel", "_begin", "_stop", "_finish"):
            setattr(self, name, getattr(cls, name).__get__(self))
        self._begin(bpy.context, gl.addon.look.start_apply(scene))

    def report(self, kind: set, text: str) -> None:
        self.reports.append((kind, text))


def run_modal(operator: FakeModal, esc_after: int | None,
              window_manager=None) -> list[set[str]]:
    """Tick the operator until it ends (Esc at tick ``esc_after``), evaluating the
    depsgraph between ticks as Blender's event loop does (its update handlers run)."""
    context = SimpleNamespace(window_manager=window_manager or bpy.context.window_manager,
                              scene=bpy.context.scene)
    results, ticks = [], 0
    while not results or results[-1] == {"RUNNING_MODAL"}:
        td.settle()
        event = "ESC" if ticks == esc_after else "TIMER"
        results.append(operator.modal(context, SimpleNamespace(type=event, value="PRESS")))
        ticks += 1
    return results
