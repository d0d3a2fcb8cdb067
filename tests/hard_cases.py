"""Hard cases of the GL lighting equation, run through every backend (numpy, Geometry Nodes,
Cycles) and measured against the float64 reference (``gl_reference``).

Shared by ``tests/test_hard_cases.py`` (the assertions) and ``tools/hard_case_table.py`` (the
README table). Nothing here imports ``bpy`` at module level: the numpy backend runs without
Blender, the Geometry Nodes and Cycles runners import it when called.

How errors are measured (the conventions the table states):

- **abs**: max over points and channels of |got − ref|.
- **ULP**: |got − ref| / spacing(float32(max(|ref|, 2⁻⁸))): float32 ULPs of the reference
  value; values below 2⁻⁸ (one step of an 8-bit framebuffer) count in ULPs of 2⁻⁸, 2⁻³¹ ≈
  4.7e-10, so an exact zero does not make every error infinitely many ULPs.
- **Jumps**: where GL's colour is discontinuous (the f_i step at n·l = 0, a spot's cone edge,
  h = 0 where h's direction is undefined, x^s with s < 1 at x = 0) a point within 2e-6 of the
  discontinuity may be decided either way by float32 rounding: there the error is taken to
  the nearest of the reference values at inputs perturbed by 2e-5 (both one-sided limits).
- **Singular GL** (documented finite results, also the reference's): att = 0 where the
  denominator k_c + k_l·d + k_q·d² is 0; normalize(0) = 0, so a zero normal lights nothing
  (emission and ambient terms only), a point at a light has l = 0 and h = 0 gives n·h = 0.
- **Resolution limit**: a point closer than 2⁻⁶⁰ (8.7e-19) to a local light is below what
  float32 resolves (d² leaves the normal float32 range): any finite value between the d = 0
  result and GL's answer (widened by 2⁻¹⁴⁹/d², the relative spacing of float32 denormals at
  d²) is accepted there.
- **Attenuation float32 cannot carry**: where GL's denominator is below 1/ATT_CAP = 1e-18,
  att = 1e18 (a cap: with colours ≤ 1e9 every product stays finite) is accepted besides GL's
  answer, and where it is below FLT_MIN (it underflows) also att = 0, the zero-denominator
  convention.
- **Overflow**: without clamping, a channel whose GL value exceeds 1e30 is beyond what a
  float32 sum of terms carries (and an implementation may cap the attenuation): any finite
  value ≥ 1 (saturated on any display) is accepted there.
- **Bound**: a point passes if its error is ≤ max(1e-5·max(1, |ref|), 8·2⁻²⁴·Σ κ·term),
  where κ is the condition number of the term in float32: s·x^(s−1) for the specular power,
  e·c^(e−1) for the spot, |P|/d and |P|/|eye − P| for a float32 position P far from the
  origin, 1/|l+v| for the half vector. Where κ is small the bound is 1e-5. A clamped
  channel whose unclamped value exceeds 1 by more than the bound must be 1 (to 1e-5).
  Cycles far from the origin is held to 64·2⁻²⁴·Σ κ·term: its hit point itself, formed
  from the camera ray in float32, is several ULPs of |P| off the exact one.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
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


def _has_cone(lt: dict) -> bool:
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
        if _has_cone(lt):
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
        if _has_cone(lt) and lt["spot_exponent"] > 0:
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


# --- the numpy backend ------------------------------------------------------------------------


def _model():
    from load_model import node_groups

    node_groups()
    from node_groups import model, numpy_shading

    return model, numpy_shading


def _any(value: Any) -> bool:
    return bool(np.any(np.asarray(value) != 0))


def blender_cos_cutoff(cutoff_deg: float) -> float:
    """cos(cutoff) as the add-on's driver forms it: cos(spot_size / 2) from the float32
    spot_size (so cutoff 90 gives cos(float32(π)/2) = −4.4e-8, not 0)."""
    return math.cos(float(np.float32(math.radians(2.0 * cutoff_deg))) * 0.5)


def light_features(lt: dict):
    """The features the add-on builds for a light with these values (pruned, as by default);
    a cutoff-180 spot is the point light Blender has for it."""
    model, _ = _model()
    kind = "POINT" if lt["type"] == "SPOT" and not _has_cone(lt) else lt["type"]
    attenuation = None
    if kind != "SUN":
        k = (lt["constant"] != 0, lt["linear"] != 0, lt["quadratic"] != 0)
        unit = lt["constant"] == 1.0 and not k[1] and not k[2]
        attenuation = None if unit else k
    return model.LightFeatures(kind, ambient=_any(lt["ambient"]), diffuse=_any(lt["diffuse"]),
                               specular=_any(lt["specular"]), attenuation=attenuation,
                               cone=kind == "SPOT",
                               spot_exponent=kind == "SPOT" and lt["spot_exponent"] != 0)


def run_numpy(setup: Setup, points: np.ndarray, normals: np.ndarray, back: np.ndarray,
              dtype=np.float32) -> np.ndarray:
    """node_groups.numpy_shading.shade on the points, as the add-on would configure it. The
    lighting normal (−n on two-sided back faces) is the caller's job, as in GOURAUD."""
    model, numpy_shading = _model()
    lights = []
    for lt in setup.lights:
        axis = np.asarray(lt["axis"], dtype=np.float64)
        values = {"position": lt["position"], "axis": axis / np.linalg.norm(axis),
                  "ambient": lt["ambient"], "diffuse": lt["diffuse"],
                  "specular": lt["specular"], "constant_attenuation": lt["constant"],
                  "linear_attenuation": lt["linear"], "quadratic_attenuation": lt["quadratic"],
                  "spot_exponent": lt["spot_exponent"]}
        if _has_cone(lt):
            values["cos_cutoff"] = blender_cos_cutoff(lt["spot_cutoff"])
        lights.append(numpy_shading.Light(light_features(lt), values))
    m = setup.material
    material = model.MaterialFeatures(emission=_any(m["emission"]), ambient=_any(m["ambient"]),
                                      diffuse=_any(m["diffuse"]), specular=_any(m["specular"]),
                                      shininess=m["shininess"] != 0)
    scene = model.SceneFeatures(global_ambient=_any(setup.scene["global_ambient"]),
                                local_viewer=setup.scene["local_viewer"],
                                two_sided=setup.scene["two_sided"],
                                specular_model=setup.scene["specular_model"],
                                clamp=setup.scene["clamp"])
    normals = np.asarray(normals, dtype=np.float64)
    if setup.scene["two_sided"]:
        normals = np.where(np.asarray(back)[:, None], -normals, normals)
    values = {k: m[k] for k in ("emission", "ambient", "diffuse", "specular", "shininess")}
    view_axis = np.asarray(setup.view_axis, dtype=np.float64)
    return numpy_shading.shade(np.asarray(points, dtype=np.float64), normals, lights, material,
                               values, scene, global_ambient=setup.scene["global_ambient"],
                               eye=setup.eye, view_axis=view_axis / np.linalg.norm(view_axis),
                               dtype=dtype)


# --- the point-set cases (numpy and Geometry Nodes) --------------------------------------------


@dataclass
class Case:
    """Points and normals given in the object's local space; lights and eye relative to
    ``offset`` (the whole arrangement is translated by it, the object too)."""

    name: str
    group: str
    lights: list[dict[str, Any]]
    material: dict[str, Any]
    scene: dict[str, Any]
    points: np.ndarray
    normals: np.ndarray
    eye: tuple[float, float, float] = (0.0, 0.0, 6.0)
    view_axis: tuple[float, float, float] = (0.0, 0.0, 1.0)
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rotation_deg: tuple[float, float, float] = (0.0, 0.0, 0.0)
    scale: tuple[float, float, float] = (1.0, 1.0, 1.0)
    jumps: bool = True  # False: the signs are exact, no jump tolerance
    smooth: bool = False  # Geometry Nodes: smooth faces (vertex normals)
    degenerate: bool = False  # Geometry Nodes: collinear triangles (zero-area faces)
    triangle: float = 0.01  # Geometry Nodes: edge length of the triangle at each point
    backends: tuple[str, ...] = (NUMPY, GEOMETRY_NODES)
    note: str = ""

    @property
    def sides(self) -> tuple[bool, ...]:
        """Back-facing flags to evaluate: the back colour too under two-sided lighting."""
        return (False, True) if self.scene["two_sided"] else (False,)

    def matrix(self) -> np.ndarray:
        """Object matrix T·R·S (Blender's XYZ Euler), float64, as Blender stores it."""
        rx, ry, rz = (math.radians(a) for a in self.rotation_deg)

        def rot(axis: int, a: float) -> np.ndarray:
            c, s = math.cos(a), math.sin(a)
            i, j = [(1, 2), (2, 0), (0, 1)][axis]
            r = np.eye(3)
            r[i, i], r[i, j], r[j, i], r[j, j] = c, -s, s, c
            return r

        m = np.eye(4)
        m[:3, :3] = rot(2, rz) @ rot(1, ry) @ rot(0, rx) @ np.diag(self.scale)
        m[:3, 3] = self.offset
        return m.astype(np.float32).astype(np.float64)

    def world_setup(self) -> Setup:
        """Lights and eye at the offset, snapped to float32 as Blender stores them."""
        offset = np.asarray(self.offset, dtype=np.float64)

        def at(p) -> np.ndarray:
            return (offset + np.asarray(p, dtype=np.float64)).astype(np.float32).astype(float)

        lights = [dict(lt, position=at(lt["position"])) for lt in self.lights]
        return Setup(lights, self.material, self.scene, at(self.eye),
                     np.asarray(self.view_axis, dtype=np.float64))

    def world_points(self) -> tuple[np.ndarray, np.ndarray]:
        """World positions (exact, float64) and world normals (inverse transpose, not
        normalized: a backend must normalize them)."""
        m = self.matrix()
        points = self.points @ m[:3, :3].T + m[:3, 3]
        normals = self.normals @ np.linalg.inv(m[:3, :3])
        return points, normals


def sun(toward, **values: Any) -> dict[str, Any]:
    """A directional light whose light comes from ``toward`` (its +Z axis)."""
    return ref.light("SUN", axis=np.asarray(toward, dtype=np.float64), **values)


def point(position, **values: Any) -> dict[str, Any]:
    return ref.light("POINT", position=np.asarray(position, dtype=np.float64), **values)


def spot(position, direction, cutoff: float, exponent: float = 0.0, **values: Any
         ) -> dict[str, Any]:
    """A spot at ``position`` shining along ``direction`` (its −Z axis)."""
    return ref.light("SPOT", position=np.asarray(position, dtype=np.float64),
                  axis=-np.asarray(direction, dtype=np.float64), spot_cutoff=cutoff,
                  spot_exponent=exponent, **values)


def _unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=np.float64)
    return v / np.linalg.norm(v)


def _sphere(count: int, radius: float = 1.0, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Fibonacci points on a sphere and their outward normals."""
    i = np.arange(count) + 0.5
    z = 1.0 - 2.0 * i / count
    r = np.sqrt(1.0 - z * z)
    phi = i * math.pi * (3.0 - math.sqrt(5.0)) + seed
    normals = np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)
    return normals * radius, normals


def _tilted(around, angles: Sequence[float], azimuths: int = 3) -> np.ndarray:
    """Unit vectors at each angle (radians) from ``around``, at several azimuths."""
    axis = _unit(around)
    helper = np.eye(3)[int(np.argmin(np.abs(axis)))]
    t1 = _unit(np.cross(helper, axis))
    t2 = np.cross(axis, t1)
    out = []
    for a in angles:
        for k in range(azimuths):
            phi = 2.0 * math.pi * k / azimuths + 0.3
            out.append(math.cos(a) * axis + math.sin(a) * (math.cos(phi) * t1
                                                             + math.sin(phi) * t2))
    return np.array(out)


def _grid(n: int, half: float = 1.0, z: float = 0.0) -> np.ndarray:
    xs = np.linspace(-half, half, n)
    return np.array([(x, y, z) for x in xs for y in xs])


SHINY = dict(emission=(0.01, 0.02, 0.03), ambient=(0.2, 0.25, 0.3), diffuse=(0.8, 0.6, 0.4),
             specular=(0.5, 0.6, 0.7))
SHININESS_SWEEP = (0.0, 1e-3, 1.0, 128.0, 1000.0, 10000.0)
OFFSETS = (0.0, 1e3, 1e4, 1e5)
OFFSET_DIRECTION = np.array([1.0, 0.75, 0.5])  # offsets stay exact in float32


def _scene(**values: Any) -> dict[str, Any]:
    return ref.scene(**values)


def point_cases() -> list[Case]:
    """Every hard case the numpy and Geometry Nodes backends are run on."""
    cases: list[Case] = []
    add = cases.append
    up = np.array([0.0, 0.0, 1.0])

    # -- grazing light: n·l → 0 from both sides, the f_i step at n·l = 0 (exact signs) ----
    z = [s * 10.0 ** -k for k in (1, 3, 5, 7, 9, 30) for s in (1, -1)] + [0.0]
    grazing = np.array([(1.0, 0.1 * i, zi) for i, zi in enumerate(z)])
    for shininess in (0.0, 3.0):
        add(Case(f"grazing_point_s{shininess:g}", "grazing",
                 [point((0.0, 0.0, 0.0), ambient=0.1, diffuse=(1.0, 0.9, 0.8))],
                 ref.material(**SHINY, shininess=shininess), _scene(),
                 grazing, np.tile(up, (len(z), 1)), jumps=False,
                 note="points just above/below the light's plane, n = +Z"))
    angles = [s * 10.0 ** -k for k in (2, 4, 6, 7, 8) for s in (1, -1)] + [0.0]
    add(Case("grazing_sun", "grazing", [sun((1.0, 0.0, 0.0), diffuse=(1.0, 0.9, 0.8))],
             ref.material(**SHINY, shininess=0.0), _scene(),
             np.array([(0.0, 0.2 * i, 0.0) for i in range(len(angles))]),
             np.array([(math.sin(a), 0.0, math.cos(a)) for a in angles]),
             note="n·l = sin(a), a down to 1e-8"))

    # -- two-sided lighting: the back colour is lit with −n ----------------------------------
    n_two = np.vstack([np.tile(up, (4, 1)), _tilted(up, [0.3, 0.8, 1.2])])
    add(Case("two_sided", "facing",
             [point((0.3, 0.2, 2.0), diffuse=(1.0, 0.8, 0.6)),
              sun((0.0, -0.3, -1.0), diffuse=(0.3, 0.5, 1.0), specular=0.5)],
             ref.material(**SHINY, shininess=16.0), _scene(two_sided=True, local_viewer=True),
             _grid(4, 0.8)[: len(n_two)], n_two, eye=(0.5, -1.0, 3.0),
             note="front and back colours of the same points"))

    # -- h = 0: light exactly opposite the viewer --------------------------------------------
    down = -up
    n_h0 = np.vstack([down, _tilted(down, [0.1, 0.7, 1.4])])
    for shininess in (0.0, 16.0):
        add(Case(f"h_zero_sun_s{shininess:g}", "half vector",
                 [sun((0.0, 0.0, -1.0), diffuse=0.5, specular=(1.0, 0.9, 0.8))],
                 ref.material(**SHINY, shininess=shininess), _scene(),
                 np.zeros((len(n_h0), 3)) + np.arange(len(n_h0))[:, None] * (0.2, 0, 0), n_h0,
                 jumps=False, note="sun axis = −view axis exactly: n·h = 0"))
    add(Case("h_zero_local", "half vector",
             [point((0.0, 0.0, -4.0), diffuse=0.5, specular=(1.0, 0.9, 0.8))],
             ref.material(**SHINY, shininess=0.0), _scene(local_viewer=True),
             np.array([(0.0, 0.0, zi) for zi in (-2.0, -1.0, 0.0, 1.0, 2.0)]),
             np.array([down, _unit((0.3, 0, -1)), down, _unit((0, -0.5, -1)), down]),
             eye=(0.0, 0.0, 4.0), jumps=False,
             note="points between the eye and the light, on their line"))

    # -- l or v parallel to n ----------------------------------------------------------------
    n_par = np.vstack([np.tile(up, (3, 1)), _tilted(up, [1e-3, 0.2])])
    p_par = _grid(3, 1.0)[: len(n_par)]
    add(Case("l_parallel_n", "half vector", [sun((0.0, 0.0, 1.0), specular=(1.0, 0.9, 0.8))],
             ref.material(**SHINY, shininess=20.0), _scene(local_viewer=True), p_par, n_par,
             eye=(2.0, -3.0, 4.0), note="sun along +Z, n = +Z"))
    add(Case("v_parallel_n", "half vector",
             [point((1.5, -1.0, 2.0), specular=(1.0, 0.9, 0.8))],
             ref.material(**SHINY, shininess=20.0), _scene(), p_par, n_par,
             note="view axis +Z, n = +Z"))
    add(Case("l_v_n_parallel_s10000", "half vector",
             [sun((0.0, 0.0, 1.0), specular=(1.0, 0.9, 0.8))],
             ref.material(**SHINY, shininess=10000.0), _scene(), p_par, n_par, jumps=False,
             note="h = n exactly: (n·h)^10000 = 1"))

    # -- shininess sweep: normals around the highlight ---------------------------------------
    l_dir, v_dir = _unit((0.6, 0.0, 1.0)), _unit((-0.3, 0.2, 1.0))
    h_dir = _unit(l_dir + v_dir)
    across = _unit(np.cross(h_dir, np.cross(l_dir, h_dir)))  # ⟂ h, on l's side: n·l > 0
    for s in SHININESS_SWEEP:
        width = 1.0 if s <= 1.0 else 3.0 / math.sqrt(s)
        angles = [0.0] + [width * f for f in (1e-3, 0.01, 0.1, 0.3, 0.6, 1.0)]
        normals = np.vstack([_tilted(h_dir, angles), _tilted(up, [0.2, 1.0, 1.6]),
                             [across, -across, h_dir]])
        add(Case(f"shininess_{s:g}", "shininess",
                 [sun(l_dir, diffuse=0.3, specular=(1.0, 1.0, 1.0))],
                 ref.material(ambient=0.1, diffuse=0.2, specular=(1.0, 0.9, 0.8), shininess=s),
                 _scene(global_ambient=0.0), np.zeros((len(normals), 3)), normals,
                 view_axis=tuple(v_dir), note="normals at angles from h, and n ⟂ h"))

    # -- the light exactly at the shading point (d = 0), attenuation at d → 0 ----------------
    p0 = np.array([[0.0, 0.0, 0.0], [0.3, 0.1, -0.2], [-0.2, 0.4, 0.1]])
    n0 = np.array([up, _unit((-0.3, -0.1, 0.2)), _unit((0.2, -0.4, -0.1))])
    light_values = dict(ambient=(0.3, 0.2, 0.1), diffuse=(1.0, 0.8, 0.6), specular=0.7)
    add(Case("light_at_vertex", "distance",
             [point((0.0, 0.0, 0.0), constant=1.0, linear=0.5, quadratic=0.25, **light_values),
              spot((0.0, 0.0, 0.0), (0.0, 0.0, -1.0), 45.0, **light_values),
              spot((0.0, 0.0, 0.0), (1.0, 0.0, 0.0), 90.0, **light_values)],
             ref.material(**SHINY, shininess=8.0), _scene(clamp=False), p0, n0,
             note="point and spots exactly at a vertex: l = 0, only ambient"))
    add(Case("light_at_vertex_k001", "distance",
             [point((0.0, 0.0, 0.0), constant=0.0, quadratic=1.0, **light_values)],
             ref.material(**SHINY, shininess=8.0), _scene(), p0, n0,
             note="att = 1/d² at d = 0: 0 (documented)"))
    add(Case("attenuation_000", "distance",
             [point((0.5, 0.5, 1.0), constant=0.0, **light_values),
              spot((0.0, 0.0, 2.0), (0.0, 0.0, -1.0), 60.0, constant=0.0, **light_values)],
             ref.material(**SHINY, shininess=8.0), _scene(), *_sphere(12),
             note="k = (0,0,0): a zero denominator everywhere, att = 0 (documented)"))
    d_values = [1.0, 1e-1, 1e-3, 1e-6, 1e-10, 1e-15, 1e-18, 2.0 ** -60, 1e-19, 1e-20, 1e-22,
                1e-23, 1e-30, 1e-38, 1e-45, 0.0]
    p_d = np.array([(d, 0.0, 0.0) for d in d_values])
    n_d = np.tile([-1.0, 0.0, 0.0], (len(d_values), 1))
    d_light = dict(ambient=(0.25, 0.0, 0.25), diffuse=(1.0, 0.5, 0.1), specular=1.0)
    d_material = ref.material(ambient=0.2, diffuse=(0.8, 0.0, 0.8), specular=0.5,
                              shininess=10.0)
    for clamp in (True, False):
        suffix = "" if clamp else "_noclamp"
        add(Case(f"d_to_zero_quadratic{suffix}", "distance",
                 [point((0.0, 0.0, 0.0), constant=0.0, quadratic=1.0, **d_light)], d_material,
                 _scene(global_ambient=0.0, clamp=clamp), p_d, n_d,
                 note="k = (0,0,1), d = 1 … 1e-45, 0, n toward the light"))
    add(Case("d_to_zero_linear_noclamp", "distance",
             [point((0.0, 0.0, 0.0), constant=0.0, linear=1.0, **d_light)], d_material,
             _scene(global_ambient=0.0, clamp=False), p_d, n_d, note="k = (0,1,0)"))
    ps, ns = _sphere(40)
    add(Case("light_inside_sphere", "distance",
             [point((0.3, -0.2, 0.1), constant=0.5, linear=0.5, ambient=0.2,
                    diffuse=(0.5, 0.4, 0.3), specular=0.3)],
             ref.material(**SHINY, shininess=12.0), _scene(two_sided=True, local_viewer=True),
             ps, ns, eye=(0.5, -4.0, 1.0), note="front: lit from behind (ambient only)"))

    # -- spot cone: exponent 0 and 128, points at the cutoff, cutoff 90, just under, 180 ------
    floor = _grid(7, 1.6)
    floor_n = np.tile(up, (len(floor), 1))
    for e in (0.0, 128.0):
        add(Case(f"spot_exponent_{e:g}", "spot",
                 [spot((0.1, 0.0, 1.5), (0.0, 0.0, -1.0), 60.0, e, diffuse=(1.0, 0.9, 0.8),
                       ambient=0.2)],
                 ref.material(**SHINY, shininess=10.0), _scene(), floor, floor_n))
    r_edge = 1.5 * math.tan(math.radians(30.0))
    rim = [(r * math.cos(a), r * math.sin(a), 0.0) for a in np.linspace(0, 2 * math.pi, 12,
                                                                         endpoint=False)
           for r in (r_edge, r_edge * (1 - 1e-6), r_edge * (1 + 1e-6), 0.5 * r_edge)]
    add(Case("spot_cutoff_edge", "spot",
             [spot((0.0, 0.0, 1.5), (0.0, 0.0, -1.0), 30.0, 4.0, diffuse=(1.0, 0.9, 0.8),
                   ambient=0.2)],
             ref.material(**SHINY, shininess=10.0), _scene(), np.array(rim),
             np.tile(up, (len(rim), 1)), note="points on the cone's edge and 1e-6 either side"))
    plane90 = np.array([(x, y, zz) for x in (-1.0, 0.5) for y in (-0.5, 0.7)
                        for zz in (0.0, 1e-7, -1e-7, 0.1, -0.1, -1.0)])
    n90 = np.array([_unit((0.2 * x, 0.1, 1.0)) for x, _, _ in plane90])
    for cutoff, e in ((90.0, 0.0), (90.0, 2.0), (89.999, 0.0), (89.999, 3.0)):
        add(Case(f"spot_cutoff_{cutoff:g}_e{e:g}", "spot",
                 [spot((0.0, 0.0, 0.0), (0.0, 0.0, -1.0), cutoff, e, diffuse=(1.0, 0.9, 0.8),
                       ambient=0.2)],
                 ref.material(**SHINY, shininess=10.0), _scene(), plane90, n90,
                 note="points in the plane through the light ⟂ its axis, and ±1e-7"))
    add(Case("spot_cutoff_180", "spot",
             [spot((0.0, 0.0, 0.5), (0.0, 0.0, -1.0), 180.0, 5.0, diffuse=(1.0, 0.9, 0.8),
                   ambient=0.2)],
             ref.material(**SHINY, shininess=10.0), _scene(), *_sphere(20, 1.5),
             note="GL: spot = 1 whatever the exponent; Blender: a point light"))

    # -- normals and faces -------------------------------------------------------------------
    two_lights = [point((1.0, -1.0, 2.0), ambient=0.1, diffuse=(1.0, 0.8, 0.6)),
                  sun((-0.5, -0.5, 1.0), diffuse=(0.2, 0.3, 0.5), specular=0.5)]
    zero_points = np.array([(0.0, 0.0, 0.0), (0.5, 0.0, 0.0), (0.0, 0.5, 0.3)])
    add(Case("zero_normal", "normals", two_lights, ref.material(**SHINY, shininess=8.0),
             _scene(local_viewer=True), zero_points, np.zeros((3, 3)), smooth=True,
             degenerate=True, note="zero-length normals: emission + ambient only"))
    scales = np.array([1e-3, 0.5, 7.0, 1e4])[:, None]
    add(Case("non_unit_normals", "normals", two_lights, ref.material(**SHINY, shininess=8.0),
             _scene(local_viewer=True), np.repeat(zero_points, 4, axis=0),
             np.tile(_tilted(up, [0.4]), (4, 1)) * np.repeat(scales, 3, axis=0),
             backends=(NUMPY,), note="normals of length 1e-3 … 1e4"))
    add(Case("zero_area_faces", "normals", two_lights, ref.material(**SHINY, shininess=8.0),
             _scene(local_viewer=True), zero_points, np.tile(up, (3, 1)), degenerate=True,
             backends=(GEOMETRY_NODES,), note="collinear flat triangles"))
    egg_p, egg_n = _sphere(30)
    egg_lights = [point((2.0, -2.0, 1.5), ambient=0.1, specular=(1.0, 0.9, 0.8)),
                  spot((-2.0, -3.0, 3.0), (2.0, 3.0, -3.0), 25.0, 3.0, diffuse=(0.3, 0.5, 1.0))]
    for name, scale, rotation in (("scale_nonuniform", (1e-3, 1.0, 1e3), (30.0, 20.0, 45.0)),
                                  ("scale_mirrored", (-1.4, 0.7, 1.1), (-15.0, 35.0, 10.0)),
                                  ("scale_mirrored_all", (-1.0, -1.0, -1.0), (0.0, 0.0, 0.0)),
                                  ("scale_near_singular", (1.0, 1.0, 1e-20), (0.0, 0.0, 0.0))):
        add(Case(name, "scale", egg_lights, ref.material(**SHINY, shininess=30.0),
                 _scene(local_viewer=True), egg_p, egg_n, eye=(0.5, -6.0, 2.0), scale=scale,
                 rotation_deg=rotation, note=f"object scale {scale}"))

    # -- far from the origin: float32 positions --------------------------------------------
    far_p, far_n = _sphere(60)
    for offset in OFFSETS:
        o = tuple(OFFSET_DIRECTION * offset)
        add(Case(f"far_light_{offset:g}", "far", [point((0.75, -1.25, 1.5),
                                                        specular=(1.0, 0.9, 0.8))],
                 ref.material(**SHINY, shininess=32.0), _scene(), far_p, far_n, offset=o,
                 note="point light 1–2.5 from the points: P_light − P"))
        add(Case(f"far_view_{offset:g}", "far", [sun((0.5, -1.0, 1.0), specular=(1.0, 0.9, 0.8))],
                 ref.material(**SHINY, shininess=32.0), _scene(local_viewer=True), far_p,
                 far_n, eye=(1.5, -3.5, 2.25), offset=o,
                 note="local viewer 3–5 from the points: eye − P"))

    # -- colour range ------------------------------------------------------------------------
    hot = ref.material(emission=(0.3, 0.1, 0.0), ambient=0.5, diffuse=(1.5, 1.0, 0.5),
                       specular=1.0, shininess=8.0)
    hot_lights = [point((2.5, -3.0, 2.5), diffuse=2.0, specular=(2.0, 1.5, 1.0), ambient=0.5),
                  sun((-1.0, -0.5, 0.2), diffuse=(0.3, 0.6, 1.2), specular=0.5)]
    for clamp in (True, False):
        add(Case(f"overflow_{'clamp' if clamp else 'noclamp'}", "colour", hot_lights, hot,
                 _scene(clamp=clamp, global_ambient=(0.6, 0.3, 0.3)), *_sphere(30),
                 eye=(0.0, -6.0, 1.5)))
    big = 1e9
    add(Case("huge_light_colours", "colour",
             [point((2.5, -3.0, 2.5), ambient=big, diffuse=big, specular=big)],
             ref.material(**SHINY, shininess=8.0), _scene(clamp=False), *_sphere(30)))
    add(Case("tiny_light_colours", "colour",
             [point((2.5, -3.0, 2.5), ambient=1e-20, diffuse=1e-20, specular=1e-20)],
             ref.material(**SHINY, shininess=8.0), _scene(clamp=False, global_ambient=0.0),
             *_sphere(30)))
    add(Case("huge_coefficients", "colour",
             [point((2.5, -3.0, 2.5), constant=big, linear=big, quadratic=big, ambient=big,
                    diffuse=big, specular=big)],
             ref.material(**SHINY, shininess=8.0), _scene(clamp=False), *_sphere(30)))
    add(Case("tiny_coefficients", "colour",
             [point((2.5, -3.0, 2.5), constant=1e-9, linear=1e-9, quadratic=1e-9,
                    ambient=1e-9, diffuse=1e-9, specular=1e-9)],
             ref.material(**SHINY, shininess=8.0), _scene(clamp=False), *_sphere(30)))
    near = dict(ambient=(0.99995, 5e-5, 0.5), diffuse=(0.99993, 0.9999, 7e-5),
                specular=(0.99996, 2e-5, 0.25))
    add(Case("values_near_0_and_1", "colour",
             [point((2.5, -3.0, 2.5), constant=0.99995, linear=5e-5, **near),
              sun(_unit((0.0, 0.0125, 1.0)), **near)],
             ref.material(emission=(5e-5, 0.0, 0.0), ambient=(0.99995, 0.5, 5e-5),
                          diffuse=(0.99994, 0.9, 8e-5), specular=(0.99997, 0.3, 0.5),
                          shininess=8.0), _scene(clamp=False, global_ambient=(0.99995, 0.2, 5e-5)),
             *_sphere(30), note="GL values within 1e-4 of 0 and 1, a sun axis with z = 0.99992"))
    for clamp in (True, False):
        add(Case(f"overflow_to_inf_{'clamp' if clamp else 'noclamp'}", "colour",
                 [point((2.5, -3.0, 2.5), constant=1e-30, ambient=big, diffuse=(big, 0.0, big),
                        specular=big)],
                 ref.material(**SHINY, shininess=8.0), _scene(clamp=clamp), *_sphere(30),
                 note="att·colour = 1e39 > FLT_MAX"))
    return cases


def case_by_name(name: str) -> Case:
    return next(c for c in point_cases() if c.name == name)


def run_numpy_case(case: Case) -> Measured:
    setup = case.world_setup()
    points, normals = case.world_points()
    parts = []
    for back in case.sides:
        flags = np.full(len(points), back)
        got = run_numpy(setup, points, normals, flags)
        parts.append(measure(case.name, NUMPY, setup, points, normals, flags, got, case.jumps))
    return Measured.combine(parts, case.name, NUMPY)


# --- Blender: Geometry Nodes ------------------------------------------------------------------

_LIGHT_KEYS = {"ambient": "ambient", "diffuse": "diffuse", "specular": "specular",
               "constant": "constant_attenuation", "linear": "linear_attenuation",
               "quadratic": "quadratic_attenuation", "spot_exponent": "spot_exponent"}
_MATERIAL_KEYS = ("emission", "ambient", "diffuse", "specular", "shininess")


def _orient(obj, axis) -> None:
    """Point the object's +Z along ``axis``: exactly for ±Z (an identity or a half turn
    about X in quaternion form, whose matrix is exact), else by Blender's track quaternion."""
    from mathutils import Quaternion, Vector

    obj.rotation_mode = "QUATERNION"
    a = _unit(axis)
    if np.array_equal(a, [0.0, 0.0, 1.0]):
        obj.rotation_quaternion = Quaternion((1.0, 0.0, 0.0, 0.0))
    elif np.array_equal(a, [0.0, 0.0, -1.0]):
        obj.rotation_quaternion = Quaternion((0.0, 1.0, 0.0, 0.0))
    else:
        obj.rotation_quaternion = Vector(a).to_track_quat("Z", "Y")


def _blender_material(name: str, values: dict[str, Any]):
    import bpy

    material = bpy.data.materials.new(name)
    if bpy.app.version < (5, 0, 0):
        material.use_nodes = True
    for key in _MATERIAL_KEYS:
        value = values[key]
        setattr(material.gl_lighting, key, float(value) if key == "shininess"
                else tuple(float(c) for c in value))
    return material


def _blender_light(index: int, lt: dict[str, Any], location):
    """A CLASSIC light object with the GL values of ``lt`` (a cutoff-180 spot is a point)."""
    import bpy

    kind = "POINT" if lt["type"] == "SPOT" and not _has_cone(lt) else lt["type"]
    data = bpy.data.lights.new(f"L{index}", kind)
    obj = bpy.data.objects.new(f"L{index}", data)
    bpy.context.scene.collection.objects.link(obj)
    obj.location = location
    if kind != "POINT":
        _orient(obj, lt["axis"])
    if kind == "SPOT":
        data.spot_size = math.radians(2.0 * lt["spot_cutoff"])
    settings = data.gl_lighting
    settings.mode = "CLASSIC"
    for key, attribute in _LIGHT_KEYS.items():
        value = lt[key]
        setattr(settings, attribute, tuple(float(c) for c in value)
                if key in ("ambient", "diffuse", "specular") else float(value))
    if hasattr(data, "shadow_soft_size"):
        data.shadow_soft_size = 0.0
    if hasattr(obj, "visible_camera"):
        obj.visible_camera = False
    return obj


def _blender_camera(location, axis, ortho_scale: float | None = None, lens: float = 50.0):
    import bpy

    data = bpy.data.cameras.new("Camera")
    data.lens = lens
    if ortho_scale is not None:
        data.type, data.ortho_scale = "ORTHO", ortho_scale
    obj = bpy.data.objects.new("Camera", data)
    bpy.context.scene.collection.objects.link(obj)
    obj.location = location
    _orient(obj, axis)
    bpy.context.scene.camera = obj
    return obj


def _set_scene(values: dict[str, Any], shading: str) -> None:
    import bpy

    settings = bpy.context.scene.gl_lighting
    settings.global_ambient = tuple(float(c) for c in values["global_ambient"])
    settings.local_viewer = values["local_viewer"]
    settings.two_sided = values["two_sided"]
    settings.specular_model = values["specular_model"]
    settings.clamp = values["clamp"]
    settings.shading = shading


def _tangents(normal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """t1, t2 with t1 × t2 along the normal (exact for axis-aligned normals)."""
    length = np.linalg.norm(normal)
    if length == 0.0:
        return np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])
    u = normal / length
    helper = np.eye(3)[int(np.argmin(np.abs(u)))]
    t1 = np.cross(helper, u)
    t1 /= np.linalg.norm(t1)
    return t1, np.cross(u, t1)


def _case_mesh(case: Case):
    """One triangle per case point, its first corner at the point, its plane ⟂ the normal
    (so Blender's face normal is the case's normal); collinear triangles when degenerate."""
    import bpy

    verts, faces = [], []
    for p, n in zip(case.points, case.normals, strict=True):
        t1, t2 = _tangents(n)
        a = case.triangle
        second = p + 2.0 * a * t1 if case.degenerate else p + a * t2
        k = len(verts)
        verts += [tuple(p), tuple(p + a * t1), tuple(second)]
        faces.append((k, k + 1, k + 2))
    mesh = bpy.data.meshes.new(case.name)
    mesh.from_pydata(verts, [], faces)
    for polygon in mesh.polygons:
        polygon.use_smooth = case.smooth
    return mesh


def blender_setup(case_setup: Setup, light_objects, camera) -> Setup:
    """The reference inputs as Blender holds them: positions and axes from matrix_world."""
    lights = []
    for lt, obj in zip(case_setup.lights, light_objects, strict=True):
        m = obj.matrix_world
        lights.append(dict(lt, position=np.array(m.translation, dtype=np.float64),
                           axis=np.array(m.col[2][:3], dtype=np.float64)))
    m = camera.matrix_world
    return Setup(lights, case_setup.material, case_setup.scene,
                 np.array(m.translation, dtype=np.float64),
                 np.array(m.col[2][:3], dtype=np.float64))


def reset_blender() -> None:
    """An empty scene (the add-on stays enabled)."""
    import bpy

    bpy.ops.wm.read_homefile(use_empty=True)


def _float_attribute(mesh, name: str, prop: str, width: int) -> np.ndarray:
    data = mesh.attributes[name].data if prop == "color" else getattr(mesh, name)
    values = np.zeros(len(data) * width, dtype=np.float32)
    data.foreach_get(prop, values)
    return values.reshape(-1, width).astype(np.float64)


def corner_data(obj) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
    """World positions and (inverse-transpose, unnormalized) world normals of the evaluated
    mesh's corners, and its stored colour attributes by name."""
    import bpy

    mesh = obj.evaluated_get(bpy.context.evaluated_depsgraph_get()).data
    vertices = _float_attribute(mesh, "vertices", "co", 3)
    corner_vert = np.zeros(len(mesh.loops), dtype=np.int64)
    mesh.loops.foreach_get("vertex_index", corner_vert)
    normals = _float_attribute(mesh, "corner_normals", "vector", 3)
    m = np.array(obj.matrix_world, dtype=np.float64)
    points = vertices[corner_vert] @ m[:3, :3].T + m[:3, 3]
    world_normals = normals @ np.linalg.inv(m[:3, :3])
    colors = {name: _float_attribute(mesh, name, "color", 4)[:, :3]
              for name in (FRONT, BACK) if name in mesh.attributes}
    return points, world_normals, colors


def build_geometry_nodes_case(case: Case):
    """The case as a Blender scene in GOURAUD mode, applied: (object, lights, camera)."""
    import bpy

    setup = case.world_setup()
    _set_scene(case.scene, "GOURAUD")
    camera = _blender_camera(tuple(setup.eye), case.view_axis)
    lights = [_blender_light(i, lt, tuple(lt["position"])) for i, lt in enumerate(setup.lights)]
    mesh = _case_mesh(case)
    mesh.materials.append(_blender_material("Case", case.material))
    obj = bpy.data.objects.new(case.name, mesh)
    bpy.context.scene.collection.objects.link(obj)
    obj.location = case.offset
    obj.rotation_euler = [math.radians(a) for a in case.rotation_deg]
    obj.scale = case.scale
    result = bpy.ops.gl_lighting.apply()
    assert result == {"FINISHED"}, result
    bpy.context.view_layer.update()
    return obj, lights, camera


def run_geometry_nodes_case(case: Case) -> Measured:
    """Build, evaluate the modifier, compare every corner's stored colour (front, and back
    under two-sided lighting) with the reference at that corner."""
    obj, lights, camera = build_geometry_nodes_case(case)
    setup = blender_setup(case.world_setup(), lights, camera)
    points, normals, colors = corner_data(obj)
    parts = []
    for back in case.sides:
        got = colors[BACK if back else FRONT]
        flags = np.full(len(points), back)
        parts.append(measure(case.name, GEOMETRY_NODES, setup, points, normals, flags, got,
                             case.jumps))
    return Measured.combine(parts, case.name, GEOMETRY_NODES)


# --- Blender: Cycles renders ------------------------------------------------------------------


@dataclass
class Render:
    """A tiny exact Cycles render arranged so a hard case happens at covered pixels.

    ``build`` sets the scene up through ``scenes.GLScene`` and returns the case name of each
    part (in the order the parts were added); ``after`` may move things once a first render
    showed where the pixels land (and then the scene is rendered again)."""

    name: str
    build: Callable[[Any], list[str]]
    width: int = 48
    height: int = 36
    after: Callable[[Any, Any], None] | None = None
    check: Callable[[Any, Any], None] | None = None  # asserts the case happened
    jumps: bool = True
    min_pixels: int = 150
    single_part_front: bool = False  # every covered pixel: the one part, front-facing


def _pixels(s, render, single_part_front: bool):
    """Covered pixels: positions, front (outward-side) normals, back flags, part index."""
    covered = render.covered.reshape(-1)
    positions = render.position.reshape(-1, 3)[covered]
    normals = render.normal.reshape(-1, 3)[covered]
    if single_part_front:
        return positions, normals, np.zeros(len(positions), bool), np.zeros(len(positions), int)
    owner = np.full(len(positions), -1)
    back = np.zeros(len(positions), dtype=bool)
    for index, part in enumerate(s.parts):
        mask = part.contains(positions) & (owner < 0)
        owner[mask] = index
        agreement = np.sum(normals[mask] * part.outward(positions[mask]), axis=1)
        back[mask] = agreement < 0.0
        # The reference takes Cycles' Normal pass: it must be the surface's own normal (but
        # for a few pixels where a flattened sphere's facets turn fast).
        assert np.mean(np.abs(agreement) < 0.99) < 0.05, \
            f"{part.obj.name}: Normal pass off the surface"
    assert (owner >= 0).all(), f"{int((owner < 0).sum())} covered pixels belong to no part"
    front = np.where(back[:, None], -normals, normals)
    return positions, front, back, owner


def _camera_eye(s) -> tuple[np.ndarray, np.ndarray]:
    m = s.scene.camera.matrix_world
    return np.array(m.translation, dtype=np.float64), np.array(m.col[2][:3], dtype=np.float64)


def run_render(spec: Render) -> list[Measured]:
    """Render, compare every covered pixel of every part with the reference there."""
    from scenes import GLScene

    reset_blender()
    s = GLScene(spec.width, spec.height)
    names = spec.build(s)
    s.apply()
    render = s.render()
    if spec.after is not None:
        spec.after(s, render)
        bpy_update()
        render = s.render()
    assert int(render.covered.sum()) >= spec.min_pixels, \
        f"{spec.name}: only {int(render.covered.sum())} pixels covered"
    if spec.check is not None:
        spec.check(s, render)
    positions, normals, back, owner = _pixels(s, render, spec.single_part_front)
    colors = render.color.reshape(-1, 3)[render.covered.reshape(-1)]
    lights, materials, scene = s.reference_dicts()
    eye, view_axis = _camera_eye(s)
    results: dict[str, list[Measured]] = {}
    for index, part in enumerate(s.parts):
        mask = owner == index
        if not mask.any():
            continue
        setup = Setup(lights, materials[part.material], scene, eye, view_axis)
        results.setdefault(names[index], []).append(
            measure(names[index], CYCLES, setup, positions[mask], normals[mask], back[mask],
                    colors[mask], spec.jumps))
    return [Measured.combine(parts, name, CYCLES) for name, parts in results.items()]


def bpy_update() -> None:
    import bpy

    bpy.context.view_layer.update()


def _two_spheres(s, materials: Sequence[tuple[str, dict]], light) -> list[str]:
    names = []
    for k, (name, values) in enumerate(materials):
        material = s.material(name, **values)
        s.sphere(name, material, location=(-1.1 + 2.2 * k, 0.0, 0.0), segments=48, rings=24)
        names.append(name)
    light(s)
    return names


def _build_terminator(s) -> list[str]:
    s.camera((0.0, -6.0, 0.3), target=(0.0, 0.0, 0.0), lens=35.0)
    return _two_spheres(s, [("grazing_point_s0", dict(SHINY, shininess=0.0)),
                            ("grazing_point_s3", dict(SHINY, shininess=3.0))],
                        lambda s: s.light("POINT", (0.0, -0.5, 6.0), ambient=0.1,
                                          diffuse=(1.0, 0.9, 0.8)))


def _build_back_faces(two_sided: bool) -> Callable[[Any], list[str]]:
    def build(s) -> list[str]:
        s.camera((0.3, -2.5, 4.0), target=(0.2, 0.2, -0.3), lens=30.0)
        s.set_scene(two_sided=two_sided, local_viewer=True, global_ambient=0.1)
        name = "two_sided" if two_sided else "back_faces_one_sided"
        inside = s.material("Bowl", **dict(SHINY, shininess=16.0))
        card = s.material("Card", **dict(SHINY, shininess=0.0))
        s.sphere("Bowl", inside, bowl=True, segments=48, rings=24)
        s.plane("Card", card, location=(-1.2, 1.2, -0.5), size=0.6,
                rotation_deg=(180.0 - 20.0, 0.0, 15.0))
        s.light("POINT", (0.5, -0.8, 1.6), diffuse=(1.0, 0.9, 0.8))
        s.light("SUN", toward=(0.3, 0.4, -1.0), diffuse=(0.4, 0.5, 1.0), specular=0.5)
        return [name, name]
    return build


def _build_h_zero(s) -> list[str]:
    camera = s.camera((0.0, 0.0, 5.0), target=(0.0, 0.0, 0.0), lens=50.0)
    _orient(camera, (0.0, 0.0, 1.0))
    names = []
    for k, shininess in enumerate((0.0, 16.0)):
        name = f"h_zero_sun_s{shininess:g}"
        material = s.material(name, **dict(SHINY, shininess=shininess))
        s.plane(name, material, location=(-0.85 + 1.7 * k, 0.0, 0.0), size=0.8,
                rotation_deg=(180.0, 0.0, 0.0))
        names.append(name)
    sun_light = s.light("SUN", toward=(0.0, 0.0, 1.0), diffuse=0.5, specular=(1.0, 0.9, 0.8))
    _orient(sun_light.obj, (0.0, 0.0, -1.0))  # exactly −view axis
    return names


def _build_light_on_surface(clamp: bool) -> Callable[[Any], list[str]]:
    def build(s) -> list[str]:
        s.camera((0.2, -0.3, 3.0), target=(0.0, 0.0, 0.0), lens=50.0)
        s.set_scene(clamp=clamp, global_ambient=0.05)
        name = "d_to_zero_quadratic" + ("" if clamp else "_noclamp")
        material = s.material(name, ambient=0.2, diffuse=(0.8, 0.0, 0.8), specular=0.5,
                              shininess=10.0)
        s.plane(name, material, size=1.2)
        s.light("POINT", (0.0, 0.0, 0.0), constant=0.0, quadratic=1.0,
                ambient=(0.25, 0.0, 0.25), diffuse=(1.0, 0.5, 0.1), specular=1.0)
        return [name]
    return build


def _light_at_centre_pixel(s, render) -> None:
    """Move the light exactly onto the hit point of the covered pixel nearest the centre:
    that pixel is shaded at d = 0, its neighbours at d ≈ one pixel."""
    covered = render.covered
    rows, cols = np.nonzero(covered)
    h, w = covered.shape
    k = int(np.argmin((rows - h / 2) ** 2 + (cols - w / 2) ** 2))
    s.lights[0].obj.location = tuple(render.position[rows[k], cols[k]].astype(np.float32))


def _one_pixel_at_the_light(s, render) -> None:
    light = np.array(s.lights[0].obj.matrix_world.translation, dtype=np.float64)
    distance = np.linalg.norm(render.position[render.covered] - light, axis=1)
    assert np.sort(distance)[0] == 0.0 < np.sort(distance)[1], "no pixel at d = 0"


def _build_light_inside(camera_inside: bool) -> Callable[[Any], list[str]]:
    def build(s) -> list[str]:
        if camera_inside:
            s.camera((-0.3, 0.4, -0.2), target=(0.6, -0.3, 0.2), lens=14.0)
        else:
            s.camera((0.5, -4.0, 1.0), target=(0.0, 0.0, 0.0), lens=50.0)
        s.set_scene(two_sided=True, local_viewer=True)
        material = s.material("light_inside_sphere", **dict(SHINY, shininess=12.0))
        s.sphere("Shell", material, segments=48, rings=24)
        s.light("POINT", (0.3, -0.2, 0.1), constant=0.5, linear=0.5, ambient=0.2,
                diffuse=(0.5, 0.4, 0.3), specular=0.3)
        return ["light_inside_sphere"]
    return build


def _build_shininess(shininess: float) -> Callable[[Any], list[str]]:
    """A sphere seen close up around its highlight: the view covers ~3/sqrt(s) radians."""
    def build(s) -> list[str]:
        width = 0.8 if shininess <= 1.0 else 3.0 / math.sqrt(shininess)
        v_dir = _unit((-0.3, 0.2, 1.0))
        l_dir = _unit((0.6, 0.0, 1.0))
        top = _unit(l_dir + v_dir)  # where n = h on a unit sphere at the origin
        distance = 2.0
        eye = top + distance * v_dir  # looking along −v at the highlight
        camera = s.camera(tuple(eye), target=tuple(top), lens=18.0 * distance / width)
        _orient(camera, v_dir)  # non-local viewer: v is exactly this axis
        s.set_scene(global_ambient=0.0)
        name = f"shininess_{shininess:g}"
        material = s.material(name, ambient=0.1, diffuse=0.2, specular=(1.0, 0.9, 0.8),
                              shininess=shininess)
        s.sphere(name, material, segments=96, rings=48)
        s.light("SUN", toward=tuple(l_dir), diffuse=0.3, specular=(1.0, 1.0, 1.0))
        return [name]
    return build


def _build_spot(name: str, location, target, cutoff: float, exponent: float,
                camera=((0.3, -2.0, 3.5), (0.0, 0.0, 0.0))) -> Callable[[Any], list[str]]:
    def build(s) -> list[str]:
        s.camera(camera[0], target=camera[1], lens=35.0)
        material = s.material(name, **dict(SHINY, shininess=10.0))
        s.plane(name, material, size=1.6, cuts=4)
        kind = "POINT" if cutoff >= 180.0 else "SPOT"
        values = dict(diffuse=(1.0, 0.9, 0.8), ambient=0.2)
        if kind == "SPOT":
            record = s.light("SPOT", location, target=target, cutoff_deg=cutoff,
                             spot_exponent=exponent, **values)
            direction = np.asarray(target, dtype=float) - np.asarray(location, dtype=float)
            if np.count_nonzero(direction) == 1 and direction[2] != 0:
                _orient(record.obj, -np.sign(direction))  # exact ±Z
        else:
            s.light("POINT", location, **values)
        return [name]
    return build


def _build_scaled(name: str, scale, rotation) -> Callable[[Any], list[str]]:
    def build(s) -> list[str]:
        s.camera((0.5, -6.0, 2.0), target=(0.0, 0.0, 0.0), lens=45.0)
        s.set_scene(local_viewer=True)
        material = s.material(name, **dict(SHINY, shininess=30.0))
        s.sphere(name, material, scale=scale, rotation_deg=rotation, segments=48, rings=24)
        s.light("POINT", (2.0, -2.0, 1.5), ambient=0.1, specular=(1.0, 0.9, 0.8))
        s.light("SPOT", (-2.0, -3.0, 3.0), target=(0.0, 0.0, 0.0), cutoff_deg=25.0,
                spot_exponent=3.0, diffuse=(0.3, 0.5, 1.0))
        return [name]
    return build


def _build_colour(name: str, material: dict, scene: dict, lights: list[dict]
                  ) -> Callable[[Any], list[str]]:
    def build(s) -> list[str]:
        s.camera((0.0, -6.0, 1.5), target=(0.0, 0.0, 0.0), lens=55.0)
        s.set_scene(**scene)
        s.sphere(name, s.material(name, **material), segments=48, rings=24)
        for lt in lights:
            kind = lt.pop("kind")
            if kind == "SUN":
                s.light("SUN", toward=lt.pop("toward"), **lt)
            else:
                s.light(kind, lt.pop("location"), **lt)
        return [name]
    return build


def renders() -> list[Render]:
    """Every Cycles render of the suite (each ≤ 64×48 pixels)."""
    hot = dict(emission=(0.3, 0.1, 0.0), ambient=0.5, diffuse=(1.5, 1.0, 0.5), specular=1.0,
               shininess=8.0)
    hot_lights = [dict(kind="POINT", location=(2.5, -3.0, 2.5), diffuse=2.0,
                       specular=(2.0, 1.5, 1.0), ambient=0.5),
                  dict(kind="SUN", toward=(-1.0, -0.5, 0.2), diffuse=(0.3, 0.6, 1.2),
                       specular=0.5)]
    big = 1e9
    shiny = dict(SHINY, shininess=8.0)
    out = [
        Render("grazing_point", _build_terminator, 64, 32),
        Render("back_faces_one_sided", _build_back_faces(False)),
        Render("two_sided", _build_back_faces(True)),
        Render("h_zero_sun", _build_h_zero, jumps=False),
        Render("d_to_zero_quadratic", _build_light_on_surface(True), after=_light_at_centre_pixel,
               check=_one_pixel_at_the_light, single_part_front=True),
        Render("d_to_zero_quadratic_noclamp", _build_light_on_surface(False),
               after=_light_at_centre_pixel, check=_one_pixel_at_the_light,
               single_part_front=True),
        Render("light_inside_sphere_outside", _build_light_inside(False)),
        Render("light_inside_sphere_inside", _build_light_inside(True)),
    ]
    out += [Render(f"shininess_{s:g}", _build_shininess(s), single_part_front=True)
            for s in SHININESS_SWEEP]
    floor_spot = dict(location=(0.1, 0.0, 1.5), target=(0.1, 0.0, 0.0))
    out += [
        Render("spot_exponent_0", _build_spot("spot_exponent_0", cutoff=60.0, exponent=0.0,
                                              **floor_spot)),
        Render("spot_exponent_128", _build_spot("spot_exponent_128", cutoff=60.0,
                                                exponent=128.0, **floor_spot)),
        Render("spot_cutoff_edge", _build_spot("spot_cutoff_edge", (0.0, 0.0, 1.5),
                                               (0.0, 0.0, 0.0), 30.0, 4.0)),
        # The cone's boundary plane x = 0 crosses the floor along a line.
        Render("spot_cutoff_90_e0", _build_spot("spot_cutoff_90_e0", (0.0, 0.0, 0.5),
                                                (1.0, 0.0, 0.5), 90.0, 0.0)),
        # The spot lies in the floor, pointing down: every floor pixel has c = 0, just
        # inside a 90° cone and just outside an 89.999° one.
        Render("spot_cutoff_89.999_e0", _build_spot("spot_cutoff_89.999_e0", (0.0, 0.0, 0.0),
                                                    (0.0, 0.0, -1.0), 89.999, 0.0)),
        Render("spot_cutoff_180", _build_spot("spot_cutoff_180", (0.0, 0.0, 0.5), None, 180.0,
                                              0.0)),
        Render("scale_nonuniform", _build_scaled("scale_nonuniform", (1.0, 1.3, 0.01),
                                                 (50.0, 10.0, 20.0))),
        Render("scale_mirrored", _build_scaled("scale_mirrored", (-1.4, 0.7, 1.1),
                                               (-15.0, 35.0, 10.0))),
        Render("overflow_clamp", _build_colour("overflow_clamp", hot,
                                               dict(clamp=True, global_ambient=(0.6, 0.3, 0.3)),
                                               [dict(lt) for lt in hot_lights])),
        Render("overflow_noclamp", _build_colour("overflow_noclamp", hot,
                                                 dict(clamp=False,
                                                      global_ambient=(0.6, 0.3, 0.3)),
                                                 [dict(lt) for lt in hot_lights])),
        Render("huge_light_colours", _build_colour(
            "huge_light_colours", shiny, dict(clamp=False),
            [dict(kind="POINT", location=(2.5, -3.0, 2.5), ambient=big, diffuse=big,
                  specular=big)])),
        Render("tiny_coefficients", _build_colour(
            "tiny_coefficients", shiny, dict(clamp=False),
            [dict(kind="POINT", location=(2.5, -3.0, 2.5), constant=1e-9, linear=1e-9,
                  quadratic=1e-9, ambient=1e-9, diffuse=1e-9, specular=1e-9)])),
        Render("values_near_0_and_1", _build_colour(
            "values_near_0_and_1", dict(emission=(5e-5, 0.0, 0.0), ambient=(0.99995, 0.5, 5e-5),
                                        diffuse=(0.99994, 0.9, 8e-5),
                                        specular=(0.99997, 0.3, 0.5), shininess=8.0),
            dict(clamp=False, global_ambient=(0.99995, 0.2, 5e-5)),
            [dict(kind="POINT", location=(2.5, -3.0, 2.5), constant=0.99995, linear=5e-5,
                  ambient=(0.99995, 5e-5, 0.5), diffuse=(0.99993, 0.9999, 7e-5),
                  specular=(0.99996, 2e-5, 0.25)),
             dict(kind="SUN", toward=(0.0, 0.0125, 1.0), ambient=(0.99995, 5e-5, 0.5),
                  diffuse=(0.99993, 0.9999, 7e-5), specular=(0.99996, 2e-5, 0.25))])),
        Render("overflow_to_inf_clamp", _build_colour(
            "overflow_to_inf_clamp", shiny, dict(clamp=True),
            [dict(kind="POINT", location=(2.5, -3.0, 2.5), constant=1e-30, ambient=big,
                  diffuse=(big, 0.0, big), specular=big)])),
        Render("overflow_to_inf_noclamp", _build_colour(
            "overflow_to_inf_noclamp", shiny, dict(clamp=False),
            [dict(kind="POINT", location=(2.5, -3.0, 2.5), constant=1e-30, ambient=big,
                  diffuse=(big, 0.0, big), specular=big)])),
    ]
    return out


def render_by_name(name: str) -> Render:
    return next(r for r in renders() if r.name == name)


# --- Cycles far from the origin: the same arrangement translated --------------------------------

FAR_EYE = (1.5, -3.5, 2.25)  # multiples of 2⁻⁷: exact at every offset up to 1.3e5
FAR_LIGHT = (0.75, -1.25, 1.5)


def _build_far(s, offset: np.ndarray, view: bool) -> None:
    o = np.asarray(offset, dtype=np.float64)
    if view:  # orthographic local viewer: v = normalize(eye − P) in the shader
        s.camera(tuple(o + FAR_EYE), target=tuple(o), ortho_scale=2.6)
        s.set_scene(local_viewer=True)
    else:  # perspective local viewer (Incoming, exact): only P_light − P is at stake
        s.camera(tuple(o + FAR_EYE), target=tuple(o), lens=45.0)
        s.set_scene(local_viewer=True)
    name = ("far_view" if view else "far_light")
    material = s.material(name, **dict(SHINY, shininess=32.0))
    s.sphere(name, material, location=tuple(o), segments=48, rings=24)
    if view:
        s.light("SUN", toward=(0.5, -1.0, 1.0), specular=(1.0, 0.9, 0.8))
    else:
        s.light("POINT", tuple(o + FAR_LIGHT), specular=(1.0, 0.9, 0.8))


CYCLES_HIT_FACTOR = 64.0  # Cycles' float32 hit point: several ULPs of |P| off the exact one


def run_far_renders(view: bool, offsets: Sequence[float] = OFFSETS, width: int = 48,
                    height: int = 36) -> tuple[list[Measured], list[Measured | None],
                                               list[float]]:
    """Render the arrangement at each offset. Returns, per offset:

    - total: GL's answer is translation invariant, so a pixel's reference is the one at the
      offset-0 render's hit point (exact there), translated: this includes the error of
      Cycles' own float32 hit point far from the origin (bound factor CYCLES_HIT_FACTOR);
    - shading (orthographic view only, where the shader forms v = eye − P as the reference
      does): the reference at the hit point Cycles reports, i.e. the error of the shader's
      own arithmetic given that P;
    - the hit points' distance from the exact ones, in float32 ULPs of |P|."""
    from scenes import GLScene

    base = None
    total, shading, hit = [], [], []
    for offset in offsets:
        o = OFFSET_DIRECTION * offset
        reset_blender()
        s = GLScene(width, height)
        _build_far(s, o, view)
        s.apply()
        render = s.render()
        if base is None:
            assert render.covered.sum() > 300
            base = render
        both = (render.covered & base.covered).reshape(-1)
        colors = render.color.reshape(-1, 3)[both]
        lights, materials, scene = s.reference_dicts()
        eye, view_axis = _camera_eye(s)
        setup = Setup(lights, next(iter(materials.values())), scene, eye, view_axis)
        name = f"far_{'view' if view else 'light'}_{offset:g}"
        front = np.zeros(int(both.sum()), bool)
        exact = base.position.reshape(-1, 3)[both] + o
        got_p = render.position.reshape(-1, 3)[both]
        total.append(measure(name, CYCLES, setup, exact, base.normal.reshape(-1, 3)[both],
                             front, colors, kappa_factor=CYCLES_HIT_FACTOR))
        shading.append(measure(name, CYCLES, setup, got_p, render.normal.reshape(-1, 3)[both],
                               front, colors) if view else None)
        ulp = np.spacing(np.abs(exact).max(axis=1).astype(np.float32)).astype(np.float64)
        hit.append(float((np.linalg.norm(got_p - exact, axis=1) / ulp).max()))
    return total, shading, hit


# --- the Gouraud seam ------------------------------------------------------------------------


@dataclass
class Seam:
    corner_spread: float  # max over shared vertices of the spread of its corners' colours
    corner_error: float  # max |corner colour − reference| over all corners
    interpolation_error: float  # max |pixel − barycentric interpolation of its corners|
    vertex_excess: float  # max over pixels near a vertex of |c − c_v| − |∇c|·distance
    faces_near_centre: int  # faces with covered pixels within 0.15 of the shared vertex
    pixels: int

    @property
    def measured(self) -> Measured:
        worst = max(self.corner_spread, self.interpolation_error, self.vertex_excess)
        return Measured("gouraud_seam", CYCLES, self.pixels, 0, 0, worst,
                        0.0, worst / TOLERANCE,
                        f"corner spread {self.corner_spread:.3g}, interpolation "
                        f"{self.interpolation_error:.3g}, excess {self.vertex_excess:.3g}")


def run_seam(width: int = 64, height: int = 48) -> Seam:
    """A smooth fan of triangles of very different sizes and slopes around one vertex, in
    GOURAUD mode: every corner at a shared vertex has the same colour, each rendered pixel is
    the barycentric interpolation of its triangle's corners, and pixels on every side of the
    shared vertex converge to its colour: |c − c_v| ≤ |∇c_T|·|P − v| on triangle T."""
    import tempfile
    from pathlib import Path

    import bpy
    import exact_render

    reset_blender()
    scene = bpy.context.scene
    camera = _blender_camera((0.15, -0.2, 3.0), (0.0, 0.0, 1.0), lens=30.0)
    angles = np.radians([0.0, 35.0, 50.0, 130.0, 200.0, 290.0])
    radii = [1.2, 0.5, 1.0, 0.3, 1.1, 0.8]
    heights = [0.0, 0.4, -0.2, 0.1, 0.5, -0.3]
    rim = [(r * math.cos(a), r * math.sin(a), z) for a, r, z in zip(angles, radii, heights,
                                                                    strict=True)]
    verts = [(0.0, 0.0, 0.3), *rim]
    faces = [(0, 1 + k, 1 + (k + 1) % len(rim)) for k in range(len(rim))]
    mesh = bpy.data.meshes.new("Fan")
    mesh.from_pydata(verts, [], faces)
    for polygon in mesh.polygons:
        polygon.use_smooth = True
    material = ref.material(**SHINY, shininess=12.0)
    mesh.materials.append(_blender_material("Fan", material))
    obj = bpy.data.objects.new("Fan", mesh)
    scene.collection.objects.link(obj)
    lt = point((0.6, -0.4, 1.2), ambient=0.1, diffuse=(1.0, 0.8, 0.6), quadratic=0.3)
    light_obj = _blender_light(0, lt, tuple(lt["position"]))
    values = ref.scene(local_viewer=True)
    _set_scene(values, "GOURAUD")
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    bpy.context.view_layer.update()

    points, normals, colors = corner_data(obj)
    corner_vert = np.zeros(len(obj.data.loops), dtype=np.int64)
    obj.data.loops.foreach_get("vertex_index", corner_vert)
    setup = blender_setup(Setup([lt], material, values, np.zeros(3), np.zeros(3)),
                          [light_obj], camera)
    color = colors[FRONT]
    expected = reference(setup, points, normals, np.zeros(len(points), bool))
    spread = max(float(np.ptp(color[corner_vert == v], axis=0).max())
                 for v in np.unique(corner_vert))
    first = np.unique(corner_vert, return_index=True)[1]
    vertex_pos, vertex_color = points[first], color[first]

    exact_render.set_up_exact_cycles(scene, width, height)
    image = exact_render.render(scene, Path(tempfile.mkdtemp()) / "seam.exr")
    hits = image.position[image.covered]
    pixel = image.color[image.covered]
    interpolation = np.full(len(hits), np.inf)
    excess = np.full(len(hits), -np.inf)
    face_of = np.full(len(hits), -1)
    for f, (a, b, c) in enumerate(faces):
        p0, e1, e2 = vertex_pos[a], vertex_pos[b] - vertex_pos[a], vertex_pos[c] - vertex_pos[a]
        gram = np.array([[e1 @ e1, e1 @ e2], [e1 @ e2, e2 @ e2]])
        q = hits - p0
        l1, l2 = np.linalg.solve(gram, np.stack([q @ e1, q @ e2]))
        off_plane = np.abs(q @ _unit(np.cross(e1, e2)))
        inside = (l1 >= -1e-6) & (l2 >= -1e-6) & (l1 + l2 <= 1 + 1e-6) & (off_plane < 1e-4)
        inside &= face_of < 0
        face_of[inside] = f
        weights = np.stack([1 - l1 - l2, l1, l2], axis=1)[inside]
        interp = weights @ vertex_color[[a, b, c]]
        interpolation[inside] = np.abs(pixel[inside] - interp).max(axis=1)
        # The colour's gradient on this triangle (in its plane), per channel.
        coefficients = np.linalg.solve(gram, np.stack([vertex_color[b] - vertex_color[a],
                                                       vertex_color[c] - vertex_color[a]]))
        gradient = np.linalg.norm(np.outer(coefficients[0], e1) + np.outer(coefficients[1], e2),
                                  axis=1)
        for v in (a, b, c):
            distance = np.linalg.norm(hits[inside] - vertex_pos[v], axis=1)
            gap = np.abs(pixel[inside] - vertex_color[v]) - gradient[None] * distance[:, None]
            close = distance < 0.15
            excess[np.flatnonzero(inside)[close]] = np.maximum(
                excess[np.flatnonzero(inside)[close]], gap[close].max(axis=1))
    assert (face_of >= 0).all(), f"{int((face_of < 0).sum())} pixels on no triangle"
    near_centre = np.linalg.norm(hits - vertex_pos[0], axis=1) < 0.15
    return Seam(spread, float(np.abs(color - expected).max()), float(interpolation.max()),
                float(max(excess.max(), 0.0)), len(np.unique(face_of[near_centre])), len(hits))
