"""The GL look of a scene: Apply, live update and Revert (``lifecycle``: read, plan, build),
what a pass builds (``plan``), the look inside the user's material tree (``material_tree``),
the operators, live rebuilds (``sync``), light culling (``culling``) and the take-up of
looks applied with 0.1.0 (``legacy_looks``).

The names below are what the other features (bake, inspector, comparison) and scripts use.
"""

from __future__ import annotations

from . import operators, sync
from .lifecycle import (
    Build,
    LookError,
    LookOutcome,
    applied_materials,
    applied_objects,
    apply,
    instanced_objects,
    object_shadings,
    plan_of_update,
    revert,
    start_apply,
    update,
)
from .plan import LookPlan

__all__ = ["Build", "LookError", "LookOutcome", "LookPlan", "applied_materials",
           "applied_objects", "apply", "instanced_objects", "object_shadings", "plan_of_update",
           "revert", "start_apply", "update"]


def register() -> None:
    operators.register()
    sync.register()


def unregister() -> None:
    sync.unregister()
    operators.unregister()
