"""Reads glLight* / glMaterial* / glLightModel* / glShadeModel / glEnable calls out of C-like
text (a tutorial's init function, a legacy program, the GL calls export). It parses and
never evaluates: arguments are float or integer literals (with or without ``f``, signs,
casts such as ``(GLfloat)``), GL constants (``GL_LIGHT0 + 2`` included), and arrays or
scalars declared with literal initializers (``GLfloat name[] = {…};``, compound literals
``(GLfloat[]){…}``), looked up by name in the enclosing blocks.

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


class GLCallsError(ValueError):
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


@dataclass(frozen=True)
class _Token:
    kind: str  # "number", "name", "punct", "string"
    text: str
    line: int


_TOKEN = re.compile(r"""
    (?P<space>[ \t\r\f\v]+) | (?P<newline>\n)
  | (?P<comment>//[^\n]*) | (?P<block>/\*) | (?P<directive>\#[^\n]*)
  | (?P<number>0[xX][0-9a-fA-F]+[uUlL]* | (?:\d+\.\d*|\.\d+|\d+)(?:[eE][+-]?\d+)?[fFlLuU]*)
  | (?P<name>[A-Za-z_]\w*)
  | (?P<string>"(?:[^"\\\n]|\\.)*" | '(?:[^'\\\n]|\\.)*')
  | (?P<punct>[{}()\[\];,=+\-*/&.<>!?:%|^~])
""", re.VERBOSE)


def _tokens(text: str) -> list[_Token]:
    tokens, line, at = [], 1, 0
    while at < len(text):
        match = _TOKEN.match(text, at)
        if match is None:
            raise GLCallsError(f"line {line}: unexpected character {text[at]!r}")
        kind = match.lastgroup
        assert kind is not None
        if kind == "block":
            end = text.find("*/", match.end())
            if end < 0:
                raise GLCallsError(f"line {line}: a /* comment is not closed")
            line += text.count("\n", at, end)
            at = end + 2
            continue
        if kind == "newline":
            line += 1
        elif kind not in ("space", "comment", "directive"):
            tokens.append(_Token(kind, match.group(), line))
        at = match.end()
    return tokens


def _number(token: _Token) -> tuple[float, bool]:
    """The literal's value and whether it is an integer."""
    text = token.text.rstrip("fFlLuU") if not token.text.lower().startswith("0x") else \
        token.text.rstrip("uUlL")
    if text.lower().startswith("0x"):
        return float(int(text, 16)), True
    is_int = not any(c in text for c in ".eE")
    return float(text), is_int


_LIGHTS = {f"GL_LIGHT{i}": i for i in range(MAX_LIGHTS)}
_FACES = ("GL_FRONT", "GL_BACK", "GL_FRONT_AND_BACK")
_BOOLEANS = {"GL_TRUE": 1.0, "GL_FALSE": 0.0}
_CAST_TYPES = {"GLfloat", "float", "GLdouble", "double", "GLint", "int", "GLuint",
               "unsigned", "GLfixed", "GLclampf", "const", "static", "volatile"}
_DECLARATION_TYPES = {"GLfloat", "float", "GLdouble", "double", "GLint", "int", "GLclampf"}
_QUALIFIERS = {"static", "const", "volatile", "extern"}
# Calls that change the modelview matrix, after which GL_POSITION is no longer eye space.
_MATRIX_CALLS = re.compile(r"^(glTranslate[fd]|glRotate[fd]|glScale[fd]|glMultMatrix[fd]|"
                           r"glLoadMatrix[fd]|glMultTransposeMatrix[fd]|"
                           r"glLoadTransposeMatrix[fd]|gluLookAt|glFrustum|glOrtho)$")
_LATER = re.compile(r"^(glColorMaterial|glFog[fiv]*|glTexEnv[fiv]*)$")
_LIGHT_CALL = re.compile(r"^glLight[fix]v?$")
_MATERIAL_CALL = re.compile(r"^glMaterial[fix]v?$")
_MODEL_CALL = re.compile(r"^glLightModel[fix]v?$")

_Values = list[float]


@dataclass
class _Argument:
    """A call's argument: numbers, a GL constant's name, or why it has neither (told only
    where a value is read, so that a wrong constant before it is named first)."""

    values: _Values | None = None
    constant: str | None = None
    text: str = ""
    problem: str | None = None


class _Parser:
    def __init__(self, text: str) -> None:
        self.tokens = _tokens(text)
        self.at = 0
        self.scopes: list[dict[str, _Values | str]] = [{}]  # str: why it has no value
        self.result = GLCalls()
        self.modelview = "GL_MODELVIEW"
        self.moved: list[str | None] = [None]  # per pushed matrix: the call that moved it
        self.ignored: dict[str, None] = {}

    # -- token helpers ------------------------------------------------------------------
    def peek(self, offset: int = 0) -> _Token | None:
        index = self.at + offset
        return self.tokens[index] if index < len(self.tokens) else None

    def is_punct(self, text: str, offset: int = 0) -> bool:
        token = self.peek(offset)
        return token is not None and token.kind == "punct" and token.text == text

    def line(self) -> int:
        token = self.peek() or (self.tokens[-1] if self.tokens else None)
        return token.line if token else 1

    def expect(self, text: str) -> None:
        if not self.is_punct(text):
            found = self.peek()
            raise GLCallsError(f"line {self.line()}: expected {text!r}, found "
                               f"{found.text if found else 'the end'!r}")
        self.at += 1

    def balanced(self, open_: str, close: str) -> list[_Token]:
        """The tokens between a bracket at the cursor and its match (the cursor moves past)."""
        start_line = self.line()
        self.expect(open_)
        depth, inside = 1, list[_Token]()
        pairs = {"(": ")", "[": "]", "{": "}"}
        stack = [close]
        while True:
            token = self.peek()
            if token is None:
                raise GLCallsError(f"line {start_line}: {open_!r} is not closed")
            self.at += 1
            if token.kind == "punct" and token.text in pairs:
                stack.append(pairs[token.text])
                depth += 1
            elif token.kind == "punct" and token.text in ")]}":
                if token.text != stack[-1]:
                    raise GLCallsError(f"line {token.line}: {token.text!r} does not match "
                                       f"the open {stack[-1]!r}")
                stack.pop()
                depth -= 1
                if depth == 0:
                    return inside
            inside.append(token)

    def lookup(self, name: str) -> _Values | str | None:
        for scope in reversed(self.scopes):
            if name in scope:
                return scope[name]
        return None

    # -- statements ---------------------------------------------------------------------
    def parse(self) -> GLCalls:
        while (token := self.peek()) is not None:
            if token.kind == "punct" and token.text == "{":
                self.scopes.append({})
                self.at += 1
            elif token.kind == "punct" and token.text == "}":
                if len(self.scopes) == 1:
                    raise GLCallsError(f"line {token.line}: '}}' closes no block")
                self.scopes.pop()
                self.at += 1
            elif token.kind == "punct" and token.text in ")]":
                raise GLCallsError(f"line {token.line}: {token.text!r} closes nothing")
            elif token.kind == "name" and self.declaration_starts():
                self.declaration()
            elif token.kind == "name" and self.is_punct("(", 1):
                self.call(token)
            else:
                if token.kind == "punct" and token.text in "([":
                    self.balanced(token.text, ")" if token.text == "(" else "]")
                    continue
                self.at += 1
        if len(self.scopes) > 1:
            raise GLCallsError(f"line {self.line()}: a '{{' block is not closed")
        self.result.ignored = list(self.ignored)
        return self.result

    def declaration_starts(self) -> bool:
        offset = 0
        while (token := self.peek(offset)) is not None and token.text in _QUALIFIERS:
            offset += 1
        token = self.peek(offset)
        following = self.peek(offset + 1)
        return (token is not None and token.text in _DECLARATION_TYPES
                and following is not None and following.kind == "name")

    def declaration(self) -> None:
        while (token := self.peek()) is not None and token.text in (_QUALIFIERS
                                                                     | _DECLARATION_TYPES):
            self.at += 1
        while True:
            token = self.peek()
            if token is None or token.kind != "name":
                raise GLCallsError(f"line {self.line()}: expected a name in the declaration")
            name, size = token.text, None
            self.at += 1
            is_array = self.is_punct("[")
            if is_array:
                inside = self.balanced("[", "]")
                if inside:
                    if len(inside) != 1 or inside[0].kind != "number":
                        raise GLCallsError(f"line {token.line}: the size of {name} is not a "
                                           "number")
                    size = int(_number(inside[0])[0])
            value: _Values | str = f"{name} has no initializer"
            if self.is_punct("="):
                self.at += 1
                value = self.initializer(name, is_array, size)
            self.scopes[-1][name] = value
            if self.is_punct(","):
                self.at += 1
                continue
            self.expect(";")
            return

    def initializer(self, name: str, is_array: bool, size: int | None) -> _Values | str:
        line = self.line()
        if is_array:
            if not self.is_punct("{"):
                return f"{name} is not initialized by a list of literals"
            inside = self.balanced("{", "}")
            values = self.literal_list(inside, name, line)
            if isinstance(values, str):
                return values
            if size is not None:
                if len(values) > size:
                    raise GLCallsError(f"line {line}: {name}[{size}] has {len(values)} "
                                       "initializers")
                values += [0.0] * (size - len(values))  # C fills the rest with 0
            return values
        start = self.at
        while not (self.is_punct(",") or self.is_punct(";")):
            if self.peek() is None:
                raise GLCallsError(f"line {line}: the declaration of {name} is not ended by ';'")
            if self.is_punct("(") or self.is_punct("{") or self.is_punct("["):
                token = self.peek()
                assert token is not None
                self.balanced(token.text, {"(": ")", "{": "}", "[": "]"}[token.text])
            else:
                self.at += 1
        number = _literal(self.tokens[start:self.at])
        return [number] if number is not None else f"{name} is not a literal"

    def literal_list(self, inside: list[_Token], name: str, line: int) -> _Values | str:
        values: _Values = []
        for item in _split(inside):
            if not item:
                continue  # a trailing comma
            number = _literal(item)
            if number is None:
                return f"{name} holds {' '.join(t.text for t in item)!r}, not a literal"
            values.append(number)
        return values

    # -- calls --------------------------------------------------------------------------
    def call(self, name_token: _Token) -> None:
        name, line = name_token.text, name_token.line
        self.at += 1
        inside = self.balanced("(", ")")
        handler = self.handler(name)
        if handler is None:
            if name.startswith("gl"):
                self.ignored.setdefault(name, None)
            return
        handler(name, [self.argument(item, name, line) for item in _split(inside)], line)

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

    def argument(self, tokens: list[_Token], call: str, line: int) -> _Argument:
        text = " ".join(t.text for t in tokens)
        stripped = _without_casts(tokens)
        # (GLfloat[4]){…}: a compound literal's size, the rest filled with 0 as in C
        cast = tokens[:len(tokens) - len(stripped)]
        sizes = [int(_number(t)[0]) for t in cast if t.kind == "number"]
        tokens = stripped
        if tokens and tokens[0].text == "&":  # &array[0] or &scalar: the same values
            tokens = tokens[1:]
            if len(tokens) == 4 and tokens[1].text == "[" and tokens[2].text in ("0", "0u") \
                    and tokens[3].text == "]":
                tokens = tokens[:1]
        if not tokens:
            raise GLCallsError(f"line {line}: {call} has an empty argument")
        number = _literal(tokens)
        if number is not None:
            return _Argument(values=[number], text=text)
        if tokens[0].kind == "punct" and tokens[0].text == "{":  # after a compound literal's cast
            closing = _matching(tokens, 0)
            if closing == len(tokens) - 1:
                values = self.literal_list(tokens[1:-1], "the array", line)
                if isinstance(values, str):
                    raise GLCallsError(f"line {line}: {call}: {values}")
                if sizes and len(values) > sizes[0]:
                    raise GLCallsError(f"line {line}: {call}: {text!r} has more values "
                                       "than its size")
                return _Argument(values=values + [0.0] * (sizes[0] - len(values) if sizes
                                                          else 0), text=text)
        first = tokens[0]
        if first.kind == "name" and first.text.startswith("GL_"):
            if len(tokens) == 1:
                return _Argument(constant=first.text, text=text)
            if (len(tokens) == 3 and tokens[1].text == "+" and tokens[2].kind == "number"
                    and first.text == "GL_LIGHT0"):
                offset, is_int = _number(tokens[2])
                if not is_int:
                    raise GLCallsError(f"line {line}: {text!r} is not a light")
                index = int(offset)
                if index >= MAX_LIGHTS:
                    raise GLCallsError(f"line {line}: {text!r}: GL has {MAX_LIGHTS} lights, "
                                       f"GL_LIGHT0 to GL_LIGHT{MAX_LIGHTS - 1}")
                return _Argument(constant=f"GL_LIGHT{index}", text=text)
        if first.kind == "name" and len(tokens) == 1:
            found = self.lookup(first.text)
            if found is None:
                found = f"{first.text!r} is not declared in the text"
            if isinstance(found, str):
                return _Argument(text=text, problem=f"line {line}: {call}: {found}")
            return _Argument(values=found, text=text)
        raise GLCallsError(f"line {line}: {call}: cannot read {text!r} (only literals, GL "
                           "constants and arrays or scalars declared with literals are read; "
                           "nothing is evaluated)")

    def arguments(self, call: str, arguments: list[_Argument], count: int, line: int) -> None:
        if len(arguments) != count:
            raise GLCallsError(f"line {line}: {call} takes {count} arguments, "
                               f"{len(arguments)} given")

    def constant(self, call: str, argument: _Argument, allowed, what: str, line: int) -> str:
        if argument.constant is None or argument.constant not in allowed:
            given = argument.constant or argument.text
            raise GLCallsError(f"line {line}: {call}: {given!r} is not {what}")
        return argument.constant

    def values(self, call: str, argument: _Argument, count: int, is_color: bool,
               line: int, what: str) -> tuple[float, ...]:
        if argument.problem is not None:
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

    def light(self, call: str, arguments: list[_Argument], line: int) -> None:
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

    def material(self, call: str, arguments: list[_Argument], line: int) -> None:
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

    def light_model(self, call: str, arguments: list[_Argument], line: int) -> None:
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

    def shade_model(self, call: str, arguments: list[_Argument], line: int) -> None:
        self.arguments(call, arguments, 1, line)
        self.result.shade_model = self.constant(call, arguments[0], SHADING_OF,
                                                "GL_SMOOTH or GL_FLAT", line)

    def enable(self, call: str, arguments: list[_Argument], line: int) -> None:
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

    def matrix_mode(self, call: str, arguments: list[_Argument], line: int) -> None:
        self.arguments(call, arguments, 1, line)
        self.modelview = arguments[0].constant or arguments[0].text

    def load_identity(self, call: str, arguments: list[_Argument], line: int) -> None:
        if self.modelview == "GL_MODELVIEW":
            self.moved[-1] = None

    def push(self, call: str, arguments: list[_Argument], line: int) -> None:
        if self.modelview == "GL_MODELVIEW":
            self.moved.append(self.moved[-1])

    def pop(self, call: str, arguments: list[_Argument], line: int) -> None:
        if self.modelview == "GL_MODELVIEW" and len(self.moved) > 1:
            self.moved.pop()

    def matrix_change(self, call: str, arguments: list[_Argument], line: int) -> None:
        if self.modelview == "GL_MODELVIEW" or call == "gluLookAt":
            self.moved[-1] = f"{call} (line {line})"

    def later(self, call: str, arguments: list[_Argument], line: int) -> None:
        self.result.notes.append(f"line {line}: {call} is the fragment stage or colour "
                                 "material, which the import does not set yet")


class _Anything:
    """Every GL constant (glEnable takes many the look has no use for)."""

    def __contains__(self, name: object) -> bool:
        return isinstance(name, str) and name.startswith("GL_")


def _split(tokens: list[_Token]) -> list[list[_Token]]:
    """Comma-separated items at depth 0."""
    items: list[list[_Token]] = [[]]
    depth = 0
    for token in tokens:
        if token.kind == "punct" and token.text in "([{":
            depth += 1
        elif token.kind == "punct" and token.text in ")]}":
            depth -= 1
        if depth == 0 and token.kind == "punct" and token.text == ",":
            items.append([])
        else:
            items[-1].append(token)
    return items if items != [[]] else []


def _matching(tokens: list[_Token], start: int) -> int:
    depth = 0
    for index in range(start, len(tokens)):
        if tokens[index].text in "([{":
            depth += 1
        elif tokens[index].text in ")]}":
            depth -= 1
            if depth == 0:
                return index
    return -1


def _without_casts(tokens: list[_Token]) -> list[_Token]:
    """Drop leading casts: ``(GLfloat)``, ``(const GLfloat[4])`` (a compound literal)."""
    while tokens and tokens[0].text == "(":
        closing = _matching(tokens, 0)
        inner = [t.text for t in tokens[1:closing]]
        words = [w for w in inner if w not in ("[", "]", "*") and not w.isdigit()]
        if closing < 0 or not words or not all(w in _CAST_TYPES for w in words):
            break
        tokens = tokens[closing + 1:]
    return tokens


def _literal(tokens: list[_Token]) -> float | None:
    """A signed number, possibly cast; None if the tokens are anything else."""
    tokens = _without_casts(tokens)
    sign = 1.0
    while tokens and tokens[0].kind == "punct" and tokens[0].text in "+-":
        sign = -sign if tokens[0].text == "-" else sign
        tokens = _without_casts(tokens[1:])
    if len(tokens) == 3 and tokens[0].text == "(" and tokens[2].text == ")":
        tokens = tokens[1:2]
    if len(tokens) != 1 or tokens[0].kind != "number":
        return None
    return sign * _number(tokens[0])[0]


def parse(text: str) -> GLCalls:
    """The lighting state the text's calls set (see the module's docstring)."""
    return _Parser(text).parse()
