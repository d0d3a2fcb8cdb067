"""Helpers for tests that drive Blender (``bpy``) with the GL Lighting extension installed.

Importable without ``bpy``: every function imports it only when called.
"""

from __future__ import annotations

import importlib
import sys
from pathlib import Path
from types import ModuleType

ADDON_ID = "gl_lighting"
REPO = "user_default"
addon_module_name = f"bl_ext.{REPO}.{ADDON_ID}"


def bpy_version() -> tuple[int, int, int]:
    """Blender version of the imported ``bpy``, e.g. ``(5, 0, 1)``."""
    import bpy

    return tuple(bpy.app.version)


def repo_index(repo: str = REPO) -> int:
    """Index of the extension repository ``repo`` in the preferences."""
    import bpy

    modules = [r.module for r in bpy.context.preferences.extensions.repos]
    try:
        return modules.index(repo)
    except ValueError:
        raise RuntimeError(f"no extension repository {repo!r}; have {modules}") from None


def is_installed() -> bool:
    """The extension's folder exists in the user_default repository."""
    import bpy

    directory = Path(bpy.context.preferences.extensions.repos[repo_index()].directory)
    return (directory / ADDON_ID / "blender_manifest.toml").is_file()


def is_enabled() -> bool:
    import bpy

    return addon_module_name in bpy.context.preferences.addons


def install(zip_path: Path | str) -> ModuleType:
    """Install (or re-install) the extension zip into user_default, enabled; return the module."""
    import bpy

    result = bpy.ops.extensions.package_install_files(
        filepath=str(Path(zip_path).resolve()), repo=REPO, enable_on_install=True
    )
    if result != {"FINISHED"}:
        raise RuntimeError(f"installing {zip_path} failed: {result}")
    if not is_enabled():
        raise RuntimeError(f"{zip_path} installed, but {addon_module_name} is not enabled")
    return module()


def uninstall() -> None:
    import bpy

    result = bpy.ops.extensions.package_uninstall(repo_index=repo_index(), pkg_id=ADDON_ID)
    if result != {"FINISHED"}:
        raise RuntimeError(f"uninstalling {ADDON_ID} failed: {result}")


def enable() -> ModuleType:
    import bpy

    result = bpy.ops.preferences.addon_enable(module=addon_module_name)
    if result != {"FINISHED"} or not is_enabled():
        raise RuntimeError(f"enabling {addon_module_name} failed: {result}")
    return module()


def disable() -> None:
    import bpy

    result = bpy.ops.preferences.addon_disable(module=addon_module_name)
    if result != {"FINISHED"} or is_enabled():
        raise RuntimeError(f"disabling {addon_module_name} failed: {result}")


def module() -> ModuleType:
    """The installed add-on's top-level module (``bl_ext.user_default.gl_lighting``)."""
    if addon_module_name in sys.modules:
        return sys.modules[addon_module_name]
    importlib.invalidate_caches()
    return importlib.import_module(addon_module_name)
