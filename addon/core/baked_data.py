"""What a bake made, recorded on the data it made it in, so that Revert can take it away (or
hand it over as ordinary user data, ``keep_baked``) and a second bake replaces the first.

A mesh's record ``mesh["gl_lighting_bake"]`` lists the colour attributes and images baked
for it and the active and render colour attributes it had before the first bake; a baked
image carries ``image["gl_lighting_bake"]``. Both are plain custom properties: they survive
saving and need no add-on to read.
"""

from __future__ import annotations

from collections.abc import Iterable

import bpy

RECORD = "gl_lighting_bake"
IMAGE_TAG = "gl_lighting_bake"


def _color_name(mesh: bpy.types.Mesh, index: int) -> str:
    attributes = list(mesh.color_attributes)
    return attributes[index].name if 0 <= index < len(attributes) else ""


def record(mesh: bpy.types.Mesh) -> dict:
    """The mesh's record as a plain dict (a new one remembers its colour attributes)."""
    if RECORD in mesh:
        return mesh[RECORD].to_dict()
    colors = mesh.color_attributes
    return {"attributes": [], "images": [],
            "active_color": _color_name(mesh, colors.active_color_index),
            "render_color": _color_name(mesh, colors.render_color_index)}


def is_ours(mesh: bpy.types.Mesh, attribute: str) -> bool:
    return attribute in record(mesh)["attributes"]


def is_our_image(image: bpy.types.Image) -> bool:
    return IMAGE_TAG in image


def set_color_index(mesh: bpy.types.Mesh, active: str, render: str) -> None:
    names = [a.name for a in mesh.color_attributes]
    if active in names:
        mesh.color_attributes.active_color_index = names.index(active)
    if render in names:
        mesh.color_attributes.render_color_index = names.index(render)


def remove(objects: Iterable[bpy.types.Object], keep: bool) -> None:
    """Undo the bakes recorded on the meshes of ``objects``: their attributes and images
    removed (``keep``: left as user data, images with a fake user so that saving keeps
    them), the colour attributes that were active and rendered before made so again."""
    meshes = {o.data.as_pointer(): o.data for o in objects if o.type == "MESH"}
    for mesh in meshes.values():
        if RECORD not in mesh or mesh.library is not None:
            continue
        found = record(mesh)
        for name in found["attributes"]:
            attribute = mesh.attributes.get(name)
            if attribute is not None and not keep:
                mesh.attributes.remove(attribute)
        for name in found["images"]:
            image = bpy.data.images.get(name)
            if image is None or not is_our_image(image):
                continue
            if keep:
                del image[IMAGE_TAG]
                image.use_fake_user = True
            else:
                bpy.data.images.remove(image)
        set_color_index(mesh, found["active_color"], found["render_color"])
        del mesh[RECORD]
