"""A scene with many GL lights of every type (shared by the many-lights, term-pass and
instanced-light tests)."""

from __future__ import annotations

import math

from scenes import GLScene

KINDS = ("POINT", "SPOT", "SUN")


def _many_light_scene(count: int, shading: str = "PHONG", bad: bool = False) -> GLScene:
    """One shiny ball under ``count`` lights spread over the camera's half of the sky, every
    one with specular, the point and spot lights with all three attenuation terms, the spots
    aimed at the ball with a cone wide enough to reach all of it. ``bad``: every 10th light
    black, every 10th point or spot (another one) with all its attenuation coefficients 0
    (a zero denominator: att = 0, as Blender divides by 0)."""
    s = GLScene(40, 30)
    s.scene.gl_lighting.shading = shading
    s.camera((0.0, -6.0, 0.0), lens=60.0)
    s.set_scene(global_ambient=(0.02, 0.02, 0.02), clamp=False)
    ball = s.material("Ball", ambient=(0.2, 0.2, 0.2), diffuse=(0.6, 0.5, 0.4),
                      specular=(0.5, 0.5, 0.5), shininess=20.0)
    s.sphere("Ball", ball, segments=32, rings=16)
    level = 1.5 / count
    golden = math.pi * (3.0 - math.sqrt(5.0))
    for i in range(count):
        y = -(i + 0.5) / count
        r = math.sqrt(1.0 - y * y)
        where = (5.0 * r * math.cos(golden * i), 5.0 * y - 1.0, 5.0 * r * math.sin(golden * i))
        color = (level, level * (0.5 + 0.5 * (i % 2)), level * (0.3 + 0.7 * (i % 3 == 0)))
        kind = KINDS[i % len(KINDS)]
        if bad and i % 10 == 3:
            color = (0.0, 0.0, 0.0)
        values = dict(ambient=(0.1 * level,) * 3 if color != (0.0, 0.0, 0.0) else color,
                      diffuse=color, specular=color)
        if kind == "SUN":
            s.light("SUN", toward=where, **values)
        else:
            attenuation = dict(constant=0.5, linear=0.05, quadratic=0.01)
            if bad and i % 10 == 7:
                attenuation = dict(constant=0.0, linear=0.0, quadratic=0.0)
            if kind == "SPOT":
                s.light("SPOT", where, target=(0.0, 0.0, 0.0), cutoff_deg=30.0,
                        spot_exponent=2.0, **values, **attenuation)
            else:
                s.light("POINT", where, **values, **attenuation)
    return s
