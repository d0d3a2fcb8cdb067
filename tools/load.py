"""Import the add-on's pure-Python model package (``node_groups``) from the repository
without installing the extension (tools and benchmarks run from a checkout)."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType

ROOT = Path(__file__).resolve().parent.parent


def node_groups() -> ModuleType:
    """The ``node_groups`` package, importable as ``node_groups.<module>`` afterwards."""
    if "node_groups" in sys.modules:
        return sys.modules["node_groups"]
    package = ROOT / "node_groups"
    spec = importlib.util.spec_from_file_location(
        "node_groups", package / "__init__.py", submodule_search_locations=[str(package)])
    module = importlib.util.module_from_spec(spec)
    sys.modules["node_groups"] = module
    spec.loader.exec_module(module)
    return module
