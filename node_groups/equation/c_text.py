"""C-like text read without evaluating anything: its tokens, its blocks, the arrays and
scalars it declares with literal initializers, and its function calls with each argument
read as numbers, a constant's name or what keeps it from being either.

An argument is a float or integer literal (with or without ``f``, signed, possibly cast
such as ``(GLfloat)``), a name declared with literals in an enclosing block (``GLfloat
name[] = {…};``; ``&name[0]``), a compound literal (``(GLfloat[4]){…}``, zero-filled as in
C), or any other name, taken as a constant (``GL_DIFFUSE``; ``GL_LIGHT0 + 2`` as the name
with an offset). Anything else in an argument (arithmetic, a call) is refused, as is text
that is not C: an unexpected character, an open comment, brackets that do not match.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from dataclasses import dataclass


class CTextError(ValueError):
    """The text cannot be read (the message names the line)."""


@dataclass(frozen=True)
class Token:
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
_PAIRS = {"(": ")", "[": "]", "{": "}"}
_CAST_WORDS = {"GLfloat", "float", "GLdouble", "double", "GLint", "int", "GLuint",
               "unsigned", "GLfixed", "GLclampf", "const", "static", "volatile"}
_DECLARATION_TYPES = {"GLfloat", "float", "GLdouble", "double", "GLint", "int", "GLclampf",
                      "GLfixed"}
_QUALIFIERS = {"static", "const", "volatile", "extern"}


def tokens(text: str) -> list[Token]:
    """The tokens of ``text``; comments and preprocessor lines dropped."""
    found, line, at = [], 1, 0
    while at < len(text):
        match = _TOKEN.match(text, at)
        if match is None:
            raise CTextError(f"line {line}: unexpected character {text[at]!r}")
        kind = match.lastgroup
        assert kind is not None
        if kind == "block":
            end = text.find("*/", match.end())
            if end < 0:
                raise CTextError(f"line {line}: a /* comment is not closed")
            line += text.count("\n", at, end)
            at = end + 2
            continue
        if kind == "newline":
            line += 1
        elif kind not in ("space", "comment", "directive"):
            found.append(Token(kind, match.group(), line))
        at = match.end()
    return found


def number(token: Token) -> tuple[float, bool]:
    """A number token's value and whether it is an integer literal."""
    if token.text.lower().startswith("0x"):
        return float(int(token.text.rstrip("uUlL"), 16)), True
    text = token.text.rstrip("fFlLuU")
    return float(text), not any(c in text for c in ".eE")


def split(items: list[Token]) -> list[list[Token]]:
    """Comma-separated items at depth 0 (none for no tokens)."""
    parts: list[list[Token]] = [[]]
    depth = 0
    for token in items:
        if token.kind == "punct" and token.text in _PAIRS:
            depth += 1
        elif token.kind == "punct" and token.text in ")]}":
            depth -= 1
        if depth == 0 and token.kind == "punct" and token.text == ",":
            parts.append([])
        else:
            parts[-1].append(token)
    return parts if parts != [[]] else []


def _matching(items: list[Token], start: int) -> int:
    depth = 0
    for index in range(start, len(items)):
        if items[index].text in _PAIRS:
            depth += 1
        elif items[index].text in ")]}":
            depth -= 1
            if depth == 0:
                return index
    return -1


def _without_casts(items: list[Token]) -> list[Token]:
    """Drop leading casts: ``(GLfloat)``, ``(const GLfloat[4])`` (a compound literal's)."""
    while items and items[0].text == "(":
        closing = _matching(items, 0)
        inner = [t.text for t in items[1:closing]]
        words = [w for w in inner if w not in ("[", "]", "*") and not w.isdigit()]
        if closing < 0 or not words or not all(w in _CAST_WORDS for w in words):
            break
        items = items[closing + 1:]
    return items


def literal(items: list[Token]) -> float | None:
    """A signed number, possibly cast; None if the tokens are anything else."""
    items = _without_casts(items)
    sign = 1.0
    while items and items[0].kind == "punct" and items[0].text in "+-":
        sign = -sign if items[0].text == "-" else sign
        items = _without_casts(items[1:])
    if len(items) == 3 and items[0].text == "(" and items[2].text == ")":
        items = items[1:2]
    if len(items) != 1 or items[0].kind != "number":
        return None
    return sign * number(items[0])[0]


Values = list[float]


@dataclass
class Argument:
    """One argument of a call: numbers, or a constant's name (plus an integer offset), and
    why it has no numbers where it has none (told only where numbers are wanted, so that a
    wrong constant before it is named first)."""

    text: str
    values: Values | None = None
    constant: str | None = None
    offset: int = 0
    problem: str | None = None


@dataclass(frozen=True)
class Call:
    """A call's name, its arguments' tokens (read by :meth:`Reader.arguments`) and line."""

    name: str
    items: list[list[Token]]
    line: int


class Reader:
    """Walks the text's statements: blocks open and close scopes, declarations fill them,
    and each call ``name(…)`` is yielded (also ``if (…)``: the caller picks the calls it
    knows, and reads their arguments with :meth:`arguments` before the walk goes on, in
    the scopes of the call's place)."""

    def __init__(self, text: str) -> None:
        self.tokens = tokens(text)
        self.at = 0
        self.scopes: list[dict[str, Values | str]] = [{}]  # str: why it has no value

    def peek(self, offset: int = 0) -> Token | None:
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
            raise CTextError(f"line {self.line()}: expected {text!r}, found "
                             f"{found.text if found else 'the end'!r}")
        self.at += 1

    def balanced(self, open_: str) -> list[Token]:
        """The tokens between a bracket at the cursor and its match (the cursor moves past)."""
        start_line = self.line()
        self.expect(open_)
        inside: list[Token] = []
        stack = [_PAIRS[open_]]
        while True:
            token = self.peek()
            if token is None:
                raise CTextError(f"line {start_line}: {open_!r} is not closed")
            self.at += 1
            if token.kind == "punct" and token.text in _PAIRS:
                stack.append(_PAIRS[token.text])
            elif token.kind == "punct" and token.text in ")]}":
                if token.text != stack[-1]:
                    raise CTextError(f"line {token.line}: {token.text!r} does not match the "
                                     f"open {stack[-1]!r}")
                stack.pop()
                if not stack:
                    return inside
            inside.append(token)

    def lookup(self, name: str) -> Values | str | None:
        for scope in reversed(self.scopes):
            if name in scope:
                return scope[name]
        return None

    def calls(self) -> Iterator[Call]:
        while (token := self.peek()) is not None:
            if token.kind == "punct" and token.text == "{":
                self.scopes.append({})
                self.at += 1
            elif token.kind == "punct" and token.text == "}":
                if len(self.scopes) == 1:
                    raise CTextError(f"line {token.line}: '}}' closes no block")
                self.scopes.pop()
                self.at += 1
            elif token.kind == "punct" and token.text in ")]":
                raise CTextError(f"line {token.line}: {token.text!r} closes nothing")
            elif token.kind == "name" and self._declaration_starts():
                self._declaration()
            elif token.kind == "name" and self.is_punct("(", 1):
                self.at += 1
                inside = self.balanced("(")
                yield Call(token.text, split(inside), token.line)
            elif token.kind == "punct" and token.text in "([":
                self.balanced(token.text)
            else:
                self.at += 1
        if len(self.scopes) > 1:
            raise CTextError(f"line {self.line()}: a '{{' block is not closed")

    def _declaration_starts(self) -> bool:
        offset = 0
        while (token := self.peek(offset)) is not None and token.text in _QUALIFIERS:
            offset += 1
        token, following = self.peek(offset), self.peek(offset + 1)
        return (token is not None and token.text in _DECLARATION_TYPES
                and following is not None and following.kind == "name")

    def _declaration(self) -> None:
        while (token := self.peek()) is not None and token.text in (_QUALIFIERS
                                                                     | _DECLARATION_TYPES):
            self.at += 1
        while True:
            token = self.peek()
            if token is None or token.kind != "name":
                raise CTextError(f"line {self.line()}: expected a name in the declaration")
            name, size = token.text, None
            self.at += 1
            is_array = self.is_punct("[")
            if is_array:
                inside = self.balanced("[")
                if inside:
                    if len(inside) != 1 or inside[0].kind != "number":
                        raise CTextError(f"line {token.line}: the size of {name} is not a "
                                         "number")
                    size = int(number(inside[0])[0])
            value: Values | str = f"{name} has no initializer"
            if self.is_punct("="):
                self.at += 1
                value = self._initializer(name, is_array, size)
            self.scopes[-1][name] = value
            if self.is_punct(","):
                self.at += 1
                continue
            self.expect(";")
            return

    def _initializer(self, name: str, is_array: bool, size: int | None) -> Values | str:
        line = self.line()
        if is_array:
            if not self.is_punct("{"):
                return f"{name} is not initialized by a list of literals"
            values = self._literals(self.balanced("{"), name)
            return values if isinstance(values, str) else _sized(values, size, name, line)
        start = self.at
        while not (self.is_punct(",") or self.is_punct(";")):
            token = self.peek()
            if token is None:
                raise CTextError(f"line {line}: the declaration of {name} is not ended by ';'")
            if token.kind == "punct" and token.text in _PAIRS:
                self.balanced(token.text)
            else:
                self.at += 1
        value = literal(self.tokens[start:self.at])
        return [value] if value is not None else f"{name} is not a literal"

    @staticmethod
    def _literals(inside: list[Token], name: str) -> Values | str:
        values: Values = []
        for item in split(inside):
            if not item:
                continue  # a trailing comma
            value = literal(item)
            if value is None:
                return f"{name} holds {' '.join(t.text for t in item)!r}, not a literal"
            values.append(value)
        return values

    def arguments(self, call: Call) -> list[Argument]:
        """The call's arguments, read in the scopes where the walk stands."""
        return [self._argument(item, call.name, call.line) for item in call.items]

    def _argument(self, items: list[Token], call: str, line: int) -> Argument:
        text = " ".join(t.text for t in items)
        stripped = _without_casts(items)
        sizes = [int(number(t)[0]) for t in items[:len(items) - len(stripped)]
                 if t.kind == "number"]  # (GLfloat[4]){…}: a compound literal's size
        items = stripped
        if items and items[0].text == "&":  # &array[0] or &scalar: the same values
            items = items[1:]
            if [t.text for t in items[1:]] in (["[", "0", "]"], ["[", "0u", "]"]):
                items = items[:1]
        if not items:
            raise CTextError(f"line {line}: {call} has an empty argument")
        value = literal(items)
        if value is not None:
            return Argument(text, values=[value])
        if items[0].text == "{" and _matching(items, 0) == len(items) - 1:
            values = self._literals(items[1:-1], "the array")
            if isinstance(values, str):
                raise CTextError(f"line {line}: {call}: {values}")
            return Argument(text, values=_sized(values, sizes[0] if sizes else None, text,
                                                line))
        first = items[0]
        if first.kind == "name" and len(items) == 1:
            found = self.lookup(first.text)
            if isinstance(found, list):
                return Argument(text, values=found)
            problem = found or f"{first.text!r} is not declared in the text"
            return Argument(text, constant=None if found else first.text,
                            problem=f"line {line}: {call}: {problem}")
        if (first.kind == "name" and len(items) == 3 and items[1].text == "+"
                and items[2].kind == "number" and number(items[2])[1]):
            return Argument(text, constant=first.text, offset=int(number(items[2])[0]))
        raise CTextError(f"line {line}: {call}: cannot read {text!r} (only literals, "
                         "constants and arrays or scalars declared with literals are read; "
                         "nothing is evaluated)")


def _sized(values: Values, size: int | None, name: str, line: int) -> Values:
    """An array of ``size`` (None: as given): the rest filled with 0, as C does."""
    if size is None:
        return values
    if len(values) > size:
        raise CTextError(f"line {line}: {name}[{size}] has {len(values)} initializers")
    return values + [0.0] * (size - len(values))
