"""Per-vertex shading speed: the numpy evaluator's throughput (vertex·lights per second, on
one core) and the Geometry Nodes (GOURAUD) evaluation time of a 1M-vertex mesh with 8
lights. Prints a table, writes it as JSON and as two sections of docs/numbers.md.

    ./dev.sh bench-vertex            (or: python tools/benchmark_vertex.py --out out/vertex.json)
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from tools import numbers_doc  # noqa: E402
from tools.load import node_groups  # noqa: E402

node_groups()
from node_groups.equation import model, numpy_shading  # noqa: E402

KINDS = ["POINT", "POINT", "POINT", "SPOT", "SPOT", "SPOT", "SUN", "SUN"]


def _lights(rng: np.random.Generator, count: int) -> list[numpy_shading.Light]:
    lights = []
    for i in range(count):
        kind = KINDS[i % len(KINDS)]
        features = model.LightFeatures(
            kind, attenuation=None if kind == "SUN" else (True, True, True),
            cone=kind == "SPOT", spot_exponent=kind == "SPOT")
        values = {"position": rng.normal(size=3) * 3, "axis": np.array([0.0, 0.0, 1.0]),
                  "diffuse": (1.0, 0.9, 0.8), "specular": (1.0, 1.0, 1.0),
                  "constant_attenuation": 1.0, "linear_attenuation": 0.1,
                  "quadratic_attenuation": 0.01, "cos_cutoff": 0.8, "spot_exponent": 4.0}
        lights.append(numpy_shading.Light(features, values))
    return lights


def _median_spread(times: list[float]) -> dict:
    return {"median_s": statistics.median(times), "min_s": min(times), "max_s": max(times),
            "runs": len(times)}


def bench_numpy(vertices: int, lights: int, repeats: int) -> dict:
    """On one core: the process is pinned to its first allowed CPU while this runs."""
    allowed = os.sched_getaffinity(0)
    os.sched_setaffinity(0, {min(allowed)})
    try:
        return _bench_numpy(vertices, lights, repeats)
    finally:
        os.sched_setaffinity(0, allowed)


def _bench_numpy(vertices: int, lights: int, repeats: int) -> dict:
    rng = np.random.default_rng(0)
    positions = rng.normal(size=(vertices, 3)).astype(np.float32)
    normals = positions / np.linalg.norm(positions, axis=1, keepdims=True)
    material = model.MaterialFeatures(specular=True, shininess=True)
    values = {"ambient": (0.2,) * 3, "diffuse": (0.8, 0.2, 0.2), "specular": (1.0,) * 3,
              "shininess": 32.0}
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        numpy_shading.shade(positions, normals, _lights(rng, lights), material, values,
                            model.SceneFeatures())
        times.append(time.perf_counter() - start)
    result = _median_spread(times)
    result.update(vertices=vertices, lights=lights,
                  vertex_lights_per_s=vertices * lights / result["median_s"])
    return result


def gouraud_grid(subdivisions: int, lights: int, smooth: bool = False,
                 spot_exponent: float = 0.0):
    """An empty file's scene with a 4×4 grid of ``subdivisions``² quads (Blinn specular,
    shininess 32), a camera above it and ``lights`` lights of the 3 point / 3 spot / 2 sun
    mix at random places (seed 0), under the GL look in Gouraud shading: (scene, grid,
    lights)."""
    import bpy

    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=subdivisions, y_subdivisions=subdivisions,
                                    size=4)
    grid = bpy.context.active_object
    if smooth:
        bpy.ops.object.shade_smooth()
    material = bpy.data.materials.new("Grid")
    if bpy.app.version < (5, 0, 0):
        material.use_nodes = True
    material.gl_lighting.specular = (1.0, 1.0, 1.0)
    material.gl_lighting.shininess = 32.0
    grid.data.materials.append(material)
    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    scene.collection.objects.link(camera)
    scene.camera, camera.location = camera, (0.0, 0.0, 8.0)
    rng = np.random.default_rng(0)
    light_objects = []
    for i in range(lights):
        kind = KINDS[i % len(KINDS)]
        obj = bpy.data.objects.new(f"L{i}", bpy.data.lights.new(f"L{i}", kind))
        scene.collection.objects.link(obj)
        obj.location = (*rng.uniform(-2, 2, 2), 1.5)
        obj.data.gl_lighting.quadratic_attenuation = 0.05
        if kind == "SPOT":
            obj.data.gl_lighting.spot_exponent = spot_exponent
        light_objects.append(obj)
    scene.gl_lighting.shading = "GOURAUD"
    bpy.ops.gl_lighting.apply()
    return scene, grid, light_objects


def bench_geometry_nodes(vertices: int, lights: int, repeats: int) -> dict:
    """GOURAUD through the add-on's Geometry Nodes modifier on a grid of ``vertices``."""
    import tempfile

    os.environ.setdefault("BLENDER_USER_RESOURCES", tempfile.mkdtemp())
    import bpy

    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
    from sample_scenes.addon_loader import ensure_addon

    ensure_addon()
    side = int(round(vertices ** 0.5))
    scene, grid, light_objects = gouraud_grid(side - 1, lights)
    times = []
    for r in range(repeats):
        light_objects[0].location.x += 0.01 * (r + 1)  # a light moved: the modifier re-runs
        start = time.perf_counter()
        depsgraph = bpy.context.evaluated_depsgraph_get()
        depsgraph.update()
        grid.evaluated_get(depsgraph).data.attributes["gl_lighting_color"]
        times.append(time.perf_counter() - start)
    result = _median_spread(times)
    count = len(grid.data.vertices)
    result.update(vertices=count, corners=len(grid.data.loops), lights=lights,
                  bpy=bpy.app.version_string,
                  vertex_lights_per_s=count * lights / result["median_s"])
    return result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--vertices", type=int, default=1_000_000)
    parser.add_argument("--lights", type=int, default=8)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--skip-geometry-nodes", action="store_true")
    parser.add_argument("--out", type=Path, default=Path("out/benchmark_vertex.json"))
    numbers_doc.add_arguments(parser)
    args = parser.parse_args()
    numbers = numbers_doc.target(args)
    header = {"machine": platform.machine(), "cores": os.cpu_count(),
              "python": platform.python_version(), "numpy": np.__version__}
    print(f"# {header}")
    window = numbers_doc.Window()
    results = {"header": header,
               "numpy": bench_numpy(args.vertices, args.lights, args.repeats)}
    window.close()
    n = results["numpy"]
    with numbers_doc.captured() as printed:
        print(f"numpy {np.__version__} (1 core) {n['vertices']:>7} vertices × {n['lights']} "
              f"lights: median {n['median_s']:.3f} s (min {n['min_s']:.3f}, max "
              f"{n['max_s']:.3f}) → {n['vertex_lights_per_s'] / 1e6:.1f} M vertex·lights/s")
    numbers_doc.write(numbers, numbers_doc.Section(
        "bench-vertex-numpy", "Numpy per-vertex evaluator", window, bpy=None,
        body=printed.getvalue()))
    if not args.skip_geometry_nodes:
        window = numbers_doc.Window()
        g = results["geometry_nodes"] = bench_geometry_nodes(args.vertices, args.lights,
                                                             args.repeats)
        window.close()
        with numbers_doc.captured() as printed:
            print(f"geometry nodes {g['vertices']:>7} vertices × {g['lights']} lights "
                  f"(Gouraud): median {g['median_s']:.3f} s (min {g['min_s']:.3f}, max "
                  f"{g['max_s']:.3f}) → {g['vertex_lights_per_s'] / 1e6:.1f} M "
                  "vertex·lights/s")
        numbers_doc.write(numbers, numbers_doc.Section(
            "bench-vertex-geometry-nodes", "Geometry Nodes per-vertex evaluation", window,
            bpy=g["bpy"], body=printed.getvalue(), after=("bench-vertex-numpy",)))
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(results, indent=2))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
