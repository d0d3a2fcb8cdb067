"""Looks applied with GL Lighting 0.1.0: Revert gives back the user's file exactly, Apply
takes such a look over, and a user's data that only looks like 0.1.0's is never taken.

The 0.1.0 file is made here, by 0.1.0 itself: its source (``git archive`` of the last commit
before the records changed) is built with its own build tool and installed into a Blender of
its own (a subprocess with an empty user folder), which builds the scenes, dumps them
(``tests/support/tree_dump.py``), applies the look (scene 'Phong' per pixel, scene 'Gouraud' per
vertex) and saves the file.
"""

from __future__ import annotations

import io
import json
import os
import subprocess
import sys
import tarfile
import textwrap
from pathlib import Path

import bpy
import pytest
import tree_dump as td
from modal import FakeModal, run_modal
from paths import REPO_ROOT, SUPPORT_DIR

V010_COMMIT = "9c9b98e"  # 0.1.0: the last commit before per-object looks and tokens

# Runs in a fresh process: install 0.1.0, build the scenes, dump, apply, save.
_WITH_V010 = textwrap.dedent(
    """
    import json, sys
    sys.path.insert(0, sys.argv[1])
    import bpy
    import blender_utils
    import tree_dump as td

    tests, zip_path, blend, dump = sys.argv[1:5]
    gl = blender_utils.install(zip_path)
    bpy.ops.wm.read_homefile(use_empty=True)
    phong = bpy.context.scene
    phong.name = "Phong"
    gouraud = bpy.data.scenes.new("Gouraud")
    for scene, keys in ((phong, td.COMMON), (gouraud, ("textured", "user_group"))):
        td.add_camera(scene)
        td.add_light(scene)
        for i, (key, material) in enumerate(td.interesting_materials(keys).items()):
            material.name = f"{scene.name} {key}"
            obj = td.add_mesh_object(f"{scene.name} {key}", material,
                                     collection=scene.collection, location=(2.0 * i, 0, 0))
    tagged = bpy.data.materials["Phong textured"]
    for node, value in zip(list(tagged.node_tree.nodes)[:2], [7, "notes"], strict=True):
        node["gl_lighting"] = value  # a user's tag under our property name
    td.add_user_modifiers(bpy.data.objects["Gouraud textured"])  # "GL Lighting (mine)"
    td.settle()
    before = {"file": td.dump_file(), "values": td.dump_values()}
    gouraud.gl_lighting.shading = "GOURAUD"
    for scene in (phong, gouraud):
        gl.addon.look.apply(scene)
    assert bpy.data.objects["Gouraud textured"].modifiers[-1].name.startswith("GL Lighting")
    with open(dump, "w") as file:
        json.dump(before, file)
    bpy.ops.wm.save_as_mainfile(filepath=blend)
    """
)


def _v010_source(into: Path) -> Path:
    archived = subprocess.run(["git", "-C", str(REPO_ROOT), "archive", "--format=tar", V010_COMMIT],
                              capture_output=True)
    if archived.returncode != 0:
        # A shallow clone lacks the history this fixture builds 0.1.0 from.
        pytest.skip(f"0.1.0's source (commit {V010_COMMIT}) is not in this clone (a shallow "
                    f"one?): {archived.stderr.decode(errors='replace').strip()}")
    archive = archived.stdout
    with tarfile.open(fileobj=io.BytesIO(archive)) as tar:
        tar.extractall(into, filter="data")
    return into


@pytest.fixture(scope="module")
def v010_file(tmp_path_factory) -> tuple[Path, dict]:
    """(the .blend 0.1.0 applied and saved, the dump of the file before it applied)."""
    root = tmp_path_factory.mktemp("v010")
    source = _v010_source(root / "source")
    built = subprocess.run([sys.executable, str(source / "tools" / "build_extension.py"),
                            "--out-dir", str(root / "dist"), "--source-dir", str(source)],
                           capture_output=True, text=True, check=True)
    zip_path = built.stdout.strip().splitlines()[-1]
    (root / "user").mkdir()
    blend, dump = root / "v010.blend", root / "before.json"
    script = root / "make.py"
    script.write_text(_WITH_V010)
    made = subprocess.run([sys.executable, str(script), str(SUPPORT_DIR), zip_path, str(blend),
                           str(dump)], capture_output=True, text=True, cwd=root,
                          env={**os.environ, "BLENDER_USER_RESOURCES": str(root / "user")})
    assert made.returncode == 0 and blend.exists(), made.stdout[-2000:] + made.stderr[-2000:]
    return blend, json.loads(dump.read_text())


def _dump() -> dict:
    td.settle()
    return json.loads(json.dumps({"file": td.dump_file(), "values": td.dump_values()}))


def _legacy_nodes(material: bpy.types.Material) -> list[str]:
    return [n.name for n in material.node_tree.nodes if n.get("gl_lighting") in
            ("model", "emission", "output")]


def test_revert_restores_a_v010_look_exactly(gl, v010_file):
    blend, before = v010_file
    bpy.ops.wm.open_mainfile(filepath=str(blend))
    assert all(_legacy_nodes(m) for m in bpy.data.materials)  # 0.1.0's look is there
    assert bpy.ops.gl_lighting.revert() == {"FINISHED"}  # the file's scene: 'Phong'
    assert bpy.context.scene.name == "Phong"
    gl.addon.look.revert(bpy.data.scenes["Gouraud"])
    td.assert_same(before, _dump(), "after 0.2.0's revert of 0.1.0's look")


def test_apply_takes_a_v010_look_over(gl, v010_file):
    blend, before = v010_file
    bpy.ops.wm.open_mainfile(filepath=str(blend))
    look = gl.addon.look
    for scene in bpy.data.scenes:
        look.apply(scene)
        assert scene.gl_lighting.is_applied
    for material in bpy.data.materials:
        nodes = material.node_tree.nodes
        assert len([n for n in nodes if n.name.startswith("GL Lighting Output")]) == 1
    for scene in bpy.data.scenes:
        look.revert(scene)
    td.assert_same(before, _dump(), "after 0.2.0's apply and revert of 0.1.0's look")


def test_an_edited_v010_look_is_left_as_it_is_and_said_so(gl, v010_file):
    """The user deleted 0.1.0's Emission node: what is left is no longer certainly 0.1.0's,
    so Revert names the material and changes nothing in it; the other materials revert."""
    blend, _ = v010_file
    bpy.ops.wm.open_mainfile(filepath=str(blend))
    edited = bpy.data.materials["Phong two_outputs"]
    edited.node_tree.nodes.remove(edited.node_tree.nodes["GL Lighting Emission"])
    kept = td.dump_material(edited)
    result = gl.addon.look.revert(bpy.data.scenes["Phong"])
    assert any("'Phong two_outputs' has a look of GL Lighting 0.1.0" in s
               for s in result.skipped), result.skipped
    assert td.dump_material(edited) == kept
    assert not _legacy_nodes(bpy.data.materials["Phong textured"])


def test_reverting_one_scene_of_a_v010_file_keeps_the_other_scenes_look(gl, v010_file):
    """0.1.0 applied both scenes: Revert in 'Phong' takes 'Phong''s look only; 'Gouraud''s
    materials keep their nodes and its objects their modifier, and its own Revert then
    gives the file back."""
    blend, before = v010_file
    bpy.ops.wm.open_mainfile(filepath=str(blend))
    gouraud = bpy.data.scenes["Gouraud"]
    materials = [m for m in bpy.data.materials if m.name.startswith("Gouraud")]
    shaded = [o for o in gouraud.objects if gl.addon.shading.vertex_shading.modifier(o) is not None
              or any(m.name.startswith("GL Lighting") for m in getattr(o, "modifiers", ()))]
    assert materials and shaded
    gl.addon.look.revert(bpy.data.scenes["Phong"])
    assert not _legacy_nodes(bpy.data.materials["Phong textured"])
    assert gouraud.gl_lighting.is_applied
    assert all(len(_legacy_nodes(m)) == 3 for m in materials), [m.name for m in materials]
    assert all(gl.addon.shading.vertex_shading.modifier(o) is not None for o in shaded)
    gl.addon.look.revert(gouraud)
    td.assert_same(before, _dump(), "after reverting each scene")


def test_a_cancelled_apply_leaves_a_v010_file_as_it_was(gl, v010_file, monkeypatch):
    """Apply takes the 0.1.0 look up before its first step; Esc after a step (the event loop
    evaluating between ticks), Ctrl-C in a script and a refused Apply take it back too."""
    blend, _ = v010_file
    bpy.ops.wm.open_mainfile(filepath=str(blend))
    # 0.1.0 saved before the drivers ran: run them all, each scene's while it is shown.
    for scene in bpy.data.scenes:
        bpy.context.window.scene = scene
        for id_ in [*bpy.data.node_groups, *bpy.data.materials]:
            id_.update_tag()
        td.settle()
    opened = _dump()
    monkeypatch.setattr(gl.addon.core.stepped, "TICK_SECONDS", 0.0)  # one step per tick

    def interrupt(done: int, total: int, name: str) -> None:
        if done == 1:
            raise KeyboardInterrupt

    for scene in bpy.data.scenes:
        bpy.context.window.scene = scene
        operator = FakeModal(gl, scene)
        assert run_modal(operator, esc_after=2)[-1] == {"CANCELLED"}
        td.assert_same(opened, _dump(), f"the 0.1.0 file after Esc in '{scene.name}'")
        with pytest.raises(KeyboardInterrupt):
            gl.addon.look.apply(scene, progress=interrupt)
        td.assert_same(opened, _dump(), f"the 0.1.0 file after Ctrl-C in '{scene.name}'")
        with pytest.raises(gl.addon.look.LookError, match="Nothing to light"):
            gl.addon.look.apply(scene, [])  # refused after the take-up
        td.assert_same(opened, _dump(), f"the 0.1.0 file after a refusal in '{scene.name}'")
