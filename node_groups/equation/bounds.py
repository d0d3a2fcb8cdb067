"""Guaranteed bounds of an expression graph over sets of inputs: the range every operation of
:mod:`expr` can take when its inputs range over intervals (floats) or regions (vectors).
Light culling bounds a light's term with it, so the bound is the model's own equation and a
term added to the model is bounded with no change here.

A float is an :class:`Interval`. A vector is a :class:`Region`: a box (an interval per
component), an interval of its length and a cone (every non-zero vector of the set lies
within ``angle`` of ``axis``). Each operation has one rule (:data:`FLOAT_RULES`,
:data:`VECTOR_RULES`) that keeps what it can of all three, so a direction survives
NORMALIZE (the spot cone's test) and a length survives DOT_PRODUCT (cosines of unit vectors
stay in [-1, 1]). Rules follow Blender's semantics, as every backend does (x/0 = 0, a
negative base to a fractional power = 0, normalize(0) = 0) and GL's 0·x = 0, also for
x = inf (:func:`expr.mul`'s folding).

The ends of the ranges are numpy arrays that broadcast: one evaluation bounds many lights
of the same features at once (culling bounds every light for every material).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from . import model
from .expr import CLAMP01, FLOAT, VECTOR, Expr, Kind, topological

# A comparison decides only when its sides are this far apart: the renderer compares in
# float32, so a point on a spot cone's edge (GL: lit) may land on either side.
COMPARISON_MARGIN = 1e-6
ANY_ANGLE = math.pi

Array = np.ndarray


def _array(value: ArrayLike) -> Array:
    return np.asarray(value, dtype=np.float64)


def _product(a: Array, b: Array) -> Array:
    """a·b with 0·inf = 0 (GL's 0·x)."""
    with np.errstate(invalid="ignore"):
        return np.where((a == 0.0) | (b == 0.0), 0.0, a * b)


@dataclass(frozen=True)
class Interval:
    lo: Array
    hi: Array

    @staticmethod
    def of(*values: ArrayLike) -> Interval:
        arrays = np.broadcast_arrays(*(_array(v) for v in values))
        return Interval(np.minimum.reduce(arrays), np.maximum.reduce(arrays))

    @staticmethod
    def exact(value: ArrayLike) -> Interval:
        array = _array(value)
        return Interval(array, array)

    @property
    def magnitude(self) -> Array:
        return np.maximum(np.abs(self.lo), np.abs(self.hi))

    def contains(self, value: ArrayLike) -> Array:
        return (self.lo <= value) & (value <= self.hi)

    def __add__(self, other: Interval) -> Interval:
        return Interval(self.lo + other.lo, self.hi + other.hi)

    def __neg__(self) -> Interval:
        return Interval(-self.hi, -self.lo)

    def __sub__(self, other: Interval) -> Interval:
        return self + -other

    def __mul__(self, other: Interval) -> Interval:
        return Interval.of(_product(self.lo, other.lo), _product(self.lo, other.hi),
                           _product(self.hi, other.lo), _product(self.hi, other.hi))

    def meet(self, other: Interval) -> Interval:
        """The intersection (both hold); the first where rounding leaves them disjoint."""
        lo, hi = np.maximum(self.lo, other.lo), np.minimum(self.hi, other.hi)
        apart = lo > hi
        return Interval(np.where(apart, self.lo, lo), np.where(apart, self.hi, hi))


Vec = tuple[Array, Array, Array]


@dataclass(frozen=True)
class Region:
    box: tuple[Interval, Interval, Interval]
    norm: Interval
    axis: Vec
    angle: Array

    @staticmethod
    def of_box(box: Sequence[Interval], norm: Interval | None = None,
               axis: Vec | None = None, angle: ArrayLike = ANY_ANGLE) -> Region:
        """A region with what the box implies about its length and direction, met with
        the length and cone known besides."""
        b = (box[0], box[1], box[2])
        low = [np.abs(c.lo) for c in b]
        high = [np.abs(c.hi) for c in b]
        apart = [(c.lo > 0.0) | (c.hi < 0.0) for c in b]
        nearest = sum(np.where(a, np.minimum(p, q), 0.0) ** 2
                      for a, p, q in zip(apart, low, high, strict=True))
        farthest = sum(np.maximum(p, q) ** 2 for p, q in zip(low, high, strict=True))
        box_norm = Interval(np.sqrt(nearest), np.sqrt(farthest))
        # the cone around the box's centre that holds its bounding sphere
        center = [(c.lo + c.hi) * 0.5 for c in b]
        half_diagonal = np.sqrt(sum(((c.hi - c.lo) * 0.5) ** 2 for c in b))
        distance = np.sqrt(sum(c * c for c in center))
        with np.errstate(invalid="ignore", divide="ignore"):
            box_angle = np.where(half_diagonal < distance,
                                 np.arcsin(np.minimum(half_diagonal / distance, 1.0)),
                                 ANY_ANGLE)
            box_axis = [np.where(distance > 0.0, c / distance, 0.0) for c in center]
        given = _array(angle)
        wider = box_angle < given
        axis = axis or (np.zeros(()), np.zeros(()), np.ones(()))
        return Region(b, box_norm if norm is None else box_norm.meet(norm),
                      (np.where(wider, box_axis[0], axis[0]),
                       np.where(wider, box_axis[1], axis[1]),
                       np.where(wider, box_axis[2], axis[2])),
                      np.minimum(box_angle, given))


Value = Interval | Region


def exact(value: ArrayLike, kind: Kind) -> Value:
    """The set of one value: a float (or an array of them, one per light), or a 3-vector
    (an array (..., 3))."""
    array = _array(value)
    if kind == FLOAT:
        return Interval(array, array)
    return box(array, array)


def box(low: ArrayLike, high: ArrayLike) -> Region:
    """Every vector between ``low`` and ``high`` (arrays (..., 3)) component by component."""
    lo, hi = _array(low), _array(high)
    return Region.of_box([Interval(lo[..., i], hi[..., i]) for i in range(3)])


def unit_vectors() -> Region:
    """Every unit vector (a normal, the direction to the eye)."""
    return Region.of_box([Interval(_array(-1.0), _array(1.0))] * 3, Interval.exact(1.0))


def _dot3(a: Vec, b: Vec) -> Array:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _angle_between(a: Vec, b: Vec) -> Array:
    return np.arccos(np.clip(_dot3(a, b), -1.0, 1.0))


def _cosines(low: Array, high: Array) -> Interval:
    """cos over angles [low, high] within [0, π] (cos falls on it)."""
    return Interval(np.cos(np.minimum(high, math.pi)), np.cos(np.maximum(low, 0.0)))


# --- float rules -------------------------------------------------------------------------

def _divide(a: Interval, b: Interval) -> Interval:
    zero = (b.lo == 0.0) & (b.hi == 0.0)
    apart = (b.lo > 0.0) | (b.hi < 0.0)
    with np.errstate(divide="ignore"):
        quotient = a * Interval.of(1.0 / np.where(apart, b.lo, 1.0),
                                   1.0 / np.where(apart, b.hi, 1.0))
    # across b = 0 the quotient is unbounded, and 0 at it
    lo = np.where(((a.lo >= 0.0) & (b.lo >= 0.0)) | ((a.hi <= 0.0) & (b.hi <= 0.0)),
                  0.0, -np.inf)
    hi = np.where(((a.lo >= 0.0) & (b.hi <= 0.0)) | ((a.hi <= 0.0) & (b.lo >= 0.0)),
                  0.0, np.inf)
    return Interval(np.where(zero, 0.0, np.where(apart, quotient.lo, lo)),
                    np.where(zero, 0.0, np.where(apart, quotient.hi, hi)))


def _blender_power(x: Array, y: Array) -> Array:
    """Cycles' safe_powf for x ≥ 0 (0 to a negative power: inf)."""
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
        return np.where(y == 0.0, 1.0, np.power(x, y))


def _power_of_nonnegative(base: Interval, b: Interval) -> Interval:
    """For a base ≥ 0, a^b is monotonic in each argument: the corners bound it (and 1 at a
    base of 1)."""
    corners = [_blender_power(x, y) for x in (base.lo, base.hi) for y in (b.lo, b.hi)]
    one = np.where(base.contains(1.0), 1.0, corners[0])
    return Interval.of(*corners, one)


def _power(a: Interval, b: Interval) -> Interval:
    """a^b; a negative base gives ±|a|^b (an integer exponent) or 0."""
    result = _power_of_nonnegative(Interval(np.maximum(a.lo, 0.0), np.maximum(a.hi, 0.0)), b)
    size = Interval(np.where(a.contains(0.0), 0.0, np.abs(a.hi)), a.magnitude)
    largest = _power_of_nonnegative(size, b).hi
    negative = a.lo < 0.0
    return Interval(np.where(negative, np.minimum(np.minimum(result.lo, -largest), 0.0),
                             result.lo),
                    np.where(negative, np.maximum(result.hi, largest), result.hi))


def _compare(greater: Interval, smaller: Interval) -> Interval:
    """1 where greater > smaller, else 0."""
    yes = greater.lo > smaller.hi + COMPARISON_MARGIN
    no = greater.hi < smaller.lo - COMPARISON_MARGIN
    return Interval(np.where(yes, 1.0, 0.0), np.where(no, 0.0, 1.0))


def _cosine(a: Interval) -> Interval:
    """cos at the ends, and ±1 at the multiples of π between them."""
    lo, hi = np.broadcast_arrays(a.lo, a.hi)
    low, high = np.cos(lo), np.cos(hi)
    first = np.ceil(lo / math.pi)  # the first multiple of π at or above lo
    has_one = (first * math.pi <= hi) & (first % 2 == 0) | ((first + 1) * math.pi <= hi)
    has_minus_one = (first * math.pi <= hi) & (first % 2 == 1) | ((first + 1) * math.pi <= hi)
    return Interval(np.where(has_minus_one, -1.0, np.minimum(low, high)),
                    np.where(has_one, 1.0, np.maximum(low, high)))


FLOAT_RULES: dict[str, Callable[..., Interval]] = {
    "ADD": lambda a, b: a + b,
    "SUBTRACT": lambda a, b: a - b,
    "MULTIPLY": lambda a, b: a * b,
    "DIVIDE": _divide,
    "POWER": _power,
    "MAXIMUM": lambda a, b: Interval(np.maximum(a.lo, b.lo), np.maximum(a.hi, b.hi)),
    "MINIMUM": lambda a, b: Interval(np.minimum(a.lo, b.lo), np.minimum(a.hi, b.hi)),
    "GREATER_THAN": lambda a, b: _compare(a, b),
    "LESS_THAN": lambda a, b: _compare(b, a),
    "MULTIPLY_ADD": lambda a, b, c: a * b + c,
    "COSINE": _cosine,
}


# --- vector rules ------------------------------------------------------------------------

def _per_component(rule: Callable[..., Interval]) -> Callable[..., Region]:
    return lambda *args: Region.of_box([rule(*(a.box[i] for a in args)) for i in range(3)])


def _sum(a: Region, b: Region, sign: float) -> Region:
    """a ± b: the box's rule per component, and the triangle inequality for the length."""
    lengths = Interval(np.maximum(np.maximum(a.norm.lo - b.norm.hi, b.norm.lo - a.norm.hi),
                                  0.0), a.norm.hi + b.norm.hi)
    return Region.of_box([p + q if sign > 0 else p - q
                          for p, q in zip(a.box, b.box, strict=True)], lengths)


def _scale(v: Region, s: Interval) -> Region:
    """v·s: a factor of one sign keeps (or reverses) the direction and scales the length."""
    positive, negative = s.lo > 0.0, s.hi < 0.0
    flip = np.where(negative, -1.0, 1.0)
    axis = (v.axis[0] * flip, v.axis[1] * flip, v.axis[2] * flip)
    angle = np.where(positive | negative, v.angle, ANY_ANGLE)
    size = Interval(np.where(s.contains(0.0), 0.0, np.minimum(np.abs(s.lo), np.abs(s.hi))),
                    s.magnitude)
    return Region.of_box([c * s for c in v.box], v.norm * size, axis, angle)


def _normalize(v: Region) -> Region:
    nonzero = v.norm.lo > 0.0
    norm = Interval(np.where(nonzero, 1.0, 0.0), np.ones_like(v.norm.hi))
    # each component of a unit vector within `angle` of `axis`: cos of its angle to e_i
    box = []
    for i in range(3):
        phi = np.arccos(np.clip(v.axis[i], -1.0, 1.0))
        c = _cosines(phi - v.angle, phi + v.angle)
        box.append(Interval(np.where(nonzero, c.lo, np.minimum(c.lo, 0.0)),
                            np.where(nonzero, c.hi, np.maximum(c.hi, 0.0))))
    return Region.of_box(box, norm, v.axis, v.angle)


def _dot(a: Region, b: Region) -> Interval:
    by_box = a.box[0] * b.box[0] + a.box[1] * b.box[1] + a.box[2] * b.box[2]
    phi = _angle_between(a.axis, b.axis)
    cosines = _cosines(phi - a.angle - b.angle, phi + a.angle + b.angle)
    return by_box.meet(cosines * (a.norm * b.norm))


def _self_dot(a: Region) -> Interval:
    return Interval(a.norm.lo ** 2, a.norm.hi ** 2)


VECTOR_RULES: dict[str, Callable[..., Value]] = {
    "ADD": lambda a, b: _sum(a, b, 1.0),
    "SUBTRACT": lambda a, b: _sum(a, b, -1.0),
    "MULTIPLY": _per_component(FLOAT_RULES["MULTIPLY"]),
    "SCALE": _scale,
    "NORMALIZE": _normalize,
    "DOT_PRODUCT": _dot,
    "LENGTH": lambda a: a.norm,
    "MAXIMUM": _per_component(FLOAT_RULES["MAXIMUM"]),
    "MINIMUM": _per_component(FLOAT_RULES["MINIMUM"]),
    CLAMP01: _per_component(lambda c: Interval(np.clip(c.lo, 0.0, 1.0),
                                               np.clip(c.hi, 0.0, 1.0))),
}


def bounds(outputs: list[Expr], env: Mapping[str, Value],
           known: Mapping[Expr, Value] | None = None) -> list[Value]:
    """The range of each output when each input ranges over its set in ``env``. ``known``:
    ranges of sub-expressions that the rules cannot see, met with what they compute."""
    return _evaluate(topological(outputs), outputs, env, known or {})


def _evaluate(order: list[Expr], outputs: list[Expr], env: Mapping[str, Value],
              known: Mapping[Expr, Value]) -> list[Value]:
    values: dict[int, Value] = {}

    def value_of(e: Expr) -> Value:
        if e.value is not None:  # a constant
            return exact(e.value, e.kind)
        if e.name is not None:  # an input
            try:
                return env[e.name]
            except KeyError:
                raise KeyError(f"no range bound for input {e.name!r}") from None
        return values[id(e)]

    for e in order:
        args = [value_of(a) for a in e.args]
        vector_args = e.kind != FLOAT or any(a.kind != FLOAT for a in e.args)
        if e.op == "DOT_PRODUCT" and e.args[0] is e.args[1]:
            vector = args[0]
            assert isinstance(vector, Region)
            value: Value = _self_dot(vector)
        else:
            value = (VECTOR_RULES if vector_args else FLOAT_RULES)[e.op](*args)
        if e in known:
            value = _meet(value, known[e])
        values[id(e)] = value
    return [value_of(e) for e in outputs]


def _meet(a: Value, b: Value) -> Value:
    if isinstance(a, Interval) and isinstance(b, Interval):
        return a.meet(b)
    raise TypeError("only float sub-expressions can be given a known range")


@functools.lru_cache(maxsize=512)
def _light_term(light: model.LightFeatures, material: model.MaterialFeatures,
                scene: model.SceneFeatures) -> tuple[Expr, Expr, list[Expr]]:
    """Light 0's term, its specular cosine and the term's evaluation order (culling bounds
    every light of a scene for every material: the graphs repeat)."""
    surface = model.Surface()
    term = model.light_term(0, light, material, scene, surface)
    cosine = model.light_parts(0, light, material, scene, surface).cosine
    return term, cosine, topological([term])


Values = Mapping[str, ArrayLike]


def light_term_bounds(light: model.LightFeatures, material: model.MaterialFeatures,
                      scene: model.SceneFeatures, lights: Sequence[Values],
                      material_values: Values, low: Sequence[float],
                      high: Sequence[float]) -> list[float]:
    """For each light of these features (its values by :data:`model.LIGHT_FIELDS` name),
    the largest value :func:`model.light_term` can add to any channel of any point between
    ``low`` and ``high``, for every normal and view direction (0: the term is 0 there, e.g.
    a spot cone that misses them all)."""
    return light_term_bounds_per_material(light, material, scene, lights,
                                          [(material_values, low, high)])[0]


Lit = tuple[Values, Sequence[float], Sequence[float]]  # a material's values, its box


def light_term_bounds_per_material(light: model.LightFeatures,
                                   material: model.MaterialFeatures,
                                   scene: model.SceneFeatures, lights: Sequence[Values],
                                   materials: Sequence[Lit]) -> list[list[float]]:
    """:func:`light_term_bounds` for several materials of these features, each over its own
    box, in one evaluation (materials on one axis, lights on the other): a light move
    bounds every material again."""
    if not lights:
        return [[] for _ in materials]
    if not materials:
        return []
    corners = tuple(tuple(float(c) for c in corner) for _, low, high in materials
                    for corner in (low, high))
    return [list(row) for row in _light_term_bounds(
        light, material, scene, _key(lights, model.LIGHT_FIELDS),
        _key([values for values, _, _ in materials], model.MATERIAL_FIELDS), corners)]


Key = tuple[tuple[str, Kind, tuple[float, ...]], ...]


def _key(stack: Sequence[Values], kinds: Mapping[str, Kind]) -> Key:
    """The values of each field, stacked (one row per light), as a cache key."""
    return tuple((name, kinds[name],
                  tuple(np.stack([_array(v[name]) for v in stack]).ravel().tolist()))
                 for name in sorted(stack[0]))


def _unkey(key: Key, prefix: str, rows: tuple[int, int]) -> dict[str, Value]:
    """The stacked values, their rows along the axis ``rows`` shapes them for (lights:
    (1, -1), materials: (-1, 1))."""
    env = {}
    for name, kind, flat in key:
        array = _array(flat)
        env[f"{prefix}_{name}"] = exact(array.reshape(*rows, 3) if kind == VECTOR
                                        else array.reshape(rows), kind)
    return env


# Every rebuild check of the live look culls again with the same lights and materials.
@functools.lru_cache(maxsize=1 << 12)
def _light_term_bounds(light: model.LightFeatures, material: model.MaterialFeatures,
                       scene: model.SceneFeatures, lights: Key, materials: Key,
                       corners: tuple[tuple[float, ...], ...]
                       ) -> tuple[tuple[float, ...], ...]:
    """Rows: the materials (``corners``: each one's low and high corner in turn); columns:
    the lights."""
    term, cosine, order = _light_term(light, material, scene)
    box_corners = _array(corners).reshape(-1, 2, 1, 3)
    env: dict[str, Value] = {"position": box(box_corners[:, 0], box_corners[:, 1]),
                             "normal": unit_vectors(), "view": unit_vectors()}
    env |= _unkey(lights, "L0", (1, -1)) | _unkey(materials, "m", (-1, 1))
    # The specular cosine is a cosine of unit vectors (Phong's r = 2(n·l)n − l has |r| = 1),
    # which the length rules cannot see in r's formula.
    (value,) = _evaluate(order, [term], env, {cosine: Interval(_array(0.0), _array(1.0))})
    assert isinstance(value, Region)
    largest = np.maximum(np.maximum(value.box[0].magnitude, value.box[1].magnitude),
                         value.box[2].magnitude)
    count = len(lights[0][2]) // (3 if lights[0][1] == VECTOR else 1) if lights else 1
    return tuple(map(tuple, np.broadcast_to(largest, (len(corners) // 2, count)).tolist()))
