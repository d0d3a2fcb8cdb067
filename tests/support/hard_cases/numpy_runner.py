"""The numpy backend run on a hard case."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .catalogue import Case
from .error_model import NUMPY, Measured, Setup, has_cone, measure

# --- the numpy backend ------------------------------------------------------------------------


def _model():
    from load_model import node_groups

    node_groups()
    from node_groups.equation import model, numpy_shading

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
    kind = "POINT" if lt["type"] == "SPOT" and not has_cone(lt) else lt["type"]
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
    """node_groups.equation.numpy_shading.shade on the points, as the add-on would configure it. The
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
        if has_cone(lt):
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


def run_numpy_case(case: Case) -> Measured:
    setup = case.world_setup()
    points, normals = case.world_points()
    parts = []
    for back in case.sides:
        flags = np.full(len(points), back)
        got = run_numpy(setup, points, normals, flags)
        parts.append(measure(case.name, NUMPY, setup, points, normals, flags, got, case.jumps))
    return Measured.combine(parts, case.name, NUMPY)


