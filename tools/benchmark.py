"""GL Lighting benchmark: node counts, render time against the floor (constant emission),
Workbench and a physically based render, growth with the number of lights (Cycles, EEVEE),
pruned against full trees, per-vertex shading, apply/update times, memory, and speed
against error with ``scene.gl_lighting.tolerance``. Prints tables and writes them as JSON.

    ./dev.sh bench [--quick] [--no-eevee] [--only SECTION ...] [--out out/benchmark.json]

Method (printed in the header too):
- Every section runs in its own Blender (a fresh ``python tools/benchmark.py --job …``
  process): Blender state, shader caches and memory do not leak from one section into the
  next, and each process reports its own peak resident memory (``ru_maxrss``) next to the
  baseline after ``import bpy`` + the add-on; the job's log (Blender's and Cycles' own
  output) is kept in ``<out>.logs/``.
- Times are wall clock (``time.perf_counter``) around the whole call, nothing subtracted:
  ``bpy.ops.render.render(write_still=True)`` includes Blender's depsgraph, Cycles' sync,
  shader compile, BVH and light tree, sampling and writing a 480×270 file. Each render
  variant is rendered once untimed first (kernels, GL context: one-off process costs;
  reported as "first"), then ``--repeats`` times (5, ``--quick`` 2); the median and the
  min–max spread are reported.
- Cycles' phases come from its status messages (``bpy.app.handlers.render_stats``, the
  "Synchronizing…", "Updating Shaders", "Updating Scene BVH", "Updating Lights", "Sample"
  lines): the time from one message to the next is charged to the first one's stage.
- Python-side peak allocation (tracemalloc) and a cProfile of apply and of the update after
  a light is added are taken in extra untimed runs, since tracing slows Python code down.
- EEVEE runs with Mesa's on-disk shader cache off, so that a first render's compile is a
  real compile and not a read of a previous run's cache; EEVEE's own shaders are compiled
  first on plain emission materials (the engine warm-up), so "first" is the GL look's.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
import traceback
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import bench_scaling  # a sibling module: this file runs as a script from tools/

ROOT = Path(__file__).resolve().parent.parent
LIGHT_COUNTS = (1, 2, 4, 8, 16, 32)
TOLERANCES = (0.0, 1 / 4096, 1 / 1024, 1 / 256)
SECTIONS = ("nodes", "render", "lights", "eevee", "prune", "vertex", "apply", "tolerance",
            "scaling")
# The performance targets, for 8 lights: GL ≤ 1.25 × floor, GL ≤ Workbench, PBR ≥ 25 × GL.
FLOOR_LIMIT, PBR_LIMIT = 1.25, 25.0
FAIR_FLOOR_LIMIT = 2.0  # against the fair floor (the long-term goal is 1.25)

Json = dict[str, Any]


@dataclass
class Config:
    repeats: int = 5
    quick: bool = False
    eevee: bool = True
    light_counts: tuple[int, ...] = LIGHT_COUNTS
    eevee_counts: tuple[int, ...] = LIGHT_COUNTS
    vertices: int = 1_000_000
    apply_objects: int = 1000
    apply_materials: int = 100
    pbr_samples: int = 128
    timeout_s: float = 3600.0

    @classmethod
    def make(cls, quick: bool, repeats: int | None, eevee: bool) -> Config:
        if quick:  # same scenes and resolution (the targets need them), fewer runs
            return cls(repeats=repeats or 2, quick=True, eevee=eevee,
                       eevee_counts=(1, 8, 32), vertices=250_000, timeout_s=1800.0)
        return cls(repeats=repeats or 5, eevee=eevee)


# --- small helpers shared by parent and jobs -------------------------------------------

def spread(times: Sequence[float]) -> Json:
    return {"median_s": statistics.median(times), "min_s": min(times), "max_s": max(times),
            "runs": len(times), "times_s": list(times)}


def rss_mb() -> float:
    """Peak resident memory of this process so far (Linux reports KiB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def linear_fit(xs: Sequence[float], ys: Sequence[float]) -> Json:
    """Least squares y = a + b·x, with R² (how linear the growth is)."""
    n = len(xs)
    mx, my = sum(xs) / n, sum(ys) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    b = sum((x - mx) * (y - my) for x, y in zip(xs, ys, strict=True)) / sxx if sxx else 0.0
    a = my - b * mx
    ss_tot = sum((y - my) ** 2 for y in ys)
    ss_res = sum((y - a - b * x) ** 2 for x, y in zip(xs, ys, strict=True))
    return {"intercept_s": a, "slope_s_per_light": b,
            "r2": 1.0 - ss_res / ss_tot if ss_tot else 1.0}


def machine() -> Json:
    model = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    commit = _git("rev-parse", "--short", "HEAD")
    dirty = bool(_git("status", "--porcelain", "--untracked-files=no"))
    return {"cpu": model, "cores": os.cpu_count(), "usable_cores": len(os.sched_getaffinity(0)),
            "system": f"{platform.system()} {platform.release()} {platform.machine()}",
            "python": platform.python_version(), "load_average_start": os.getloadavg(),
            "git": f"{commit}{' (uncommitted changes)' if dirty else ''}",
            "date": time.strftime("%Y-%m-%d %H:%M:%S %Z")}


def _git(*args: str) -> str:
    try:
        return subprocess.run(["git", *args], cwd=ROOT, capture_output=True, text=True,
                              timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return ""


# ======================================================================================
# Jobs: run inside a fresh Blender process (``--job NAME``)
# ======================================================================================

JOBS: dict[str, Callable[..., Json]] = {}


def job(function: Callable[..., Json]) -> Callable[..., Json]:
    JOBS[function.__name__] = function
    return function


job(bench_scaling.scaling)


def _bpy():
    import bpy

    return bpy


class Stages:
    """Cycles' status messages during one render, with their times (render_stats)."""

    def __init__(self) -> None:
        self.events: list[tuple[float, str]] = []

    def __call__(self, text, *_args) -> None:
        self.events.append((time.perf_counter(), str(text)))

    def __enter__(self) -> Stages:
        _bpy().app.handlers.render_stats.append(self)
        return self

    def __exit__(self, *_exc) -> None:
        handlers = _bpy().app.handlers.render_stats
        if self in handlers:
            handlers.remove(self)


PHASES = ("before_sync", "sync", "shaders", "bvh", "lights", "other_updates", "sampling",
          "finish")


STAGE_PREFIXES = ("Synchronizing", "Updating", "Loading", "Initializing", "Waiting", "Sample",
                  "Rendered", "Path Tracing", "Denoising", "Finished")


def _stage(text: str) -> tuple[str | None, float | None]:
    """(phase, Cycles memory MB) of one status line: 'Mem: 4M | Updating Lights | …' (5.0),
    'Fra:1 Mem:18M (Peak 20M) | Time:… | Mem:2.26M, Peak:3.27M | Scene, ViewLayer | …'
    (4.2: the last Mem is Cycles' own)."""
    memory, stage = None, None
    for part in (p.strip() for p in text.split("|")):
        if "Mem:" in part:
            try:
                memory = float(part.split("Mem:", 1)[1].strip().split()[0].rstrip("M,"))
            except (ValueError, IndexError):
                pass
        elif stage is None and part.startswith(STAGE_PREFIXES):
            stage = part
    if stage is None:
        return None, memory
    if stage.startswith("Synchronizing"):
        return "sync", memory
    if stage.startswith(("Updating Shaders", "Loading render kernels")):
        return "shaders", memory
    if "BVH" in stage:
        return "bvh", memory
    if stage.startswith("Updating Lights"):
        return "lights", memory
    if stage.startswith(("Sample", "Rendered", "Path Tracing", "Denoising")):
        return "sampling", memory
    if stage.startswith("Finished"):
        return "finish", memory
    return "other_updates", memory


def phases(events: list[tuple[float, str]], start: float, end: float) -> tuple[Json, float]:
    """Seconds per phase (they add up to end − start) and Cycles' peak memory in MB."""
    totals = dict.fromkeys(PHASES, 0.0)
    current, since, peak = "before_sync", start, 0.0
    for moment, text in events:
        phase, memory = _stage(text)
        if memory is not None:
            peak = max(peak, memory)
        if phase is None or phase == current:
            continue
        totals[current] += moment - since
        current, since = phase, moment
    totals[current] += end - since
    return totals, peak


def render_once(scene, path: Path) -> Json:
    bpy = _bpy()
    scene.render.filepath = str(path)
    with Stages() as stages:
        start = time.perf_counter()
        result = bpy.ops.render.render(write_still=True, scene=scene.name)
        end = time.perf_counter()
    if result != {"FINISHED"}:
        raise RuntimeError(f"bpy.ops.render.render() returned {result}")
    if not path.is_file():
        raise RuntimeError(f"the render wrote no {path}")
    out: Json = {"s": end - start}
    if scene.render.engine == "CYCLES":
        out["phases"], out["cycles_peak_mb"] = phases(stages.events, start, end)
    return out


def render_repeated(scene, path: Path, repeats: int,
                    warmup: Callable[[], Callable[[], None]] | None = None) -> Json:
    """One untimed warm-up render (``warmup`` may cheapen it and must undo itself), then
    ``repeats`` timed ones; median / min / max, and the median of each Cycles phase."""
    restore = warmup() if warmup else None
    first = render_once(scene, path)
    if restore:
        restore()
    runs = []
    for _ in range(repeats):
        runs.append(render_once(scene, path))
    out = spread([run["s"] for run in runs])
    out["first_s"] = first["s"]
    if "phases" in runs[0]:
        out["phases"] = {p: statistics.median(run["phases"][p] for run in runs) for p in PHASES}
        out["cycles_peak_mb"] = max(run["cycles_peak_mb"] for run in runs)
    out["rss_after_mb"] = rss_mb()
    return out


def set_cycles(scene, samples: int = 1, bounces: int | None = 0, exact: bool = False) -> None:
    """Cycles on the CPU, fixed samples (no adaptive sampling, no denoising); ``bounces``
    None keeps Blender's default (the physically based render)."""
    scene.render.engine = "CYCLES"
    cycles = scene.cycles
    cycles.device = "CPU"
    cycles.samples = samples
    cycles.use_adaptive_sampling = False
    cycles.use_denoising = False
    if bounces is not None:
        cycles.max_bounces = bounces
    if exact:  # one camera ray per pixel, at its centre (Cycles' Box is always one pixel wide)
        cycles.pixel_filter_type = "GAUSSIAN"
        cycles.filter_width = 0.01


def set_emission_sampling(scene, mode: str) -> None:
    for obj in scene.objects:
        if obj.type == "MESH":
            for material in obj.data.materials:
                if material is not None:
                    material.cycles.emission_sampling = mode


MODEL_NODE = "GL Lighting"  # the group node apply adds to a material (material_tree.py)
LIGHT_GROUP_PREFIX = "GL Light · "  # source groups, one per light (node_groups/sources.py)


def _model_group(material):
    node = material.node_tree.nodes.get(MODEL_NODE) if material.node_tree else None
    return node.node_tree if node is not None and node.type == "GROUP" else None


def node_stats(scene) -> Json:
    """Nodes per material (mean and range: materials differ where the add-on culled a light
    from some of them) and GL lights per material (source groups its model group reads).
    ``node_count`` is computed once per distinct model group: it is slow on big trees, and
    materials sharing a group share its count (apply adds the same three nodes to each)."""
    counts, lights, cache = [], [], {}
    for material in bpy_materials(scene):
        group = _model_group(material)
        key = group.name if group is not None else material.name
        if key not in cache:
            cache[key] = material.gl_lighting.node_count
        counts.append(cache[key])
        if group is not None:
            lights.append(len({n.node_tree.name for n in group.nodes if n.type == "GROUP"
                               and n.node_tree is not None
                               and n.node_tree.name.startswith(LIGHT_GROUP_PREFIX)}))
    counts = counts or [0]
    out = {"nodes": statistics.mean(counts), "nodes_min": min(counts),
           "nodes_max": max(counts), "model_groups": len(cache)}
    if lights:
        out.update(lights_mean=statistics.mean(lights), lights_min=min(lights),
                   lights_max=max(lights))
    return out


def bpy_materials(scene) -> list:
    from tools import bench_scenes

    return [m for o in bench_scenes.mesh_objects(scene) for m in o.data.materials
            if m is not None]


def max_difference(a: Path, b: Path) -> float:
    import numpy as np

    return float(np.abs(read_pixels(a) - read_pixels(b)).max())


def apply_look(scene) -> None:
    bpy = _bpy()
    with bpy.context.temp_override(scene=scene):
        result = bpy.ops.gl_lighting.apply()
    if result != {"FINISHED"}:
        raise RuntimeError(f"bpy.ops.gl_lighting.apply() returned {result}")


def eevee_engine(scene) -> str:
    """Set and return EEVEE's engine id ('BLENDER_EEVEE_NEXT' on 4.2, 'BLENDER_EEVEE' on
    5.0); raise with a clear message if this Blender has none."""
    for engine in ("BLENDER_EEVEE_NEXT", "BLENDER_EEVEE"):
        try:
            scene.render.engine = engine
        except TypeError:
            continue
        scene.eevee.taa_render_samples = 1  # as Cycles' 1 sample: the look is noise-free
        return engine
    raise RuntimeError("this Blender has no EEVEE render engine")


@job
def info() -> Json:
    bpy = _bpy()
    scene = bpy.context.scene
    return {"bpy": bpy.app.version_string, "build_hash": bpy.app.build_hash.decode(),
            "tolerance_available": hasattr(scene.gl_lighting, "tolerance"),
            "cycles_threads": "all cores (Blender default)"}


# --- nodes ---------------------------------------------------------------------------

def _probe(kinds: Sequence[str], **features) -> tuple[int, int]:
    """(pruned, full) node count of one material under ``kinds``."""
    from tools import bench_scenes

    scene = bench_scenes.reset()
    bench_scenes.single_sphere(scene, kinds, **features)
    apply_look(scene)
    material = _bpy().data.materials["Probe"]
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
            pruned = [_bpy().data.materials[m].gl_lighting.node_count for m in materials]
            scene.gl_lighting.prune = False
            full = [_bpy().data.materials[m].gl_lighting.node_count for m in materials]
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
        if _bpy().ops.gl_lighting.set_shading(mode="GOURAUD") != {"FINISHED"}:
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

    bpy = _bpy()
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

    bpy = _bpy()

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

def read_pixels(path: Path):
    """RGB of a rendered file as float32 (EXR: the scene-linear values themselves)."""
    import numpy as np

    bpy = _bpy()
    image = bpy.data.images.load(str(path), check_existing=False)
    try:
        pixels = np.empty(len(image.pixels), dtype=np.float32)
        image.pixels.foreach_get(pixels)
        return pixels.reshape(image.size[1], image.size[0], image.channels)[..., :3].copy()
    finally:
        bpy.data.images.remove(image)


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


def run_job(name: str, kwargs: Json, out: Path) -> None:
    """Child side: load the add-on (before bpy), run the job, write its result."""
    sys.path.insert(0, str(ROOT))
    from sample_scenes.addon_loader import ensure_addon

    ensure_addon()
    baseline = rss_mb()
    result: Json
    try:
        start = time.perf_counter()
        result = {"result": JOBS[name](**kwargs), "job_s": time.perf_counter() - start}
    except Exception as exc:
        traceback.print_exc()
        result = {"error": f"{type(exc).__name__}: {exc}"}
    result["memory"] = {"rss_baseline_mb": baseline, "rss_max_mb": rss_mb()}
    result["bpy"] = _bpy().app.version_string
    out.write_text(json.dumps(result, indent=1))


# ======================================================================================
# Parent: plan, run each job in its own process, print the tables, write the JSON
# ======================================================================================

@dataclass
class Runner:
    config: Config
    logs: Path
    started: float = field(default_factory=time.perf_counter)

    def say(self, text: str) -> None:
        print(f"[{time.perf_counter() - self.started:7.1f}s] {text}", file=sys.stderr,
              flush=True)

    def __call__(self, name: str, timeout: float | None = None, label: str | None = None,
                 cold_gl_shaders: bool = False, **kwargs) -> Json:
        """Run job ``name`` in a fresh Blender. ``cold_gl_shaders``: without Mesa's on-disk
        shader cache (software OpenGL keeps compiled shaders across processes, which would
        turn EEVEE's first-render compile into a cache read)."""
        label = label or name
        log = self.logs / f"{label.replace(':', '-')}.log"
        with tempfile.TemporaryDirectory() as folder:
            out = Path(folder) / "result.json"
            env = dict(os.environ)
            if cold_gl_shaders:
                env.update(MESA_SHADER_CACHE_DISABLE="true",
                           MESA_SHADER_CACHE_DIR=str(Path(folder) / "mesa-cache"))
            command = [sys.executable, str(Path(__file__).resolve()), "--job", name,
                       "--job-args", json.dumps(kwargs), "--job-out", str(out)]
            self.say(f"{label} …")
            start = time.perf_counter()
            try:
                with log.open("w") as stream:
                    process = subprocess.run(command, cwd=ROOT, stdout=stream,
                                             stderr=subprocess.STDOUT, env=env,
                                             timeout=timeout or self.config.timeout_s)
            except subprocess.TimeoutExpired:
                self.say(f"{label}: TIMED OUT (log: {log})")
                return {"error": f"timed out after {timeout or self.config.timeout_s:.0f} s",
                        "log": str(log)}
            seconds = time.perf_counter() - start
            result = json.loads(out.read_text()) if out.is_file() else {}
        if process.returncode != 0 and "error" not in result:
            tail = log.read_text(errors="replace").strip().splitlines()[-3:]
            result["error"] = (f"the Blender process exited with {process.returncode}: "
                               + " / ".join(tail))
        result["log"], result["process_s"] = str(log), seconds
        self.say(f"{label}: {'FAILED: ' + result['error'] if 'error' in result else 'done'} "
                 f"({seconds:.1f} s)")
        return result


def plan(config: Config, only: set[str], run: Runner) -> Json:
    r = config.repeats
    results: Json = {}
    if "nodes" in only:
        results["nodes"] = run("nodes")
    if "render" in only:
        results["render"] = {v: run("render", label=f"render:{v}", variant=v, repeats=r,
                                    pbr_samples=config.pbr_samples)
                             for v in ("gl", "emission", "workbench", "pbr")}
    if "lights" in only:
        results["lights"] = {str(n): run("lights_cycles", label=f"lights:cycles-{n}",
                                         count=n, repeats=r) for n in config.light_counts}
    if "eevee" in only and config.eevee:
        results["eevee"] = run("eevee", cold_gl_shaders=True, counts=list(config.eevee_counts),
                               repeats=r)
    if "prune" in only:
        results["prune"] = run("prune", repeats=r)
        if config.eevee:
            results["prune_eevee"] = run("prune_eevee", cold_gl_shaders=True, repeats=r)
    if "vertex" in only:
        results["vertex"] = run("vertex", vertices=config.vertices, lights=8, repeats=r)
    if "apply" in only:
        results["apply"] = run("apply", objects=config.apply_objects,
                               materials=config.apply_materials, lights=8, repeats=r)
    if "tolerance" in only:
        results["tolerance"] = run("tolerance", repeats=r, tolerances=list(TOLERANCES))
    if "scaling" in only:
        results["scaling"] = {f"{o}/{m}/{n}": run("scaling", label=f"scaling:{o}-{m}-{n}",
                                                  objects=o, materials=m, lights=n)
                              for o, m, n in bench_scaling.LIGHT_SWEEP + bench_scaling.OBJECT_SWEEP}
    return results


# --- printing -------------------------------------------------------------------------

def _ms(seconds: float | None) -> str:
    if seconds is None:
        return "—"
    return f"{seconds * 1000:.0f} ms" if seconds < 10 else f"{seconds:.1f} s"


def _timing(t: Json) -> str:
    return f"{_ms(t['median_s'])} [{_ms(t['min_s'])}–{_ms(t['max_s'])}]"


def _failed(title: str, result: Json | None) -> bool:
    if result is None:
        return True
    if "error" in result:
        print(f"\n== {title} ==\n  not measured: {result['error']}\n  log: {result.get('log')}")
        return True
    return False


def _memory(result: Json) -> str:
    m = result.get("memory", {})
    return (f"process peak RSS {m.get('rss_max_mb', 0):.0f} MB (after import bpy + add-on: "
            f"{m.get('rss_baseline_mb', 0):.0f} MB)")


def print_nodes(result: Json) -> None:
    if _failed("1. Nodes per material", result):
        return
    data = result["result"]
    print("\n== 1. Nodes per material (material.gl_lighting.node_count; one sphere, one "
          "material; full = scene.gl_lighting.prune False) ==")
    print(f"{'lights':<16}{'specular':>9}{'atten.':>8}{'clamp':>7}{'2-sided':>9}"
          f"{'pruned':>8}{'full':>6}{'full/pruned':>13}")
    for row in data["combinations"]:
        att = "—" if row["lights"] == "sun" else "on" if row["attenuation"] else "off"
        print(f"{row['lights']:<16}{'on' if row['specular'] else 'off':>9}{att:>8}"
              f"{'on' if row['clamp'] else 'off':>7}{'on' if row['two_sided'] else 'off':>9}"
              f"{row['pruned']:>8}{row['full']:>6}{row['full'] / row['pruned']:>12.1f}×")
    print("\ncost of each extra light (nodes for 1, 2, 3, 4 lights of one kind → per light)")
    for row in data["per_light"]:
        steps = sorted(set(row["pruned_step"]))
        full_steps = sorted(set(row["full_step"]))
        what = ("diffuse only" if not row["specular"] else
                "diffuse + specular" + (" + attenuation" if row["attenuation"] else ""))
        print(f"  {row['kind']:<6} {what:<34} pruned {row['pruned']} → "
              f"+{'/'.join(map(str, steps))} per light;  full {row['full']} → "
              f"+{'/'.join(map(str, full_steps))}")
    print("\nsample scenes (node count per material, min–max)")
    for row in data["sample_scenes"]:
        if "error" in row:
            print(f"  {row['scene']:<16} failed: {row['error']}")
            continue
        print(f"  {row['scene']:<16} {row['materials']:>3} materials, {row['lights']} lights, "
              f"{row['shading'].lower():<7} pruned {row['pruned'][0]}–{row['pruned'][1]}, "
              f"full {row['full'][0]}–{row['full'][1]}")


def _phase_line(row: Json) -> str:
    p = row.get("phases")
    if not p:
        return ""
    names = {"before_sync": "depsgraph", "sync": "sync", "shaders": "shaders", "bvh": "BVH",
             "lights": "light tree", "other_updates": "other", "sampling": "sampling",
             "finish": "write"}
    return "  ".join(f"{names[k]} {v * 1000:.0f}" for k, v in p.items())


def render_rows(results: Json) -> dict[str, Json]:
    rows = {}
    for result in (results.get("render") or {}).values():
        for row in result.get("result", {}).get("rows", []):
            rows[row["key"]] = row
    return rows


def targets(rows: dict[str, Json]) -> list[Json]:
    """The issue's three targets on the medians; each says whether it is met and by how
    much (the ratio against its limit)."""
    out = []

    def ratio(a: str, b: str) -> float | None:
        if a in rows and b in rows:
            return rows[a]["median_s"] / rows[b]["median_s"]
        return None

    def add(name: str, value: float | None, limit: float, at_most: bool, unit: str) -> None:
        if value is None:
            out.append({"target": name, "met": None, "text": "not measured"})
            return
        met = value <= limit if at_most else value >= limit
        margin = limit / value if at_most else value / limit
        text = (f"{value:.2f}{unit} (limit {'≤' if at_most else '≥'} {limit:g}{unit}): "
                f"{'MET' if met else 'MISSED'}, "
                + (f"{margin:.2f}× inside the limit" if met else
                   f"{1 / margin:.2f}× over the limit" if at_most else
                   f"{1 / margin:.2f}× short of it"))
        out.append({"target": name, "value": value, "limit": limit, "met": met, "text": text})

    add("GL look / fair floor (constant Emission, emission sampling off; 8 lights)",
        ratio("gl", "emission_no_emission_sampling"), FAIR_FLOOR_LIMIT, True, "×")
    add("GL look / old floor (emission sampling Auto; for the history)", ratio("gl", "emission"),
        FLOOR_LIMIT, True, "×")
    add("GL look / Workbench", ratio("gl", "workbench"), 1.0, True, "×")
    add("Cycles physically based (128 spp) / GL look", ratio("pbr", "gl"), PBR_LIMIT, False,
        "×")
    for what_if, floor, name in (
            ("gl_no_emission_sampling", "emission", "what-if: GL with Emission Sampling None "
             "/ floor"),
            ("gl_no_emission_sampling", "emission_no_emission_sampling",
             "what-if: GL with Emission Sampling None / strict floor (also None)"),
            ("gl_no_emission_sampling", "workbench", "what-if: GL with Emission Sampling "
             "None / Workbench")):
        value = ratio(what_if, floor)
        if value is not None:
            out.append({"target": name, "value": value, "met": None,
                        "text": f"{value:.2f}×"})
    return out


def _compile(row: Json) -> str:
    """first − median(unchanged), or 'below noise' when the first render is inside the
    later renders' spread."""
    if not row["compile_measurable"]:
        return "below noise"
    return _ms(row["compile_estimate_s"])


def _nodes(row: Json) -> str:
    if row["nodes_min"] == row["nodes_max"]:
        return f"{row['nodes_min']}"
    return f"{row['nodes']:.0f} [{row['nodes_min']}–{row['nodes_max']}]"


def print_render(results: Json) -> None:
    render = results.get("render")
    if not render:
        return
    print("\n== 2. Render: 15 spheres, 480×270, 8 lights (3 point, 3 spot, 2 sun; specular, "
          "attenuation) ==")
    for variant, result in render.items():
        _failed(f"render: {variant}", result)
    rows = render_rows(results)
    gl = rows.get("gl", {}).get("median_s")
    print(f"{'render':<58}{'median [min–max]':>26}{'first':>15}{'÷ GL':>7}"
          f"{'Cycles mem':>12}")
    for row in rows.values():
        memory = f"{row['cycles_peak_mb']:.0f} MB" if row.get("cycles_peak_mb") else "—"
        relative = f"{row['median_s'] / gl:.2f}" if gl else "—"
        first = _ms(row["first_s"]) + (f" ({row['first_note']})" if "first_note" in row else "")
        print(f"{row['label']:<58}{_timing(row):>26}{first:>15}{relative:>7}{memory:>12}")
    if "gl" in rows:
        print(f"nodes per material (GL look, per pixel): {_nodes(rows['gl'])}"
              + (f"; GOURAUD: {_nodes(rows['gl_gouraud'])} (the lighting runs in the "
                 "Geometry Nodes modifier)" if "gl_gouraud" in rows else ""))
    if "gl_no_emission_sampling" in rows:
        print("image with Emission Sampling None against as applied: max difference "
              f"{rows['gl_no_emission_sampling']['max_difference_to_as_applied']:.3g} "
              "(8-bit PNG, 0 = the same image)")
    print("Cycles phases (median ms; from Cycles' status messages; 'depsgraph' is Blender's "
          "evaluation before Cycles syncs):")
    for row in rows.values():
        if row.get("phases"):
            print(f"  {row['key']:<32} {_phase_line(row)}")
    for variant, result in render.items():
        if "error" not in result:
            print(f"  memory render:{variant}: {_memory(result)}")
    print("targets (medians):")
    for target in targets(rows):
        print(f"  {target['target']}: {target['text']}")


def print_lights(results: Json) -> None:
    lights = results.get("lights")
    if lights:
        print("\n== 3. Cycles render time against the number of lights (15 spheres, 480×270, "
              "1 spp; lights cycle 3 point, 3 spot, 2 sun) ==")
        print(f"{'lights':>6}{'nodes/material':>20}{'apply':>9}{'render median [min–max]':>28}"
              f"{'depsgraph':>11}{'light tree':>12}{'sampling':>10}{'RSS':>9}")
        xs, ys = [], []
        for count, result in lights.items():
            if _failed(f"lights: {count}", result):
                continue
            row = result["result"]
            p = row["phases"]
            xs.append(int(count))
            ys.append(row["median_s"])
            print(f"{count:>6}{_nodes(row):>20}{_ms(row['apply_s']):>9}{_timing(row):>28}"
                  f"{_ms(p['before_sync']):>11}{_ms(p['lights']):>12}{_ms(p['sampling']):>10}"
                  f"{result['memory']['rss_max_mb']:>6.0f} MB")
        if len(xs) >= 2:
            fit = linear_fit(xs, ys)
            results["lights_fit"] = fit
            print(f"linear fit: {_ms(fit['intercept_s'])} + {fit['slope_s_per_light'] * 1000:.1f}"
                  f" ms per light (R² {fit['r2']:.3f}; each light adds "
                  f"{fit['slope_s_per_light'] / ys[0]:.1%} of the 1-light time)")
    eevee = results.get("eevee")
    if eevee is not None and not _failed("3b. EEVEE against the number of lights", eevee):
        data = eevee["result"]
        warm = data["warmup"]
        print(f"\n== 3b. EEVEE ({data['engine']}, 1 sample): shader compile + render against "
              "the number of lights ==")
        print("Mesa's on-disk shader cache off (every compile is cold); engine warm-up (GL "
              "context + EEVEE's shaders, plain emission): first render "
              f"{_ms(warm['engine_first_s'])}, second {_ms(warm['emission_second_s'])}")
        print(f"{'lights':>6}{'nodes/material':>20}{'first':>9}{'compile≈':>13}"
              f"{'unchanged':>26}{'light moved':>26}{'colour edited':>26}"
              f"{'shadows off':>26}")
        for row in data["rows"]:
            print(f"{row['lights']:>6}{_nodes(row):>20}{_ms(row['first_s']):>9}"
                  f"{_compile(row):>13}{_timing(row['unchanged']):>26}"
                  f"{_timing(row['moved']):>26}{_timing(row['recoloured']):>26}"
                  f"{_timing(row['shadows_off']):>26}")
        for row in data["rows"]:
            same = row["unchanged"]["median_s"]
            print(f"  {row['lights']:>2} lights: moved/unchanged "
                  f"{row['moved']['median_s'] / same:.2f}, colour/unchanged "
                  f"{row['recoloured']['median_s'] / same:.2f}, first/unchanged "
                  f"{row['first_s'] / same:.1f} → "
                  f"{'RECOMPILES' if row['moved_recompiles'] else 'no recompile'} on a light "
                  f"move, {'RECOMPILES' if row['recoloured_recompiles'] else 'no recompile'} "
                  "on a colour edit")
        if len(data["rows"]) >= 2:
            xs = [row["lights"] for row in data["rows"]]
            for key, title in (("first", "first render (compile + render)"),
                               ("unchanged", "render, nothing changed")):
                ys = [row["first_s"] if key == "first" else row["unchanged"]["median_s"]
                      for row in data["rows"]]
                fit = results.setdefault("eevee_fit", {})[key] = linear_fit(xs, ys)
                print(f"linear fit, {title}: {_ms(fit['intercept_s'])} + "
                      f"{fit['slope_s_per_light'] * 1000:.0f} ms per light "
                      f"(R² {fit['r2']:.3f})")
        print(f"memory: {_memory(eevee)}")


def print_prune(results: Json) -> None:
    result = results.get("prune")
    if result is None or _failed("4. Pruned against full trees", result):
        return
    rows = result["result"]["rows"]
    print("\n== 4. Pruned against full trees: 15 diffuse-only spheres, 8 directional lights, "
          "480×270, Cycles 1 spp ==")
    for row in rows:
        print(f"  {'pruned' if row['prune'] else 'full  '} {_nodes(row):>5} nodes  "
              f"{_timing(row):>26}  sampling {_ms(row['phases']['sampling'])}")
    pruned, full = rows
    print(f"  full/pruned: nodes {full['nodes'] / pruned['nodes']:.1f}×, render "
          f"{full['median_s'] / pruned['median_s']:.2f}×, sampling "
          f"{full['phases']['sampling'] / max(pruned['phases']['sampling'], 1e-9):.2f}×")
    eevee = results.get("prune_eevee")
    if eevee is not None and not _failed("4b. EEVEE pruned against full", eevee):
        rows = eevee["result"]["rows"]
        for row in rows:
            print(f"  EEVEE {'pruned' if row['prune'] else 'full  '}: first render "
                  f"{_ms(row['first_s'])} (compile ≈ {_compile(row)}), "
                  f"then {_timing(row['unchanged'])}")
        pruned, full = rows
        if pruned["compile_measurable"] and full["compile_measurable"]:
            print(f"  EEVEE compile full/pruned: "
                  f"{full['compile_estimate_s'] / pruned['compile_estimate_s']:.2f}×")


def print_vertex(results: Json) -> None:
    result = results.get("vertex")
    if result is None or _failed("5. Per-vertex shading", result):
        return
    data = result["result"]
    n, g, f = data["numpy"], data["gouraud"], data["flat"]
    print("\n== 5. Per-vertex shading, 8 lights (3 point, 3 spot, 2 sun; Blinn specular) ==")
    print(f"  numpy (1 core) {n['vertices']:,} vertices: {_timing(n)} → "
          f"{n['vertex_lights_per_s'] / 1e6:.1f} M vertex·lights/s")
    print(f"  Geometry Nodes GOURAUD {g['vertices']:,} vertices ({g['corners']:,} corners): "
          f"{_timing(g)} → {g['s_per_million_element_lights'] * 1000:.1f} ms per M "
          "vertex·lights")
    print(f"  Geometry Nodes FLAT {f['faces']:,} faces: {_timing(f)} → "
          f"{f['s_per_million_element_lights'] * 1000:.1f} ms per M face·lights")
    print(f"  memory: {_memory(result)}")


def print_apply(results: Json) -> None:
    result = results.get("apply")
    if result is None or _failed("6. Apply and live updates", result):
        return
    d = result["result"]
    print(f"\n== 6. Apply and live updates: {d['objects']:,} objects, {d['materials']} "
          f"materials, {d['lights']} lights ({d['model_groups']} shared model groups) ==")
    print(f"  bpy.ops.gl_lighting.apply()            {_timing(d['apply'])}   "
          f"(Python peak {d['tracemalloc_apply_peak_mb']:.1f} MB)")
    print(f"  light added: view_layer.update()       {_timing(d['light_added'])}   (add-on "
          f"rebuilds: {'yes' if d['light_added_rebuilt'] else 'NO'}; Python peak "
          f"{d['tracemalloc_light_added_peak_mb']:.1f} MB)")
    print(f"    then the next update (new trees)     {_timing(d['light_added_next_update'])}")
    print(f"  light removed: view_layer.update()     {_timing(d['light_removed'])}")
    print(f"  light moved: view_layer.update()       {_timing(d['light_moved'])}   (CPU "
          f"{_ms(d['light_moved_cpu']['median_s'])})")
    print(f"  memory: {_memory(result)}")
    for key, title in (("profile_apply", "apply"), ("profile_light_added", "light added")):
        print(f"  profile of {title} (cProfile, untimed run; the full lists are in the JSON):")
        seen = set()
        for row in d[key]["by_cumulative"][5:13] + d[key]["by_own"][:8]:
            if row["function"] in seen:
                continue
            seen.add(row["function"])
            print(f"    {row['cumulative_s'] * 1000:>8.0f} ms cumulative "
                  f"{row['own_s'] * 1000:>7.0f} ms own {row['calls']:>7} calls  "
                  f"{row['function']}")


def print_tolerance(results: Json) -> None:
    result = results.get("tolerance")
    if result is None or _failed("7. Speed against error (tolerance)", result):
        return
    d = result["result"]
    print(f"\n== 7. Speed against error: {d['objects']} spheres, {d['lights']} spot lights "
          "(8 × 4 grid, 1.5 above, cutoff 85°, exponent 16, k_q 0.25), each sphere between "
          "two; exact Cycles render (1 spp at pixel centres, Gaussian 0.01), 480×270 ==")
    if not d["available"]:
        print("  scene.gl_lighting.tolerance: not available in this add-on (exact tree only)")
    print(f"{'tolerance':>11}{'lights/mat.':>14}{'nodes/mat.':>18}{'build':>9}"
          f"{'render median [min–max]':>28}{'÷ exact':>9}{'max error':>11}  check")
    exact = d["rows"][0]["median_s"]
    for row in d["rows"]:
        t = row["tolerance"]
        name = "0 (exact)" if t == 0 else f"1/{round(1 / t)}"
        lights = (f"{row['lights_mean']:.1f} [{row['lights_min']}–{row['lights_max']}]"
                  if "lights_mean" in row else "?")
        check = ("PASS" if row["pass"] else "FAIL") + (
            " (exact tree rendered twice: the comparison's noise floor)" if t == 0 else
            f" (error {'<' if row['pass'] else '≥'} tolerance {t:.2e})")
        print(f"{name:>11}{lights:>14}{_nodes(row):>18}{_ms(row['build_s']):>9}"
              f"{_timing(row):>28}{row['median_s'] / exact:>9.2f}{row['max_error']:>11.2e}"
              f"  {check}")
    print(f"  (brightest pixel {d['max_pixel_value']:.3f}; 'build' is apply at 0, then the "
          "rebuild that setting the tolerance triggers)")


def print_header(header: Json, config: Config) -> None:
    m = header["machine"]
    print(f"# GL Lighting benchmark — {m['date']} — git {m['git'] or '?'}")
    def load(values) -> str:
        return " ".join(f"{x:.2f}" for x in values)

    print(f"# machine: {m['cpu']}, {m['cores']} cores ({m['usable_cores']} usable), "
          f"{m['system']}; load average at start {load(m['load_average_start'])}, at end "
          f"{load(header.get('load_average_end', ()))}")
    print(f"# bpy {header.get('bpy', '?')}, Python {m['python']}; tolerance setting "
          f"{'available' if header.get('tolerance_available') else 'not available'}")
    print(f"# {config.repeats} timed runs per measurement after one untimed warm-up (first); "
          f"median [min–max] of wall time{'; --quick' if config.quick else ''}. Each section "
          "ran in its own Blender process (logs: "
          f"{header.get('logs')}); a load average well above 0 means the numbers are noisy.")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description="GL Lighting benchmark: nodes per material, render time against the "
                    "issue's targets, growth with the number of lights (Cycles, EEVEE), pruned "
                    "against full trees, per-vertex shading, apply/update times, memory, and "
                    "speed against error (scene.gl_lighting.tolerance). Writes --out as JSON "
                    "and each section's Blender log beside it.")
    parser.add_argument("--quick", action="store_true",
                        help="2 runs each, fewer EEVEE light counts and a 250k-vertex grid "
                             "(for development; the same scenes otherwise)")
    parser.add_argument("--repeats", type=int, default=None,
                        help="timed runs per measurement (default 5, --quick 2)")
    parser.add_argument("--no-eevee", action="store_true", help="skip the EEVEE measurements")
    parser.add_argument("--only", nargs="+", choices=SECTIONS, default=list(SECTIONS),
                        metavar="SECTION", help=f"run only these sections: {', '.join(SECTIONS)}")
    parser.add_argument("--out", type=Path, default=Path("out/benchmark.json"))
    parser.add_argument("--job", help=argparse.SUPPRESS)
    parser.add_argument("--job-args", default="{}", help=argparse.SUPPRESS)
    parser.add_argument("--job-out", type=Path, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.job:
        run_job(args.job, json.loads(args.job_args), args.job_out)
        return 0
    if args.repeats is not None and args.repeats < 1:
        parser.error("--repeats must be at least 1")

    config = Config.make(args.quick, args.repeats, not args.no_eevee)
    out = args.out if args.out.is_absolute() else Path.cwd() / args.out
    logs = out.with_suffix(".logs")
    logs.mkdir(parents=True, exist_ok=True)
    run = Runner(config, logs)
    header: Json = {"machine": machine(), "config": asdict(config), "logs": str(logs)}
    info_result = run("info", timeout=600)
    if "error" in info_result:
        print(f"benchmark: cannot start Blender with the add-on: {info_result['error']}\n"
              f"log: {info_result['log']}", file=sys.stderr)
        return 1
    header.update(bpy=info_result["result"]["bpy"],
                  tolerance_available=info_result["result"]["tolerance_available"])
    results = plan(config, set(args.only), run)
    header["load_average_end"] = os.getloadavg()
    header["total_s"] = time.perf_counter() - run.started

    print_header(header, config)
    if "nodes" in results:
        print_nodes(results["nodes"])
    print_render(results)
    print_lights(results)
    print_prune(results)
    print_vertex(results)
    print_apply(results)
    print_tolerance(results)
    bench_scaling.print_scaling(results)
    print(f"\ntotal {header['total_s']:.0f} s")

    document = {"header": header, "targets": targets(render_rows(results)),
                "results": results}
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(document, indent=1))
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
