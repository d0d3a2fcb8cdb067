"""Bad or unusual input: each case gets a clear report, and nothing the add-on cannot handle
is changed (``tree_dump.dump_file()`` compared before and after).

With ``bpy.ops`` in background mode an ERROR report raises ``RuntimeError`` carrying the
message; WARNING and INFO reports are printed on stdout (read here with ``capfd``).
"""

from __future__ import annotations

import math
import random

import bpy
import numpy as np
import pytest
import tree_dump as td
from exact_render import render, set_up_exact_cycles

BACKUP = "gl_lighting_backup"
SHADINGS = ("PHONG", "GOURAUD", "FLAT")


def snapshot() -> dict:
    td.settle()
    return td.dump_file()


def apply_ok(capfd=None, **kwargs) -> str:
    """Apply, which must finish; the reports it printed."""
    if capfd is not None:
        capfd.readouterr()
    assert bpy.ops.gl_lighting.apply(**kwargs) == {"FINISHED"}
    return capfd.readouterr().out if capfd is not None else ""


def apply_fails(*words: str) -> str:
    """Apply, which must stop with an error mentioning every one of ``words``."""
    with pytest.raises(RuntimeError) as error:
        bpy.ops.gl_lighting.apply()
    message = str(error.value)
    for word in words:
        assert word.lower() in message.lower(), message
    return message


def quad_scene(shading: str = "PHONG") -> bpy.types.Scene:
    scene = td.basic_scene()
    scene.gl_lighting.shading = shading
    return scene


# --- scene problems ------------------------------------------------------------------------


@pytest.mark.parametrize("local_viewer", [False, True])
def test_no_camera_applies_and_reverts(gl, local_viewer):
    """GL always has an eye: without a camera the look still applies (the view that draws
    is the eye), and revert gives everything back."""
    scene = bpy.context.scene
    td.add_light(scene)
    material = td.make_textured()
    td.add_mesh_object("Object", material)
    scene.gl_lighting.local_viewer = local_viewer
    assert scene.camera is None
    before = snapshot()
    apply_ok()
    assert BACKUP in material
    assert bpy.ops.gl_lighting.revert() == {"FINISHED"}
    td.assert_same(before, snapshot())


def test_camera_removed_after_apply(gl, capfd):
    """Deleting the camera while applied must not break the file or lose the backup."""
    scene = quad_scene()
    material = td.make_textured()
    td.add_mesh_object("Object", material)
    before = snapshot()
    apply_ok()
    bpy.data.objects.remove(scene.camera)
    td.settle()
    assert BACKUP in material
    assert bpy.ops.gl_lighting.revert() == {"FINISHED"}
    after = snapshot()
    for dump in (before, after):
        dump["objects"].pop("Camera", None)
    td.assert_same(before, after)


def test_area_light_is_left_out_with_a_warning(gl, capfd, tmp_path):
    """An area light has no GL counterpart: a warning names it, the other lights still
    work, and the picture is what it is without the area light."""
    scene = quad_scene()
    td.add_light(name="Panel", kind="AREA")
    material = td.new_material("M")
    td.add_mesh_object("Object", material, mesh=td.grid_mesh("Quad", 3.0))
    set_up_exact_cycles(scene, 16, 12)
    before = snapshot()
    out = apply_ok(capfd)
    assert "'Panel'" in out and "area" in out.lower(), out
    assert BACKUP in material
    groups = [g.name for g in bpy.data.node_groups]
    assert any(g.startswith("GL Light · Lamp") for g in groups), groups
    assert not any("Panel" in g for g in groups), groups
    assert "gl_diffuse" not in bpy.data.lights["Panel"]
    with_area = render(scene, tmp_path / "with.exr")
    assert with_area.color[with_area.covered].max() > 0.1
    assert bpy.ops.gl_lighting.revert() == {"FINISHED"}
    td.assert_same(before, snapshot())
    bpy.data.objects.remove(bpy.data.objects["Panel"])
    apply_ok()
    np.testing.assert_array_equal(render(scene, tmp_path / "without.exr").color,
                                  with_area.color)


def test_only_an_area_light(gl, capfd):
    """No GL light at all: still the GL look (emission + global ambient), and a warning."""
    scene = bpy.context.scene
    td.add_camera(scene)
    td.add_light(name="Panel", kind="AREA")
    material = td.new_material("M")
    td.add_mesh_object("Object", material)
    before = snapshot()
    out = apply_ok(capfd)
    assert "Panel" in out, out
    assert BACKUP in material
    assert bpy.ops.gl_lighting.revert() == {"FINISHED"}
    td.assert_same(before, snapshot())


def test_more_than_eight_lights_work_with_a_note(gl, capfd):
    quad_scene()
    for i in range(9):
        td.add_light(name=f"Extra {i}", location=(i - 4.0, -3.0, 2.0))
    material = td.new_material("M")
    td.add_mesh_object("Object", material)
    before = snapshot()
    out = apply_ok(capfd)
    assert "10 lights" in out and "8" in out, out
    lights = [g for g in bpy.data.node_groups if g.name.startswith("GL Light · ")]
    assert len(lights) == 10
    assert bpy.ops.gl_lighting.revert() == {"FINISHED"}
    td.assert_same(before, snapshot())


# --- objects that cannot be lit ------------------------------------------------------------


def _volume_and_grease_pencil(material) -> None:
    volume_data = bpy.data.volumes.new("Smoke")
    volume_data.materials.append(material)
    bpy.context.scene.collection.objects.link(bpy.data.objects.new("Smoke", volume_data))
    pencil = bpy.data.objects.new("Sketch", bpy.data.grease_pencils.new("Sketch"))
    bpy.context.scene.collection.objects.link(pencil)


def test_volume_and_grease_pencil_alone_are_refused_in_one_report(gl):
    quad_scene()
    _volume_and_grease_pencil(td.make_textured("In Smoke"))
    before = snapshot()
    message = apply_fails("'Smoke' (volume)", "'Sketch' (grease", "no surface")
    assert message.count("Skipped") <= 1 and message.count("Smoke") == 1, message
    td.assert_same(before, snapshot())


def test_volume_and_grease_pencil_are_named_once_next_to_a_mesh(gl, capfd):
    quad_scene()
    in_smoke = td.make_textured("In Smoke")
    _volume_and_grease_pencil(in_smoke)
    material = td.new_material("M")
    td.add_mesh_object("Object", material)
    before = snapshot()
    out = apply_ok(capfd)
    skipped = [line for line in out.splitlines() if "Skipped" in line]
    assert len(skipped) == 1 and "'Smoke'" in skipped[0] and "'Sketch'" in skipped[0], out
    assert BACKUP in material
    td.assert_same(before["materials"]["In Smoke"], td.dump_file()["materials"]["In Smoke"])
    assert bpy.ops.gl_lighting.revert() == {"FINISHED"}
    td.assert_same(before, snapshot())


def test_objects_without_materials_are_refused_with_reasons(gl):
    quad_scene()
    td.add_mesh_object("Bare")
    empty_slot = td.add_mesh_object("Empty Slot")
    empty_slot.data.materials.append(None)
    before = snapshot()
    apply_fails("Bare", "Empty Slot", "material")
    td.assert_same(before, snapshot())


def test_objects_without_materials_are_skipped_next_to_a_lit_one(gl, capfd):
    quad_scene("GOURAUD")
    td.add_mesh_object("Bare")
    material = td.new_material("M")
    td.add_mesh_object("Object", material)
    before = snapshot()
    out = apply_ok(capfd)
    assert "'Bare'" in out and "no material" in out, out
    assert not bpy.data.objects["Bare"].modifiers
    assert bpy.ops.gl_lighting.revert() == {"FINISHED"}
    td.assert_same(before, snapshot())


def test_grease_pencil_is_said_to_be_unsupported(gl, capfd):
    quad_scene()
    td.add_mesh_object("Object", td.new_material("M"))
    bpy.ops.object.grease_pencil_add(type="EMPTY")
    drawing = bpy.context.active_object
    out = apply_ok(capfd)
    assert f"'{drawing.name}' (grease pencil)" in out and "no surface" in out, out
    assert "convert it to a mesh" not in out, out


def _faceless(name: str, material, kind: str) -> bpy.types.Object:
    mesh = bpy.data.meshes.new(name)
    if kind == "edges":
        mesh.from_pydata([(0, 0, 0), (1, 0, 0), (1, 0, 1)], [(0, 1), (1, 2)], [])
    elif kind == "points":
        mesh.from_pydata([(0, 0, 0), (1, 0, 0)], [], [])
    mesh.update()
    return td.add_mesh_object(name, material, mesh=mesh)


@pytest.mark.parametrize("shading", SHADINGS)
@pytest.mark.parametrize("kind", ("empty", "points", "edges"))
def test_mesh_without_faces(gl, tmp_path, kind, shading):
    scene = quad_scene(shading)
    material = td.make_textured("Wire")
    _faceless("Wire", material, kind)
    lit = td.new_material("Lit")
    td.add_mesh_object("Quad", lit)
    before = snapshot()
    apply_ok()
    td.settle()  # evaluating the (GOURAUD/FLAT) modifier on no faces must not fail
    set_up_exact_cycles(scene, 16, 12)
    assert np.isfinite(render(scene, tmp_path / "r.exr").color).all()
    assert bpy.ops.gl_lighting.revert() == {"FINISHED"}
    td.assert_same(before, snapshot())


# --- data the add-on may not edit ----------------------------------------------------------


@pytest.fixture
def library_material(tmp_path):
    """A material linked from a library .blend (read-only here)."""
    lib_material = td.make_textured("Library Material")
    path = tmp_path / "library.blend"
    bpy.data.libraries.write(str(path), {lib_material}, fake_user=True)
    bpy.data.materials.remove(lib_material)
    for image in list(bpy.data.images):
        bpy.data.images.remove(image)
    with bpy.data.libraries.load(str(path), link=True) as (source, target):
        target.materials = ["Library Material"]
    material = target.materials[0]
    assert material.library is not None
    return material


def test_linked_material_alone_is_refused(gl, library_material):
    quad_scene()
    td.add_mesh_object("Object", library_material)
    before = snapshot()
    apply_fails("Library Material", "linked")
    td.assert_same(before, snapshot())


@pytest.mark.parametrize("shading", SHADINGS)
def test_linked_material_is_skipped_and_untouched(gl, capfd, library_material, shading):
    quad_scene(shading)
    td.add_mesh_object("Linked", library_material)
    local = td.new_material("Local")
    both = td.add_mesh_object("Both", local)
    both.data.materials.append(library_material)
    before = snapshot()
    out = apply_ok(capfd)
    assert "Library Material" in out and "linked" in out.lower(), out
    assert out.count("is linked from") == 1, out  # once, though two objects use it
    assert BACKUP in local
    name = library_material.name_full
    td.assert_same(before["materials"][name], td.dump_file()["materials"][name],
                   "the linked material")
    assert BACKUP not in library_material
    assert bpy.ops.gl_lighting.revert() == {"FINISHED"}
    td.assert_same(before, snapshot())


# --- values --------------------------------------------------------------------------------


def _owners() -> list[tuple[str, object, object]]:
    """(label, ID, its gl_lighting group) for a material, a point light and the scene."""
    material = bpy.data.materials["M"]
    light = bpy.data.lights["Lamp"]
    scene = bpy.context.scene
    return [("material", material, material.gl_lighting), ("light", light, light.gl_lighting),
            ("scene", scene, scene.gl_lighting)]


def _gl_values(gl) -> list[tuple[str, str, object]]:
    """(owner label, property name, Parameter) of every GL value."""
    parameters = gl.node_groups.equation.parameters
    return ([("material", p.name, p) for p in parameters.MATERIAL_PARAMETERS]
            + [("light", p.name, p) for p in parameters.LIGHT_PARAMETERS]
            + [("scene", p.name, p) for p in parameters.SCENE_PARAMETERS])


BAD = (float("nan"), float("inf"), -float("inf"), -1.0, -1e-6, 1e30)


def _value_scene() -> None:
    quad_scene()
    td.add_mesh_object("Object", td.new_material("M"))


def _outcome(group, name: str, parameter, value, id_, capfd) -> str | None:
    """Set one bad value; what went wrong, or None if it was handled acceptably."""
    before = td._idprops(id_).get(parameter.key)
    capfd.readouterr()
    try:
        setattr(group, name, (value,) * 3 if parameter.is_color else value)
    except (ValueError, TypeError) as error:
        raised, message = True, str(error)
    else:
        raised, message = False, capfd.readouterr().err
    stored = td._idprops(id_).get(parameter.key)
    values = stored if isinstance(stored, tuple) else (stored,)
    if stored is not None and not all(math.isfinite(v) for v in values):
        return f"stored a non-finite value {stored}"
    if stored is not None and not all(parameter.min <= v <= parameter.max for v in values):
        return f"stored an out-of-range value {stored}"
    if stored == before:  # rejected: it must say so, naming the GL parameter
        if raised or "ValueError" in message:
            return None if parameter.gl_name in message else (
                f"the message does not name {parameter.gl_name}: {message[-200:]!r}")
        limit = parameter.min if value < parameter.min else parameter.max
        if math.isnan(value) or before is None or \
                before != ((limit,) * 3 if parameter.is_color else limit):
            return f"silently ignored ({message[-200:]!r})"
        return None  # clamped onto the value it already had
    # changed: only Blender's usual clamping of an out-of-range number onto the limit is fine
    if math.isnan(value):
        return f"NaN became {stored}"
    limit = parameter.min if value < parameter.min else parameter.max
    if values != (limit,) * len(values):
        return f"stored {stored}"
    return None


def test_bad_values_are_rejected_clearly(gl, capfd):
    """Every GL property refuses NaN and handles ±inf, negative and beyond-range values:
    the assignment raises ValueError, or (Blender swallows exceptions in property setters)
    stores nothing and prints a ValueError naming the GL parameter, or clamps onto the limit
    (Blender's convention for out-of-range numbers). Nothing non-finite or out of range is
    ever stored."""
    _value_scene()
    apply_ok()
    owners = {label: (id_, group) for label, id_, group in _owners()}
    problems = []
    for label, name, parameter in _gl_values(gl):
        id_, group = owners[label]
        for bad in BAD:
            problem = _outcome(group, name, parameter, bad, id_, capfd)
            if problem:
                problems.append(f"{label}.gl_lighting.{name} = {bad}: {problem}")
    assert not problems, "\n".join(problems)


def test_tolerance_refuses_nan(gl, capfd):
    scene = bpy.context.scene
    scene.gl_lighting.tolerance = 1.0 / 256
    capfd.readouterr()
    try:
        scene.gl_lighting.tolerance = float("nan")
    except ValueError as error:
        message = str(error)
    else:
        message = capfd.readouterr().err
    assert scene.gl_lighting.tolerance == 1.0 / 256
    assert "tolerance" in message and "NaN" in message, message
    scene.gl_lighting.tolerance = 5.0  # beyond the range: clamped, as Blender clamps
    assert scene.gl_lighting.tolerance == 1.0


@pytest.mark.parametrize("shading", SHADINGS)
def test_raw_infinite_light_colour_saturates(gl, tmp_path, shading):
    """``light["gl_diffuse"] = (inf,)*3`` by hand counts as the largest colour: with clamp
    on, every pixel the light reaches is white; the light never vanishes."""
    scene = quad_scene(shading)
    td.add_mesh_object("Object", td.new_material("M"), mesh=td.grid_mesh("Quad", 3.0))
    set_up_exact_cycles(scene, 16, 12)
    bpy.data.lights["Lamp"]["gl_diffuse"] = (math.inf,) * 3
    apply_ok()
    result = render(scene, tmp_path / "inf.exr")
    assert result.covered.sum() > 50
    np.testing.assert_allclose(result.color[result.covered], 1.0, atol=1e-6)  # interpolated


def test_nan_is_never_stored_nor_rendered(gl, tmp_path):
    _value_scene()
    scene = bpy.context.scene
    set_up_exact_cycles(scene, 16, 12)
    apply_ok()
    for label, name, parameter in _gl_values(gl):
        group = {lb: g for lb, _id, g in _owners()}[label]
        try:
            setattr(group, name, (float("nan"),) * 3 if parameter.is_color else float("nan"))
        except ValueError:
            pass
    for id_ in (bpy.data.materials["M"], bpy.data.lights["Lamp"], scene):
        for key, value in td._idprops(id_).items():
            values = value if isinstance(value, tuple) else (value,)
            assert ("nan",) not in values and not any(
                isinstance(v, float) and math.isnan(v) for v in values), (id_.name, key)
    assert np.isfinite(render(scene, tmp_path / "nan.exr").color).all()


def test_huge_values_render_finite(gl, tmp_path):
    """Every GL value at the top of its range (and k_c = k_l = k_q = 0) renders finite
    pixels, clamped or not, in every shading mode."""
    scene = quad_scene()
    td.add_light(name="Spot", kind="SPOT", location=(0.0, -3.0, 0.0)).rotation_euler = (
        math.pi / 2, 0.0, 0.0)
    td.add_light(name="Sun", kind="SUN")
    td.add_mesh_object("Object", td.new_material("M"), mesh=td.grid_mesh("Big", 4.0))
    set_up_exact_cycles(scene, 16, 12)
    apply_ok()
    owners = {label: group for label, _id, group in _owners()}
    for label, name, parameter in _gl_values(gl):
        value = parameter.max
        setattr(owners[label], name, (value,) * 3 if parameter.is_color else value)
    for light in bpy.data.lights:
        if light.type != "AREA":
            for key in ("constant_attenuation", "linear_attenuation", "quadratic_attenuation"):
                setattr(light.gl_lighting, key, 0.0)
    bad = []
    for clamp in (True, False):
        scene.gl_lighting.clamp = clamp
        for shading in SHADINGS:
            scene.gl_lighting.shading = shading
            result = render(scene, tmp_path / f"{clamp}-{shading}.exr")
            assert result.covered.any()
            if not np.isfinite(result.color).all():
                bad.append((clamp, shading, int((~np.isfinite(result.color)).sum())))
    assert not bad, f"non-finite pixels (clamp, shading, count): {bad}"


def _random_value(rng: random.Random, parameter) -> float:
    choice = rng.random()
    if choice < 0.2:
        return 0.0
    if choice < 0.35:
        return parameter.max
    if choice < 0.5:
        return rng.uniform(0.0, 1e-30)
    if choice < 0.8:
        return rng.uniform(0.0, 2.0)
    return 10.0 ** rng.uniform(-8, math.log10(parameter.max))


def _maybe_wrong_type(rng: random.Random, id_: bpy.types.ID, parameter) -> None:
    """Now and then, the raw custom property overwritten with a value of another type."""
    if rng.random() < 0.1:
        id_[parameter.key] = WRONG_TYPES[rng.choice(list(WRONG_TYPES))](parameter)


def test_fuzz_random_values_render_finite(gl, tmp_path):
    """Random (seeded) values and switches through the Python API, now and then a raw
    property of the wrong type, random light types and shading modes: every render is
    finite, and revert restores the user's file."""
    rng = random.Random(20241212)
    scene = quad_scene()
    sphere_mesh = bpy.data.meshes.new("Sphere")
    import bmesh

    bm = bmesh.new()
    bmesh.ops.create_uvsphere(bm, u_segments=8, v_segments=6, radius=1.2)
    bm.to_mesh(sphere_mesh)
    bm.free()
    materials = [td.make_textured(), td.make_two_outputs(), td.new_material("M")]
    td.add_mesh_object("Sphere", *materials, mesh=sphere_mesh)
    for i, polygon in enumerate(sphere_mesh.polygons):
        polygon.material_index = i % 3
    td.add_mesh_object("Back", materials[2], mesh=td.grid_mesh("Back", 5.0),
                       location=(0.0, 2.0, 0.0))
    set_up_exact_cycles(scene, 16, 12)
    parameters = gl.node_groups.equation.parameters
    before = snapshot()
    apply_ok()
    bad = []
    for round_ in range(8):
        for obj in [o for o in scene.objects if o.type == "LIGHT"]:
            bpy.data.objects.remove(obj)
        for i in range(rng.randint(0, 3)):
            light = td.add_light(name=f"L{round_}.{i}", kind=rng.choice(("POINT", "SPOT", "SUN")),
                                 location=tuple(rng.uniform(-3, 3) for _ in range(3)))
            light.rotation_euler = tuple(rng.uniform(-math.pi, math.pi) for _ in range(3))
            light.data.gl_lighting.mode = rng.choice(("CLASSIC", "CLASSIC", "PHYSICAL"))
            if light.data.type == "SPOT":
                light.data.spot_size = rng.uniform(0.01, math.pi)
            for p in parameters.LIGHT_PARAMETERS:
                v = _random_value(rng, p)
                setattr(light.data.gl_lighting, p.name, (v, rng.random(), v) if p.is_color else v)
                _maybe_wrong_type(rng, light.data, p)
        for material in materials:
            for p in parameters.MATERIAL_PARAMETERS:
                v = _random_value(rng, p)
                setattr(material.gl_lighting, p.name, (v, 0.5, v) if p.is_color else v)
                _maybe_wrong_type(rng, material, p)
        settings = scene.gl_lighting
        settings.global_ambient = (_random_value(rng, parameters.SCENE_PARAMETERS[0]),) * 3
        settings.local_viewer = rng.random() < 0.5
        settings.two_sided = rng.random() < 0.5
        settings.clamp = rng.random() < 0.5
        settings.specular_model = rng.choice(("BLINN", "PHONG"))
        settings.shading = rng.choice(SHADINGS)
        apply_ok()
        result = render(scene, tmp_path / f"fuzz{round_}.exr")
        if not result.covered.any():
            bad.append((round_, "nothing covered"))
        if not np.isfinite(result.color).all():
            state = {k: v for k, v in td._idprops(materials[0]).items() if k.startswith("gl_")}
            bad.append((round_, settings.shading, settings.clamp,
                        int((~np.isfinite(result.color)).sum()), state,
                        {o.name: dict(o.data.items()) for o in scene.objects
                         if o.type == "LIGHT"}))
    assert not bad, "\n".join(map(repr, bad))
    assert bpy.ops.gl_lighting.revert() == {"FINISHED"}
    after = snapshot()
    # The fuzzed GL values are the user's now (revert keeps tuned values); the rest is back.
    for dump in (before, after):
        for material in dump["materials"].values():
            material["custom"] = {k: v for k, v in material["custom"].items()
                                  if not k.startswith("gl_")}
    td.assert_same(before["materials"], after["materials"])
    assert after["node_groups"] == before["node_groups"]
    td.assert_same(before["objects"]["Sphere"], after["objects"]["Sphere"])


# --- raw custom properties of the wrong type ----------------------------------------------

# What an artist or a script may put into the public ``gl_*`` custom properties by hand.
WRONG_TYPES = {
    "string": lambda parameter: "red",
    "wrong shape": lambda parameter: 0.5 if parameter.is_color else (1.0, 2.0, 3.0),
    "two items": lambda parameter: (0.3, 0.4) if parameter.is_color else {"value": 1.0},
}


def _raw_scene() -> bpy.types.Scene:
    scene = quad_scene()
    spot = td.add_light(name="Spot", kind="SPOT", location=(0.0, -3.0, 0.0))
    spot.rotation_euler = (math.pi / 2, 0.0, 0.0)
    td.add_mesh_object("Object", td.new_material("M"), mesh=td.grid_mesh("Quad", 3.0))
    set_up_exact_cycles(scene, 16, 12)
    return scene


def _raw_owners(gl) -> list[tuple[bpy.types.ID, object]]:
    parameters = gl.node_groups.equation.parameters
    return ([(bpy.data.materials["M"], p) for p in parameters.MATERIAL_PARAMETERS]
            + [(light, p) for light in bpy.data.lights for p in parameters.LIGHT_PARAMETERS]
            + [(bpy.context.scene, p) for p in parameters.SCENE_PARAMETERS])


@pytest.mark.parametrize("shading", ("PHONG", "GOURAUD"))
@pytest.mark.parametrize("kind", list(WRONG_TYPES))
def test_wrongly_typed_raw_values_count_as_their_default(gl, capfd, tmp_path, shading, kind):
    """Every GL custom property set by hand to a value of another type: Apply, edits and
    Revert never raise, a warning names each property and says its default is used, the
    picture is the one of the defaults, and Revert leaves the user's file as it was (their
    odd values included). Set to a right value, the property takes effect at once."""
    scene = _raw_scene()
    scene.gl_lighting.shading = shading
    apply_ok()
    defaults = render(scene, tmp_path / "defaults.exr")
    assert defaults.color[defaults.covered].max() > 0.1
    assert bpy.ops.gl_lighting.revert() == {"FINISHED"}
    for id_, parameter in _raw_owners(gl):
        id_[parameter.key] = WRONG_TYPES[kind](parameter)
    before = snapshot()
    out = apply_ok(capfd)
    for id_, parameter in _raw_owners(gl):
        assert f"'{id_.name}': {parameter.key} = " in out and "treated as its default" in out, (
            parameter.key, out)
    got = render(scene, tmp_path / "wrong.exr")
    np.testing.assert_array_equal(got.color, defaults.color)
    # edits run the depsgraph handlers: a light move, another odd value, a frame change
    bpy.data.objects["Lamp"].location.x += 0.5
    bpy.data.lights["Lamp"]["gl_diffuse"] = "blue"
    td.settle()
    scene.frame_set(2)
    material = bpy.data.materials["M"]
    material["gl_diffuse"] = (0.0, 0.0, 1.0)  # fixed: used at once, through the rebuild
    td.settle()
    fixed = render(scene, tmp_path / "fixed.exr")
    lit = fixed.color[fixed.covered]
    assert lit[:, 2].max() > 0.1 and np.abs(lit - defaults.color[defaults.covered]).max() > 0.05
    parameters = gl.node_groups.equation.parameters
    odd_diffuse = {id_: WRONG_TYPES[kind](parameters.by_name(group)["diffuse"])
                   for id_, group in ((material, parameters.MATERIAL_PARAMETERS),
                                      (bpy.data.lights["Lamp"], parameters.LIGHT_PARAMETERS))}
    for id_, value in odd_diffuse.items():  # back to the user's odd values
        id_["gl_diffuse"] = value
    scene.frame_set(1)
    bpy.data.objects["Lamp"].location.x -= 0.5
    assert bpy.ops.gl_lighting.revert() == {"FINISHED"}
    td.assert_same(before, snapshot())
    assert "Traceback" not in capfd.readouterr().err


# --- odd names -----------------------------------------------------------------------------

ODD = {
    "material": 'Mat "x" [1]',
    "material2": "Ünïcode ☀ \\ back'slash",
    "object": "Ünïcode ☀",
    "light": "Lamp.001",
    "light2": 'Lamp "quoted" [0]',
    "scene": 'Scène "1" [a.b]',
    "mesh": "Mesh.007",
}


@pytest.mark.parametrize("shading", SHADINGS)
def test_odd_names(gl, tmp_path, shading):
    scene = bpy.context.scene
    scene.name = ODD["scene"]
    td.add_camera(scene)
    td.add_light(scene, ODD["light"])
    spot = td.add_light(scene, ODD["light2"], kind="SPOT", location=(0.0, -3.0, 0.0))
    spot.rotation_euler = (math.pi / 2, 0.0, 0.0)
    spot.data.gl_lighting.diffuse = spot.data.gl_lighting.specular = (0.2, 0.2, 0.2)
    scene.gl_lighting.shading = shading
    first = td.make_textured(ODD["material"])
    second = td.make_user_group(ODD["material2"], group_name='Group "g" [1].002')
    first.gl_lighting.specular = (0.2, 0.2, 0.2)
    first.gl_lighting.shininess = 10.0
    td.add_mesh_object(ODD["object"], first, second, mesh=td.grid_mesh(ODD["mesh"], 3.0))
    set_up_exact_cycles(scene, 16, 12)
    reference = render(scene, tmp_path / "user.exr")
    before = snapshot()
    apply_ok()
    for material in (first, second):
        assert BACKUP in material
    assert_drivers_valid()
    lit = render(scene, tmp_path / "gl.exr")
    assert lit.covered.any() and np.isfinite(lit.color).all()
    assert lit.color[lit.covered].max() > 0.0
    # Moving a light moves the lighting: the drivers found the oddly named objects.
    bpy.data.objects[ODD["light"]].location.z += 5.0
    bpy.data.lights[ODD["light"]].gl_lighting.diffuse = (0.0, 0.2, 0.1)
    moved = render(scene, tmp_path / "moved.exr")
    assert not np.array_equal(moved.color, lit.color)
    bpy.data.objects[ODD["light"]].location.z -= 5.0
    bpy.data.lights[ODD["light"]].gl_lighting.diffuse = (1.0, 1.0, 1.0)
    assert bpy.ops.gl_lighting.revert() == {"FINISHED"}
    td.assert_same(before, snapshot())
    again = render(scene, tmp_path / "reverted.exr")
    np.testing.assert_array_equal(again.color, reference.color)


def assert_drivers_valid() -> None:
    bad = []
    trees = [m.node_tree for m in bpy.data.materials if m.node_tree] + list(
        bpy.data.node_groups)
    for tree in trees:
        anim = tree.animation_data
        for fc in anim.drivers if anim else ():
            if not fc.driver.is_valid:
                bad.append((tree.name, fc.data_path, fc.driver.expression))
    assert not bad, bad


def _name_limit() -> int:
    """Longest ID name in bytes (63 before Blender 5.0, 255 since)."""
    probe = bpy.data.texts.new("x" * 400)
    limit = len(probe.name.encode())
    bpy.data.texts.remove(probe)
    return limit


@pytest.mark.parametrize("shading", ("PHONG", "GOURAUD"))
def test_longest_names(gl, shading):
    """Lights and a scene with names as long as Blender allows (and differing only at the
    end): the prefixed group names do not fit, yet every light keeps its own group and
    applying again reuses them: no '.001' copies, the same groups."""
    limit = _name_limit()
    scene = quad_scene(shading)
    scene.name = "S" * (limit - 2) + "_1"
    a = td.add_light(name="L" * (limit - 2) + "_A", location=(3.0, -3.0, 0.0))
    b = td.add_light(name="L" * (limit - 2) + "_B", location=(-3.0, -3.0, 0.0))
    assert a.name != b.name and len(a.name.encode()) == limit
    a.data.gl_lighting.diffuse = (1.0, 0.0, 0.0)
    b.data.gl_lighting.diffuse = (0.0, 0.0, 1.0)
    material = td.new_material("M")
    td.add_mesh_object("Object", material)
    apply_ok()
    first = sorted(g.name for g in bpy.data.node_groups)
    if shading == "PHONG":
        lights = [g for g in first if g.startswith("GL Light")]
        assert len(lights) == 3, lights
    else:  # per vertex, each light's values are driven into its own term node
        chunk = bpy.data.node_groups[next(g for g in first if g.startswith("GL Sum"))]
        read = {target.id.name for fcurve in chunk.animation_data.drivers
                for variable in fcurve.driver.variables for target in variable.targets
                if target.id is not None}
        assert {a.name, b.name} <= read, read
    for _ in range(2):
        apply_ok()
        again = sorted(g.name for g in bpy.data.node_groups)
        assert again == first, f"groups after re-applying: {again}\nfirst: {first}"


@pytest.mark.skipif(not td.IS_5, reason="names are limited to 63 bytes before Blender 5.0")
def test_light_name_longer_than_63_characters(gl):
    """Blender 5.0 allows 255-byte names; custom property keys stay limited to 63. Apply
    must work (or refuse cleanly, changing nothing), and revert must clean up."""
    quad_scene()
    td.add_light(name="Rim light " + "x" * 60)
    td.add_mesh_object("Object", td.new_material("M"))
    values = td.dump_values()
    before = snapshot()
    try:
        bpy.ops.gl_lighting.apply()
    except RuntimeError as error:
        assert "Traceback" not in str(error), f"apply crashed: {str(error)[-300:]}"
        td.assert_same(values, td.dump_values(), "GL values after a refused apply")
        td.assert_same(before, snapshot())
        return
    assert bpy.ops.gl_lighting.revert() == {"FINISHED"}
    td.assert_same(values, td.dump_values(), "GL values after revert")
    td.assert_same(before, snapshot())
