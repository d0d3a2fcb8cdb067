"""Comparable dumps of materials and their node trees, and "interesting" user materials.

``dump_material(material)`` turns everything a user could have set up in a material into plain
Python values (dicts, lists, tuples, numbers, strings), so that "apply then revert gives back
exactly what was there" is one ``==``: every node with all its plain RNA properties (and the
structs they own: colour ramps, curve mappings, texture mappings, ...), every socket value and
flag, every link, the active node, the tree's and the material's drivers, custom properties,
``use_nodes`` and the material slots that use it. ``dump_file()`` does that for every material
plus the names of all node groups and the slots of all objects.

The ``make_*`` helpers build user materials that exercise what apply/revert must not disturb.
"""

from __future__ import annotations

import math
import warnings

import bpy

IS_5 = bpy.app.version >= (5, 0, 0)

# Properties that say nothing about the user's set-up, or change by themselves.
_SKIP_NODE = {"rna_type", "inputs", "outputs", "internal_links", "parent", "dimensions",
              "location", "location_absolute", "width", "name", "label", "mute", "hide",
              "use_custom_color", "color", "bl_idname", "node_tree"}
_SKIP_STRUCT = {"rna_type", "users", "session_uid", "tag", "is_evaluated", "original",
                "is_runtime_data", "is_missing", "is_editmode", "preview", "id_data"}
_SKIP_SOCKET = {"rna_type", "node", "is_linked", "is_inactive", "is_icon_visible",
                "inferred_structure_type"}
_MAX_DEPTH = 4
_REGISTERED = set() if IS_5 else {"gl_lighting"}


def _round(values, digits: int = 3):
    return tuple(round(float(v), digits) for v in values)


def _value(value):
    """A plain, hashable, comparable version of an RNA value."""
    if isinstance(value, (bool, int, str)) or value is None:
        return value
    if isinstance(value, float):
        return ("nan",) if math.isnan(value) else value
    if isinstance(value, (set, frozenset)):
        return tuple(sorted(value))
    if isinstance(value, bpy.types.ID):
        return ("ID", type(value).__name__, value.name_full)
    try:
        return tuple(_value(v) for v in value)  # bpy_prop_array, Vector, Color, Euler
    except TypeError:
        return repr(value)


def _idprops(owner) -> dict:
    """Custom properties (``owner["key"]``), values made plain. Before 5.0, properties
    registered by add-ons are stored among them (``owner["gl_lighting"]`` is the storage of
    ``owner.gl_lighting``, created when it is first read): not a user's custom property."""
    try:
        keys = list(owner.keys())
    except (TypeError, AttributeError):
        return {}
    result = {}
    for key in keys:
        if key in _REGISTERED:
            continue
        value = owner[key]
        if hasattr(value, "to_dict"):
            value = value.to_dict()
        elif hasattr(value, "to_list"):
            value = value.to_list()
        result[key] = _plain_idprop(value)
        if key == "gl_lighting_owner":  # a random token per Apply: only its presence counts
            result[key] = "<token>"
        elif key == "gl_lighting_backup" and isinstance(result[key], dict) \
                and "token" in result[key]:
            result[key]["token"] = "<token>"
    return result


def _plain_idprop(value):
    if isinstance(value, dict):
        return {k: _plain_idprop(v) for k, v in sorted(value.items())}
    if isinstance(value, (list, tuple)):
        return tuple(_plain_idprop(v) for v in value)
    return _value(value)


def dump_struct(struct, skip: set[str] = frozenset(), depth: int = 0) -> dict:
    """Every plain RNA property of ``struct``; owned structs and collections recursively; ID
    pointers by name."""
    result: dict = {}
    if struct is None:
        return result
    for prop in struct.bl_rna.properties:
        key = prop.identifier
        if key in skip or key in _SKIP_STRUCT:
            continue
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", DeprecationWarning)
                value = getattr(struct, key)
        except (AttributeError, RuntimeError, TypeError):  # context-only or unavailable
            continue
        if prop.type == "POINTER":
            if value is None or isinstance(value, bpy.types.ID):
                result[key] = _value(value)
            elif depth < _MAX_DEPTH:
                result[key] = dump_struct(value, depth=depth + 1)
        elif prop.type == "COLLECTION":
            if depth < _MAX_DEPTH:
                result[key] = [
                    _value(item) if isinstance(item, bpy.types.ID)
                    else dump_struct(item, depth=depth + 1)
                    for item in value
                ]
        else:
            result[key] = _value(value)
    return result


def dump_socket(socket) -> dict:
    data = {
        "identifier": socket.identifier,
        "name": socket.name,
        "bl_idname": socket.bl_idname,
        "hide": socket.hide,
        "enabled": socket.enabled,
        "hide_value": socket.hide_value,
    }
    if hasattr(socket, "default_value"):
        data["default_value"] = _value(socket.default_value)
    data["props"] = dump_struct(socket, skip=_SKIP_SOCKET | set(data))
    data["custom"] = _idprops(socket)
    return data


def dump_node(node) -> dict:
    data = {
        "bl_idname": node.bl_idname,
        "label": node.label,
        "location": _round(node.location),
        "width": round(node.width, 3),
        "parent": node.parent.name if node.parent else None,
        "mute": node.mute,
        "hide": node.hide,
        "use_custom_color": node.use_custom_color,
        "color": _round(node.color),
        "props": dump_struct(node, skip=_SKIP_NODE),
        "inputs": [dump_socket(s) for s in node.inputs],
        "outputs": [dump_socket(s) for s in node.outputs],
        "custom": _idprops(node),
    }
    if hasattr(node, "node_tree"):  # group nodes
        data["node_tree"] = node.node_tree.name if node.node_tree else None
    return data


def dump_links(tree) -> list[tuple]:
    return sorted(
        (link.from_node.name, link.from_socket.identifier, link.to_node.name,
         link.to_socket.identifier, link.is_muted, link.is_valid)
        for link in tree.links
    )


def dump_animation(id_) -> dict | None:
    """Drivers (path, index, expression, variables and targets, modifiers, keys) and action."""
    anim = getattr(id_, "animation_data", None)
    if anim is None:
        return None
    drivers = []
    for fc in anim.drivers:
        driver = fc.driver
        variables = []
        for var in driver.variables:
            targets = [
                (t.id_type, t.id.name_full if t.id else None, t.data_path, t.transform_type,
                 t.transform_space, t.rotation_mode, t.bone_target)
                for t in var.targets
            ]
            variables.append((var.name, var.type, tuple(targets)))
        drivers.append({
            "data_path": fc.data_path,
            "array_index": fc.array_index,
            "type": driver.type,
            "expression": driver.expression,
            "use_self": driver.use_self,
            "variables": tuple(variables),
            "modifiers": tuple(m.type for m in fc.modifiers),
            "keyframes": tuple(_round(k.co, 6) for k in fc.keyframe_points),
            "mute": fc.mute,
        })
    drivers.sort(key=lambda d: (d["data_path"], d["array_index"]))
    return {"action": anim.action.name if anim.action else None, "drivers": drivers}


def dump_tree(tree) -> dict | None:
    """A node tree: nodes (by name, in order), links, active node, drivers, custom props."""
    if tree is None:
        return None
    return {
        "name": tree.name,
        "bl_idname": tree.bl_idname,
        "node_order": [n.name for n in tree.nodes],
        "nodes": {n.name: dump_node(n) for n in tree.nodes},
        "links": dump_links(tree),
        "active": tree.nodes.active.name if tree.nodes.active else None,
        "animation": dump_animation(tree),
        "custom": _idprops(tree),
    }


def use_nodes(material) -> bool:
    with warnings.catch_warnings():  # deprecated (always on) in 5.0
        warnings.simplefilter("ignore", DeprecationWarning)
        return bool(material.use_nodes)


def material_users(material) -> list[tuple]:
    """(object, slot index, link, linked name) of every slot holding ``material``."""
    users = []
    for obj in bpy.data.objects:
        for i, slot in enumerate(obj.material_slots):
            if slot.material == material:
                users.append((obj.name_full, i, slot.link))
    return sorted(users)


# ``gl_lighting``: the add-on's registered proxies of the ``gl_*`` custom properties (dumped
# as such), which exist only while the add-on is enabled.
_SKIP_MATERIAL = {"gl_lighting", "node_tree", "animation_data", "grease_pencil", "lineart",
                  "preview",
                  "library_weak_reference", "asset_data", "override_library", "library",
                  "use_nodes", "paint_active_slot", "texture_paint_images",
                  "texture_paint_slots"}


def dump_material(material) -> dict:
    """Everything about ``material`` that apply/revert could change, as plain values."""
    return {
        "name": material.name_full,
        "use_nodes": use_nodes(material),
        "props": dump_struct(material, skip=_SKIP_MATERIAL),
        "custom": _idprops(material),
        "animation": dump_animation(material),
        "tree": dump_tree(material.node_tree),
        "slots": material_users(material),
    }


_SKIP_MODIFIER = {"execution_time", "is_override_data", "is_active"}


def dump_modifiers(obj) -> list[dict]:
    """The modifier stack, in order: every plain property, node group by name, and the
    Geometry Nodes inputs (stored as the modifier's custom properties)."""
    return [{"props": dump_struct(m, skip=_SKIP_MODIFIER), "custom": _idprops(m)}
            for m in obj.modifiers]


def object_slots(obj) -> list[tuple]:
    return [(slot.link, slot.material.name_full if slot.material else None)
            for slot in obj.material_slots]


def dump_file(groups_in_full: bool = True) -> dict:
    """Every material, every node group (by name; in full unless ``groups_in_full`` is off),
    every object's slots (with their OBJECT/DATA links) and modifier stack, and every mesh's
    materials and attributes."""
    return {
        "materials": {m.name_full: dump_material(m) for m in bpy.data.materials},
        "node_groups": sorted(g.name_full for g in bpy.data.node_groups),
        "group_trees": {g.name_full: dump_tree(g) for g in bpy.data.node_groups
                        if groups_in_full},
        "objects": {o.name_full: {"type": o.type, "data": o.data.name_full if o.data else None,
                                  "slots": object_slots(o),
                                  "active_material_index": o.active_material_index,
                                  "modifiers": dump_modifiers(o),
                                  "custom": _idprops(o)}
                    for o in bpy.data.objects},
        "meshes": {m.name_full: {"materials": [x.name_full if x else None for x in m.materials],
                                 "attributes": sorted(a.name for a in m.attributes),
                                 "custom": _idprops(m)}
                   for m in bpy.data.meshes},
    }


def dump_values() -> dict:
    """Custom properties of every scene and light (where the scene-wide GL values live)."""
    return {
        "scenes": {s.name_full: _idprops(s) for s in bpy.data.scenes},
        "lights": {li.name_full: _idprops(li) for li in bpy.data.lights},
    }


def diff(a, b, path: str = "") -> list[str]:
    """Human-readable differences between two dumps (for assertion messages)."""
    out: list[str] = []
    if isinstance(a, dict) and isinstance(b, dict):
        for key in sorted(set(a) | set(b), key=str):
            if key not in a:
                out.append(f"{path}/{key}: added {b[key]!r:.200}")
            elif key not in b:
                out.append(f"{path}/{key}: removed {a[key]!r:.200}")
            else:
                out += diff(a[key], b[key], f"{path}/{key}")
    elif isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            out += diff(x, y, f"{path}[{i}]")
    elif a != b:
        out.append(f"{path}: {a!r:.300} -> {b!r:.300}")
    return out


def assert_same(before, after, what: str = "dump") -> None:
    differences = diff(before, after)
    assert not differences, f"{what} changed:\n  " + "\n  ".join(differences[:40])


# --- interesting user materials ------------------------------------------------------------


def new_material(name: str) -> bpy.types.Material:
    """A material with the default node tree (Principled BSDF + Material Output)."""
    material = bpy.data.materials.new(name)
    if not IS_5:
        material.use_nodes = True
    return material


def _image(name: str = "Checker") -> bpy.types.Image:
    image = bpy.data.images.get(name)
    if image is None:
        image = bpy.data.images.new(name, 8, 8)
        image.generated_type = "COLOR_GRID"
    return image


def make_textured(name: str = "Textured") -> bpy.types.Material:
    """Principled BSDF fed by image/noise textures through a ColorRamp, RGB Curves and a Mix,
    with a frame, a reroute, a muted node, a hidden node, custom colours, labels, odd socket
    values and a chosen active node."""
    material = new_material(name)
    tree = material.node_tree
    nodes, links = tree.nodes, tree.links
    bsdf = nodes["Principled BSDF"]
    out = nodes["Material Output"]
    bsdf.inputs["Roughness"].default_value = 0.3141
    bsdf.inputs["Metallic"].default_value = 0.25
    bsdf.distribution = "GGX"
    bsdf.subsurface_method = "BURLEY"
    bsdf.inputs["Alpha"].hide = True

    coord = nodes.new("ShaderNodeTexCoord")
    coord.location = (-1200, 200)
    mapping = nodes.new("ShaderNodeMapping")
    mapping.location = (-1000, 200)
    mapping.vector_type = "TEXTURE"
    mapping.inputs["Scale"].default_value = (2.0, 3.0, 1.0)
    image = nodes.new("ShaderNodeTexImage")
    image.location = (-800, 300)
    image.image = _image()
    image.interpolation = "Closest"
    image.extension = "REPEAT"
    noise = nodes.new("ShaderNodeTexNoise")
    noise.location = (-800, 0)
    noise.inputs["Scale"].default_value = 7.5
    noise.inputs["Detail"].default_value = 3.0
    noise.label = "Bumps"
    noise.use_custom_color, noise.color = True, (0.2, 0.6, 0.9)
    ramp = nodes.new("ShaderNodeValToRGB")
    ramp.location = (-550, 0)
    ramp.color_ramp.interpolation = "EASE"
    ramp.color_ramp.elements[0].color = (0.1, 0.0, 0.2, 1.0)
    ramp.color_ramp.elements.new(0.4).color = (0.9, 0.5, 0.1, 1.0)
    ramp.color_ramp.elements[-1].position = 0.85
    curves = nodes.new("ShaderNodeRGBCurve")
    curves.location = (-550, 300)
    curves.mapping.curves[3].points.new(0.3, 0.6)
    curves.mapping.curves[0].points[0].location = (0.0, 0.1)
    curves.mapping.update()
    mix = nodes.new("ShaderNodeMix")
    mix.location = (-300, 200)
    mix.data_type = "RGBA"
    mix.blend_type = "MULTIPLY"
    mix.clamp_result = True
    mix.inputs["Factor"].default_value = 0.65
    muted = nodes.new("ShaderNodeInvert")
    muted.location = (-300, -100)
    muted.mute = True
    hidden = nodes.new("ShaderNodeBump")
    hidden.location = (-300, -300)
    hidden.hide = True
    hidden.inputs["Strength"].default_value = 0.2
    reroute = nodes.new("NodeReroute")
    reroute.location = (-150, 150)
    frame = nodes.new("NodeFrame")
    frame.label = "Textures"
    frame.shrink = False
    for node in (coord, mapping, image, noise):
        node.parent = frame
    note = nodes.new("ShaderNodeValue")
    note.name = note.label = "Unused Value"
    note.outputs[0].default_value = 42.0
    note.location = (-300, -500)
    note["user_note"] = "keep me"

    links.new(coord.outputs["UV"], mapping.inputs["Vector"])
    links.new(mapping.outputs["Vector"], image.inputs["Vector"])
    links.new(mapping.outputs["Vector"], noise.inputs["Vector"])
    links.new(noise.outputs["Fac"], ramp.inputs["Fac"])
    links.new(image.outputs["Color"], curves.inputs["Color"])
    links.new(curves.outputs["Color"], mix.inputs[6])  # A (colour)
    links.new(ramp.outputs["Color"], mix.inputs[7])  # B (colour)
    links.new(mix.outputs[2], reroute.inputs[0])
    links.new(reroute.outputs[0], muted.inputs["Color"])
    links.new(muted.outputs["Color"], bsdf.inputs["Base Color"])
    links.new(noise.outputs["Fac"], hidden.inputs["Height"])
    links.new(hidden.outputs["Normal"], bsdf.inputs["Normal"])
    for node in nodes:
        node.select = False
    curves.select = True
    nodes.active = curves
    out.location = (400, 0)
    return material


def make_two_outputs(name: str = "Two Outputs") -> bpy.types.Material:
    """One Material Output for Cycles (active), one for EEVEE, one for All (inactive)."""
    material = new_material(name)
    tree = material.node_tree
    nodes = tree.nodes
    cycles = nodes["Material Output"]
    cycles.name = cycles.label = "Cycles Out"
    cycles.target = "CYCLES"
    eevee = nodes.new("ShaderNodeOutputMaterial")
    eevee.name = "EEVEE Out"
    eevee.target = "EEVEE"
    eevee.location = (300, -300)
    everything = nodes.new("ShaderNodeOutputMaterial")
    everything.name = "All Out"
    everything.location = (300, -600)
    emission = nodes.new("ShaderNodeEmission")
    emission.inputs["Color"].default_value = (1.0, 0.0, 0.5, 1.0)
    emission.location = (0, -300)
    tree.links.new(emission.outputs[0], eevee.inputs["Surface"])
    tree.links.new(nodes["Principled BSDF"].outputs[0], everything.inputs["Surface"])
    diffuse = nodes.new("ShaderNodeBsdfDiffuse")
    diffuse.location = (0, -600)
    tree.links.new(diffuse.outputs[0], everything.inputs["Volume"])
    cycles.is_active_output = True
    nodes.active = eevee
    return material


def make_user_group(name: str = "Grouped", group_name: str = "My Group"
                    ) -> bpy.types.Material:
    """A user node group (with a driver inside) used in a material whose tree has drivers of
    its own (scripted, averaged, reading a custom property) and a material-level driver."""
    group = bpy.data.node_groups.new(group_name, "ShaderNodeTree")
    group.interface.new_socket("Factor", in_out="INPUT", socket_type="NodeSocketFloat")
    group.interface.new_socket("Color", in_out="OUTPUT", socket_type="NodeSocketColor")
    g_in = group.nodes.new("NodeGroupInput")
    g_out = group.nodes.new("NodeGroupOutput")
    g_rgb = group.nodes.new("ShaderNodeCombineXYZ")
    g_rgb.name = "Combine"
    group.links.new(g_in.outputs["Factor"], g_rgb.inputs[0])
    group.links.new(g_rgb.outputs[0], g_out.inputs["Color"])
    fc = g_rgb.inputs[1].driver_add("default_value")
    fc.driver.expression = "0.25"

    material = new_material(name)
    tree = material.node_tree
    nodes = tree.nodes
    bsdf = nodes["Principled BSDF"]
    node = nodes.new("ShaderNodeGroup")
    node.node_tree = group
    node.name = "User Group"
    node.location = (-400, 0)
    node.inputs["Factor"].default_value = 0.5
    tree.links.new(node.outputs["Color"], bsdf.inputs["Base Color"])
    value = nodes.new("ShaderNodeValue")
    value.name = "Driven"
    value.location = (-400, -250)
    tree.links.new(value.outputs[0], bsdf.inputs["Roughness"])

    fc = value.outputs[0].driver_add("default_value")
    fc.driver.type = "SCRIPTED"
    fc.driver.expression = "frame / 100 + 0.1"
    fc = bsdf.inputs["Metallic"].driver_add("default_value")
    fc.driver.type = "AVERAGE"
    var = fc.driver.variables.new()
    var.name = "mat_roughness"
    var.type = "SINGLE_PROP"
    var.targets[0].id_type = "MATERIAL"
    var.targets[0].id = material
    var.targets[0].data_path = "roughness"
    fc = node.inputs["Factor"].driver_add("default_value")
    fc.driver.expression = "var * 2"
    var = fc.driver.variables.new()
    var.name = "var"
    var.targets[0].id_type = "MATERIAL"
    var.targets[0].id = material
    var.targets[0].data_path = '["user_factor"]'
    material["user_factor"] = 0.2
    fc = material.driver_add("roughness")
    fc.driver.expression = "0.45"
    return material


def make_no_nodes(name: str = "No Nodes") -> bpy.types.Material:
    """4.2: a material with ``use_nodes`` off and no tree at all (as ``materials.new`` makes
    it); 5.0 (always nodes): a node tree with no nodes."""
    material = bpy.data.materials.new(name)
    material.diffuse_color = (0.3, 0.6, 0.9, 1.0)
    if IS_5:
        material.node_tree.nodes.clear()
    return material


def make_nodes_off(name: str = "Nodes Off") -> bpy.types.Material | None:
    """4.2 only: a material with a node tree the user switched off (``use_nodes`` False)."""
    if IS_5:
        return None
    material = make_textured(name)
    material.use_nodes = False
    return material


def interesting_materials(keys=None) -> dict[str, bpy.types.Material]:
    """The interesting user materials (all of ``INTERESTING`` by default), built in the current
    file, by key."""
    return {key: MAKERS[key]() for key in (INTERESTING if keys is None else keys)}


INTERESTING = ("textured", "two_outputs", "user_group", "no_nodes") + (
    () if IS_5 else ("nodes_off",))
# 4.2's tree-less material gets a tree on apply that Python cannot take away again (see
# test_apply_revert._check_no_tree_42); tests about something else leave it out there.
COMMON = tuple(k for k in INTERESTING if IS_5 or k != "no_nodes")
MAKERS = {"textured": make_textured, "two_outputs": make_two_outputs,
          "user_group": make_user_group, "no_nodes": make_no_nodes,
          "nodes_off": make_nodes_off}


# --- scenes ----------------------------------------------------------------------------------


def settle() -> None:
    """Evaluate the depsgraph, so that driven values are what they will stay."""
    bpy.context.view_layer.update()


def add_camera(scene=None, name: str = "Camera") -> bpy.types.Object:
    scene = scene or bpy.context.scene
    cam = bpy.data.objects.new(name, bpy.data.cameras.new(name))
    scene.collection.objects.link(cam)
    cam.location = (0.0, -6.0, 0.0)
    cam.rotation_euler = (math.pi / 2, 0.0, 0.0)  # looking along +Y at the origin
    scene.camera = cam
    return cam


def add_light(scene=None, name: str = "Lamp", kind: str = "POINT",
              location=(2.0, -4.0, 3.0)) -> bpy.types.Object:
    scene = scene or bpy.context.scene
    light = bpy.data.objects.new(name, bpy.data.lights.new(name, kind))
    light.location = location
    scene.collection.objects.link(light)
    return light


def grid_mesh(name: str, size: float = 1.0) -> bpy.types.Mesh:
    """A square of two triangles' worth (one quad) facing the camera (-Y)."""
    mesh = bpy.data.meshes.new(name)
    h = size / 2
    mesh.from_pydata([(-h, 0, -h), (h, 0, -h), (h, 0, h), (-h, 0, h)], [], [(0, 1, 2, 3)])
    mesh.update()
    return mesh


def add_mesh_object(name: str, *materials, mesh=None, collection=None,
                    location=(0.0, 0.0, 0.0)) -> bpy.types.Object:
    """A mesh object (a quad unless ``mesh`` is given) with ``materials`` in its mesh slots."""
    mesh = mesh if mesh is not None else grid_mesh(name)
    for material in materials:
        mesh.materials.append(material)
    obj = bpy.data.objects.new(name, mesh)
    obj.location = location
    (collection or bpy.context.scene.collection).objects.link(obj)
    return obj


def add_user_modifiers(obj) -> None:
    """A user's modifier stack: Subdivision, then their own Geometry Nodes modifier (with a
    name that starts like the add-on's) with a tuned input."""
    subsurf = obj.modifiers.new("Subdivision", "SUBSURF")
    subsurf.levels = 1
    subsurf.render_levels = 1
    group = bpy.data.node_groups.get("User Geometry")
    if group is None:
        group = bpy.data.node_groups.new("User Geometry", "GeometryNodeTree")
        group.interface.new_socket("Geometry", in_out="INPUT", socket_type="NodeSocketGeometry")
        group.interface.new_socket("Offset", in_out="INPUT", socket_type="NodeSocketFloat")
        group.interface.new_socket("Geometry", in_out="OUTPUT",
                                   socket_type="NodeSocketGeometry")
        g_in = group.nodes.new("NodeGroupInput")
        g_out = group.nodes.new("NodeGroupOutput")
        group.links.new(g_in.outputs[0], g_out.inputs[0])
    mod = obj.modifiers.new("GL Lighting (mine)", "NODES")
    mod.node_group = group
    key = next(k for k in mod.keys() if k.startswith("Socket_") and not k.endswith(
        ("_use_attribute", "_attribute_name")) and isinstance(mod[k], float))
    mod[key] = 0.125
    mod.show_viewport = False


def basic_scene() -> bpy.types.Scene:
    """The current scene with a camera and a point light."""
    scene = bpy.context.scene
    add_camera(scene)
    add_light(scene)
    return scene
