"""Reads Blender data into the model's plain descriptions: which lights are GL lights and
which terms each light, material and the scene need (``node_groups/equation/model.py``)."""

from __future__ import annotations

from dataclasses import dataclass, field

import bpy

from ..node_groups.equation.model import (
    LightFeatures,
    LightType,
    MaterialFeatures,
    SceneFeatures,
)
from ..node_groups.equation.parameters import (
    LIGHT_PARAMETERS,
    MATERIAL_PARAMETERS,
    SCENE_PARAMETERS,
    Parameter,
    by_name,
)
from ..node_groups.sources import LightSource
from ..node_groups.visibility import Visibility, collection_paths, is_excluded
from . import storage

_LIGHT = by_name(LIGHT_PARAMETERS)
_MATERIAL = by_name(MATERIAL_PARAMETERS)
_SCENE = by_name(SCENE_PARAMETERS)
GL_TYPES: dict[str, LightType] = {"POINT": "POINT", "SPOT": "SPOT", "SUN": "SUN"}


@dataclass
class SceneReading:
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
        lit = (light.energy > 0.0 and any(light.color)) or _native_live(light, "energy",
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
    found: dict[int, bpy.types.Object] = {}
    seen_collections: set[int] = set()
    stack = list(scene.objects)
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


def _instanced_lights(scene: bpy.types.Scene) -> list[bpy.types.Object]:
    instanced = {o.as_pointer(): o for o in scene_objects(scene) if o.type == "LIGHT"}
    for obj in scene.objects:
        instanced.pop(obj.as_pointer(), None)
    return sorted(instanced.values(), key=lambda o: o.name)


def _linked(obj: bpy.types.Object) -> bool:
    linking = getattr(obj, "light_linking", None)  # Blender 4.0+
    return linking is not None and (linking.receiver_collection is not None
                                    or linking.blocker_collection is not None)


def read_scene(scene: bpy.types.Scene) -> SceneReading:
    settings = scene.gl_lighting
    sources, warnings = [], []
    for obj in _instanced_lights(scene):
        warnings.append(f"'{obj.name}' lights only through a collection instance, which GL "
                        "Lighting does not follow: it is left out")
    for obj in gl_light_objects(scene):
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
        if mode == "PHYSICAL" and light.energy < 0.0:
            warnings.append(f"'{obj.name}' has negative power: Cycles takes its light away, "
                            "the GL look leaves it out (GL lights only add)")
        if mode == "PHYSICAL" and getattr(light, "use_temperature", False):
            warnings.append(f"'{obj.name}': Physical mode uses the light's Color, not its "
                            "colour temperature")
        features = (light_features(light, mode) if settings.prune
                    else full_light_features(GL_TYPES[light.type]))
        visibility = light_visibility(scene, obj)
        assert visibility is not None  # gl_light_objects keeps the lights that may render
        sources.append(LightSource(obj, features, mode, visibility))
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
    return SceneReading(scene_features, sources, warnings)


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
