"""``report.json`` and ``report.html`` of a comparison, rewritten after every render so they
always describe what has finished.

The JSON holds one entry per render (``renders``) with its time and its error against the
converged Cycles reference, the GL look's speed-up over Cycles at each sample count, the
material and light mapping used, and what was skipped or went wrong. The HTML shows the
same with the pictures and an inline SVG plot of render time against RMSE.
"""

from __future__ import annotations

import html
import json
import os
from dataclasses import asdict

import bpy

from ...node_groups.equation import physical
from . import images, metrics, svg_plot
from .records import RenderResult, Snapshot

JSON, HTML, SHEET = "report.json", "report.html", "sheet.png"
VERSION = 1


def _speedups(results: tuple[RenderResult, ...]) -> list[dict]:
    ladder = [r for r in results if r.role == "noise"]
    return [{"gl": g.name, "engine": g.engine, "cycles_samples": c.samples,
             "cycles_seconds": c.seconds, "gl_seconds": g.seconds,
             "speedup": c.seconds / max(g.seconds, 1e-9)}
            for g in results if g.role == "model" for c in ladder]


def _break_even(results: tuple[RenderResult, ...]) -> list[dict]:
    """For each GL render: the fewest Cycles samples whose noise is no larger than the GL
    look's model difference (None: none of the ladder gets there)."""
    ladder = sorted((r for r in results if r.role == "noise"), key=lambda r: r.samples)
    found = []
    for g in (r for r in results if r.role == "model"):
        match = next((c for c in ladder if c.rmse <= g.rmse), None)
        found.append({"gl": g.name, "cycles_samples": match.samples if match else None,
                      "cycles_seconds": match.seconds if match else None})
    return found


def summary(snapshot: Snapshot) -> dict:
    reference = next((r for r in snapshot.results if r.role == "reference"), None)
    return {
        "version": VERSION,
        "status": snapshot.status,
        "message": snapshot.message,
        "scene": snapshot.scene,
        "blender": bpy.app.version_string,
        "resolution": list(snapshot.resolution),
        "reference": reference.name if reference else None,
        "settings": snapshot.settings,
        "metric_notes": {
            "rmse": "root mean square of the linear RGB difference over every pixel",
            "psnr": f"20·log10(1/rmse) dB, capped at {metrics.PSNR_CAP:g} for equal images",
            "max_rel": f"largest |render − reference| / max(|reference|, {metrics.REL_FLOOR:g})"
                       " over pixels both renders cover (alpha ≥ "
                       f"{metrics.COVERED_ALPHA:g})",
            "seconds": "wall time of the render alone (prepare_seconds: switching the scene "
                       "to it first, e.g. rebuilding the GL look)",
        },
        "renders": [asdict(r) for r in snapshot.results],
        "speedups": _speedups(snapshot.results),
        "break_even": _break_even(snapshot.results),
        "mapping": {"notes": list(physical.MAPPING_NOTES),
                    "materials": list(snapshot.material_mapping),
                    "lights": list(snapshot.light_mapping)},
        "skipped": [asdict(s) for s in snapshot.skipped],
        "warnings": list(snapshot.warnings),
        "total_seconds": snapshot.seconds,
        "files": {"sheet": SHEET if snapshot.sheet_written else None,
                  "html": HTML},
    }


def _atomic_write(path, text: str) -> None:
    """Write through a temporary file, so a reader (or a crash) never sees half a report."""
    temporary = path.with_name(f".{path.name}.tmp")
    temporary.write_text(text, encoding="utf-8")
    os.replace(temporary, path)


def write(snapshot: Snapshot) -> dict:
    data = summary(snapshot)
    _atomic_write(snapshot.out / JSON, json.dumps(data, indent=2, allow_nan=False))
    _atomic_write(snapshot.out / HTML, render_html(data))
    return data


# --- HTML ---------------------------------------------------------------------------------

_STYLE = """
body{font:14px/1.45 system-ui,sans-serif;margin:24px auto;max-width:1180px;color:#222}
h1{font-size:22px}h2{font-size:17px;margin-top:28px}
table{border-collapse:collapse;margin:8px 0}td,th{padding:3px 9px;border-bottom:1px solid #ddd;
text-align:right}th{background:#f4f4f4}td:first-child,th:first-child{text-align:left}
.bad{color:#b00}.note{color:#555}figure{display:inline-block;margin:6px;vertical-align:top}
figcaption{font-size:12px;color:#444}img{image-rendering:pixelated;max-width:100%}
code{background:#f4f4f4;padding:0 3px}
"""


def _e(value) -> str:
    return html.escape(str(value))


def _num(value, digits: int = 3) -> str:
    if value is None:
        return "–"
    if isinstance(value, int):
        return str(value)
    if value == 0:
        return "0"
    if abs(value) >= 1e4 or abs(value) < 1e-3:
        return f"{value:.{digits - 1}e}"
    return f"{value:.{digits}g}" if abs(value) < 1 else f"{value:.{digits}f}".rstrip("0") \
        .rstrip(".")


def _table(header: list[str], rows: list[list[str]]) -> str:
    head = "".join(f"<th>{_e(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{c}</td>" for c in row) + "</tr>" for row in rows)
    return f"<table><tr>{head}</tr>{body}</table>"


def _renders_table(renders: list[dict]) -> str:
    rows = [[f'<a href="{_e(r["exr"])}">{_e(r["name"])}</a>', _e(r["engine"].title()),
             _e(r["look"]), _e(r["role"]), str(r["samples"]), _num(r["seconds"]),
             _num(r["rmse"], 4), f'{r["psnr"]:.1f}', _num(r["max_abs"]),
             _num(r["mean_abs"]), _num(r["max_rel"]),
             f'<span class="bad">{r["nonfinite"]}</span>' if r["nonfinite"] else "0"]
            for r in renders]
    return _table(["render", "engine", "look", "error kind", "samples", "seconds", "RMSE",
                   "PSNR dB", "max |Δ|", "mean |Δ|", "max rel.", "non-finite"], rows)


def _speedup_table(data: dict) -> str:
    speedups = data["speedups"]
    if not speedups:
        return "<p class=note>No GL render and Cycles ladder to compare yet.</p>"
    gl_names = list(dict.fromkeys(s["gl"] for s in speedups))
    samples = sorted({s["cycles_samples"] for s in speedups})
    lookup = {(s["gl"], s["cycles_samples"]): s["speedup"] for s in speedups}
    rows = [[_e(name)] + [f"{lookup[(name, n)]:.1f}×" for n in samples] for name in gl_names]
    return _table(["GL look", *(f"Cycles {n} spp" for n in samples)], rows)


def _summary_sentences(data: dict) -> str:
    renders = data["renders"]
    ladder = sorted((r for r in renders if r["role"] == "noise"), key=lambda r: r["samples"])
    gl = [r for r in renders if r["role"] == "model" and r["engine"] == "CYCLES"]
    if not ladder or not gl:
        return ""
    best = min(gl, key=lambda r: r["rmse"])
    top = ladder[-1]
    lines = [
        f"The GL look ({_e(best['label'])}) renders in {_num(best['seconds'])} s, "
        f"{top['seconds'] / max(best['seconds'], 1e-9):.1f}× faster than Cycles at "
        f"{top['samples']} samples ({_num(top['seconds'])} s).",
        f"Its model difference to the converged reference is RMSE {_num(best['rmse'], 4)}; "
        f"Cycles' own noise is RMSE {_num(ladder[0]['rmse'], 4)} at {ladder[0]['samples']} "
        f"sample(s) and {_num(top['rmse'], 4)} at {top['samples']}.",
    ]
    even = next((b for b in data["break_even"] if b["gl"] == best["name"]), None)
    if even and even["cycles_samples"]:
        lines.append(f"Cycles matches that error from {even['cycles_samples']} samples "
                     f"({_num(even['cycles_seconds'])} s) on.")
    elif even:
        lines.append("No Cycles render of the ladder is noisier than the GL look differs: "
                     "the GL look's error is model difference, larger than the noise at "
                     f"{ladder[0]['samples']} sample(s).")
    return "<p>" + " ".join(lines) + "</p>"


def _figures(renders: list[dict]) -> str:
    parts = []
    for r in renders:
        caption = f"{_e(r['label'])} · {_num(r['seconds'])} s · RMSE {_num(r['rmse'], 4)}"
        figure = f'<figure><img src="{_e(r["png"])}" alt="{_e(r["name"])}">' \
                 f"<figcaption>{caption}</figcaption></figure>"
        if r.get("heatmap"):
            scale = images.format_scale(r["heatmap_max"])
            figure += (f'<figure><img src="{_e(r["heatmap"])}" alt="{_e(r["name"])} '
                       f'difference"><figcaption>|Δ| against the reference, 0 … {scale}'
                       "</figcaption></figure>")
        parts.append(f"<div>{figure}</div>")
    return "".join(parts)


def render_html(data: dict) -> str:
    renders = data["renders"]
    noise = [r for r in renders if r["role"] == "noise"]
    model = [r for r in renders if r["role"] in ("model", "engine")]
    status = data["status"]
    status_html = _e(status) if status in ("completed", "running") else \
        f'<span class="bad">{_e(status)}: {_e(data["message"])}</span>'
    settings = data["settings"]
    parts = [
        "<!DOCTYPE html><html><head><meta charset='utf-8'>",
        f"<title>GL look against Cycles: {_e(data['scene'])}</title><style>{_STYLE}</style>"
        "</head><body>",
        f"<h1>GL look against Cycles · {_e(data['scene'])}</h1>",
        f"<p>Status: {status_html} · {len(renders)} render(s) · "
        f"{data['resolution'][0]}×{data['resolution'][1]} pixels · Blender "
        f"{_e(data['blender'])} · {_num(data['total_seconds'])} s in all. Reference: "
        f"<code>{_e(data['reference'])}</code>.</p>",
        _summary_sentences(data),
        "<h2>Render time against error</h2>",
        svg_plot.plot(renders),
        "<p class=note>Cycles' error is noise: its render against its own converged "
        "reference. The GL look's error is model difference: the fixed-function equation "
        "against the physically based one, rendered noise-free. Both axes are "
        "logarithmic.</p>",
        "<h2>Speed-up of the GL look over Cycles</h2>", _speedup_table(data),
        "<h2>Noise: Cycles against its converged reference</h2>", _renders_table(noise),
        "<h2>Model difference: the GL look against the reference</h2>",
        _renders_table(model),
    ]
    if data["files"]["sheet"]:
        parts += ["<h2>All renders</h2>", f'<img src="{_e(data["files"]["sheet"])}" '
                  'alt="sheet of all renders">']
    parts += ["<h2>Renders and differences</h2>", _figures(renders),
              "<h2>Every render</h2>", _renders_table(renders),
              "<h2>How the physically based side is made</h2><ul>"]
    parts += [f"<li>{_e(n)}</li>" for n in data["mapping"]["notes"]]
    parts.append("</ul>")
    lights = data["mapping"]["lights"]
    if lights:
        parts.append(_table(["light", "type", "mode", "colour", "power / strength"], [
            [_e(li["light"]), _e(li["type"]), _e(li["mode"]),
             ", ".join(_num(c) for c in li["color"]), _num(li["energy"])] for li in lights]))
    materials = [m for m in data["mapping"]["materials"] if "base_color" in m]
    if materials:
        parts.append(_table(["material", "Diffuse BSDF colour", "Glossy colour",
                             "Beckmann roughness", "emission"], [
            [_e(m["material"]), ", ".join(_num(c) for c in m["base_color"]),
             ", ".join(_num(c) for c in m["glossy_color"]), _num(m["roughness"]),
             ", ".join(_num(c) for c in m["emission"])] for m in materials]))
    parts.append(f"<p class=note>Settings: {_e(json.dumps(settings))}. "
                 "Metrics: " + "; ".join(f"{_e(k)}: {_e(v)}" for k, v in
                                        data["metric_notes"].items()) + ".</p>")
    if data["warnings"] or data["skipped"]:
        parts.append("<h2>Warnings</h2><ul>")
        parts += [f"<li>{_e(w)}</li>" for w in data["warnings"]]
        parts += [f"<li>skipped {_e(s['name'])}: {_e(s['reason'])}</li>"
                  for s in data["skipped"]]
        parts.append("</ul>")
    parts.append("</body></html>")
    return "\n".join(parts)
