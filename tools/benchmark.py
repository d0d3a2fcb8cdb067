"""GL Lighting benchmark: node counts, render time against the floor (constant emission),
Workbench and a physically based render, growth with the number of lights (Cycles, EEVEE),
pruned against full trees, per-vertex shading, apply/update times, memory, and speed
against error with ``scene.gl_lighting.tolerance``. Prints tables and writes them as JSON,
and each section that ran as its own section of docs/numbers.md (``--no-numbers``: not).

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
import subprocess
import sys
import tempfile
import time
import traceback
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path

import bench_scaling  # a sibling module: this file runs as a script from tools/
import bench_sections  # noqa: F401  (registers every section's job)
import numbers_doc
from bench_config import ROOT, SECTION_TITLES, SECTIONS, TOLERANCES, Config, Json
from bench_measure import JOBS, bpy_module, rss_mb
from bench_print import (
    print_apply,
    print_eevee,
    print_header,
    print_lights,
    print_method,
    print_nodes,
    print_prune,
    print_render,
    print_tolerance,
    print_vertex,
    render_rows,
    targets,
)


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
    result["bpy"] = bpy_module().app.version_string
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


@dataclass
class Measured:
    keys: tuple[str, ...]  # the section's entries in the results
    window: numbers_doc.Window

    def failed(self, results: Json) -> bool:
        """A job of the section failed: its old numbers stay in numbers.md."""
        for key in self.keys:
            result = results[key]
            jobs = [result] if "process_s" in result else list(result.values())
            if any("error" in job for job in jobs):
                return True
        return False


def plan(config: Config, only: set[str], run: Runner) -> tuple[Json, dict[str, Measured]]:
    """Run the chosen sections; their results, and for each section the results' keys and
    the window it ran in (for its section of numbers.md)."""
    r = config.repeats
    results: Json = {}
    measured: dict[str, Measured] = {}

    def measure(section: str, **calls: Callable[[], Json]) -> None:
        if section not in only:
            return
        window = numbers_doc.Window()
        for key, call in calls.items():
            results[key] = call()
        measured[section] = Measured(tuple(calls), window.close())

    measure("nodes", nodes=lambda: run("nodes"))
    measure("render", render=lambda: {
        v: run("render", label=f"render:{v}", variant=v, repeats=r,
               pbr_samples=config.pbr_samples)
        for v in ("gl", "emission", "workbench", "pbr")})
    measure("lights", lights=lambda: {
        str(n): run("lights_cycles", label=f"lights:cycles-{n}", count=n, repeats=r)
        for n in config.light_counts})
    if config.eevee:
        measure("eevee", eevee=lambda: run("eevee", cold_gl_shaders=True,
                                           counts=list(config.eevee_counts), repeats=r))
    eevee_prune: dict[str, Callable[[], Json]] = {"prune_eevee": lambda: run(
        "prune_eevee", cold_gl_shaders=True, repeats=r)} if config.eevee else {}
    measure("prune", prune=lambda: run("prune", repeats=r), **eevee_prune)
    measure("vertex", vertex=lambda: run("vertex", vertices=config.vertices, lights=8,
                                         repeats=r))
    measure("apply", apply=lambda: run("apply", objects=config.apply_objects,
                                       materials=config.apply_materials, lights=8, repeats=r))
    measure("tolerance", tolerance=lambda: run("tolerance", repeats=r,
                                               tolerances=list(TOLERANCES)))
    measure("scaling", scaling=lambda: {
        f"{o}/{m}/{n}": run("scaling", label=f"scaling:{o}-{m}-{n}", objects=o, materials=m,
                            lights=n)
        for o, m, n in bench_scaling.POINTS})
    return results, measured


PRINTERS: dict[str, Callable[[Json], None]] = {
    "nodes": lambda results: print_nodes(results["nodes"]), "render": print_render,
    "lights": print_lights, "eevee": print_eevee, "prune": print_prune,
    "vertex": print_vertex, "apply": print_apply, "tolerance": print_tolerance,
    "scaling": bench_scaling.print_scaling}


def report(results: Json, measured: dict[str, Measured], config: Config, bpy: str,
           numbers: Path | None) -> None:
    """Print each section's tables, and write each that ran to the end as its section of
    numbers.md."""
    for section, done in measured.items():
        with numbers_doc.captured() as printed:
            print_method(config)
            PRINTERS[section](results)
        if done.failed(results):
            print(f"numbers: '{section}' failed: its section of numbers.md is left as it was",
                  file=sys.stderr)
            continue
        numbers_doc.write(numbers, numbers_doc.Section(
            f"bench-{section}", SECTION_TITLES[section], done.window, bpy=bpy,
            body=printed.getvalue(),
            after=tuple(f"bench-{s}" for s in SECTIONS[:SECTIONS.index(section)])))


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
    numbers_doc.add_arguments(parser)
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
    header: Json = {"machine": numbers_doc.machine(), "config": asdict(config), "logs": str(logs)}
    info_result = run("info", timeout=600)
    if "error" in info_result:
        print(f"benchmark: cannot start Blender with the add-on: {info_result['error']}\n"
              f"log: {info_result['log']}", file=sys.stderr)
        return 1
    header.update(bpy=info_result["result"]["bpy"],
                  tolerance_available=info_result["result"]["tolerance_available"])
    results, measured = plan(config, set(args.only), run)
    header["load_average_end"] = os.getloadavg()
    header["total_s"] = time.perf_counter() - run.started

    print_header(header)
    report(results, measured, config, header["bpy"], numbers_doc.target(args))
    print(f"\ntotal {header['total_s']:.0f} s")

    document = {"header": header, "targets": targets(render_rows(results)),
                "results": results}
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(document, indent=1))
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
