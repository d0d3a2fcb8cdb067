"""How every operator tells the user what it skipped and why."""

from __future__ import annotations

import bpy


def send_notes(operator: bpy.types.Operator, outcome) -> None:
    """Report ``outcome.skipped`` and ``outcome.warnings`` (lists of messages) as warnings."""
    for message in outcome.skipped:
        operator.report({"WARNING"}, f"Skipped: {message}")
    for message in outcome.warnings:
        operator.report({"WARNING"}, message)
