"""The transform with which a collection instance draws an object, live, in Geometry Nodes.

An Empty E instancing collection C draws each object of C at E · T(−C.instance_offset) ·
(the object's own world matrix); nested instances repeat the factor per Empty. Each factor
comes in through simple-expression drivers of the Empty's ``matrix_world`` and the
collection's ``instance_offset`` (an Object Info node on the Empty would make the modifier
depend on the collection's geometry, which holds the object itself: a dependency cycle).
So moving an Empty or editing an offset relights at once, and without the add-on.
"""

from __future__ import annotations

import bpy
from mathutils import Matrix

from .drivers import Var, drive

# Custom property of a top-level collection-instance Empty: its slot, which the material
# reads (Attribute node, type Instancer) to pick the colours lit for it.
INSTANCE_TAG = "_gl_lighting_instance"
# (Empty, the collection it instances), from the top-level Empty down.
Chain = tuple[tuple[bpy.types.Object, bpy.types.Collection], ...]


def chain_identity(chain: Chain) -> tuple[tuple[str, str], ...]:
    """The chain by names: what a group built for it is identified by."""
    return tuple((empty.name_full, collection.name_full) for empty, collection in chain)


def chain_matrix(obj: bpy.types.Object, chain: Chain) -> Matrix:
    """The world matrix ``obj`` is drawn with through ``chain``, now (the drivers' value)."""
    matrix = Matrix.Identity(4)
    for empty, collection in chain:
        matrix = matrix @ empty.matrix_world @ Matrix.Translation(-collection.instance_offset)
    return matrix @ obj.matrix_world


def drive_factor_entry(socket: bpy.types.NodeSocket, empty: bpy.types.Object,
                       collection: bpy.types.Collection, row: int, column: int) -> None:
    """Drive ``socket`` with entry (``row``, ``column``) of E · T(−offset): E's 3×3 part as
    it is, its translation column t − E₃ₓ₃ · offset. ``matrix_world[c][r]`` is column c,
    row r."""
    if column < 3:
        drive(socket, "default_value", -1, "m",
              [Var("m", empty, f"matrix_world[{column}][{row}]")])
        return
    variables = [Var("t", empty, f"matrix_world[3][{row}]")]
    variables += [Var(f"a{k}", empty, f"matrix_world[{k}][{row}]") for k in range(3)]
    variables += [Var(f"o{k}", collection, f"instance_offset[{k}]") for k in range(3)]
    drive(socket, "default_value", -1, "t-(a0*o0+a1*o1+a2*o2)", variables)


def _factor(tree: bpy.types.NodeTree, empty: bpy.types.Object,
            collection: bpy.types.Collection, location: tuple[float, float]) -> bpy.types.Node:
    """E · T(−offset) as a Combine Matrix node."""
    node = tree.nodes.new("FunctionNodeCombineMatrix")
    node.location, node.label = location, f"{empty.name} · offset of {collection.name}"
    for column in range(4):
        for row in range(3):
            drive_factor_entry(node.inputs[4 * column + row], empty, collection, row, column)
    return node


def chain_transform(tree: bpy.types.NodeTree, chain: Chain, own: bpy.types.NodeSocket,
                    location: tuple[float, float]) -> bpy.types.NodeSocket:
    """The world transform of an object (``own``: its own world matrix) drawn through
    ``chain``."""
    x, y = location
    result = own
    for k, (empty, collection) in enumerate(reversed(chain)):
        factor = _factor(tree, empty, collection, (x + 400.0 * k, y))
        multiply = tree.nodes.new("FunctionNodeMatrixMultiply")
        multiply.location = (x + 400.0 * k + 200.0, y)
        tree.links.new(factor.outputs[0], multiply.inputs[0])
        tree.links.new(result, multiply.inputs[1])
        result = multiply.outputs[0]
    return result
