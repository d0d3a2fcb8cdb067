"""The benchmark's sections, each a job run in its own Blender: nodes, render, lights, eevee,
prune, vertex, apply, tolerance (``scaling`` lives in ``bench_scaling``)."""

from __future__ import annotations

import shutil
import statistics
import tempfile
import time
from collections.abc import Callable, Sequence
from pathlib import Path

import bench_scaling
from bench_config import Json
from bench_measure import (
    apply_look,
    bpy_module,
    eevee_engine,
    job,
    max_difference,
    node_stats,
    read_pixels,
    render_once,
    render_repeated,
    rss_mb,
    set_cycles,
    set_emission_sampling,
    spread,
)

# --- nodes ---------------------------------------------------------------------------

def _probe(kinds: Sequence[str], **features) -> tuple[int, int]:
    """(pruned, full) node count of one material under ``kinds``."""
    from tools import bench_scenes

    scene = bench_scenes.reset()
    bench_scenes.single_sphere(scene, kinds, **features)
    apply_look(scene)
    material = bpy_module().data.materials["Probe"]
    pruned = material.gl_lighting.node_count
    scene.gl_lighting.prune = False  # its update rebuilds every tree in place
    full = material.gl_lighting.node_count
    return pruned, full


def _steps(counts: list[int]) -> list[int]:
    return [b - a for a, b in zip(counts, counts[1:], strict=False)]


@job
def nodes() -> Json:
    from sample_scenes import SCENES
    from tools import bench_scenes

    combos = []
    light_sets = {"sun": ["SUN"], "point": ["POINT"], "spot": ["SPOT"],
                  "point+spot+sun": ["POINT", "SPOT", "SUN"]}
    for name, kinds in light_sets.items():
        for specular in (False, True):
            for attenuation in ((False,) if kinds == ["SUN"] else (False, True)):
                combos.append((name, kinds, dict(specular=specular, attenuation=attenuation)))
    every = dict(specular=True, attenuation=True)
    combos += [("point+spot+sun", light_sets["point+spot+sun"], {**every, "clamp": False}),
               ("point+spot+sun", light_sets["point+spot+sun"], {**every, "two_sided": True}),
               ("point+spot+sun", light_sets["point+spot+sun"],
                {**every, "clamp": False, "two_sided": True})]
    rows = []
    for name, kinds, features in combos:
        pruned, full = _probe(kinds, **features)
        rows.append({"lights": name, **{"clamp": True, "two_sided": False, **features},
                     "pruned": pruned, "full": full})

    per_light = []
    for kind in ("SUN", "POINT", "SPOT"):
        for specular in (False, True):
            attenuation = specular and kind != "SUN"  # the cheapest and the dearest light
            counts = [_probe([kind] * n, specular=specular, attenuation=attenuation)
                      for n in (1, 2, 3, 4)]
            pruned, full = ([c[i] for c in counts] for i in (0, 1))
            per_light.append({"kind": kind, "specular": specular, "attenuation": attenuation,
                              "pruned": pruned, "full": full, "pruned_step": _steps(pruned),
                              "full_step": _steps(full)})

    samples = []
    for name in SCENES:
        scene = bench_scenes.reset()
        try:
            SCENES[name](scene)
            materials = sorted({m.name for o in bench_scenes.mesh_objects(scene)
                                for m in o.data.materials if m is not None})
            pruned = [bpy_module().data.materials[m].gl_lighting.node_count for m in materials]
            scene.gl_lighting.prune = False
            full = [bpy_module().data.materials[m].gl_lighting.node_count for m in materials]
            lights = sum(1 for o in scene.objects if o.type == "LIGHT")
            samples.append({"scene": name, "materials": len(materials), "lights": lights,
                            "shading": scene.gl_lighting.shading,
                            "pruned": [min(pruned), max(pruned)],
                            "full": [min(full), max(full)]})
        except Exception as exc:  # a sample scene another engineer is editing
            samples.append({"scene": name, "error": f"{type(exc).__name__}: {exc}"})
    return {"combinations": rows, "per_light": per_light, "sample_scenes": samples}


# --- render: the GL look against the floor, Workbench and a physically based render ------

@job
def render(variant: str, repeats: int, pbr_samples: int = 128) -> Json:
    from tools import bench_scenes

    scene = bench_scenes.reset()
    bench_scenes.spheres(scene, 8)
    apply_look(scene)
    nodes = node_stats(scene)
    folder = Path(tempfile.mkdtemp(prefix="gl-bench-"))
    path = folder / "render.png"
    rows: list[Json] = []
    if variant == "gl":
        set_cycles(scene)
        rows.append({"key": "gl", "label": "GL look, Cycles 1 spp (as applied)", **nodes,
                     **render_repeated(scene, path, repeats)})
        # What-if for a core change: the look is emission nothing ever samples as a light
        # (no BSDF anywhere, max bounces 0), so Cycles need not build a light tree over
        # every triangle of it. The image must stay the same: checked.
        shutil.copy(path, folder / "as-applied.png")
        set_emission_sampling(scene, "NONE")
        rows.append({"key": "gl_no_emission_sampling",
                     "label": "GL look, material Emission Sampling None (what-if)", **nodes,
                     **render_repeated(scene, path, repeats),
                     "max_difference_to_as_applied": max_difference(path,
                                                                    folder / "as-applied.png")})
        # Per-vertex shading: the material only reads an attribute; the lighting runs in
        # the Geometry Nodes modifier, inside the render's depsgraph evaluation.
        set_emission_sampling(scene, "AUTO")
        if bpy_module().ops.gl_lighting.set_shading(mode="GOURAUD") != {"FINISHED"}:
            raise RuntimeError("set_shading(mode='GOURAUD') failed")
        rows.append({"key": "gl_gouraud", "label": "GL look GOURAUD (per vertex), as applied",
                     **node_stats(scene), **render_repeated(scene, path, repeats)})
        set_emission_sampling(scene, "NONE")
        rows.append({"key": "gl_gouraud_no_emission_sampling",
                     "label": "GL look GOURAUD, Emission Sampling None (what-if)",
                     **node_stats(scene), **render_repeated(scene, path, repeats)})
    elif variant == "emission":
        bench_scenes.use_emission_floor(scene)
        set_cycles(scene)
        rows.append({"key": "emission", "label": "old floor: plain Emission, sampling Auto",
                     **render_repeated(scene, path, repeats)})
        # The fair floor renders as the look does: apply turns emission sampling off.
        set_emission_sampling(scene, "NONE")
        rows.append({"key": "emission_no_emission_sampling",
                     "label": "fair floor: plain Emission, sampling None (as the look)",
                     **render_repeated(scene, path, repeats)})
    elif variant == "workbench":
        scene.render.engine = "BLENDER_WORKBENCH"
        shading = scene.display.shading
        shading.light, shading.color_type = "STUDIO", "MATERIAL"
        rows.append({"key": "workbench",
                     "label": f"Workbench, default anti-aliasing ({scene.display.render_aa})",
                     **render_repeated(scene, path, repeats)})
        scene.display.render_aa = "OFF"
        rows.append({"key": "workbench_no_aa", "label": "Workbench, anti-aliasing off",
                     **render_repeated(scene, path, repeats)})
    elif variant == "pbr":
        bench_scenes.use_principled(scene)
        set_cycles(scene, samples=pbr_samples, bounces=None)

        def cheap_warmup() -> Callable[[], None]:  # kernels and memory, not 128 samples
            scene.cycles.samples = 1
            return lambda: setattr(scene.cycles, "samples", pbr_samples)

        rows.append({"key": "pbr", "label": f"Cycles physically based, {pbr_samples} spp, "
                     f"{scene.cycles.max_bounces} bounces (Principled)", "first_note": "1 spp",
                     **render_repeated(scene, path, repeats, warmup=cheap_warmup)})
    else:
        raise ValueError(f"unknown render variant {variant!r}")
    shutil.rmtree(folder, ignore_errors=True)
    return {"rows": rows}


# --- lights: Cycles and EEVEE against the number of lights -------------------------------

@job
def lights_cycles(count: int, repeats: int) -> Json:
    from tools import bench_scenes

    scene = bench_scenes.reset()
    bench_scenes.spheres(scene, count)
    start = time.perf_counter()
    apply_look(scene)  # once: how building the trees grows with the lights
    apply_s = time.perf_counter() - start
    set_cycles(scene)
    path = Path(tempfile.mkdtemp(prefix="gl-bench-")) / "render.png"
    row = {"lights": count, "apply_s": apply_s, **node_stats(scene),
           **render_repeated(scene, path, repeats)}
    shutil.rmtree(path.parent, ignore_errors=True)
    return row


def _eevee_series(scene, path: Path, repeats: int, light) -> Json:
    """First render (shader compile + render), then renders with nothing changed, after
    moving a light and after changing a light's GL colour (both reach the tree through
    drivers), and with the lights' shadows off (what-if)."""
    first = render_once(scene, path)["s"]
    same = [render_once(scene, path)["s"] for _ in range(repeats)]
    moved = []
    for r in range(repeats):
        light.location.x += 0.25 * (1 if r % 2 == 0 else -1)
        moved.append(render_once(scene, path)["s"])
    recoloured = []
    for r in range(repeats):
        light.data.gl_lighting.diffuse = (0.5 + 0.1 * r, 0.6, 0.7)
        recoloured.append(render_once(scene, path)["s"])
    # What-if: the look is pure emission, so EEVEE's own shadow maps of the Blender lights
    # are never read; how much of the render they cost.
    lights = [o.data for o in scene.objects if o.type == "LIGHT"]
    for data in lights:
        data.use_shadow = False
    shadows_off = [render_once(scene, path)["s"] for _ in range(repeats)]
    for data in lights:
        data.use_shadow = True
    unchanged = statistics.median(same)
    compile_s = first - unchanged
    out = {"first_s": first, "unchanged": spread(same), "moved": spread(moved),
           "recoloured": spread(recoloured), "shadows_off": spread(shadows_off),
           "compile_estimate_s": compile_s,
           # a first render inside the spread of the later ones shows no measurable compile
           "compile_measurable": first > max(same)}
    # A recompile would add about the first render's extra time again.
    for key in ("moved", "recoloured"):
        extra = out[key]["median_s"] - unchanged
        out[f"{key}_recompiles"] = compile_s > 0.5 and extra > 0.5 * compile_s
    return out


def _eevee_warmup(scene, path: Path) -> Json:
    """EEVEE's own shaders and the GL context (software OpenGL: tens of seconds), on the
    same objects and lights with plain emission materials."""
    from tools import bench_scenes

    keep = {o.name: list(o.data.materials) for o in bench_scenes.mesh_objects(scene)}
    bench_scenes.use_emission_floor(scene)
    times = [render_once(scene, path)["s"] for _ in range(2)]
    for obj in bench_scenes.mesh_objects(scene):
        for i, material in enumerate(keep[obj.name]):
            obj.data.materials[i] = material
    return {"engine_first_s": times[0], "emission_second_s": times[1]}


@job
def eevee(counts: list[int], repeats: int) -> Json:
    from tools import bench_scenes

    path = Path(tempfile.mkdtemp(prefix="gl-bench-")) / "render.png"
    rows, warmup, engine = [], None, None
    for count in counts:
        scene = bench_scenes.reset()
        bench_scenes.spheres(scene, count)
        apply_look(scene)
        engine = eevee_engine(scene)
        if warmup is None:
            warmup = _eevee_warmup(scene, path)
        light = next(o for o in scene.objects if o.type == "LIGHT")
        rows.append({"lights": count, **node_stats(scene),
                     **_eevee_series(scene, path, repeats, light), "rss_after_mb": rss_mb()})
    shutil.rmtree(path.parent, ignore_errors=True)
    return {"engine": engine, "warmup": warmup, "rows": rows}


# --- prune: what modelling only what a scene needs buys ----------------------------------

def _prune_scene():
    from tools import bench_scenes

    scene = bench_scenes.reset()
    bench_scenes.spheres(scene, 8, specular=False, attenuation=False, kinds=("SUN",))
    apply_look(scene)
    return scene


@job
def prune(repeats: int) -> Json:
    scene = _prune_scene()
    set_cycles(scene)
    path = Path(tempfile.mkdtemp(prefix="gl-bench-")) / "render.png"
    rows = []
    for prune_on in (True, False):
        scene.gl_lighting.prune = prune_on
        rows.append({"prune": prune_on, **node_stats(scene),
                     **render_repeated(scene, path, repeats)})
    shutil.rmtree(path.parent, ignore_errors=True)
    return {"rows": rows}


@job
def prune_eevee(repeats: int) -> Json:
    scene = _prune_scene()
    engine = eevee_engine(scene)
    path = Path(tempfile.mkdtemp(prefix="gl-bench-")) / "render.png"
    warmup = _eevee_warmup(scene, path)
    rows = []
    for prune_on in (True, False):
        scene.gl_lighting.prune = prune_on
        first = render_once(scene, path)["s"]
        same = spread([render_once(scene, path)["s"] for _ in range(repeats)])
        rows.append({"prune": prune_on, **node_stats(scene), "first_s": first,
                     "unchanged": same, "compile_estimate_s": first - same["median_s"],
                     "compile_measurable": first > same["max_s"]})
    shutil.rmtree(path.parent, ignore_errors=True)
    return {"engine": engine, "warmup": warmup, "rows": rows}


# --- per-vertex shading ---------------------------------------------------------------

@job
def vertex(vertices: int, lights: int, repeats: int) -> Json:
    """tools/benchmark_vertex.py's numpy and GOURAUD measurements; FLAT on the scene its
    GOURAUD run leaves behind, timed the same way (a light moved, the modifier re-runs)."""
    from tools import benchmark_vertex

    bpy = bpy_module()
    numpy_result = benchmark_vertex.bench_numpy(vertices, lights, repeats)
    gouraud = benchmark_vertex.bench_geometry_nodes(vertices, lights, repeats)
    grid, light = bpy.data.objects["Grid"], bpy.data.objects["L0"]
    if bpy.ops.gl_lighting.set_shading(mode="FLAT") != {"FINISHED"}:
        raise RuntimeError("set_shading(mode='FLAT') failed")
    bpy.context.evaluated_depsgraph_get().update()  # the switch itself, untimed
    times = []
    for r in range(repeats):
        light.location.x += 0.01 * (r + 1)
        start = time.perf_counter()
        depsgraph = bpy.context.evaluated_depsgraph_get()
        depsgraph.update()
        grid.evaluated_get(depsgraph).data.attributes["gl_lighting_color"]
        times.append(time.perf_counter() - start)
    flat = {**spread(times), "vertices": len(grid.data.vertices),
            "faces": len(grid.data.polygons), "lights": lights}
    for result, elements in ((gouraud, gouraud["vertices"]), (flat, flat["faces"])):
        result["s_per_million_element_lights"] = \
            result["median_s"] / (elements * lights / 1e6)
    return {"numpy": numpy_result, "gouraud": gouraud, "flat": flat}


# --- apply and live updates on a big scene ----------------------------------------------

@job
def apply(objects: int, materials: int, lights: int, repeats: int) -> Json:
    import tracemalloc

    from sample_scenes import common
    from tools import bench_scenes

    bpy = bpy_module()

    def build():
        scene = bench_scenes.reset()
        bench_scenes.many_objects(scene, objects, materials, lights)
        bpy.context.view_layer.update()  # the new scene's own evaluation, not apply's
        return scene

    apply_times = []
    for _ in range(repeats):
        scene = build()
        start = time.perf_counter()
        apply_look(scene)
        apply_times.append(time.perf_counter() - start)
    model_groups = sorted({m.node_tree.nodes["GL Lighting"].node_tree.name
                           for m in bpy.data.materials if "gl_lighting_backup" in m})

    def add_light(index: int):
        obj = common.gl_light(scene, f"Extra{index}", "POINT", (3.0, -3.0, 4.0),
                              attenuation=(1.0, 0.05, 0.01))
        return obj

    added, settled, removed, rebuilt = [], [], [], []
    for r in range(repeats):
        extra = add_light(r)
        start = time.perf_counter()
        bpy.context.view_layer.update()  # the add-on's handler rebuilds the trees here
        added.append(time.perf_counter() - start)
        start = time.perf_counter()
        bpy.context.view_layer.update()  # … and the rebuilt trees are evaluated here
        settled.append(time.perf_counter() - start)
        rebuilt.append(any(f"{lights + 1} lights" in g.name for g in bpy.data.node_groups))
        bpy.data.objects.remove(extra)
        start = time.perf_counter()
        bpy.context.view_layer.update()
        removed.append(time.perf_counter() - start)
    moved, moved_cpu = [], []
    light = next(o for o in scene.objects if o.type == "LIGHT")
    for r in range(repeats):
        light.location.x += 0.1 * (1 if r % 2 == 0 else -1)
        start, cpu = time.perf_counter(), time.process_time()
        bpy.context.view_layer.update()
        moved.append(time.perf_counter() - start)
        moved_cpu.append(time.process_time() - cpu)

    # Python-side peak allocations, in untimed runs (tracing slows Python down).
    scene = build()
    tracemalloc.start()
    apply_look(scene)
    apply_peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.reset_peak()
    extra = add_light(99)
    bpy.context.view_layer.update()
    add_peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()

    # Where the time goes (untimed, under cProfile): apply, and the update after a light.
    scene = build()
    profile_apply = profiled(lambda: apply_look(scene))
    add_light(98)
    profile_added = profiled(bpy.context.view_layer.update)
    return {"objects": objects, "materials": materials, "lights": lights,
            "model_groups": len(model_groups), "apply": spread(apply_times),
            "light_added": spread(added), "light_added_next_update": spread(settled),
            "light_added_rebuilt": all(rebuilt), "light_removed": spread(removed),
            "light_moved": spread(moved), "light_moved_cpu": spread(moved_cpu),
            "tracemalloc_apply_peak_mb": apply_peak / 2**20,
            "tracemalloc_light_added_peak_mb": add_peak / 2**20,
            "profile_apply": profile_apply, "profile_light_added": profile_added}


def profiled(call: Callable[[], object], top: int = 25) -> Json:
    """The functions with the most cumulative and the most own time in one call, under
    cProfile."""
    import cProfile
    import pstats

    profile = cProfile.Profile()
    profile.runcall(call)
    stats = pstats.Stats(profile)
    rows = []
    for (filename, line, name), (_, calls, own, cumulative, _) in stats.stats.items():
        where = Path(filename)
        short = "/".join(where.parts[-2:]) if where.parts else filename
        rows.append({"function": f"{short}:{line}({name})", "calls": calls,
                     "own_s": own, "cumulative_s": cumulative})
    by_cumulative = sorted(rows, key=lambda r: -r["cumulative_s"])[:top]
    by_own = sorted(rows, key=lambda r: -r["own_s"])[:top]
    return {"by_cumulative": by_cumulative, "by_own": by_own}


# --- tolerance: speed against error inside the model ------------------------------------

@job
def tolerance(repeats: int, tolerances: list[float]) -> Json:
    import numpy as np

    from tools import bench_scenes

    scene = bench_scenes.reset()
    bench_scenes.light_grid(scene)
    start = time.perf_counter()
    apply_look(scene)
    first_apply_s = time.perf_counter() - start
    available = hasattr(scene.gl_lighting, "tolerance")
    set_cycles(scene, exact=True)
    scene.render.film_transparent = True
    settings = scene.render.image_settings
    if hasattr(settings, "media_type"):
        settings.media_type = "IMAGE"
    settings.file_format, settings.color_mode, settings.color_depth = "OPEN_EXR", "RGBA", "32"
    folder = Path(tempfile.mkdtemp(prefix="gl-bench-"))
    rows, exact = [], None
    for value in (tolerances if available else [0.0]):
        rebuild_s = None
        if available:
            start = time.perf_counter()
            scene.gl_lighting.tolerance = value  # its update rebuilds the trees in place
            rebuild_s = time.perf_counter() - start
            if value == 0.0:
                rebuild_s = first_apply_s  # unchanged from apply: report apply's build
        path = folder / f"tol-{value:.6f}.exr"
        timing = render_repeated(scene, path, repeats)
        pixels = read_pixels(path)
        if exact is None:  # the exact tree, rendered once more: the comparison's noise floor
            exact = pixels
            render_once(scene, folder / "exact-again.exr")
            error = float(np.abs(read_pixels(folder / "exact-again.exr") - exact).max())
        else:
            error = float(np.abs(pixels - exact).max())
        rows.append({"tolerance": value, "max_error": error,
                     "pass": error < value if value > 0 else error == 0.0,
                     "build_s": rebuild_s, **node_stats(scene), **timing})
    shutil.rmtree(folder, ignore_errors=True)
    return {"available": available, "objects": len(bench_scenes.mesh_objects(scene)),
            "lights": sum(1 for o in scene.objects if o.type == "LIGHT"),
            "max_pixel_value": float(exact.max()), "rows": rows}


job(bench_scaling.scaling)
