"""Import the add-on's pure model package (``node_groups``) from this checkout, for tests
that check it without Blender (see tools/load.py)."""

import importlib.util

from paths import REPO_ROOT

_spec = importlib.util.spec_from_file_location(
    "gl_tools_load", REPO_ROOT / "tools" / "load.py")
_load = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_load)
node_groups = _load.node_groups
