"""The node backend: emits an expression graph into any Blender node tree.

Math, Vector Math and Mix are the same node types in shader and geometry node trees, so this
one emitter serves per-pixel (shader) and per-vertex / per-face (geometry nodes) shading.
Constants become socket values, not Value nodes; every sub-expression becomes one node.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Mapping
from dataclasses import dataclass

import bpy

from .equation.expr import (
    CLAMP01,
    FLOAT,
    VECTOR,
    VECTOR_OPS,
    Expr,
    Value,
    label_of,
    topological,
)

COLUMN_WIDTH = 190.0
ROW_HEIGHT = 170.0

@dataclass
class Emitted:
    """What emitting produced: output sources (socket or constant) and the new nodes."""

    sources: list
    nodes: list


def set_socket_value(socket: bpy.types.NodeSocket, value: Value) -> None:
    """Write a constant into an unlinked input socket of any float/vector/colour type."""
    current = socket.default_value
    if isinstance(value, tuple):
        if len(current) == 4:  # colour sockets carry alpha
            socket.default_value = (*value, 1.0)
        else:
            socket.default_value = value
    elif hasattr(current, "__len__"):
        socket.default_value = (value,) * len(current)
    else:
        socket.default_value = value


def mix_colors(tree: bpy.types.NodeTree, mix: bpy.types.Node, factor: bpy.types.NodeSocket,
               a: bpy.types.NodeSocket, b: bpy.types.NodeSocket) -> bpy.types.NodeSocket:
    """Wire ``mix`` (a Mix node, in any tree) as the colour a where ``factor`` is 0 and b
    where it is 1; its result socket. (The Mix node's float, vector and colour sockets share
    names, so they are found by identifier.)"""
    mix.data_type = "RGBA"
    by_id = {s.identifier: s for s in mix.inputs}
    tree.links.new(factor, by_id["Factor_Float"])
    tree.links.new(a, by_id["A_Color"])
    tree.links.new(b, by_id["B_Color"])
    return next(s for s in mix.outputs if s.identifier == "Result_Color")


def connect(tree: bpy.types.NodeTree, source, destination: bpy.types.NodeSocket) -> None:
    """Link a socket, or write a constant, into ``destination``."""
    if isinstance(source, bpy.types.NodeSocket):
        tree.links.new(source, destination)
    else:
        set_socket_value(destination, source)


def _new_node(tree: bpy.types.NodeTree, e: Expr) -> tuple[bpy.types.Node, list, object]:
    """A node for operation e: (node, its operand sockets in order, its result socket)."""
    if e.op == CLAMP01:
        node = tree.nodes.new("ShaderNodeMix")
        node.data_type = "RGBA"
        node.clamp_result = True
        by_id = {s.identifier: s for s in node.inputs}
        by_id["Factor_Float"].default_value = 0.0
        out = next(s for s in node.outputs if s.identifier == "Result_Color")
        return node, [by_id["A_Color"]], out
    vector = e.kind == VECTOR or any(a.kind == VECTOR for a in e.args)
    if vector:
        assert e.op in VECTOR_OPS, e.op
        node = tree.nodes.new("ShaderNodeVectorMath")
        node.operation = e.op
        operands = [node.inputs[0], node.inputs[3]] if e.op == "SCALE" else list(node.inputs)
        out = node.outputs[1] if e.kind == FLOAT else node.outputs[0]
    else:
        node = tree.nodes.new("ShaderNodeMath")
        node.operation = e.op
        operands, out = list(node.inputs), node.outputs[0]
    return node, operands, out


def _fusions(order: list[Expr], outputs: list[Expr]) -> dict[int, int]:
    """Vector sums a + x·y (x, y vectors) whose product is used nowhere else: one Vector
    Math MULTIPLY_ADD node instead of two. Maps the sum to the product it absorbs.

    A SCALE (vector·float) is never fused: its float would link into a vector socket, and
    Cycles inserts an implicit conversion node for that link, numbered after every node of
    the tree. Cycles compiles nodes in number order as soon as their inputs are ready, so
    every light's terms would be computed and held before the first sum could run: out of
    SVM stack space at about 30 lights (measured)."""
    uses = Counter(id(a) for e in order for a in e.args)
    uses.update(id(e) for e in outputs)
    fused: dict[int, int] = {}
    for e in order:
        if e.op != "ADD" or e.kind != VECTOR:
            continue
        for product in (e.args[1], e.args[0]):
            if product.op == "MULTIPLY" and product.kind == VECTOR \
                    and uses[id(product)] == 1 and id(product) not in fused.values():
                fused[id(e)] = id(product)
                break
    return fused


def _new_multiply_add(tree: bpy.types.NodeTree, e: Expr, product_id: int):
    product = next(a for a in e.args if id(a) == product_id)
    other = e.args[0] if e.args[1] is product else e.args[1]
    node = tree.nodes.new("ShaderNodeVectorMath")
    node.operation = "MULTIPLY_ADD"
    if label_of(product) and not label_of(e):
        node.label = label_of(product)
    return node, list(node.inputs)[:3], node.outputs[0], (*product.args, other)


def emit(tree: bpy.types.NodeTree, outputs: list[Expr], bind: Mapping[str, object],
         origin: tuple[float, float] = (0.0, 0.0)) -> Emitted:
    """Create one node per operation reachable from ``outputs`` (a vector sum and the
    product only it uses share one MULTIPLY_ADD node).

    ``bind`` maps input names to sockets (or constant values). Returns, for each output,
    the socket that carries it, or its constant value when it folded to one."""
    made: dict[int, object] = {}
    depth: dict[int, int] = {}
    rows: dict[int, int] = {}
    nodes = []

    def source(e: Expr):
        if e.op == "CONST":
            return e.value
        if e.name is not None:  # an input: only inputs have a name
            try:
                return bind[e.name]
            except KeyError:
                raise KeyError(f"nothing bound to input {e.name!r}") from None
        return made[id(e)]

    order = topological(outputs)
    fused = _fusions(order, outputs)
    for e in order:
        if id(e) in fused.values():
            continue  # emitted inside the MULTIPLY_ADD of the sum that uses it
        if id(e) in fused:
            node, operands, out, args = _new_multiply_add(tree, e, fused[id(e)])
        else:
            node, operands, out = _new_node(tree, e)
            args = e.args
        for arg, socket in zip(args, operands, strict=False):
            connect(tree, source(arg), socket)
        d = 1 + max((depth.get(id(a), 0) for a in args), default=0)
        depth[id(e)] = d
        row = rows.get(d, 0)
        rows[d] = row + 1
        node.location = (origin[0] + d * COLUMN_WIDTH, origin[1] - row * ROW_HEIGHT)
        if label := label_of(e):
            node.label = label
        made[id(e)] = out
        nodes.append(node)
    return Emitted([source(e) for e in outputs], nodes)
