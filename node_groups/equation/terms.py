"""The terms of the OpenGL fixed-function lighting equation, each defined once.

OpenGL ES 1.1 specification, section 2.12.1 "Lighting" (OpenGL 1.5: section 2.14.1):

    c = e_cm + a_cm * a_cs
        + sum_i att_i * spot_i * ( a_cm * a_cli
                                 + (n . VP_pli) d_cm * d_cli
                                 + f_i (n . h_i)^s_rm s_cm * s_cli )

"All dot products are replaced with 0 if they evaluate to a negative value" (the spec's ⊙
operator), f_i is 1 where n . VP_pli != 0 ... here, as in every GL implementation and in the
issue, where n . l > 0. The functions take and return :mod:`expr` values, so the same
definition builds shader nodes, geometry nodes and numpy code.
"""

from __future__ import annotations

from .expr import (
    Expr,
    Operand,
    const,
    dot,
    greater_than,
    labelled,
    less_than,
    max_,
    min_,
    mul,
    mul_add,
    normalize,
    pow_,
)

ATTENUATION_MAX = 1e18  # a documented finite limit where GL's att is singular (d → 0)


def clamped_dot(a: Operand, b: Operand) -> Expr:
    """GL's ⊙ operator: max(a . b, 0)."""
    return max_(dot(a, b), 0.0)


def lighting_normal(normal: Expr, backfacing: Expr, two_sided: bool) -> Expr:
    """The normal GL lights a shading point with (§2.12.1, "two-sided lighting").

    Blender's Geometry > Normal is already flipped toward the viewer on back faces, which is
    exactly GL's two-sided back normal (-n). One-sided lighting (GL's default) lights back
    faces with the front normal, so the flip is undone: n * (1 - 2 * backfacing).
    """
    if two_sided:
        return normal
    return labelled(normal * labelled(mul_add(backfacing, -2.0, 1.0), "front sign"), "front n")


def ambient(a_m: Operand, a_l: Operand) -> Expr:
    """a_cm * a_cli: the light's ambient colour reflected by the material."""
    return labelled(mul(a_m, a_l), "ambient")


def diffuse(n_dot_l: Expr, d_m: Operand, d_l: Operand) -> Expr:
    """(n ⊙ l) d_cm * d_cli: Lambert's cosine law."""
    return labelled(labelled(mul(d_m, d_l), "d_m·d_l") * labelled(max_(n_dot_l, 0.0), "n⊙l"),
                    "diffuse")


def front_facing(n_dot_l: Expr) -> Expr:
    """f_i: 1 where the light is in front of the surface (n . l > 0), else 0 (no highlight
    on the unlit side)."""
    return labelled(greater_than(n_dot_l, 0.0), "f")


def blinn_cosine(n: Expr, l: Expr, v: Expr) -> Expr:
    """n ⊙ h with h = normalize(l + v), the half vector GL computes (§2.12.1).

    Where l = -v, h is the zero vector (Blender's NORMALIZE), so the cosine is 0."""
    return labelled(clamped_dot(n, labelled(normalize(l + v), "h")), "n⊙h")


def phong_cosine(n: Expr, l: Expr, v: Expr, n_dot_l: Expr) -> Expr:
    """r ⊙ v with r = 2 (n . l) n - l, the mirror direction of Phong's original model."""
    r = labelled(n * (2.0 * n_dot_l) - l, "r")
    return labelled(clamped_dot(r, v), "r⊙v")


def specular(cosine: Expr, n_dot_l: Expr, s_m: Operand, s_l: Operand,
             shininess: Operand) -> Expr:
    """f_i (cosine)^s_rm s_cm * s_cli. Shininess 0 gives a factor of exactly 1 where
    n . l > 0 (0^0 = 1 in GL and in Blender's POWER)."""
    highlight = labelled(front_facing(n_dot_l) * labelled(pow_(cosine, shininess), "cos^s"),
                         "f·cos^s")
    return labelled(labelled(mul(s_m, s_l), "s_m·s_l") * highlight, "specular")


def attenuation(d: Expr | None, d2: Expr | None, k_c: Operand, k_l: Operand,
                k_q: Operand) -> Expr:
    """att_i = 1 / (k_c + k_l d + k_q d²) for a local light (§2.12.1); directional lights
    take 1 and never call this. ``d`` is given when k_l enters, ``d2`` when k_q does; a zero
    coefficient drops its term (and the distance it needs) at construction. With k_l the
    denominator is taken in Horner form, k_c + d (k_l + k_q d): two multiply-adds on d and no
    d², which is read only when k_q enters alone. A zero denominator gives 0 (Blender's safe
    DIVIDE)."""
    if d is not None:
        slope = k_l if d2 is None else mul_add(k_q, d, k_l)
        denominator = mul_add(slope, d, k_c)
    elif d2 is not None:
        denominator = mul_add(k_q, d2, k_c)
    else:
        denominator = const(k_c)
    # Capped at ATTENUATION_MAX: next to a light with k_c = 0 the quotient overflows float32
    # (and 0·inf is NaN); with colours ≤ 1e9 every product stays finite below the cap.
    return labelled(min_(1.0 / labelled(denominator, "k_c+k_l·d+k_q·d²"), ATTENUATION_MAX),
                    "att")


def spot_cone(l: Expr, axis: Expr, cos_cutoff: Operand, exponent: Operand) -> Expr:
    """spot_i = (-l ⊙ s_dir)^s_rli inside the cone (-l . s_dir >= cos(cutoff)), 0 outside.

    ``axis`` is the light's unit +Z axis, the opposite of GL's spot direction s_dir (a
    Blender spot shines along its -Z), so -l . s_dir = l . axis. The comparison is GL's
    "greater or equal", built as 1 - (c < cos cutoff): a point exactly on the edge is lit."""
    c = labelled(dot(l, axis), "-l·s_dir")
    inside = labelled(1.0 - less_than(c, cos_cutoff), "in cone")
    return labelled(inside * labelled(pow_(max_(c, 0.0), exponent), "(-l⊙s)^e"), "spot")
