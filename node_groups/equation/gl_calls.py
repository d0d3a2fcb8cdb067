"""The GL state as C code of GL 1.x calls (glLightModel*, glLight*, glMaterial*,
glShadeModel) that set it up: what a legacy GL program calls to draw the look.

GL_POSITION and GL_SPOT_DIRECTION are given in eye space, so the calls are made with the
modelview matrix at identity (GL transforms them by the modelview matrix current at the
call, §2.14.2): the text loads it and restores the caller's afterwards. Each light and the
material is a block of its own, so the arrays' declarations open their block (C89).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np

from .gl_state import (
    LIGHT_VALUES,
    MATERIAL_VALUES,
    MAX_LIGHTS,
    GLState,
    GLValue,
    GLValues,
)


def c_float(value: float) -> str:
    """A C float literal holding the value as GL keeps it (single precision), in the
    fewest digits that give that float back."""
    text = str(np.float32(value))
    if "inf" in text or "nan" in text:
        raise ValueError(f"{value} has no C float literal")
    return (text if any(c in text for c in ".e") else text + ".0") + "f"


def _array(name: str, values: Iterable[float]) -> str:
    return f"GLfloat {name}[] = {{{', '.join(c_float(v) for v in values)}}};"


def _block(comment: str, target: str, face: str | None, values: GLValues,
           table: dict[str, GLValue], function: str) -> list[str]:
    """One light's or the material's calls in a block: arrays first, then the calls."""
    head = f"{function}fv({target}, " if face is None else f"{function}fv({face}, "
    scalar = f"{function}f({target}, " if face is None else f"{function}f({face}, "
    declarations, calls = [], []
    for gl_name, value in table.items():
        given = values[gl_name][:value.size]
        if value.size == 1:
            calls.append(f"    {scalar}{gl_name}, {c_float(given[0])});")
            continue
        name = value.uniform_suffix
        declarations.append(f"    {_array(name, given)}")
        calls.append(f"    {head}{gl_name}, {name});")
    return [f"{{   /* {comment} */", *declarations, *calls, "}"]


def _eye_space(lines: list[str], notes: Sequence[str], title: str) -> list[str]:
    """``lines`` between the header and the modelview matrix at identity, then restored."""
    head = [f"/* GL Lighting{': ' + title if title else ''}"]
    head += [f" * {note}" for note in notes]
    head += [" * GL_POSITION and GL_SPOT_DIRECTION are in eye space: they are set with the",
             " * modelview matrix at identity, whatever the caller had loaded. */",
             "glMatrixMode(GL_MODELVIEW);", "glPushMatrix();", "glLoadIdentity();"]
    return [*head, *lines, "glPopMatrix();"]


def light_model_calls(state: GLState) -> list[str]:
    """glEnable(GL_LIGHTING) and glLightModel*."""
    ambient = state.light_model["GL_LIGHT_MODEL_AMBIENT"]
    lines = ["glEnable(GL_LIGHTING);",
             "glEnable(GL_NORMALIZE);  /* the look lights with unit normals */",
             "{   /* the light model */", f"    {_array('ambient', ambient)}",
             "    glLightModelfv(GL_LIGHT_MODEL_AMBIENT, ambient);"]
    for gl_name in ("GL_LIGHT_MODEL_LOCAL_VIEWER", "GL_LIGHT_MODEL_TWO_SIDE"):
        on = "GL_TRUE" if state.light_model[gl_name][0] else "GL_FALSE"
        lines.append(f"    glLightModeli({gl_name}, {on});")
    return [*lines, "}"]


def light_calls(index: int, values: GLValues, name: str = "") -> list[str]:
    """glLight* of GL_LIGHT<index> and its glEnable."""
    comment = f"GL_LIGHT{index}" + (f": '{name}'" if name else "")
    return [*_block(comment, f"GL_LIGHT{index}", None, values, LIGHT_VALUES, "glLight"),
            f"glEnable(GL_LIGHT{index});"]


def material_calls(values: GLValues, shade_model: str, name: str = "") -> list[str]:
    """glMaterial* of both faces, and glShadeModel."""
    comment = "the material" + (f" '{name}'" if name else "")
    return [*_block(comment, "", "GL_FRONT_AND_BACK", values, MATERIAL_VALUES, "glMaterial"),
            f"glShadeModel({shade_model});"]


def write(state: GLState, light_names: Sequence[str] = (), material_name: str = "",
          notes: Sequence[str] = (), title: str = "",
          others: Sequence[tuple[str, GLState]] = ()) -> str:
    """C code that sets ``state`` up: the light model, the lights (the others disabled),
    the material and the shade model; ``others`` add a material block each, to call before
    drawing what uses that material. ``light_names`` name the Blender light of each GL
    light, ``notes`` what the calls cannot say (a comment each)."""
    lines = light_model_calls(state)
    lines += [f"glDisable(GL_LIGHT{i});" for i in range(MAX_LIGHTS) if i not in state.lights]
    for index, values in sorted(state.lights.items()):
        lines += light_calls(index, values, light_names[index] if index < len(light_names)
                             else "")
    lines = _eye_space(lines, notes, title)
    lines += material_calls(state.material, state.shade_model, material_name)
    for name, other in others:
        lines += [f"/* before drawing what uses '{name}' */",
                  *material_calls(other.material, other.shade_model, name)]
    return "\n".join(lines) + "\n"


def write_light(index: int, values: GLValues, name: str = "", title: str = "") -> str:
    """The calls of one light (eye space)."""
    return "\n".join(_eye_space(light_calls(index, values, name), (), title)) + "\n"


def write_material(values: GLValues, shade_model: str, name: str = "") -> str:
    """The calls of one material."""
    return "\n".join(material_calls(values, shade_model, name)) + "\n"
