"""Reads Blender data into the model's plain descriptions: which lights are GL lights and
which terms each light, material and the scene need (``node_groups/equation/model.py``)."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

import bpy

from ...node_groups.equation.model import (
    LightFeatures,
    LightType,
    MaterialFeatures,
    SceneFeatures,
)
from ...node_groups.equation.parameters import (
    LIGHT_PARAMETERS,
    MATERIAL_PARAMETERS,
    SCENE_PARAMETERS,
    Parameter,
    by_name,
)
from ...node_groups.instance_transform import Chain
from ...node_groups.sources import LightSource
from ...node_groups.visibility import Visibility, collection_paths, is_excluded
from . import storage

_LIGHT = by_name(LIGHT_PARAMETERS)
_MATERIAL = by_name(MATERIAL_PARAMETERS)
_SCENE = by_name(SCENE_PARAMETERS)
GL_TYPES: dict[str, LightType] = {"POINT": "POINT", "SPOT": "SPOT", "SUN": "SUN"}
# Object types that render a surface through its materials (measured on 4.2 and 5.0): a
# Geometry Nodes modifier runs on meshes, curves and text, not on NURBS surfaces or
# metaballs, which are lit per pixel whatever the shading.
PER_VERTEX_TYPES = frozenset({"MESH", "CURVE", "FONT"})
SURFACE_TYPES = PER_VERTEX_TYPES | {"SURFACE", "META"}


@dataclass
class LightReading:
    """The scene's GL lights and the terms the scene needs."""

    features: SceneFeatures
    sources: list[LightSource]
    warnings: list[str] = field(default_factory=list)


def _live(id_: bpy.types.ID, parameter: Parameter, neutral: float) -> bool:
    """False only where the value is exactly ``neutral`` and nothing animates it."""
    value = storage.get_value(id_, parameter)
    values = value if isinstance(value, tuple) else (value,)
    return any(v != neutral for v in values) or storage.is_animated(id_, f'["{parameter.key}"]')


def _native_live(id_: bpy.types.ID, *paths: str) -> bool:
    return any(storage.is_animated(id_, p) for p in paths)


def full_light_features(gl_type: LightType) -> LightFeatures:
    """Every term a light of this type can have: the unpruned tree (for comparisons)."""
    local = gl_type != "SUN"
    return LightFeatures(gl_type, ambient=True, diffuse=True, specular=True,
                         attenuation=(True, True, True) if local else None,
                         cone=gl_type == "SPOT", spot_exponent=gl_type == "SPOT")


FULL_MATERIAL = MaterialFeatures(emission=True, ambient=True, diffuse=True, specular=True,
                                 shininess=True)


def light_features(light: bpy.types.Light, mode: str) -> LightFeatures:
    gl_type = GL_TYPES[light.type]
    if mode == "PHYSICAL":
        # A negative power gives a negative GL colour, which subtracts as Cycles does: GL
        # does not clamp light colours (glLight: "Neither integer nor floating-point values
        # are clamped"; §2.12.1 gives colour components the range (−∞, +∞)).
        lit = (light.energy != 0.0 and any(light.color)) or _native_live(light, "energy",
                                                                          "color")
        return LightFeatures(gl_type, ambient=False, diffuse=lit, specular=lit,
                             attenuation=None if gl_type == "SUN" else (False, False, True),
                             cone=gl_type == "SPOT", spot_exponent=False)
    attenuation = None
    if gl_type != "SUN":
        k = (_live(light, _LIGHT["constant_attenuation"], 0.0),
             _live(light, _LIGHT["linear_attenuation"], 0.0),
             _live(light, _LIGHT["quadratic_attenuation"], 0.0))
        unit = (not k[1] and not k[2] and not _live(light, _LIGHT["constant_attenuation"], 1.0))
        attenuation = None if unit else k
    return LightFeatures(
        gl_type,
        ambient=_live(light, _LIGHT["ambient"], 0.0),
        diffuse=_live(light, _LIGHT["diffuse"], 0.0),
        specular=_live(light, _LIGHT["specular"], 0.0),
        attenuation=attenuation,
        cone=gl_type == "SPOT",
        spot_exponent=gl_type == "SPOT" and _live(light, _LIGHT["spot_exponent"], 0.0),
    )


def scene_objects(scene: bpy.types.Scene) -> list[bpy.types.Object]:
    """The scene's objects and those it shows through instanced collections (recursively),
    each once."""
    return drawn_objects(scene.objects)


def drawn_objects(objects: Iterable[bpy.types.Object]) -> list[bpy.types.Object]:
    """``objects`` and those they show through instanced collections (recursively), each
    once."""
    found: dict[int, bpy.types.Object] = {}
    seen_collections: set[int] = set()
    stack = list(objects)
    while stack:
        obj = stack.pop()
        if obj.as_pointer() in found:
            continue
        found[obj.as_pointer()] = obj
        collection = obj.instance_collection if obj.instance_type == "COLLECTION" else None
        if collection is not None and collection.as_pointer() not in seen_collections:
            seen_collections.add(collection.as_pointer())
            stack.extend(collection.all_objects)
    return list(found.values())


def _may_be_on(id_: bpy.types.ID, path: str, on: bool) -> bool:
    return on or storage.is_animated(id_, path)


def light_visibility(scene: bpy.types.Scene, obj: bpy.types.Object) -> Visibility | None:
    """The collection paths through which the light may render in some view layer at some
    frame (``node_groups/visibility.py`` decides which at render time), or None if it never
    can: hidden from renders, or every path render-disabled or excluded everywhere."""
    if not _may_be_on(obj, "hide_render", not obj.hide_render):
        return None
    paths = [path for path in collection_paths(scene, obj)
             if all(_may_be_on(c, "hide_render", not c.hide_render) for c in path)
             and any(not is_excluded(layer, path) for layer in scene.view_layers)]
    if not paths:
        return None
    return Visibility(tuple(tuple(c.name for c in path) for path in paths))


def gl_light_objects(scene: bpy.types.Scene) -> list[bpy.types.Object]:
    """Light objects that may render in this scene, in a stable order."""
    return sorted((o for o in scene.objects if o.type == "LIGHT"
                   and light_visibility(scene, o) is not None), key=lambda o: o.name)


_MAX_INSTANCE_DEPTH = 8  # Blender's own limit of nested instancing (MAX_DUPLI_RECUR)


@dataclass(frozen=True)
class InstancedLight:
    light: bpy.types.Object
    instancers: Chain  # the collection instances it is seen through, outermost first
    gates: tuple[bpy.types.ID, ...]  # what must not be hidden from renders for it to render


def _shown(collection: bpy.types.Collection, path: tuple[bpy.types.Collection, ...] = ()):
    """(object, the collections from ``collection`` down to it) of the objects an instance
    of ``collection`` may render: none in a collection disabled for renders (measured in
    Cycles), each object once."""
    seen: set[int] = set()
    stack = [(collection, path)]
    while stack:
        current, above = stack.pop()
        if not _may_be_on(current, "hide_render", not current.hide_render):
            continue
        here = (*above, current)
        for obj in current.objects:
            if obj.as_pointer() not in seen:
                seen.add(obj.as_pointer())
                yield obj, here
        stack.extend((child, here) for child in reversed(current.children))


def instanced_lights(scene: bpy.types.Scene) -> list[InstancedLight]:
    """Every light the scene shows through collection instances that may render (the
    outermost Empty's collections as for a light of the scene; no Empty, collection on the
    way or the light itself hidden from renders), one per instance, in a stable order."""
    found = []
    # By collection, so that thousands of Empties scattering a few collections without
    # lights cost a look-up each.
    holds_lights: dict[int, bool] = {}

    def may_hold_lights(collection: bpy.types.Collection) -> bool:
        key = collection.as_pointer()
        if key not in holds_lights:
            holds_lights[key] = False  # while walking it (Blender forbids cycles anyway)
            holds_lights[key] = any(
                obj.type == "LIGHT" or (obj.instance_type == "COLLECTION"
                                        and obj.instance_collection is not None
                                        and may_hold_lights(obj.instance_collection))
                for obj in collection.all_objects)
        return holds_lights[key]

    def visit(chain: Chain, gates: tuple[bpy.types.ID, ...]) -> None:
        for obj, path in _shown(chain[-1][1]):
            if not _may_be_on(obj, "hide_render", not obj.hide_render):
                continue
            if obj.type == "LIGHT":
                found.append(InstancedLight(obj, chain, (*gates, *path)))
            elif (obj.instance_type == "COLLECTION" and obj.instance_collection is not None
                  and len(chain) < _MAX_INSTANCE_DEPTH
                  and may_hold_lights(obj.instance_collection)):
                visit((*chain, (obj, obj.instance_collection)), (*gates, *path, obj))

    for top in scene.objects:
        if (top.instance_type == "COLLECTION" and top.instance_collection is not None
                and may_hold_lights(top.instance_collection)
                and light_visibility(scene, top) is not None):
            visit(((top, top.instance_collection),), (top,))
    return sorted(found, key=lambda i: [o.name for o in (*(e for e, _ in i.instancers),
                                                         i.light)])


def _linked(obj: bpy.types.Object) -> bool:
    linking = getattr(obj, "light_linking", None)  # Blender 4.0+
    return linking is not None and (linking.receiver_collection is not None
                                    or linking.blocker_collection is not None)


def read_lights(scene: bpy.types.Scene) -> LightReading:
    settings = scene.gl_lighting
    sources, warnings = [], []
    lights: list[tuple[bpy.types.Object, Visibility | None, Chain, tuple[bpy.types.ID, ...]]]
    lights = [(obj, light_visibility(scene, obj), (), ()) for obj in gl_light_objects(scene)]
    lights += [(i.light, light_visibility(scene, i.instancers[0][0]), i.instancers, i.gates)
               for i in instanced_lights(scene)]
    for obj, visibility, instancers, gates in lights:
        light = obj.data
        if _linked(obj):
            warnings.append(f"'{obj.name}' uses light linking, which the GL look does not "
                            "follow: it lights every object")
        if light.type not in GL_TYPES:
            warnings.append(f"'{obj.name}': {light.type.lower()} lights have no OpenGL "
                            "counterpart and are left out")
            continue
        mode = light.gl_lighting.mode
        if mode == "PHYSICAL" and light.energy == 0.0:
            warnings.append(f"'{obj.name}' has zero power: it adds nothing")
        if mode == "PHYSICAL" and getattr(light, "use_temperature", False):
            warnings.append(f"'{obj.name}': Physical mode uses the light's Color, not its "
                            "colour temperature")
        features = (light_features(light, mode) if settings.prune
                    else full_light_features(GL_TYPES[light.type]))
        # gl_light_objects and instanced_lights keep the lights that may render
        assert visibility is not None
        sources.append(LightSource(obj, features, mode, visibility, instancers, gates))
    if len(sources) > 8:
        warnings.append(f"{len(sources)} lights: more than GL's 8 are supported here, each "
                        "adds about 20–30 nodes to every material")
    scene_features = SceneFeatures(
        lights=tuple(s.features for s in sources),
        global_ambient=not settings.prune or _live(scene, _SCENE["global_ambient"], 0.0),
        local_viewer=settings.local_viewer,
        two_sided=settings.two_sided,
        specular_model=settings.specular_model,
        clamp=settings.clamp,
    )
    return LightReading(scene_features, sources, list(dict.fromkeys(warnings)))  # once per light


def material_features(material: bpy.types.Material, prune: bool = True) -> MaterialFeatures:
    if not prune:
        return FULL_MATERIAL
    return MaterialFeatures(
        emission=_live(material, _MATERIAL["emission"], 0.0),
        ambient=_live(material, _MATERIAL["ambient"], 0.0),
        diffuse=_live(material, _MATERIAL["diffuse"], 0.0),
        specular=_live(material, _MATERIAL["specular"], 0.0),
        shininess=_live(material, _MATERIAL["shininess"], 0.0),
    )


def default_material_features() -> MaterialFeatures:
    """GL's default material, for an empty slot (ambient 0.2, diffuse 0.8)."""
    return MaterialFeatures()
