"""The whole lighting equation for one material in one scene, as an expression graph.

The structural description (which light types exist, which terms are non-zero) decides what
is built; the values themselves stay live inputs, so editing or animating a colour updates
the shading without a rebuild. A term whose inputs are known to be zero is never built:
"model only what a scene needs" (OpenGL ES 1.1 §2.12.1 "Lighting" for every term).

Input names (what a backend binds): ``position``, ``normal``, ``view`` (the unit vector to
the eye) per shading point; ``global_ambient``; ``m_emission``, ``m_ambient``,
``m_diffuse``, ``m_specular``, ``m_shininess`` for the material; ``L<i>_<field>`` for light
i, fields as in :data:`LIGHT_FIELDS`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

from . import terms
from .expr import (
    FLOAT,
    VECTOR,
    Expr,
    Kind,
    clamp01,
    const,
    div,
    dot,
    greater_than,
    input_,
    labelled,
    length,
    less_than,
    max_,
    min_,
    normalize,
    pow_,
)

LightType = Literal["POINT", "SPOT", "SUN"]

# Fields a light provides (its source node group has one output per field it needs).
LIGHT_FIELDS: dict[str, Kind] = {
    "position": VECTOR,  # world position (point, spot)
    "axis": VECTOR,  # unit world +Z axis: toward a sun; opposite of a spot's direction
    "ambient": VECTOR,
    "diffuse": VECTOR,
    "specular": VECTOR,
    "constant_attenuation": FLOAT,
    "linear_attenuation": FLOAT,
    "quadratic_attenuation": FLOAT,
    "cos_cutoff": FLOAT,
    "spot_exponent": FLOAT,
}

MATERIAL_FIELDS: dict[str, Kind] = {
    "emission": VECTOR,
    "ambient": VECTOR,
    "diffuse": VECTOR,
    "specular": VECTOR,
    "shininess": FLOAT,
}


@dataclass(frozen=True)
class LightFeatures:
    """What one light needs built. A flag is False only where the value is known to be
    neutral (zero colour, unit attenuation, no cone, exponent 0) and is not animated."""

    type: LightType
    ambient: bool = False
    diffuse: bool = True
    specular: bool = True
    # Which of k_c, k_l, k_q enter the denominator; None: attenuation is exactly 1
    # (directional lights, or (1, 0, 0)).
    attenuation: tuple[bool, bool, bool] | None = None
    cone: bool = False  # spot cutoff below 180 degrees
    spot_exponent: bool = False

    def fields(self) -> list[str]:
        """The light fields this light's terms read (its source group's outputs)."""
        out = ["axis"] if self.type == "SUN" or self.cone else []
        if self.type != "SUN":
            out.append("position")
        out += [c for c, on in (("ambient", self.ambient), ("diffuse", self.diffuse),
                                ("specular", self.specular)) if on]
        if self.attenuation is not None:
            names = ("constant_attenuation", "linear_attenuation", "quadratic_attenuation")
            out += [n for n, on in zip(names, self.attenuation, strict=True) if on]
        if self.cone:
            out.append("cos_cutoff")
            if self.spot_exponent:
                out.append("spot_exponent")
        return out


@dataclass(frozen=True)
class MaterialFeatures:
    emission: bool = False
    ambient: bool = True
    diffuse: bool = True
    specular: bool = False
    shininess: bool = False  # False: shininess is exactly 0, the factor is f_i


@dataclass(frozen=True)
class SceneFeatures:
    lights: tuple[LightFeatures, ...] = ()
    global_ambient: bool = True
    local_viewer: bool = False
    two_sided: bool = False
    specular_model: Literal["BLINN", "PHONG"] = "BLINN"
    clamp: bool = True


@dataclass
class Surface:
    """Per-shading-point inputs of the equation, as the backend provides them."""

    position: Expr = field(default_factory=lambda: input_("position", VECTOR))
    normal: Expr = field(default_factory=lambda: input_("normal", VECTOR))
    view: Expr = field(default_factory=lambda: input_("view", VECTOR))
    # Form l as VP·(1/|VP|) instead of NORMALIZE(VP): Geometry Nodes' NORMALIZE gives 0 for
    # |VP|² ≤ 1e-35, which loses the light within 3e-18 of it (the shader's does not).
    divide_by_length: bool = False


def light_input(index: int, name: str) -> Expr:
    return input_(f"L{index}_{name}", LIGHT_FIELDS[name])


def material_input(name: str, prefix: str = "m") -> Expr:
    return input_(f"{prefix}_{name}", MATERIAL_FIELDS[name])


TERMS = ("ambient", "diffuse", "specular")  # the three terms of the bracket, in order


@dataclass(frozen=True)
class LightParts:
    """The factors of light i's term (§2.12.1): the three reflected colours before
    att_i·spot_i scales them, and the quantities they are made of. A part the features rule
    out is the constant 0 (att and spot: 1), so sums of parts prune like the whole term."""

    n_dot_l: Expr  # n . l, unclamped
    cosine: Expr  # n ⊙ h (Blinn) or r ⊙ v (Phong)
    distance: Expr | None  # |VP| (local lights only)
    ambient: Expr  # a_cm * a_cli
    diffuse: Expr  # (n ⊙ l) d_cm * d_cli
    specular: Expr  # f_i (cosine)^s_rm s_cm * s_cli
    attenuation: Expr
    spot: Expr

    @property
    def factor(self) -> Expr:
        """att_i * spot_i."""
        return labelled(self.attenuation * self.spot, "att·spot")

    def terms(self) -> dict[str, Expr]:
        """The bracket's terms that are not 0, by name (in :data:`TERMS` order)."""
        return {name: getattr(self, name) for name in TERMS if not getattr(self, name).is_const}


def light_parts(index: int, light: LightFeatures, material: MaterialFeatures,
                scene: SceneFeatures, surface: Surface, prefix: str = "m") -> LightParts:
    """Every factor of light i's term (§2.12.1), as expressions of the model's inputs."""
    def get(name: str) -> Expr:
        return light_input(index, name)

    def mat(name: str) -> Expr:
        return material_input(name, prefix)

    n = surface.normal
    if light.type == "SUN":
        l, distance, d, d2 = get("axis"), None, None, None
    else:
        to_light = labelled(get("position") - surface.position, "VP")
        if surface.divide_by_length:
            l = labelled(to_light * (1.0 / length(to_light)), "l")
        else:
            l = labelled(normalize(to_light), "l")
        k = light.attenuation or (False, False, False)
        distance = length(to_light)
        d = labelled(distance, "d") if k[1] else None
        d2 = labelled(dot(to_light, to_light), "d²") if k[2] else None
    n_dot_l = labelled(dot(n, l), "n·l")
    if scene.specular_model == "BLINN":
        cosine = terms.blinn_cosine(n, l, surface.view)
    else:
        cosine = terms.phong_cosine(n, l, surface.view, n_dot_l)

    zero = const((0.0, 0.0, 0.0))
    ambient = diffuse = specular = zero
    if light.ambient and material.ambient:
        ambient = terms.ambient(mat("ambient"), get("ambient"))
    if light.diffuse and material.diffuse:
        diffuse = terms.diffuse(n_dot_l, mat("diffuse"), get("diffuse"))
    if light.specular and material.specular:
        shininess = mat("shininess") if material.shininess else 0.0
        specular = terms.specular(cosine, n_dot_l, mat("specular"), get("specular"),
                                  shininess)

    attenuation = spot = const(1.0)
    if light.attenuation is not None:
        k_c, k_l, k_q = (get(name) if on else 0.0 for name, on in zip(
            ("constant_attenuation", "linear_attenuation", "quadratic_attenuation"),
            light.attenuation, strict=True))
        attenuation = terms.attenuation(d, d2, k_c, k_l, k_q)
    if light.cone:
        exponent = get("spot_exponent") if light.spot_exponent else 0.0
        spot = terms.spot_cone(l, get("axis"), get("cos_cutoff"), exponent)
    return LightParts(n_dot_l, cosine, distance, ambient, diffuse, specular, attenuation, spot)


def light_term(index: int, light: LightFeatures, material: MaterialFeatures,
               scene: SceneFeatures, surface: Surface, prefix: str = "m") -> Expr:
    """att_i * spot_i * [ambient + diffuse + specular] of light i (§2.12.1)."""
    parts = light_parts(index, light, material, scene, surface, prefix)
    bracket = const((0.0, 0.0, 0.0))
    for term in parts.terms().values():
        bracket = bracket + term
    return labelled(bracket * parts.factor, f"light {index}")


# The sphere holding every point a per-vertex group lights (world space): its inputs.
BOUNDS_CENTER, BOUNDS_RADIUS = "bounds_center", "bounds_radius"
BOUNDS_FIELDS: dict[str, Kind] = {BOUNDS_CENTER: VECTOR, BOUNDS_RADIUS: FLOAT}
# How much wider than exact the cone test below is, in the radius (relative to the radius
# and the distance) and in the cosine: far more than its float32 rounding (about 1e-6), so
# it never skips a light that a point inside the sphere sees, and far less than any cone.
CONE_TEST_SLACK = 1e-4


def cone_reaches_sphere(index: int) -> Expr:
    """1 where light i's spot cone may reach a point of the bounds sphere, 0 where spot_i
    is 0 at every point of it, and so the whole term (§2.12.1: spot_i = 0 outside the
    cone), which a backend then need not evaluate there.

    From the light at distance d the sphere spans the half angle α = asin(r/d); it misses
    the cone of half angle θ when the angle φ between the light's axis and the direction to
    the sphere's centre exceeds θ + α: cos φ < cos(θ + α) = cos θ cos α − sin θ sin α, as
    θ ≤ 90° (a spot's cutoff) and α ≤ 90°. A light inside the sphere reaches it."""
    to_light = light_input(index, "position") - input_(BOUNDS_CENTER, VECTOR)
    d = labelled(length(to_light), "d")
    radius = labelled(input_(BOUNDS_RADIUS, FLOAT) * (1.0 + CONE_TEST_SLACK)
                      + d * CONE_TEST_SLACK + 1e-30, "r (widened)")
    sin_alpha = min_(div(radius, d), 1.0)
    cos_alpha = pow_(max_(1.0 - sin_alpha * sin_alpha, 0.0), 0.5)
    cos_theta = light_input(index, "cos_cutoff")
    sin_theta = pow_(max_(1.0 - cos_theta * cos_theta, 0.0), 0.5)
    limit = labelled(cos_theta * cos_alpha - sin_theta * sin_alpha - CONE_TEST_SLACK,
                     "cos(θ + α)")
    in_cone = greater_than(dot(to_light, light_input(index, "axis")), limit * d)
    return labelled(max_(in_cone, less_than(d, radius)), "cone reaches bounds")


def base_color(scene: SceneFeatures, material: MaterialFeatures, prefix: str = "m") -> Expr:
    """e_m + a_m * a_global: the part of the colour no light adds (§2.12.1)."""
    color = const((0.0, 0.0, 0.0))
    if material.emission:
        color = color + material_input("emission", prefix)
    if material.ambient and scene.global_ambient:
        color = color + labelled(
            material_input("ambient", prefix) * input_("global_ambient", VECTOR), "a_m·a_global")
    return color


def finished(scene: SceneFeatures, color: Expr) -> Expr:
    """The colour clamped to [0, 1] when the scene says so, as GL clamps every colour after
    lighting (§2.12, "Clamping or Masking")."""
    return labelled(clamp01(color), "clamp") if scene.clamp else color


def material_color(scene: SceneFeatures, material: MaterialFeatures,
                   surface: Surface | None = None, prefix: str = "m",
                   light_sum: Expr | None = None) -> Expr:
    """The lit colour of one material (§2.12.1). Material inputs are named
    ``<prefix>_<field>``, so several materials can share one graph. ``light_sum`` stands
    for Σ light_term of ``scene.lights`` where a backend sums the lights itself (numpy
    evaluates the lights of one kind at once)."""
    surface = surface or Surface()
    color = base_color(scene, material, prefix)
    if light_sum is not None:
        color = color + light_sum
    else:
        for i, light in enumerate(scene.lights):
            color = color + light_term(i, light, material, scene, surface, prefix)
    return finished(scene, color)
