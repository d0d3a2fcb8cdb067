"""What Blender calls back from the ``gl_lighting`` property groups: getters, setters and
updates.

This module imports no ``bpy`` (only for type checking), on purpose. Blender 4.2 keeps the
callbacks of a property group after the group is unregistered, until the process ends; when
Python shuts down, the globals of a module that has died by then stay alive through such a
callback and are never cleared. A ``bpy`` among them keeps the ``bpy`` module alive, so
Blender is never shut down while Python runs, and the process segfaults in its exit
handlers (measured on 4.2.23: exit code -11 after any script that enabled the add-on, with
these callbacks in the module that builds the groups; 5.0 exits cleanly).
``tests/extension/test_install.py`` ends a script with the add-on enabled.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING

from ...node_groups.equation.parameters import Parameter
from . import ownership, storage

if TYPE_CHECKING:
    import bpy

# Who hears that a GL value or switch changed: the look's live sync (``look/sync.py``)
# appends itself when it registers. The property groups are the scripting API every feature
# reads, so they know no feature.
CHANGE_LISTENERS: list[Callable[[bpy.types.ID], None]] = []


def changed(id_: bpy.types.ID) -> None:
    for listener in CHANGE_LISTENERS:
        listener(id_)


def value_accessors(parameter: Parameter) -> tuple[Callable, Callable]:
    """The get and set of a GL value's proxy: its custom property, validated."""
    def get(self):
        return storage.get_value(self.id_data, parameter)

    def set_(self, value):
        storage.set_value(self.id_data, parameter, value)
        if not self.id_data.is_evaluated:
            changed(self.id_data)

    return get, set_


def rebuild(self, context) -> None:
    changed(self.id_data)


def get_tolerance(self) -> float:
    return self.get("tolerance", 0.0)


def set_tolerance(self, value: float) -> None:
    """NaN has no place in the range (Blender would store it): refused, as GL values are."""
    if math.isnan(value):
        raise ValueError("tolerance cannot be NaN; the value was left unchanged")
    self["tolerance"] = min(max(value, 0.0), 1.0)  # a setter gets the value unclamped


def node_count(self) -> int:
    return ownership.node_count(self.id_data)


def spot_cutoff(self) -> float:
    light = self.id_data
    return 180.0 if light.type != "SPOT" else light.spot_size * 90.0 / math.pi
