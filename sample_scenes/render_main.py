"""Build a sample scene headless and render it with Cycles: the "main job" of GL Lighting.

    python -m sample_scenes.render_main [--scene NAME] [--out DIR] [--resolution W H] [--list]
                                        [--samples N] [--view-transform {Standard,Raw}]
                                        [--shading {FLAT,GOURAUD,PHONG}]

Loads the extension (``addon_loader.ensure_addon``: built from this checkout, installed into a
temporary Blender user folder), empties the file, builds the scene, renders it on the CPU
with one sample, no bounces and no denoising (the GL look is pure emission, so one sample
shows the model exactly, apart from edge anti-aliasing), and writes

    <out>/<scene>.exr   32-bit float, scene-linear: the GL colours themselves
    <out>/<scene>.png   8-bit, the GL values as bytes (the 'Raw' view transform)

then prints the file paths, the render time and each material's node count.

'Raw' writes the GL values themselves as bytes (round(255·c)), which is what a
fixed-function framebuffer held (the pictures in ``docs/`` are rendered that way);
``--view-transform Standard`` encodes them for an sRGB display instead, which makes them look
lighter than on a GL 1.x screen.  ``--shading`` sets ``scene.gl_lighting.shading`` before the scene
applies the GL look (``low_poly`` is made for comparing the three).  Exits with 0 on
success, 2 on a bad command line (unknown scene, unwritable --out, ...), 1 if building or
rendering fails.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

from . import DEFAULT, SCENES, cli
from .cli import Failure, progress

DEFAULT_OUT = Path("out")
DEFAULT_RESOLUTION = (960, 540)
VIEW_TRANSFORMS = ("Standard", "Raw")
SHADINGS = ("FLAT", "GOURAUD", "PHONG")
PROG = "render_main"


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        prog="python -m sample_scenes.render_main",
        description="Build a GL Lighting sample scene headless and render it with Cycles "
                    "(EXR + PNG).")
    parser.add_argument("--scene", default=DEFAULT, metavar="NAME",
                        help=f"scene to render (default: {DEFAULT}; see --list)")
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT, metavar="DIR",
                        help=f"output folder, created if missing (default: {DEFAULT_OUT}/)")
    parser.add_argument("--resolution", type=int, nargs=2, default=DEFAULT_RESOLUTION,
                        metavar=("W", "H"),
                        help="image size in pixels (default: %(default)s)")
    parser.add_argument("--samples", type=int, default=1, metavar="N",
                        help="Cycles samples per pixel (default: 1; more only smooth the "
                             "edges, the GL look itself is noise-free)")
    parser.add_argument("--view-transform", choices=VIEW_TRANSFORMS, default="Raw",
                        help="view transform of the PNG: Raw (the GL values as bytes, like a "
                             "GL 1.x framebuffer; default) or Standard (sRGB display); the EXR "
                             "is always linear")
    parser.add_argument("--shading", choices=SHADINGS, default=None,
                        help="scene.gl_lighting.shading for the render (default: the scene's "
                             "own); the files get a -<shading> suffix")
    parser.add_argument("--list", action="store_true", help="list the scenes and exit")
    args = parser.parse_args(argv)
    if args.list:
        return args
    if args.scene not in SCENES:
        parser.error(f"unknown scene {args.scene!r}; choose one of: {', '.join(SCENES)}")
    width, height = args.resolution
    if not (1 <= width <= 16384 and 1 <= height <= 16384):
        parser.error(f"--resolution must be between 1 and 16384 pixels, got {width} {height}")
    if args.samples < 1:
        parser.error(f"--samples must be at least 1, got {args.samples}")
    try:
        check_writable(args.out)
    except Failure as exc:
        parser.error(str(exc))
    return args


def check_writable(out: Path) -> None:
    """Create ``out`` if needed and prove a file can be written there."""
    if out.exists() and not out.is_dir():
        raise Failure(f"--out {out}: exists and is not a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise Failure(f"--out {out}: cannot create the folder: {exc.strerror or exc}") from None
    if not out.is_dir():
        raise Failure(f"--out {out}: not a folder")
    try:
        with tempfile.NamedTemporaryFile(dir=out, prefix=".write-test-"):
            pass
    except OSError as exc:
        raise Failure(f"--out {out}: not writable: {exc.strerror or exc}") from None


# --- Blender ------------------------------------------------------------------------------

def set_up_render(scene, width: int, height: int, samples: int, view_transform: str) -> None:
    render = scene.render
    render.engine = "CYCLES"
    render.resolution_x, render.resolution_y = width, height
    render.resolution_percentage = 100
    render.film_transparent = False
    render.dither_intensity = 0.0  # 8-bit output: plain rounding, no noise added
    cycles = scene.cycles
    cycles.device = "CPU"
    cycles.samples = samples
    cycles.use_adaptive_sampling = False
    cycles.use_denoising = False
    cycles.max_bounces = 0
    cycles.caustics_reflective = cycles.caustics_refractive = False
    view = scene.view_settings
    scene.display_settings.display_device = "sRGB"
    view.view_transform = view_transform
    view.look = "None"
    view.exposure, view.gamma = 0.0, 1.0
    view.use_curve_mapping = False


def _image_format(scene, file_format: str, depth: str, mode: str) -> None:
    settings = scene.render.image_settings
    if hasattr(settings, "media_type"):  # Blender 5.0: the media type comes first
        settings.media_type = "IMAGE"
    settings.file_format = file_format
    settings.color_mode = mode
    settings.color_depth = depth
    if file_format == "OPEN_EXR":
        settings.exr_codec = "ZIP"
    else:
        settings.compression = 90


def _install_progress_handlers():
    """Print Cycles' status (stage changes, throttled; samples) while it renders; return a
    function that removes the handler."""
    import bpy

    state = {"last": 0.0, "stage": ""}

    def stats(text, *_args):
        parts = [p.strip() for p in str(text).split("|")]
        parts = [p for p in parts if p and not p.startswith(("Mem:", "Fra:", "Time:"))]
        if not parts:
            return
        stage = parts[0]
        if stage == "Synchronizing object":
            stage, parts = "Synchronizing objects", ["Synchronizing objects"]
        now = time.perf_counter()
        final = stage.startswith(("Sample", "Finished"))
        if stage != state["stage"] and (final or now - state["last"] > 0.3):
            state["last"], state["stage"] = now, stage
            progress(f"  cycles: {' | '.join(parts)}")

    handlers = bpy.app.handlers.render_stats
    handlers.append(stats)
    return lambda: handlers.remove(stats) if stats in handlers else None


def render_to_files(scene, exr: Path, png: Path) -> float:
    """Render once; write the Render Result as EXR (linear) and PNG (view transform)."""
    import bpy

    remove = _install_progress_handlers()
    start = time.perf_counter()
    try:
        result = bpy.ops.render.render(scene=scene.name)
    finally:
        remove()
    seconds = time.perf_counter() - start
    if result != {"FINISHED"}:
        raise Failure(f"rendering failed: bpy.ops.render.render() returned {result}")
    image = bpy.data.images.get("Render Result")
    if image is None:
        raise Failure("rendering produced no Render Result")
    progress(f"rendered in {seconds:.1f}s; writing {exr.name} and {png.name}")
    for path, args in ((exr, ("OPEN_EXR", "32", "RGBA")), (png, ("PNG", "8", "RGB"))):
        _image_format(scene, *args)
        try:
            image.save_render(str(path), scene=scene)
        except RuntimeError as exc:
            raise Failure(f"cannot write {path}: {exc}") from None
        if not path.is_file():
            raise Failure(f"Blender reported writing {path}, but there is no such file")
    return seconds


def run(args: argparse.Namespace) -> int:
    from .addon_loader import AddonLoadError, ensure_addon

    progress("loading the GL Lighting extension (build + install into a temporary user "
             "folder)")
    try:
        gl = ensure_addon()
    except AddonLoadError as exc:
        raise Failure(f"cannot load the add-on: {exc}") from None
    import bpy

    progress(f"bpy {bpy.app.version_string}, add-on {gl.__name__}")
    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    width, height = args.resolution
    set_up_render(scene, width, height, args.samples, args.view_transform)

    progress(f"building scene '{args.scene}'")
    start = time.perf_counter()
    try:
        if args.shading is not None:  # set before the scene's apply, which uses it
            scene.gl_lighting.shading = args.shading
        SCENES[args.scene](scene)
        if args.shading is not None and scene.gl_lighting.shading != args.shading:
            raise Failure(f"scene '{args.scene}' overrode --shading {args.shading}")
    except Failure:
        raise
    except Exception as exc:
        raise Failure(f"building scene '{args.scene}' failed: {type(exc).__name__}: "
                      f"{exc}") from exc
    build_seconds = time.perf_counter() - start
    objects = sum(1 for o in scene.objects if o.type == "MESH")
    lights = sum(1 for o in scene.objects if o.type == "LIGHT")
    progress(f"built in {build_seconds:.1f}s: {objects} mesh object(s), {lights} light(s)")

    stem = args.scene + (f"-{args.shading.lower()}" if args.shading else "")
    out = args.out.resolve()
    exr, png = out / f"{stem}.exr", out / f"{stem}.png"
    threads = os.cpu_count()
    progress(f"rendering {width}×{height}, Cycles CPU ({threads} threads), "
             f"{args.samples} sample(s)")
    seconds = render_to_files(scene, exr, png)
    progress("done")

    print()
    print(f"scene     {args.scene}  (shading {scene.gl_lighting.shading.lower()}, "
          f"{'local' if scene.gl_lighting.local_viewer else 'non-local'} viewer, "
          f"{scene.gl_lighting.specular_model.lower()} specular)")
    print(f"exr       {exr}")
    print(f"png       {png}  (view transform {args.view_transform})")
    print(f"render    {seconds:.2f} s  (build {build_seconds:.2f} s, total "
          f"{cli.elapsed():.1f} s)")
    materials = sorted({slot.material for o in scene.objects for slot in o.material_slots
                        if slot.material is not None}, key=lambda m: m.name)
    print("nodes per material:")
    width_name = max((len(m.name) for m in materials), default=0)
    for material in materials:
        print(f"  {material.name:<{width_name}}  {material.gl_lighting.node_count}")
    return 0


def main(argv: list[str] | None = None) -> int:
    return cli.main(PROG, parse_args, run, argv)


if __name__ == "__main__":
    sys.exit(main())
