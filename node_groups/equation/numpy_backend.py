"""The numpy backend: evaluates an expression graph on arrays, with the semantics of
Blender's Math and Vector Math nodes (Cycles' ``safe_divide``, ``safe_powf``,
``safe_normalize``), in float32 by default like the renderer, or float64.

Vectors are arrays of shape (..., 3), floats of shape (...); inputs broadcast, so a light's
parameters may be plain 3-tuples while positions and normals are (N, 3) arrays. Inside,
vectors are held component-first, (3, ...), so every component is one contiguous array.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

import numpy as np
from numpy.typing import ArrayLike, DTypeLike

from .expr import CLAMP01, VECTOR, Expr, Kind, topological


def _divide(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    # x / inf = 0 gives Blender's x / 0 = 0 without a second pass.
    return a / np.where(b == 0, np.inf, b)


def _power(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    negative_fraction = (a < 0) & (b != np.floor(b))
    result = np.power(np.where(negative_fraction, 1, a), b)
    return np.where(negative_fraction, 0, result)


def _power_of_nonnegative(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a^b for a >= 0 as exp(b·log a), which numpy vectorizes (its float32 pow does not):
    log 0 = -inf gives 0^b = 0 for b > 0; b = 0 gives exactly 1, 0^0 included."""
    with np.errstate(divide="ignore", invalid="ignore"):
        result = np.exp(b * np.log(a))
    return np.where(b == 0, 1, result) if np.any(b == 0) else result


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    result = a[0] * b[0]
    term = np.asarray(a[1] * b[1])  # an array even for one point (out= needs one)
    result += term
    np.multiply(a[2], b[2], out=term)
    result += term
    return result


def _normalize_by(a: np.ndarray, n: np.ndarray) -> np.ndarray:
    return a * (1 / np.where(n == 0, np.inf, n))  # the zero vector stays zero


def _greater(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.greater(a, b).astype(np.result_type(a, b))


def _less(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.less(a, b).astype(np.result_type(a, b))


_FLOAT: dict[str, Callable[..., np.ndarray]] = {
    "ADD": np.add,
    "SUBTRACT": np.subtract,
    "MULTIPLY": np.multiply,
    "DIVIDE": _divide,
    "POWER": _power,
    "MAXIMUM": np.maximum,
    "MINIMUM": np.minimum,
    "GREATER_THAN": _greater,
    "LESS_THAN": _less,
    "MULTIPLY_ADD": lambda a, b, c: a * b + c,
    "COSINE": np.cos,
}
_VECTOR: dict[str, Callable[..., np.ndarray]] = {
    "ADD": np.add,
    "SUBTRACT": np.subtract,
    "MULTIPLY": np.multiply,
    "MAXIMUM": np.maximum,
    "MINIMUM": np.minimum,
    "SCALE": lambda v, s: v * s,
    "DOT_PRODUCT": _dot,
    CLAMP01: lambda v: np.clip(v, 0, 1),
}


_SELF_DOT_OPS = {"LENGTH", "NORMALIZE"}


def _nonnegative(e: Expr) -> bool:
    """Whether e is max(x, c) with a constant c >= 0 (the GL ⊙ operator's result)."""
    return e.op == "MAXIMUM" and any(isinstance(a.value, float) and a.value >= 0
                                     for a in e.args)


def _component_first(value: np.ndarray, kind: str, rank: int) -> np.ndarray:
    """A (..., 3) vector as (3, 1, ..., 1, ...) with ``rank`` batch axes, so that it
    broadcasts against every other value the way the (..., 3) arrays would."""
    if kind != VECTOR:
        return value
    batch = value.shape[:-1]
    padded = (1,) * (rank - len(batch)) + batch
    return np.moveaxis(value, -1, 0).reshape((3, *padded))


_plans: dict[tuple[int, ...], tuple[list[Expr], list[Expr], dict[str, Kind]]] = {}


def _plan(outputs: list[Expr]) -> tuple[list[Expr], dict[str, Kind]]:
    """The evaluation order and input kinds of a graph, worked out once per graph (chunked
    evaluation calls this for the same graph many times). The cache holds the outputs, so
    their ids stay theirs."""
    key = tuple(id(e) for e in outputs)
    if key not in _plans:
        order = topological(outputs)
        kinds = {a.name: a.kind for e in [*order, *outputs] for a in (*e.args, e)
                 if a.name is not None}
        _plans[key] = (list(outputs), order, kinds)
    _, order, kinds = _plans[key]
    return order, kinds


def evaluate(outputs: list[Expr], env: Mapping[str, ArrayLike],
             dtype: DTypeLike = np.float32) -> list[np.ndarray]:
    """Values of ``outputs`` with the inputs named in ``env``."""
    values: dict[int, np.ndarray] = {}
    self_dots: dict[int, np.ndarray] = {}
    lengths: dict[int, np.ndarray] = {}
    order, kinds = _plan(outputs)
    arrays = {name: np.asarray(env[name], dtype=dtype) for name in kinds if name in env}
    # Batch axes of the widest input: every vector is laid out with this many.
    rank = max((a.ndim - (kinds[n] == VECTOR) for n, a in arrays.items()), default=0)

    def value_of(e: Expr) -> np.ndarray:
        if e.op == "CONST":
            return _component_first(np.asarray(e.value, dtype=dtype), e.kind, rank)
        if e.name is not None:  # an input: only inputs have a name
            try:
                raw = arrays[e.name]
            except KeyError:
                raise KeyError(f"no value bound for input {e.name!r}") from None
            return _component_first(raw, e.kind, rank)
        return values[id(e)]

    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        for e in order:
            args = [value_of(a) for a in e.args]
            vector_args = e.kind == VECTOR or any(a.kind == VECTOR for a in e.args)
            if e.op == "SCALE":
                args[1] = np.asarray(args[1])[None]
            if e.op in _SELF_DOT_OPS or (e.op == "DOT_PRODUCT" and e.args[0] is e.args[1]):
                # |a|², |a| and a/|a| of one vector share a single dot product.
                key = id(e.args[0])
                if key not in self_dots:
                    self_dots[key] = _dot(args[0], args[0])
                squared = self_dots[key]
                if e.op == "DOT_PRODUCT":
                    values[id(e)] = squared
                else:
                    if key not in lengths:
                        lengths[key] = np.sqrt(squared)
                    values[id(e)] = (lengths[key] if e.op == "LENGTH"
                                     else _normalize_by(args[0], lengths[key]))
                continue
            if e.op == "POWER" and _nonnegative(e.args[0]):
                function = _power_of_nonnegative
            else:
                function = (_VECTOR if vector_args else _FLOAT)[e.op]
            values[id(e)] = np.asarray(function(*args), dtype=dtype)
    return [np.moveaxis(value_of(e), 0, -1) if e.kind == VECTOR else value_of(e)
            for e in outputs]
