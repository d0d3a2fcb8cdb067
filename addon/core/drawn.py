"""Where the evaluated scene draws objects: each object itself and every instance of it
(of a collection, Geometry Nodes, particles), with the transform it is drawn with. The bake
lights an object where it is drawn; the inspector follows Cycles, which renders a mesh that
several drawn objects share as an instance."""

from __future__ import annotations

from dataclasses import dataclass

import bpy
from mathutils import Matrix

# Why an object's evaluated shape is not at hand (the viewport's depsgraph leaves it
# out), though renders show it.
NOT_EVALUATED = ("disabled in viewports (itself or a collection of it), where Blender "
                 "does not evaluate its modifiers and shape keys")


@dataclass(frozen=True)
class Draw:
    """One place where an object is drawn."""

    matrix_world: Matrix
    instancer: str  # the object drawing it as an instance (a collection-instance Empty), or ""


def draws(objects: list[bpy.types.Object], depsgraph: bpy.types.Depsgraph
          ) -> dict[int, list[Draw]]:
    """Where the depsgraph draws each of ``objects`` (by pointer): itself, and as each
    instance (of a collection, Geometry Nodes, particles)."""
    found: dict[int, list[Draw]] = {o.as_pointer(): [] for o in objects}
    for instance in depsgraph.object_instances:
        seen = found.get(instance.object.original.as_pointer())
        if seen is not None:  # the instance is temporary: its matrix is copied
            seen.append(Draw(instance.matrix_world.copy(), instance.parent.original.name
                             if instance.is_instance else ""))
    return found
