"""Long Apply: it shows progress, Esc cancels it with the file left exactly as it was, and
10,000 objects apply without a traceback.

Blender runs modal operators only with an event loop, which background mode lacks: the
Apply operator's modal methods run here on a plain object, fed TIMER and ESC events.
"""

from __future__ import annotations

import time
from types import SimpleNamespace

import bpy
import numpy as np
import pytest
import tree_dump as td
from modal import (
    FakeModal,
    run_modal,
)

pytestmark = pytest.mark.blender




def _snapshot() -> dict:
    td.settle()
    return {"file": td.dump_file(), "values": td.dump_values(),
            "applied": [s.gl_lighting.is_applied for s in bpy.data.scenes]}


def _scene(lights: int = 3) -> bpy.types.Scene:
    """Two materials on four objects, two of them lit per vertex, under ``lights`` lights."""
    scene = td.basic_scene()
    materials = [td.new_material(f"M{i}") for i in range(2)]
    for i in range(4):
        obj = td.add_mesh_object(f"Object{i}", materials[i % 2], location=(i - 1.5, 0, 0))
        if i >= 2:
            obj.gl_lighting.shading = "GOURAUD"
    for i in range(1, lights):
        td.add_light(scene, f"Lamp{i}", ("SPOT", "SUN", "POINT")[i % 3], (i, -4.0, 2.0))
    return scene




@pytest.mark.parametrize("reapply", [False, True], ids=["first", "after_a_light_added"])
def test_esc_leaves_the_file_as_it_was(gl, monkeypatch, reapply):
    monkeypatch.setattr(gl.addon.core.stepped, "TICK_SECONDS", 0.0)  # one step per tick
    scene = _scene()
    if reapply:
        assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
        monkeypatch.setattr(gl.addon.look.sync, "_busy", True)  # no live rebuild: Apply's to do
        td.add_light(scene, "Late", "SPOT", (0.0, -5.0, 1.0))  # every model is rebuilt
    before = _snapshot()
    operator = FakeModal(gl, scene)
    job = operator._job
    steps = job.total
    assert steps == 6  # two materials, four objects
    results = run_modal(operator, esc_after=steps - 1)  # the last object's step is left
    assert results[-1] == {"CANCELLED"} and job.done == steps - 1
    assert any("cancelled" in text for _, text in operator.reports)
    assert operator._job is None
    td.assert_same(before, _snapshot(), "the file after Esc")
    # The steps had built groups (so the cancel took something away): run to the end.
    operator = FakeModal(gl, scene)
    assert run_modal(operator, esc_after=None)[-1] == {"FINISHED"}
    assert td.diff(before["file"], _snapshot()["file"])


def test_ctrl_c_in_a_script_leaves_the_file_as_it_was(gl):
    """``look.apply``'s progress callback is where a script (or Ctrl-C) stops it."""
    scene = _scene()
    before = _snapshot()
    seen = []

    def interrupt(done: int, total: int, name: str) -> None:
        seen.append((done, total, name))
        if done == 3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        gl.addon.look.apply(scene, progress=interrupt)
    assert [(done, total) for done, total, _ in seen] == [(0, 6), (1, 6), (2, 6), (3, 6)]
    names = [name for _, _, name in seen]  # the materials' steps, then the objects'
    assert sorted(names[:2]) == ["M0", "M1"] and names[2].startswith("Object")
    td.assert_same(before, _snapshot(), "the file after Ctrl-C")


def test_ten_thousand_objects_apply_with_progress(gl, capfd):
    """10,000 objects (four meshes, two materials each): Apply finishes, prints its
    progress in the background, re-apply and revert work."""
    scene = td.basic_scene()
    materials = [td.new_material(f"M{i}") for i in range(8)]
    meshes = [td.grid_mesh(f"Quad{i}") for i in range(4)]
    for i, mesh in enumerate(meshes):
        mesh.materials.append(materials[2 * i])
        mesh.materials.append(materials[2 * i + 1])
    collection = scene.collection
    for i in range(10_000):
        obj = bpy.data.objects.new(f"O{i:05d}", meshes[i % 4])
        obj.location = (i % 100, 0.0, i // 100)
        collection.objects.link(obj)
    capfd.readouterr()
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    out = capfd.readouterr().out
    lines = [line for line in out.splitlines() if line.startswith("GL apply: ")]
    assert lines[0].startswith("GL apply: 0/10008 M") and lines[-1] == "GL apply: 10008/10008 done"
    assert 100 <= len(lines) <= 102  # a line per percent
    assert "applied to 8 material(s) on 10000 object(s)" in out
    assert all(m.gl_lighting.node_count > 0 for m in materials)
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    assert bpy.ops.gl_lighting.revert() == {"FINISHED"}
    assert not any(g.name.startswith("GL ") for g in bpy.data.node_groups)


class _Bar:
    """A window manager's progress indicator, recorded."""

    def __init__(self) -> None:
        self.values: list[float] = []

    def progress_begin(self, low: float, high: float) -> None:
        self.range = (low, high)

    def progress_update(self, value: float) -> None:
        self.values.append(value)

    def progress_end(self) -> None:
        pass


def test_the_progress_bar_follows_the_work(gl, monkeypatch):
    """Apply's steps differ in cost a thousandfold: a material step that builds its model
    group (16 lights), an object step whose vertex model is new, and forty steps whose
    groups are built. Before each step the bar stands within 0.25 of the share of the
    steps' time (this process's CPU time) spent so far; counted evenly it stands more than
    0.25 off (at 1/46 after the first material, against about a quarter of the time).
    Modal, the bar after a tick is where the callback's stood before the next step."""
    scene = _scene(lights=16)
    bpy.data.materials["M1"].gl_lighting.emission = (0.2, 0.2, 0.2)  # a model of its own
    for i in range(40):
        td.add_mesh_object(f"Plain{i:02d}", bpy.data.materials["M0"], location=(i, 3.0, 0))
    job = gl.addon.look.start_apply(scene)
    assert job.total == 46
    bar = _Bar()
    report = gl.addon.core.stepped.progress_reporter(SimpleNamespace(window_manager=bar),
                                                "GL apply", job)
    samples = []

    def record(done: int, total: int, name: str) -> None:
        report(done, total, name)
        samples.append(time.process_time())

    gl.addon.core.stepped.run(job, record)
    spent = np.array(samples) - samples[0]
    share = spent / spent[-1]
    print("bar", np.round(bar.values, 3).tolist(), "time", np.round(share, 3).tolist())
    assert bar.range == (0.0, 1.0) and bar.values[0] == 0.0 and bar.values[-1] == 1.0
    assert np.abs(np.array(bar.values) - share).max() <= 0.25
    even = np.linspace(0.0, 1.0, len(share))  # the bar counting steps evenly
    assert np.abs(even - share).max() > 0.25  # which this test would fail

    bpy.ops.wm.read_homefile(use_empty=True)  # the same modal
    monkeypatch.setattr(gl.addon.core.stepped, "TICK_SECONDS", 0.0)  # one step per tick
    scene = _scene(lights=16)
    bpy.data.materials["M1"].gl_lighting.emission = (0.2, 0.2, 0.2)
    for i in range(40):
        td.add_mesh_object(f"Plain{i:02d}", bpy.data.materials["M0"], location=(i, 3.0, 0))
    modal = _Bar()
    run_modal(FakeModal(gl, scene), esc_after=None, window_manager=modal)
    np.testing.assert_allclose(modal.values, bar.values[1:])
