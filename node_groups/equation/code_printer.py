"""The code backend: prints an expression graph as statements of a C-like shading language
(GLSL 1.20, GLSL ES 1.00 and Godot's, which share every construct used here), the fourth
backend beside the shader nodes, Geometry Nodes and numpy.

Every operation keeps Blender's semantics (``expr``'s docstring), so the printed code
computes what the node trees and numpy compute: where GLSL leaves a result undefined or
differs (x/0, a negative base to a fractional power, 0^0, normalize(0)), a small helper
function gives Blender's, and only the helpers the graph uses are printed.

A node used once with a short expression is printed inside its user's expression; any other
(or an output) gets its own ``float``/``vec3`` local, named ``t<k>`` in evaluation order, so
each statement stays readable.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from .expr import CLAMP01, FLOAT, VECTOR, Expr, Kind, topological

TYPE_NAMES: dict[Kind, str] = {FLOAT: "float", VECTOR: "vec3"}

# Helpers with Blender's semantics, by the operation that needs them.
HELPERS = {
    "DIVIDE": (
        "float safe_divide(float a, float b) {\n"
        "    // Blender's DIVIDE: x / 0 = 0\n"
        "    if (b == 0.0) return 0.0;\n"
        "    return a / b;\n"
        "}"),
    "POWER": (
        "float safe_power(float a, float b) {\n"
        "    // Blender's POWER: x^0 = 1 (0^0 too), a negative base only to an integer power\n"
        "    if (b == 0.0) return 1.0;\n"
        "    if (a < 0.0) {\n"
        "        if (b != floor(b)) return 0.0;\n"
        "        float p = pow(-a, b);\n"
        "        return mod(b, 2.0) == 0.0 ? p : -p;\n"
        "    }\n"
        "    return pow(a, b);\n"
        "}"),
    "NORMALIZE": (
        "vec3 safe_normalize(vec3 v) {\n"
        "    // Blender's NORMALIZE: the zero vector stays zero\n"
        "    float l = length(v);\n"
        "    if (l == 0.0) return vec3(0.0);\n"
        "    return v * (1.0 / l);\n"
        "}"),
}
# Helpers in the order they are printed (none calls another).
HELPER_ORDER = tuple(HELPERS)

INLINE_LENGTH = 48  # the longest expression printed inside another one

_INFIX = {"ADD": "+", "SUBTRACT": "-", "MULTIPLY": "*", "SCALE": "*"}
_CALLS = {"MAXIMUM": "max", "MINIMUM": "min", "COSINE": "cos", "DOT_PRODUCT": "dot",
          "LENGTH": "length", "DIVIDE": "safe_divide", "POWER": "safe_power",
          "NORMALIZE": "safe_normalize"}
_COMPARISONS = {"GREATER_THAN": ">", "LESS_THAN": "<"}


def literal(value: float) -> str:
    """A float literal every dialect reads: always with a point or an exponent."""
    text = repr(float(value))
    if text in ("inf", "-inf", "nan"):
        raise ValueError(f"{text} has no literal in a shading language")
    return text if ("." in text or "e" in text) else text + ".0"


def constant(e: Expr) -> str:
    if e.kind == FLOAT:
        assert isinstance(e.value, float)
        return literal(e.value)
    assert isinstance(e.value, tuple)
    x, y, z = e.value
    if x == y == z:
        return f"vec3({literal(x)})"
    return f"vec3({literal(x)}, {literal(y)}, {literal(z)})"


@dataclass(frozen=True)
class Printed:
    """The statements that compute a graph, the expressions of its outputs (in the order
    given) and the helper functions the statements call."""

    statements: list[str]
    outputs: list[str]
    helpers: list[str]


def _operation(e: Expr, args: list[str]) -> str:
    if e.op in _INFIX:
        return f"({args[0]} {_INFIX[e.op]} {args[1]})"
    if e.op in _COMPARISONS:
        return f"({args[0]} {_COMPARISONS[e.op]} {args[1]} ? 1.0 : 0.0)"
    if e.op == "MULTIPLY_ADD":
        return f"({args[0]} * {args[1]} + {args[2]})"
    if e.op == CLAMP01:
        return f"clamp({_bare(args[0])}, 0.0, 1.0)"
    return f"{_CALLS[e.op]}({', '.join(map(_bare, args))})"


def print_graph(outputs: list[Expr], names: Mapping[str, str], indent: str = "    ",
                prefix: str = "t") -> Printed:
    """The graph of ``outputs`` as statements; ``names`` gives the code for each input (a
    uniform, a local, a built-in). Locals are named ``<prefix><k>``."""
    order = topological(outputs)
    users: dict[int, int] = {}
    for e in order:
        for a in e.args:
            users[id(a)] = users.get(id(a), 0) + 1
    for e in outputs:
        users[id(e)] = users.get(id(e), 0) + 2  # an output is always a local

    code: dict[int, str] = {}
    statements: list[str] = []
    used_ops: set[str] = set()

    def of(e: Expr) -> str:
        if e.op == "CONST":
            return constant(e)
        if e.op == "INPUT":
            assert e.name is not None
            try:
                return names[e.name]
            except KeyError:
                raise KeyError(f"no code bound for input {e.name!r}") from None
        return code[id(e)]

    for e in order:
        used_ops.add(e.op)
        text = _operation(e, [of(a) for a in e.args])
        if users.get(id(e), 0) > 1 or len(text) > INLINE_LENGTH:
            local = f"{prefix}{len(statements)}"
            statements.append(f"{indent}{TYPE_NAMES[e.kind]} {local} = {_bare(text)};")
            text = local
        code[id(e)] = text
    helpers = [HELPERS[op] for op in HELPER_ORDER if op in used_ops]
    return Printed(statements, [of(e) for e in outputs], helpers)


def _bare(text: str) -> str:
    """An expression without the outer parentheses it needs only inside another one."""
    if text.startswith("(") and text.endswith(")"):
        depth = 0
        for i, char in enumerate(text):
            depth += {"(": 1, ")": -1}.get(char, 0)
            if depth == 0 and i < len(text) - 1:
                return text  # "(a) + (b)": the first parenthesis closes early
        return text[1:-1]
    return text
