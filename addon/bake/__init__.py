"""Baking the look: into a colour attribute per face corner or into an image texture
(``job``, the stepped job; ``compute``, the numpy evaluation; ``nodes``, what the material
shows afterwards), with its operator (``operator``).

    bpy.ops.gl_lighting.bake(target='COLOR_ATTRIBUTE')   # also Scene tab > GL Lighting
"""

from __future__ import annotations

from . import operator
from .job import Bake, BakeError, BakeOutcome, bake

__all__ = ["Bake", "BakeError", "BakeOutcome", "bake"]

register, unregister = operator.register, operator.unregister
