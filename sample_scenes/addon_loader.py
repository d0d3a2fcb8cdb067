"""Load the GL Lighting extension into the running ``bpy`` the way the tests do.

``ensure_addon()`` points ``BLENDER_USER_RESOURCES`` at a fresh temporary folder (before the
first ``import bpy``, so the developer's own Blender preferences and extensions are never
touched), builds the extension zip from this checkout with ``tools/build_extension.build``,
installs it into the ``user_default`` repository enabled, and returns the module
``bl_ext.user_default.gl_lighting``.  Calling it again returns the same module.

If ``bpy`` was imported before (e.g. inside a test session or a Blender that already has the
extension), an enabled ``bl_ext.user_default.gl_lighting`` is simply returned; if it is not
enabled, the zip is installed into whatever user folder that ``bpy`` already uses, provided
``BLENDER_USER_RESOURCES`` points somewhere explicit (refusing otherwise, so a stray call
never installs into the real user profile).
"""

from __future__ import annotations

import atexit
import importlib
import os
import shutil
import sys
import tempfile
from pathlib import Path
from types import ModuleType

ADDON_ID = "gl_lighting"
REPO = "user_default"
MODULE_NAME = f"bl_ext.{REPO}.{ADDON_ID}"
REPO_ROOT = Path(__file__).resolve().parent.parent

_temp_root: Path | None = None


class AddonLoadError(RuntimeError):
    """The extension could not be built, installed or enabled; the message says why."""


def _temp() -> Path:
    global _temp_root
    if _temp_root is None:
        _temp_root = Path(tempfile.mkdtemp(prefix="gl-lighting-samples-"))
        atexit.register(shutil.rmtree, _temp_root, ignore_errors=True)
    return _temp_root


def _enabled() -> bool:
    import bpy

    return MODULE_NAME in bpy.context.preferences.addons


def _module() -> ModuleType:
    if MODULE_NAME in sys.modules:
        return sys.modules[MODULE_NAME]
    importlib.invalidate_caches()
    return importlib.import_module(MODULE_NAME)


def ensure_addon() -> ModuleType:
    """Build, install and enable the extension (once); return its module."""
    if "bpy" not in sys.modules:
        user = _temp() / "blender-user"
        user.mkdir(exist_ok=True)
        os.environ["BLENDER_USER_RESOURCES"] = str(user)
    elif not os.environ.get("BLENDER_USER_RESOURCES"):
        import bpy

        if MODULE_NAME in bpy.context.preferences.addons:
            return _module()
        raise AddonLoadError(
            "bpy was imported before ensure_addon() could point BLENDER_USER_RESOURCES at a "
            "temporary folder; call ensure_addon() before importing bpy")
    import bpy

    if _enabled():
        return _module()

    if str(REPO_ROOT) not in sys.path:
        sys.path.insert(0, str(REPO_ROOT))
    try:
        from tools.build_extension import BuildError, build
    except ImportError as exc:
        raise AddonLoadError(f"cannot import tools/build_extension.py from {REPO_ROOT}: "
                             f"{exc}") from None
    try:
        zip_path = build(_temp() / "dist")
    except BuildError as exc:
        raise AddonLoadError(f"building the extension zip failed:\n{exc}") from None

    try:
        result = bpy.ops.extensions.package_install_files(
            filepath=str(zip_path.resolve()), repo=REPO, enable_on_install=True)
    except RuntimeError as exc:
        raise AddonLoadError(f"installing {zip_path} failed: {exc}") from None
    if result != {"FINISHED"}:
        raise AddonLoadError(f"installing {zip_path} failed: {result}")
    if not _enabled():
        detail = ""
        try:
            _module()
        except Exception as exc:  # the add-on's own import error is the useful message
            detail = f"; importing it raises {type(exc).__name__}: {exc}"
        raise AddonLoadError(f"{zip_path} installed, but {MODULE_NAME} is not enabled{detail}")
    return _module()
