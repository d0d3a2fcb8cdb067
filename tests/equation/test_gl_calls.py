"""The GL calls writer and parser without Blender: what C forms the parser reads (literals
with and without ``f``, casts, arrays by name in nested blocks, compound literals, integer
and fixed-point calls), what it refuses with the line named, and the writer's text read back
value for value."""

from __future__ import annotations

import numpy as np
import pytest
from load_model import node_groups

node_groups()
from node_groups.equation import gl_calls, gl_calls_parser, gl_state  # noqa: E402

parse = gl_calls_parser.parse


def test_the_written_state_reads_back_exactly():
    state = gl_state.GLState()
    state.lights[0] = gl_state.initial_light(0) | {"GL_POSITION": (1.25, -2.5, 3.0, 1.0)}
    state.lights[3] = gl_state.initial_light(3) | {
        "GL_POSITION": (0.1, 0.2, 0.3, 0.0), "GL_SPOT_CUTOFF": (22.5,),
        "GL_DIFFUSE": (0.1, 0.2, 0.30000001, 1.0), "GL_SPOT_EXPONENT": (128.0,)}
    state.material |= {"GL_SHININESS": (76.8,), "GL_EMISSION": (1e-7, 0.5, 0.25, 1.0)}
    state.light_model["GL_LIGHT_MODEL_TWO_SIDE"] = (1.0,)
    state.shade_model = "GL_FLAT"
    calls = parse(gl_calls.write(state, ["Lamp", "", "", "Spot"], "Jade", ["a note"]))
    assert calls.lights_on() == [0, 3]
    assert calls.shade_model == "GL_FLAT"
    for index, light in state.lights.items():
        for name, value in light.items():
            np.testing.assert_allclose(calls.lights[index][name], value, rtol=1e-7)
    for name, value in state.material.items():
        np.testing.assert_allclose(calls.material[name], value, rtol=1e-7)
    assert calls.light_model["GL_LIGHT_MODEL_TWO_SIDE"] == (1.0,)
    assert calls.notes == [] and calls.ignored == []


def test_c_forms_are_read_without_evaluating_anything():
    calls = parse("""
        #define UNUSED 1
        static const GLfloat white[] = {1.0f, 1.F, 1., 1};  /* four forms of one */
        void set(void) {
            GLfloat white[] = {0.5, .5e0, 5e-1f, +1};   // shadows the outer one
            glLightfv(GL_LIGHT0, GL_DIFFUSE, white);
            if (flag) { glLightf(GL_LIGHT0 + 2, GL_SPOT_CUTOFF, (GLfloat)45); }
        }
        glLightfv(GL_LIGHT1, GL_SPECULAR, &white[0]);
        glLightfv(GL_LIGHT1, GL_POSITION, (const GLfloat[4]){-1, 0x2, -3.5f});
        glLighti(GL_LIGHT1, GL_SPOT_EXPONENT, 7);
        glMaterialiv(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE,
                     (GLint[]){2147483647, 0, -2147483647, 2147483647});
        glLightxv(GL_LIGHT1, GL_AMBIENT, (GLfixed[]){65536, 32768, 0, 65536});
        glLightModeli(GL_LIGHT_MODEL_LOCAL_VIEWER, GL_TRUE);
        glEnable(GL_LIGHT2); glEnable(GL_LIGHT1); glDisable(GL_LIGHT0);
        printf("glLightf(GL_LIGHT0, GL_FOO, 1)");
        glBegin(GL_TRIANGLES); glVertex3f(0, 0, 0); glEnd();
    """)
    assert calls.lights[0]["GL_DIFFUSE"] == (0.5, 0.5, 0.5, 1.0)
    assert calls.lights[2]["GL_SPOT_CUTOFF"] == (45.0,)
    assert calls.lights[1]["GL_SPECULAR"] == (1.0, 1.0, 1.0, 1.0)
    assert calls.lights[1]["GL_POSITION"] == (-1.0, 2.0, -3.5, 0.0)  # C fills with 0
    assert calls.lights[1]["GL_SPOT_EXPONENT"] == (7.0,)
    assert calls.lights[1]["GL_AMBIENT"] == (1.0, 0.5, 0.0, 1.0)
    assert calls.material["GL_AMBIENT"] == calls.material["GL_DIFFUSE"] == (1.0, 0.0, -1.0, 1.0)
    assert calls.light_model["GL_LIGHT_MODEL_LOCAL_VIEWER"] == (1.0,)
    assert calls.lights_on() == [1, 2]
    assert calls.ignored == ["glBegin", "glVertex3f", "glEnd"]


def test_what_cannot_be_placed_is_listed():
    calls = parse("""
        glTranslatef(0, 0, -5);
        glLightfv(GL_LIGHT0, GL_POSITION, (GLfloat[]){0, 0, 1, 0});
        glLoadIdentity();
        glLightfv(GL_LIGHT1, GL_POSITION, (GLfloat[]){0, 0, 1, 0});
        glMaterialfv(GL_BACK, GL_DIFFUSE, (GLfloat[]){1, 0, 0, 1});
        glLightModeli(GL_LIGHT_MODEL_COLOR_CONTROL, GL_SEPARATE_SPECULAR_COLOR);
        glEnable(GL_COLOR_MATERIAL);
        glFogf(GL_FOG_DENSITY, 0.5f);
    """)
    notes = "\n".join(calls.notes)
    assert "line 3: GL_POSITION of GL_LIGHT0 is set after glTranslatef (line 2)" in notes
    assert "GL_LIGHT1" not in notes  # after glLoadIdentity: eye space again
    assert "back material" in notes and "GL_SEPARATE_SPECULAR_COLOR" in notes
    assert "GL_COLOR_MATERIAL" in notes and "glFogf" in notes
    assert calls.material == {}


@pytest.mark.parametrize("text, message", [
    ("glLightfv(GL_LIGHT0, GL_DIFFUSE, x);", "line 1: glLightfv: 'x' is not declared"),
    ("\n\nglLightf(GL_LIGHT0, GL_BRIGHTNESS, 1);", "line 3: glLightf: 'GL_BRIGHTNESS' is not"),
    ("glLightf(GL_LIGHT8, GL_SPOT_EXPONENT, 1);", "'GL_LIGHT8' is not a light"),
    ("glLightf(GL_LIGHT0, GL_POSITION, 1);", "'GL_POSITION' is not a parameter glLightf"),
    ("glLightf(GL_LIGHT0, GL_SPOT_CUTOFF, sin(0.5));", "cannot read 'sin ( 0.5 )'"),
    ("GLfloat a[2] = {1, 2, 3};", "a[2] has 3 initializers"),
    ("GLfloat a[] = {1, b}; glLightfv(GL_LIGHT0, GL_AMBIENT, a);", "'b', not a literal"),
    ("glShadeModel(GL_PHONG);", "'GL_PHONG' is not GL_SMOOTH or GL_FLAT"),
    ("glMaterialf(GL_LEFT, GL_SHININESS, 3);", "'GL_LEFT' is not a face"),
    ("glLightModelf(GL_LIGHT_MODEL_AMBIENT, 0.5);", "is not a parameter glLightModelf"),
    ("glLightf(GL_LIGHT0, GL_SPOT_CUTOFF, 1, 2);", "takes 3 arguments, 4 given"),
    ("glEnable(GL_LIGHT0));", "')' closes nothing"),
    ("glEnable(GL_LIGHT0 ];", "']' does not match"),
    ("} glEnable(GL_LIGHT0);", "'}' closes no block"),
    ("glEnable(GL_LIGHT0); `", "unexpected character '`'"),
])
def test_malformed_text_is_refused_with_the_line(text, message):
    with pytest.raises(gl_calls_parser.GLCallsError, match=message.replace("(", r"\(")
                       .replace(")", r"\)").replace("[", r"\[")):
        parse(text)
