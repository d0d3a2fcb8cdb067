"""The inspector (``bpy.ops.gl_lighting.inspect``) against the float64 reference and the
rendered pixel: points in the shadow of every light, inside and outside a spot cone, at a
grazing angle, with a local and an infinite viewer; culled lights; and bad input.

Points are taken from an exact Cycles render (its Position pass), so the inspected point is
where a camera ray hit and the pixel's colour is the one the inspector must explain."""

from __future__ import annotations

import json
import math

import bpy
import gl_reference as ref
import numpy as np
import pytest
import tree_dump as td
from scenes import GLScene

pytestmark = pytest.mark.blender

KEY = "gl_lighting_inspection"
KEYS = {"object", "material", "point", "normal", "view", "emission", "global_ambient", "lights",
        "total", "color"}
LIGHT_KEYS = {"name", "type", "distance", "att", "spot", "n_dot_l", "cosine", "ambient",
              "diffuse", "specular", "culled", "bound"}


def _scene(local_viewer: bool, specular_model: str, two_sided: bool = False) -> GLScene:
    """A ball under a point light, a narrow spot whose cone edge crosses it and a sun, all
    from the camera's right, so the ball's left side is in the shadow of every light."""
    s = GLScene(64, 48)
    s.camera((0.0, -6.0, 0.8), lens=60.0)
    s.set_scene(global_ambient=(0.1, 0.12, 0.15), local_viewer=local_viewer,
                specular_model=specular_model, two_sided=two_sided)
    material = s.material("Mat", emission=(0.02, 0.01, 0.0), ambient=(0.3, 0.35, 0.4),
                          diffuse=(0.6, 0.5, 0.4), specular=(0.7, 0.7, 0.8), shininess=20.0)
    s.sphere("Ball", material, segments=48, rings=24)
    s.light("POINT", (3.0, -2.5, 1.5), name="Key", ambient=(0.1, 0.05, 0.05),
            diffuse=(0.9, 0.8, 0.7), specular=(1.0, 1.0, 1.0), linear=0.1, quadratic=0.02)
    s.light("SPOT", (2.5, -3.0, -0.5), name="Cone", target=(0.6, 0.0, 0.0), cutoff_deg=9.0,
            spot_exponent=4.0, ambient=(0.05, 0.05, 0.1), diffuse=(0.5, 0.6, 0.9),
            specular=(0.5, 0.5, 0.5), constant=0.8)
    s.light("SUN", name="Sun", toward=(1.0, -0.2, 0.1), diffuse=(0.3, 0.3, 0.25),
            specular=(0.2, 0.2, 0.2))
    s.apply()
    return s


def _inspect(s: GLScene, location) -> dict:
    bpy.context.view_layer.objects.active = s.parts[0].obj
    assert bpy.ops.gl_lighting.inspect(location=tuple(location)) == {"FINISHED"}
    return json.loads(s.scene[KEY])


def _reference(s: GLScene, point, normal, exclude=()) -> np.ndarray:
    lights, materials, scene = s.reference_dicts()
    lights = [light for record, light in zip(s.lights, lights, strict=True)
              if record.obj.name not in exclude]
    camera = s.scene.camera.matrix_world
    return ref.shade(np.array([point]), np.array([normal]), np.zeros(1, bool),
                     eye=np.array(camera.translation), view_axis=np.array(camera.col[2][:3]),
                     lights=lights, material=materials["Mat"], scene=scene)[0]


def _pixel_facts(s: GLScene, render) -> dict[str, np.ndarray]:
    """Per covered pixel: position, normal, colour and each light's n·l and cone cosine."""
    covered = render.covered.reshape(-1)
    facts = {"position": render.position.reshape(-1, 3)[covered],
             "normal": render.normal.reshape(-1, 3)[covered],
             "color": render.color.reshape(-1, 3)[covered]}
    for record in s.lights:
        light = record.reference()
        if light["type"] == "SUN":
            l_dir = np.broadcast_to(ref.normalize(light["axis"]), facts["position"].shape)
        else:
            l_dir = ref.normalize(light["position"] - facts["position"])
        facts[f"{record.obj.name} n·l"] = np.sum(facts["normal"] * l_dir, axis=1)
        facts[f"{record.obj.name} c"] = np.sum(l_dir * ref.normalize(light["axis"]), axis=1)
    return facts


def _check_point(s: GLScene, facts: dict, index: int) -> dict:
    """Inspect the pixel's hit point: colour = reference (1e-5) = rendered pixel (1e-4)."""
    result = _inspect(s, facts["position"][index])
    assert set(result) == KEYS
    assert all(set(light) == LIGHT_KEYS for light in result["lights"])
    # The inspector's own nearest point and normal: on the pixel's hit point.
    nearest = np.linalg.norm(facts["position"] - result["point"], axis=1)
    assert np.argmin(nearest) == index or nearest[index] < 1e-5
    assert np.abs(np.array(result["normal"]) - facts["normal"][index]).max() < 1e-4
    expected = _reference(s, result["point"], result["normal"])
    assert np.abs(np.array(result["color"]) - expected).max() < 1e-5, (result, expected)
    assert np.abs(np.array(result["color"]) - facts["color"][index]).max() < 1e-4
    parts = np.array(result["emission"]) + np.array(result["global_ambient"])
    for light in result["lights"]:
        parts += light["att"] * light["spot"] * (np.array(light["ambient"])
                                                 + np.array(light["diffuse"])
                                                 + np.array(light["specular"]))
    assert np.abs(parts - np.array(result["total"])).max() < 1e-6
    return result


def _lights(result: dict) -> dict[str, dict]:
    return {light["name"]: light for light in result["lights"]}


@pytest.mark.parametrize("local_viewer,specular_model",
                         [(True, "BLINN"), (False, "PHONG")], ids=["local-blinn", "infinite-phong"])
def test_inspected_points_match_reference_and_render(gl, local_viewer, specular_model):
    s = _scene(local_viewer, specular_model)
    render = s.render()
    facts = _pixel_facts(s, render)
    spot_cos = math.cos(math.radians(9.0))
    n_dot_l = np.stack([facts[f"{n} n·l"] for n in ("Key", "Cone", "Sun")])

    shadow = np.flatnonzero((n_dot_l < -0.05).all(axis=0))
    in_cone = np.flatnonzero((facts["Cone c"] > spot_cos + 1e-3) & (facts["Cone n·l"] > 0.2))
    out_cone = np.flatnonzero((facts["Cone c"] < spot_cos - 1e-3) & (facts["Cone n·l"] > 0.2))
    grazing = np.flatnonzero((facts["Key n·l"] > 0.0) & (facts["Key n·l"] < 0.08))
    assert min(map(len, (shadow, in_cone, out_cone, grazing))) > 0

    result = _check_point(s, facts, shadow[len(shadow) // 2])
    for light in result["lights"]:
        assert light["n_dot_l"] < 0.0 and light["diffuse"] == [0.0] * 3
        assert light["specular"] == [0.0] * 3 and not light["culled"]
    assert max(_lights(result)["Key"]["ambient"]) > 0.0

    result = _check_point(s, facts, in_cone[len(in_cone) // 2])
    assert _lights(result)["Cone"]["spot"] > 0.5
    result = _check_point(s, facts, out_cone[len(out_cone) // 2])
    assert _lights(result)["Cone"]["spot"] == 0.0
    result = _check_point(s, facts, grazing[len(grazing) // 2])
    key = _lights(result)["Key"]
    assert 0.0 < key["n_dot_l"] < 0.08 and key["distance"] > 0.0 and 0.0 < key["att"] < 1.0

    camera = s.scene.camera.matrix_world
    view = np.array(result["view"])
    if local_viewer:
        to_eye = np.array(camera.translation) - np.array(result["point"])
        assert np.abs(view - to_eye / np.linalg.norm(to_eye)).max() < 1e-6
    else:
        assert np.abs(view - np.array(camera.col[2][:3])).max() < 1e-6
    assert _lights(result)["Sun"]["distance"] is None


def test_two_sided_back_face_is_lit_with_the_reversed_normal(gl):
    s = GLScene(64, 48)
    s.camera((0.0, -0.01, 4.0), target=(0.0, 0.0, 0.0), lens=40.0)
    s.set_scene(two_sided=True)
    material = s.material("Mat", ambient=0.1, diffuse=(0.8, 0.6, 0.4))
    s.sphere("Bowl", material, radius=1.0, bowl=True, segments=48, rings=24)
    s.light("POINT", (0.3, 0.2, 2.0), name="Key")
    s.apply()
    render = s.render()
    facts = _pixel_facts(s, render)
    inside = np.flatnonzero(facts["position"][:, 2] < -0.5)
    result = _check_point(s, facts, inside[len(inside) // 2])
    outward = np.array(result["point"]) / np.linalg.norm(result["point"])
    assert np.dot(result["normal"], outward) < -0.99  # the inside of the bowl: -n


def test_culled_light_is_listed_with_its_bound_and_left_out_of_the_sum(gl):
    s = GLScene(48, 36)
    s.camera((0.0, -6.0, 0.8), lens=60.0)
    material = s.material("Mat", diffuse=(0.6, 0.5, 0.4))
    s.sphere("Ball", material, segments=32, rings=16)
    s.light("POINT", (3.0, -2.5, 1.5), name="Key")
    s.light("POINT", (-3.0, -2.0, 1.0), name="Faint", diffuse=(2e-4, 2e-4, 2e-4))
    s.scene.gl_lighting.tolerance = 1e-3
    s.apply()
    render = s.render()
    facts = _pixel_facts(s, render)
    index = int(np.argmax(facts["Faint n·l"] + facts["Key n·l"]))
    result = _inspect(s, facts["position"][index])
    faint = _lights(result)["Faint"]
    assert faint["culled"] and 0.0 < faint["bound"] <= 1e-3
    contribution = faint["att"] * faint["spot"] * max(faint["diffuse"])
    assert 0.0 < contribution <= faint["bound"]
    assert not _lights(result)["Key"]["culled"] and _lights(result)["Key"]["bound"] is None
    expected = _reference(s, result["point"], result["normal"], exclude={"Faint"})
    assert np.abs(np.array(result["color"]) - expected).max() < 1e-5
    assert np.abs(np.array(result["color"]) - facts["color"][index]).max() < 1e-4


def test_a_light_hidden_at_this_frame_or_without_glossy_rays_is_explained_as_rendered(gl):
    """Keyed hidden from renders at this frame, the spot adds nothing; with Glossy ray
    visibility off, the point light adds no specular: as in the rendered pixel."""
    s = _scene(True, "BLINN")
    cone, key = (bpy.data.objects[name] for name in ("Cone", "Key"))
    cone.hide_render = False
    cone.keyframe_insert("hide_render", frame=1)
    cone.hide_render = True
    cone.keyframe_insert("hide_render", frame=2)
    key.visible_glossy = False
    s.scene.frame_set(2)
    render = s.render()
    facts = _pixel_facts(s, render)
    index = int(np.argmax(facts["Key n·l"] + facts["Cone n·l"]))
    result = _inspect(s, facts["position"][index])
    assert _lights(result)["Cone"]["diffuse"] == [0.0] * 3
    assert _lights(result)["Key"]["specular"] == [0.0] * 3
    assert max(_lights(result)["Key"]["diffuse"]) > 0.1
    lights, materials, scene = s.reference_dicts()
    by_name = {record.obj.name: light for record, light in zip(s.lights, lights, strict=True)}
    by_name["Key"]["specular"] = np.zeros(3)
    camera = s.scene.camera.matrix_world
    expected = ref.shade(np.array([result["point"]]), np.array([result["normal"]]),
                         np.zeros(1, bool), eye=np.array(camera.translation),
                         view_axis=np.array(camera.col[2][:3]),
                         lights=[by_name["Key"], by_name["Sun"]], material=materials["Mat"],
                         scene=scene)[0]
    assert np.abs(np.array(result["color"]) - expected).max() < 1e-5
    assert np.abs(np.array(result["color"]) - facts["color"][index]).max() < 1e-4


def test_the_typed_record_round_trips(gl):
    inspector = __import__(f"{gl.__name__}.addon.inspect.inspector", fromlist=["inspector"])
    s = _scene(False, "BLINN")
    obj = s.parts[0].obj
    record = inspector.inspect(bpy.context, obj, (0.0, -1.0, 0.0))
    assert isinstance(record, inspector.Inspection)
    assert isinstance(record.lights[0], inspector.LightInspection)
    assert record.object == "Ball" and record.material == "Mat"
    assert [light.name for light in record.lights] == ["Cone", "Key", "Sun"]
    assert inspector.Inspection.from_json(record.to_json()) == record
    assert np.allclose(record.point, (0.0, -1.0, 0.0), atol=2e-3)


# --- bad input: a clear error, nothing changed ---------------------------------------------


def _refused(match: str, **kwargs) -> None:
    before = td.dump_file()
    keys = set(bpy.context.scene.keys())
    with pytest.raises(RuntimeError, match=match):
        bpy.ops.gl_lighting.inspect(**kwargs)
    assert KEY not in bpy.context.scene
    assert set(bpy.context.scene.keys()) == keys
    td.assert_same(before, td.dump_file())


def test_bad_input_is_refused_clearly(gl):
    s = _scene(False, "BLINN")
    ball = s.parts[0].obj
    view_layer = bpy.context.view_layer

    view_layer.objects.active = None
    assert not bpy.ops.gl_lighting.inspect.poll()  # greyed out, with the reason
    _refused("No active object", location=(0.0, -1.0, 0.0))

    view_layer.objects.active = s.scene.camera
    _refused("camera object, not a mesh", location=(0.0, -1.0, 0.0))
    inspector = __import__(f"{gl.__name__}.addon.inspect.inspector", fromlist=["inspector"])
    with pytest.raises(inspector.InspectionError, match="not a mesh"):
        inspector.inspect(bpy.context, s.scene.camera, (0.0, -1.0, 0.0))

    view_layer.objects.active = ball
    _refused(r"from 'Ball' \(more than 0.1 of its size", location=(0.0, -5.0, 0.0))
    ball.hide_viewport = True  # not evaluated: its modifiers' surface is not at hand
    _refused("'Ball' is disabled in viewports", location=(0.0, -1.0, 0.0))
    ball.hide_viewport = False

    unlit = bpy.data.objects.new("Unlit", ball.data)  # the look's material, not the look
    s.scene.collection.objects.link(unlit)
    td.settle()  # the live look gives the material the user's shader for it
    view_layer.objects.active = unlit
    _refused("'Unlit' does not have the GL look", location=(0.0, -1.0, 0.0))
    s.scene.collection.objects.unlink(unlit)

    plain = s.material("Plain")
    other = s.sphere("Other", plain, location=(4.0, 0.0, 0.0))
    view_layer.objects.active = other.obj
    _refused("material 'Plain' does not carry the GL look", location=(4.0, -1.0, 0.0))

    other.obj.data.materials.clear()
    _refused("'Other' has no material at that point", location=(4.0, -1.0, 0.0))

    view_layer.objects.active = ball
    camera = s.scene.camera
    s.scene.camera = None
    _refused("no camera", location=(0.0, -1.0, 0.0))
    s.scene.camera = camera
    assert bpy.ops.gl_lighting.inspect(location=(0.0, -1.0, 0.0)) == {"FINISHED"}
    assert KEY in s.scene


def test_revert_takes_the_last_inspection_with_the_look(gl):
    s = _scene(False, "BLINN")
    _inspect(s, (0.0, -1.0, 0.0))
    assert gl.addon.inspect.inspector.last(s.scene) is not None
    assert bpy.ops.gl_lighting.revert() == {"FINISHED"}
    assert KEY not in s.scene


def test_inspect_under_gouraud_shading_explains_the_point_and_warns(gl, capfd):
    s = _scene(False, "BLINN")
    s.parts[0].obj.gl_lighting.shading = "GOURAUD"
    bpy.context.view_layer.objects.active = s.parts[0].obj
    s.scene.cursor.location = (0.3, -1.0, 0.2)
    capfd.readouterr()
    assert bpy.ops.gl_lighting.inspect() == {"FINISHED"}
    assert "Gouraud shading renders colours lit at the vertices" in capfd.readouterr().out
    result = json.loads(s.scene[KEY])
    expected = _reference(s, result["point"], result["normal"])
    assert np.abs(np.array(result["color"]) - expected).max() < 1e-5


def test_inspect_defaults_to_the_3d_cursor_and_follows_modifiers(gl):
    s = _scene(False, "BLINN")
    ball = s.parts[0].obj
    modifier = ball.modifiers.new("Bigger", "DISPLACE")
    modifier.strength = 0.5  # pushes the surface out along the normals: radius 1.5
    modifier.mid_level = 0.0
    bpy.context.view_layer.objects.active = ball
    s.scene.cursor.location = (0.0, -1.6, 0.0)
    assert bpy.ops.gl_lighting.inspect() == {"FINISHED"}
    result = json.loads(s.scene[KEY])
    assert abs(np.linalg.norm(result["point"]) - 1.5) < 5e-3
    assert result["point"][1] < -1.45


def test_scaled_rotated_mirrored_object(gl):
    """The normal matrix (inverse transpose) carries the interpolated normal to the world,
    also under non-uniform and negative scale."""
    s = GLScene(64, 48)
    s.camera((0.0, -6.0, 0.8), lens=60.0)
    s.set_scene(local_viewer=True)
    material = s.material("Mat", ambient=0.1, diffuse=(0.7, 0.6, 0.5), specular=0.6,
                          shininess=15.0)
    s.sphere("Ellipsoid", material, rotation_deg=(20.0, -35.0, 10.0), scale=(1.4, -0.7, 0.9),
             segments=48, rings=24)
    s.light("POINT", (3.0, -2.5, 1.5), name="Key", linear=0.05)
    s.light("SUN", name="Sun", toward=(-1.0, -1.0, 0.5), diffuse=(0.3, 0.3, 0.3))
    s.apply()
    facts = _pixel_facts(s, s.render())
    count = len(facts["position"])
    for index in (count // 5, count // 2, 4 * count // 5):
        _check_point(s, facts, index)


def test_objects_sharing_a_scaled_mesh(gl):
    """Cycles instances a mesh that two objects use (interpolated in object space) and
    moves a mesh of one object to world space (interpolated there): both are followed."""
    s = GLScene(64, 48)
    s.camera((0.0, -8.0, 0.5), lens=50.0)
    material = s.material("Mat", ambient=0.1, diffuse=(0.7, 0.6, 0.5), specular=0.6,
                          shininess=15.0)
    first = s.sphere("First", material, location=(-1.3, 0.0, 0.0), rotation_deg=(30, 0, 20),
                     scale=(1.2, 0.5, 0.8), segments=32, rings=16)
    second = bpy.data.objects.new("Second", first.obj.data)
    s.scene.collection.objects.link(second)
    second.location, second.scale = (1.3, 0.0, 0.0), (0.6, 1.0, 0.5)
    second.rotation_euler = (0.3, 0.5, 0.0)
    s.parts.append(type(first)(second, "Mat", "sphere", 1.0))
    s.light("POINT", (3.0, -2.5, 1.5), name="Key")
    s.apply()
    facts = _pixel_facts(s, s.render())
    for obj in (first.obj, second):
        x = obj.location.x
        near = np.flatnonzero(np.abs(facts["position"][:, 0] - x) < 0.3)
        index = near[len(near) // 3]
        bpy.context.view_layer.objects.active = obj
        assert bpy.ops.gl_lighting.inspect(location=tuple(facts["position"][index])) == \
            {"FINISHED"}
        result = json.loads(s.scene[KEY])
        assert result["object"] == obj.name
        assert np.abs(np.array(result["normal"]) - facts["normal"][index]).max() < 1e-4
        assert np.abs(np.array(result["color"]) - facts["color"][index]).max() < 1e-4


def test_an_object_a_collection_instance_also_draws(gl):
    """Drawn itself and by an Empty (out of view), the mesh is one geometry of two Cycles
    objects, instanced: interpolated in object space (world space: up to 0.15 off here)."""
    s = GLScene(64, 48)
    s.camera((0.0, -8.0, 0.5), lens=50.0)
    material = s.material("Mat", ambient=0.1, diffuse=(0.7, 0.6, 0.5), specular=0.6,
                          shininess=15.0)
    ball = s.sphere("Ball", material, rotation_deg=(30, 0, 20), scale=(1.4, 0.4, 0.8),
                    segments=12, rings=6).obj
    asset = bpy.data.collections.new("Asset")
    s.scene.collection.children.link(asset)
    asset.objects.link(ball)
    s.scene.collection.objects.unlink(ball)
    empty = bpy.data.objects.new("Asset instance", None)
    empty.instance_type, empty.instance_collection = "COLLECTION", asset
    empty.location = (0.0, 30.0, 0.0)
    s.scene.collection.objects.link(empty)
    s.light("POINT", (3.0, -2.5, 1.5), name="Key")
    s.apply()
    facts = _pixel_facts(s, s.render())
    for index in range(0, len(facts["position"]), 23):
        result = _inspect(s, facts["position"][index])
        assert np.abs(np.array(result["normal"]) - facts["normal"][index]).max() < 1e-4
        assert np.abs(np.array(result["color"]) - facts["color"][index]).max() < 1e-4
