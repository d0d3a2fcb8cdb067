"""Exact Cycles renders for pixel tests: one sample, no bounces, no denoising, Position and
Normal passes, 32-bit multilayer EXR read back with OpenEXR.

With one sample every covered pixel is one camera ray, and the Position and Normal passes
say exactly where it hit, so the float64 reference can be evaluated at that pixel. (The Box
filter set here is one pixel wide whatever its width says, so the ray falls anywhere in the
pixel; that does not matter, the passes record where.)
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import sys
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import bpy
import numpy as np
import OpenEXR


@dataclass
class Render:
    color: np.ndarray  # (H, W, 3)
    alpha: np.ndarray  # (H, W)
    position: np.ndarray  # (H, W, 3)
    normal: np.ndarray  # (H, W, 3)

    @property
    def covered(self) -> np.ndarray:
        return self.alpha > 0.999


def set_up_exact_cycles(scene: bpy.types.Scene, width: int = 64, height: int = 48) -> None:
    scene.render.engine = "CYCLES"
    cycles = scene.cycles
    cycles.device = "CPU"
    cycles.samples = 1
    cycles.use_adaptive_sampling = False
    cycles.use_denoising = False
    cycles.max_bounces = 0
    cycles.pixel_filter_type = "BOX"
    cycles.filter_width = 0.01
    scene.render.resolution_x, scene.render.resolution_y = width, height
    scene.render.resolution_percentage = 100
    scene.render.film_transparent = True
    if scene.world is None:
        scene.world = bpy.data.worlds.new("Black")
    scene.world.color = (0.0, 0.0, 0.0)
    if bpy.app.version < (5, 0, 0):
        scene.world.use_nodes = False
    else:
        background = scene.world.node_tree.nodes.get("Background")
        if background is not None:
            background.inputs["Strength"].default_value = 0.0
    layer = scene.view_layers[0]
    layer.use_pass_position = True
    layer.use_pass_normal = True
    settings = scene.render.image_settings
    if hasattr(settings, "media_type"):
        settings.media_type = "MULTI_LAYER_IMAGE"
    settings.file_format = "OPEN_EXR_MULTILAYER"
    settings.color_depth = "32"
    settings.exr_codec = "ZIP"


def read_exr(path: Path) -> dict[str, np.ndarray]:
    """Every channel of every part, by full channel name, flipped to top-row-first."""
    channels: dict[str, np.ndarray] = {}
    with OpenEXR.File(str(path), separate_channels=True) as exr:
        for part in exr.parts:
            for name, channel in part.channels.items():
                channels[name] = np.asarray(channel.pixels, dtype=np.float64)
    return channels


def _pass(channels: dict[str, np.ndarray], name: str, components: str) -> np.ndarray:
    found = []
    for c in components:
        keys = [k for k in channels if k.endswith(f"{name}.{c}")]
        if not keys:
            raise KeyError(f"no channel {name}.{c} in {sorted(channels)}")
        found.append(channels[keys[0]])
    return np.stack(found, axis=-1)


SVM_OVERFLOW = "out of SVM stack space"


@contextlib.contextmanager
def refusing_svm_overflow() -> Iterator[None]:
    """Fail if Cycles says a shader was too big for its SVM stack: it then renders that
    material wrong without any other sign. Cycles prints it from C (stdout on 5.0, stderr on
    4.2), so both file descriptors are read, and passed on."""
    libc = ctypes.CDLL(None)
    streams = (sys.stdout, sys.stderr)
    with tempfile.TemporaryFile() as log:
        for stream in streams:
            stream.flush()
        libc.fflush(None)
        saved = [os.dup(fd) for fd in (1, 2)]
        for fd in (1, 2):
            os.dup2(log.fileno(), fd)
        try:
            yield
        finally:
            libc.fflush(None)
            for fd, copy in zip((1, 2), saved, strict=True):
                os.dup2(copy, fd)
                os.close(copy)
        log.seek(0)
        text = log.read().decode(errors="replace")
    sys.stdout.write(text)
    overflows = [line for line in text.splitlines() if SVM_OVERFLOW in line]
    assert not overflows, f"Cycles could not compile a shader: {overflows}"


def render(scene: bpy.types.Scene, path: Path | None = None) -> Render:
    """Render the scene's camera view with Cycles and read the passes back."""
    path = path or Path(tempfile.mkdtemp()) / "render.exr"
    scene.render.filepath = str(path)
    with refusing_svm_overflow():
        bpy.ops.render.render(write_still=True, scene=scene.name)
    return read_render(path)


def render_animation_frame(scene: bpy.types.Scene, frame: int) -> Render:
    """Render ``frame`` as an animation render does (the frame set by the render job, where
    no editing handler runs, as on a farm), leaving the scene's frame and range as they
    were."""
    folder = Path(tempfile.mkdtemp())
    saved = scene.render.filepath, scene.frame_start, scene.frame_end, scene.frame_current
    scene.render.filepath = str(folder / "frame_")
    scene.frame_start = scene.frame_end = frame
    try:
        with refusing_svm_overflow():
            bpy.ops.render.render(animation=True, scene=scene.name)
    finally:
        scene.render.filepath, scene.frame_start, scene.frame_end = saved[:3]
        scene.frame_set(saved[3])
    return read_render(next(folder.glob("frame_*.exr")))


def read_render(path: Path) -> Render:
    """A multilayer EXR written with the settings of :func:`set_up_exact_cycles`."""
    channels = read_exr(path)
    combined = _pass(channels, "Combined", "RGBA")
    return Render(color=combined[..., :3], alpha=combined[..., 3],
                  position=_pass(channels, "Position", "XYZ"),
                  normal=_pass(channels, "Normal", "XYZ"))


EEVEE = "BLENDER_EEVEE" if bpy.app.version >= (5, 0, 0) else "BLENDER_EEVEE_NEXT"


@dataclass
class CentreRender:
    color: np.ndarray  # (H, W, 3)
    object_index: np.ndarray  # (H, W): each object's pass_index, 0 for the background


def _render_channels(scene: bpy.types.Scene, path: Path) -> dict[str, np.ndarray]:
    scene.view_settings.view_transform = "Raw"
    scene.render.filepath = str(path)
    with refusing_svm_overflow():
        bpy.ops.render.render(write_still=True, scene=scene.name)
    return read_exr(path)


def render_pixel_centres(scene: bpy.types.Scene, path: Path) -> CentreRender:
    """Cycles (set up by :func:`set_up_exact_cycles`) sampling each pixel's centre (a
    Gaussian filter of width 0.01), with the Object Index pass."""
    scene.render.engine = "CYCLES"
    scene.cycles.pixel_filter_type = "GAUSSIAN"
    scene.cycles.filter_width = 0.01
    scene.view_layers[0].use_pass_object_index = True
    channels = _render_channels(scene, path)
    index = [k for k in channels if k.endswith(("Object Index.X", "IndexOB.X"))]
    return CentreRender(_pass(channels, "Combined", "RGB"), channels[index[0]])


# EEVEE against Cycles or the reference, on interior pixels: one 8-bit display step at most,
# p99.9 half of it (EEVEE's half-float film steps by 2^-11 at 0.5–1; its normals, with High
# Quality Normals, agree with Cycles' to 3e-5, which a shininess exponent amplifies).
EEVEE_P999, EEVEE_MAX = 2e-3, 4e-3


def interior(index: np.ndarray) -> np.ndarray:
    """Pixels of an object (index > 0) whose 3×3 neighbourhood is that object alone."""
    h, w = index.shape
    centre = index[1:-1, 1:-1]
    same = centre > 0
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            same &= index[1 + dy:h - 1 + dy, 1 + dx:w - 1 + dx] == centre
    out = np.zeros_like(index, dtype=bool)
    out[1:-1, 1:-1] = same
    return out


def render_eevee(scene: bpy.types.Scene, path: Path) -> np.ndarray:
    """EEVEE at one sample (the pixel centre) with the smallest filter: (H, W, 3)."""
    scene.render.engine = EEVEE
    scene.eevee.taa_render_samples = 1
    scene.render.filter_size = 0.0
    return _pass(_render_channels(scene, path), "Combined", "RGB")

