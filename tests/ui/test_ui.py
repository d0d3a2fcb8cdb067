"""The add-on's UI, headless: panels drawn into a recording layout, the Add-menu entry and its
operator.

Blender only draws panels in a window, so every panel's ``draw`` runs here on a fake
``UILayout`` that records each call and checks it against the real ``UILayout`` RNA (method,
keyword and icon names); every recorded ``prop(data, name)`` must then name a property that
exists on ``data`` and every ``operator(idname)`` an operator that exists, before and after
Apply, so a misspelt name fails here instead of drawing an empty row in Blender.
"""

from __future__ import annotations

import importlib
from types import SimpleNamespace

import blender_utils
import bpy
import pytest
from ui_fakes import (
    FakeLayout,
    Record,
    _cube_with,
    _link,
    _material,
    assert_names_exist,
    build_scene,
    context_for,
    draw,
    panel,
    panel_classes,
)


def _module(name: str):
    """A submodule of the installed add-on, looked up now (tests may re-enable it)."""
    return importlib.import_module(f"{blender_utils.addon_module_name}.{name}")


def _parameters():
    return _module("node_groups.equation.parameters")


# --------------------------------------------------------------------------- recording layout












# --------------------------------------------------------------------------- scene and drawing


















def every_draw(scene_data: SimpleNamespace) -> list[tuple[str, Record]]:
    """Each panel drawn for each object it polls true for."""
    drawn = []
    objects = [scene_data.camera, scene_data.cube, *scene_data.lights.values()]
    for cls in panel_classes():
        for obj in objects:
            context = context_for(scene_data.scene, obj)
            if cls.poll(context):
                drawn.append((f"{cls.__name__} for {obj.name}", draw(cls, context)))
    return drawn




def _keys(ids) -> dict[str, set[str]]:
    """Custom properties of each ID; not 4.2's storage of the registered ``gl_lighting``
    pointer, which Blender itself creates on first access (5.0 keeps it elsewhere)."""
    return {id_.name_full: set(id_.keys()) - {"gl_lighting"} for id_ in ids}


# --------------------------------------------------------------------------- panels


def test_addon_registers_four_properties_panels(gl):
    properties = [cls for cls in panel_classes() if cls.bl_space_type == "PROPERTIES"]
    assert {cls.bl_context for cls in properties} == {"scene", "data", "material", "object"}
    for cls in properties:
        assert cls.bl_label == "GL Lighting"
        assert cls.bl_region_type == "WINDOW"


@pytest.mark.parametrize("applied", [False, True], ids=["before_apply", "after_apply"])
def test_every_drawn_property_and_operator_exists(gl, applied):
    scene_data = build_scene()
    if applied:
        assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    drawn = every_draw(scene_data)
    drawn_panels = {where.split(" ")[0] for where, _ in drawn}
    assert drawn_panels == {cls.__name__ for cls in panel_classes()}
    assert sum(len(r.props) for _, r in drawn) > 20
    for where, record in drawn:
        assert_names_exist(where, record)


def test_values_use_the_custom_property_once_it_exists(gl):
    parameters = _parameters()
    scene_data = build_scene()
    light = scene_data.lights["SPOT"].data  # a spot draws every light value
    context = context_for(scene_data.scene, scene_data.lights["SPOT"])

    before = draw(panel("DATA_PT_gl_lighting_light"), context)
    proxies = {c.name for c in before.props if c.data == light.gl_lighting}
    assert {p.name for p in parameters.LIGHT_PARAMETERS} <= proxies
    assert not any(c.name.startswith('["') for c in before.props)

    light.gl_lighting.diffuse = (0.5, 0.25, 1.0)  # creates ["gl_diffuse"] only
    middle = draw(panel("DATA_PT_gl_lighting_light"), context)
    assert any(c.data == light and c.name == '["gl_diffuse"]' for c in middle.props)
    assert not any(c.data == light.gl_lighting and c.name == "diffuse" for c in middle.props)
    assert any(c.data == light.gl_lighting and c.name == "ambient" for c in middle.props)

    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    for obj, idname, id_, table in (
            (scene_data.lights["SPOT"], "DATA_PT_gl_lighting_light", light,
             parameters.LIGHT_PARAMETERS),
            (scene_data.cube, "MATERIAL_PT_gl_lighting", scene_data.material,
             parameters.MATERIAL_PARAMETERS),
            (scene_data.cube, "SCENE_PT_gl_lighting", scene_data.scene,
             parameters.SCENE_PARAMETERS)):
        record = draw(panel(idname), context_for(scene_data.scene, obj))
        custom = {c.name for c in record.props if c.data == id_}
        assert {f'["{p.key}"]' for p in table} <= custom, idname
        labels = {c.kwargs.get("text") for c in record.props if c.data == id_}
        assert {p.label for p in table} <= labels, idname
        proxy_names = {c.name for c in record.props if c.data == id_.gl_lighting}
        assert not proxy_names & {p.name for p in table}, idname


def test_scene_panel_draws_apply_revert_and_switches(gl):
    scene_data = build_scene()
    record = draw(panel("SCENE_PT_gl_lighting"), context_for(scene_data.scene, None))
    idnames = [c.idname for c in record.operators]
    assert "gl_lighting.apply" in idnames and "gl_lighting.revert" in idnames
    assert any(c.properties.values.get("selected_only") is True for c in record.operators)
    drawn = {c.name for c in record.props if c.data == scene_data.scene.gl_lighting}
    assert {"local_viewer", "two_sided", "specular_model", "clamp", "shading"} <= drawn
    assert not any("nodes to every material" in label.text for label in record.labels)


def test_object_panel_draws_the_object_shading(gl):
    scene_data = build_scene()
    context = context_for(scene_data.scene, scene_data.cube)
    drawn = draw(panel("OBJECT_PT_gl_lighting"), context)
    assert [(c.data, c.name) for c in drawn.props] == [(scene_data.cube.gl_lighting, "shading")]
    assert not panel("OBJECT_PT_gl_lighting").poll(context_for(scene_data.scene,
                                                               scene_data.camera))


def test_material_panel_draws_apply_revert_and_node_count(gl):
    scene_data = build_scene()
    context = context_for(scene_data.scene, scene_data.cube)
    before = draw(panel("MATERIAL_PT_gl_lighting"), context)
    assert {"gl_lighting.apply", "gl_lighting.revert"} <= {c.idname for c in before.operators}
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    after = draw(panel("MATERIAL_PT_gl_lighting"), context)
    counts = [c for c in after.props
              if c.data == scene_data.material.gl_lighting and c.name == "node_count"]
    assert counts, "node count not drawn"
    assert scene_data.material.bl_rna.properties["gl_lighting"].fixed_type \
        .properties["node_count"].is_readonly
    assert scene_data.material.gl_lighting.node_count > 0


def test_light_panel_per_type(gl):
    scene_data = build_scene()
    records = {t: draw(panel("DATA_PT_gl_lighting_light"),
                       context_for(scene_data.scene, obj))
               for t, obj in scene_data.lights.items()}

    area = records["AREA"]
    assert any("no OpenGL counterpart" in c.text and "ignored" in c.text and c.icon == "ERROR"
               for c in area.labels)
    assert not area.props, "area lights are ignored: no GL values to edit"

    spot = records["SPOT"]
    assert any("Blend" in c.text and "ignored" in c.text for c in spot.labels)
    cutoff = [c for c in spot.props if c.name == "spot_cutoff"]
    assert cutoff and cutoff[0].data == scene_data.lights["SPOT"].data.gl_lighting
    assert any(c.name == "spot_exponent" for c in spot.props)
    assert any(c.name == "constant_attenuation" for c in spot.props)

    sun = records["SUN"]
    assert not any("attenuation" in c.name for c in sun.props)
    assert not any(c.name in {"spot_exponent", "spot_cutoff"} for c in sun.props)
    for t in ("POINT", "SPOT", "SUN"):
        assert any(c.name == "mode" for c in records[t].props), t
        assert not any("no OpenGL counterpart" in c.text for c in records[t].labels), t


def test_light_panel_physical_mode_greys_out_classic_values(gl):
    scene_data = build_scene()
    obj = scene_data.lights["POINT"]
    context = context_for(scene_data.scene, obj)
    classic = draw(panel("DATA_PT_gl_lighting_light"), context)
    values = [c for c in classic.props if c.name == "diffuse"]
    assert values and all(c.enabled for c in values)
    assert not any("Derived" in c.text for c in classic.labels)

    obj.data.gl_lighting.mode = "PHYSICAL"
    physical = draw(panel("DATA_PT_gl_lighting_light"), context)
    assert any("Derived" in c.text for c in physical.labels)
    names = {p.name for p in _parameters().LIGHT_PARAMETERS}
    greyed = [c for c in physical.props if c.name in names]
    assert greyed and not any(c.enabled for c in greyed)
    assert [c.enabled for c in physical.props if c.name == "mode"] == [True]


def test_more_than_eight_lights_shows_a_cost_note(gl):
    scene_data = build_scene()  # 3 GL lights + 1 area light

    def noted() -> dict[str, bool]:
        result = {}
        for idname, obj in (("SCENE_PT_gl_lighting", None),
                            ("DATA_PT_gl_lighting_light", scene_data.lights["POINT"])):
            record = draw(panel(idname), context_for(scene_data.scene, obj))
            result[idname] = any("more than GL's 8" in c.text for c in record.labels)
        return result

    assert noted() == {"SCENE_PT_gl_lighting": False, "DATA_PT_gl_lighting_light": False}
    for i in range(6):
        _link(f"Extra {i}", bpy.data.lights.new(f"Extra {i}", "POINT"))
    assert noted() == {"SCENE_PT_gl_lighting": True, "DATA_PT_gl_lighting_light": True}


def test_drawing_writes_no_data(gl):
    scene_data = build_scene()
    ids = [scene_data.scene, scene_data.material, *(o.data for o in scene_data.lights.values())]
    before = _keys(ids)
    groups = len(bpy.data.node_groups)
    every_draw(scene_data)
    assert _keys(ids) == before
    assert not any(k.startswith("gl_") for keys in before.values() for k in keys)
    assert len(bpy.data.node_groups) == groups


def test_polls(gl):
    scene_data = build_scene()
    scene = scene_data.scene
    light_panel = panel("DATA_PT_gl_lighting_light")
    material_panel = panel("MATERIAL_PT_gl_lighting")
    scene_panel = panel("SCENE_PT_gl_lighting")

    for obj in scene_data.lights.values():
        assert light_panel.poll(context_for(scene, obj)), obj.name
    for obj in (scene_data.camera, scene_data.cube, None):
        assert not light_panel.poll(context_for(scene, obj))

    assert material_panel.poll(context_for(scene, scene_data.cube))
    for obj in (scene_data.camera, scene_data.lights["POINT"], None):
        assert not material_panel.poll(context_for(scene, obj))
    bare = _cube_with(_material("Other"))
    bare.data.materials.clear()
    assert not material_panel.poll(context_for(scene, bare))

    assert scene_panel.poll(context_for(scene, None))
    assert not scene_panel.poll(SimpleNamespace(scene=None))


# --------------------------------------------------------------------------- Add menu


def _group_nodes(tree: bpy.types.NodeTree) -> list[bpy.types.Node]:
    return [n for n in tree.nodes if n.bl_idname == "ShaderNodeGroup"]


def test_add_menu_entry_is_appended_once_to_the_shader_add_menu(gl):
    menus = _module("addon.ui.menus")
    target = menus.add_menu_class()
    assert target.__name__ == "NODE_MT_shader_node_add_all"  # 4.2 and 5.0 alike
    ours = [f for f in target._dyn_ui_initialize()
            if getattr(f, "__module__", "").startswith(blender_utils.addon_module_name)]
    assert ours == [menus.draw_add_menu]

    record = Record()
    shader = SimpleNamespace(layout=FakeLayout(record))
    menus.draw_add_menu(shader, SimpleNamespace(space_data=SimpleNamespace(
        type="NODE_EDITOR", tree_type="ShaderNodeTree")))
    assert record.menus == ["NODE_MT_gl_lighting_add"]
    assert getattr(bpy.types, record.menus[0]).bl_label == "GL Lighting"

    record = Record()
    menus.draw_add_menu(SimpleNamespace(layout=FakeLayout(record)), SimpleNamespace(
        space_data=SimpleNamespace(type="NODE_EDITOR", tree_type="GeometryNodeTree")))
    assert record.menus == []


def test_submenu_lists_every_library_group(gl):
    library = _module("node_groups.library")
    record = Record()
    bpy.types.NODE_MT_gl_lighting_add.draw(SimpleNamespace(layout=FakeLayout(record)),
                                           bpy.context)
    assert {c.idname for c in record.operators} == {"gl_lighting.add_group"}
    assert [c.properties.values["name"] for c in record.operators] == library.GROUP_NAMES
    assert [c.kwargs["text"] for c in record.operators] == library.GROUP_NAMES


def test_add_group_adds_every_library_group_without_duplicates(gl):
    library = _module("node_groups.library")
    material = _material()
    _cube_with(material)
    tree = material.node_tree
    assert tree is not None
    for _ in range(2):
        for name in library.GROUP_NAMES:
            assert bpy.ops.gl_lighting.add_group(name=name) == {"FINISHED"}
    nodes = _group_nodes(tree)
    assert sorted(n.node_tree.name for n in nodes) == sorted(library.GROUP_NAMES * 2)
    assert tree.nodes.active == nodes[-1] and nodes[-1].select
    names = [g.name for g in bpy.data.node_groups]
    assert not [n for n in names if "." in n and n.rsplit(".", 1)[1].isdigit()], names
    assert set(library.GROUP_NAMES) <= set(names)
    for node in nodes:
        assert node.node_tree.users >= 1 and len(node.outputs) == 1


def test_add_group_errors_clearly(gl):
    with pytest.raises(RuntimeError, match="no shader node tree"):  # nothing active
        bpy.ops.gl_lighting.add_group(name="GL Ambient")
    _cube_with(_material())
    with pytest.raises(RuntimeError, match="no library group"):
        bpy.ops.gl_lighting.add_group(name="GL Nothing")
    assert "GL Ambient" not in bpy.data.node_groups


def test_disable_removes_panels_menu_and_operator(gl):
    menu_class = _module("addon.ui.menus").add_menu_class()
    blender_utils.disable()
    try:
        for idname in ("SCENE_PT_gl_lighting", "DATA_PT_gl_lighting_light",
                       "MATERIAL_PT_gl_lighting", "NODE_MT_gl_lighting_add",
                       "GL_LIGHTING_OT_add_group"):
            assert not hasattr(bpy.types, idname), f"{idname} left registered"
        left = [f for f in menu_class._dyn_ui_initialize()
                if getattr(f, "__module__", "").startswith(blender_utils.addon_module_name)]
        assert not left, "the Add-menu entry was not removed"
    finally:
        blender_utils.enable()
    assert hasattr(bpy.types, "NODE_MT_gl_lighting_add")


def test_code_buttons_in_the_scene_light_and_material_tabs(gl):
    scene_data = build_scene()
    record = draw(panel("SCENE_PT_gl_lighting"), context_for(scene_data.scene, None))
    exports = [c.properties.values.get("target") for c in record.operators
               if c.idname == "gl_lighting.export_code"]
    assert exports == ["GLSL", "GLSL_ES", "GODOT", "GL_CALLS"]
    imports = [c.properties.values for c in record.operators
               if c.idname == "gl_lighting.import_code"]
    assert imports == [{}, {"clipboard": True}]
    assert any(label.text == "Export Code" for label in record.labels)
    assert any(label.text == "Import Code" for label in record.labels)
    for idname, obj, what in (("DATA_PT_gl_lighting_light", scene_data.lights["SPOT"], "LIGHT"),
                              ("MATERIAL_PT_gl_lighting", scene_data.cube, "MATERIAL")):
        record = draw(panel(idname), context_for(scene_data.scene, obj))
        copies = [c.properties.values.get("what") for c in record.operators
                  if c.idname == "gl_lighting.copy_gl_calls"]
        assert copies == [what], idname
