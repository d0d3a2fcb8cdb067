"""The point inspector: every term of every light at one point of a mesh, as the look computes
it there (``inspector``), with its operator and sidebar panel (``panel``)."""

from __future__ import annotations

from . import panel
from .inspector import Inspection, InspectionError, LightInspection, inspect, last

__all__ = ["Inspection", "InspectionError", "LightInspection", "inspect", "last"]

register, unregister = panel.register, panel.unregister
