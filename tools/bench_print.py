"""The benchmark's tables: one printer per section, and the targets."""

from __future__ import annotations

from bench_config import FAIR_FLOOR_LIMIT, FLOOR_LIMIT, PBR_LIMIT, Config, Json
from bench_measure import linear_fit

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


def print_eevee(results: Json) -> None:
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


def print_header(header: Json) -> None:
    m = header["machine"]
    print(f"# GL Lighting benchmark — {m['date']} — git {m['git'] or '?'}")
    def load(values) -> str:
        return " ".join(f"{x:.2f}" for x in values)

    print(f"# machine: {m['cpu']}, {m['cores']} cores ({m['usable_cores']} usable), "
          f"{m['system']}; load average at start {load(m['load_average_start'])}, at end "
          f"{load(header.get('load_average_end', ()))}")
    print(f"# bpy {header.get('bpy', '?')}, Python {m['python']}; tolerance setting "
          f"{'available' if header.get('tolerance_available') else 'not available'}; "
          f"Blender logs: {header.get('logs')}")


def print_method(config: Config) -> None:
    print(f"# {config.repeats} timed runs per measurement after one untimed warm-up (first); "
          f"median [min–max] of wall time{'; --quick' if config.quick else ''}. Each section "
          "ran in its own Blender process; a load average well above 0 means the numbers are "
          "noisy.")
