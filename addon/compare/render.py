"""Render settings for a comparison and one render written to a 32-bit EXR.

Every setting goes through a :class:`~.restore.Restorer`, so the user's render set-up comes
back exactly. What is fixed for every render, and why:

- film transparent: the background is not part of either lighting model, and alpha tells
  which pixels an object covers;
- no border, compositor, sequencer, stereo or motion blur: the file must hold the plain
  Combined pass of one camera view at one instant;
- one view layer (the active one), so the Render Result holds what was asked for;
- Cycles: no denoising, no adaptive sampling, no time limit and no sample clamping (the
  reference must converge to the unbiased image), and a Gaussian pixel filter of
  ``filter_width`` (default 0.01 px: every sample lands within 0.005 px of the pixel centre,
  so the GL look is exact at one sample and every Cycles error is noise, none
  anti-aliasing). Not Box: Cycles' box filter is one pixel wide whatever its width says
  (measured: edges stay anti-aliased).
"""

from __future__ import annotations

import time
from pathlib import Path

import bpy

from .restore import Restorer

EEVEE = "BLENDER_EEVEE" if bpy.app.version >= (5, 0, 0) else "BLENDER_EEVEE_NEXT"
ENGINE_IDS = {"CYCLES": "CYCLES", "EEVEE": EEVEE}


class EngineUnavailable(RuntimeError):
    """The render engine cannot render here (e.g. EEVEE without a GPU context)."""


class RenderFailed(RuntimeError):
    """A render or writing its file failed; the message says which and why."""


def set_up(scene: bpy.types.Scene, restorer: Restorer, width: int, height: int,
           filter_width: float) -> None:
    render = scene.render
    for name, value in (("resolution_x", width), ("resolution_y", height),
                        ("resolution_percentage", 100), ("film_transparent", True),
                        ("use_border", False), ("use_compositing", False),
                        ("use_sequencer", False), ("use_multiview", False),
                        ("use_motion_blur", False), ("use_single_layer", True),
                        ("filter_size", max(filter_width, 0.0))):
        restorer.set(render, name, value)
    cycles = scene.cycles
    for name, setting in (("use_denoising", False), ("use_adaptive_sampling", False),
                          ("time_limit", 0.0), ("sample_clamp_direct", 0.0),
                          ("sample_clamp_indirect", 0.0), ("pixel_filter_type", "GAUSSIAN"),
                          ("filter_width", max(filter_width, 0.01))):
        restorer.set(cycles, name, setting)
    _exr_output(render.image_settings, restorer)


def _exr_output(settings, restorer: Restorer) -> None:
    """Single-layer 32-bit RGBA EXR in scene-linear Rec.709. The old settings are restored
    format first (5.0: media type before format), the rest after, as Blender validates each
    value against the format; then the linear colour space, which 5.0 resets whenever the
    format changes. (Where it was never set, as in a fresh 5.0 file, it reads as '' and no
    API can unset it again: it keeps the format's default, the value Blender shows.)"""
    names = [p.identifier for p in settings.bl_rna.properties
             if not p.is_readonly and p.type in {"ENUM", "INT", "FLOAT", "BOOLEAN"}]
    first = [n for n in ("media_type", "file_format") if n in names]
    old = {n: getattr(settings, n) for n in names}
    linear = settings.linear_colorspace_settings
    old_linear = linear.name

    def undo() -> None:
        for name in first + [n for n in names if n not in first]:
            if getattr(settings, name) != old[name]:
                try:
                    setattr(settings, name, old[name])
                except (TypeError, ValueError):  # not valid for the format: Blender's own
                    pass
        if old_linear and linear.name != old_linear:
            linear.name = old_linear

    restorer.on_restore(undo)
    if "media_type" in names:
        settings.media_type = "IMAGE"
    settings.file_format = "OPEN_EXR"
    settings.color_mode = "RGBA"
    settings.color_depth = "32"
    settings.exr_codec = "ZIP"
    settings.color_management = "FOLLOW_SCENE"


def use_engine(scene: bpy.types.Scene, restorer: Restorer, engine: str, samples: int,
               max_bounces: int, seed: int) -> None:
    """Switch to ``engine`` ('CYCLES' | 'EEVEE') with this many samples (and, for Cycles,
    this bounce limit and seed)."""
    try:
        restorer.set(scene.render, "engine", ENGINE_IDS[engine])
    except TypeError:
        raise EngineUnavailable(f"{engine.title()} is not available in this Blender "
                                f"(no render engine {ENGINE_IDS[engine]!r})") from None
    if engine == "CYCLES":
        restorer.set(scene.cycles, "samples", samples)
        restorer.set(scene.cycles, "max_bounces", max_bounces)
        restorer.set(scene.cycles, "seed", seed)
    else:
        restorer.set(scene.eevee, "taa_render_samples", samples)


def render_to_exr(scene: bpy.types.Scene, view_layer: bpy.types.ViewLayer, path: Path,
                  engine: str) -> float:
    """Render the scene's camera view and write it to ``path``; the wall time of the render
    (not the writing) in seconds."""
    start = time.perf_counter()
    try:
        result = bpy.ops.render.render(scene=scene.name, layer=view_layer.name)
    except RuntimeError as error:
        raise _failure(engine, str(error)) from None
    seconds = time.perf_counter() - start
    if result != {"FINISHED"}:
        raise _failure(engine, f"bpy.ops.render.render() returned {sorted(result)}")
    image = bpy.data.images.get("Render Result")
    if image is None:
        raise _failure(engine, "the render produced no Render Result")
    try:
        image.save_render(str(path), scene=scene)
    except RuntimeError as error:
        raise RenderFailed(f"cannot write {path}: {error}") from None
    if not path.is_file():
        raise RenderFailed(f"Blender reported writing {path}, but there is no such file")
    return seconds


def _failure(engine: str, detail: str) -> RuntimeError:
    if engine == "EEVEE":
        return EngineUnavailable(f"EEVEE cannot render here (it needs a GPU/OpenGL context): "
                                 f"{detail}")
    return RenderFailed(f"{engine.title()} render failed: {detail}")
