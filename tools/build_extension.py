"""Build the GL Lighting extension zip with Blender's own extension builder, then validate it.

Uses the ``bpy`` of the running interpreter: the builder (``blender_ext.py``) and the list of
valid tags ship inside the ``bpy`` wheel, so no ``blender`` binary is needed.

Command line (from the repository root)::

    python tools/build_extension.py [--out-dir dist] [--source-dir .]

prints the builder's messages on stderr and the path of the zip as the last line on stdout.
Exits non-zero with a clear message if building or validating fails.

From Python::

    from tools.build_extension import build
    zip_path = build(out_dir)
"""

from __future__ import annotations

import argparse
import importlib.util
import subprocess
import sys
import tomllib
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parent.parent
MANIFEST = "blender_manifest.toml"


class BuildError(RuntimeError):
    """Blender's extension builder or validator rejected the package."""


def _scripts_dir() -> Path:
    """Blender's ``scripts`` folder of the running interpreter's ``bpy``, without importing it.

    Importing ``bpy`` has side effects (user folders, add-on state), so look the folder up on
    disk first: ``site-packages/bpy/<major>.<minor>/scripts``.  Fall back to asking ``bpy``.
    """
    spec = importlib.util.find_spec("bpy")
    if spec is None or not spec.submodule_search_locations:
        raise BuildError(
            f"bpy is not importable from {sys.executable}; "
            "run this with a Python that has the bpy wheel installed (./dev.sh build)"
        )
    candidates = []
    for location in spec.submodule_search_locations:
        candidates += [p for p in Path(location).glob("*/scripts") if p.is_dir()]
    if len(candidates) == 1:
        return candidates[0]
    import bpy  # ambiguous layout: let bpy answer

    return Path(bpy.utils.system_resource("SCRIPTS"))


def builder_paths() -> tuple[Path, Path]:
    """Return ``(blender_ext.py, tags.py)`` from the running interpreter's ``bpy``."""
    scripts = _scripts_dir()
    cli = scripts / "addons_core" / "bl_pkg" / "cli" / "blender_ext.py"
    tags = scripts / "modules" / "_bpy_internal" / "extensions" / "tags.py"
    for path in (cli, tags):
        if not path.is_file():
            raise BuildError(f"Blender's extension builder file is missing: {path}")
    return cli, tags


def _run(args: list[str], what: str, verbose: bool) -> str:
    proc = subprocess.run(
        [sys.executable, *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        check=False,
    )
    output = proc.stdout.strip()
    if proc.returncode != 0:
        raise BuildError(f"Blender's extension {what} failed (exit {proc.returncode}):\n{output}")
    if verbose and output:
        print(output, file=sys.stderr)
    return output


def validate(zip_path: Path | str, *, verbose: bool = False) -> str:
    """Run ``blender_ext.py validate`` on ``zip_path``; raise :class:`BuildError` if rejected."""
    cli, tags = builder_paths()
    return _run(
        [str(cli), "validate", str(Path(zip_path).resolve()), "--valid-tags", str(tags)],
        "validator",
        verbose,
    )


def build(
    out_dir: Path | str,
    source_dir: Path | str = REPO_ROOT,
    *,
    verbose: bool = False,
) -> Path:
    """Build the extension zip into ``out_dir``, validate it, and return its absolute path."""
    source_dir = Path(source_dir).resolve()
    out_dir = Path(out_dir).resolve()
    manifest_path = source_dir / MANIFEST
    if not manifest_path.is_file():
        raise BuildError(f"no {MANIFEST} in {source_dir}")
    try:
        manifest = tomllib.loads(manifest_path.read_text(encoding="utf-8"))
        zip_name = f"{manifest['id']}-{manifest['version']}.zip"
    except (tomllib.TOMLDecodeError, KeyError) as exc:
        raise BuildError(f"cannot read id/version from {manifest_path}: {exc}") from exc

    out_dir.mkdir(parents=True, exist_ok=True)  # the builder does not create it
    zip_path = out_dir / zip_name
    zip_path.unlink(missing_ok=True)  # never hand back a stale zip after a failed build

    cli, tags = builder_paths()
    _run(
        [
            str(cli),
            "build",
            "--source-dir",
            str(source_dir),
            "--output-filepath",
            str(zip_path),
            "--valid-tags",
            str(tags),
        ],
        "builder",
        verbose,
    )
    if not zip_path.is_file():
        raise BuildError(f"the builder reported success but wrote no {zip_path}")
    validate(zip_path, verbose=verbose)
    return zip_path


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out-dir", type=Path, default=REPO_ROOT / "dist")
    parser.add_argument("--source-dir", type=Path, default=REPO_ROOT)
    parser.add_argument("-q", "--quiet", action="store_true", help="print only the zip path")
    args = parser.parse_args(argv)
    try:
        zip_path = build(args.out_dir, args.source_dir, verbose=not args.quiet)
    except BuildError as exc:
        print(f"build_extension: ERROR: {exc}", file=sys.stderr)
        return 1
    print(zip_path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
