"""GL values <-> physically based values, both ways: the one home of every conversion between
GL's colours and Blender's physical units (plain math, no bpy).

Materials (GL → physically based; ``materials_from_principled`` inverts it):

- GL diffuse d_cm → a Lambert (Diffuse BSDF, roughness 0) of albedo d_cm. With GL's light
  diffuse read as d_cl = E⊥/π (E⊥ the irradiance at normal incidence, the convention of
  'PHYSICAL' lights), ρ·E⊥·cosθ/π = d_cm·d_cl·cosθ: exact.
- GL specular s_cm and shininess s → a Beckmann Glossy BSDF. Slope m = sqrt(2/(s+2)), the
  Blinn-Phong exponent ↔ Beckmann roughness equivalence of Walter et al., "Microfacet Models
  for Refraction through Rough Surfaces", EGSR 2007, eq. 30 (α_p = 2/α_b² − 2). Blender's
  roughness r is sqrt(m) (Cycles squares it into the slope), so r = (2/(s+2))^(1/4).
- The lobe's colour F: that Beckmann D is the normalized Blinn-Phong distribution
  (s+2)/(2π)·(n·h)^s, and a microfacet lobe returns F·D·E⊥/(4 cosθ_o) (G ≈ 1), which is
  F·(s+2)/8·(n·h)^s·d_cl when viewed head-on: GL's s_cm·(n·h)^s·s_cl for F = 8·s_cm/(s+2).
  F is capped at s_cm (s < 6) so the lobe never reflects more light than arrives.
- GL emission e_cm → an Emission shader of colour e_cm, strength 1: exact.
- GL ambient has no counterpart: bounced light and the world play its part.

Lights, Blender's units → GL ('PHYSICAL' lights): a Cycles point or spot light of power P on a
Lambert surface of albedo ρ gives ρ·P·cosθ/(4π²·d²), a sun of strength S gives ρ·S·cosθ/π; so
GL diffuse (and specular) colour·P/(4π²) with attenuation (0, 0, 1), and colour·S/π, equal
Cycles' direct Lambert light. Blender 5.0 scales the power by 2^exposure.

Lights, GL → Blender's units ('CLASSIC' GL values, for the physically based render):

- Sun: colour × strength = π·d_cl (exact for diffuse, see above).
- Point and spot: colour × power = 4π²·d_cl·d₀²·att(d₀), att(d) = 1/(k_c + k_l·d + k_q·d²),
  d₀ the distance from the light to the centre of the lit objects: the inverse-square law
  equals GL's attenuation there (and everywhere for pure quadratic attenuation).
- GL's light ambient, its separate specular colour and the spot exponent have no
  counterpart; the spot cone is the light's own Size either way.
"""

from __future__ import annotations

import math

RGB = tuple[float, float, float]
FOUR_PI_SQUARED = 4.0 * math.pi * math.pi
MAX_SHININESS = 1e4  # beyond GL's 0–128 (allowed here); a roughness of 0 would ask for ∞

MAPPING_NOTES = (
    "Diffuse d_cm → Diffuse BSDF (Lambert) of colour d_cm; exact with 'PHYSICAL' lights.",
    "Shininess s → Beckmann Glossy BSDF, slope m = sqrt(2/(s+2)) (Walter et al., EGSR 2007, "
    "eq. 30), Blender roughness r = sqrt(m) = (2/(s+2))^(1/4).",
    "Specular s_cm → glossy colour s_cm·min(1, 8/(s+2)): the normalized lobe "
    "(s+2)/(2π)(n·h)^s equals GL's s_cm(n·h)^s head-on; capped so it never reflects more "
    "than arrives.",
    "Emission e_cm → Emission shader of colour e_cm, strength 1; GL ambient has no "
    "counterpart (bounced light and the world replace it).",
    "Classic lights: sun strength·colour = π·d_cl; point/spot power·colour = "
    "4π²·d_cl·d₀²·att(d₀) at the distance d₀ to the lit objects' centre. Light ambient, "
    "separate light specular and spot exponent have no counterpart.",
)


def roughness_from_shininess(shininess: float) -> float:
    """Blender (Glossy BSDF, Beckmann) roughness for GL's Blinn exponent."""
    return (2.0 / (max(shininess, 0.0) + 2.0)) ** 0.25


def shininess_from_roughness(roughness: float) -> float:
    """Inverse of :func:`roughness_from_shininess`, at most ``MAX_SHININESS``."""
    r4 = max(roughness, 0.0) ** 4
    if r4 <= 2.0 / (MAX_SHININESS + 2.0):
        return MAX_SHININESS
    return min(max(2.0 / r4 - 2.0, 0.0), MAX_SHININESS)


def lobe_scale(shininess: float) -> float:
    """Glossy colour per unit of GL specular: min(1, 8/(s+2)) (module docstring)."""
    return min(1.0, 8.0 / (max(shininess, 0.0) + 2.0))


def glossy_color(specular: RGB, shininess: float) -> RGB:
    k = lobe_scale(shininess)
    return (specular[0] * k, specular[1] * k, specular[2] * k)


def specular_from_glossy(f0: RGB, shininess: float) -> RGB:
    k = lobe_scale(shininess)
    return (f0[0] / k, f0[1] / k, f0[2] / k)


def physical_scale(kind: str) -> float:
    """Blender power (or sun strength) per unit of GL light colour (module docstring)."""
    return math.pi if kind == "SUN" else FOUR_PI_SQUARED


def gl_color_from_physical(kind: str, color: RGB, energy: float, exposure: float = 0.0) -> RGB:
    """The GL light colour of a 'PHYSICAL' light: colour·power·2^exposure / scale."""
    k = energy * 2.0 ** exposure / physical_scale(kind)
    return (color[0] * k, color[1] * k, color[2] * k)


def gl_color_driver_expression(kind: str, with_exposure: bool) -> str:
    """:func:`gl_color_from_physical` of one channel as a simple-expression driver on the
    variables c (colour channel), e (energy) and x (exposure, Blender 5.0), so that it
    evaluates without the add-on."""
    scale = repr(physical_scale(kind))
    return f"c*e*pow(2,x)/{scale}" if with_exposure else f"c*e/{scale}"


def attenuation(constant: float, linear: float, quadratic: float, distance: float) -> float:
    denominator = constant + linear * distance + quadratic * distance * distance
    return 1.0 / denominator if denominator > 0.0 else 0.0


def light_power(kind: str, diffuse: RGB, attenuation_coefficients: tuple[float, float, float],
                distance: float) -> tuple[RGB, float]:
    """(colour, energy) of the Blender light that stands for a CLASSIC GL light: energy is
    the power (W) of a point or spot, the strength of a sun; the colour's largest channel
    is 1."""
    if kind == "SUN":
        scale = math.pi
    else:
        kc, kl, kq = attenuation_coefficients
        if kc == 0.0 and kl == 0.0 and kq > 0.0:
            scale = FOUR_PI_SQUARED / kq  # the inverse-square law itself: exact everywhere
        else:
            scale = FOUR_PI_SQUARED * distance * distance * attenuation(kc, kl, kq, distance)
    peak = max(diffuse)
    if peak <= 0.0 or scale <= 0.0:
        return (1.0, 1.0, 1.0), 0.0
    return (diffuse[0] / peak, diffuse[1] / peak, diffuse[2] / peak), peak * scale


def dielectric_f0(ior: float, ior_level: float) -> float:
    """Principled BSDF (v2) reflectance at normal incidence: ((η−1)/(η+1))², scaled by
    2·Specular IOR Level (0.5 leaves it as the IOR gives it)."""
    base = ((ior - 1.0) / (ior + 1.0)) ** 2 if ior > 0.0 else 0.0
    return base * 2.0 * max(ior_level, 0.0)


def gl_from_principled(base_color: RGB, metallic: float, roughness: float, ior: float,
                       ior_level: float, tint: RGB, emission: RGB) -> dict[str, object]:
    """GL material values for a Principled BSDF: diffuse = base·(1 − metallic), ambient =
    diffuse (GL_AMBIENT_AND_DIFFUSE, the classic habit), shininess from the roughness,
    specular from the reflectance at normal incidence through the inverse lobe scale."""
    metallic = min(max(metallic, 0.0), 1.0)
    diffuse = tuple(c * (1.0 - metallic) for c in base_color)
    f_dielectric = dielectric_f0(ior, ior_level)
    red, green, blue = (f_dielectric * t * (1.0 - metallic) + b * metallic
                        for t, b in zip(tint, base_color, strict=True))
    shininess = shininess_from_roughness(roughness)
    return {
        "diffuse": diffuse,
        "ambient": diffuse,
        "specular": specular_from_glossy((red, green, blue), shininess),
        "shininess": shininess,
        "emission": emission,
    }
