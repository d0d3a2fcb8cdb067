"""Rendering a saved file in a Blender without the add-on (a subprocess with an empty user
folder)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

# Runs in a fresh process whose user folder is empty: no add-on, default preferences.
_WITHOUT_ADDON = textwrap.dedent(
    """
    import json, sys
    import bpy

    blend, exr, resaved = sys.argv[1:4]
    bpy.ops.wm.open_mainfile(filepath=blend)
    info = {
        "addons": sorted(a.module for a in bpy.context.preferences.addons),
        "registered": hasattr(bpy.types.Scene, "gl_lighting"),
        "autoexec": bpy.context.preferences.filepaths.use_scripts_auto_execute,
        "drivers": [],
    }
    trees = [("MATERIAL", m.name, m.node_tree) for m in bpy.data.materials if m.node_tree]
    trees += [("GROUP", g.name, g) for g in bpy.data.node_groups]
    bpy.context.view_layer.update()  # evaluate every driver once
    for kind, name, tree in trees:
        anim = tree.animation_data
        for fc in (anim.drivers if anim else ()):
            info["drivers"].append({
                "kind": kind, "tree": name, "path": fc.data_path, "index": fc.array_index,
                "expression": fc.driver.expression, "type": fc.driver.type,
                "valid": bool(fc.driver.is_valid),
                "simple": bool(fc.driver.is_simple_expression),
            })
    scene = bpy.context.scene
    scene.render.filepath = exr
    bpy.ops.render.render(write_still=True)
    bpy.ops.wm.save_as_mainfile(filepath=resaved)
    print("RESULT " + json.dumps(info))
    """
)


def run_without_addon(blend: Path, exr: Path, resaved: Path, user: Path) -> dict:
    user.mkdir(exist_ok=True)
    assert not any(user.iterdir())
    env = dict(os.environ, BLENDER_USER_RESOURCES=str(user))
    result = subprocess.run(
        [sys.executable, "-c", _WITHOUT_ADDON, str(blend), str(exr), str(resaved)],
        env=env, capture_output=True, text=True, timeout=120, cwd=str(blend.parent))
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    lines = [line for line in result.stdout.splitlines() if line.startswith("RESULT ")]
    assert lines, result.stdout[-3000:] + result.stderr[-3000:]
    info = json.loads(lines[-1][len("RESULT "):])
    info["stderr"] = result.stderr
    return info
