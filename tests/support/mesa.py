"""Mesa's llvmpipe as a judge: a real fixed-function OpenGL (4.5 compatibility, GLSL 4.50).

PyOpenGL on OSMesa (Debian `libosmesa6`, pip `PyOpenGL`) in a worker process of the venv's
Python (`mesa_worker.py`), never in a process that imported bpy: Blender's own GL must not
meet OSMesa in one process. One worker serves the whole test session (started on first use,
ended at exit); each request gets a fresh GL context, so no state leaks between calls.

The state description uses GL's own names; every key is optional, an unknown one an error:

    {"lights": [{"GL_POSITION": [x, y, z, w], "GL_DIFFUSE": [r, g, b, a], ...}, ...],
         # GL_LIGHT0.. in order, set with glLightfv/glLightf under an identity modelview, so
         # GL_POSITION and GL_SPOT_DIRECTION are in eye space. The key's presence enables
         # GL_LIGHTING (an empty list lights with emission and ambient only).
     "material": {"GL_AMBIENT": ..., "GL_SHININESS": 10.0, ...},   # GL_FRONT_AND_BACK
     "light_model": {"GL_LIGHT_MODEL_AMBIENT": [...], "GL_LIGHT_MODEL_LOCAL_VIEWER": True,
                     "GL_LIGHT_MODEL_TWO_SIDE": True,
                     "GL_LIGHT_MODEL_COLOR_CONTROL": "GL_SEPARATE_SPECULAR_COLOR"},
     "shade_model": "GL_SMOOTH" | "GL_FLAT",
     "color_material": "GL_AMBIENT_AND_DIFFUSE" | "GL_AMBIENT" | ...,  # GL_FRONT_AND_BACK,
         # enables GL_COLOR_MATERIAL: the vertices' `color` stands for that material colour
     "texture_env": {"GL_TEXTURE_ENV_MODE": "GL_MODULATE", "GL_TEXTURE_ENV_COLOR": [...]},
     "fog": {"GL_FOG_MODE": "GL_LINEAR", "GL_FOG_START": 0.0, "GL_FOG_END": 1.0,
             "GL_FOG_DENSITY": 1.0, "GL_FOG_COLOR": [...]},
         # enables GL_FOG with GL_FOG_COORDINATE_SOURCE = GL_FOG_COORDINATE (the distance is
         # the vertices' `fog_coord`, interpolated; GL_FOG_HINT GL_NICEST: per fragment)
     "clamp_color": {"GL_CLAMP_VERTEX_COLOR": False},
         # glClampColor (ARB_color_buffer_float); GL's defaults TRUE and GL_FIXED_ONLY
     "enable": ["GL_NORMALIZE", ...]}  # any other glEnable

Values: lists of numbers for vectors, numbers, enum names as strings, bools (GL_TRUE/FALSE).

Measured on llvmpipe (Mesa 22.3.6; tests/equation/test_mesa.py checks each):
- Feedback (GL_3D_COLOR) returns the *primary* colour only: under GL_SEPARATE_SPECULAR_COLOR
  the specular is not in it. `light_vertices` gets the secondary colour from a second
  feedback of the same state with every other term zeroed under GL_SINGLE_COLOR.
- Lit vertex colours are clamped to [0, 1] (GL_CLAMP_VERTEX_COLOR's default TRUE, where the
  spec clamps them, GL 1.5 2.14.6); `clamp_color` GL_CLAMP_VERTEX_COLOR False unclamps them.
- The float framebuffer leaves the colour sum unclamped: primary + secondary reads back
  above 1 where GL 1.5 3.9 clamps it to [0, 1], and glClampColor(GL_CLAMP_FRAGMENT_COLOR,
  GL_TRUE) does not change that. Compare a separate-specular sum above 1 with the reference.
  GL_ADD's Cf + Ct is clamped (as the spec's table gives it) in the float buffer too.
"""

from __future__ import annotations

import atexit
import os
import pickle
import select
import struct
import subprocess
import sys
import tempfile
from typing import Any

import numpy as np
from paths import SUPPORT_DIR

WORKER = SUPPORT_DIR / "mesa_worker.py"
_TIMEOUT = 300.0  # seconds for one request: llvmpipe compiles each new shader first


class JudgeMissing(RuntimeError):
    """A judge that cannot run here, with the reason and what installs it."""


class MesaError(RuntimeError):
    """GL (or the worker) refused a request; the message carries the worker's traceback."""


class _Worker:
    def __init__(self) -> None:
        env = os.environ | {"PYOPENGL_PLATFORM": "osmesa"}
        self.stderr = tempfile.TemporaryFile()  # a file: a full pipe would stall the worker
        self.process = subprocess.Popen(
            [sys.executable, str(WORKER)], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
            stderr=self.stderr, env=env)

    def call(self, operation: str, arguments: dict[str, Any]) -> Any:
        process = self.process
        assert process.stdin is not None and process.stdout is not None
        data = pickle.dumps((operation, arguments), protocol=pickle.HIGHEST_PROTOCOL)
        try:
            process.stdin.write(struct.pack("<Q", len(data)) + data)
            process.stdin.flush()
            (size,) = struct.unpack("<Q", self._read(8))
            status, result = pickle.loads(self._read(size))
        except (OSError, EOFError, TimeoutError) as exc:
            self.close()
            self.stderr.seek(0)
            stderr = self.stderr.read().decode(errors="replace")
            raise MesaError(f"the Mesa worker died ({exc!r}, exit {process.returncode}):\n"
                            f"{stderr}") from None
        if status != "ok":
            raise MesaError(result)
        return result

    def _read(self, size: int) -> bytes:
        stdout = self.process.stdout
        assert stdout is not None
        data = b""
        while len(data) < size:
            ready, _, _ = select.select([stdout], [], [], _TIMEOUT)
            if not ready:
                raise TimeoutError(f"no answer in {_TIMEOUT} s")
            chunk = os.read(stdout.fileno(), size - len(data))
            if not chunk:
                raise EOFError("the worker closed its output")
            data += chunk
        return data

    def close(self) -> None:
        if self.process.poll() is None:
            assert self.process.stdin is not None
            self.process.stdin.close()
            try:
                self.process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()


_WORKERS: list[_Worker] = []


def _call(operation: str, **arguments: Any) -> Any:
    if not _WORKERS or _WORKERS[0].process.poll() is not None:
        _WORKERS[:] = [_Worker()]
    return _WORKERS[0].call(operation, arguments)


@atexit.register
def _close() -> None:
    for worker in _WORKERS:
        worker.close()


def require() -> dict[str, str]:
    """The GL that judges (vendor, renderer, version, glsl); raises JudgeMissing with the
    reason and the install command if it cannot run here. The `mesa` fixture calls it, so a
    test of a missing judge errors with that reason."""
    try:
        found: dict[str, str] = _call("info")
    except MesaError as exc:
        raise JudgeMissing(
            "Mesa's llvmpipe through PyOpenGL on OSMesa cannot run: ./dev.sh test installs "
            "it (apt-get install libosmesa6; PyOpenGL from tools/requirements-*.txt).\n"
            f"{exc}") from None
    if "llvmpipe" not in found["renderer"]:
        raise JudgeMissing(f"OSMesa runs {found['renderer']!r}, not llvmpipe")
    return found


def light_vertices(state: dict[str, Any], positions: Any, normals: Any, colors: Any = None,
                   backfacing: Any = None) -> dict[str, np.ndarray]:
    """GL's fixed-function lighting of eye-space vertices, read back through feedback.

    positions, normals: (N, 3) in eye space (the modelview is the identity); colors: (N, 3|4)
    glColor per vertex, which glColorMaterial reads (without it GL's current colour (1, 1, 1,
    1) is unused by lighting); backfacing: (N,) bools, the vertex lit as a corner of a
    back-facing polygon (under GL_LIGHT_MODEL_TWO_SIDE with -n and the back material).
    Returns {"primary": (N, 4) RGBA}, plus {"secondary": (N, 3)} under
    GL_SEPARATE_SPECULAR_COLOR, float64 of GL's float32 values.
    """
    return dict(_call("light_vertices", state=state, positions=positions, normals=normals,
                      colors=colors, backfacing=backfacing))


def render(state: dict[str, Any], vertices: dict[str, Any], width: int, height: int, *,
           modelview: Any = None, projection: Any = None, texture: Any = None,
           clear_color: Any = (0.0, 0.0, 0.0, 0.0)) -> np.ndarray:
    """Triangles rendered into a float framebuffer: (height, width, 4) float64, row 0 the
    bottom (window y = 0), pixel [y, x] sampled at its centre (x + 0.5, y + 0.5).

    vertices: arrays of one length (3 per triangle, GL_TRIANGLES) named after GL's vertex
    arrays: "vertex" (N, 3|4) object space, "normal" (N, 3), "color" (N, 3|4), "tex_coord"
    (N, 2), "fog_coord" (N,). modelview, projection: 4x4 row-major (acting as M @ v), identity
    if None. texture: (h, w, 4) RGBA, uint8 (GL_RGBA8, b / 255) or float (GL_RGBA32F), row 0
    at t = 0, nearest filtering, GL_REPEAT; `texture_env` in the state sets its environment
    (GL's default GL_MODULATE). Depth test GL_LESS on.
    """
    return np.asarray(_call("render", state=state, vertices=vertices, width=width,
                            height=height, modelview=modelview, projection=projection,
                            texture=texture, clear_color=clear_color))


def run_glsl(vertex: str, fragment: str, count: int, *, uniforms: dict[str, Any],
             attributes: dict[str, Any], modelview: Any = None,
             projection: Any = None) -> np.ndarray:
    """A GLSL program run over `count` points, each point's output colour: (count, 4).

    Each point is drawn on a pixel of its own of a float target, after the shader's own main
    has run (the runner renames it and sets gl_Position afterwards), so the fragment shader
    sees the point's vertex outputs unchanged and the colour reads back exactly, unclamped
    (GL_CLAMP_VERTEX_COLOR and GL_CLAMP_FRAGMENT_COLOR off). uniforms: every active uniform
    by name (float, vec2-4, mat3, mat4 row-major, int, bool); one missing, or given but
    inactive, is an error. attributes: (count, k) per active attribute; the compatibility
    built-ins gl_Vertex, gl_Normal, gl_Color, gl_MultiTexCoord0, gl_FogCoord by name.
    modelview, projection: what gl_ModelViewMatrix, gl_NormalMatrix, gl_ProjectionMatrix
    and gl_ModelViewProjectionMatrix read (row-major, identity if None).
    """
    return np.asarray(_call("run_glsl", vertex=vertex, fragment=fragment, count=count,
                            uniforms=uniforms, attributes=attributes, modelview=modelview,
                            projection=projection))
