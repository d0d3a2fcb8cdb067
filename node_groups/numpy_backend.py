"""The numpy backend: evaluates an expression graph on arrays, with the semantics of
Blender's Math and Vector Math nodes (Cycles' ``safe_divide``, ``safe_powf``,
``safe_normalize``), in float32 by default like the renderer, or float64.

Vectors are arrays of shape (..., 3), floats of shape (...); inputs broadcast, so a light's
parameters may be plain 3-tuples while positions and normals are (N, 3) arrays.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

import numpy as np
from numpy.typing import ArrayLike, DTypeLike

from .expr import CLAMP01, VECTOR, Expr, topological


def _divide(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    safe = np.where(b == 0, 1, b)
    return np.where(b == 0, 0, a / safe)


def _power(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    negative_fraction = (a < 0) & (b != np.floor(b))
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
        result = np.power(np.where(negative_fraction, 1, a), b)
    return np.where(negative_fraction, 0, result)


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1] + a[..., 2] * b[..., 2]


def _normalize(a: np.ndarray) -> np.ndarray:
    n = np.sqrt(_dot(a, a))[..., None]
    return np.where(n != 0, a / np.where(n != 0, n, 1), 0)


_FLOAT: dict[str, Callable[..., np.ndarray]] = {
    "ADD": np.add,
    "SUBTRACT": np.subtract,
    "MULTIPLY": np.multiply,
    "DIVIDE": _divide,
    "POWER": _power,
    "MAXIMUM": np.maximum,
    "MINIMUM": np.minimum,
    "GREATER_THAN": lambda a, b: (a > b).astype(np.result_type(a, b)),
    "LESS_THAN": lambda a, b: (a < b).astype(np.result_type(a, b)),
    "MULTIPLY_ADD": lambda a, b, c: a * b + c,
    "COSINE": np.cos,
}
_VECTOR: dict[str, Callable[..., np.ndarray]] = {
    "ADD": np.add,
    "SUBTRACT": np.subtract,
    "MULTIPLY": np.multiply,
    "MAXIMUM": np.maximum,
    "MINIMUM": np.minimum,
    "SCALE": lambda v, s: v * np.asarray(s)[..., None],
    "DOT_PRODUCT": _dot,
    "LENGTH": lambda v: np.sqrt(_dot(v, v)),
    "NORMALIZE": _normalize,
    CLAMP01: lambda v: np.clip(v, 0, 1),
}


def evaluate(outputs: list[Expr], env: Mapping[str, ArrayLike],
             dtype: DTypeLike = np.float32) -> list[np.ndarray]:
    """Values of ``outputs`` with the inputs named in ``env``."""
    values: dict[int, np.ndarray] = {}

    def value_of(e: Expr) -> np.ndarray:
        if e.op == "CONST":
            return np.asarray(e.value, dtype=dtype)
        if e.op == "INPUT":
            try:
                return np.asarray(env[e.name], dtype=dtype)  # type: ignore[index]
            except KeyError:
                raise KeyError(f"no value bound for input {e.name!r}") from None
        return values[id(e)]

    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        for e in topological(outputs):
            args = [value_of(a) for a in e.args]
            vector_args = e.kind == VECTOR or any(a.kind == VECTOR for a in e.args)
            table = _VECTOR if vector_args else _FLOAT
            values[id(e)] = np.asarray(table[e.op](*args), dtype=dtype)
    return [value_of(e) for e in outputs]
