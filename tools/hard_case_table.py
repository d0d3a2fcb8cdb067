"""Print the hard-case tables (Markdown): the max error of every backend on every hard case
of ``tests/support/hard_cases``, in absolute terms and in float32 ULPs of GL's value, and how the
error grows with the distance from the origin.

Run from the repository root with a Python that has ``bpy`` (numpy alone: ``--numpy-only``)::

    python tools/hard_case_table.py [--numpy-only] [--out table.md] [--no-numbers]

With ``bpy`` it builds the extension from this checkout and installs it into a temporary
Blender user folder (as the tests do), then evaluates the Geometry Nodes modifier and renders
with Cycles. Blender's own console output is silenced; the tables go to stdout (and --out)
and, unless ``--numpy-only``, into their section of docs/numbers.md.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib.util
import os
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
for _path in (ROOT / "tests" / "support", ROOT):
    if str(_path) not in sys.path:
        sys.path.insert(0, str(_path))

import hard_cases as hc  # noqa: E402
import numbers_doc  # noqa: E402  (a sibling module: this file runs as a script from tools/)

FAIL = " ✗"


@contextlib.contextmanager
def _quiet() -> Iterator[None]:
    """Blender writes render progress straight to file descriptor 1: send it to /dev/null."""
    sys.stdout.flush()
    saved = os.dup(1)
    with open(os.devnull, "w") as null:
        os.dup2(null.fileno(), 1)
        try:
            yield
        finally:
            sys.stdout.flush()
            os.dup2(saved, 1)
            os.close(saved)


def _install_addon() -> str:
    """Build the extension and install it in a throwaway Blender user folder; the version."""
    folder = Path(tempfile.mkdtemp(prefix="gl-hard-cases-"))
    (folder / "user").mkdir()
    os.environ["BLENDER_USER_RESOURCES"] = str(folder / "user")
    import blender_utils
    import bpy

    from tools.build_extension import build

    blender_utils.install(build(folder / "dist"))
    return bpy.app.version_string


def _cell(m: hc.Measured | None) -> tuple[str, str]:
    if m is None:
        return "—", "—"
    mark = "" if m.ok else FAIL
    if m.nonfinite:
        return f"{m.nonfinite} non-finite{FAIL}", "—"
    return f"{m.max_abs:.1e}{mark}", f"{m.max_ulp:.3g}"


def collect(numpy_only: bool) -> tuple[str, dict[str, dict[str, hc.Measured]], list, object]:
    rows: dict[str, dict[str, hc.Measured]] = {}
    cases = hc.point_cases()
    for case in cases:
        rows.setdefault(case.name, {})
        if hc.NUMPY in case.backends:
            rows[case.name][hc.NUMPY] = hc.run_numpy_case(case)
    version = "numpy only"
    far: list = []
    seam = None
    if numpy_only or importlib.util.find_spec("bpy") is None:
        return version, rows, far, seam
    with _quiet():
        version = "Blender " + _install_addon()
        for case in cases:
            if hc.GEOMETRY_NODES in case.backends:
                hc.reset_blender()
                rows[case.name][hc.GEOMETRY_NODES] = hc.run_geometry_nodes_case(case)
        cycles: dict[str, list[hc.Measured]] = {}
        for spec in hc.renders():
            for m in hc.run_render(spec):
                cycles.setdefault(m.case, []).append(m)
        for view in (False, True):
            total, shading, hit = hc.run_far_renders(view)
            far.append((view, total, shading, hit))
            for m in total:
                cycles.setdefault(m.case, []).append(m)
        seam = hc.run_seam()
    for name, parts in cycles.items():
        rows.setdefault(name, {})[hc.CYCLES] = hc.Measured.combine(parts, name, hc.CYCLES)
    return version, rows, far, seam


def tables(version: str, rows: dict[str, dict[str, hc.Measured]], far: list, seam) -> str:
    groups = {c.name: c.group for c in hc.point_cases()} | {"back_faces_one_sided": "facing"}
    lines = [f"Hard cases, {version}: max |got − GL| and max float32 ULPs of GL's value "
             f"(below 2⁻⁸ in ULPs of 2⁻⁸) over every point / corner / pixel; ✗: outside the "
             "bound of tests/support/hard_cases/ or non-finite; —: not run on that backend.", "",
             "| case | group | numpy abs | ULP | Geometry Nodes abs | ULP | Cycles abs | ULP |",
             "|---|---|---|---|---|---|---|---|"]
    for name, by_backend in rows.items():
        cells = [c for b in hc.BACKENDS for c in _cell(by_backend.get(b))]
        lines.append(f"| {name} | {groups.get(name, 'render')} | " + " | ".join(cells) + " |")
    if seam is not None:
        lines.append(f"| gouraud_seam | seam | — | — | corner spread {seam.corner_spread:.1e} | "
                     f"— | {seam.interpolation_error:.1e} (interp.), excess "
                     f"{seam.vertex_excess:.1e} | — |")
    lines += ["", "Far from the origin (the arrangement translated by offset·(1, 0.75, 0.5)): "
              "max abs error and C = error / (|offset|·2⁻²⁴).", "",
              "| offset | numpy P_light − P | GN P_light − P | Cycles P_light − P | "
              "numpy eye − P | GN eye − P | Cycles eye − P (ortho) | Cycles hit point off "
              "by (ULPs of |P|, persp. / ortho) | Cycles eye − P at its own hit point |",
              "|---|---|---|---|---|---|---|---|---|"]
    cycles_far = {view: (total, shading, hit) for view, total, shading, hit in far}
    scale = float(sum(hc.OFFSET_DIRECTION ** 2) ** 0.5) * hc.EPS32
    def cell(m: hc.Measured | None, offset: float) -> str:
        if m is None:
            return "—"
        growth = f" (C {m.max_abs / (offset * scale):.2g})" if offset else ""
        return f"{m.max_abs:.1e}{growth}{'' if m.ok else FAIL}"

    for k, offset in enumerate(hc.OFFSETS):
        r = [rows.get(f"far_{kind}_{offset:g}", {}) for kind in ("light", "view")]
        hits = " / ".join(f"{cycles_far[v][2][k]:.2g}" if v in cycles_far else "—"
                          for v in (False, True))
        own = cycles_far[True][1][k] if True in cycles_far else None
        own_cell = f"{hits} | " + ("—" if own is None else f"{own.max_abs:.1e}")
        cells = [cell(r[i].get(b), offset) for i in (0, 1)
                 for b in (hc.NUMPY, hc.GEOMETRY_NODES, hc.CYCLES)]
        lines.append(f"| {offset:g} | " + " | ".join(cells) + f" | {own_cell} |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--numpy-only", action="store_true", help="skip Blender")
    parser.add_argument("--out", type=Path, help="also write the Markdown here")
    numbers_doc.add_arguments(parser)
    args = parser.parse_args(argv)
    window = numbers_doc.Window()
    version, *measured = collect(args.numpy_only)
    window.close()
    text = tables(version, *measured)
    print(text, end="")
    if args.out:
        args.out.write_text(text, encoding="utf-8")
    if version.startswith("Blender "):  # every backend: a numpy-only table replaces nothing
        numbers_doc.write(numbers_doc.target(args), numbers_doc.Section(
            "hard-cases", "Hard cases", window, bpy=version.removeprefix("Blender "),
            body=text, markdown=True))


if __name__ == "__main__":
    main()
