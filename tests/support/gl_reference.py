"""Independent float64 reference of the OpenGL fixed-function lighting equation.

Written directly from the OpenGL ES 1.1 specification, section 2.12.1 "Lighting" (identical in
substance to OpenGL 1.5 section 2.14.1). It is the oracle the project's render tests compare
against, so it deliberately imports nothing from the project and uses only numpy.

The spec's equation (for the single ES 1.1 material and light source i), with u (.) v meaning
the clamped dot product max(u . v, 0):

    c = e_cm + a_cm * a_cs
        + sum_i att_i * spot_i * [ a_cm * a_cli
                                   + (n (.) VP_pli) * d_cm * d_cli
                                   + f_i * (n (.) h_i)^s_rm * s_cm * s_cli ]

    f_i = 1 if n (.) VP_pli != 0, else 0      (i.e. 1 exactly where n . l > 0)

The spec evaluates this in eye space. Every quantity here is a dot product, a length or a
normalization, all invariant under the rigid eye transform, so evaluating in world space with
the eye at `eye` and the eye-space +Z axis mapped to `view_axis` gives the same colour.
"""

from __future__ import annotations

import copy
from typing import Any

import numpy as np

LIGHT_TYPES = ("POINT", "SPOT", "SUN")
SPECULAR_MODELS = ("BLINN", "PHONG")

_VECTOR_KEYS = frozenset({"ambient", "diffuse", "specular", "emission", "global_ambient",
                          "position", "axis"})


def _vec3(value: Any) -> np.ndarray:
    """A float64 (3,) copy; scalars broadcast to grey so `material(diffuse=1.0)` works."""
    return np.broadcast_to(np.asarray(value, dtype=np.float64), (3,)).copy()


# GL initial lighting state (ES 1.1 2.12.2 / GL 1.5 2.14.2). The light colours are the
# GL_LIGHT0 values (diffuse and specular 1); the spec gives other lights 0, but a test light is
# almost always meant to shine. The default light sits at the origin with its +Z axis up, so a
# SPOT points down -Z (GL's default spot direction (0, 0, -1)) and a SUN shines down -Z.
GL_DEFAULTS: dict[str, dict[str, Any]] = {
    "material": {
        "ambient": _vec3(0.2),
        "diffuse": _vec3(0.8),
        "specular": _vec3(0.0),
        "emission": _vec3(0.0),
        "shininess": 0.0,
    },
    "scene": {
        "global_ambient": _vec3(0.2),
        "local_viewer": False,
        "two_sided": False,
        "specular_model": "BLINN",
        "clamp": True,
    },
    "light": {
        "type": "POINT",
        "position": _vec3(0.0),
        "axis": np.array([0.0, 0.0, 1.0]),
        "ambient": _vec3(0.0),
        "diffuse": _vec3(1.0),
        "specular": _vec3(1.0),
        "constant": 1.0,
        "linear": 0.0,
        "quadratic": 0.0,
        "spot_cutoff": 180.0,
        "spot_exponent": 0.0,
    },
}


def _filled(kind: str, overrides: dict[str, Any]) -> dict[str, Any]:
    """Defaults for `kind` with `overrides` applied; unknown keys are an error, not ignored."""
    result = copy.deepcopy(GL_DEFAULTS[kind])
    unknown = set(overrides) - set(result)
    if unknown:
        raise KeyError(f"unknown {kind} parameter(s): {sorted(unknown)}")
    for key, value in overrides.items():
        if key in _VECTOR_KEYS:
            result[key] = _vec3(value)
        elif isinstance(result[key], float):
            result[key] = float(value)
        else:
            result[key] = value
    return result


def light(type: str, **overrides: Any) -> dict[str, Any]:
    """A light dict of the given type ('POINT' | 'SPOT' | 'SUN') filled with GL defaults."""
    if type not in LIGHT_TYPES:
        raise ValueError(f"light type must be one of {LIGHT_TYPES}, got {type!r}")
    return _filled("light", {**overrides, "type": type})


def material(**overrides: Any) -> dict[str, Any]:
    """A material dict filled with GL defaults."""
    return _filled("material", overrides)


def scene(**overrides: Any) -> dict[str, Any]:
    """A scene (light model) dict filled with GL defaults."""
    return _filled("scene", overrides)


def normalize(x: np.ndarray) -> np.ndarray:
    """x / |x| along the last axis; a zero vector stays zero (finite choice, no warnings)."""
    x = np.asarray(x, dtype=np.float64)
    length = np.linalg.norm(x, axis=-1, keepdims=True)
    safe = np.where(length > 0.0, length, 1.0)
    return np.where(length > 0.0, x / safe, 0.0)


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise dot product of (N,3) (or broadcastable) arrays -> (N,)."""
    return np.sum(a * b, axis=-1)


def _pow(base: np.ndarray, exponent: float) -> np.ndarray:
    """base**exponent for base >= 0, with 0**0 = 1 made explicit rather than left to numpy.

    Callers always pass max(., 0), so a negative base never reaches pow.
    """
    if exponent == 0.0:
        return np.ones_like(base)
    return np.power(base, exponent)


def _attenuation(lt: dict[str, Any], dist: np.ndarray) -> np.ndarray:
    """att_i = 1 / (k0 + k1 d + k2 d^2) for positional lights; 1 for directional (spec: w = 0).

    Finite choice: a zero denominator (e.g. all k = 0 at d = 0) gives att = 0, matching
    Blender's Math DIVIDE-by-zero = 0 convention used by the node implementation.
    """
    if lt["type"] == "SUN":
        return np.ones_like(dist)
    denom = lt["constant"] + lt["linear"] * dist + lt["quadratic"] * dist * dist
    safe = np.where(denom != 0.0, denom, 1.0)
    return np.where(denom != 0.0, 1.0 / safe, 0.0)


def _spot(lt: dict[str, Any], to_light: np.ndarray) -> np.ndarray:
    """spot_i from the spec: 1 if c_rl = 180, else (P_pl V . s_dl)^s_rl inside the cone, 0 outside.

    s_dl = -normalize(axis), so P_pl V . s_dl = (-l) . s_dl = l . normalize(axis) = c.
    The cone test is c >= cos(c_rl) (inclusive, as the spec writes it). The spec compares the
    clamped product max(c, 0); that differs from comparing c only for c_rl exactly 90 with
    exponent 0, where it would light the whole half-space behind the light. We compare the
    unclamped c (the geometric cone) and clamp only the pow base.
    """
    if lt["type"] != "SPOT" or lt["spot_cutoff"] == 180.0:
        return np.ones(to_light.shape[0])
    cutoff = lt["spot_cutoff"]
    if not 0.0 <= cutoff <= 90.0:
        raise ValueError(f"spot_cutoff must be in [0, 90] or 180, got {cutoff}")
    # cos(radians(90)) is 6e-17, not 0: snap so the 90-degree cone boundary is the exact plane.
    cos_cutoff = 0.0 if cutoff == 90.0 else np.cos(np.radians(cutoff))
    c = _dot(to_light, normalize(lt["axis"]))
    return np.where(c >= cos_cutoff, _pow(np.maximum(c, 0.0), lt["spot_exponent"]), 0.0)


def _light_vector(lt: dict[str, Any], positions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit vector l from each point toward the light, and the distance d.

    SUN (directional, w = 0): l = normalize(axis) everywhere, d unused (reported as 0).
    Finite choice: a point exactly at a positional light has d = 0 and l = 0, so n . l = 0
    (no diffuse, f_i = 0) while the ambient term still gets att from k0.
    """
    if lt["type"] == "SUN":
        l_dir = np.broadcast_to(normalize(lt["axis"]), positions.shape)
        return l_dir, np.zeros(positions.shape[0])
    vp = _vec3(lt["position"]) - positions
    return normalize(vp), np.linalg.norm(vp, axis=-1)


def _as_points(name: str, value: Any) -> np.ndarray:
    arr = np.asarray(value, dtype=np.float64)
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ValueError(f"{name} must have shape (N, 3), got {arr.shape}")
    return arr


def shade(
    positions: np.ndarray,
    normals: np.ndarray,
    backfacing: np.ndarray,
    *,
    eye: np.ndarray,
    view_axis: np.ndarray,
    lights: list[dict[str, Any]],
    material: dict[str, Any],
    scene: dict[str, Any],
) -> np.ndarray:
    """Lit RGB colour (N,3) float64 at each shading point, per the GL fixed-function equation."""
    pos = _as_points("positions", positions)
    # Finite choice: a zero normal stays zero, so it gets emission + ambient only.
    n = normalize(_as_points("normals", normals))
    back = np.asarray(backfacing, dtype=bool).reshape(-1)
    if back.shape[0] != pos.shape[0] or n.shape[0] != pos.shape[0]:
        raise ValueError("positions, normals and backfacing must have the same length N")
    model = scene["specular_model"]
    if model not in SPECULAR_MODELS:
        raise ValueError(f"specular_model must be one of {SPECULAR_MODELS}, got {model!r}")

    # ES 1.1 2.12.1: with two-sided lighting a back-facing polygon is lit with n replaced by -n.
    # One-sided (the default), the back faces use the front normal unchanged.
    if scene["two_sided"]:
        n = np.where(back[:, None], -n, n)

    # Spec: VP_e (point to eye) with a local viewer, else the eye-space +Z (0, 0, 1).
    if scene["local_viewer"]:
        v = normalize(_vec3(eye) - pos)
    else:
        v = np.broadcast_to(normalize(_vec3(view_axis)), pos.shape)

    a_m, d_m = _vec3(material["ambient"]), _vec3(material["diffuse"])
    s_m, e_m = _vec3(material["specular"]), _vec3(material["emission"])
    shininess = float(material["shininess"])

    color = np.broadcast_to(e_m + a_m * _vec3(scene["global_ambient"]), pos.shape).copy()
    for lt in lights:
        if lt["type"] not in LIGHT_TYPES:
            raise ValueError(f"light type must be one of {LIGHT_TYPES}, got {lt['type']!r}")
        l_dir, dist = _light_vector(lt, pos)
        n_dot_l = _dot(n, l_dir)
        # f_i = 1 where n (.) VP_pl != 0, i.e. n . l > 0: no highlight on the unlit side.
        f = n_dot_l > 0.0
        if model == "BLINN":
            # h = VP_pl + VP_e (or + (0,0,1)); only its direction matters. Finite choice: if
            # l = -v then h = 0 and normalize(0) = 0, so s = 0 (this can happen with f = 1 when
            # a one-sided surface is seen from behind).
            s = _dot(n, normalize(l_dir + v))
        else:
            # Classic Phong (not what GL computes; offered as a project option).
            r = 2.0 * n_dot_l[:, None] * n - l_dir
            s = _dot(r, v)
        spec_factor = np.where(f, _pow(np.maximum(s, 0.0), shininess), 0.0)
        scale = _attenuation(lt, dist) * _spot(lt, l_dir)
        term = (
            a_m * _vec3(lt["ambient"])
            + np.maximum(n_dot_l, 0.0)[:, None] * (d_m * _vec3(lt["diffuse"]))
            + spec_factor[:, None] * (s_m * _vec3(lt["specular"]))
        )
        color += scale[:, None] * term

    # GL 1.5 2.14.6: the lit colour is clamped to [0, 1]. `clamp=False` keeps HDR values.
    if scene["clamp"]:
        color = np.clip(color, 0.0, 1.0)
    return color
