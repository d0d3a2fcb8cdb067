"""Headless stand-ins for Blender's UI: a layout that records what a panel draws, and a
context to draw it in."""

from __future__ import annotations

from types import SimpleNamespace

import blender_utils
import bpy
import pytest

UILAYOUT = bpy.types.UILayout.bl_rna


ICONS = set(UILAYOUT.functions["prop"].parameters["icon"].enum_items.keys())


LIGHT_TYPES = ("POINT", "SPOT", "SUN", "AREA")


class Record:
    def __init__(self) -> None:
        self.props: list[SimpleNamespace] = []
        self.operators: list[SimpleNamespace] = []
        self.labels: list[SimpleNamespace] = []
        self.menus: list[str] = []
        self.swatches: list[tuple[float, ...]] = []


def _check_call(function: str, kwargs: dict) -> None:
    parameters = UILAYOUT.functions[function].parameters
    for key, value in kwargs.items():
        assert key in parameters, f"UILayout.{function}() has no keyword {key!r}"
        if key == "icon":
            assert value in ICONS, f"unknown icon {value!r} in UILayout.{function}()"


def _operator_rna(idname: str):
    """The operator's RNA type; fails the test if no such operator is registered."""
    module, _, name = idname.partition(".")
    assert module and name, f"malformed operator idname {idname!r}"
    try:
        return getattr(getattr(bpy.ops, module), name).get_rna_type()
    except KeyError:
        pytest.fail(f"the UI calls operator {idname!r}, which does not exist")


class OperatorProperties:
    """What ``layout.operator()`` returns: only the operator's own properties can be set."""

    def __init__(self, idname: str) -> None:
        object.__setattr__(self, "_rna", _operator_rna(idname))
        object.__setattr__(self, "values", {})

    def __setattr__(self, name: str, value) -> None:
        assert name in self._rna.properties, f"{self._rna.identifier} has no property {name!r}"
        self.values[name] = value


class FakeLayout:
    """Records prop/operator/label/menu calls; sub-layouts record into the same Record."""

    def __init__(self, record: Record, parent: FakeLayout | None = None) -> None:
        object.__setattr__(self, "_record", record)
        object.__setattr__(self, "_parent", parent)
        object.__setattr__(self, "_settings", {})

    # layout attributes (enabled, active, alert, use_property_split, ...)
    def __setattr__(self, name: str, value) -> None:
        assert name in UILAYOUT.properties, f"UILayout has no attribute {name!r}"
        self._settings[name] = value

    def __getattr__(self, name: str):
        if name in UILAYOUT.properties:
            if name in self._settings:
                return self._settings[name]
            if self._parent is not None:
                return getattr(self._parent, name)
            return UILAYOUT.properties[name].default
        if name in UILAYOUT.functions:
            raise NotImplementedError(f"FakeLayout does not record UILayout.{name}() yet")
        raise AttributeError(f"UILayout has no {name!r}")

    def _enabled(self) -> bool:
        here = self._settings.get("enabled", True)
        return here and (self._parent is None or self._parent._enabled())

    def _sub(self, function: str, kwargs: dict) -> FakeLayout:
        _check_call(function, kwargs)
        return FakeLayout(self._record, self)

    def row(self, **kwargs):
        return self._sub("row", kwargs)

    def column(self, **kwargs):
        return self._sub("column", kwargs)

    def box(self, **kwargs):
        return self._sub("box", kwargs)

    def split(self, **kwargs):
        return self._sub("split", kwargs)

    def grid_flow(self, **kwargs):
        return self._sub("grid_flow", kwargs)

    def column_flow(self, **kwargs):
        return self._sub("column_flow", kwargs)

    def prop(self, data, property, **kwargs) -> None:  # noqa: A002 (UILayout's own name)
        _check_call("prop", kwargs)
        self._record.props.append(SimpleNamespace(data=data, name=property, kwargs=kwargs,
                                                  enabled=self._enabled()))

    def operator(self, operator, **kwargs) -> OperatorProperties:
        _check_call("operator", kwargs)
        properties = OperatorProperties(operator)
        self._record.operators.append(SimpleNamespace(idname=operator, kwargs=kwargs,
                                                      properties=properties))
        return properties

    def operator_menu_enum(self, operator, property, **kwargs) -> None:
        _check_call("operator_menu_enum", kwargs)
        properties = OperatorProperties(operator)
        rna = properties._rna.properties
        assert property in rna and rna[property].type == "ENUM", \
            f"{operator} has no enum property {property!r}"
        self._record.operators.append(SimpleNamespace(idname=operator, kwargs=kwargs,
                                                      properties=properties))

    def label(self, **kwargs) -> None:
        _check_call("label", kwargs)
        self._record.labels.append(SimpleNamespace(text=kwargs.get("text", ""),
                                                   icon=kwargs.get("icon", "NONE")))

    def menu(self, menu, **kwargs) -> None:
        _check_call("menu", kwargs)
        self._record.menus.append(menu)

    def separator(self, **kwargs) -> None:
        _check_call("separator", kwargs)

    def template_node_socket(self, **kwargs) -> None:
        _check_call("template_node_socket", kwargs)
        self._record.swatches.append(tuple(kwargs.get("color", ())))


def _link(name: str, data) -> bpy.types.Object:
    obj = bpy.data.objects.new(name, data)
    bpy.context.scene.collection.objects.link(obj)
    return obj


def _material(name: str = "Plastic") -> bpy.types.Material:
    material = bpy.data.materials.new(name)
    if bpy.app.version < (5, 0, 0):
        material.use_nodes = True
    return material


def _cube_with(material: bpy.types.Material) -> bpy.types.Object:
    mesh = bpy.data.meshes.new("Cube")
    mesh.from_pydata([(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)], [], [(0, 1, 2, 3)])
    mesh.materials.append(material)
    obj = _link("Cube", mesh)
    bpy.context.view_layer.objects.active = obj
    return obj


def build_scene() -> SimpleNamespace:
    scene = bpy.context.scene
    camera = _link("Camera", bpy.data.cameras.new("Camera"))
    camera.location = (0.0, -5.0, 1.0)
    scene.camera = camera
    lights = {t: _link(f"Light {t}", bpy.data.lights.new(f"Light {t}", t)) for t in LIGHT_TYPES}
    material = _material()
    cube = _cube_with(material)
    return SimpleNamespace(scene=scene, camera=camera, lights=lights, material=material,
                           cube=cube)


def context_for(scene: bpy.types.Scene, obj: bpy.types.Object | None) -> SimpleNamespace:
    """What the Properties editor gives a panel for ``obj``'s tabs."""
    data = obj.data if obj is not None else None
    return SimpleNamespace(
        scene=scene, view_layer=bpy.context.view_layer, object=obj, active_object=obj,
        light=data if isinstance(data, bpy.types.Light) else None,
        camera=data if isinstance(data, bpy.types.Camera) else None,
        mesh=data if isinstance(data, bpy.types.Mesh) else None,
        material=obj.active_material if obj is not None else None,
        space_data=SimpleNamespace(type="PROPERTIES"), region=None,
        preferences=bpy.context.preferences,
    )


def panel_classes() -> list[type]:
    """Every Panel subclass that this add-on registered."""
    prefix = blender_utils.addon_module_name + "."
    found = [cls for cls in bpy.types.Panel.__subclasses__()
             if cls.__module__.startswith(prefix) and cls.is_registered]
    assert found, "the add-on registered no panels"
    return found


def panel(idname: str) -> type:
    cls = getattr(bpy.types, idname, None)
    assert cls is not None, f"panel {idname} is not registered"
    return cls


def draw(panel_cls: type, context) -> Record:
    record = Record()
    panel_cls.draw(SimpleNamespace(layout=FakeLayout(record)), context)
    return record


def assert_names_exist(where: str, record: Record) -> None:
    for call in record.props:
        if call.name.startswith('["'):
            assert call.name.endswith('"]'), f"{where}: malformed path {call.name!r}"
            key = call.name[2:-2]
            assert key in call.data, f"{where}: {call.data!r} has no custom property {key!r}"
        else:
            assert call.name in call.data.bl_rna.properties, \
                f"{where}: {call.data.bl_rna.identifier} has no property {call.name!r}"
    for call in record.operators:
        _operator_rna(call.idname)
