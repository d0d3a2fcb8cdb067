"""The GL side of the Mesa judge (tests/support/mesa.py): runs in a process of its own.

Started by mesa.py with the venv's Python and PYOPENGL_PLATFORM=osmesa, never with bpy
imported (Blender's own GL must not meet OSMesa in one process). It reads requests on stdin
and answers on stdout, each a length-prefixed pickle: (operation, keyword arguments) in,
("ok", result) or ("error", message) out. Plain data in, numpy out. mesa.py documents the
operations and the state description.

Each request gets a fresh context (GL's initial state, nothing left from the last request)
made current on OSMesa's float framebuffer, `OSMesaMakeCurrent(ctx, buf, GL_FLOAT, w, h)`:
llvmpipe keeps RGBA float32 there, so the pixels read back exactly.
"""

from __future__ import annotations

import ctypes
import os
import pickle
import re
import struct
import sys
import traceback
from collections.abc import Callable
from typing import Any

import numpy as np

os.environ.setdefault("PYOPENGL_PLATFORM", "osmesa")
from OpenGL import GL, osmesa  # noqa: E402
from OpenGL.raw.GL.VERSION import GL_1_0 as GL_RAW  # noqa: E402

# State keys that only the fragment stage reads (a render), never the vertex stage (feedback).
_FRAGMENT_KEYS = {"texture_env", "fog"}
_STATE_KEYS = {"lights", "material", "light_model", "shade_model", "color_material",
               "clamp_color", "enable"} | _FRAGMENT_KEYS
_CONTEXT: list[Any] = []  # the current OSMesa context and buffer, replaced by the next request


def _make_current(width: int, height: int) -> np.ndarray:
    """A fresh context (RGBA, 24-bit depth) current on a new (height, width, 4) float buffer;
    row 0 of the buffer is window row y = 0 (the bottom)."""
    ctx = osmesa.OSMesaCreateContextExt(osmesa.OSMESA_RGBA, 24, 0, 0, None)
    if not ctx:
        raise RuntimeError("OSMesaCreateContextExt failed")
    buffer = np.zeros((height, width, 4), np.float32)
    if not osmesa.OSMesaMakeCurrent(ctx, buffer, GL.GL_FLOAT, width, height):
        raise RuntimeError(f"OSMesaMakeCurrent failed for a {width}x{height} float buffer")
    # the previous context once it is no longer current (destroying the current one crashes)
    while _CONTEXT:
        osmesa.OSMesaDestroyContext(_CONTEXT.pop()[0])
    _CONTEXT.append((ctx, buffer))  # the buffer lives as long as its context
    GL.glViewport(0, 0, width, height)
    return buffer


def _enum(name: Any) -> Any:
    """A GL enum from its name ('GL_MODULATE'); a bool becomes GL_TRUE / GL_FALSE."""
    if isinstance(name, bool):
        return GL.GL_TRUE if name else GL.GL_FALSE
    if not isinstance(name, str) or not name.startswith("GL_"):
        raise ValueError(f"expected a GL enum name such as 'GL_MODULATE', got {name!r}")
    try:
        return getattr(GL, name)
    except AttributeError:
        raise ValueError(f"{name} is not a GL enum") from None


def _set_all(setter_v: Callable[..., Any], setter: Callable[..., Any], *target: Any,
             params: dict[str, Any]) -> None:
    """glXxxfv for vectors, glXxxf for numbers, enum names and bools (as GL allows), in order."""
    for name, value in params.items():
        if isinstance(value, (str, bool)):
            setter(*target, _enum(name), float(_enum(value)))
        elif np.ndim(value) == 0:
            setter(*target, _enum(name), float(value))
        else:
            setter_v(*target, _enum(name), np.asarray(value, np.float32).reshape(-1))


def _load_matrix(mode: Any, value: Any) -> None:
    """A 4x4 row-major matrix (acting as M @ v) loaded as GL's column-major one."""
    m = np.asarray(np.eye(4) if value is None else value, np.float64)
    if m.shape != (4, 4):
        raise ValueError(f"a matrix must be 4x4, got shape {m.shape}")
    GL.glMatrixMode(mode)
    GL.glLoadMatrixd(np.ascontiguousarray(m.T))


def _apply_state(state: dict[str, Any]) -> None:
    """GL state from its description; an unknown key is an error, never ignored."""
    unknown = set(state) - _STATE_KEYS
    if unknown:
        raise ValueError(f"unknown state key(s) {sorted(unknown)}; known: {sorted(_STATE_KEYS)}")
    for cap in state.get("enable", ()):
        GL.glEnable(_enum(cap))
    for target, mode in state.get("clamp_color", {}).items():
        GL.glClampColor(_enum(target), _enum(mode))
    GL.glShadeModel(_enum(state.get("shade_model", "GL_SMOOTH")))
    if "lights" in state:
        GL.glEnable(GL.GL_LIGHTING)
        # GL_POSITION and GL_SPOT_DIRECTION are transformed by the modelview matrix current
        # when they are set (GL 1.5 2.14.2): identity here, so the description is eye space.
        _load_matrix(GL.GL_MODELVIEW, None)
        if len(state["lights"]) > 8:
            raise ValueError(f"GL guarantees 8 lights, got {len(state['lights'])}")
        for index, light in enumerate(state["lights"]):
            GL.glEnable(GL.GL_LIGHT0 + index)
            _set_all(GL.glLightfv, GL.glLightf, GL.GL_LIGHT0 + index, params=light)
    _set_all(GL.glMaterialfv, GL.glMaterialf, GL.GL_FRONT_AND_BACK,
             params=state.get("material", {}))
    _set_all(GL.glLightModelfv, GL.glLightModelf, params=state.get("light_model", {}))
    if "color_material" in state:
        GL.glColorMaterial(GL.GL_FRONT_AND_BACK, _enum(state["color_material"]))
        GL.glEnable(GL.GL_COLOR_MATERIAL)
    if "fog" in state:
        GL.glEnable(GL.GL_FOG)
        # The fog distance is the caller's: GL 1.4's fog coordinate, per fragment.
        GL.glFogi(GL.GL_FOG_COORDINATE_SOURCE, GL.GL_FOG_COORDINATE)
        GL.glHint(GL.GL_FOG_HINT, GL.GL_NICEST)
        _set_all(GL.glFogfv, GL.glFogf, params=state["fog"])
    if "texture_env" in state:
        _set_all(GL.glTexEnvfv, GL.glTexEnvf, GL.GL_TEXTURE_ENV, params=state["texture_env"])
    _check_gl("setting the state")


def _check_gl(what: str) -> None:
    error = GL.glGetError()
    if error != GL.GL_NO_ERROR:
        raise RuntimeError(f"GL error 0x{error:04x} after {what}")


def _rows(name: str, value: Any, count: int, widths: tuple[int, ...]) -> np.ndarray:
    """A (count, width) float32 array, width one of `widths`, or a clear error."""
    array = np.ascontiguousarray(value, np.float32)
    if array.ndim == 1 and widths[0] == 1:
        array = array.reshape(-1, 1)
    if array.ndim != 2 or array.shape[0] != count or array.shape[1] not in widths:
        shapes = " or ".join(f"({count}, {w})" for w in widths)
        raise ValueError(f"{name} must have shape {shapes}, got {array.shape}")
    return array


# The fixed-function vertex arrays (GL 1.5 2.8): name -> (client state, widths, pointer call).
_ARRAYS: dict[str, tuple[Any, tuple[int, ...], Callable[[np.ndarray], None]]] = {
    "vertex": (GL.GL_VERTEX_ARRAY, (3, 4),
               lambda a: GL.glVertexPointer(a.shape[1], GL.GL_FLOAT, 0, a)),
    "normal": (GL.GL_NORMAL_ARRAY, (3,), lambda a: GL.glNormalPointer(GL.GL_FLOAT, 0, a)),
    "color": (GL.GL_COLOR_ARRAY, (3, 4),
              lambda a: GL.glColorPointer(a.shape[1], GL.GL_FLOAT, 0, a)),
    "tex_coord": (GL.GL_TEXTURE_COORD_ARRAY, (2, 3, 4),
                  lambda a: GL.glTexCoordPointer(a.shape[1], GL.GL_FLOAT, 0, a)),
    "fog_coord": (GL.GL_FOG_COORDINATE_ARRAY, (1,),
                  lambda a: GL.glFogCoordPointer(GL.GL_FLOAT, 0, a)),
}


def _draw(mode: Any, vertices: dict[str, Any]) -> None:
    """glDrawArrays of the given vertex arrays (all of one length)."""
    unknown = set(vertices) - set(_ARRAYS)
    if unknown or "vertex" not in vertices:
        raise ValueError(f"vertex arrays are {sorted(_ARRAYS)} with 'vertex' required, "
                         f"got {sorted(vertices)}")
    count = len(vertices["vertex"])
    kept = []  # GL reads client arrays at the draw call: they must live until then
    for name, value in vertices.items():
        state, widths, pointer = _ARRAYS[name]
        array = _rows(name, value, count, widths)
        GL.glEnableClientState(state)
        pointer(array)
        kept.append(array)
    GL.glDrawArrays(mode, 0, count)
    GL.glFinish()
    _check_gl("drawing")
    del kept


# --- a. fixed-function lighting of vertices, through feedback ----------------------------

_FEEDBACK_FLOATS = 7  # GL_3D_COLOR in RGBA mode: x, y, z, r, g, b, a (GL 1.5 5.3, table 5.2)


def _feedback_triangles(state: dict[str, Any], vertices: dict[str, Any],
                        scale: float) -> np.ndarray:
    """GL_3D_COLOR feedback of eye-space triangles under the projection diag(s, s, s, 1):
    (corners, 7) in the order drawn. Raises unless every triangle came back whole."""
    corners = len(vertices["vertex"])
    size = corners // 3 * (2 + 3 * _FEEDBACK_FLOATS) + 1
    feedback = (ctypes.c_float * size)()
    _make_current(8, 8)
    _apply_state(state)
    _load_matrix(GL.GL_PROJECTION, np.diag([scale, scale, scale, 1.0]))
    _load_matrix(GL.GL_MODELVIEW, None)
    # PyOpenGL 3.1.10's glRenderMode wrapper fails on Python 3.11 (it calls ctypes.voidp):
    # the raw entry points, with a buffer this function owns.
    GL_RAW.glFeedbackBuffer(size, GL.GL_3D_COLOR, feedback)
    GL_RAW.glRenderMode(GL.GL_FEEDBACK)
    _draw(GL.GL_TRIANGLES, vertices)
    written = GL_RAW.glRenderMode(GL.GL_RENDER)
    if not 0 <= written < size:
        raise RuntimeError(f"the feedback buffer overflowed ({written} of {size} floats)")
    values = np.frombuffer(feedback, np.float32, written).reshape(-1, 2 + 3 * _FEEDBACK_FLOATS)
    if (len(values) != corners // 3 or not np.all(values[:, 0] == float(GL.GL_POLYGON_TOKEN))
            or not np.all(values[:, 1] == 3.0)):
        raise RuntimeError("feedback did not return one whole triangle per triangle drawn")
    return values[:, 2:].reshape(corners, _FEEDBACK_FLOATS).astype(np.float64)


def _specular_only(state: dict[str, Any], colors: np.ndarray | None
                   ) -> tuple[dict[str, Any], np.ndarray | None]:
    """The state with every term but the specular one zeroed, under GL_SINGLE_COLOR: its lit
    colour is the spec's secondary colour (GL 1.5 2.14.1, sum of att spot f (n.h)^s s_cm s_cli),
    and the vertex colours that glColorMaterial reads, zeroed unless they are the specular."""
    zero = [0.0, 0.0, 0.0, 1.0]
    material = dict(state.get("material", {}))
    material.update(GL_AMBIENT=zero, GL_DIFFUSE=zero, GL_EMISSION=zero)
    model = dict(state.get("light_model", {}))
    model.update(GL_LIGHT_MODEL_AMBIENT=zero, GL_LIGHT_MODEL_COLOR_CONTROL="GL_SINGLE_COLOR")
    tracked = state.get("color_material")
    if colors is not None and tracked is not None and tracked != "GL_SPECULAR":
        colors = np.zeros_like(colors)
    return {**state, "material": material, "light_model": model}, colors


def light_vertices(state: dict[str, Any], positions: Any, normals: Any, colors: Any = None,
                   backfacing: Any = None) -> dict[str, np.ndarray]:
    """See mesa.light_vertices."""
    fragment = _FRAGMENT_KEYS & set(state)
    if fragment:
        raise ValueError(f"{sorted(fragment)} act on fragments; feedback returns vertex colours")
    if state.get("shade_model", "GL_SMOOTH") != "GL_SMOOTH":
        raise ValueError("lighting vertices needs GL_SMOOTH (GL_FLAT gives one vertex's colour "
                         "to the whole triangle)")
    count = len(positions)
    p = _rows("positions", positions, count, (3,)).astype(np.float64)
    n = _rows("normals", normals, count, (3,))
    back = np.zeros(count, bool) if backfacing is None else np.asarray(backfacing, bool)
    if back.shape != (count,):
        raise ValueError(f"backfacing must have shape ({count},), got {back.shape}")
    c = None if colors is None else _rows("colors", colors, count, (3, 4))
    # Each vertex is the first corner of a small triangle of its own, whose three corners have
    # its normal and colour. Lighting happens in eye space, so the projection only has to keep
    # the triangles whole: a uniform scale into the clip volume, which keeps the eye-space
    # winding as the window winding, counter-clockwise (front-facing) or clockwise
    # (back-facing: lit with -n under two-sided lighting, GL 1.5 2.14.1).
    reach = float(max(1.0, np.max(np.abs(p), initial=0.0)))
    dx = np.array([0.125 * reach, 0.0, 0.0])
    dy = np.array([0.0, 0.125 * reach, 0.0])
    second = np.where(back[:, None], p + dy, p + dx)
    third = np.where(back[:, None], p + dx, p + dy)
    scale = 0.5 / (1.125 * reach)

    def lit(run_state: dict[str, Any], run_colors: np.ndarray | None) -> np.ndarray:
        vertices: dict[str, Any] = {
            "vertex": np.stack([p, second, third], axis=1).reshape(-1, 3),
            "normal": np.repeat(n, 3, axis=0)}
        if run_colors is not None:
            vertices["color"] = np.repeat(run_colors, 3, axis=0)
        out = _feedback_triangles(run_state, vertices, scale).reshape(count, 3, -1)[:, 0]
        # the window position says the corner is the vertex asked for (no reordering)
        window = (out[:, :2] - 4.0) / 4.0 / scale
        if not np.allclose(window, p[:, :2], rtol=1e-4, atol=1e-4 * reach):
            raise RuntimeError("feedback returned the triangles' corners in another order")
        return out[:, 3:]

    result = {"primary": lit(state, c)}
    control = state.get("light_model", {}).get("GL_LIGHT_MODEL_COLOR_CONTROL")
    if control == "GL_SEPARATE_SPECULAR_COLOR" and "lights" in state:
        result["secondary"] = lit(*_specular_only(state, c))[:, :3]
    return result


# --- b. a rendered float image -------------------------------------------------------------

def _bind_texture(texture: Any) -> None:
    """A 2D RGBA texture, nearest filtering, no mipmaps, GL's default REPEAT wrap. Row 0 is
    t = 0. Bytes stay 8-bit normalised (GL_RGBA8); floats stay float (GL_RGBA32F)."""
    image = np.asarray(texture)
    if image.ndim != 3 or image.shape[2] != 4:
        raise ValueError(f"a texture must be (height, width, 4) RGBA, got {image.shape}")
    if image.dtype == np.uint8:
        internal, kind = GL.GL_RGBA8, GL.GL_UNSIGNED_BYTE
    else:
        image = image.astype(np.float32)
        internal, kind = GL.GL_RGBA32F, GL.GL_FLOAT
    image = np.ascontiguousarray(image)
    GL.glBindTexture(GL.GL_TEXTURE_2D, GL.glGenTextures(1))
    GL.glPixelStorei(GL.GL_UNPACK_ALIGNMENT, 1)
    GL.glTexImage2D(GL.GL_TEXTURE_2D, 0, internal, image.shape[1], image.shape[0], 0,
                    GL.GL_RGBA, kind, image)
    GL.glTexParameteri(GL.GL_TEXTURE_2D, GL.GL_TEXTURE_MIN_FILTER, GL.GL_NEAREST)
    GL.glTexParameteri(GL.GL_TEXTURE_2D, GL.GL_TEXTURE_MAG_FILTER, GL.GL_NEAREST)
    GL.glEnable(GL.GL_TEXTURE_2D)
    _check_gl("creating the texture")


def render(state: dict[str, Any], vertices: dict[str, Any], width: int, height: int,
           modelview: Any = None, projection: Any = None, texture: Any = None,
           clear_color: Any = (0.0, 0.0, 0.0, 0.0)) -> np.ndarray:
    """See mesa.render."""
    if "texture_env" in state and texture is None:
        raise ValueError("a texture_env needs a texture")
    if "fog" in state and "fog_coord" not in vertices:
        raise ValueError("fog needs a fog_coord per vertex (the fog source is the coordinate)")
    if len(vertices.get("vertex", ())) % 3:
        raise ValueError("vertices must be whole triangles (3 per triangle)")
    buffer = _make_current(width, height)
    _apply_state(state)
    if texture is not None:
        _bind_texture(texture)
    _load_matrix(GL.GL_PROJECTION, projection)
    _load_matrix(GL.GL_MODELVIEW, modelview)
    GL.glEnable(GL.GL_DEPTH_TEST)
    GL.glClearColor(*[float(v) for v in clear_color])
    GL.glClear(GL.GL_COLOR_BUFFER_BIT | GL.GL_DEPTH_BUFFER_BIT)
    _draw(GL.GL_TRIANGLES, vertices)
    return buffer.astype(np.float64)


# --- c. a GLSL program over points ----------------------------------------------------------

_PIXEL_ATTRIBUTE = "mesa_judge_pixel"
# Fixed-function attributes a compatibility-profile shader reads: name -> vertex array.
_BUILTIN_ATTRIBUTES = {"gl_Vertex": "vertex", "gl_Normal": "normal", "gl_Color": "color",
                       "gl_MultiTexCoord0": "tex_coord", "gl_FogCoord": "fog_coord"}
_MAIN = re.compile(r"\bvoid\s+main\s*\(\s*(void)?\s*\)")


def _placed_vertex_shader(source: str) -> str:
    """The vertex shader with its main renamed and a main that runs it, then puts the point
    on its own pixel (from an attribute of the runner's), whatever gl_Position it computed."""
    if len(_MAIN.findall(source)) != 1:
        raise ValueError("the vertex shader must define main() once")
    version = re.search(r"^\s*#version\s+(\d+)", source, re.MULTILINE)
    keyword = "in" if version and int(version.group(1)) >= 130 else "attribute"
    return (_MAIN.sub("void mesa_judge_shader_main()", source)
            + f"\n{keyword} vec2 {_PIXEL_ATTRIBUTE};\n"
            f"void main() {{ mesa_judge_shader_main(); "
            f"gl_Position = vec4({_PIXEL_ATTRIBUTE}, 0.0, 1.0); }}\n")


def _compiled(kind: Any, source: str, name: str) -> Any:
    shader = GL.glCreateShader(kind)
    GL.glShaderSource(shader, source)
    GL.glCompileShader(shader)
    if not GL.glGetShaderiv(shader, GL.GL_COMPILE_STATUS):
        log = GL.glGetShaderInfoLog(shader).decode(errors="replace")
        raise ValueError(f"the {name} shader does not compile:\n{log}")
    return shader


def _program(vertex: str, fragment: str) -> Any:
    program = GL.glCreateProgram()
    GL.glAttachShader(program, _compiled(GL.GL_VERTEX_SHADER, _placed_vertex_shader(vertex),
                                         "vertex"))
    GL.glAttachShader(program, _compiled(GL.GL_FRAGMENT_SHADER, fragment, "fragment"))
    GL.glLinkProgram(program)
    if not GL.glGetProgramiv(program, GL.GL_LINK_STATUS):
        log = GL.glGetProgramInfoLog(program).decode(errors="replace")
        raise ValueError(f"the program does not link:\n{log}")
    return program


def _active(program: Any, count_of: Any, get: Callable[..., Any]) -> dict[str, Any]:
    """Active uniforms or attributes: name -> GL type."""
    found = {}
    for index in range(GL.glGetProgramiv(program, count_of)):
        name, size, kind = get(program, index)
        name = name.decode()
        if size != 1:
            raise ValueError(f"{name} is an array: the runner sets single values only")
        found[name] = kind
    return found


# uniform type -> how a value sets it
_UNIFORM_SETTERS: dict[Any, Callable[[int, np.ndarray], None]] = {
    GL.GL_FLOAT: lambda at, v: GL.glUniform1f(at, float(v[0])),
    GL.GL_FLOAT_VEC2: lambda at, v: GL.glUniform2fv(at, 1, v),
    GL.GL_FLOAT_VEC3: lambda at, v: GL.glUniform3fv(at, 1, v),
    GL.GL_FLOAT_VEC4: lambda at, v: GL.glUniform4fv(at, 1, v),
    GL.GL_FLOAT_MAT3: lambda at, v: GL.glUniformMatrix3fv(at, 1, GL.GL_TRUE, v),
    GL.GL_FLOAT_MAT4: lambda at, v: GL.glUniformMatrix4fv(at, 1, GL.GL_TRUE, v),
    GL.GL_INT: lambda at, v: GL.glUniform1i(at, int(v[0])),
    GL.GL_BOOL: lambda at, v: GL.glUniform1i(at, int(v[0])),
}
_UNIFORM_SIZES = {GL.GL_FLOAT: 1, GL.GL_FLOAT_VEC2: 2, GL.GL_FLOAT_VEC3: 3, GL.GL_FLOAT_VEC4: 4,
                  GL.GL_FLOAT_MAT3: 9, GL.GL_FLOAT_MAT4: 16, GL.GL_INT: 1, GL.GL_BOOL: 1}


def _set_uniforms(program: Any, uniforms: dict[str, Any]) -> None:
    """Every active uniform from `uniforms`, which must name exactly those (a uniform left at
    its default 0 would judge a different shader). Matrices row-major, as M @ v."""
    active = {name: kind for name, kind in
              _active(program, GL.GL_ACTIVE_UNIFORMS, GL.glGetActiveUniform).items()
              if not name.startswith("gl_")}
    if set(uniforms) != set(active):
        raise ValueError(f"uniforms given but not active in the program: "
                         f"{sorted(set(uniforms) - set(active))}; active but not given: "
                         f"{sorted(set(active) - set(uniforms))}")
    for name, kind in active.items():
        if kind not in _UNIFORM_SETTERS:
            raise ValueError(f"uniform {name} has a type (0x{kind:04x}) the runner cannot set")
        value = np.asarray(uniforms[name], np.float32).reshape(-1)
        if value.size != _UNIFORM_SIZES[kind]:
            raise ValueError(f"uniform {name} takes {_UNIFORM_SIZES[kind]} values, "
                             f"got {value.size}")
        _UNIFORM_SETTERS[kind](GL.glGetUniformLocation(program, name), value)
    _check_gl("setting the uniforms")


def run_glsl(vertex: str, fragment: str, count: int, uniforms: dict[str, Any],
             attributes: dict[str, Any], modelview: Any = None,
             projection: Any = None) -> np.ndarray:
    """See mesa.run_glsl."""
    width = min(count, 256)
    height = -(-count // width)
    buffer = _make_current(width, height)
    program = _program(vertex, fragment)
    GL.glUseProgram(program)
    _set_uniforms(program, uniforms)
    # gl_ModelViewMatrix, gl_NormalMatrix, gl_ModelViewProjectionMatrix come from these
    _load_matrix(GL.GL_PROJECTION, projection)
    _load_matrix(GL.GL_MODELVIEW, modelview)
    # What the shader writes, unclamped (ARB_color_buffer_float; a float buffer would not
    # clamp fragments anyway, but vertex outputs such as gl_FrontColor are clamped by default).
    GL.glClampColor(GL.GL_CLAMP_VERTEX_COLOR, GL.GL_FALSE)
    GL.glClampColor(GL.GL_CLAMP_FRAGMENT_COLOR, GL.GL_FALSE)
    # Every active attribute given; a given one inactive is an error too, but for a built-in
    # (gl_Vertex is dead once the runner overrides gl_Position).
    active = set(_active(program, GL.GL_ACTIVE_ATTRIBUTES, GL.glGetActiveAttrib))
    given = set(attributes) | {_PIXEL_ATTRIBUTE}
    unused = {name for name in given - active if name not in _BUILTIN_ATTRIBUTES}
    if unused or active - given:
        raise ValueError(f"attributes given but not active: {sorted(unused)}; "
                         f"active but not given: {sorted(active - given)}")
    index = np.arange(count)
    # point i at the centre of pixel (i % width, i // width), in normalised device coordinates
    pixel = np.stack([(2.0 * (index % width) + 1.0) / width - 1.0,
                      (2.0 * (index // width) + 1.0) / height - 1.0], axis=1)
    vertices: dict[str, Any] = {}
    kept = []
    for name, value in {**attributes, _PIXEL_ATTRIBUTE: pixel}.items():
        if name in _BUILTIN_ATTRIBUTES:
            vertices[_BUILTIN_ATTRIBUTES[name]] = value
            continue
        array = _rows(name, value, count, (1, 2, 3, 4))
        location = GL.glGetAttribLocation(program, name)
        GL.glEnableVertexAttribArray(location)
        GL.glVertexAttribPointer(location, array.shape[1], GL.GL_FLOAT, GL.GL_FALSE, 0, array)
        kept.append(array)
    # gl_Vertex is attribute 0 in the compatibility profile: without it, a zero vertex array
    # still makes the draw provoke one vertex per point
    vertices.setdefault("vertex", np.zeros((count, 3), np.float32))
    GL.glClearColor(0.0, 0.0, 0.0, 0.0)
    GL.glClear(GL.GL_COLOR_BUFFER_BIT)
    _draw(GL.GL_POINTS, vertices)
    del kept
    return buffer.reshape(-1, 4)[:count].astype(np.float64)


def info() -> dict[str, str]:
    """The GL that judges: vendor, renderer, version, GLSL version."""
    _make_current(1, 1)
    names = {"vendor": GL.GL_VENDOR, "renderer": GL.GL_RENDERER, "version": GL.GL_VERSION,
             "glsl": GL.GL_SHADING_LANGUAGE_VERSION}
    return {key: GL.glGetString(value).decode() for key, value in names.items()}


_OPERATIONS: dict[str, Callable[..., Any]] = {
    "light_vertices": light_vertices, "render": render, "run_glsl": run_glsl, "info": info}


def _read(stream: Any, size: int) -> bytes:
    data = b""
    while len(data) < size:
        chunk = stream.read(size - len(data))
        if not chunk:
            raise EOFError
        data += chunk
    return data


def main() -> None:
    requests = sys.stdin.buffer
    answers = os.fdopen(os.dup(sys.stdout.fileno()), "wb")
    sys.stdout = sys.stderr  # a stray print must not corrupt the answers
    while True:
        try:
            (size,) = struct.unpack("<Q", _read(requests, 8))
        except EOFError:
            return
        operation, arguments = pickle.loads(_read(requests, size))
        try:
            answer = ("ok", _OPERATIONS[operation](**arguments))
        except Exception as exc:  # the caller raises it, with the worker's traceback
            answer = ("error", f"{type(exc).__name__}: {exc}\n{traceback.format_exc()}")
        data = pickle.dumps(answer, protocol=pickle.HIGHEST_PROTOCOL)
        answers.write(struct.pack("<Q", len(data)) + data)
        answers.flush()


if __name__ == "__main__":
    main()
