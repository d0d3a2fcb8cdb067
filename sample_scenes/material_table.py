"""The classic OpenGL material table (Mark Kilgard's "teapots" GLUT demo): ambient, diffuse
and specular reflectance (RGB) and the GL shininess exponent (the demo's 0–1 values already
multiplied by 128).

Plain data, importable without Blender.
"""

from __future__ import annotations

from typing import NamedTuple

RGB = tuple[float, float, float]


class GLMaterial(NamedTuple):
    name: str
    ambient: RGB
    diffuse: RGB
    specular: RGB
    shininess: float


def _grey(v: float) -> RGB:
    return (v, v, v)


MATERIALS: tuple[GLMaterial, ...] = (
    # gems and minerals
    GLMaterial("emerald", (0.0215, 0.1745, 0.0215), (0.07568, 0.61424, 0.07568),
               (0.633, 0.727811, 0.633), 76.8),
    GLMaterial("jade", (0.135, 0.2225, 0.1575), (0.54, 0.89, 0.63), _grey(0.316228), 12.8),
    GLMaterial("obsidian", (0.05375, 0.05, 0.06625), (0.18275, 0.17, 0.22525),
               (0.332741, 0.328634, 0.346435), 38.4),
    GLMaterial("pearl", (0.25, 0.20725, 0.20725), (1.0, 0.829, 0.829), _grey(0.296648), 11.264),
    GLMaterial("ruby", (0.1745, 0.01175, 0.01175), (0.61424, 0.04136, 0.04136),
               (0.727811, 0.626959, 0.626959), 76.8),
    GLMaterial("turquoise", (0.1, 0.18725, 0.1745), (0.396, 0.74151, 0.69102),
               (0.297254, 0.30829, 0.306678), 12.8),
    # metals
    GLMaterial("brass", (0.329412, 0.223529, 0.027451), (0.780392, 0.568627, 0.113725),
               (0.992157, 0.941176, 0.807843), 27.8974),
    GLMaterial("bronze", (0.2125, 0.1275, 0.054), (0.714, 0.4284, 0.18144),
               (0.393548, 0.271906, 0.166721), 25.6),
    GLMaterial("chrome", _grey(0.25), _grey(0.4), _grey(0.774597), 76.8),
    GLMaterial("copper", (0.19125, 0.0735, 0.0225), (0.7038, 0.27048, 0.0828),
               (0.256777, 0.137622, 0.086014), 12.8),
    GLMaterial("gold", (0.24725, 0.1995, 0.0745), (0.75164, 0.60648, 0.22648),
               (0.628281, 0.555802, 0.366065), 51.2),
    GLMaterial("silver", _grey(0.19225), _grey(0.50754), _grey(0.508273), 51.2),
    # plastics
    GLMaterial("black plastic", _grey(0.0), _grey(0.01), _grey(0.5), 32.0),
    GLMaterial("cyan plastic", (0.0, 0.1, 0.06), (0.0, 0.50980392, 0.50980392),
               _grey(0.50196078), 32.0),
    GLMaterial("green plastic", _grey(0.0), (0.1, 0.35, 0.1), (0.45, 0.55, 0.45), 32.0),
    GLMaterial("red plastic", _grey(0.0), (0.5, 0.0, 0.0), (0.7, 0.6, 0.6), 32.0),
    GLMaterial("white plastic", _grey(0.0), _grey(0.55), _grey(0.7), 32.0),
    GLMaterial("yellow plastic", _grey(0.0), (0.5, 0.5, 0.0), (0.6, 0.6, 0.5), 32.0),
    # rubbers
    GLMaterial("black rubber", _grey(0.02), _grey(0.01), _grey(0.4), 10.0),
    GLMaterial("cyan rubber", (0.0, 0.05, 0.05), (0.4, 0.5, 0.5), (0.04, 0.7, 0.7), 10.0),
    GLMaterial("green rubber", (0.0, 0.05, 0.0), (0.4, 0.5, 0.4), (0.04, 0.7, 0.04), 10.0),
    GLMaterial("red rubber", (0.05, 0.0, 0.0), (0.5, 0.4, 0.4), (0.7, 0.04, 0.04), 10.0),
    GLMaterial("white rubber", _grey(0.05), _grey(0.5), _grey(0.7), 10.0),
    GLMaterial("yellow rubber", (0.05, 0.05, 0.0), (0.5, 0.5, 0.4), (0.7, 0.7, 0.04), 10.0),
)

BY_NAME: dict[str, GLMaterial] = {m.name: m for m in MATERIALS}
