"""Open a .blend (or build a sample scene), apply the GL look, bake it and export a glTF/GLB:
the headless pipeline from a Blender file to a game engine.

    python -m sample_scenes.bake_main (--blend FILE | --scene NAME) --gltf OUT.glb
                                      [--target {COLOR_ATTRIBUTE,IMAGE}] [--image-size N]
                                      [--color-space {AS_IS,DISPLAY}] [--shading MODE]
                                      [--save OUT.blend] [--list]

The export is Blender's own glTF exporter with its default options (``.glb`` binary,
``.gltf`` with separate files). Prints a progress line per step and per baked object.
Exits with 0 on success, 2 on a bad command line, 1 if a step fails (the message names the
objects the bake refused), 130 when interrupted (nothing is exported).
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from . import SCENES, cli
from .cli import Failure, progress

PROG = "bake_main"
TARGETS = ("COLOR_ATTRIBUTE", "IMAGE")
SHADINGS = ("FLAT", "GOURAUD", "PHONG")


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        prog="python -m sample_scenes.bake_main",
        description="Apply the GL look to a .blend or a sample scene, bake it and export glTF.")
    source = parser.add_mutually_exclusive_group()
    source.add_argument("--blend", type=Path, metavar="FILE", help="the .blend file to bake")
    source.add_argument("--scene", metavar="NAME", help="a sample scene (see --list)")
    parser.add_argument("--gltf", type=Path, metavar="OUT",
                        help="the glTF file to write (.glb or .gltf)")
    parser.add_argument("--target", choices=TARGETS, default="COLOR_ATTRIBUTE")
    parser.add_argument("--image-size", type=int, default=1024, metavar="N",
                        help="texels per side for --target IMAGE (default: %(default)s)")
    parser.add_argument("--color-space", choices=("AS_IS", "DISPLAY"), default="AS_IS")
    parser.add_argument("--shading", choices=SHADINGS, default=None,
                        help="scene.gl_lighting.shading before applying (default: the file's)")
    parser.add_argument("--save", type=Path, metavar="OUT.blend",
                        help="also save the baked file")
    parser.add_argument("--list", action="store_true", help="list the sample scenes and exit")
    args = parser.parse_args(argv)
    if args.list:
        return args
    if args.blend is None and args.scene is None:
        parser.error("give --blend FILE or --scene NAME")
    if args.scene is not None and args.scene not in SCENES:
        parser.error(f"unknown scene {args.scene!r}; choose one of: {', '.join(SCENES)}")
    if args.blend is not None and not args.blend.is_file():
        parser.error(f"--blend {args.blend}: no such file")
    if args.gltf is None or args.gltf.suffix.lower() not in (".glb", ".gltf"):
        parser.error("--gltf must name a .glb or .gltf file")
    if not args.gltf.resolve().parent.is_dir():
        parser.error(f"--gltf {args.gltf}: the folder does not exist")
    return args


def _open(args: argparse.Namespace):
    import bpy

    if args.blend is not None:
        progress(f"opening {args.blend}")
        bpy.ops.wm.open_mainfile(filepath=str(args.blend.resolve()))
        scene = bpy.context.scene
        if args.shading is not None:
            scene.gl_lighting.shading = args.shading
        progress("applying the GL look")
        try:
            result = bpy.ops.gl_lighting.apply()
        except RuntimeError as exc:
            raise Failure(f"applying the GL look failed: {exc}") from None
        if result != {"FINISHED"}:
            raise Failure("applying the GL look failed")
        return scene
    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    if args.shading is not None:
        scene.gl_lighting.shading = args.shading
    progress(f"building scene '{args.scene}' (it applies the GL look)")
    SCENES[args.scene](scene)
    return scene


def run(args: argparse.Namespace) -> int:
    from .addon_loader import AddonLoadError, ensure_addon

    progress("loading the GL Lighting extension")
    try:
        gl = ensure_addon()
    except AddonLoadError as exc:
        raise Failure(f"cannot load the add-on: {exc}") from None
    import bpy

    scene = _open(args)
    bake = gl.addon.bake
    progress(f"baking ({args.target.lower()}, {scene.gl_lighting.shading.lower()} shading)")

    def each_object(done: int, total: int, name: str) -> None:
        if name:
            progress(f"  [{done + 1}/{total}] {name}")

    try:
        report = bake.bake(scene, target=args.target, color_space=args.color_space,
                           image_size=args.image_size, progress=each_object)
    except bake.BakeError as exc:
        raise Failure(str(exc)) from None
    for message in report.skipped:
        progress(f"skipped: {message}")
    for message in report.warnings:
        progress(f"warning: {message}")
    progress(report.summary(args.target))
    if args.save is not None:
        bpy.ops.wm.save_as_mainfile(filepath=str(args.save.resolve()), copy=True)
        progress(f"saved {args.save}")
    out = args.gltf.resolve()
    progress(f"exporting {out}")
    if bpy.ops.export_scene.gltf(filepath=str(out)) != {"FINISHED"} or not out.is_file():
        raise Failure(f"the glTF export to {out} failed")
    progress("done")
    return 0


def main(argv: list[str] | None = None) -> int:
    return cli.main(PROG, parse_args, run, argv)


if __name__ == "__main__":
    code = main()
    sys.stdout.flush()
    sys.stderr.flush()
    # bpy 4.2.23 crashes in its own exit after a glTF export (measured): leave at once.
    os._exit(code)
