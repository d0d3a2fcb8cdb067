"""Cycles renders of the hard cases, near the origin and far from it."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .catalogue import OFFSET_DIRECTION, OFFSETS, SHININESS_SWEEP, SHINY, unit
from .error_model import CYCLES, Measured, Setup, measure
from .geometry_nodes import orient, reset_blender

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
    orient(camera, (0.0, 0.0, 1.0))
    names = []
    for k, shininess in enumerate((0.0, 16.0)):
        name = f"h_zero_sun_s{shininess:g}"
        material = s.material(name, **dict(SHINY, shininess=shininess))
        s.plane(name, material, location=(-0.85 + 1.7 * k, 0.0, 0.0), size=0.8,
                rotation_deg=(180.0, 0.0, 0.0))
        names.append(name)
    sun_light = s.light("SUN", toward=(0.0, 0.0, 1.0), diffuse=0.5, specular=(1.0, 0.9, 0.8))
    orient(sun_light.obj, (0.0, 0.0, -1.0))  # exactly −view axis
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
        v_dir = unit((-0.3, 0.2, 1.0))
        l_dir = unit((0.6, 0.0, 1.0))
        top = unit(l_dir + v_dir)  # where n = h on a unit sphere at the origin
        distance = 2.0
        eye = top + distance * v_dir  # looking along −v at the highlight
        camera = s.camera(tuple(eye), target=tuple(top), lens=18.0 * distance / width)
        orient(camera, v_dir)  # non-local viewer: v is exactly this axis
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
                orient(record.obj, -np.sign(direction))  # exact ±Z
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


