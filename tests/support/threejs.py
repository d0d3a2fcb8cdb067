"""three.js as a judge of .glb files: its GLTFLoader and WebGLRenderer, as a web page uses
them, in headless Debian Chromium (WebGL through SwiftShader), pixels back as numpy.

tools/threejs_viewer (npm `three` and `playwright-core`, pinned by its package-lock.json and
installed by ./dev.sh test; Debian `chromium`) serves its page and the file on loopback.
One Chromium serves a `Viewer` (the `threejs` fixture starts one per test module).

What three.js shows (r187, its defaults; tests/bake/test_threejs.py checks it on a file
written by Blender's exporter): the renderer's output colour space is sRGB, no tone mapping,
and it works in linear sRGB. KHR_materials_unlit loads as a MeshBasicMaterial: its colour
is baseColorFactor (linear, glTF 2.0 §3.9.2), its map the baseColorTexture marked
SRGBColorSpace (decoded from sRGB to linear when sampled), COLOR_0 (linear, as glTF says)
multiplies as stored. So a pixel shows, per channel,

    byte = round(255 * OETF(factor * EOTF(texel / 255) * COLOR_0))

with EOTF / OETF the piecewise sRGB curves (IEC 61966-2-1), as `srgb_encode` here writes.
"""

from __future__ import annotations

import base64
import json
import os
import select
import shutil
import subprocess
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
from paths import REPO_ROOT

VIEWER = REPO_ROOT / "tools" / "threejs_viewer"
CHROMIUM = Path(os.environ.get("GL_CHROMIUM", "/usr/bin/chromium"))
_TIMEOUT = 120.0  # seconds: Chromium's start, or one render through SwiftShader


class JudgeMissing(RuntimeError):
    """three.js, node or Chromium is not installed."""


def srgb_decode(value: Any) -> np.ndarray:
    """The sRGB EOTF (IEC 61966-2-1): stored 0..1 -> linear."""
    v = np.asarray(value, np.float64)
    return np.where(v <= 0.04045, v / 12.92, ((v + 0.055) / 1.055) ** 2.4)


def srgb_encode(value: Any) -> np.ndarray:
    """The sRGB OETF, linear -> stored 0..1 (clamped to 0..1 first, as an 8-bit canvas is)."""
    v = np.clip(np.asarray(value, np.float64), 0.0, 1.0)
    return np.where(v <= 0.0031308, v * 12.92, 1.055 * v ** (1 / 2.4) - 0.055)


def require() -> None:
    """Raises JudgeMissing, naming what installs it, unless node, Chromium and the viewer's
    npm packages are there (the `threejs` fixture calls it)."""
    if shutil.which("node") is None:
        raise JudgeMissing("node is not installed (the three.js judge runs on node 20)")
    if not CHROMIUM.is_file():
        raise JudgeMissing(f"no Chromium at {CHROMIUM}: ./dev.sh test installs it "
                           "(apt-get install chromium)")
    for package in ("three", "playwright-core"):
        if not (VIEWER / "node_modules" / package).is_dir():
            raise JudgeMissing(f"{package} is not installed in {VIEWER}: ./dev.sh test "
                               f"installs it (npm ci --prefix {VIEWER})")


class Viewer:
    """One headless Chromium with three.js's page open, rendering a file per call."""

    def __init__(self) -> None:
        require()
        node = shutil.which("node")
        assert node is not None  # require() checked it
        self._stderr = tempfile.TemporaryFile()  # a file: a full pipe would stall the viewer
        self.process = subprocess.Popen(
            [node, str(VIEWER / "render.mjs")], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
            stderr=self._stderr, env=os.environ | {"GL_CHROMIUM": str(CHROMIUM)})
        self._pending = b""
        try:
            self.info: dict[str, Any] = self._answer()
        except RuntimeError as exc:
            self.close()
            raise JudgeMissing(f"three.js's page did not start in Chromium: {exc}") from None

    def render(self, glb: Path, width: int, height: int,
               camera: dict[str, Any] | None = None,
               shaders: dict[str, dict[str, Any]] | None = None) -> np.ndarray:
        """The file rendered by three.js: (height, width, 4) uint8 RGBA, row 0 the bottom (as
        glReadPixels and Blender's Image.pixels). camera None: the file's first camera;
        else in glTF's space (+Y up): {"position", "target", "up": [x, y, z], "near",
        "far", and "ortho": [left, right, bottom, top] or "yfov": degrees}. shaders: a
        ShaderMaterial (GLSL ES, as three.js takes it) in place of each material named,
        {name: {"vertex", "fragment", "uniforms": {name: number or [x, y, z(, w)]}}},
        drawn double-sided."""
        assert self.process.stdin is not None
        request = {"glb": str(Path(glb).resolve()), "width": width, "height": height,
                   "camera": camera, "shaders": shaders}
        self.process.stdin.write((json.dumps(request) + "\n").encode())
        self.process.stdin.flush()
        answer = self._answer()
        if "error" in answer:
            raise RuntimeError(f"three.js could not render {glb}: {answer['error']}\n"
                               + "\n".join(answer["messages"]))
        pixels = np.frombuffer(base64.b64decode(answer["pixels"]), np.uint8)
        return pixels.reshape(height, width, 4)

    def _answer(self) -> dict[str, Any]:
        """The next JSON line the viewer writes, or RuntimeError with its stderr."""
        stdout = self.process.stdout
        assert stdout is not None
        while b"\n" not in self._pending:
            ready, _, _ = select.select([stdout], [], [], _TIMEOUT)
            chunk = os.read(stdout.fileno(), 1 << 20) if ready else b""
            if not chunk:
                self._stop()
                self._stderr.seek(0)
                stderr = self._stderr.read().decode(errors="replace")
                raise RuntimeError(f"the viewer stopped or hung (exit {self.process.returncode})"
                                   f":\n{stderr}")
            self._pending += chunk
        line, self._pending = self._pending.split(b"\n", 1)
        answer: dict[str, Any] = json.loads(line)
        return answer

    def close(self) -> None:
        self._stop()
        self._stderr.close()

    def _stop(self) -> None:
        if self.process.poll() is None:
            assert self.process.stdin is not None
            self.process.stdin.close()  # render.mjs closes Chromium at the end of its input
            try:
                self.process.wait(timeout=30)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()

    def __enter__(self) -> Viewer:
        return self

    def __exit__(self, *_: object) -> None:
        self.close()
