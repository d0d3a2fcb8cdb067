"""``node_groups.equation`` is Blender-free: every module of it imports in a Python that has
no ``bpy`` (a subprocess that blocks the Blender modules), and imports nothing outside the
package but the standard library and numpy."""

from __future__ import annotations

import ast
import subprocess
import sys

from paths import REPO_ROOT

EQUATION = REPO_ROOT / "node_groups" / "equation"
BLENDER_MODULES = ("bpy", "bmesh", "mathutils", "gpu", "addon_utils", "bl_ext")


def _modules() -> list[str]:
    return sorted(p.stem for p in EQUATION.glob("*.py") if p.stem != "__init__")


def test_every_module_imports_without_blender() -> None:
    blocker = (
        "import importlib.abc, sys\n"
        "class Block(importlib.abc.MetaPathFinder):\n"
        "    def find_spec(self, name, path=None, target=None):\n"
        f"        if name.split('.')[0] in {BLENDER_MODULES!r}:\n"
        "            raise ImportError(f'{name} is blocked: the equation must not need it')\n"
        "sys.meta_path.insert(0, Block())\n"
        f"sys.path.insert(0, {str(EQUATION.parent.parent)!r})\n"
        "import importlib\n"
        # the package's own parent is loaded as a plain package (no add-on registration)
        "import tools.load\n"
        "tools.load.node_groups()\n"
        f"for name in {_modules()!r}:\n"
        "    importlib.import_module('node_groups.equation.' + name)\n"
        f"assert not any(m.split('.')[0] in {BLENDER_MODULES!r} for m in sys.modules)\n"
        "print('ok', len(sys.modules))\n")
    done = subprocess.run([sys.executable, "-c", blocker], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("ok")


def test_imports_stay_inside_the_package() -> None:
    allowed = {"__future__", "numpy", "math", "weakref", "collections", "dataclasses",
               "typing", "hashlib", "itertools", "functools", "enum", "re"}
    assert _modules(), EQUATION
    for name in _modules():
        tree = ast.parse((EQUATION / f"{name}.py").read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                roots = [alias.name.split(".")[0] for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                if node.level == 1:
                    continue  # a sibling in the package
                assert node.level == 0, f"{name}: imports from outside the package"
                roots = [(node.module or "").split(".")[0]]
            else:
                continue
            for root in roots:
                assert root in allowed, f"node_groups/equation/{name}.py imports {root}"
