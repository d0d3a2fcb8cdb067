"""Temporary changes that are undone exactly: every attribute the comparison sets is recorded
before its first change and written back in reverse order, nodes it adds are removed.

Undo would not do: a render cannot run inside an undo step, and the user's own undo history
must stay as it was.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import bpy


def _plain(value: Any) -> Any:
    """A copy that does not follow the RNA value (arrays, colours, vectors)."""
    if isinstance(value, (bool, int, float, str, set)) or value is None:
        return set(value) if isinstance(value, set) else value
    try:
        return tuple(value)
    except TypeError:
        return value


def _is_unset(owner: Any, name: str) -> bool:
    """A property stored as an ID property (add-ons' ones, such as Cycles' settings in 4.2)
    that was never set: restoring it means unsetting it, not writing its default."""
    try:
        return not owner.is_property_set(name)
    except (TypeError, AttributeError):
        return False


class Restorer:
    """Records changes; :meth:`restore` undoes them all, newest first, even if some fail."""

    def __init__(self) -> None:
        self._undo: list[Callable[[], None]] = []
        self._seen: set[tuple[int, str]] = set()

    def set(self, owner: Any, name: str, value: Any) -> None:
        """``setattr(owner, name, value)``, remembering the value it replaces (once)."""
        key = (owner.as_pointer(), name)
        if key not in self._seen:
            self._seen.add(key)
            if _is_unset(owner, name):  # 4.2 would keep storage for a value never set
                self._undo.append(lambda: owner.property_unset(name))
            else:
                old = _plain(getattr(owner, name))
                self._undo.append(lambda: setattr(owner, name, old))
        if _plain(getattr(owner, name)) != _plain(value):
            setattr(owner, name, value)

    def on_restore(self, undo: Callable[[], None]) -> None:
        """Run ``undo`` when restoring (in reverse order with the recorded values)."""
        self._undo.append(undo)

    def new_node(self, tree: bpy.types.NodeTree, bl_idname: str) -> bpy.types.Node:
        """A node that is removed again on restore."""
        node = tree.nodes.new(bl_idname)
        name = node.name
        self._undo.append(lambda: tree.nodes.remove(tree.nodes[name])
                          if name in tree.nodes else None)
        return node

    def restore(self) -> list[str]:
        """Undo everything; returns the errors of steps that failed (the others still ran)."""
        errors = []
        while self._undo:
            undo = self._undo.pop()
            try:
                undo()
            except Exception as error:  # keep restoring the rest
                errors.append(f"{type(error).__name__}: {error}")
        self._seen.clear()
        return errors

    def __bool__(self) -> bool:
        return bool(self._undo)
