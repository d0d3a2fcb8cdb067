"""Reads glLight* / glMaterial* / glLightModel* / glShadeModel / glEnable calls out of C-like
text (a tutorial's init function, a legacy program, the GL calls export). It parses and
never evaluates: ``c_text`` reads the calls and their arguments (literals, GL constants,
``GL_LIGHT0 + 2``, arrays and scalars declared with literals, compound literals); this
module gives them GL's meaning (OpenGL 1.5 §2.14.2, glLight / glMaterial / glLightModel).

Everything else is skipped: other statements, control flow, other gl* calls (listed). A
lighting call that cannot be read — an unknown GL constant, a wrong argument count, an
argument that is not a literal, an array too short for what GL reads — is a
:class:`GLCallsError` naming the line, and nothing is read at all.

Values are collected as GL keeps them, in call order (the last call wins); what the
result cannot hold for Blender is in :attr:`GLCalls.notes`.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from .c_text import Argument, CTextError, Reader
from .gl_state import (
    LIGHT_MODEL_VALUES,
    LIGHT_VALUES,
    MATERIAL_VALUES,
    MAX_LIGHTS,
    SHADING_OF,
    GLValues,
)

# Integer colour components map [-2^31, 2^31 - 1] to [-1, 1] (glLightiv, glMaterialiv:
# OpenGL 1.5 §2.14.2, table 2.7's conversion for colours); other integers are taken as is,
# and fixed-point values (glLightx, OpenGL ES) are 16.16.
_INT_MAX = 2147483647.0


class GLCallsError(CTextError):
    """The text cannot be read: nothing of it is used."""


@dataclass
class GLCalls:
    """What the calls set: only the values they name (the rest is left as it is)."""

    light_model: GLValues = field(default_factory=dict)
    lights: dict[int, GLValues] = field(default_factory=dict)
    enabled: dict[int, bool] = field(default_factory=dict)  # glEnable / glDisable(GL_LIGHTi)
    material: GLValues = field(default_factory=dict)
    shade_model: str | None = None
    notes: list[str] = field(default_factory=list)
    ignored: list[str] = field(default_factory=list)  # other gl* calls, each name once

    def lights_on(self) -> list[int]:
        """The lights the text configures or enables and leaves on, in GL order: with
        glEnable / glDisable in the text, those enabled last; without, all it configures."""
        named = set(self.lights) | set(self.enabled)
        if not self.enabled:
            return sorted(named)
        return sorted(i for i in named if self.enabled.get(i, False))


_LIGHTS = {f"GL_LIGHT{i}": i for i in range(MAX_LIGHTS)}
_FACES = ("GL_FRONT", "GL_BACK", "GL_FRONT_AND_BACK")
_BOOLEANS = {"GL_TRUE": 1.0, "GL_FALSE": 0.0}
# Calls that change the modelview matrix, after which GL_POSITION is no longer eye space.
_MATRIX_CALLS = re.compile(r"^(glTranslate[fd]|glRotate[fd]|glScale[fd]|glMultMatrix[fd]|"
                           r"glLoadMatrix[fd]|glMultTransposeMatrix[fd]|"
                           r"glLoadTransposeMatrix[fd]|gluLookAt|glFrustum|glOrtho)$")
_LATER = re.compile(r"^(glColorMaterial|glFog[fiv]*|glTexEnv[fiv]*)$")
_LIGHT_CALL = re.compile(r"^glLight[fix]v?$")
_MATERIAL_CALL = re.compile(r"^glMaterial[fix]v?$")
_MODEL_CALL = re.compile(r"^glLightModel[fix]v?$")



class _Calls:
    """The GL meaning of each call the reader finds, collected into :class:`GLCalls`."""

    def __init__(self) -> None:
        self.result = GLCalls()
        self.modelview = "GL_MODELVIEW"
        self.moved: list[str | None] = [None]  # per pushed matrix: the call that moved it
        self.ignored: dict[str, None] = {}

    def read(self, text: str) -> GLCalls:
        reader = Reader(text)
        for call in reader.calls():
            handler = self.handler(call.name)
            if handler is not None:
                handler(call.name, reader.arguments(call), call.line)
            elif call.name.startswith("gl"):
                self.ignored.setdefault(call.name, None)
        self.result.ignored = list(self.ignored)
        return self.result

    def handler(self, name: str):
        if _LIGHT_CALL.match(name):
            return self.light
        if _MATERIAL_CALL.match(name):
            return self.material
        if _MODEL_CALL.match(name):
            return self.light_model
        return {"glShadeModel": self.shade_model, "glEnable": self.enable,
                "glDisable": self.enable, "glMatrixMode": self.matrix_mode,
                "glLoadIdentity": self.load_identity, "glPushMatrix": self.push,
                "glPopMatrix": self.pop}.get(name) or (
            self.matrix_change if _MATRIX_CALLS.match(name) else
            self.later if _LATER.match(name) else None)

    def arguments(self, call: str, arguments: list[Argument], count: int, line: int) -> None:
        if len(arguments) != count:
            raise GLCallsError(f"line {line}: {call} takes {count} arguments, "
                               f"{len(arguments)} given")

    def constant(self, call: str, argument: Argument, allowed, what: str, line: int) -> str:
        name = argument.constant
        if name is not None and argument.offset:  # GL_LIGHT0 + i, as gl.h numbers lights
            if name != "GL_LIGHT0" or argument.offset >= MAX_LIGHTS:
                raise GLCallsError(f"line {line}: {call}: {argument.text!r} is not {what} "
                                   f"(GL has {MAX_LIGHTS} lights, GL_LIGHT0 to "
                                   f"GL_LIGHT{MAX_LIGHTS - 1})")
            name = f"GL_LIGHT{argument.offset}"
        if name is None or name not in allowed:
            raise GLCallsError(f"line {line}: {call}: {name or argument.text!r} is not {what}")
        return name

    def values(self, call: str, argument: Argument, count: int, is_color: bool,
               line: int, what: str) -> tuple[float, ...]:
        if argument.values is None and argument.problem is not None:
            raise GLCallsError(argument.problem)
        if argument.values is None:
            raise GLCallsError(f"line {line}: {call}: {argument.text!r} is not a value of "
                               f"{what}")
        vector = call.endswith("v")
        if not vector and len(argument.values) != 1:
            raise GLCallsError(f"line {line}: {call} takes one number, not {argument.text!r}")
        if len(argument.values) < count:
            raise GLCallsError(f"line {line}: {call}: {argument.text!r} has "
                               f"{len(argument.values)} values, {what} reads {count}")
        kind = call.removesuffix("v")[-1]
        if kind == "x":  # GLfixed (OpenGL ES): 16.16 fixed point
            return tuple(v / 65536.0 for v in argument.values[:count])
        if kind == "i" and vector and is_color:
            return tuple(v / _INT_MAX for v in argument.values[:count])
        return tuple(argument.values[:count])

    def light(self, call: str, arguments: list[Argument], line: int) -> None:
        self.arguments(call, arguments, 3, line)
        light = _LIGHTS[self.constant(call, arguments[0], _LIGHTS, "a light (GL_LIGHT0 to "
                                      f"GL_LIGHT{MAX_LIGHTS - 1})", line)]
        vector = call.endswith("v")
        names = [n for n, v in LIGHT_VALUES.items() if vector or v.size == 1]
        pname = self.constant(call, arguments[1], names, f"a parameter {call} sets", line)
        value = LIGHT_VALUES[pname]
        given = self.values(call, arguments[2], value.size, value.is_color, line, pname)
        if pname in ("GL_POSITION", "GL_SPOT_DIRECTION") and self.moved[-1] is not None:
            self.result.notes.append(
                f"line {line}: {pname} of GL_LIGHT{light} is set after {self.moved[-1]}, "
                "which the import does not follow: read as eye space")
        self.result.lights.setdefault(light, {})[pname] = given

    def material(self, call: str, arguments: list[Argument], line: int) -> None:
        self.arguments(call, arguments, 3, line)
        face = self.constant(call, arguments[0], _FACES, "a face (GL_FRONT, GL_BACK or "
                             "GL_FRONT_AND_BACK)", line)
        vector = call.endswith("v")
        names = [n for n, v in MATERIAL_VALUES.items() if vector or v.size == 1]
        names += ["GL_AMBIENT_AND_DIFFUSE", "GL_COLOR_INDEXES"] if vector else []
        pname = self.constant(call, arguments[1], names, f"a parameter {call} sets", line)
        if pname == "GL_COLOR_INDEXES":
            self.result.notes.append(f"line {line}: GL_COLOR_INDEXES is colour-index "
                                     "lighting, which the look does not have")
            return
        targets = ["GL_AMBIENT", "GL_DIFFUSE"] if pname == "GL_AMBIENT_AND_DIFFUSE" else [pname]
        value = MATERIAL_VALUES[targets[0]]
        given = self.values(call, arguments[2], value.size, value.is_color, line, pname)
        if face == "GL_BACK":
            self.result.notes.append(f"line {line}: {pname} of the back material: a Blender "
                                     "material has one for both sides, not placed")
            return
        if face == "GL_FRONT":
            self.result.notes.append(f"line {line}: {pname} of the front material is given "
                                     "to both sides (a Blender material has one)")
        for target in targets:
            self.result.material[target] = given

    def light_model(self, call: str, arguments: list[Argument], line: int) -> None:
        self.arguments(call, arguments, 2, line)
        vector = call.endswith("v")
        names = [n for n, v in LIGHT_MODEL_VALUES.items() if vector or v.size == 1]
        names.append("GL_LIGHT_MODEL_COLOR_CONTROL")
        pname = self.constant(call, arguments[0], names, f"a parameter {call} sets", line)
        if pname == "GL_LIGHT_MODEL_COLOR_CONTROL":
            chosen = self.constant(call, arguments[1], ("GL_SINGLE_COLOR",
                                                        "GL_SEPARATE_SPECULAR_COLOR"),
                                   "GL_SINGLE_COLOR or GL_SEPARATE_SPECULAR_COLOR", line)
            if chosen != "GL_SINGLE_COLOR":
                self.result.notes.append(f"line {line}: {chosen} is the fragment stage, "
                                         "which the import does not set yet")
            return
        value = LIGHT_MODEL_VALUES[pname]
        if value.size == 1 and arguments[1].constant in _BOOLEANS:
            given: tuple[float, ...] = (_BOOLEANS[arguments[1].constant or ""],)
        else:
            given = self.values(call, arguments[1], value.size, value.is_color, line, pname)
        self.result.light_model[pname] = given

    def shade_model(self, call: str, arguments: list[Argument], line: int) -> None:
        self.arguments(call, arguments, 1, line)
        self.result.shade_model = self.constant(call, arguments[0], SHADING_OF,
                                                "GL_SMOOTH or GL_FLAT", line)

    def enable(self, call: str, arguments: list[Argument], line: int) -> None:
        self.arguments(call, arguments, 1, line)
        capability = self.constant(call, arguments[0], _Anything(), "a GL capability", line)
        if capability in _LIGHTS:
            self.result.enabled[_LIGHTS[capability]] = call == "glEnable"
        elif capability == "GL_LIGHTING" and call == "glDisable":
            self.result.notes.append(f"line {line}: glDisable(GL_LIGHTING): the text turns "
                                     "lighting off; its values are imported all the same")
        elif capability == "GL_COLOR_MATERIAL" and call == "glEnable":
            self.result.notes.append(f"line {line}: GL_COLOR_MATERIAL (colour material) is "
                                     "not imported yet")

    def matrix_mode(self, call: str, arguments: list[Argument], line: int) -> None:
        self.arguments(call, arguments, 1, line)
        self.modelview = arguments[0].constant or arguments[0].text

    def load_identity(self, call: str, arguments: list[Argument], line: int) -> None:
        if self.modelview == "GL_MODELVIEW":
            self.moved[-1] = None

    def push(self, call: str, arguments: list[Argument], line: int) -> None:
        if self.modelview == "GL_MODELVIEW":
            self.moved.append(self.moved[-1])

    def pop(self, call: str, arguments: list[Argument], line: int) -> None:
        if self.modelview == "GL_MODELVIEW" and len(self.moved) > 1:
            self.moved.pop()

    def matrix_change(self, call: str, arguments: list[Argument], line: int) -> None:
        if self.modelview == "GL_MODELVIEW" or call == "gluLookAt":
            self.moved[-1] = f"{call} (line {line})"

    def later(self, call: str, arguments: list[Argument], line: int) -> None:
        self.result.notes.append(f"line {line}: {call} is the fragment stage or colour "
                                 "material, which the import does not set yet")


class _Anything:
    """Every GL constant (glEnable takes many the look has no use for)."""

    def __contains__(self, name: object) -> bool:
        return isinstance(name, str) and name.startswith("GL_")


def parse(text: str) -> GLCalls:
    """The lighting state the text's calls set (see the module's docstring)."""
    try:
        return _Calls().read(text)
    except GLCallsError:
        raise
    except CTextError as error:
        raise GLCallsError(str(error)) from None
