"""``bpy.ops.gl_lighting.export_code``, ``import_code`` and ``copy_gl_calls``."""

from __future__ import annotations

from pathlib import Path

import bpy

from ...node_groups.equation import gl_calls
from ...node_groups.equation.gl_calls_parser import GLCallsError
from ..core import checks, scene_reader
from ..core.reporting import send_notes
from . import export, gl_import
from .gl_scene import read

TARGET_ITEMS = [
    ("GLSL", "GLSL 1.20", "A vertex and a fragment shader for a legacy GL program "
     "(compatibility profile: gl_Vertex, gl_ModelViewMatrix, …), with a .json of the uniforms"),
    ("GLSL_ES", "GLSL ES (three.js)", "GLSL ES 1.00 for three.js's ShaderMaterial (WebGL), "
     "with a .json of the uniforms"),
    ("GODOT", "Godot 4", "A Godot 4 spatial shader (.gdshader, unshaded)"),
    ("GL_CALLS", "GL Calls", "C code of glLightModel / glLight / glMaterial / glShadeModel "
     "calls for the current view"),
]


class GL_LIGHTING_OT_export_code(bpy.types.Operator):
    """Write the GL look as code: a shader generated from each material's equation, or the
    GL 1.x calls that set up the same state"""

    bl_idname = "gl_lighting.export_code"
    bl_label = "Export GL Code"
    bl_options = {"REGISTER"}

    target: bpy.props.EnumProperty(name="Target", default="GLSL", items=TARGET_ITEMS)
    filepath: bpy.props.StringProperty(
        name="File Path", subtype="FILE_PATH", default="",
        description="Where to write; the extension is replaced by each file's own (.vert, "
                    ".frag, .json, .gdshader, .c)")
    selected_only: bpy.props.BoolProperty(
        name="Selected Only", default=False,
        description="Only the materials of the selected objects")

    def invoke(self, context: bpy.types.Context, event: bpy.types.Event) -> set[str]:
        if not self.filepath:
            blend = Path(bpy.data.filepath).stem if bpy.data.filepath else "gl_look"
            self.filepath = str(Path(bpy.path.abspath("//")) / blend) \
                if bpy.data.filepath else blend
        context.window_manager.fileselect_add(self)
        return {"RUNNING_MODAL"}

    def execute(self, context: bpy.types.Context) -> set[str]:
        if not self.filepath:
            self.report({"ERROR"}, "No file path given: nothing written")
            return {"CANCELLED"}
        objects = list(context.selected_objects) if self.selected_only else None
        result = export.generate(context.scene, self.target, objects, context.view_layer)
        try:
            written = export.write_files(result, self.filepath)
        except OSError as error:
            self.report({"ERROR"}, f"Could not write {self.filepath}: {error}")
            return {"CANCELLED"}
        send_notes(self, result)
        self.report({"INFO"}, f"{result.summary(self.target)}: "
                    + ", ".join(p.name for p in written))
        return {"FINISHED"}


class GL_LIGHTING_OT_import_code(bpy.types.Operator):
    """Read glLight / glMaterial / glLightModel / glShadeModel calls from C code into the
    scene's lights, the active material and the scene (the text is parsed, never run)"""

    bl_idname = "gl_lighting.import_code"
    bl_label = "Import GL Calls"
    bl_options = {"REGISTER", "UNDO"}

    filepath: bpy.props.StringProperty(name="File Path", subtype="FILE_PATH", default="")
    text: bpy.props.StringProperty(
        name="Text", default="", description="The calls themselves (instead of a file); in "
        "the UI, the clipboard or the Text Editor's text named here")
    clipboard: bpy.props.BoolProperty(
        name="From Clipboard", default=False, description="Read the calls from the clipboard")
    filter_glob: bpy.props.StringProperty(default="*.c;*.h;*.cpp;*.cc;*.txt",
                                          options={"HIDDEN"})

    def invoke(self, context: bpy.types.Context, event: bpy.types.Event) -> set[str]:
        if self.text or self.filepath or self.clipboard:
            return self.execute(context)
        context.window_manager.fileselect_add(self)
        return {"RUNNING_MODAL"}

    def _source(self, context: bpy.types.Context) -> str:
        if self.clipboard:
            pasted = context.window_manager.clipboard
            if not pasted.strip():
                raise GLCallsError("the clipboard is empty: nothing imported")
            return pasted
        if self.text:
            named = bpy.data.texts.get(self.text)
            return named.as_string() if named is not None else self.text
        if not self.filepath:
            raise GLCallsError("neither a file nor a text was given: nothing imported")
        try:
            return Path(bpy.path.abspath(self.filepath)).read_text(encoding="utf-8",
                                                                    errors="replace")
        except OSError as error:
            raise GLCallsError(f"could not read {self.filepath}: {error}") from None

    def execute(self, context: bpy.types.Context) -> set[str]:
        try:
            outcome = gl_import.import_calls(context.scene, self._source(context),
                                             context.active_object)
        except GLCallsError as error:
            self.report({"ERROR"}, f"GL calls not imported, nothing changed: {error}")
            return {"CANCELLED"}
        send_notes(self, outcome)
        self.report({"INFO"}, outcome.summary())
        return {"FINISHED"}


class GL_LIGHTING_OT_copy_gl_calls(bpy.types.Operator):
    """Copy the GL 1.x calls of this light or material (or the whole scene) to the
    clipboard"""

    bl_idname = "gl_lighting.copy_gl_calls"
    bl_label = "Copy as GL Calls"
    bl_options = {"REGISTER"}

    what: bpy.props.EnumProperty(name="What", default="SCENE", items=[
        ("SCENE", "Scene", "The light model, every light and the materials"),
        ("LIGHT", "Light", "The active light object (eye space, for the current view)"),
        ("MATERIAL", "Material", "The active material")])

    @classmethod
    def poll(cls, context: bpy.types.Context) -> bool:
        return checks.allowed(cls, None if getattr(context, "scene", None) is not None
                              else "There is no scene")

    def execute(self, context: bpy.types.Context) -> set[str]:
        scene = context.scene
        if self.what == "SCENE":
            text = export.generate(scene, "GL_CALLS", None, context.view_layer).files[".c"]
        elif self.what == "MATERIAL":
            material = context.material if getattr(context, "material", None) else \
                getattr(context.object, "active_material", None)
            if material is None:
                self.report({"ERROR"}, "No active material to copy")
                return {"CANCELLED"}
            state = read(scene, material, context.view_layer).state
            text = gl_calls.write_material(state.material, export.shade_model(scene),
                                           material.name)
        else:
            obj = context.object
            sources = scene_reader.read_lights(scene).sources
            index = next((i for i, s in enumerate(sources) if s.object == obj), None)
            if index is None:
                self.report({"ERROR"}, "The active object is not a GL light of this scene")
                return {"CANCELLED"}
            state = read(scene, None, context.view_layer).state
            text = gl_calls.write_light(index, state.lights[index], obj.name)
        context.window_manager.clipboard = text
        self.report({"INFO"}, f"{len(text.splitlines())} lines of GL calls copied")
        return {"FINISHED"}


classes = (GL_LIGHTING_OT_export_code, GL_LIGHTING_OT_import_code,
           GL_LIGHTING_OT_copy_gl_calls)

register, unregister = bpy.utils.register_classes_factory(classes)
