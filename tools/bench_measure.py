"""What every benchmark job shares: timing statistics, memory, the job registry,
Cycles' phases from its status messages, render and node-count helpers."""

from __future__ import annotations

import resource
import statistics
import time
from collections.abc import Callable, Sequence
from pathlib import Path

from bench_config import Json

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


# ======================================================================================
# Jobs: run inside a fresh Blender process (``--job NAME``)
# ======================================================================================

JOBS: dict[str, Callable[..., Json]] = {}


def job(function: Callable[..., Json]) -> Callable[..., Json]:
    JOBS[function.__name__] = function
    return function




def bpy_module():
    import bpy

    return bpy


class Stages:
    """Cycles' status messages during one render, with their times (render_stats)."""

    def __init__(self) -> None:
        self.events: list[tuple[float, str]] = []

    def __call__(self, text, *_args) -> None:
        self.events.append((time.perf_counter(), str(text)))

    def __enter__(self) -> Stages:
        bpy_module().app.handlers.render_stats.append(self)
        return self

    def __exit__(self, *_exc) -> None:
        handlers = bpy_module().app.handlers.render_stats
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
    bpy = bpy_module()
    scene.render.filepath = str(path)
    # Setting the path is an edit of the scene: evaluate it before the clock starts, or the
    # render operator's own depsgraph update would run the add-on's edit handler (the live
    # sync's check) inside the timing, a cost of editing that no F12 render pays.
    bpy.context.view_layer.update()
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


def _nested_groups(tree) -> list:
    """Every group a tree uses, at any depth: the light sources sit in the model group's
    chunks of 8 ("GL Sum · …"), not in the model group itself."""
    found, stack = {}, [tree]
    while stack:
        for node in stack.pop().nodes:
            inner = node.node_tree if node.type == "GROUP" else None
            if inner is not None and inner.name not in found:
                found[inner.name] = inner
                stack.append(inner)
    return list(found.values())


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
            lights.append(len({tree.name for tree in _nested_groups(group)
                               if tree.name.startswith(LIGHT_GROUP_PREFIX)}))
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
    bpy = bpy_module()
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
    bpy = bpy_module()
    scene = bpy.context.scene
    return {"bpy": bpy.app.version_string, "build_hash": bpy.app.build_hash.decode(),
            "tolerance_available": hasattr(scene.gl_lighting, "tolerance"),
            "cycles_threads": "all cores (Blender default)"}


def read_pixels(path: Path):
    """RGB of a rendered file as float32 (EXR: the scene-linear values themselves)."""
    import numpy as np

    bpy = bpy_module()
    image = bpy.data.images.load(str(path), check_existing=False)
    try:
        pixels = np.empty(len(image.pixels), dtype=np.float32)
        image.pixels.foreach_get(pixels)
        return pixels.reshape(image.size[1], image.size[0], image.channels)[..., :3].copy()
    finally:
        bpy.data.images.remove(image)
