"""The shared core of the Blender side: what every feature reads and records, and no feature's
own logic. Blender data is read here into plain values (``scene_reader``, ``scene_values``,
``drawn``), the GL values are kept as custom properties (``storage``), and the marks the
add-on leaves in the user's data are named once (``ownership``, ``baked_data``). Long work in
steps (``stepped``), what an operation tells (``reporting``) and the operators' preconditions
(``checks``) are shared by every feature.

The scripting API's property groups (``properties``: ``Scene.gl_lighting`` and its kin)
are registered here, first, since every feature reads them.

Imports only ``node_groups`` and itself: the features build on it, never the other way.
"""

from __future__ import annotations

from . import properties

register, unregister = properties.register, properties.unregister
