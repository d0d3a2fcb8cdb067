"""Print a Markdown table: how far averaged vertex normals are from the exact ones.

For a UV sphere and a ring torus (``sample_scenes/analytic_surfaces.py``) at several
resolutions, the angular error (max and mean over the vertices, degrees) against the analytic
normals of the plain mean (MEAN), area-weighted (AREA) and angle-weighted (ANGLE) averages of
``addon/shading/normals_math.py``, and of Blender's own smooth vertex normals
(``Mesh.vertex_normals`` of the same mesh with every face smooth).

Run from the repository root with a Python that has ``bpy``::

    python tools/normals_table.py        (also writes its section of docs/numbers.md)

The two modules are loaded from their files: the repository root is the add-on package, so
``import addon...`` would import the whole add-on (and need it installed).
"""

from __future__ import annotations

import argparse
import importlib.util
import sys
from collections.abc import Callable
from pathlib import Path
from types import ModuleType

import numbers_doc  # a sibling module: this file runs as a script from tools/
import numpy as np

REPO_ROOT = Path(__file__).resolve().parent.parent
SPHERES = ((8, 4), (16, 8), (32, 16), (64, 32))
TORI = ((12, 6), (24, 12), (48, 24), (96, 48))  # 8×4 is too symmetric: a square tube
COLUMNS = ("MEAN", "AREA", "ANGLE", "Blender smooth")


def _load(name: str, relative: str) -> ModuleType:
    spec = importlib.util.spec_from_file_location(name, REPO_ROOT / relative)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # dataclasses look their module up here
    spec.loader.exec_module(module)
    return module


nm = _load("gl_lighting_normals_math", "addon/shading/normals_math.py")
surfaces = _load("gl_lighting_analytic_surfaces", "sample_scenes/analytic_surfaces.py")


def blender_vertex_normals(surface) -> np.ndarray:
    """Blender's smooth vertex normals of the surface's mesh (float32 positions)."""
    import bpy

    mesh = surfaces.mesh_from_surface("normals_table", surface)
    try:
        values = np.empty(len(mesh.vertices) * 3, dtype=np.float32)
        mesh.vertex_normals.foreach_get("vector", values)
        return values.reshape(-1, 3)
    finally:
        bpy.data.meshes.remove(mesh)


def errors(surface) -> dict[str, np.ndarray]:
    """Angular error per vertex (degrees) of each column's normals."""
    # Blender's positions are float32: give numpy the same, so only the methods differ.
    positions = surface.positions.astype(np.float32)
    polygons = nm.Polygons(surface.corner_verts, surface.offsets)
    normals = {method: nm.vertex_normals(positions, polygons, method) for method in nm.METHODS}
    normals["Blender smooth"] = blender_vertex_normals(surface)
    return {name: nm.angular_error_deg(n, surface.normals) for name, n in normals.items()}


def _cell(error: np.ndarray) -> str:
    return f"{error.max():.4f} / {error.mean():.4f}"


def rows(label: str, build: Callable[[int, int], object],
         resolutions: tuple[tuple[int, int], ...]) -> list[str]:
    lines = []
    for a, b in resolutions:
        by_column = errors(build(a, b))
        cells = " | ".join(_cell(by_column[column]) for column in COLUMNS)
        lines.append(f"| {label} | {a}×{b} | {cells} |")
    return lines


def table() -> str:
    header = ("| surface | resolution | " + " | ".join(COLUMNS) + " |\n"
              "|---|---|" + "---|" * len(COLUMNS))
    body = (rows("sphere", surfaces.sphere_surface, SPHERES)
            + rows("torus R=1 r=0.35", surfaces.torus_surface, TORI))
    note = ("Angular error against the analytic normals, max / mean over the vertices, in "
            "degrees. Sphere: segments×rings; torus: major×minor segments.")
    return "\n".join([header, *body, "", note])


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    numbers_doc.add_arguments(parser)
    args = parser.parse_args(argv)
    import bpy

    window = numbers_doc.Window()
    text = table()
    window.close()
    print(text)
    numbers_doc.write(numbers_doc.target(args), numbers_doc.Section(
        "normals", "Normals", window, bpy=bpy.app.version_string, body=text, markdown=True))


if __name__ == "__main__":
    main()
