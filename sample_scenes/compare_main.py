"""Build a sample scene headless and compare its GL look with Cycles: the main job of
GL Lighting (``./dev.sh render``).

    python -m sample_scenes.compare_main [--scene NAME] [--out DIR] [--list]
        [--resolution W H | --size N] [--samples N ...] [--reference-samples N]
        [--shading {FLAT,GOURAUD,PHONG} ...] [--specular {BLINN,PHONG} ...]
        [--eevee] [--materials {DERIVED,OWN}] [--max-bounces N]
        [--view-transform {Raw,Standard}]

Loads the extension (``addon_loader.ensure_addon``), empties the file, builds the scene and
runs ``bpy.ops.gl_lighting.compare``: a converged Cycles reference, the Cycles sample ladder
and the GL look in each shading mode and specular model (EEVEE too with ``--eevee``), each
written as soon as it is rendered into ``<out>/`` (default ``out/<scene>/``):

    <name>.exr, <name>.png     every render: 32-bit linear, and an 8-bit preview
    <name>-diff.png            |render − reference| as a heat map with its colour bar
    sheet.png                  every render side by side
    report.json, report.html   times, errors, speed-ups, the mapping; a time/error plot

A progress bar runs on stderr (Blender's own render log is silenced); Ctrl-C stops after the
current render, keeps what is finished and exits with 130. Exits with 0 on success, 2 on a
bad command line, 1 if building the scene or the comparison fails.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import sys
from pathlib import Path

from . import DEFAULT, SCENES, cli
from .cli import Failure, progress

DEFAULT_OUT = Path("out")
SCENE_RESOLUTION = (960, 540)  # the scenes are framed for 16:9
PROG = "compare_main"
def say(message: str) -> None:
    progress(message, sys.stderr)


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        prog="python -m sample_scenes.compare_main",
        description="Build a GL Lighting sample scene headless and compare its GL look with "
                    "Cycles' physically based render (EXRs, PNGs, heat maps, report).")
    parser.add_argument("--scene", default=DEFAULT, metavar="NAME",
                        help=f"scene to compare (default: {DEFAULT}; see --list)")
    parser.add_argument("--out", type=Path, default=None, metavar="DIR",
                        help=f"output folder, created if missing (default: {DEFAULT_OUT}/"
                             "<scene>/)")
    size = parser.add_mutually_exclusive_group()
    size.add_argument("--resolution", type=int, nargs=2, metavar=("W", "H"),
                      help="render size in pixels")
    size.add_argument("--size", type=int, default=None, metavar="N",
                      help="longer side in pixels, 16:9 (default: 320)")
    parser.add_argument("--samples", type=int, nargs="+", metavar="N",
                        help="Cycles sample ladder (default: 1 4 16 64 256)")
    parser.add_argument("--reference-samples", type=int, default=1024, metavar="N",
                        help="samples of the converged reference (default: 1024)")
    parser.add_argument("--shading", nargs="+", choices=("FLAT", "GOURAUD", "PHONG"),
                        help="GL shading modes (default: all three)")
    parser.add_argument("--specular", nargs="+", choices=("BLINN", "PHONG"),
                        help="GL specular models (default: both)")
    parser.add_argument("--eevee", action="store_true",
                        help="also render with EEVEE (software OpenGL here: slow)")
    parser.add_argument("--materials", choices=("DERIVED", "OWN"), default="DERIVED",
                        help="physically based side from the GL values (default) or the "
                             "materials' own shaders")
    parser.add_argument("--max-bounces", type=int, default=-1, metavar="N",
                        help="Cycles bounces of the physically based renders (default: the "
                             "scene's own; 0: direct light only)")
    parser.add_argument("--view-transform", choices=("Raw", "Standard"), default="Raw",
                        help="PNG previews: the GL values as bytes (default) or sRGB")
    parser.add_argument("--list", action="store_true", help="list the scenes and exit")
    args = parser.parse_args(argv)
    if args.list:
        return args
    if args.scene not in SCENES:
        parser.error(f"unknown scene {args.scene!r}; choose one of: {', '.join(SCENES)}")
    if args.out is None:
        args.out = DEFAULT_OUT / args.scene
    if args.samples and min(args.samples) < 1 or args.reference_samples < 1:
        parser.error("sample counts must be at least 1")
    if args.resolution and not all(1 <= v <= 8192 for v in args.resolution):
        parser.error("--resolution must be between 1 and 8192 pixels")
    if args.size is not None and not 16 <= args.size <= 8192:
        parser.error("--size must be between 16 and 8192 pixels")
    return args


@contextlib.contextmanager
def quiet_stdout():
    """Send the process's stdout (Blender's per-tile render log, written from C) to
    /dev/null; our own output goes to stderr and, at the end, to the real stdout."""
    sys.stdout.flush()
    saved = os.dup(1)
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    try:
        yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)
        os.close(devnull)


def compare_kwargs(args: argparse.Namespace) -> dict:
    kwargs: dict = {"output_dir": str(args.out.resolve()),
                    "reference_samples": args.reference_samples,
                    "materials": args.materials, "max_bounces": args.max_bounces,
                    "view_transform": args.view_transform.upper(),
                    "engines": {"CYCLES", "EEVEE"} if args.eevee else {"CYCLES"}}
    if args.resolution:
        kwargs["resolution"] = tuple(args.resolution)
    if args.size:
        kwargs["size"] = args.size
    if args.samples:
        kwargs["samples"] = " ".join(map(str, args.samples))
    if args.shading:
        kwargs["shadings"] = set(args.shading)
    if args.specular:
        kwargs["specular_models"] = set(args.specular)
    return kwargs


def print_summary(report_path: Path) -> None:
    data = json.loads(report_path.read_text(encoding="utf-8"))
    print(f"scene     {data['scene']}  ({data['resolution'][0]}×{data['resolution'][1]}, "
          f"Blender {data['blender']}, {data['status']})")
    print(f"report    {report_path.with_name('report.html')}")
    print(f"{'render':<28} {'seconds':>8} {'RMSE':>10} {'PSNR':>7} {'max |Δ|':>9}")
    for r in data["renders"]:
        print(f"{r['name']:<28} {r['seconds']:8.2f} {r['rmse']:10.3e} {r['psnr']:7.1f} "
              f"{r['max_abs']:9.3e}")
    top = max((s["cycles_samples"] for s in data["speedups"]), default=None)
    for s in data["speedups"]:
        if s["cycles_samples"] == top:
            print(f"speed-up  {s['gl']} over Cycles at {top} spp: {s['speedup']:.1f}×")
    for warning in data["warnings"]:
        print(f"warning   {warning}")


def run(args: argparse.Namespace) -> int:
    from .addon_loader import AddonLoadError, ensure_addon

    say("loading the GL Lighting extension (build + install into a temporary user folder)")
    try:
        ensure_addon()
    except AddonLoadError as exc:
        raise Failure(f"cannot load the add-on: {exc}") from None
    import bpy

    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    scene.name = args.scene  # names the report
    scene.render.resolution_x, scene.render.resolution_y = SCENE_RESOLUTION
    scene.render.resolution_percentage = 100
    say(f"bpy {bpy.app.version_string}; building scene '{args.scene}'")
    try:
        SCENES[args.scene](scene)
    except Exception as exc:
        raise Failure(f"building scene '{args.scene}' failed: {type(exc).__name__}: "
                      f"{exc}") from exc
    say("comparing (Ctrl-C stops after the current render and keeps what is finished)")
    report = args.out.resolve() / "report.json"
    try:
        with quiet_stdout():
            result = bpy.ops.gl_lighting.compare(**compare_kwargs(args))
    except RuntimeError as exc:  # the operator's ERROR report: bad input or a failed render
        if report.is_file():
            print_summary(report)
        raise Failure(str(exc).strip()) from None
    if report.is_file():
        print_summary(report)
    status = json.loads(report.read_text(encoding="utf-8"))["status"] if report.is_file() \
        else None
    if status == "cancelled" or result == {"CANCELLED"}:
        print(f"{PROG}: interrupted; the finished renders are in {report.parent}",
              file=sys.stderr)
        return 130
    say("done")
    return 0


def main(argv: list[str] | None = None) -> int:
    return cli.main(PROG, parse_args, run, argv)


if __name__ == "__main__":
    sys.exit(main())
