"""Shader Editor: Add > GL Lighting, the reusable GL node groups of ``node_groups/library.py``.

Choosing an entry runs ``bpy.ops.gl_lighting.add_group(name=...)``: the group is created (or
refreshed in place, never duplicated) and a Group node using it is added to the edited shader
tree at the mouse cursor, or, without a node editor (scripts), to the active object's active
material.

Blender 4.2 and 5.0 both draw the Shader Editor's Add menu from ``NODE_MT_add``, which pulls in
the contents of ``NODE_MT_shader_node_add_all`` for shader trees (generated from a template in
5.0, a plain class in 4.2). The entry is appended to that menu when it exists, so it shows in
shader trees only, else to ``NODE_MT_add`` (guarded by the edited tree's type).
"""

from __future__ import annotations

import bpy

from ...node_groups.group_sockets import GroupConflict
from ...node_groups.library import GROUP_NAMES, GROUPS, ensure_library_group

SHADER_TREE = "ShaderNodeTree"
# The first of these that exists is the menu the submenu is appended to.
ADD_MENU_CANDIDATES = ("NODE_MT_shader_node_add_all", "NODE_MT_add")
_DESCRIPTIONS = {g.name: g.description for g in GROUPS}

_appended_to: type[bpy.types.Menu] | None = None


def _node_editor(context: bpy.types.Context):
    space = getattr(context, "space_data", None)
    return space if getattr(space, "type", None) == "NODE_EDITOR" else None


def target_tree(context: bpy.types.Context) -> tuple[bpy.types.NodeTree | None, str]:
    """The tree to add to and, if there is none, why."""
    space = _node_editor(context)
    if space is not None:
        tree = space.edit_tree
        if tree is None:
            return None, "the node editor shows no node tree"
        return tree, ""
    obj = getattr(context, "active_object", None) or getattr(context, "object", None)
    if obj is None:
        return None, "no node editor and no active object"
    material = obj.active_material
    if material is None:
        return None, f"'{obj.name}' has no active material"
    if material.node_tree is None:
        return None, f"material '{material.name}' has no node tree (it does not use nodes)"
    return material.node_tree, ""


class GL_LIGHTING_OT_add_group(bpy.types.Operator):
    """Add a GL Lighting node group (created, or refreshed, in the file's node groups)"""

    bl_idname = "gl_lighting.add_group"
    bl_label = "Add GL Node Group"
    bl_options = {"REGISTER", "UNDO"}

    name: bpy.props.StringProperty(name="Group", description="Name of the GL library group",
                                   default=GROUP_NAMES[0])

    @classmethod
    def description(cls, context: bpy.types.Context, properties) -> str:
        text = _DESCRIPTIONS.get(properties.name)
        return f"{properties.name}: {text}" if text else (cls.__doc__ or "")

    @classmethod
    def poll(cls, context: bpy.types.Context) -> bool:
        space = _node_editor(context)
        if space is not None and space.tree_type != SHADER_TREE:
            cls.poll_message_set("GL groups are shader node groups: open a shader node tree")
            return False
        return True

    def execute(self, context: bpy.types.Context) -> set[str]:
        if self.name not in GROUP_NAMES:
            self.report({"ERROR"}, f"GL Lighting: no library group '{self.name}'; "
                        f"choose one of {', '.join(GROUP_NAMES)}")
            return {"CANCELLED"}
        tree, why = target_tree(context)
        if tree is None:
            self.report({"ERROR"}, f"GL Lighting: no shader node tree to add to: {why}")
            return {"CANCELLED"}
        if tree.bl_idname != SHADER_TREE:
            self.report({"ERROR"}, f"GL Lighting: '{tree.name}' is not a shader node tree")
            return {"CANCELLED"}
        if tree.name == self.name and tree.library is None:
            self.report({"ERROR"}, f"GL Lighting: cannot add '{self.name}' inside itself")
            return {"CANCELLED"}
        if tree.library is not None:
            self.report({"ERROR"}, f"GL Lighting: '{tree.name}' is linked (read-only)")
            return {"CANCELLED"}
        try:
            group = ensure_library_group(self.name)
        except GroupConflict as error:
            self.report({"ERROR"}, f"GL Lighting: {error}")
            return {"CANCELLED"}

        node = tree.nodes.new("ShaderNodeGroup")
        node.node_tree = group
        for other in tree.nodes:
            other.select = False
        node.select = True
        tree.nodes.active = node
        space = _node_editor(context)
        if space is not None:
            node.location = space.cursor_location
        else:
            others = [n for n in tree.nodes if n != node]
            if others:  # below the existing nodes, not on top of them
                node.location = (min(n.location.x for n in others),
                                 min(n.location.y for n in others) - 300.0)
        return {"FINISHED"}

    def invoke(self, context: bpy.types.Context, event: bpy.types.Event) -> set[str]:
        space = _node_editor(context)
        region = getattr(context, "region", None)
        if space is not None and space.edit_tree is not None:
            if region is not None and region.type == "WINDOW":
                x = min(max(event.mouse_region_x, 0), region.width)
                y = min(max(event.mouse_region_y, 0), region.height)
                space.cursor_location_from_region(x, y)
            else:
                space.cursor_location = space.edit_tree.view_center
        result = self.execute(context)
        if "FINISHED" in result and space is not None:
            # move it with the mouse like Blender's own Add menu entries (Esc removes it)
            try:
                bpy.ops.node.translate_attach_remove_on_cancel("INVOKE_DEFAULT")
            except RuntimeError:  # no interactive transform here: the node stays put
                pass
        return result


class NODE_MT_gl_lighting_add(bpy.types.Menu):
    """The GL fixed-function lighting terms as node groups"""

    bl_idname = "NODE_MT_gl_lighting_add"
    bl_label = "GL Lighting"

    def draw(self, context: bpy.types.Context) -> None:
        layout = self.layout
        for name in GROUP_NAMES:
            layout.operator(GL_LIGHTING_OT_add_group.bl_idname, text=name,
                            icon="NODETREE").name = name


def draw_add_menu(self, context: bpy.types.Context) -> None:
    """Appended to the Shader Editor's Add menu."""
    space = getattr(context, "space_data", None)
    if getattr(space, "tree_type", None) != SHADER_TREE:
        return
    layout = self.layout
    layout.separator()
    layout.menu(NODE_MT_gl_lighting_add.bl_idname, icon="LIGHT")


def add_menu_class() -> type[bpy.types.Menu]:
    """The Add-menu class of this Blender version that draw_add_menu is appended to."""
    for name in ADD_MENU_CANDIDATES:
        menu = getattr(bpy.types, name, None)
        if menu is not None:
            return menu
    raise RuntimeError(f"none of {ADD_MENU_CANDIDATES} exists in this Blender")


classes = (GL_LIGHTING_OT_add_group, NODE_MT_gl_lighting_add)


def register() -> None:
    global _appended_to
    for cls in classes:
        bpy.utils.register_class(cls)
    _appended_to = add_menu_class()
    _appended_to.append(draw_add_menu)


def unregister() -> None:
    global _appended_to
    if _appended_to is not None:
        _appended_to.remove(draw_add_menu)
        _appended_to = None
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
