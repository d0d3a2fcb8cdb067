"""Whether a light renders, as Cycles decides it, carried into the look by a driver factor.

Cycles lights a surface with a light object when the object renders (``hide_render`` off)
and some collection path from the scene down to it renders in the view layer being rendered:
no collection on it render-disabled (``Collection.hide_render``) and none excluded in that
view layer (``LayerCollection.exclude``). Its ray visibility then says which surfaces it
lights: Diffuse off takes away its diffuse term, Glossy off its specular one (measured on a
Lambert surface; Camera, Transmission, Volume and Shadow do not concern the GL model).

The factor multiplies the light's colours in its source group through simple-expression
drivers, so it follows the frame (keyed ``hide_render``), the view layer being rendered
(a Context Property variable reads the active view layer, which is the rendered one), and
holds on a render farm without the add-on.
"""

from __future__ import annotations

from dataclasses import dataclass

import bpy

from .drivers import Factor, Var

ACTIVE_VIEW_LAYER = "ACTIVE_VIEW_LAYER"
# Which of the light's colours a ray-visibility switch takes away (ambient: neither; GL's
# ambient term has no Cycles counterpart).
RAY_SWITCH = {"diffuse": "visible_diffuse", "specular": "visible_glossy"}


@dataclass(frozen=True)
class Visibility:
    """The collection paths (names, from a child of the scene's collection down to one
    holding the light; () for the scene's collection itself) that may render."""

    paths: tuple[tuple[str, ...], ...] = ((),)


def collection_paths(scene: bpy.types.Scene, obj: bpy.types.Object
                     ) -> list[tuple[bpy.types.Collection, ...]]:
    """Every chain of collections from the scene's collection down to one that holds
    ``obj`` (the scene's collection itself not included)."""
    found = []
    stack: list[tuple[bpy.types.Collection, tuple[bpy.types.Collection, ...]]] = [
        (scene.collection, ())]
    while stack:
        collection, path = stack.pop()
        if obj.name in collection.objects:
            found.append(path)
        stack.extend((child, (*path, child)) for child in collection.children)
    return found


def is_excluded(view_layer: bpy.types.ViewLayer, path: tuple[bpy.types.Collection, ...]) -> bool:
    layer = view_layer.layer_collection
    for collection in path:
        layer = layer.children[collection.name]
        if layer.exclude:
            return True
    return False


def _layer_path(names: tuple[str, ...]) -> str:
    return "layer_collection" + "".join(
        f'.children["{bpy.utils.escape_identifier(n)}"]' for n in names)


def factor(obj: bpy.types.Object, visibility: Visibility, field: str,
           gates: tuple[bpy.types.ID, ...] = ()) -> Factor:
    """The factor of one of the light's colour fields: 1 where the light renders and
    lights that kind of surface, else 0. A light seen through collection instances renders
    where the outermost Empty does (``visibility`` holds that Empty's paths) and none of
    the ``gates`` (the Empties and collections on the way) is hidden from renders."""
    variables = [Var("o", obj, "hide_render")]
    variables += [Var(f"g{k}", gate, "hide_render") for k, gate in enumerate(gates)]
    gates_on = "".join(f"*(1-g{k})" for k in range(len(gates)))
    products = []
    for k, names in enumerate(visibility.paths):
        terms = []
        for j, name in enumerate(names):
            collection = bpy.data.collections[name]
            variables += [Var(f"h{k}_{j}", collection, "hide_render"),
                          Var(f"x{k}_{j}", None, f"{_layer_path(names[:j + 1])}.exclude",
                              context=ACTIVE_VIEW_LAYER)]
            terms.append(f"(1-h{k}_{j})*(1-x{k}_{j})")
        products.append("*".join(terms) or "1")
    if "1" in products:
        renders = f"(1-o){gates_on}"
    else:
        either = products[0]
        for product in products[1:]:
            either = f"max({either},{product})"
        renders = f"(1-o){gates_on}*{either}"
    if field in RAY_SWITCH:
        variables.append(Var("r", obj, RAY_SWITCH[field]))
        renders += "*r"
    return renders, variables


def renders_now(obj: bpy.types.Object, visibility: Visibility, field: str,
                gates: tuple[bpy.types.ID, ...], view_layer: bpy.types.ViewLayer) -> float:
    """The value :func:`factor`'s driver has now with ``view_layer`` rendering: what the
    bake and the inspector, which read the lights without a render, multiply that colour
    by. Evaluating the driver's own expression keeps one definition of the rule."""
    expression, variables = factor(obj, visibility, field, gates)
    values = {}
    for var in variables:
        owner = view_layer if var.context else var.id
        assert owner is not None  # only a context variable has no ID
        values[var.name] = float(owner.path_resolve(var.path))
    return float(eval(expression, {"__builtins__": {}, "max": max}, values))
