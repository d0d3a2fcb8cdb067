"""Bake speed on one core: colour attributes of a 1M-corner grid and a 1024² image of a
UV-mapped grid, each under 8 lights (3 point, 3 spot, 2 sun; Blinn specular and attenuation),
timing ``bake.bake`` itself (reading the evaluated mesh, the numpy evaluator, rasterising,
padding and writing). Prints the numbers and writes them as JSON and as its section of
docs/numbers.md.

    ./dev.sh bench-bake            (or: python tools/benchmark_bake.py --out out/bake.json)
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from tools import numbers_doc  # noqa: E402
from tools.benchmark_vertex import gouraud_grid  # noqa: E402


def _time(run, repeats: int) -> dict:
    import bpy

    run()  # warm-up: plans the graphs
    times = []
    for _ in range(repeats):
        # The bake reads an evaluated scene: the live look's modifier re-evaluating after
        # the previous run wrote the mesh is not the bake's time.
        bpy.context.evaluated_depsgraph_get()
        start = time.perf_counter()
        run()
        times.append(time.perf_counter() - start)
    return {"median_s": statistics.median(times), "min_s": min(times), "max_s": max(times),
            "runs": repeats}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--corners", type=int, default=1_000_000)
    parser.add_argument("--image-size", type=int, default=1024)
    parser.add_argument("--lights", type=int, default=8)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--out", type=Path, default=Path("out/benchmark_bake.json"))
    numbers_doc.add_arguments(parser)
    args = parser.parse_args()
    window = numbers_doc.Window()
    os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})  # one core
    from sample_scenes.addon_loader import ensure_addon

    gl = ensure_addon()
    import bpy

    bake = gl.addon.bake
    side = round((args.corners / 4) ** 0.5)  # a side×side grid has 4·side² corners
    scene, grid, _ = gouraud_grid(side, args.lights, smooth=True, spot_exponent=4.0)
    corners = len(grid.data.loops)
    results = {"bpy": bpy.app.version_string, "lights": args.lights}
    results["color_attribute"] = _time(lambda: bake.bake(scene), args.repeats) | {
        "corners": corners}
    scene, grid, _ = gouraud_grid(64, args.lights, smooth=True, spot_exponent=4.0)
    size = args.image_size
    results["image"] = _time(lambda: bake.bake(scene, target="IMAGE", image_size=size),
                             args.repeats) | {"texels": size * size}
    window.close()
    c, i = results["color_attribute"], results["image"]
    with numbers_doc.captured() as printed:
        print(f"bpy {results['bpy']}, 1 core, {args.lights} lights")
        print(f"colour attribute  {corners:>9} corners: median {c['median_s']:.3f} s "
              f"(min {c['min_s']:.3f}, max {c['max_s']:.3f}) → "
              f"{corners * args.lights / c['median_s'] / 1e6:.1f} M corner·lights/s")
        print(f"image             {size}×{size} texels: median {i['median_s']:.3f} s "
              f"(min {i['min_s']:.3f}, max {i['max_s']:.3f})")
    numbers_doc.write(numbers_doc.target(args), numbers_doc.Section(
        "bench-bake", "Bake", window, bpy=results["bpy"], body=printed.getvalue()))
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(results, indent=2))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
