"""The reusable GL node groups of the Shader Editor's Add > GL Lighting menu.

Each group is its term from :mod:`terms` with named, described sockets carrying GL's
defaults and ranges, so a user can wire the equation by hand, term by term. The scene
materials built by "Apply" use the same terms, pruned (see :mod:`model`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import bpy

from .equation import terms
from .equation.expr import (
    FLOAT,
    VECTOR,
    Expr,
    clamp01,
    cos_,
    dot,
    greater_than,
    input_,
    labels_scoped,
    length,
)
from .equation.expr import normalize as normalize_
from .group_sockets import SocketSpec, ensure_group, finish_rebuilds, group_io
from .node_builder import connect, emit

TREE = "ShaderNodeTree"


def _vec(name: str, description: str) -> SocketSpec:
    return SocketSpec(name, "vector", description)


def _col(name: str, default: tuple[float, float, float], description: str) -> SocketSpec:
    return SocketSpec(name, "color", description, default)


def _num(name: str, default: float, lo: float, hi: float, description: str) -> SocketSpec:
    return SocketSpec(name, "float", description, default, lo, hi)


N = _vec("Normal", "Unit surface normal n (world space)")
L = _vec("Light Vector", "Unit vector l from the point toward the light")
V = _vec("View Vector", "Unit vector v from the point toward the eye")
NL = _num("N dot L", 0.0, -1.0, 1.0, "n·l, the cosine between normal and light vector")
MA = _col("Material Ambient", (0.2, 0.2, 0.2), "GL_AMBIENT of the material (a_cm)")
MD = _col("Material Diffuse", (0.8, 0.8, 0.8), "GL_DIFFUSE of the material (d_cm)")
MS = _col("Material Specular", (0.0, 0.0, 0.0), "GL_SPECULAR of the material (s_cm)")
ME = _col("Material Emission", (0.0, 0.0, 0.0), "GL_EMISSION of the material (e_cm)")
SH = _num("Shininess", 0.0, 0.0, 128.0, "GL_SHININESS (s_rm), GL range 0–128")
LA = _col("Light Ambient", (0.0, 0.0, 0.0), "GL_AMBIENT of the light (a_cli)")
LD = _col("Light Diffuse", (1.0, 1.0, 1.0), "GL_DIFFUSE of the light (d_cli)")
LS = _col("Light Specular", (1.0, 1.0, 1.0), "GL_SPECULAR of the light (s_cli)")
DIST = _num("Distance", 1.0, 0.0, 1e9, "Distance d from the point to the light")
KC = _num("Constant", 1.0, 0.0, 1e9, "GL_CONSTANT_ATTENUATION (k_c)")
KL = _num("Linear", 0.0, 0.0, 1e9, "GL_LINEAR_ATTENUATION (k_l)")
KQ = _num("Quadratic", 0.0, 0.0, 1e9, "GL_QUADRATIC_ATTENUATION (k_q)")
AXIS = _vec("Light Axis", "Unit +Z axis of the light: opposite of GL_SPOT_DIRECTION")
CUTOFF = _num("Cutoff", 180.0, 0.0, 180.0, "GL_SPOT_CUTOFF in degrees: 0–90, or 180 (no cone)")
EXPO = _num("Exponent", 0.0, 0.0, 128.0, "GL_SPOT_EXPONENT, GL range 0–128")
POS = _vec("Position", "Shading point position (world space)")
LPOS = _vec("Light Position", "GL_POSITION of a local light (world space)")
GA = _col("Global Ambient", (0.2, 0.2, 0.2), "GL_LIGHT_MODEL_AMBIENT (a_cs)")
SUM = _col("Lights", (0.0, 0.0, 0.0), "Sum of the GL Light outputs")
CLAMP = _num("Clamp", 1.0, 0.0, 1.0, "1: clamp to [0, 1] as GL does; 0: keep HDR values")


def _i(spec: SocketSpec) -> Expr:
    return input_(spec.name, FLOAT if spec.kind == "float" else VECTOR)


def _cone(l: Expr, axis: Expr, cutoff: Expr, exponent: Expr) -> Expr:
    """The spot factor with GL's special cutoff 180 (no cone: exactly 1)."""
    cone = terms.spot_cone(l, axis, cos_(cutoff * (math.pi / 180.0)), exponent)
    return cone + (1.0 - cone) * greater_than(cutoff, 179.999)


def _local_light(specular: Callable[[Expr, Expr, Expr, Expr], Expr]) -> Callable[[], Expr]:
    def build() -> Expr:
        n, p, v = _i(N), _i(POS), _i(V)
        to_light = _i(LPOS) - p
        l = normalize_(to_light)
        nl = dot(n, l)
        bracket = (terms.ambient(_i(MA), _i(LA)) + terms.diffuse(nl, _i(MD), _i(LD))
                   + terms.specular(specular(n, l, v, nl), nl, _i(MS), _i(LS), _i(SH)))
        att = terms.attenuation(length(to_light), dot(to_light, to_light), _i(KC), _i(KL),
                                _i(KQ))
        return bracket * (att * _cone(l, _i(AXIS), _i(CUTOFF), _i(EXPO)))
    return build


def _directional_light() -> Expr:
    n, l, v = _i(N), _i(L), _i(V)
    nl = dot(n, l)
    return (terms.ambient(_i(MA), _i(LA)) + terms.diffuse(nl, _i(MD), _i(LD))
            + terms.specular(terms.blinn_cosine(n, l, v), nl, _i(MS), _i(LS), _i(SH)))


def _material() -> Expr:
    color = _i(ME) + terms.ambient(_i(MA), _i(GA)) + _i(SUM)
    return color + (clamp01(color) - color) * _i(CLAMP)


def _blinn(n: Expr, l: Expr, v: Expr, nl: Expr) -> Expr:
    return terms.blinn_cosine(n, l, v)


@dataclass(frozen=True)
class GroupDef:
    name: str
    description: str
    inputs: list[SocketSpec]
    output: SocketSpec
    build: Callable[[], Expr]


_COLOR_OUT = SocketSpec("Color", "color", "The term's colour contribution")
GROUPS: list[GroupDef] = [
    GroupDef("GL Ambient", "a_cm·a_cli: ambient light reflected by the material",
             [MA, LA], _COLOR_OUT, lambda: terms.ambient(_i(MA), _i(LA))),
    GroupDef("GL Diffuse", "max(n·l, 0)·d_cm·d_cli: Lambert's cosine law",
             [N, L, MD, LD], _COLOR_OUT,
             lambda: terms.diffuse(dot(_i(N), _i(L)), _i(MD), _i(LD))),
    GroupDef("GL Specular Blinn", "f·max(n·h, 0)^shininess·s_cm·s_cli, h = normalize(l+v)",
             [N, L, V, MS, LS, SH], _COLOR_OUT,
             lambda: terms.specular(terms.blinn_cosine(_i(N), _i(L), _i(V)),
                                    dot(_i(N), _i(L)), _i(MS), _i(LS), _i(SH))),
    GroupDef("GL Specular Phong", "f·max(r·v, 0)^shininess·s_cm·s_cli, r = 2(n·l)n − l",
             [N, L, V, MS, LS, SH], _COLOR_OUT,
             lambda: terms.specular(terms.phong_cosine(_i(N), _i(L), _i(V), dot(_i(N), _i(L))),
                                    dot(_i(N), _i(L)), _i(MS), _i(LS), _i(SH))),
    GroupDef("GL Attenuation", "1 / (k_c + k_l·d + k_q·d²)", [DIST, KC, KL, KQ],
             SocketSpec("Factor", "float", "Attenuation factor att"),
             lambda: terms.attenuation(_i(DIST), _i(DIST) * _i(DIST), _i(KC), _i(KL), _i(KQ))),
    GroupDef("GL Spot Cone", "max(−l·s_dir, 0)^exponent inside the cutoff cone, else 0",
             [L, AXIS, CUTOFF, EXPO], SocketSpec("Factor", "float", "Spot factor spot"),
             lambda: _cone(_i(L), _i(AXIS), _i(CUTOFF), _i(EXPO))),
    GroupDef("GL Point Light", "One local (point or spot) light, Blinn specular: "
             "att·spot·[ambient + diffuse + specular]",
             [POS, N, V, LPOS, AXIS, LA, LD, LS, KC, KL, KQ, CUTOFF, EXPO, MA, MD, MS, SH],
             _COLOR_OUT, _local_light(_blinn)),
    GroupDef("GL Directional Light", "One directional light, Blinn specular",
             [N, L, V, LA, LD, LS, MA, MD, MS, SH], _COLOR_OUT, _directional_light),
    GroupDef("GL Material", "e_cm + a_cm·a_cs + the lights, clamped as GL does",
             [ME, MA, GA, SUM, CLAMP], _COLOR_OUT, _material),
]
GROUP_NAMES = [g.name for g in GROUPS]


@labels_scoped
def ensure_library_group(name: str, refresh: bool = False) -> bpy.types.NodeTree:
    """The library group ``name``: an existing one is reused as it is (a user may have
    edited it) unless ``refresh`` rebuilds it from the definition."""
    definition = next(g for g in GROUPS if g.name == name)
    existing = bpy.data.node_groups.get(name)
    if existing is not None and not refresh and existing.bl_idname == TREE \
            and existing.library is None:
        return existing
    tree = ensure_group(name, TREE, definition.inputs, [definition.output])
    tree.description = definition.description
    group_in, group_out = group_io(tree, 0.0)
    bind = {spec.name: group_in.outputs[spec.name] for spec in definition.inputs}
    emitted = emit(tree, [definition.build()], bind)
    width = max((n.location.x for n in emitted.nodes), default=0.0)
    group_out.location.x = width + 250.0
    connect(tree, emitted.sources[0], group_out.inputs[definition.output.name])
    finish_rebuilds()
    return bpy.data.node_groups[name]
