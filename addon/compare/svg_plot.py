"""Render time against RMSE as an inline SVG (log-log), with no plotting package: the Cycles
ladder as a line through its sample counts, every GL render and EEVEE render as a marker."""

from __future__ import annotations

import html
import math

WIDTH, HEIGHT = 760, 440
LEFT, RIGHT, TOP, BOTTOM = 70, 200, 20, 50
FLOOR = 1e-7  # an RMSE of 0 (an exact render) is drawn on this line
SHAPES = {"FLAT": "square", "GOURAUD": "triangle", "PHONG": "circle", None: "diamond"}
COLORS = {"BLINN": "#d95f02", "PHONG": "#1b9e77", None: "#7570b3"}
LADDER_COLOR = "#2b6cb0"


def _decades(low: float, high: float) -> tuple[int, int]:
    return math.floor(math.log10(low)), math.ceil(math.log10(high))


def _marker(shape: str, x: float, y: float, color: str, hollow: bool, title: str = "") -> str:
    fill = "none" if hollow else color
    style = f'fill="{fill}" stroke="{color}" stroke-width="1.6"'
    inner = f"<title>{html.escape(title)}</title>" if title else ""
    if shape == "square":
        tag, geometry = "rect", f'x="{x - 5:.1f}" y="{y - 5:.1f}" width="10" height="10"'
    elif shape == "triangle":
        tag = "polygon"
        geometry = f'points="{x:.1f},{y - 6:.1f} {x - 6:.1f},{y + 5:.1f} {x + 6:.1f},{y + 5:.1f}"'
    elif shape == "diamond":
        tag = "polygon"
        geometry = (f'points="{x:.1f},{y - 6:.1f} {x - 6:.1f},{y:.1f} {x:.1f},{y + 6:.1f} '
                    f'{x + 6:.1f},{y:.1f}"')
    else:
        tag, geometry = "circle", f'cx="{x:.1f}" cy="{y:.1f}" r="5"'
    return f"<{tag} {geometry} {style}>{inner}</{tag}>"


def plot(renders: list[dict]) -> str:
    points = [r for r in renders if r["role"] != "reference" and r["seconds"] > 0]
    if not points:
        return "<p class=note>Nothing to plot yet.</p>"
    reference = next((r for r in renders if r["role"] == "reference" and r["seconds"] > 0),
                     None)
    xs = [r["seconds"] for r in points] + ([reference["seconds"]] if reference else [])
    ys = [max(r["rmse"], FLOOR) for r in points]
    x0, x1 = _decades(min(xs), max(xs))
    y0, y1 = _decades(min(ys), max(ys))
    x1, y1 = max(x1, x0 + 1), max(y1, y0 + 1)
    plot_w, plot_h = WIDTH - LEFT - RIGHT, HEIGHT - TOP - BOTTOM

    def px(seconds: float) -> float:
        return LEFT + (math.log10(seconds) - x0) / (x1 - x0) * plot_w

    def py(rmse: float) -> float:
        return TOP + (y1 - math.log10(max(rmse, FLOOR))) / (y1 - y0) * plot_h

    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" height="{HEIGHT}" '
           f'viewBox="0 0 {WIDTH} {HEIGHT}" font-family="sans-serif" font-size="11">',
           f'<rect x="{LEFT}" y="{TOP}" width="{plot_w}" height="{plot_h}" fill="#fafafa" '
           'stroke="#999"/>']
    for d in range(x0, x1 + 1):
        x = px(10.0 ** d)
        out.append(f'<line x1="{x:.1f}" y1="{TOP}" x2="{x:.1f}" y2="{TOP + plot_h}" '
                   'stroke="#e2e2e2"/>')
        out.append(f'<text x="{x:.1f}" y="{TOP + plot_h + 16}" text-anchor="middle">'
                   f'{10.0 ** d:g} s</text>')
    for d in range(y0, y1 + 1):
        y = py(10.0 ** d)
        out.append(f'<line x1="{LEFT}" y1="{y:.1f}" x2="{LEFT + plot_w}" y2="{y:.1f}" '
                   'stroke="#e2e2e2"/>')
        out.append(f'<text x="{LEFT - 6}" y="{y + 4:.1f}" text-anchor="end">1e{d}</text>')
    out.append(f'<text x="{LEFT + plot_w / 2}" y="{HEIGHT - 10}" text-anchor="middle">'
               "render time (wall clock)</text>")
    out.append(f'<text transform="translate(16 {TOP + plot_h / 2}) rotate(-90)" '
               'text-anchor="middle">RMSE against the converged Cycles reference</text>')

    if reference is not None:
        x = px(reference["seconds"])
        out.append(f'<line x1="{x:.1f}" y1="{TOP}" x2="{x:.1f}" y2="{TOP + plot_h}" '
                   'stroke="#888" stroke-dasharray="4 3"/>')
        out.append(f'<text x="{x - 4:.1f}" y="{TOP + 12}" text-anchor="end" fill="#666">'
                   f'reference, {reference["samples"]} spp</text>')
    ladder = sorted((r for r in points if r["role"] == "noise"), key=lambda r: r["samples"])
    if ladder:
        line = " ".join(f"{px(r['seconds']):.1f},{py(r['rmse']):.1f}" for r in ladder)
        out.append(f'<polyline points="{line}" fill="none" stroke="{LADDER_COLOR}" '
                   'stroke-width="2"/>')
        for r in ladder:
            x, y = px(r["seconds"]), py(r["rmse"])
            out.append(f'<circle cx="{x:.1f}" cy="{y:.1f}" r="3.5" fill="{LADDER_COLOR}"/>')
            out.append(f'<text x="{x + 6:.1f}" y="{y - 6:.1f}" fill="{LADDER_COLOR}">'
                       f'{r["samples"]} spp</text>')
    for r in points:
        if r["role"] == "noise":
            continue
        shape = SHAPES.get(r["shading"], "diamond")
        color = COLORS.get(r["specular_model"], COLORS[None])
        title = f"{r['name']}: {r['seconds']:.3g} s, RMSE {r['rmse']:.3g}"
        out.append(_marker(shape, px(r["seconds"]), py(r["rmse"]), color,
                           hollow=r["engine"] == "EEVEE", title=title))

    legend: list[tuple[str, tuple[str, str | None] | None]] = [
        ("Cycles (samples per pixel)", None)]
    legend += [(f"GL {s.lower()}", ("shape", s)) for s in ("FLAT", "GOURAUD", "PHONG")]
    legend += [(f"{m.title()} specular", ("color", m)) for m in ("BLINN", "PHONG")]
    legend += [("hollow: EEVEE", ("hollow", None)), ("EEVEE physically based",
                                                    ("shape", None))]
    lx, ly = WIDTH - RIGHT + 14, TOP + 10
    for i, (text, key) in enumerate(legend):
        y = ly + i * 20
        if key is None:
            out.append(f'<line x1="{lx}" y1="{y}" x2="{lx + 14}" y2="{y}" '
                       f'stroke="{LADDER_COLOR}" stroke-width="2"/>')
        elif key[0] == "shape":
            out.append(_marker(SHAPES[key[1]], lx + 7, y, "#444", False))
        elif key[0] == "color":
            out.append(f'<rect x="{lx + 2}" y="{y - 5}" width="10" height="10" '
                       f'fill="{COLORS[key[1]]}"/>')
        else:
            out.append(_marker("circle", lx + 7, y, "#444", True))
        out.append(f'<text x="{lx + 22}" y="{y + 4}">{html.escape(text)}</text>')
    if any(r["rmse"] < FLOOR for r in points):
        out.append(f'<text x="{LEFT + 4}" y="{TOP + plot_h - 4}" fill="#777">an RMSE below '
                   f"{FLOOR:g} is drawn at {FLOOR:g}</text>")
    out.append("</svg>")
    return "\n".join(out)
