"""Test session set-up: a private Blender user folder with the GL Lighting extension installed.

At import time, before anything imports ``bpy``:

1. ``BLENDER_USER_RESOURCES`` points at a fresh temporary folder, so no test sees (or changes)
   the developer's own Blender preferences or extensions;
2. the extension zip is built once with Blender's builder (``tools/build_extension.build``) into
   a temporary folder and validated;
3. ``bpy`` is imported and the zip installed into the ``user_default`` repository, enabled, so
   ``bl_ext.user_default.gl_lighting`` imports (also at module level in test files).

Fixtures: ``gl`` (the add-on module), ``zip_path`` (the built zip), and an autouse one that gives
every Blender test an empty scene (``read_homefile(use_empty=True)``) with the add-on installed
and enabled, re-enabling it if an earlier test disabled it.

If building or installing fails, every test that needs Blender ERRORS with the reason (never
skips); tests that need no Blender (pure Python/numpy) still run.  A test "needs Blender" if it
uses one of the fixtures above or ``blender``-marks itself, or if its module imported ``bpy``,
``bl_ext``, ``mathutils``, ``bmesh``, ``addon_utils`` or ``blender_utils``.
"""

from __future__ import annotations

import atexit
import importlib
import importlib.util
import os
import shutil
import sys
import tempfile
import traceback
from pathlib import Path
from types import ModuleType

import pytest

TESTS_DIR = Path(__file__).resolve().parent
REPO_ROOT = TESTS_DIR.parent
SUPPORT_DIR = TESTS_DIR / "support"
# the shared helpers (``blender_utils``, ``gl_reference``, ...), whichever test folder imports
# them; ``tools`` and ``sample_scenes`` from the repository root
for _path in (SUPPORT_DIR, REPO_ROOT):
    if str(_path) not in sys.path:
        sys.path.insert(0, str(_path))

import blender_utils  # noqa: E402

if "bpy" in sys.modules:
    raise RuntimeError(
        "bpy was imported before tests/conftest.py could point BLENDER_USER_RESOURCES at a "
        "temporary folder; do not import bpy from plugins or rootdir conftests"
    )

_TEMP_ROOT = Path(tempfile.mkdtemp(prefix="gl-lighting-tests-"))
atexit.register(shutil.rmtree, _TEMP_ROOT, ignore_errors=True)
USER_RESOURCES = _TEMP_ROOT / "blender-user"
USER_RESOURCES.mkdir()
os.environ["BLENDER_USER_RESOURCES"] = str(USER_RESOURCES)

ZIP_PATH: Path | None = None
SETUP_ERROR: str | None = None  # why Blender tests cannot run, if they cannot

_BLENDER_MODULES = {"bpy", "bl_ext", "mathutils", "bmesh", "addon_utils", "blender_utils"}
_BLENDER_FIXTURES = {"gl", "zip_path", "blender"}


def _set_up() -> None:
    global ZIP_PATH
    if importlib.util.find_spec("bpy") is None:
        raise RuntimeError(
            f"bpy is not installed for {sys.executable}; run the tests with ./dev.sh test"
        )
    # First import: reads BLENDER_USER_RESOURCES. Imported even if the build below fails, so
    # Blender test modules still collect and then error with the reason.
    import bpy  # noqa: F401

    from tools.build_extension import BuildError, build

    try:
        ZIP_PATH = build(_TEMP_ROOT / "dist")
    except BuildError as exc:
        raise RuntimeError(f"building the extension zip failed:\n{exc}") from None

    try:
        blender_utils.install(ZIP_PATH)
    except Exception as exc:
        detail = ""
        try:  # the add-on's own import error, if that is why it is not enabled
            blender_utils.module()
        except Exception as import_exc:
            import_exc.__context__ = None
            detail = "\nimporting it raises:\n" + "".join(traceback.format_exception(import_exc))
        raise RuntimeError(f"installing {ZIP_PATH} failed: {exc}{detail}") from None


try:
    _set_up()
except Exception as _exc:  # reported on every Blender test and in the header
    SETUP_ERROR = f"GL Lighting test set-up failed: {_exc}"
    if not isinstance(_exc, RuntimeError):
        SETUP_ERROR += "\n" + traceback.format_exc()


def pytest_report_header(config: pytest.Config) -> list[str]:
    if SETUP_ERROR:
        return [
            "gl_lighting: !!! BLENDER TESTS WILL ERROR !!!",
            *SETUP_ERROR.splitlines(),
        ]
    import bpy

    return [
        f"gl_lighting: bpy {bpy.app.version_string}, {blender_utils.addon_module_name} "
        f"installed from {ZIP_PATH}",
        f"gl_lighting: BLENDER_USER_RESOURCES={USER_RESOURCES}",
    ]


class _RepoRootIsNotAPackage:
    """Collect the repository root as a plain directory, not as a Python package.

    pytest collects a folder holding ``__init__.py`` as a ``Package`` and imports that file when
    it sets the package up, with the folder's parent put on ``sys.path``. The repository root is
    the extension itself, so that would import a second copy of the add-on outside Blender,
    named after the checkout folder, before every test (and a broken add-on would break even
    the tests that need no Blender). The tests must only see the installed ``bl_ext`` copy.
    """

    @pytest.hookimpl(tryfirst=True)
    def pytest_collect_directory(self, path: Path, parent: pytest.Collector):
        if path == REPO_ROOT:
            return pytest.Dir.from_parent(parent, path=path)
        return None


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line(
        "markers", "blender: needs Blender with the add-on installed (implied by the fixtures)"
    )
    # a plugin, not a conftest hook: conftest hooks do not apply above their own folder
    config.pluginmanager.register(_RepoRootIsNotAPackage(), "gl-lighting-repo-root")


def _uses_blender_module(value: object) -> bool:
    if isinstance(value, ModuleType):
        name = value.__name__
    else:
        name = getattr(value, "__module__", None)
        if not isinstance(name, str):
            return False
    return name.split(".", 1)[0] in _BLENDER_MODULES


def _needs_blender(request: pytest.FixtureRequest) -> bool:
    if _BLENDER_FIXTURES & set(request.fixturenames):
        return True
    if request.node.get_closest_marker("blender") is not None:
        return True
    module = getattr(request, "module", None)
    return module is not None and any(map(_uses_blender_module, vars(module).values()))


def _require_blender() -> None:
    if SETUP_ERROR:
        pytest.fail(SETUP_ERROR, pytrace=False)


def _ensure_addon_ready() -> None:
    """Installed and enabled, whatever an earlier test did to it."""
    if not blender_utils.is_installed():
        blender_utils.install(ZIP_PATH)
    elif not blender_utils.is_enabled():
        blender_utils.enable()


@pytest.fixture(scope="session")
def zip_path() -> Path:
    """The extension zip built (and validated) for this session."""
    _require_blender()
    assert ZIP_PATH is not None
    return ZIP_PATH


@pytest.fixture(scope="session")
def gl() -> ModuleType:
    """The installed add-on's module, ``bl_ext.user_default.gl_lighting``."""
    _require_blender()
    return blender_utils.module()


@pytest.fixture
def blender() -> ModuleType:
    """``bpy``, with the add-on ready and an empty scene (for tests that want it explicitly)."""
    _require_blender()
    import bpy

    return bpy


def _judge(module_name: str) -> ModuleType:
    """A judge's module from tests/support once its require() passed; a judge that cannot
    run here fails the fixture, so its tests ERROR with the reason (never skip)."""
    judge = importlib.import_module(module_name)
    try:
        judge.require()
    except judge.JudgeMissing as exc:
        reason = str(exc)
    else:
        return judge
    pytest.fail(reason, pytrace=False)


@pytest.fixture(scope="session")
def mesa() -> ModuleType:
    """Mesa's llvmpipe, fixed-function GL and GLSL (tests/support/mesa.py)."""
    return _judge("mesa")


@pytest.fixture(scope="session")
def glslang() -> ModuleType:
    """glslang, the GLSL / GLSL ES reference front end (tests/support/glsl_check.py)."""
    return _judge("glsl_check")


@pytest.fixture(scope="module")
def threejs():
    """three.js in headless Chromium (tests/support/threejs.py): one viewer per module."""
    judge = _judge("threejs")
    try:
        viewer = judge.Viewer()
    except judge.JudgeMissing as exc:
        reason = str(exc)
    else:
        with viewer:
            yield viewer
        return
    pytest.fail(reason, pytrace=False)


@pytest.fixture(autouse=True)
def _fresh_blender_scene(request: pytest.FixtureRequest) -> None:
    """Each Blender test starts from an empty scene with the add-on installed and enabled."""
    if not _needs_blender(request):
        return
    _require_blender()
    import bpy

    _ensure_addon_ready()
    bpy.ops.wm.read_homefile(use_empty=True)
    if not blender_utils.is_enabled():  # read_homefile keeps add-ons; make sure of it
        blender_utils.enable()


@pytest.fixture(scope="session")
def godot() -> ModuleType:
    """Godot 4's shader compiler in headless Chromium (tests/support/godot.py)."""
    return _judge("godot")
