"""How an error is measured: float32 limits, the bound a point is held to (with the
condition numbers of the terms), jumps at discontinuities, ULPs, and the measured record.
The conventions are listed in the package docstring."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import gl_reference as ref
import numpy as np

EPS32 = 2.0 ** -24  # float32 unit roundoff
FLT_MAX = float(np.finfo(np.float32).max)
ULP_FLOOR = 2.0 ** -8
TOLERANCE = 1e-5
KAPPA_FACTOR = 8.0
FLT_MIN = float(np.finfo(np.float32).tiny)
D_RESOLVED = 2.0 ** -60
ATT_CAP = 1e18
OVERFLOW = 1e30
JUMP_TAU = 2e-6
JUMP_STEP = 2e-5

NUMPY, GEOMETRY_NODES, CYCLES = "numpy", "geometry_nodes", "cycles"
FRONT, BACK = "gl_lighting_color", "gl_lighting_color_back"  # the stored GOURAUD colours
BACKENDS = (NUMPY, GEOMETRY_NODES, CYCLES)


# --- what a backend is asked to shade ---------------------------------------------------------


@dataclass
class Setup:
    """Everything but the shading points: reference light/material/scene dicts and the eye."""

    lights: list[dict[str, Any]]
    material: dict[str, Any]
    scene: dict[str, Any]
    eye: np.ndarray
    view_axis: np.ndarray


def reference(setup: Setup, points: np.ndarray, normals: np.ndarray,
              back: np.ndarray) -> np.ndarray:
    """GL's colour (float64)."""
    return ref.shade(points, normals, back, eye=setup.eye, view_axis=setup.view_axis,
                     lights=setup.lights, material=setup.material, scene=setup.scene)


def _lighting_normals(setup: Setup, normals: np.ndarray, back: np.ndarray) -> np.ndarray:
    n = ref.normalize(normals)
    if setup.scene["two_sided"]:
        n = np.where(back[:, None], -n, n)
    return n


def _view(setup: Setup, points: np.ndarray) -> np.ndarray:
    if setup.scene["local_viewer"]:
        return ref.normalize(setup.eye - points)
    return np.broadcast_to(ref.normalize(setup.view_axis), points.shape)


def _light_geometry(lt: dict, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit vector to the light and distance (inf for a sun)."""
    if lt["type"] == "SUN":
        return np.broadcast_to(ref.normalize(lt["axis"]), points.shape), np.full(len(points),
                                                                                  np.inf)
    vp = np.asarray(lt["position"], dtype=np.float64) - points
    return ref.normalize(vp), np.linalg.norm(vp, axis=1)


def has_cone(lt: dict) -> bool:
    return lt["type"] == "SPOT" and lt["spot_cutoff"] < 180.0


def _cos_cutoff(lt: dict) -> float:
    return 0.0 if lt["spot_cutoff"] == 90.0 else math.cos(math.radians(lt["spot_cutoff"]))


def _specular_on(setup: Setup, lt: dict) -> bool:
    return bool(np.any(setup.material["specular"] != 0) and np.any(lt["specular"] != 0))


def near_jumps(setup: Setup, points: np.ndarray, normals: np.ndarray,
               back: np.ndarray) -> np.ndarray:
    """Points within JUMP_TAU of a discontinuity of GL's colour (see the module docstring)."""
    n = _lighting_normals(setup, normals, back)
    v = _view(setup, points)
    shininess = float(setup.material["shininess"])
    flags = np.zeros(len(points), dtype=bool)
    for lt in setup.lights:
        l, d = _light_geometry(lt, points)
        n_dot_l = np.sum(n * l, axis=1)
        if _specular_on(setup, lt):
            flags |= np.abs(n_dot_l) < JUMP_TAU
            if setup.scene["specular_model"] == "BLINN":
                h = l + v
                lit = n_dot_l > -JUMP_TAU
                flags |= lit & (np.linalg.norm(h, axis=1) < JUMP_TAU)
                if 0.0 < shininess < 1.0:
                    flags |= lit & (np.abs(np.sum(n * ref.normalize(h), axis=1)) < JUMP_TAU)
        if has_cone(lt):
            c = np.sum(l * ref.normalize(lt["axis"]), axis=1)
            flags |= np.abs(c - _cos_cutoff(lt)) < JUMP_TAU
            if 0.0 < lt["spot_exponent"] < 1.0:
                flags |= np.abs(c) < JUMP_TAU
        if lt["type"] != "SUN":
            denominator = _denominator(lt, points)
            flags |= (d < D_RESOLVED) | ((denominator > 0) & (denominator < 1.0 / ATT_CAP))
    return flags


def _nearest_light(setup: Setup, points: np.ndarray) -> np.ndarray:
    """Distance of each point to the nearest local light (inf without one)."""
    out = np.full(len(points), np.inf)
    for lt in setup.lights:
        if lt["type"] != "SUN":
            out = np.minimum(out, _light_geometry(lt, points)[1])
    return out


def _denominator(lt: dict, points: np.ndarray) -> np.ndarray:
    """k_c + k_l·d + k_q·d² (inf for a sun: no attenuation)."""
    if lt["type"] == "SUN":
        return np.full(len(points), np.inf)
    d = _light_geometry(lt, points)[1]
    return lt["constant"] + lt["linear"] * d + lt["quadratic"] * d * d


def _with_light(setup: Setup, replaced: dict[int, dict | None]) -> Setup:
    """The setup with some lights replaced (None: left out)."""
    lights = [replaced.get(i, lt) for i, lt in enumerate(setup.lights)]
    return Setup([lt for lt in lights if lt is not None], setup.material, setup.scene,
                 setup.eye, setup.view_axis)


def limits(setup: Setup, point: np.ndarray, normal: np.ndarray, back: bool) -> np.ndarray:
    """The values a backend may give at one point: the reference at inputs around it (both
    sides of any jump it sits on); the d = 0 result for a light it is unresolvably close to;
    for a light whose attenuation float32 cannot carry, att = 0 (denominator below FLT_MIN:
    it underflows) and att = ATT_CAP (the cap that keeps every product finite). (K, 3)."""
    scale = max(1.0, float(np.abs(point).max()))
    unit = ref.normalize(normal[None])[0]
    offsets = np.vstack([np.zeros(3), np.eye(3), -np.eye(3)]) * JUMP_STEP
    points = [point] * 7 + [point + o * scale for o in offsets[1:]]
    normals = [unit + o for o in offsets] + [unit] * 6
    if not np.any(normal):
        normals = [normal] * 13
    out = [reference(setup, np.array(points), np.array(normals), np.full(13, back))]
    one = (point[None], normal[None], np.array([back]))
    capped, removed = {}, {}
    for i, lt in enumerate(setup.lights):
        if lt["type"] == "SUN":
            continue
        if np.linalg.norm(lt["position"] - point) < D_RESOLVED:
            out.append(reference(_with_light(setup, {i: dict(lt, position=point.copy())}),
                                 *one))
        denominator = float(_denominator(lt, point[None])[0])
        if denominator < 1.0 / ATT_CAP:
            capped[i] = dict(lt, constant=1.0 / ATT_CAP, linear=0.0, quadratic=0.0)
            if denominator < FLT_MIN:
                removed[i] = None
    for replaced in ({**capped, **removed}, capped, *({i: lt} for i, lt in capped.items()),
                     *({i: None} for i in removed)):
        if replaced:
            out.append(reference(_with_light(setup, replaced), *one))
    return np.vstack(out)


def error_bound(setup: Setup, points: np.ndarray, normals: np.ndarray, back: np.ndarray,
                expected: np.ndarray, kappa_factor: float = KAPPA_FACTOR) -> np.ndarray:
    """Per-channel error bound (N, 3) (see the module docstring): 1e-5 (relative above 1),
    or the float32 roundoff amplified by the condition number of each term. A clamped
    channel whose unclamped value exceeds 1 by more than that must be exactly 1 (to 1e-5)."""
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        return _error_bound(setup, points, normals, back, expected, kappa_factor)


def _error_bound(setup: Setup, points: np.ndarray, normals: np.ndarray, back: np.ndarray,
                 expected: np.ndarray, kappa_factor: float) -> np.ndarray:
    m = setup.material
    n = _lighting_normals(setup, normals, back)
    v = _view(setup, points)
    local = setup.scene["local_viewer"]
    eye_term = (np.linalg.norm(points, axis=1)
                / np.maximum(np.linalg.norm(setup.eye - points, axis=1), 1e-300)) if local \
        else 0.0
    magnitude = np.full(len(points), float(np.max(np.abs(m["emission"])
                                                  + np.abs(m["ambient"] *
                                                           setup.scene["global_ambient"]))))
    shininess = float(m["shininess"])
    for lt in setup.lights:
        l, d = _light_geometry(lt, points)
        if lt["type"] == "SUN":
            att = np.ones(len(points))
            kappa_pos = 1.0 + eye_term
        else:
            denominator = lt["constant"] + lt["linear"] * d + lt["quadratic"] * d * d
            att = np.where(denominator > 0, 1.0 / np.where(denominator > 0, denominator, 1), 0)
            att = np.minimum(att, ATT_CAP)  # beyond, a value is judged relative to itself
            kappa_pos = 1.0 + np.linalg.norm(points, axis=1) / np.maximum(d, 1e-300) \
                + eye_term
        spot = np.ones(len(points))
        if has_cone(lt) and lt["spot_exponent"] > 0:
            c = np.maximum(np.sum(l * ref.normalize(lt["axis"]), axis=1), JUMP_TAU)
            e = lt["spot_exponent"]
            spot = 1.0 + e * np.exp((e - 1.0) * np.log(c))
        plain = (np.max(np.abs(m["ambient"] * lt["ambient"]))
                 + np.max(np.abs(m["diffuse"] * lt["diffuse"])))
        spec = np.zeros(len(points))
        if _specular_on(setup, lt):
            if setup.scene["specular_model"] == "BLINN":
                h = l + v
                x = np.sum(n * ref.normalize(h), axis=1)
                kappa_h = 1.0 + 1.0 / np.maximum(np.linalg.norm(h, axis=1), JUMP_TAU)
            else:
                n_dot_l = np.sum(n * l, axis=1)
                x = np.sum((2.0 * n_dot_l[:, None] * n - l) * v, axis=1)
                kappa_h = 3.0
            x = np.maximum(x, JUMP_TAU)
            power = 1.0 + (shininess * np.exp((shininess - 1.0) * np.log(x))
                           if shininess > 0 else 0.0)
            spec = np.max(np.abs(m["specular"] * lt["specular"])) * power * kappa_h
        magnitude = magnitude + att * spot * (plain + spec) * kappa_pos
    kappa = kappa_factor * EPS32 * np.minimum(magnitude, 1e300)[:, None]
    bound = np.maximum(TOLERANCE * np.maximum(1.0, np.abs(expected)), kappa)
    if setup.scene["clamp"]:
        free = Setup(setup.lights, setup.material, dict(setup.scene, clamp=False), setup.eye,
                     setup.view_axis)
        saturated = reference(free, points, normals, back) - kappa > 1.0
        bound = np.where(saturated, TOLERANCE, np.minimum(bound, 1.0))
    return bound


def ulps(error: np.ndarray, expected: np.ndarray) -> np.ndarray:
    """Errors in float32 ULPs of the reference value (floored at ULP_FLOOR)."""
    with np.errstate(over="ignore"):  # the spacing of FLT_MAX is inf: 0 ULP
        spacing = np.spacing(np.maximum(np.abs(expected), ULP_FLOOR).astype(np.float32))
    return error / spacing.astype(np.float64)


@dataclass
class Measured:
    """The errors of one backend on one case."""

    case: str
    backend: str
    points: int
    flagged: int  # points within JUMP_TAU of a discontinuity (either limit accepted)
    nonfinite: int
    max_abs: float
    max_ulp: float
    ratio: float  # worst error / bound (≤ 1 passes)
    worst: str  # where the worst error is, for a failure message

    @property
    def ok(self) -> bool:
        return self.nonfinite == 0 and self.ratio <= 1.0

    def __str__(self) -> str:
        return (f"{self.case} [{self.backend}]: max abs {self.max_abs:.3g}, "
                f"{self.max_ulp:.3g} ULP, {self.nonfinite} non-finite, worst/bound "
                f"{self.ratio:.3g} over {self.points} points ({self.flagged} at jumps); "
                f"{self.worst}")

    @staticmethod
    def combine(parts: Sequence[Measured], case: str, backend: str) -> Measured:
        worst = max(parts, key=lambda m: (m.nonfinite > 0, m.ratio))
        return Measured(case, backend, sum(m.points for m in parts),
                        sum(m.flagged for m in parts), sum(m.nonfinite for m in parts),
                        max(m.max_abs for m in parts), max(m.max_ulp for m in parts),
                        max(m.ratio for m in parts), worst.worst)


def measure(case: str, backend: str, setup: Setup, points: np.ndarray, normals: np.ndarray,
            back: np.ndarray, got: np.ndarray, jumps: bool = True,
            kappa_factor: float = KAPPA_FACTOR) -> Measured:
    """Compare ``got`` (N, 3) with the reference at the points."""
    points = np.asarray(points, dtype=np.float64)
    normals = np.asarray(normals, dtype=np.float64)
    back = np.asarray(back, dtype=bool).reshape(-1)
    got = np.asarray(got, dtype=np.float64)
    expected = reference(setup, points, normals, back)
    finite = np.isfinite(got).all(axis=1)
    error = np.where(finite[:, None], np.abs(got - expected), np.inf)
    flagged = near_jumps(setup, points, normals, back) if jumps else np.zeros(len(points), bool)
    nearest = _nearest_light(setup, points)
    for i in np.flatnonzero(flagged & finite):
        candidates = limits(setup, points[i], normals[i], bool(back[i]))
        if nearest[i] < D_RESOLVED:  # between the d = 0 result and GL's, widened by the
            # relative spacing of float32 denormals at d² (d's own float32 resolution)
            widen = 1.0 + 2.0 ** -149 / nearest[i] ** 2 if nearest[i] > 0 else 1.0
            candidates = np.vstack([candidates, np.clip(got[i], candidates.min(axis=0),
                                                        candidates.max(axis=0) * widen)])
        distance = np.abs(candidates - got[i]).max(axis=1)
        best = int(np.argmin(distance))
        if distance[best] < error[i].max():
            expected[i] = candidates[best]
            error[i] = np.abs(got[i] - expected[i])
    huge = finite[:, None] & (expected >= OVERFLOW)
    expected = np.where(huge, np.clip(got, 1.0, FLT_MAX), expected)
    error = np.where(huge, np.abs(got - expected), error)
    bound = error_bound(setup, points, normals, back, expected, kappa_factor)
    bound = np.where(huge, TOLERANCE, bound)  # overflow: within [1, FLT_MAX]
    per_point = error.max(axis=1)
    ratio = (error / bound).max(axis=1)
    worst_index = int(np.argmax(np.where(np.isfinite(ratio), ratio, np.inf)))
    max_abs = float(per_point[finite].max()) if finite.any() else math.inf
    max_ulp = float(ulps(error[finite], expected[finite]).max()) if finite.any() else math.inf
    worst = (f"worst at point {points[worst_index].tolist()} normal "
             f"{normals[worst_index].tolist()} back {bool(back[worst_index])}: got "
             f"{got[worst_index].tolist()}, GL {expected[worst_index].tolist()}, bound "
             f"{bound[worst_index].tolist()}") if len(points) else "no points"
    return Measured(case, backend, len(points), int(flagged.sum()), int((~finite).sum()),
                    max_abs, max_ulp, float(ratio.max()) if len(points) else 0.0, worst)


