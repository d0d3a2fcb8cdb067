"""How every operator tells the user what it skipped and why: each operation returns an
:class:`Outcome` (its own subclass adds what it changed), and ``send_notes`` reports it."""

from __future__ import annotations

from dataclasses import dataclass, field

import bpy


@dataclass
class Outcome:
    """What an operation left alone (with why) and what the user should know."""

    skipped: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)


def send_notes(operator: bpy.types.Operator, outcome: Outcome) -> None:
    """Report ``outcome.skipped`` and ``outcome.warnings`` as warnings."""
    for message in outcome.skipped:
        operator.report({"WARNING"}, f"Skipped: {message}")
    for message in outcome.warnings:
        operator.report({"WARNING"}, message)
