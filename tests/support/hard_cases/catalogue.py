"""The point-set cases (numpy and Geometry Nodes): lights, materials, points, normals."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import gl_reference as ref
import numpy as np

from .error_model import GEOMETRY_NODES, NUMPY, Setup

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


def unit(v) -> np.ndarray:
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
    axis = unit(around)
    helper = np.eye(3)[int(np.argmin(np.abs(axis)))]
    t1 = unit(np.cross(helper, axis))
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
             np.array([down, unit((0.3, 0, -1)), down, unit((0, -0.5, -1)), down]),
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
    l_dir, v_dir = unit((0.6, 0.0, 1.0)), unit((-0.3, 0.2, 1.0))
    h_dir = unit(l_dir + v_dir)
    across = unit(np.cross(h_dir, np.cross(l_dir, h_dir)))  # ⟂ h, on l's side: n·l > 0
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
    n0 = np.array([up, unit((-0.3, -0.1, 0.2)), unit((0.2, -0.4, -0.1))])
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
    n90 = np.array([unit((0.2 * x, 0.1, 1.0)) for x, _, _ in plane90])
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
              sun(unit((0.0, 0.0125, 1.0)), **near)],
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


