"""The extension as a user gets it: the built zip, installing, enabling, disabling, uninstalling.

Runs on whichever bpy the session uses (``./dev.sh test`` runs every supported one).
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
import tomllib
import zipfile
from pathlib import Path

import addon_utils
import blender_utils
import bpy
import pytest
from blender_utils import addon_module_name
from paths import SUPPORT_DIR

from tools.build_extension import validate

SHIPPED = ("blender_manifest.toml", "__init__.py")
SHIPPED_PACKAGES = ("addon/", "node_groups/")
NOT_SHIPPED = ("tests/", "tools/", "sample_scenes/", ".ci/", "dev.sh", ".git", ".venv/", "dist/")


def _names(zip_path: Path) -> list[str]:
    with zipfile.ZipFile(zip_path) as archive:
        return archive.namelist()


def test_zip_passes_validate(zip_path):
    validate(zip_path)  # raises BuildError with the validator's message if rejected


def test_zip_manifest_is_ours(zip_path):
    with zipfile.ZipFile(zip_path) as archive:
        manifest = tomllib.loads(archive.read("blender_manifest.toml").decode("utf-8"))
    assert manifest["id"] == blender_utils.ADDON_ID
    assert manifest["type"] == "add-on"
    assert zip_path.name == f"{manifest['id']}-{manifest['version']}.zip"


@pytest.mark.parametrize("name", SHIPPED)
def test_zip_contains_top_level_file(zip_path, name):
    assert name in _names(zip_path)


@pytest.mark.parametrize("package", SHIPPED_PACKAGES)
def test_zip_contains_package(zip_path, package):
    names = _names(zip_path)
    assert f"{package}__init__.py" in names, f"{package} missing from the zip: {names}"


@pytest.mark.parametrize("prefix", NOT_SHIPPED)
def test_zip_excludes_dev_files(zip_path, prefix):
    leaked = [n for n in _names(zip_path) if n == prefix or n.startswith(prefix)]
    assert not leaked, f"{prefix} must not ship: {leaked}"


def test_zip_has_no_bytecode_or_blend_backups(zip_path):
    leaked = [
        n
        for n in _names(zip_path)
        if "__pycache__/" in n or n.endswith((".pyc", ".blend1", ".zip"))
    ]
    assert not leaked


def test_installed_and_enabled(gl):
    assert gl.__name__ == addon_module_name
    assert blender_utils.is_installed()
    assert addon_module_name in bpy.context.preferences.addons
    assert addon_utils.check(addon_module_name) == (True, True)
    assert os.environ["BLENDER_USER_RESOURCES"] in gl.__file__  # the session's private folder


def test_enabled_addon_registers_scene_settings(gl):
    assert hasattr(bpy.types.Scene, "gl_lighting")


def test_disable_unregisters_and_enable_registers_again(gl):
    blender_utils.disable()
    try:
        assert addon_module_name not in bpy.context.preferences.addons
        assert addon_utils.check(addon_module_name)[1] is False
        assert not hasattr(bpy.types.Scene, "gl_lighting")
    finally:
        blender_utils.enable()
    assert addon_module_name in bpy.context.preferences.addons
    assert hasattr(bpy.types.Scene, "gl_lighting")


def test_disable_enable_cycle_twice(gl):
    for _ in range(2):
        blender_utils.disable()
        try:
            assert not hasattr(bpy.types.Scene, "gl_lighting")
        finally:
            blender_utils.enable()
        assert hasattr(bpy.types.Scene, "gl_lighting")
    # the session's module object stays the one the ``gl`` fixture handed out
    assert blender_utils.module() is gl


def test_addon_stays_enabled_across_read_homefile(gl):
    bpy.ops.wm.read_homefile(use_empty=True)
    assert addon_module_name in bpy.context.preferences.addons


# Uninstalling replaces the add-on's module object, which would leave the session-wide ``gl``
# stale for later tests; so the uninstall/reinstall round trip runs in a Python of its own,
# with its own Blender user folder. The session's install is never touched.
_ROUND_TRIP = textwrap.dedent(
    """
    import importlib, os, sys, tempfile
    from pathlib import Path

    zip_path, tests_dir = sys.argv[1], sys.argv[2]
    os.environ["BLENDER_USER_RESOURCES"] = tempfile.mkdtemp(prefix="gl-roundtrip-")
    sys.path.insert(0, tests_dir)
    import bpy
    import blender_utils as bu

    name = bu.addon_module_name
    bu.install(zip_path)
    assert bu.is_installed() and bu.is_enabled(), "first install"
    folder = Path(bu.module().__file__).parent

    bu.uninstall()
    assert not bu.is_enabled(), "still enabled after uninstall"
    assert not bu.is_installed() and not folder.exists(), "files left after uninstall"
    sys.modules.pop(name, None)
    importlib.invalidate_caches()
    try:
        importlib.import_module(name)
    except ImportError:
        pass
    else:
        raise AssertionError("still importable after uninstall")

    module = bu.install(zip_path)
    assert bu.is_installed() and bu.is_enabled(), "reinstall"
    assert Path(module.__file__).parent == folder
    bpy.ops.wm.read_homefile(use_empty=True)
    assert bu.is_enabled(), "reinstalled add-on lost on read_homefile"
    print("ROUND TRIP OK", flush=True)
    if sys.argv[3] == "skip-teardown":  # see test_clean_exit_after_uninstall
        os._exit(0)
    """
)


def _round_trip(zip_path: Path, exit_mode: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-c", _ROUND_TRIP, str(zip_path), str(SUPPORT_DIR), exit_mode],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        timeout=600,
        check=False,
    )


def test_uninstall_then_reinstall(zip_path):
    proc = _round_trip(zip_path, "skip-teardown")
    assert proc.returncode == 0 and "ROUND TRIP OK" in proc.stdout, proc.stdout
    # and the session's own install is untouched
    assert blender_utils.is_installed() and blender_utils.is_enabled()


@pytest.mark.xfail(
    bpy.app.version < (5, 0, 0),
    reason="bpy 4.2 keeps the callbacks of unregistered classes until exit; after an uninstall "
    "the add-on's modules are gone from sys.modules, so their globals (bpy among them) are "
    "never cleared and bpy 4.2 segfaults while the interpreter exits (5.0 exits cleanly)",
    raises=AssertionError,  # a set-up error still errors
    strict=False,
)
def test_clean_exit_after_uninstall(zip_path):
    proc = _round_trip(zip_path, "normal-exit")
    assert "ROUND TRIP OK" in proc.stdout, proc.stdout
    assert proc.returncode == 0, f"exit code {proc.returncode} after the round trip"


_ENABLED_EXIT = textwrap.dedent(
    """
    import os, sys, tempfile
    os.environ["BLENDER_USER_RESOURCES"] = tempfile.mkdtemp(prefix="gl-exit-")
    sys.path.insert(0, sys.argv[2])
    import bpy
    import blender_utils as bu

    bu.install(sys.argv[1])
    assert bu.is_enabled()
    bpy.context.scene.gl_lighting.local_viewer = True  # the callbacks have run
    print("ENABLED", flush=True)
    """
)


def test_a_script_with_the_addon_enabled_exits_cleanly(zip_path):
    """The pipeline's case: a headless script enables the add-on, works and ends; the process
    must exit with 0 (bpy 4.2.23 gave -11 when a callback module held ``bpy``)."""
    proc = subprocess.run([sys.executable, "-c", _ENABLED_EXIT, str(zip_path), str(SUPPORT_DIR)],
                          stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                          timeout=600, check=False)
    assert "ENABLED" in proc.stdout, proc.stdout
    assert proc.returncode == 0, f"exit code {proc.returncode}: {proc.stdout[-2000:]}"
