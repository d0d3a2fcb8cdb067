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
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from . import model
from .expr import CLAMP01, FLOAT, Expr, blender_power, topological

# A comparison decides only when its sides are this far apart: the renderer compares in
# float32, so a point on a spot cone's edge (GL: lit) may land on either side.
COMPARISON_MARGIN = 1e-6


def _product(a: float, b: float) -> float:
    """a·b with 0·inf = 0 (GL's 0·x)."""
    return 0.0 if a == 0.0 or b == 0.0 else a * b


@dataclass(frozen=True)
class Interval:
    lo: float
    hi: float

    @staticmethod
    def of(*values: float) -> Interval:
        return Interval(min(values), max(values))

    @property
    def magnitude(self) -> float:
        return max(abs(self.lo), abs(self.hi))

    def contains(self, value: float) -> bool:
        return self.lo <= value <= self.hi

    def __add__(self, other: Interval) -> Interval:
        return Interval(self.lo + other.lo, self.hi + other.hi)

    def __neg__(self) -> Interval:
        return Interval(-self.hi, -self.lo)

    def __sub__(self, other: Interval) -> Interval:
        return self + -other

    def __mul__(self, other: Interval) -> Interval:
        if self.lo >= 0.0 and other.lo >= 0.0:  # the common case: colours, lengths
            return Interval(_product(self.lo, other.lo), _product(self.hi, other.hi))
        return Interval.of(_product(self.lo, other.lo), _product(self.lo, other.hi),
                           _product(self.hi, other.lo), _product(self.hi, other.hi))

    def meet(self, other: Interval) -> Interval:
        """The intersection (both hold); the first if rounding leaves them disjoint."""
        lo, hi = max(self.lo, other.lo), min(self.hi, other.hi)
        return Interval(lo, hi) if lo <= hi else self


ANY_ANGLE = math.pi


@dataclass(frozen=True)
class Region:
    box: tuple[Interval, Interval, Interval]
    norm: Interval
    axis: tuple[float, float, float] = (0.0, 0.0, 1.0)
    angle: float = ANY_ANGLE

    @staticmethod
    def of_box(box: Sequence[Interval], norm: Interval | None = None,
               axis: tuple[float, float, float] = (0.0, 0.0, 1.0), angle: float = ANY_ANGLE,
               ) -> Region:
        """A region with what the box implies about its length and direction, met with
        the length and cone known besides."""
        b = (box[0], box[1], box[2])
        nearest = farthest = half_diagonal = distance = 0.0
        center = []
        for c in b:  # (written out: culling evaluates this for every node of every light)
            low, high = abs(c.lo), abs(c.hi)
            if c.lo > 0.0 or c.hi < 0.0:
                nearest += min(low, high) ** 2
            farthest += max(low, high) ** 2
            center.append((c.lo + c.hi) * 0.5)
            half_diagonal += ((c.hi - c.lo) * 0.5) ** 2
            distance += center[-1] ** 2
        box_norm = Interval(math.sqrt(nearest), math.sqrt(farthest))
        # the cone around the box's centre that holds its bounding sphere
        half_diagonal, distance = math.sqrt(half_diagonal), math.sqrt(distance)
        if half_diagonal < distance and math.asin(half_diagonal / distance) < angle:
            axis = (center[0] / distance, center[1] / distance, center[2] / distance)
            angle = math.asin(half_diagonal / distance)
        return Region(b, box_norm if norm is None else box_norm.meet(norm), axis, angle)


Value = Interval | Region


def point(value: ArrayLike) -> Value:
    """The set of one value (a float or a 3-vector)."""
    if isinstance(value, float | int):
        return Interval(float(value), float(value))
    array = np.asarray(value, dtype=np.float64)
    if array.ndim == 0:
        return Interval(float(array), float(array))
    x, y, z = array.tolist()
    length = math.sqrt(x * x + y * y + z * z)
    return Region((Interval(x, x), Interval(y, y), Interval(z, z)), Interval(length, length),
                  (x / length, y / length, z / length) if length else (0.0, 0.0, 1.0),
                  0.0 if length else ANY_ANGLE)


def box(low: Sequence[float], high: Sequence[float]) -> Region:
    """Every vector between ``low`` and ``high`` component by component."""
    return Region.of_box([Interval(a, b) for a, b in zip(low, high, strict=True)])


def unit_vectors() -> Region:
    """Every unit vector (a normal, the direction to the eye)."""
    return Region.of_box([Interval(-1.0, 1.0)] * 3, Interval(1.0, 1.0))


def _angle_between(a: Sequence[float], b: Sequence[float]) -> float:
    return math.acos(max(-1.0, min(1.0, sum(p * q for p, q in zip(a, b, strict=True)))))


def _cosines(low: float, high: float) -> Interval:
    """cos over angles [low, high] within [0, π] (cos falls on it)."""
    return Interval(math.cos(min(high, math.pi)), math.cos(max(low, 0.0)))


# --- float rules -------------------------------------------------------------------------

def _divide(a: Interval, b: Interval) -> Interval:
    if b.lo == b.hi == 0.0:
        return Interval(0.0, 0.0)
    if b.lo > 0.0 or b.hi < 0.0:
        return a * Interval.of(1.0 / b.lo, 1.0 / b.hi)
    # the quotient is unbounded near b = 0, and 0 at it
    lo = 0.0 if (a.lo >= 0.0 and b.lo >= 0.0) or (a.hi <= 0.0 and b.hi <= 0.0) else -math.inf
    hi = 0.0 if (a.lo >= 0.0 and b.hi <= 0.0) or (a.hi <= 0.0 and b.lo >= 0.0) else math.inf
    return Interval(lo, hi)


def _power_of_nonnegative(base: Interval, b: Interval) -> Interval:
    """For a base ≥ 0, a^b is monotonic in each argument: the corners bound it (and 1 at a
    base of 1)."""
    corners = [blender_power(x, y) for x in (base.lo, base.hi) for y in (b.lo, b.hi)]
    return Interval.of(*corners, *([1.0] if base.contains(1.0) else []))


def _power(a: Interval, b: Interval) -> Interval:
    """a^b; a negative base gives ±|a|^b (an integer exponent) or 0."""
    result = _power_of_nonnegative(Interval(max(a.lo, 0.0), max(a.hi, 0.0)), b)
    if a.lo < 0.0:
        size = Interval(0.0 if a.contains(0.0) else abs(a.hi), a.magnitude)
        largest = _power_of_nonnegative(size, b).hi
        result = Interval(min(result.lo, -largest, 0.0), max(result.hi, largest))
    return result


def _compare(greater: Interval, smaller: Interval) -> Interval:
    """1 where greater > smaller, else 0."""
    if greater.lo > smaller.hi + COMPARISON_MARGIN:
        return Interval(1.0, 1.0)
    if greater.hi < smaller.lo - COMPARISON_MARGIN:
        return Interval(0.0, 0.0)
    return Interval(0.0, 1.0)


def _cosine(a: Interval) -> Interval:
    if a.hi - a.lo >= 2 * math.pi:
        return Interval(-1.0, 1.0)
    values = [math.cos(a.lo), math.cos(a.hi)]
    k = math.ceil(a.lo / math.pi)
    while k * math.pi <= a.hi:  # the extremes cos(kπ) = ±1 inside
        values.append(1.0 if k % 2 == 0 else -1.0)
        k += 1
    return Interval.of(*values)


FLOAT_RULES: dict[str, Callable[..., Interval]] = {
    "ADD": lambda a, b: a + b,
    "SUBTRACT": lambda a, b: a - b,
    "MULTIPLY": lambda a, b: a * b,
    "DIVIDE": _divide,
    "POWER": _power,
    "MAXIMUM": lambda a, b: Interval(max(a.lo, b.lo), max(a.hi, b.hi)),
    "MINIMUM": lambda a, b: Interval(min(a.lo, b.lo), min(a.hi, b.hi)),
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
    lengths = Interval(max(a.norm.lo - b.norm.hi, b.norm.lo - a.norm.hi, 0.0),
                       a.norm.hi + b.norm.hi)
    return Region.of_box([FLOAT_RULES["ADD" if sign > 0 else "SUBTRACT"](p, q)
                          for p, q in zip(a.box, b.box, strict=True)], lengths)


def _scale(v: Region, s: Interval) -> Region:
    """v·s: a factor of one sign keeps (or reverses) the direction and scales the length."""
    axis, angle = v.axis, ANY_ANGLE
    if s.lo > 0.0:
        angle = v.angle
    elif s.hi < 0.0:
        axis, angle = (-v.axis[0], -v.axis[1], -v.axis[2]), v.angle
    size = Interval(0.0 if s.contains(0.0) else min(abs(s.lo), abs(s.hi)), s.magnitude)
    return Region.of_box([c * s for c in v.box], v.norm * size, axis, angle)


def _normalize(v: Region) -> Region:
    norm = Interval(1.0, 1.0) if v.norm.lo > 0.0 else Interval(0.0, 1.0)
    if v.angle >= ANY_ANGLE:
        return Region.of_box([Interval(-1.0, 1.0)] * 3, norm)
    # each component of a unit vector within `angle` of `axis`: cos of its angle to e_i
    box = []
    for i in range(3):
        e = [0.0, 0.0, 0.0]
        e[i] = 1.0
        phi = _angle_between(v.axis, e)
        c = _cosines(phi - v.angle, phi + v.angle)
        box.append(Interval(min(c.lo, 0.0), max(c.hi, 0.0)) if norm.lo == 0.0 else c)
    return Region.of_box(box, norm, v.axis, v.angle)


def _dot(a: Region, b: Region) -> Interval:
    by_box = Interval(0.0, 0.0)
    for p, q in zip(a.box, b.box, strict=True):
        by_box = by_box + p * q
    lengths = a.norm * b.norm
    phi = _angle_between(a.axis, b.axis)
    cosines = _cosines(phi - a.angle - b.angle, phi + a.angle + b.angle)
    return by_box.meet(cosines * lengths)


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
    CLAMP01: _per_component(lambda c: Interval(min(max(c.lo, 0.0), 1.0),
                                               min(max(c.hi, 0.0), 1.0))),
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
            return point(e.value)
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


def light_term_bound(light: model.LightFeatures, material: model.MaterialFeatures,
                     scene: model.SceneFeatures, light_values: Mapping[str, ArrayLike],
                     material_values: Mapping[str, ArrayLike], positions: Region) -> float:
    """The largest value :func:`model.light_term` of one light can add to any channel of
    any point in ``positions``, for every normal and view direction (0: the term is 0
    there, e.g. a spot cone that misses them all)."""
    return _light_term_bound(light, material, scene, _values_key(light_values),
                             _values_key(material_values), positions)


def _values_key(values: Mapping[str, ArrayLike]) -> tuple[tuple[str, tuple[float, ...]], ...]:
    return tuple(sorted((k, tuple(np.asarray(v, dtype=np.float64).ravel().tolist()))
                        for k, v in values.items()))


# Every rebuild check of the live look culls again with the same lights and materials.
@functools.lru_cache(maxsize=1 << 16)
def _light_term_bound(light: model.LightFeatures, material: model.MaterialFeatures,
                      scene: model.SceneFeatures,
                      light_values: tuple[tuple[str, tuple[float, ...]], ...],
                      material_values: tuple[tuple[str, tuple[float, ...]], ...],
                      positions: Region) -> float:
    term, cosine, order = _light_term(light, material, scene)
    env: dict[str, Value] = {"position": positions, "normal": unit_vectors(),
                             "view": unit_vectors()}
    env |= {f"L0_{k}": point(v[0] if len(v) == 1 else v) for k, v in light_values}
    env |= {f"m_{k}": point(v[0] if len(v) == 1 else v) for k, v in material_values}
    # The specular cosine is a cosine of unit vectors (Phong's r = 2(n·l)n − l has |r| = 1),
    # which the length rules cannot see in r's formula.
    (value,) = _evaluate(order, [term], env, {cosine: Interval(0.0, 1.0)})
    assert isinstance(value, Region)
    return max(c.magnitude for c in value.box)
