"""``bpy.ops.gl_lighting.compare`` and ``bpy.ops.gl_lighting.materials_from_principled``.

Compare runs modally from the UI (a timer renders one item per step; Esc cancels between
renders; the window manager's progress shows how far it is) and synchronously from scripts
and in background mode (a progress bar on the terminal; Ctrl-C cancels). Either way the
scene is restored and the finished files stay.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import bpy

from ...node_groups.equation.parameters import SHADING_MODES
from ..core import checks
from ..core.reporting import send_notes
from . import from_principled, interrupt, pbr, plan, state
from .plan import CompareError, Options
from .session import Session

_SPECULAR_ITEMS = [("BLINN", "Blinn", "GL's half-vector specular"),
                   ("PHONG", "Phong", "Mirror-vector specular")]
_ENGINE_ITEMS = [("CYCLES", "Cycles", "Path traced: the reference, the sample ladder and the "
                  "GL look"),
                 ("EEVEE", "EEVEE", "Rasterized: the GL look and one physically based "
                  "render (needs a GPU; slow the first time)")]
_MATERIAL_ITEMS = [("DERIVED", "From GL Values", "Physically based materials and lights "
                    "derived from the GL values (the documented mapping)"),
                   ("OWN", "Own Shaders", "Each material's own node tree and the lights as "
                    "they are (e.g. a Cycles scene set up with From Principled)")]
_VIEW_ITEMS = [("RAW", "Raw", "The values as bytes, as a GL 1.x framebuffer shows them"),
               ("STANDARD", "Standard", "sRGB display encoding")]


def settings_properties(min_size: int = 1) -> dict:
    """The compare settings that both the operator and the Scene panel's choices hold, defined
    once (the panel asks for a larger smallest size)."""
    return {
        "output_dir": bpy.props.StringProperty(
            name="Output Folder", subtype="DIR_PATH", default="",
            description="Folder for the EXRs, PNGs and report (created if missing); empty: "
                        "'gl_compare' next to the file, or in the temporary folder"),
        "samples": bpy.props.StringProperty(
            name="Sample Ladder", default=" ".join(map(str, plan.DEFAULT_SAMPLES)),
            description="Cycles sample counts to measure noise at, e.g. '1 4 16 64 256'"),
        "reference_samples": bpy.props.IntProperty(
            name="Reference Samples", default=plan.DEFAULT_REFERENCE, min=1, soft_max=16384,
            description="Samples of the converged Cycles reference every error is measured "
                        "against"),
        "size": bpy.props.IntProperty(
            name="Size", default=plan.DEFAULT_SIZE, min=min_size, max=plan.MAX_SIZE,
            description="Longer side of the renders in pixels when Resolution is (0, 0)"),
        "materials": bpy.props.EnumProperty(
            name="Physically Based", items=_MATERIAL_ITEMS, default="DERIVED",
            description="What the physically based renders use"),
    }


def default_output_dir() -> str:
    """Next to the saved file, or in the system's temporary folder for an unsaved one."""
    if bpy.data.filepath:
        return "//gl_compare"
    return str(Path(tempfile.gettempdir()) / "gl_compare")


class GL_LIGHTING_OT_compare(bpy.types.Operator):
    """Render the scene with the GL look and with Cycles' physically based look from the same
    lights and materials; write the images, a difference heat map and a speed-against-error
    report"""

    bl_idname = "gl_lighting.compare"
    bl_label = "Compare with Cycles"
    bl_options = {"REGISTER"}

    engines: bpy.props.EnumProperty(
        name="Engines", items=_ENGINE_ITEMS, options={"ENUM_FLAG"}, default={"CYCLES"},
        description="Engines to render with (Cycles is needed for the reference)")
    shadings: bpy.props.EnumProperty(
        name="Shading", items=SHADING_MODES, options={"ENUM_FLAG"},
        default={"FLAT", "GOURAUD", "PHONG"}, description="GL shading modes to render")
    specular_models: bpy.props.EnumProperty(
        name="Specular", items=_SPECULAR_ITEMS, options={"ENUM_FLAG"},
        default={"BLINN", "PHONG"}, description="GL specular models to render")
    resolution: bpy.props.IntVectorProperty(
        name="Resolution", size=2, default=(0, 0), min=0, max=plan.MAX_SIZE,
        description="Render size in pixels; (0, 0): the scene's shape scaled to Size")
    max_bounces: bpy.props.IntProperty(
        name="Max Bounces", default=-1, min=-1, soft_max=32,
        description="Cycles light bounces of the physically based renders (0: direct light "
                    "only); -1: the scene's own")
    filter_width: bpy.props.FloatProperty(
        name="Filter Width", default=0.01, min=0.01, max=10.0,
        description="Pixel filter width; 0.01 samples pixel centres only, so the GL look is "
                    "exact at one sample and Cycles' error is noise, not anti-aliasing")
    gl_samples: bpy.props.IntProperty(
        name="GL Samples", default=1, min=1, soft_max=64,
        description="Cycles samples of the GL look (one is exact with a 0.01 filter)")
    eevee_samples: bpy.props.IntProperty(
        name="EEVEE Samples", default=16, min=1, soft_max=256,
        description="Samples of EEVEE's physically based render")
    view_transform: bpy.props.EnumProperty(
        name="Previews", items=_VIEW_ITEMS, default="RAW",
        description="How the PNG previews encode the linear values (the EXRs stay linear)")
    open_results: bpy.props.BoolProperty(
        name="Open Results", default=True,
        description="Show the sheet in an Image Editor when done (interactive use)")

    _session: Session | None = None
    _timer = None

    @classmethod
    def poll(cls, context: bpy.types.Context) -> bool:
        return checks.scene_camera(cls, context)

    def compare_options(self) -> Options:
        samples = plan.parse_samples(self.samples)  # CompareError on a bad ladder
        return Options(
            output_dir=self.output_dir or default_output_dir(), samples=samples,
            reference_samples=self.reference_samples,
            engines=tuple(e for e in plan.ENGINES if e in self.engines),
            shadings=tuple(s for s in plan.SHADINGS if s in self.shadings),
            specular_models=tuple(m for m in plan.SPECULAR_MODELS
                                  if m in self.specular_models),
            resolution=tuple(self.resolution), size=self.size,
            materials=self.materials, max_bounces=self.max_bounces,
            filter_width=round(self.filter_width, 6), gl_samples=self.gl_samples,
            eevee_samples=self.eevee_samples, view_transform=self.view_transform)

    def _start(self, context: bpy.types.Context, progress) -> Session | None:
        if context.scene.name_full in state.RUNNING:
            self.report({"ERROR"}, "A comparison of this scene is already running")
            return None
        try:
            return Session(context.scene, context.view_layer, self.compare_options(), progress)
        except CompareError as error:
            self.report({"ERROR"}, f"GL Lighting compare: {error}")
            return None

    def _end(self, context: bpy.types.Context, session: Session) -> set[str]:
        state.RUNNING.discard(session.scene.name_full)
        state.publish(session.scene.name_full, session.snapshot())
        for warning in session.warnings:
            self.report({"WARNING"}, warning)
        where = f"{session.out / 'report.html'}"
        done = len(session.results)
        if session.status == "completed":
            self.report({"INFO"}, f"GL Lighting compare: {done} render(s), report {where}")
            if self.open_results and not bpy.app.background:
                _show_image(context, session.sheet_path)
            return {"FINISHED"}
        if session.status == "cancelled":
            self.report({"WARNING"}, f"GL Lighting compare {session.message}; the {done} "
                                     f"finished render(s) are kept, report {where}")
            return {"CANCELLED"}
        self.report({"ERROR"}, f"GL Lighting compare failed: {session.message}; the {done} "
                               f"finished render(s) are kept, report {where}")
        return {"CANCELLED"}

    # --- synchronous (scripts, background) ---------------------------------------------------

    def execute(self, context: bpy.types.Context) -> set[str]:
        wm = context.window_manager
        bar = TerminalBar() if bpy.app.background else None

        def progress(done: int, total: int, text: str) -> None:
            wm.progress_update(done)
            if bar is not None:
                bar(done, total, text)

        session = self._start(context, progress)
        if session is None:
            return {"CANCELLED"}
        wm.progress_begin(0, len(session.items))
        try:
            with interrupt.stop_between_renders(bpy.app.background) as interrupted:
                while not interrupted() and session.step():
                    pass
            if interrupted():
                raise KeyboardInterrupt
        except KeyboardInterrupt:
            session.finish("cancelled", "interrupted (Ctrl-C)")
        except Exception as error:
            session.finish("failed", str(error) or type(error).__name__)
        else:
            session.finish("completed")
        finally:
            wm.progress_end()
            if bar is not None:
                bar.close()
        return self._end(context, session)

    # --- modal (interactive) -----------------------------------------------------------------

    def invoke(self, context: bpy.types.Context, event: bpy.types.Event) -> set[str]:
        if bpy.app.background or context.window is None:
            return self.execute(context)
        wm = context.window_manager
        name = context.scene.name_full  # the context given to invoke does not last

        def progress(done: int, total: int, text: str) -> None:
            wm.progress_update(done)
            shown = state.SHOWN.setdefault(name, state.Shown("running", ""))
            shown.done, shown.total, shown.message = done, total, text

        session = self._start(context, progress)
        if session is None:
            return {"CANCELLED"}
        self._session = session
        state.RUNNING.add(name)
        state.publish(name, session.snapshot())
        wm.progress_begin(0, len(session.items))
        self._timer = wm.event_timer_add(0.05, window=context.window)
        wm.modal_handler_add(self)
        self.report({"INFO"}, f"GL Lighting compare: {len(session.items)} renders; Esc "
                              "cancels")
        return {"RUNNING_MODAL"}

    def modal(self, context: bpy.types.Context, event: bpy.types.Event) -> set[str]:
        session = self._session
        if session is None:
            return {"CANCELLED"}
        if event.type == "ESC":
            session.cancel()
            return self._stop(context, session)
        if event.type != "TIMER":
            return {"RUNNING_MODAL"}  # the scene must not change under the comparison
        try:
            more = session.step()
        except Exception as error:
            session.finish("failed", str(error) or type(error).__name__)
            return self._stop(context, session)
        state.publish(session.scene.name_full, session.snapshot())
        _redraw(context)
        if more:
            return {"RUNNING_MODAL"}
        session.finish("completed")
        return self._stop(context, session)

    def cancel(self, context: bpy.types.Context) -> None:
        if self._session is not None:
            self._session.cancel()
            self._stop(context, self._session)

    def _stop(self, context: bpy.types.Context, session: Session) -> set[str]:
        wm = context.window_manager
        if self._timer is not None:
            wm.event_timer_remove(self._timer)
            self._timer = None
        wm.progress_end()
        self._session = None
        result = self._end(context, session)
        _redraw(context)
        return result


class TerminalBar:
    """``[#####.....] 5/12 rendering cycles-pbr-16`` on stderr: redrawn in place on a
    terminal, one line per step otherwise."""

    WIDTH = 28

    def __init__(self) -> None:
        self.tty = sys.stderr.isatty()
        self.last = ""

    def __call__(self, done: int, total: int, text: str) -> None:
        filled = round(self.WIDTH * done / max(total, 1))
        line = f"[{'#' * filled}{'.' * (self.WIDTH - filled)}] {done}/{total} {text}"
        if self.tty:
            sys.stderr.write("\r" + line.ljust(len(self.last)))
        else:
            sys.stderr.write(line + "\n")
        sys.stderr.flush()
        self.last = line

    def close(self) -> None:
        if self.tty and self.last:
            sys.stderr.write("\n")
            sys.stderr.flush()


def _redraw(context: bpy.types.Context) -> None:
    screen = getattr(context, "screen", None)
    for area in screen.areas if screen is not None else ():
        if area.type == "PROPERTIES":
            area.tag_redraw()


def _image_editors(context: bpy.types.Context) -> list:
    return [area for window in context.window_manager.windows for area in window.screen.areas
            if area.type == "IMAGE_EDITOR"]


def _show_image(context: bpy.types.Context, path: Path) -> None:
    """Open ``path`` in an Image Editor: an open one, else the render view Blender opens
    for renders (a temporary window, by default)."""
    if not path.is_file():
        return
    image = bpy.data.images.load(str(path), check_existing=True)
    image.reload()
    areas = _image_editors(context)
    if not areas:
        try:
            bpy.ops.render.view_show("INVOKE_DEFAULT")
        except RuntimeError:
            return
        areas = _image_editors(context)
    if areas:
        areas[0].spaces.active.image = image


class GL_LIGHTING_OT_materials_from_principled(bpy.types.Operator):
    """Set each material's GL values from its Principled BSDF (base colour, metallic,
    roughness, specular, emission) by the inverse of the comparison's mapping, so that a
    Cycles scene can be compared with its GL look"""

    bl_idname = "gl_lighting.materials_from_principled"
    bl_label = "GL Values from Principled BSDF"
    bl_options = {"REGISTER", "UNDO"}

    physical_lights: bpy.props.BoolProperty(
        name="Physical Lights", default=True,
        description="Also switch the scene's point, spot and sun lights to Physical mode "
                    "(GL values from the light's colour and power)")

    def execute(self, context: bpy.types.Context) -> set[str]:
        scene = context.scene
        materials = pbr.scene_materials(scene)
        if not materials:
            self.report({"ERROR"}, "No mesh object with an editable material in the scene")
            return {"CANCELLED"}
        outcome = from_principled.set_from_principled(materials)
        lights = from_principled.physical_lights(scene) if self.physical_lights else 0
        send_notes(self, outcome)
        if not outcome.materials:
            self.report({"ERROR"}, "No material has a Principled BSDF to take GL values "
                                   "from")
            return {"CANCELLED"}
        text = f"GL Lighting: GL values of {len(outcome.materials)} material(s) from their " \
               "Principled BSDF"
        if self.physical_lights:
            text += f"; {lights} light(s) switched to Physical"
        self.report({"INFO"}, text)
        return {"FINISHED"}


GL_LIGHTING_OT_compare.__annotations__.update(settings_properties())

classes = (GL_LIGHTING_OT_compare, GL_LIGHTING_OT_materials_from_principled)
