"""GL calls into Blender (``import_code``), the round trip through the GL_CALLS export, and
the operators: a round trip gives every GL value back (1e-6) and the same render (1e-5); a
text that cannot be parsed changes nothing (tree_dump); what cannot be placed is listed."""

from __future__ import annotations

import math
from pathlib import Path

import bpy
import code_scenes
import exact_render
import numpy as np
import pytest
import tree_dump
from mathutils import Vector

RED_BOOK = """
#include <GL/glut.h>
/*  light.c, as the Red Book's chapter 5 sets it up (plus a second, unused light) */
void init(void)
{
   GLfloat mat_specular[] = { 1.0, 1.0, 1.0, 1.0 };
   GLfloat mat_shininess[] = { 50.0 };
   GLfloat light_position[] = { 1.0, 1.0, 1.0, 0.0 };
   GLfloat dim[4] = { 0.25f, 0.5f };   // C fills the rest with 0

   glClearColor (0.0, 0.0, 0.0, 0.0);
   glShadeModel (GL_SMOOTH);
   glMaterialfv(GL_FRONT, GL_SPECULAR, mat_specular);
   glMaterialfv(GL_FRONT, GL_SHININESS, mat_shininess);
   glLightfv(GL_LIGHT0, GL_POSITION, light_position);
   glLightfv(GL_LIGHT0 + 1, GL_DIFFUSE, dim);
   glLightModelfv(GL_LIGHT_MODEL_AMBIENT, (GLfloat[]){0.1f, .1f, 1e-1F, 1});
   glEnable(GL_LIGHTING);
   glEnable(GL_LIGHT0);
   glEnable(GL_DEPTH_TEST);
}
"""


def _gl_values(gl, scene, material) -> dict:
    """Every GL value of the scene for ``material``, by (what, GL name)."""
    state = gl.addon.code.gl_scene.read(scene, material).state
    values = {("model", k): v for k, v in state.light_model.items()}
    values |= {("material", k): v for k, v in state.material.items()}
    for index, light in state.lights.items():
        values |= {(f"GL_LIGHT{index}", k): v for k, v in light.items()}
    return values


def _fresh_scene(built: dict) -> tuple[bpy.types.Scene, bpy.types.Object]:
    """A new scene with a copy of the object (its own, default material) and of the camera."""
    scene = bpy.data.scenes.new("Fresh")
    obj = built["object"].copy()
    obj.data = built["object"].data.copy()
    obj.data.materials.clear()
    obj.data.materials.append(bpy.data.materials.new("Fresh"))
    scene.collection.objects.link(obj)
    camera = built["camera"].copy()
    scene.collection.objects.link(camera)
    scene.camera = camera
    return scene, obj


def test_round_trip_gives_every_value_and_the_render_back(gl, tmp_path):
    built = code_scenes.build("GOURAUD")
    scene, jade = built["scene"], built["materials"][0]
    built["object"].data.materials.pop(index=1)  # one material: glMaterial sets one
    gl.addon.look.apply(scene)
    text = gl.addon.code.generate(scene, "GL_CALLS").files[".c"]

    fresh, obj = _fresh_scene(built)
    outcome = gl.addon.code.import_calls(fresh, text, obj)
    assert outcome.created == ["GL_LIGHT0", "GL_LIGHT1", "GL_LIGHT2"]
    assert outcome.material == "Fresh"
    assert fresh.gl_lighting.shading == "GOURAUD"
    gl.addon.look.apply(fresh)
    before, after = _gl_values(gl, scene, jade), _gl_values(gl, fresh, obj.active_material)
    assert before.keys() == after.keys()
    for key, value in before.items():
        np.testing.assert_allclose(after[key], value, rtol=1e-6, atol=1e-6, err_msg=str(key))

    renders = []
    for which in (scene, fresh):
        exact_render.set_up_exact_cycles(which, 40, 30)
        renders.append(exact_render.render(which, tmp_path / f"{which.name}.exr"))
    covered = renders[0].covered & renders[1].covered
    assert covered.sum() > 100
    assert renders[0].color[covered].std() > 0.05
    np.testing.assert_allclose(renders[1].color[covered], renders[0].color[covered],
                               atol=1e-5)


def _file_state() -> dict:
    """Materials, node groups, slots, and every light, transform and GL value of the file."""
    lights = {o.name: (o.data.type, tuple(map(tuple, o.matrix_world)),
                       tree_dump._idprops(o.data), o.data.gl_lighting.mode)
              for o in bpy.data.objects if o.type == "LIGHT"}
    scenes = {s.name: (tree_dump._idprops(s), s.gl_lighting.shading,
                       s.gl_lighting.local_viewer, s.gl_lighting.two_sided)
              for s in bpy.data.scenes}
    return {"file": tree_dump.dump_file(), "lights": lights, "scenes": scenes,
            "objects": sorted(o.name for o in bpy.data.objects)}


MALFORMED = {
    "unclosed comment": "glLightf(GL_LIGHT0, GL_SPOT_CUTOFF, 30.0f); /* left open",
    "unknown enum": "glLightfv(GL_LIGHT0, GL_DIFUSE, d);",
    "light beyond 8": "glLightf(GL_LIGHT0 + 8, GL_SPOT_EXPONENT, 2.0f);",
    "not a literal": "glLightf(GL_LIGHT0, GL_SPOT_EXPONENT, 2.0f * k);",
    "array too short": "GLfloat d[] = {1, 1, 1}; glLightfv(GL_LIGHT0, GL_DIFFUSE, d);",
    "unbalanced": "void f(void) { glShadeModel(GL_FLAT); ",
    "wrong arity": "glLightfv(GL_LIGHT0, GL_DIFFUSE);",
    "undeclared array": "glLightfv(GL_LIGHT0, GL_POSITION, where);",
}


@pytest.mark.parametrize("case", sorted(MALFORMED))
def test_a_parse_error_changes_nothing(gl, case):
    built = code_scenes.build("PHONG")
    bpy.context.view_layer.objects.active = built["object"]
    # Every call before the error is valid: a partial import would show.
    text = ("glShadeModel(GL_FLAT);\nglLightf(GL_LIGHT0, GL_QUADRATIC_ATTENUATION, 0.5f);\n"
            "glMaterialf(GL_FRONT_AND_BACK, GL_SHININESS, 99.0f);\n" + MALFORMED[case])
    before = _file_state()
    with pytest.raises(RuntimeError, match="nothing changed: line 4"):
        bpy.ops.gl_lighting.import_code(text=text)
    tree_dump.assert_same(before, _file_state(), f"the file after a parse error ({case})")
    with pytest.raises(gl.node_groups.equation.gl_calls_parser.GLCallsError, match="line 4"):
        gl.node_groups.equation.gl_calls_parser.parse(text)


def test_the_red_book_lights_the_active_material_and_lists_the_rest(gl):
    built = code_scenes.build("PHONG")
    scene, obj = built["scene"], built["object"]
    obj.active_material_index = 1
    existing = sorted(o.name for o in built["lights"])  # Point, Spot, Sun
    outcome = gl.addon.code.import_calls(scene, RED_BOOK, obj)
    # GL_LIGHT0 is the scene's first GL light (by name): it becomes the directional light
    first = bpy.data.objects[existing[0]]
    assert first.data.type == "SUN"
    toward = np.array(first.matrix_world.col[2][:3])
    camera = built["camera"].matrix_world.to_3x3().normalized()
    expected = np.array(camera @ Vector((1.0, 1.0, 1.0)).normalized())
    np.testing.assert_allclose(toward / np.linalg.norm(toward), expected, atol=1e-6)
    ruby = built["materials"][1]
    assert outcome.material == ruby.name
    assert tuple(ruby.gl_lighting.specular) == pytest.approx((1.0, 1.0, 1.0))
    assert ruby.gl_lighting.shininess == pytest.approx(50.0)
    assert tuple(built["materials"][0].gl_lighting.specular) == pytest.approx((0.316228,) * 3)
    assert tuple(scene.gl_lighting.global_ambient) == pytest.approx((0.1,) * 3)
    assert scene.gl_lighting.shading == "GOURAUD"
    assert outcome.lights == [first.name] and not outcome.created
    skipped = "\n".join(outcome.skipped)
    assert "GL_LIGHT1 is set up but not enabled" in skipped
    assert "front material is given to both sides" in skipped
    assert any("glClearColor" in w for w in outcome.warnings)


def test_missing_lights_are_created_after_the_scene_lights(gl):
    built = code_scenes.build("GOURAUD")
    scene = built["scene"]
    text = ("GLfloat p[] = {0.5f, -0.25f, -4.0f, 1.0f};\n"
            "glLightfv(GL_LIGHT4, GL_POSITION, p);\nglEnable(GL_LIGHT4);\n")
    outcome = gl.addon.code.import_calls(scene, text, None)
    (name,) = outcome.created
    lights = gl.addon.core.scene_reader.gl_light_objects(scene)
    assert [o.name for o in lights].index(name) == 3  # lights 0–2 exist: 4 is the next
    created = bpy.data.objects[name]
    assert created.data.type == "POINT"
    # GL gives GL_LIGHT1 … GL_LIGHT7 diffuse and specular 0 unless set
    assert tuple(created.data.gl_lighting.diffuse) == (0.0, 0.0, 0.0)
    eye_to_world = np.linalg.inv(code_scenes.world_to_eye(built["camera"]))
    expected = eye_to_world @ np.array([0.5, -0.25, -4.0, 1.0])
    np.testing.assert_allclose(np.array(created.matrix_world.translation), expected[:3],
                               atol=1e-5)


def test_more_than_eight_lights_export_the_first_eight_and_say_so(gl):
    built = code_scenes.build("GOURAUD")
    scene = built["scene"]
    for i in range(8):
        data = bpy.data.lights.new(f"Extra {i}", "POINT")
        extra = bpy.data.objects.new(f"Extra {i}", data)
        extra.location = (math.cos(i), math.sin(i), 3.0)
        scene.collection.objects.link(extra)
    export = gl.addon.code.generate(scene, "GL_CALLS")
    text = export.files[".c"]
    assert "glEnable(GL_LIGHT7);" in text and "GL_LIGHT8" not in text
    (note,) = [w for w in export.warnings if "GL has 8" in w]
    assert "11 lights" in note and "'Spot'" in note and "'Sun'" in note
    assert gl.node_groups.equation.gl_calls_parser.parse(text).lights_on() == list(range(8))
    glsl = gl.addon.code.generate(scene, "GLSL").files
    assert "u_light10_position" in glsl["_Jade.frag"] or "u_light10_position" in \
        glsl["_Jade.vert"]  # a shader has no such limit


def test_the_operators_write_read_and_copy(gl, tmp_path):
    built = code_scenes.build("PHONG")
    written = {}
    for target in ("GLSL", "GLSL_ES", "GODOT", "GL_CALLS"):
        folder = tmp_path / target
        result = bpy.ops.gl_lighting.export_code(target=target, filepath=str(folder / "look.txt"))
        assert result == {"FINISHED"}
        written[target] = sorted(p.name for p in folder.iterdir())
    assert written["GLSL"] == ["look_Jade.frag", "look_Jade.json", "look_Jade.vert",
                               "look_Ruby.frag", "look_Ruby.json", "look_Ruby.vert"]
    assert written["GODOT"] == ["look_Jade.gdshader", "look_Jade.json",
                                "look_Ruby.gdshader", "look_Ruby.json"]
    assert written["GL_CALLS"] == ["look.c"]
    bpy.context.view_layer.objects.active = built["object"]
    built["object"].active_material_index = 0
    path = tmp_path / "GL_CALLS" / "look.c"
    text = path.read_text()
    fresh_text = text.replace("25.0f", "9.5f")
    Path(tmp_path / "edited.c").write_text(fresh_text)
    assert bpy.ops.gl_lighting.import_code(filepath=str(tmp_path / "edited.c")) == {"FINISHED"}
    assert built["materials"][0].gl_lighting.shininess == pytest.approx(9.5)  # the last block
    with pytest.raises(RuntimeError, match="could not read"):
        bpy.ops.gl_lighting.import_code(filepath=str(tmp_path / "missing.c"))
    assert bpy.ops.gl_lighting.copy_gl_calls(what="SCENE") == {"FINISHED"}
    with bpy.context.temp_override(object=built["lights"][1]):
        assert bpy.ops.gl_lighting.copy_gl_calls(what="LIGHT") == {"FINISHED"}
    copied = bpy.context.window_manager.clipboard
    if copied:  # a headless Blender may have no clipboard
        assert "glLightf(GL_LIGHT1, GL_SPOT_CUTOFF, 35.0f);" in copied
        assert "GL_LIGHT0" not in copied
    with bpy.context.temp_override(object=built["object"]), \
            pytest.raises(RuntimeError, match="not a GL light"):
        bpy.ops.gl_lighting.copy_gl_calls(what="LIGHT")


def test_export_without_a_camera_or_objects_says_what_it_took(gl):
    built = code_scenes.build("FLAT")
    scene = built["scene"]
    scene.camera = None
    export = gl.addon.code.generate(scene, "GLSL")
    assert any("no camera: eye space is taken as world space" in w for w in export.warnings)
    assert "glShadeModel(GL_FLAT)" in export.files["_Jade.vert"]
    empty = gl.addon.code.generate(scene, "GL_CALLS", objects=[])
    assert any("GL's default material" in w for w in empty.warnings)
    calls = gl.node_groups.equation.gl_calls_parser.parse(empty.files[".c"])
    assert calls.material["GL_DIFFUSE"] == (0.8, 0.8, 0.8, 1.0)
    assert calls.shade_model == "GL_FLAT"


def test_export_takes_the_current_frame_and_lights_seen_through_instances(gl):
    built = code_scenes.build("GOURAUD")
    scene = built["scene"]
    point = built["lights"][0]
    point.data["gl_diffuse"] = (0.1, 0.2, 0.3)
    point.data.keyframe_insert('["gl_diffuse"]', frame=1)
    point.data["gl_diffuse"] = (0.9, 0.6, 0.3)
    point.data.keyframe_insert('["gl_diffuse"]', frame=11)
    lamps = bpy.data.collections.new("Lamps")  # a collection of lights, instanced once
    lamp = bpy.data.objects.new("Lamp", bpy.data.lights.new("Lamp", "POINT"))
    lamp.location = (1.0, 0.0, 0.0)
    lamps.objects.link(lamp)
    instance = bpy.data.objects.new("Lamp instance", None)
    instance.instance_type, instance.instance_collection = "COLLECTION", lamps
    instance.location = (0.0, -1.0, 4.0)
    scene.collection.objects.link(instance)
    scene.frame_set(6)
    calls = gl.node_groups.equation.gl_calls_parser.parse(
        gl.addon.code.generate(scene, "GL_CALLS").files[".c"])
    assert calls.lights_on() == [0, 1, 2, 3]  # Point, Spot, Sun, then the instanced lamp
    np.testing.assert_allclose(calls.lights[0]["GL_DIFFUSE"][:3], (0.5, 0.4, 0.3), atol=1e-6)
    eye = code_scenes.world_to_eye(built["camera"]) @ np.array([1.0, -1.0, 4.0, 1.0])
    np.testing.assert_allclose(calls.lights[3]["GL_POSITION"], eye, atol=1e-5)
