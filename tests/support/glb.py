"""Exporting with Blender's own glTF exporter in a fresh process; reading .glb files back
(the JSON chunk, accessors as numpy arrays per glTF 2.0 §5.1 "Accessors", normalized
integers included, embedded images); the Khronos glTF Validator run through node
(tools/gltf_validator, installed by ./dev.sh test)."""

from __future__ import annotations

import json
import os
import shutil
import struct
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from paths import REPO_ROOT

VALIDATOR = REPO_ROOT / "tools" / "gltf_validator"
_COMPONENTS = {5120: np.int8, 5121: np.uint8, 5122: np.int16, 5123: np.uint16, 5125: np.uint32,
               5126: np.float32}
_WIDTH = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}


@dataclass
class Glb:
    gltf: dict
    binary: bytes

    @classmethod
    def read(cls, path: Path) -> Glb:
        data = path.read_bytes()
        magic, version, _length = struct.unpack_from("<4sII", data, 0)
        assert magic == b"glTF" and version == 2, f"{path} is not a glTF 2.0 binary"
        json_length, json_type = struct.unpack_from("<I4s", data, 12)
        assert json_type == b"JSON"
        gltf = json.loads(data[20:20 + json_length])
        offset = 20 + json_length
        binary = b""
        if offset < len(data):
            bin_length, bin_type = struct.unpack_from("<I4s", data, offset)
            assert bin_type == b"BIN\0"
            binary = data[offset + 8:offset + 8 + bin_length]
        return cls(gltf, binary)

    def _view(self, index: int) -> bytes:
        view = self.gltf["bufferViews"][index]
        start = view.get("byteOffset", 0)
        return self.binary[start:start + view["byteLength"]]

    def accessor(self, index: int) -> np.ndarray:
        """Values (count, width) as float64; normalized integers divided by their maximum."""
        accessor = self.gltf["accessors"][index]
        dtype = np.dtype(_COMPONENTS[accessor["componentType"]])
        width = _WIDTH[accessor["type"]]
        view = self.gltf["bufferViews"][accessor["bufferView"]]
        stride = view.get("byteStride", dtype.itemsize * width)
        raw = self._view(accessor["bufferView"])
        start = accessor.get("byteOffset", 0)
        values = np.ndarray((accessor["count"], width), dtype, buffer=raw, offset=start,
                            strides=(stride, dtype.itemsize)).astype(np.float64)
        if accessor.get("normalized"):
            values /= np.iinfo(dtype).max
        return values

    def image_bytes(self, index: int) -> bytes:
        return self._view(self.gltf["images"][index]["bufferView"])


def validate(path: Path) -> dict:
    """The Khronos validator's JSON report on the file."""
    node = shutil.which("node")
    assert node is not None, "node is not installed (the glTF validator runs on node 20)"
    assert (VALIDATOR / "node_modules" / "gltf-validator").is_dir(), (
        "the glTF validator is not installed: ./dev.sh test installs it "
        f"(npm ci --prefix {VALIDATOR})")
    done = subprocess.run([node, str(VALIDATOR / "validate.mjs"), str(path)],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode in (0, 1), done.stderr
    return json.loads(done.stdout)


# bpy 4.2.23 crashes in its own exit after any glTF export (segfault at interpreter shutdown,
# measured with a cube and default options), so the export runs in a process of its own that
# leaves with os._exit once the file is written.
_EXPORT = """
import os, sys, bpy
bpy.ops.wm.open_mainfile(filepath=sys.argv[1])
result = bpy.ops.export_scene.gltf(filepath=sys.argv[2])
sys.stdout.flush()
os._exit(0 if result == {'FINISHED'} else 1)
"""


def export(path: Path) -> Glb:
    """The current file exported to ``path`` with the exporter's default options."""
    import bpy

    with tempfile.TemporaryDirectory(prefix="gl-gltf-") as folder:
        blend = Path(folder) / "scene.blend"
        bpy.ops.wm.save_as_mainfile(filepath=str(blend), copy=True)
        env = os.environ | {"BLENDER_USER_RESOURCES": folder}
        done = subprocess.run([sys.executable, "-c", _EXPORT, str(blend), str(path)],
                              capture_output=True, text=True, timeout=300, env=env)
    assert done.returncode == 0 and path.is_file(), done.stdout + done.stderr
    return Glb.read(path)
