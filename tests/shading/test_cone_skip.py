"""Per-vertex shading skips a spot whose cone misses the bounds of the points it lights
(``model.cone_reaches_sphere`` picks a single-valued Switch, and Geometry Nodes evaluate only
the branch it picks). The test never skips a light that the float64 reference says lights a
point inside the sphere, and does skip one that misses by more than its slack; the stored
colours equal the reference for objects the cone covers, straddles and misses, for each
collection-instance slot at its own transform, and after the spot moves onto what it
missed and off what it lit."""

from __future__ import annotations

import math

import bpy
import gl_reference as ref
import numpy as np
import pytest
from load_model import node_groups
from pass_reference import stored_and_reference
from scenes import GLScene
from test_instances import TAG, _empty, _instance_matrices

node_groups()
from node_groups.equation import model, numpy_backend  # noqa: E402

CORNER_TOLERANCE = 1e-5


def _unit(rng: np.random.Generator, count: int) -> np.ndarray:
    v = rng.normal(size=(count, 3))
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _reach(light, axis, cos_cutoff, center, radius) -> np.ndarray:
    """The test as the Geometry Nodes evaluate it, in float32."""
    (got,) = numpy_backend.evaluate([model.cone_reaches_sphere(0)], {
        "L0_position": light, "L0_axis": axis, "L0_cos_cutoff": cos_cutoff,
        model.BOUNDS_CENTER: center, model.BOUNDS_RADIUS: radius})
    return got


def _lit_somewhere(light, axis, cutoff_deg, center, radius, rng, samples=400) -> np.ndarray:
    """Whether the reference's spot_i is non-zero at some sampled point of each sphere (its
    surface, where the points nearest the cone are, and inside)."""
    count = len(center)
    out = np.zeros(count, dtype=bool)
    for k in range(count):
        directions = _unit(rng, samples)
        scale = np.concatenate([np.ones(samples // 2), rng.random(samples - samples // 2)])
        points = center[k] + directions * (radius[k] * scale)[:, None]
        lt = ref.light("SPOT", position=light[k], axis=axis[k], spot_cutoff=cutoff_deg[k],
                       spot_exponent=0.0)
        out[k] = (ref._spot(lt, ref.normalize(light[k] - points)) > 0).any()
    return out


@pytest.mark.parametrize("seed", range(6))
def test_the_cone_test_never_skips_a_spot_that_lights_the_sphere(seed):
    rng = np.random.default_rng(seed)
    count = 300
    light = rng.uniform(-10, 10, (count, 3))
    axis = _unit(rng, count)
    cutoff = rng.uniform(0.5, 90.0, count)
    radius = np.exp(rng.uniform(np.log(1e-3), np.log(5.0), count))
    # Spheres around the cone's edge (where a wrong test would show) and anywhere.
    distance = rng.uniform(0.0, 15.0, count)
    edge = np.radians(cutoff) + rng.uniform(-0.3, 0.3, count)
    side = np.cross(axis, _unit(rng, count))
    side /= np.linalg.norm(side, axis=-1, keepdims=True)
    # Toward the light along the axis means the direction from the point to the light is
    # the axis: points at light − d·(axis cos φ + side sin φ) see the light at angle φ.
    center = light - distance[:, None] * (axis * np.cos(edge)[:, None]
                                          + side * np.sin(edge)[:, None])
    anywhere = rng.random(count) < 0.3
    center[anywhere] = rng.uniform(-10, 10, (anywhere.sum(), 3))
    lit = _lit_somewhere(light, axis, cutoff, center, radius, rng)
    reach = _reach(light, axis, np.cos(np.radians(cutoff)), center, radius)
    assert set(np.unique(reach)) <= {0.0, 1.0}
    assert (reach[lit] == 1.0).all()
    assert lit.sum() > 50 and (~lit).sum() > 50  # both kinds were drawn


def test_the_cone_test_skips_a_sphere_that_misses_by_more_than_its_slack():
    # Light at the origin shining along −Z (axis +Z), cutoff 20°: a sphere of radius 0.5 at
    # distance 5, 10° (plus asin(0.1) = 5.7°) outside the cone, is skipped; one 5° outside
    # the cone, which it reaches with its radius, is not.
    cos_cutoff = math.cos(math.radians(20.0))

    def at(angle_deg: float) -> np.ndarray:
        a = math.radians(angle_deg)
        return np.array([[5.0 * math.sin(a), 0.0, -5.0 * math.cos(a)]])

    args = (np.zeros((1, 3)), np.array([[0.0, 0.0, 1.0]]), np.array([cos_cutoff]))
    assert _reach(*args, at(20.0 + 5.74 + 10.0), np.array([0.5]))[0] == 0.0
    assert _reach(*args, at(20.0 + 5.0), np.array([0.5]))[0] == 1.0
    assert _reach(*args, np.array([[0.2, 0.0, 0.1]]), np.array([0.5]))[0] == 1.0  # around it


def _spot_scene() -> tuple[GLScene, dict[str, bpy.types.Object], object]:
    """A spot aimed straight down at the row of spheres, its cone covering the first,
    straddling the second and missing the third, which a collection instance also draws in
    the cone; a point light lights all three."""
    gls = GLScene(48, 32)
    gls.set_scene(two_sided=True, global_ambient=0.05)
    gls.scene.gl_lighting.shading = "GOURAUD"
    gls.camera((2.0, -12.0, 5.0), target=(2.0, 0.0, 0.0), lens=40.0)
    spot = gls.light("SPOT", (0.0, 0.0, 4.0), target=(0.0, 0.0, 0.0), cutoff_deg=20.0,
                     diffuse=(0.9, 0.8, 0.6), specular=(1.0, 1.0, 1.0), spot_exponent=2.0,
                     ambient=(0.1, 0.1, 0.1), quadratic=0.02)
    gls.light("POINT", (3.0, -4.0, 3.0), diffuse=(0.3, 0.4, 0.5), linear=0.1)
    material = gls.material("Ball", diffuse=(0.7, 0.5, 0.4), specular=(0.8, 0.8, 0.8),
                            shininess=12.0)
    balls = {name: gls.sphere(name, material, location, radius=0.5, segments=12,
                              rings=6).obj
             for name, location in (("Covered", (0.0, 0.0, 0.0)),
                                    ("Straddling", (1.6, 0.0, 0.0)),
                                    ("Missed", (4.0, 0.0, 0.0)))}
    props = bpy.data.collections.new("Props")
    gls.scene.collection.objects.unlink(balls["Missed"])
    props.objects.link(balls["Missed"])
    gls.scene.collection.children.link(props)
    # Draws the missed ball at (0.3, -0.8, 0), half inside the cone.
    _empty("InCone", props, gls.scene.collection, (-3.7, -0.8, 0.0), (0.0, 0.0, 0.0),
           (1.0, 1.0, 1.0))
    return gls, balls, spot


def _check(gls: GLScene, balls: dict[str, bpy.types.Object]) -> dict[str, np.ndarray]:
    """Every ball's stored corner colours (each slot of the one instanced) against the
    reference where it is drawn; the colours, by ball and slot."""
    bpy.context.view_layer.update()
    empties = {e.name: e for e in gls.scene.objects if e.instance_type == "COLLECTION"}
    colors = {}
    for name, obj in balls.items():
        for where, matrix in _instance_matrices(obj).items():
            slot = int(empties[where][TAG]) if where in empties else 0
            attribute = "gl_lighting_color" + (f"_{slot}" if slot else "")
            got, expected = stored_and_reference(gls, obj, "Ball", "GOURAUD", matrix,
                                                 attribute)
            assert np.abs(got - expected).max() <= CORNER_TOLERANCE, (name, where)
            colors[f"{name} {where}"] = got
    return colors


def test_corners_equal_the_reference_where_the_cone_covers_straddles_and_misses(gl):
    gls, balls, spot = _spot_scene()
    gls.apply()
    before = _check(gls, balls)
    assert set(before) == {"Covered itself", "Straddling itself", "Missed itself",
                           "Missed InCone"}
    # The spot moves over the ball it missed and off the one it covered: no Apply, the
    # drivers and the test follow it.
    spot.obj.location = (4.0, 0.0, 4.0)
    after = _check(gls, balls)
    for name, changed in (("Missed itself", True), ("Covered itself", True),
                          ("Missed InCone", True)):
        assert (np.abs(after[name] - before[name]).max() > 1e-3) == changed, name
