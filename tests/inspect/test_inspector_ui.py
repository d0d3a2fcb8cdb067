"""The inspector's 3D View sidebar panel, drawn headless into the recording layout of
``tests/support/ui_fakes.py``: its button, one row per light with swatches and numbers, the
sum, what clamping did, and the culled lights with their bounds."""

from __future__ import annotations

import bpy
import pytest
from scenes import GLScene
from ui_fakes import FakeLayout, Record, assert_names_exist, context_for, panel

pytestmark = pytest.mark.blender

PANEL = "VIEW3D_PT_gl_lighting_inspector"


def _scene() -> GLScene:
    s = GLScene(32, 24)
    s.camera((0.0, -6.0, 0.8), lens=60.0)
    material = s.material("Mat", diffuse=(0.9, 0.5, 0.2), specular=0.5, shininess=10.0)
    s.sphere("Ball", material, segments=32, rings=16)
    s.light("POINT", (3.0, -2.5, 1.5), name="Key", diffuse=(2.0, 1.0, 0.5))
    s.light("SUN", name="Sun", toward=(-1.0, -1.0, 0.5), diffuse=(0.2, 0.2, 0.2))
    s.light("POINT", (-3.0, -2.0, 1.0), name="Faint", diffuse=(2e-4, 2e-4, 2e-4),
            specular=(1e-4, 1e-4, 1e-4))
    s.scene.gl_lighting.tolerance = 1e-3
    s.apply()
    bpy.context.view_layer.objects.active = s.parts[0].obj
    return s


def _draw(scene) -> Record:
    record = Record()
    context = context_for(scene, bpy.context.view_layer.objects.active)
    assert panel(PANEL).poll(context)
    panel(PANEL).draw(type("Panel", (), {"layout": FakeLayout(record)})(), context)
    assert_names_exist(PANEL, record)
    return record


def _texts(record: Record) -> list[str]:
    return [label.text for label in record.labels]


def test_panel_is_in_the_3d_view_sidebar(gl):
    cls = panel(PANEL)
    assert (cls.bl_space_type, cls.bl_region_type, cls.bl_category) == \
        ("VIEW_3D", "UI", "GL Lighting")


def test_panel_before_and_after_inspecting(gl):
    s = _scene()
    before = _draw(s.scene)
    assert [(c.idname, c.kwargs.get("text")) for c in before.operators] == \
        [("gl_lighting.inspect", "Inspect under cursor")]
    assert not before.swatches
    assert any("3D cursor" in text for text in _texts(before))

    s.scene.cursor.location = (0.5, -0.8, 0.4)  # on the lit side, facing the bright Key
    assert bpy.ops.gl_lighting.inspect() == {"FINISHED"}
    keys = set(s.scene.keys())
    after = _draw(s.scene)
    assert set(s.scene.keys()) == keys  # drawing writes nothing
    texts = _texts(after)
    assert any(text.startswith("Ball · Mat") for text in texts)
    for name in ("Key (point)", "Sun (sun)"):
        assert name in texts, texts
    assert any(text.startswith("d ") and "att" in text and "spot" in text for text in texts)
    assert any(text.startswith("n·l") and "cosine" in text for text in texts)
    assert sum(text.startswith("sum ") for text in texts) == 1
    # Key's diffuse (2, 1, 0.5) with d_m (0.9, 0.5, 0.2) saturates red: clamping shows.
    assert any(text.startswith("Clamped: R ") and "→ 1" in text for text in texts), texts
    culled = [text for text in texts if text.startswith("Faint: bound ")]
    assert len(culled) == 1 and "Faint (point)" not in texts
    # Swatches: emission, global ambient, 5 per used light, sum, colour, 1 per culled light.
    assert len(after.swatches) == 2 + 5 * 2 + 2 + 1
    assert all(len(c) == 4 and all(0.0 <= v <= 1.0 for v in c) for c in after.swatches)


def test_panel_without_clamping_says_so(gl):
    s = _scene()
    s.scene.gl_lighting.clamp = False
    s.scene.cursor.location = (0.5, -0.8, 0.4)
    assert bpy.ops.gl_lighting.inspect() == {"FINISHED"}
    texts = _texts(_draw(s.scene))
    assert any(text.startswith("Clamp off") for text in texts)
    assert not any(text.startswith("Clamped") for text in texts)


def test_disable_removes_the_panel_and_the_operator(gl):
    import blender_utils

    blender_utils.disable()
    try:
        for idname in (PANEL, "GL_LIGHTING_OT_inspect"):
            assert not hasattr(bpy.types, idname), f"{idname} left registered"
    finally:
        blender_utils.enable()
    assert hasattr(bpy.types, PANEL)
