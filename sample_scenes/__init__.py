"""Sample scenes for GL Lighting, built headless from scratch (no .blend files).

Each module has ``build(scene) -> None``, which fills an *empty* scene with a camera, GL
lights, objects and materials carrying GL values, then runs ``bpy.ops.gl_lighting.apply()``.
The add-on must be enabled first (``addon_loader.ensure_addon()``).

``SCENES`` maps scene names to those build functions; a module is imported (and so ``bpy``)
only when its entry is first looked up, so that importing this package, listing the scenes
or reading ``DESCRIPTIONS`` never imports ``bpy`` (``addon_loader`` must point Blender's user
folder elsewhere before the first ``import bpy``).  Render one with::

    python -m sample_scenes.render_main --scene teapot
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Iterator, Mapping

DESCRIPTIONS: dict[str, str] = {
    "materials_grid": "Kilgard's 24 classic OpenGL materials on spheres, one directional light",
    "teapot": "the Utah teapot (Newell's 32 Bézier patches) under a point, a spot and a sun",
    "attenuation_row": "rows of spheres moving away from a light: constant, linear, quadratic "
                       "attenuation",
    "spot_exponents": "five spots over a plane with spot exponents 0, 2, 8, 32, 128",
    "low_poly": "a 12×6 sphere and a coarse plane under a spot: flat/Gouraud/Phong comparison",
    "analytic": "a sphere and a torus from their equations, lit with their analytic normals "
                "beside the same meshes with averaged normals",
    "lambert_spheres": "three Lambert spheres under one Physical spot: GL equals Cycles exactly",
    "terms": "the terms side by side: emission, ambient, diffuse, specular and their sum, for "
             "Blinn (top) and Phong (bottom)",
}
DEFAULT = "materials_grid"

BuildFunction = Callable[..., None]


class _Scenes(Mapping[str, BuildFunction]):
    """``name -> build`` with the scene modules imported on first use."""

    def __getitem__(self, name: str) -> BuildFunction:
        if name not in DESCRIPTIONS:
            raise KeyError(name)
        return importlib.import_module(f"{__name__}.{name}").build

    def __contains__(self, name: object) -> bool:  # Mapping's would import the module
        return name in DESCRIPTIONS

    def __iter__(self) -> Iterator[str]:
        return iter(DESCRIPTIONS)

    def __len__(self) -> int:
        return len(DESCRIPTIONS)

    def __repr__(self) -> str:
        return f"SCENES({', '.join(DESCRIPTIONS)})"


SCENES: Mapping[str, BuildFunction] = _Scenes()

__all__ = ["DEFAULT", "DESCRIPTIONS", "SCENES"]
