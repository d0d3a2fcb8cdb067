"""Where the equation is evaluated (glShadeModel): the per-vertex Geometry Nodes modifier of
Flat and Gouraud (``vertex_shading``), the collection instances that draw per-vertex objects
(``instancers``), EEVEE's normal precision (``eevee_normals``) and the normals tools with their
operators (``normals``, on the Blender-free ``normals_math``).

The look (``addon/look``) decides which objects are lit per vertex and calls these.
"""

from __future__ import annotations

from . import normals


def register() -> None:
    normals.register()


def unregister() -> None:
    normals.unregister()
