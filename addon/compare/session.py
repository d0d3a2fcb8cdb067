"""One comparison, run a render at a time: ``step()`` renders the next item and writes its
files at once (EXR, PNG preview, heat map, report), so whatever has finished stays on disk
if a later render fails or the user cancels; ``finish()`` puts the scene back exactly as it
was and writes the sheet and the final report.

The modal operator calls ``step()`` from a timer, the headless path in a loop (``run``).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import asdict
from pathlib import Path

import bpy
import numpy as np

from .. import look
from ..look import sync
from . import images, metrics, pbr, pixels, plan, render, report
from .plan import CompareError, Item, Options
from .records import RenderResult, Skipped, Snapshot
from .restore import Restorer

Progress = Callable[[int, int, str], None]  # (finished, total, what is happening)
HEATMAP_PERCENTILE = 99.5  # the heat map's top colour; brighter outliers are clipped


def check_comparable(scene: bpy.types.Scene) -> None:
    """The scene can be compared: a camera, lights, and mesh objects with materials."""
    if scene.camera is None:
        raise CompareError(f"scene '{scene.name}' has no camera: both renders show the "
                           "camera's view; add a camera (Add > Camera) and make it the "
                           "scene camera")
    lights = [o for o in scene.objects if o.type == "LIGHT" and not o.hide_render]
    if not lights:
        raise CompareError(f"scene '{scene.name}' has no lights that render: add a point, "
                           "spot or sun light (the physically based render would be lit by "
                           "the world only, the GL look by ambient light only)")
    if not pbr.scene_materials(scene):
        raise CompareError(f"scene '{scene.name}' has no mesh object with an editable "
                           "material: nothing to compare")


class Session:
    def __init__(self, scene: bpy.types.Scene, view_layer: bpy.types.ViewLayer,
                 options: Options, progress: Progress | None = None) -> None:
        """Check everything first: a CompareError here leaves the scene untouched."""
        plan.check(options)
        check_comparable(scene)
        self.out = plan.output_folder(options.output_dir)
        plan.check_writable(self.out)
        self.scene, self.view_layer, self.options = scene, view_layer, options
        self.progress = progress
        self.items = plan.items(options)
        render_settings = scene.render
        self.width, self.height = plan.resolution(
            options, render_settings.resolution_x, render_settings.resolution_y,
            render_settings.pixel_aspect_x / render_settings.pixel_aspect_y)
        self.results: list[RenderResult] = []
        self.skipped: list[Skipped] = []
        self.warnings: list[str] = []
        self.notes: pbr.PbrMapping | None = None
        self.status, self.message = "running", ""
        self.started = time.perf_counter()
        self.index = 0
        self._settings, self._physical, self._gl = Restorer(), Restorer(), Restorer()
        self._phase: str | None = None
        self._variant: tuple[str, str] | None = None
        self._eevee_error: str | None = None
        self._reference: np.ndarray | None = None
        self._previews: list[tuple[str, np.ndarray]] = []
        self._finished = False
        self.sheet_written = False
        self._bounces, self._seed = scene.cycles.max_bounces, scene.cycles.seed
        try:
            render.set_up(scene, self._settings, self.width, self.height, options.filter_width)
        except BaseException:
            self._settings.restore()
            raise

    # --- running -------------------------------------------------------------------------

    @property
    def done(self) -> bool:
        return self.index >= len(self.items)

    def _say(self, text: str) -> None:
        if self.progress is not None:
            self.progress(self.index, len(self.items), text)

    def step(self) -> bool:
        """Render the next item and write its files; False once every item is done."""
        if self.done or self._finished:
            return False
        item = self.items[self.index]
        done = "finished"
        if item.engine == "EEVEE" and self._eevee_error is not None:
            self.skipped.append(Skipped(item.name, self._eevee_error))
            done = "skipped"
        else:
            self._say(f"rendering {item.name}")
            try:
                self._render(item)
            except render.EngineUnavailable as error:
                self._eevee_error = str(error)
                self.warnings.append(f"{error}; the EEVEE renders are left out")
                self.skipped.append(Skipped(item.name, str(error)))
                done = "skipped"
        self.index += 1
        self._say(f"{done} {item.name}")
        report.write(self.snapshot())
        return not self.done

    def _enter(self, item: Item) -> float:
        """Put the scene in the state ``item`` renders; the seconds that took."""
        start = time.perf_counter()
        if item.look == "PBR" and self._phase != "PBR":
            self._leave_gl()
            self.notes = pbr.put_in_place(self.scene, self._physical, self.options.materials)
            self.warnings += [w for w in self.notes.warnings if w not in self.warnings]
            self._phase = "PBR"
        elif item.look == "GL":
            if self._phase == "PBR":
                self._report_restore_errors(self._physical.restore())
            self._phase = "GL"
            shading, specular_model = item.shading, item.specular_model
            assert shading is not None and specular_model is not None  # a GL item has both
            if (shading, specular_model) != self._variant:
                self._use_variant(shading, specular_model)
                self._variant = (shading, specular_model)
        return time.perf_counter() - start

    def _use_variant(self, shading: str, specular_model: str) -> None:
        settings = self.scene.gl_lighting
        self._gl.set(settings, "shading", shading)  # rebuilds an applied look
        self._gl.set(settings, "specular_model", specular_model)
        if not settings.is_applied:
            try:
                report_ = look.apply(self.scene)
            except look.LookError as error:
                raise render.RenderFailed(f"the GL look cannot be applied: {error}") from None
            def restore() -> None:
                look.revert(self.scene)
                sync.forget(self.scene)

            self._gl.on_restore(restore)
            sync.remember(self.scene)
            self.warnings += [w for w in report_.warnings + report_.skipped
                              if w not in self.warnings]

    def _leave_gl(self) -> None:
        if self._gl:
            self._report_restore_errors(self._gl.restore())
        self._variant = None

    def _render(self, item: Item) -> None:
        prepare = self._enter(item)
        bounces = 0 if item.look == "GL" else (
            self.options.max_bounces if self.options.max_bounces >= 0 else self._bounces)
        # The ladder's samples must be independent of the reference's (the same seed would
        # make a 256-sample render the first quarter of a 1024-sample one); the GL look
        # shares the reference's camera rays.
        seed = (self._seed + 1) % 2**31 if item.role == "noise" else self._seed
        render.use_engine(self.scene, self._settings, item.engine, item.samples, bounces, seed)
        exr = self.out / f"{item.name}.exr"
        seconds = render.render_to_exr(self.scene, self.view_layer, exr, item.engine)
        rgba = pixels.read_image(exr)
        if rgba.shape[:2] != (self.height, self.width):
            raise render.RenderFailed(f"{item.name}: rendered {rgba.shape[1]}×{rgba.shape[0]}"
                                      f" pixels, expected {self.width}×{self.height}")
        if item.role == "reference":
            self._reference = rgba
        assert self._reference is not None, "the reference renders first"
        preview = pixels.to_bytes(rgba, self.options.view_transform)
        pixels.write_png(self.out / f"{item.name}.png", preview)
        self._previews.append((item.label, preview))
        heatmap, heatmap_max = None, None
        if item.role != "reference":
            diff = metrics.difference(rgba, self._reference)
            heatmap_max = _heat_scale(diff)
            heatmap = f"{item.name}-diff.png"
            pixels.write_png(self.out / heatmap, images.heatmap(diff, heatmap_max))
        self.results.append(RenderResult(
            name=item.name, label=item.label, engine=item.engine, look=item.look,
            role=item.role, samples=item.samples, shading=item.shading,
            specular_model=item.specular_model, seconds=seconds, prepare_seconds=prepare,
            **asdict(metrics.compare(rgba, self._reference)), exr=exr.name,
            png=f"{item.name}.png", heatmap=heatmap, heatmap_max=heatmap_max))

    # --- ending ----------------------------------------------------------------------------

    def _report_restore_errors(self, errors: list[str]) -> None:
        if errors:
            self.warnings.append("restoring the scene: " + "; ".join(errors))

    def finish(self, status: str = "completed", message: str = "") -> None:
        """Restore the scene (always, whatever happened) and write the final files."""
        if self._finished:
            return
        self._finished = True
        self.status, self.message = status, message
        for restorer in (self._gl, self._physical, self._settings):
            self._report_restore_errors(restorer.restore())
        for item in self.items[self.index:]:
            self.skipped.append(Skipped(item.name, status))
        try:  # the scene is back already: a full disk must not hide that with an error
            if self._previews:
                pixels.write_png(self.out / report.SHEET, images.sheet(self._previews))
                self.sheet_written = True
        except OSError as error:
            self.warnings.append(f"cannot write {report.SHEET}: {error}")
        try:
            report.write(self.snapshot())
        except OSError as error:
            self.message = f"{self.message}; cannot write the report: {error}".lstrip("; ")

    def snapshot(self) -> Snapshot:
        notes = self.notes
        return Snapshot(
            scene=self.scene.name, out=self.out, status=self.status, message=self.message,
            resolution=(self.width, self.height), settings=self.options.as_dict(),
            results=tuple(self.results), skipped=tuple(self.skipped),
            warnings=tuple(self.warnings),
            material_mapping=tuple(notes.materials) if notes else (),
            light_mapping=tuple(notes.lights) if notes else (),
            seconds=time.perf_counter() - self.started, sheet_written=self.sheet_written,
            done=self.index, total=len(self.items))

    def cancel(self) -> None:
        self.finish("cancelled", "cancelled by the user")

    @property
    def sheet_path(self) -> Path:
        return self.out / report.SHEET


def _heat_scale(diff: np.ndarray) -> float:
    magnitude = diff.max(axis=-1)
    nonzero = magnitude[magnitude > 0.0]
    if nonzero.size == 0:
        return 1e-6
    return float(max(np.percentile(nonzero, HEATMAP_PERCENTILE), 1e-6))


def run(scene: bpy.types.Scene, view_layer: bpy.types.ViewLayer, options: Options,
        progress: Progress | None = None) -> Session:
    """The whole comparison at once. Any exception (a failed render, Ctrl-C) restores the
    scene, keeps the finished files and the report of what completed, and propagates."""
    session = Session(scene, view_layer, options, progress)
    try:
        while session.step():
            pass
    except KeyboardInterrupt:
        session.finish("cancelled", "interrupted (Ctrl-C)")
        raise
    except BaseException as error:
        session.finish("failed", str(error) or type(error).__name__)
        raise
    session.finish("completed")
    return session


__all__ = ["CompareError", "Options", "Session", "check_comparable", "run"]
