"""A tiny symbolic expression type: the lighting terms are written with it once and every
backend (shader nodes, geometry nodes, numpy) is built from the same graph.

Operations are named after Blender's Math / Vector Math node operations and have Blender's
semantics (DIVIDE by 0 is 0, POWER of a negative base with a non-integer exponent is 0,
NORMALIZE of a zero vector is the zero vector), so every backend agrees on the hard cases.

Expressions are hash-consed: building the same sub-expression twice yields the same object,
so a backend emits one node for ``dot(n, l)`` however many terms use it. Constant operands are
folded and neutral ones (``x * 1``, ``x + 0``, ``x ** 0``) dropped at construction: that is
where "model only what a scene needs" happens, before any node exists.
"""

from __future__ import annotations

import functools
import math
import weakref
from collections.abc import Callable
from typing import Literal, ParamSpec, TypeVar

Kind = Literal["float", "vector"]
Vec3 = tuple[float, float, float]
Value = float | Vec3

FLOAT: Kind = "float"
VECTOR: Kind = "vector"

# Operations of Blender's Math node (float -> float) and Vector Math node, by arity.
FLOAT_OPS = {
    "ADD": 2, "SUBTRACT": 2, "MULTIPLY": 2, "DIVIDE": 2, "POWER": 2, "MAXIMUM": 2,
    "MINIMUM": 2, "GREATER_THAN": 2, "LESS_THAN": 2, "MULTIPLY_ADD": 3, "COSINE": 1,
}
VECTOR_OPS = {
    "ADD": 2, "SUBTRACT": 2, "MULTIPLY": 2, "SCALE": 2, "NORMALIZE": 1, "DOT_PRODUCT": 2,
    "LENGTH": 1, "MAXIMUM": 2, "MINIMUM": 2,
}
# Operations whose result is a float although they take vectors.
VECTOR_TO_FLOAT = {"DOT_PRODUCT", "LENGTH"}
# Clamp of a colour to [0, 1] per channel (built as a Mix node with "Clamp Result").
CLAMP01 = "CLAMP01"


class Expr:
    """One node of an expression graph. Build with the functions below, not directly."""

    __slots__ = ("op", "args", "kind", "value", "name", "__weakref__")

    op: str
    args: tuple[Expr, ...]
    kind: Kind
    value: Value | None
    name: str | None

    # Arithmetic reads like the equations; Python numbers and 3-tuples become constants.
    def __add__(self, other: Operand) -> Expr:
        return add(self, other)

    def __radd__(self, other: Operand) -> Expr:
        return add(other, self)

    def __sub__(self, other: Operand) -> Expr:
        return sub(self, other)

    def __rsub__(self, other: Operand) -> Expr:
        return sub(other, self)

    def __mul__(self, other: Operand) -> Expr:
        return mul(self, other)

    def __rmul__(self, other: Operand) -> Expr:
        return mul(other, self)

    def __truediv__(self, other: Operand) -> Expr:
        return div(self, other)

    def __rtruediv__(self, other: Operand) -> Expr:
        return div(other, self)

    def __neg__(self) -> Expr:
        return mul(self, -1.0)

    def __pow__(self, other: Operand) -> Expr:
        return pow_(self, other)

    @property
    def is_const(self) -> bool:
        return self.op == "CONST"

    def __repr__(self) -> str:
        if self.op == "CONST":
            return f"{self.value!r}"
        if self.op == "INPUT":
            return f"{self.name}"
        return f"{self.op}({', '.join(map(repr, self.args))})"


Operand = Expr | float | int | tuple[float, float, float]

_interned: weakref.WeakValueDictionary[tuple, Expr] = weakref.WeakValueDictionary()


def _make(op: str, kind: Kind, args: tuple[Expr, ...] = (), value: Value | None = None,
          name: str | None = None) -> Expr:
    key = (op, kind, value, name, tuple(id(a) for a in args))
    found = _interned.get(key)
    if found is not None:
        return found
    e = Expr()
    e.op, e.kind, e.args, e.value, e.name = op, kind, args, value, name
    _interned[key] = e
    return e


def const(value: Operand) -> Expr:
    """A constant float or 3-vector."""
    if isinstance(value, Expr):
        return value
    if isinstance(value, int | float):
        return _make("CONST", FLOAT, value=float(value))
    x, y, z = (float(c) for c in value)
    return _make("CONST", VECTOR, value=(x, y, z))


def input_(name: str, kind: Kind) -> Expr:
    """A named input, bound to a socket or an array by the backend."""
    return _make("INPUT", kind, name=name)


# Labels, by the group they are built for: a node is shared by every graph that builds the
# same sub-expression (hash-consing), so a label stored on it would show wherever that node
# is emitted next, in whatever group happened to label it while it lived. Each group build
# (:func:`labels_scoped`) keeps its own: id(node) -> (node, label), the first given winning.
_label_scopes: list[dict[int, tuple[Expr, str]]] = []
_P = ParamSpec("_P")
_R = TypeVar("_R")


def labels_scoped(build: Callable[_P, _R]) -> Callable[_P, _R]:
    """Give a group builder its own labels: those its expressions are given while it runs,
    whatever other groups gave the same nodes."""
    @functools.wraps(build)
    def scoped(*args: _P.args, **kwargs: _P.kwargs) -> _R:
        _label_scopes.append({})
        try:
            return build(*args, **kwargs)
        finally:
            _label_scopes.pop()
    return scoped


def labelled(e: Expr, label: str) -> Expr:
    """Give a node a readable label in the node editor of the group being built (the first
    label given wins)."""
    if _label_scopes and not e.is_const and e.op != "INPUT":
        _label_scopes[-1].setdefault(id(e), (e, label))
    return e


def label_of(e: Expr) -> str | None:
    """The label the group being built gave ``e``, if any."""
    entry = _label_scopes[-1].get(id(e)) if _label_scopes else None
    return entry[1] if entry else None


# --- scalar semantics shared by constant folding and the numpy backend -------------------

def blender_power(a: float, b: float) -> float:
    """Cycles' safe_powf: a negative base with a non-integer exponent gives 0."""
    if a < 0.0 and b != math.floor(b):
        return 0.0
    try:
        return math.pow(a, b)
    except (OverflowError, ZeroDivisionError, ValueError):  # 0 to a negative power: inf
        return math.inf if a == 0.0 or abs(a) > 1.0 else 0.0


def blender_divide(a: float, b: float) -> float:
    """Cycles' safe_divide: division by zero gives 0."""
    return 0.0 if b == 0.0 else a / b


_FLOAT_FOLD: dict[str, Callable[..., float]] = {
    "ADD": lambda a, b: a + b,
    "SUBTRACT": lambda a, b: a - b,
    "MULTIPLY": lambda a, b: a * b,
    "DIVIDE": blender_divide,
    "POWER": blender_power,
    "MAXIMUM": max,
    "MINIMUM": min,
    "GREATER_THAN": lambda a, b: 1.0 if a > b else 0.0,
    "LESS_THAN": lambda a, b: 1.0 if a < b else 0.0,
    "MULTIPLY_ADD": lambda a, b, c: a * b + c,
    "COSINE": math.cos,
}


_COMPONENTWISE: dict[str, Callable[[float, float], float]] = {
    "ADD": lambda a, b: a + b, "SUBTRACT": lambda a, b: a - b, "MULTIPLY": lambda a, b: a * b,
    "MAXIMUM": max, "MINIMUM": min}


def _vector(value: Value | None) -> Vec3:
    assert isinstance(value, tuple), value
    return value


def _scalar(value: Value | None) -> float:
    assert isinstance(value, float), value
    return value


def _dot3(a: Vec3, b: Vec3) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _fold_vector(op: str, args: tuple[Value | None, ...]) -> Value:
    a = _vector(args[0])
    if op == "SCALE":
        s = _scalar(args[1])
        return (a[0] * s, a[1] * s, a[2] * s)
    if op == "LENGTH":
        return math.sqrt(_dot3(a, a))
    if op == "NORMALIZE":
        n = math.sqrt(_dot3(a, a))
        return (a[0] / n, a[1] / n, a[2] / n) if n else (0.0, 0.0, 0.0)
    if op == CLAMP01:
        return (min(max(a[0], 0.0), 1.0), min(max(a[1], 0.0), 1.0), min(max(a[2], 0.0), 1.0))
    b = _vector(args[1])
    if op == "DOT_PRODUCT":
        return _dot3(a, b)
    f = _COMPONENTWISE[op]
    return (f(a[0], b[0]), f(a[1], b[1]), f(a[2], b[2]))


def _is(e: Expr, v: float) -> bool:
    """Whether e is the constant v (a float, or a vector with every component v)."""
    if not e.is_const:
        return False
    if isinstance(e.value, tuple):
        return all(c == v for c in e.value)
    return e.value == v


def _zero(kind: Kind) -> Expr:
    return const(0.0) if kind == FLOAT else const((0.0, 0.0, 0.0))


def _op(op: str, kind: Kind, *operands: Operand) -> Expr:
    args = tuple(const(a) for a in operands)
    if all(a.is_const for a in args):
        values = tuple(a.value for a in args)
        if kind == FLOAT and not any(a.kind == VECTOR for a in args):
            return const(_FLOAT_FOLD[op](*values))
        return const(_fold_vector(op, values))
    return _make(op, kind, args)


# --- the operations ----------------------------------------------------------------------

def add(a: Operand, b: Operand) -> Expr:
    a, b = const(a), const(b)
    if _is(a, 0.0):
        return b
    if _is(b, 0.0):
        return a
    _same_kind(a, b)
    return _op("ADD", a.kind, a, b)


def sub(a: Operand, b: Operand) -> Expr:
    a, b = const(a), const(b)
    if _is(b, 0.0):
        return a
    _same_kind(a, b)
    return _op("SUBTRACT", a.kind, a, b)


def mul(a: Operand, b: Operand) -> Expr:
    """float*float -> MULTIPLY, vector*vector -> per-component MULTIPLY, vector*float -> SCALE.

    A zero operand folds the product to zero (GL's 0·x, taken as 0 also for x = inf)."""
    a, b = const(a), const(b)
    if a.kind == FLOAT and b.kind == VECTOR:
        a, b = b, a
    if _is(a, 0.0) or _is(b, 0.0):
        return _zero(a.kind)
    if _is(b, 1.0):
        return a
    if _is(a, 1.0) and a.kind == b.kind:
        return b
    if a.kind == VECTOR and b.kind == FLOAT:
        return _op("SCALE", VECTOR, a, b)
    return _op("MULTIPLY", a.kind, a, b)


def div(a: Operand, b: Operand) -> Expr:
    """Blender's safe division (x/0 = 0); a vector divided by a float is scaled by 1/b."""
    a, b = const(a), const(b)
    if b.kind != FLOAT:
        raise TypeError("only division by a float is defined")
    if _is(b, 1.0):
        return a
    if a.kind == VECTOR:
        return mul(a, div(1.0, b))
    return _op("DIVIDE", FLOAT, a, b)


def mul_add(a: Operand, b: Operand, c: Operand) -> Expr:
    """a*b + c as one node (floats)."""
    a, b, c = const(a), const(b), const(c)
    if _is(a, 0.0) or _is(b, 0.0):
        return c
    if _is(c, 0.0):
        return mul(a, b)
    return _op("MULTIPLY_ADD", FLOAT, a, b, c)


def pow_(a: Operand, b: Operand) -> Expr:
    """Blender POWER: x^0 = 1 (also 0^0), x^1 = x."""
    a, b = const(a), const(b)
    if _is(b, 0.0):
        return const(1.0)
    if _is(b, 1.0):
        return a
    return _op("POWER", FLOAT, a, b)


def max_(a: Operand, b: Operand) -> Expr:
    a, b = const(a), const(b)
    _same_kind(a, b)
    return _op("MAXIMUM", a.kind, a, b)


def min_(a: Operand, b: Operand) -> Expr:
    a, b = const(a), const(b)
    _same_kind(a, b)
    return _op("MINIMUM", a.kind, a, b)


def greater_than(a: Operand, b: Operand) -> Expr:
    """1 where a > b, else 0."""
    return _op("GREATER_THAN", FLOAT, a, b)


def less_than(a: Operand, b: Operand) -> Expr:
    """1 where a < b, else 0."""
    return _op("LESS_THAN", FLOAT, a, b)


def cos_(a: Operand) -> Expr:
    return _op("COSINE", FLOAT, a)


def dot(a: Operand, b: Operand) -> Expr:
    a, b = const(a), const(b)
    if _is(a, 0.0) or _is(b, 0.0):
        return const(0.0)
    return _op("DOT_PRODUCT", FLOAT, a, b)


def length(a: Operand) -> Expr:
    return _op("LENGTH", FLOAT, a)


def normalize(a: Operand) -> Expr:
    """Unit vector; the zero vector stays zero (Blender's NORMALIZE)."""
    return _op("NORMALIZE", VECTOR, a)


def clamp01(a: Operand) -> Expr:
    """Clamp every component of a colour to [0, 1]."""
    return _op(CLAMP01, VECTOR, a)


def _same_kind(a: Expr, b: Expr) -> None:
    if a.kind != b.kind:
        raise TypeError(f"mixing {a.kind} and {b.kind}: {a!r}, {b!r}")


# --- graph walking -----------------------------------------------------------------------

def topological(outputs: list[Expr]) -> list[Expr]:
    """Every operation node reachable from outputs, each once, arguments before users."""
    order: list[Expr] = []
    seen: set[int] = set()
    stack: list[tuple[Expr, bool]] = [(e, False) for e in reversed(outputs)]
    while stack:
        e, expanded = stack.pop()
        if id(e) in seen:
            continue
        if expanded:
            seen.add(id(e))
            if e.op not in ("CONST", "INPUT"):
                order.append(e)
            continue
        stack.append((e, True))
        stack.extend((a, False) for a in reversed(e.args) if id(a) not in seen)
    return order


def inputs_of(outputs: list[Expr]) -> set[str]:
    """Names of the inputs the outputs depend on (what a backend must bind)."""
    names: set[str] = set()
    for e in topological(outputs):  # only inputs have a name
        names.update(a.name for a in e.args if a.name is not None)
    names.update(e.name for e in outputs if e.name is not None)
    return names
