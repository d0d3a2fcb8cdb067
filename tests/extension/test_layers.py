"""The arrows of the house run one way: ``addon/ui`` → the features → ``addon/core`` →
``node_groups`` (CONTRIBUTING.md, "The map of the house"). Read from the source with ``ast``,
so a backward import fails here before it can make an import cycle or a tangle."""

from __future__ import annotations

import ast

import pytest
from paths import REPO_ROOT

ADDON = REPO_ROOT / "addon"
# A package may import packages of a lower rank, never of its own rank or a higher one.
RANKS = {"core": 0, "shading": 1, "passes": 1, "look": 2, "bake": 3, "inspect": 3,
         "compare": 3, "code": 3, "ui": 4}


def _package_imports(path) -> set[str]:
    """The ``addon`` packages a module imports (relative imports resolved)."""
    package = path.relative_to(ADDON).parts[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if not isinstance(node, ast.ImportFrom) or node.level == 0:
            continue
        if node.level == 1:
            found.add(package)
        elif node.level == 2:  # from .. (addon/) : a package named by the module or the names
            if node.module:
                found.add(node.module.split(".")[0])
            else:
                found.update(alias.name for alias in node.names)
        else:
            found.add(f"<level {node.level}: {node.module}>")
    return found


def _modules():
    return sorted(p for p in ADDON.rglob("*.py") if p.parent != ADDON)


def test_every_package_has_a_rank():
    packages = {p.name for p in ADDON.iterdir() if (p / "__init__.py").exists()}
    assert packages == set(RANKS), "a new package of addon/ needs its place in RANKS"


@pytest.mark.parametrize("path", _modules(), ids=lambda p: str(p.relative_to(ADDON)))
def test_imports_run_down_the_layers(path):
    package = path.relative_to(ADDON).parts[0]
    for imported in _package_imports(path) - {package}:
        if imported == "<level 3: node_groups>" or imported.startswith("<level 3: node_groups."):
            continue
        assert imported in RANKS, f"{path.name} imports {imported!r}, which is not an addon package"
        assert RANKS[imported] < RANKS[package], (
            f"{path.relative_to(ADDON)} imports addon/{imported}/, which sits at the same or a "
            "higher layer: move the shared piece down (to addon/core/ if every feature needs it)")


def test_nothing_below_addon_imports_it():
    for path in (REPO_ROOT / "node_groups").rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.ImportFrom) and node.module:
                assert not node.module.startswith("addon") and "addon" not in (node.module or ""), \
                    f"{path} imports {node.module}"
