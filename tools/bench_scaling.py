"""The ``scaling`` section of ``tools/benchmark.py``: apply, re-apply, light moves, Gouraud
and a Cycles render against the light count and the object count.

Each point is one scene of ``bench_scenes.many_objects`` (small spheres on a grid sharing
``materials`` materials, the 3 point / 3 spot / 2 sun light mix), measured in its own
Blender process (the parent runs one job per point):

- apply: the first ``gl_lighting.apply``; re-apply: the same again with nothing changed;
- spot move (culling): a spot turned 60° away, so that the materials it reached no longer
  see it, then the update that follows (the add-on's handler rebuilds what changed);
- light move: a point light nudged, and the update (drivers only);
- Gouraud: ``set_shading(mode='GOURAUD')`` from the applied Phong look; Gouraud light move:
  then a point light nudged, and the update (every object's Geometry Nodes modifier lights
  again);
- render: Cycles, 1 sample, 480×270, Phong (the look as applied), after one untimed render.
"""

from __future__ import annotations

import math
import tempfile
import time
from pathlib import Path
from typing import Any

Json = dict[str, Any]

# (objects, materials, lights): the light sweep at 100 objects, the object sweep at 50 lights.
LIGHT_SWEEP = [(100, 20, n) for n in (8, 32, 128)]
OBJECT_SWEEP = [(n, 100, 50) for n in (100, 1000, 2000)]


def _timed(call) -> float:
    start = time.perf_counter()
    call()
    return time.perf_counter() - start


def scaling(objects: int, materials: int, lights: int) -> Json:
    import bpy
    from bench_measure import set_cycles

    from tools import bench_scenes

    scene = bench_scenes.reset()
    bench_scenes.many_objects(scene, objects, materials, lights)
    scene.render.resolution_x, scene.render.resolution_y = bench_scenes.WIDTH, bench_scenes.HEIGHT
    bpy.context.view_layer.update()

    def ok(result: set) -> None:
        if result != {"FINISHED"}:
            raise RuntimeError(f"the operator returned {result}")

    out: Json = {"objects": objects, "materials": materials, "lights": lights}
    out["apply_s"] = _timed(lambda: ok(bpy.ops.gl_lighting.apply()))
    out["reapply_s"] = _timed(lambda: ok(bpy.ops.gl_lighting.apply()))
    out["nodes_per_material"] = max(m.gl_lighting.node_count for m in bpy.data.materials
                                    if "gl_lighting_backup" in m)
    kinds = {o.data.type: o for o in scene.objects if o.type == "LIGHT"}

    def moved(obj, change) -> float:
        change(obj)
        return _timed(bpy.context.view_layer.update)

    out["spot_move_s"] = moved(kinds["SPOT"], lambda o: setattr(
        o.rotation_euler, "x", o.rotation_euler.x + math.radians(60.0)))
    out["light_move_s"] = moved(kinds["POINT"], lambda o: setattr(
        o.location, "x", o.location.x + 0.1))

    set_cycles(scene)
    scene.render.filepath = str(Path(tempfile.mkdtemp(prefix="gl-bench-")) / "render.png")
    bpy.ops.render.render(write_still=True)  # untimed: kernels, first sync
    out["render_s"] = _timed(lambda: bpy.ops.render.render(write_still=True))
    out["gouraud_s"] = _timed(lambda: ok(bpy.ops.gl_lighting.set_shading(mode="GOURAUD")))
    out["gouraud_light_move_s"] = moved(kinds["POINT"], lambda o: setattr(
        o.location, "x", o.location.x - 0.1))
    return out


def print_scaling(results: Json) -> None:
    rows = results.get("scaling")
    if not rows:
        return
    print("\n== Scaling: apply and updates against lights and objects (many_objects scenes) ==")
    print(f"{'objects':>8}{'materials':>10}{'lights':>7}{'nodes/mat':>10}{'apply':>9}"
          f"{'re-apply':>10}{'spot move':>11}{'light move':>12}{'Gouraud':>9}{'G. move':>9}"
          f"{'render':>9}"
          f"{'peak RSS':>10}")
    for label, result in rows.items():
        if "error" in result:
            print(f"  {label}: FAILED: {result['error']}")
            continue
        r = result["result"]
        memory = result.get("memory", {}).get("rss_max_mb")
        print(f"{r['objects']:>8}{r['materials']:>10}{r['lights']:>7}"
              f"{r['nodes_per_material']:>10}{r['apply_s']:>8.2f}s{r['reapply_s']:>9.2f}s"
              f"{r['spot_move_s']:>10.2f}s{r['light_move_s'] * 1000:>10.0f}ms"
              f"{r['gouraud_s']:>8.2f}s{r['gouraud_light_move_s']:>8.2f}s"
              f"{r['render_s']:>8.2f}s"
              + (f"{memory:>8.0f}MB" if memory else f"{'—':>10}"))
