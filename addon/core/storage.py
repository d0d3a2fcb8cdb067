"""GL values stored as plain custom properties on their data-blocks.

A value set through ``X.gl_lighting.<name>`` lands in ``X["gl_<name>"]`` (see
``node_groups/equation/parameters.py`` for why), carries min/max/description for the UI,
and tags the data-block so drivers re-evaluate at once.
"""

from __future__ import annotations

import math

import bpy

from ...node_groups.equation.parameters import Parameter, raw_problem

Value = float | tuple[float, float, float]


def get_value(id_: bpy.types.ID, parameter: Parameter) -> Value:
    """The value the look uses: the property clamped to its range (as the drivers clamp
    it), or the default when there is none or it is not of the parameter's type."""
    raw = id_.get(parameter.key)
    if raw is None or raw_problem(parameter, raw):
        return parameter.default
    return validated(parameter, raw)


def get_color(id_: bpy.types.ID, parameter: Parameter) -> tuple[float, float, float]:
    """:func:`get_value` of a colour parameter."""
    value = get_value(id_, parameter)
    assert isinstance(value, tuple), parameter.key
    return value


def get_float(id_: bpy.types.ID, parameter: Parameter) -> float:
    """:func:`get_value` of a float parameter."""
    value = get_value(id_, parameter)
    assert not isinstance(value, tuple), parameter.key
    return value


def problem(id_: bpy.types.ID, parameter: Parameter) -> str | None:
    """A message naming the property if its raw value cannot be read as the GL value."""
    raw = id_.get(parameter.key)
    reason = None if raw is None else raw_problem(parameter, raw)
    if reason is None:
        return None
    shown = raw.to_dict() if hasattr(raw, "to_dict") else (
        raw.to_list() if hasattr(raw, "to_list") else raw)
    return (f"{id_.id_type.lower()} '{id_.name}': {parameter.key} = {shown!r} is "
            f"{reason}: treated as its default {parameter.default}")


def is_default(id_: bpy.types.ID, parameter: Parameter) -> bool:
    """Whether the property holds exactly the default (a value of another type does not)."""
    raw = id_.get(parameter.key)
    return raw is not None and raw_problem(parameter, raw) is None and \
        get_value(id_, parameter) == parameter.default


def validated(parameter: Parameter, value) -> Value:
    """The value as stored: clamped to the parameter's range, as Blender clamps any
    property (infinity becomes the maximum). NaN has no place in the range: ValueError
    naming the GL parameter, and nothing is stored."""
    values = tuple(float(c) for c in value) if parameter.is_color else (float(value),)
    if any(math.isnan(v) for v in values):
        raise ValueError(f"{parameter.gl_name} cannot be NaN; the value was left unchanged")
    low, high = parameter.min, parameter.max
    if parameter.is_color:
        red, green, blue = (min(max(v, low), high) for v in values)
        return red, green, blue
    return min(max(values[0], low), high)


def ensure(id_: bpy.types.ID, parameter: Parameter) -> bool:
    """Create the custom property with its default and UI data; True if it was created."""
    if parameter.key in id_:
        return False
    id_[parameter.key] = parameter.default
    ui = id_.id_properties_ui(parameter.key)
    ui.update(min=parameter.min, max=parameter.max, soft_min=0.0,
              soft_max=parameter.soft_max, description=parameter.tooltip,
              default=parameter.default)
    if parameter.is_color:
        ui.update(subtype="COLOR")
    id_.update_tag()  # the evaluated copy, which drivers read, must get the new property
    return True


def set_value(id_: bpy.types.ID, parameter: Parameter, value) -> None:
    value = validated(parameter, value)
    ensure(id_, parameter)
    id_[parameter.key] = value
    id_.update_tag()


def is_animated(id_: bpy.types.ID, path_start: str) -> bool:
    """Whether an F-curve or driver of ``id_`` writes a path starting with ``path_start``."""
    anim = getattr(id_, "animation_data", None)
    if anim is None:
        return False
    curves = list(anim.drivers)
    if anim.action is not None:
        curves += list(_action_fcurves(anim.action, anim))
    return any(fc.data_path.startswith(path_start) for fc in curves)


def _action_fcurves(action: bpy.types.Action, anim) -> list:
    """F-curves of an action: legacy (``action.fcurves``) or layered (Blender 4.4+)."""
    if hasattr(action, "layers") and action.layers:
        slot = getattr(anim, "action_slot", None)
        curves = []
        for layer in action.layers:
            for strip in layer.strips:
                bag = strip.channelbag(slot) if slot is not None else None
                if bag is not None:
                    curves += list(bag.fcurves)
        return curves
    return list(getattr(action, "fcurves", ()))
