"""Every operation of the expression type (``expr.FLOAT_OPS``, ``VECTOR_OPS``, ``CLAMP01``)
is covered by every backend with the same semantics: the constant folder (what a pruned
graph computes at build time), the numpy evaluator, the node builder in a Geometry Nodes
tree (the same Math / Vector Math / Mix nodes the shader trees get) and the code printer
(GLSL, run by Mesa). A new operation that one backend lacks, or computes differently, fails
here, including the singular inputs where Blender's nodes define a result (x/0 = 0, a
negative base to a fractional power = 0, normalize(0) = 0, 0^0 = 1)."""

from __future__ import annotations

from types import ModuleType

import numpy as np
import pytest
from load_model import node_groups

node_groups()
from node_groups.equation import expr as pure_expr  # noqa: E402
from node_groups.equation import numpy_backend  # noqa: E402

FLOATS = ("a", "b", "c")
VECTORS = ("u", "v")
# Ordinary values, then the singular ones Blender's nodes define.
INPUTS = (
    {"a": 0.7, "b": 1.9, "c": -0.3, "u": (0.3, -1.2, 2.0), "v": (1.5, 0.4, -0.7)},
    {"a": -0.5, "b": 0.0, "c": 2.5, "u": (0.0, 0.0, 0.0), "v": (-2.0, 3.0, 0.25)},
    {"a": 0.0, "b": 0.0, "c": 0.0, "u": (1.0, -1.0, 0.5), "v": (0.0, 0.0, 0.0)},
    {"a": -2.0, "b": 0.5, "c": 1.0, "u": (1.2, -0.1, 0.9), "v": (2.0, 2.0, 2.0)},
)


def _operations(expr: ModuleType) -> dict[str, object]:
    """One expression per operation of ``expr``, on named inputs, built with its public
    constructors (keys: 'float ADD', 'vector SCALE', …)."""
    a, b, c = (expr.input_(n, expr.FLOAT) for n in FLOATS)
    u, v = (expr.input_(n, expr.VECTOR) for n in VECTORS)
    return {
        "float ADD": expr.add(a, b), "float SUBTRACT": expr.sub(a, b),
        "float MULTIPLY": expr.mul(a, b), "float DIVIDE": expr.div(a, b),
        "float POWER": expr.pow_(a, b), "float MAXIMUM": expr.max_(a, b),
        "float MINIMUM": expr.min_(a, b), "float GREATER_THAN": expr.greater_than(a, b),
        "float LESS_THAN": expr.less_than(a, b), "float MULTIPLY_ADD": expr.mul_add(a, b, c),
        "float COSINE": expr.cos_(a),
        "vector ADD": expr.add(u, v), "vector SUBTRACT": expr.sub(u, v),
        "vector MULTIPLY": expr.mul(u, v), "vector SCALE": expr.mul(u, a),
        "vector NORMALIZE": expr.normalize(u), "vector DOT_PRODUCT": expr.dot(u, v),
        "vector LENGTH": expr.length(u), "vector MAXIMUM": expr.max_(u, v),
        "vector MINIMUM": expr.min_(u, v), f"vector {expr.CLAMP01}": expr.clamp01(u),
    }


def test_every_operation_has_a_case() -> None:
    ops = _operations(pure_expr)
    expected = {f"float {op}" for op in pure_expr.FLOAT_OPS} | {
        f"vector {op}" for op in pure_expr.VECTOR_OPS} | {f"vector {pure_expr.CLAMP01}"}
    assert set(ops) == expected
    for key, e in ops.items():
        assert e.op == key.split(" ", 1)[1], (key, e)
        arity = (pure_expr.FLOAT_OPS | pure_expr.VECTOR_OPS).get(e.op, 1)
        assert len(e.args) == arity, (key, e)


def _folded(expr: ModuleType, e, values: dict) -> np.ndarray:
    """The constant folder's value: the same operation on constant operands."""
    constructors = {"ADD": expr.add, "SUBTRACT": expr.sub, "MULTIPLY": expr.mul,
                    "SCALE": expr.mul, "DIVIDE": expr.div, "POWER": expr.pow_,
                    "MAXIMUM": expr.max_, "MINIMUM": expr.min_,
                    "GREATER_THAN": expr.greater_than, "LESS_THAN": expr.less_than,
                    "MULTIPLY_ADD": expr.mul_add, "COSINE": expr.cos_, "DOT_PRODUCT": expr.dot,
                    "LENGTH": expr.length, "NORMALIZE": expr.normalize,
                    expr.CLAMP01: expr.clamp01}
    folded = constructors[e.op](*(values[a.name] for a in e.args))
    assert folded.is_const, (e, folded)
    return np.asarray(folded.value, dtype=np.float64)


@pytest.mark.parametrize("values", INPUTS, ids=range(len(INPUTS)))
def test_numpy_evaluates_every_operation_as_the_folder_does(values: dict) -> None:
    for key, e in _operations(pure_expr).items():
        want = _folded(pure_expr, e, values)
        for dtype, tolerance in ((np.float64, 1e-12), (np.float32, 1e-6)):
            (got,) = numpy_backend.evaluate([e], values, dtype=dtype)
            np.testing.assert_allclose(got, want, rtol=tolerance, atol=tolerance,
                                       err_msg=f"{key} {dtype.__name__} at {values}")


def _geometry_nodes_values(gl: ModuleType, values: dict) -> dict[str, np.ndarray]:
    """Each operation emitted into one Geometry Nodes tree by the node builder, its inputs
    bound to Value / Combine XYZ nodes, stored as a point attribute of a one-vertex mesh."""
    import bpy

    expr, builder = gl.node_groups.equation.expr, gl.node_groups.node_builder
    operations = _operations(expr)
    tree = bpy.data.node_groups.new("GL coverage", "GeometryNodeTree")
    tree.interface.new_socket("Geometry", in_out="INPUT", socket_type="NodeSocketGeometry")
    tree.interface.new_socket("Geometry", in_out="OUTPUT", socket_type="NodeSocketGeometry")
    geometry = tree.nodes.new("NodeGroupInput").outputs[0]
    bind = {}
    for name in FLOATS:
        node = tree.nodes.new("ShaderNodeValue")
        node.outputs[0].default_value = values[name]
        bind[name] = node.outputs[0]
    for name in VECTORS:
        node = tree.nodes.new("ShaderNodeCombineXYZ")
        for socket, component in zip(node.inputs, values[name], strict=True):
            socket.default_value = component
        bind[name] = node.outputs[0]
    names = {}
    for index, (key, e) in enumerate(operations.items()):
        (source,) = builder.emit(tree, [e], bind).sources
        store = tree.nodes.new("GeometryNodeStoreNamedAttribute")
        store.data_type = "FLOAT_VECTOR" if e.kind == expr.VECTOR else "FLOAT"
        store.domain = "POINT"
        store.inputs["Name"].default_value = names.setdefault(key, f"op{index}")
        value = next(s for s in store.inputs if s.name == "Value" and s.enabled)
        tree.links.new(geometry, store.inputs["Geometry"])
        tree.links.new(source, value)
        geometry = store.outputs["Geometry"]
    tree.links.new(geometry, tree.nodes.new("NodeGroupOutput").inputs[0])

    mesh = bpy.data.meshes.new("GL coverage")
    mesh.from_pydata([(0.0, 0.0, 0.0)], [], [])
    obj = bpy.data.objects.new("GL coverage", mesh)
    bpy.context.scene.collection.objects.link(obj)
    obj.modifiers.new("coverage", "NODES").node_group = tree
    evaluated = obj.evaluated_get(bpy.context.evaluated_depsgraph_get()).data
    out = {}
    for key, name in names.items():
        attribute = evaluated.attributes[name]
        vector = attribute.data_type == "FLOAT_VECTOR"
        out[key] = np.array(attribute.data[0].vector if vector else attribute.data[0].value)
    return out


@pytest.mark.parametrize("values", INPUTS, ids=range(len(INPUTS)))
def test_geometry_nodes_compute_every_operation_as_numpy_does(gl, values: dict) -> None:
    got = _geometry_nodes_values(gl, values)
    operations = _operations(pure_expr)
    assert set(got) == set(operations)
    for key, e in operations.items():
        (want,) = numpy_backend.evaluate([e], values, dtype=np.float32)
        np.testing.assert_allclose(got[key], want, rtol=1e-6, atol=1e-6,
                                   err_msg=f"{key} at {values}")


def _glsl_value(mesa, e, values: dict) -> np.ndarray:
    """The operation printed by the code backend into a GLSL 1.20 fragment shader, its
    inputs uniforms, run by Mesa on one point."""
    from node_groups.equation import code_printer

    names = sorted(pure_expr.inputs_of([e]))
    printed = code_printer.print_graph([e], {n: n for n in names})
    kinds = {n: "float" if n in FLOATS else "vec3" for n in names}
    out = printed.outputs[0] if e.kind == pure_expr.VECTOR else f"vec3({printed.outputs[0]})"
    fragment = "\n".join(["#version 120", *(f"uniform {kinds[n]} {n};" for n in names),
                          *printed.helpers, "void main() {", *printed.statements,
                          f"    gl_FragColor = vec4({out}, 1.0);", "}"])
    vertex = "#version 120\nvoid main() { gl_Position = gl_Vertex; }"
    (color,) = mesa.run_glsl(vertex, fragment, 1, uniforms={n: values[n] for n in names},
                             attributes={"gl_Vertex": [[0.0, 0.0, 0.0]]})
    return color[:3] if e.kind == pure_expr.VECTOR else color[0]


@pytest.mark.parametrize("values", INPUTS, ids=range(len(INPUTS)))
def test_the_code_backend_computes_every_operation_as_numpy_does(mesa, values: dict) -> None:
    """GLSL run by Mesa's llvmpipe (float32), the singular cases included."""
    for key, e in _operations(pure_expr).items():
        (want,) = numpy_backend.evaluate([e], values, dtype=np.float32)
        np.testing.assert_allclose(_glsl_value(mesa, e, values), want, rtol=1e-5, atol=1e-6,
                                   err_msg=f"{key} at {values}")
