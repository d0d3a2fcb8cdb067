"""Long work in steps, with progress and cancel: the bake (``bake.Bake``) and Apply
(``look.Build``) are jobs of steps, run at once from scripts and in the background (a line per
step on stdout there), or modal from the UI, with the window manager's progress and Esc to
cancel. A job changes nothing the user has before :meth:`Job.write`, and :meth:`Job.cancel`
takes away whatever its steps made, so a cancelled job leaves the file as it was. The
progress bar shows the share of the work done (``Job.share_done``: a job whose steps differ
in cost weighs them), the lines and a script's callback count steps."""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, Protocol, TypeVar

import bpy

Progress = Callable[[int, int, str], None]  # (steps done, steps in all, the next step's name)
# Steps run per timer tick in the UI: many short steps (Apply's) share a tick, a long one
# (a bake's object) takes one, and the UI answers Esc within about this long.
TICK_SECONDS = 0.05


Written = TypeVar("Written", covariant=True)  # what a job's write gives back
Result = TypeVar("Result")


class Job(Protocol[Written]):
    done: int

    @property
    def total(self) -> int: ...

    @property
    def next_name(self) -> str: ...

    @property
    def share_done(self) -> float: ...  # the done steps' share of the work, 0 to 1

    def step(self) -> bool: ...  # run the next step; False once every step has run

    def write(self) -> Written: ...  # finish: what the user sees changes here

    def cancel(self) -> None: ...  # drop what the steps made


# The jobs of the modal operators running now: the live sync (``sync``) waits until they
# end, for nothing may change under a job that a cancel must take back.
_modal_jobs: list[Job[Any]] = []


def modal_job_running() -> bool:
    return bool(_modal_jobs)


def run(job: Job[Result], progress: Progress | None = None) -> Result:
    """Run every step of ``job`` and write it. ``progress`` is called before each step and
    once at the end; whatever it (or a step) raises, Ctrl-C included, cancels the job."""
    try:
        while True:
            if progress is not None:
                progress(job.done, job.total, job.next_name)
            if job.done == job.total:
                break
            job.step()
    except BaseException:
        job.cancel()
        raise
    return job.write()


def progress_reporter(context: bpy.types.Context, label: str, job: Job[Any]) -> Progress:
    """A progress callback for ``run(job, …)``: the window manager's progress indicator
    (the job's share of the work done), and on stdout when Blender runs in the background
    a line per step ("GL bake: 3/10 Cube"), or per percent of the steps where there are
    more than 100."""
    wm = context.window_manager
    started = False
    shown = -1

    def report(done: int, total: int, name: str) -> None:
        nonlocal started, shown
        if not started:
            wm.progress_begin(0.0, 1.0)
            started = True
        wm.progress_update(job.share_done)
        percent = done * 100 // max(total, 1)
        if bpy.app.background and (percent != shown or done == total or total <= 100):
            shown = percent
            line = f"{label}: {done}/{total}" + (f" {name}" if name else " done")
            print(line, file=sys.stdout, flush=True)

    return report


class SteppedOperator:
    """The modal half of an operator whose work is a :class:`Job`: :meth:`invoke` from the
    UI steps it on a timer with the window manager's progress, Esc cancels; without a
    window it runs ``execute``. A subclass gives ``refused`` (the exception that means the
    job cannot start), ``what`` (for the cancel message), ``_job_for(context)`` and
    ``_finish(context, written)``."""

    refused: type[Exception] = Exception
    what = "work"
    _job: Job[Any] | None = None
    _timer = None

    if TYPE_CHECKING:  # given by bpy.types.Operator, which the subclass also derives from
        def execute(self, context: bpy.types.Context) -> set[str]: ...

        def report(self, type: set[str], message: str) -> None: ...

    def _job_for(self, context: bpy.types.Context) -> Job[Any]:
        raise NotImplementedError

    def _finish(self, context: bpy.types.Context, written: Any) -> set[str]:
        raise NotImplementedError

    def invoke(self, context: bpy.types.Context, event: bpy.types.Event) -> set[str]:
        if bpy.app.background or context.window is None:
            return self.execute(context)
        try:
            job = self._job_for(context)
        except self.refused as error:
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        self._begin(context, job)
        wm = context.window_manager
        self._timer = wm.event_timer_add(0.01, window=context.window)
        wm.modal_handler_add(self)
        return {"RUNNING_MODAL"}

    def _begin(self, context: bpy.types.Context, job: Job[Any]) -> None:
        self._job = job
        _modal_jobs.append(job)
        context.window_manager.progress_begin(0.0, 1.0)

    def modal(self, context: bpy.types.Context, event: bpy.types.Event) -> set[str]:
        job = self._job
        if job is None:
            return {"CANCELLED"}
        if event.type == "ESC":
            self.cancel(context)
            self.report({"WARNING"},
                        f"GL Lighting: {self.what} cancelled, nothing was changed")
            return {"CANCELLED"}
        if event.type != "TIMER":
            return {"RUNNING_MODAL"}  # the scene must not change under the job
        deadline = time.perf_counter() + TICK_SECONDS
        try:
            more = job.step()
            while more and time.perf_counter() < deadline:
                more = job.step()
        except Exception:
            self.cancel(context)
            raise
        context.window_manager.progress_update(job.share_done)
        if more:
            return {"RUNNING_MODAL"}
        self._stop(context)
        return self._finish(context, job.write())

    def cancel(self, context: bpy.types.Context) -> None:
        if self._job is not None:
            self._job.cancel()
        self._stop(context)

    def _stop(self, context: bpy.types.Context) -> None:
        wm = context.window_manager
        if self._timer is not None:
            wm.event_timer_remove(self._timer)
            self._timer = None
        wm.progress_end()
        if self._job in _modal_jobs:
            _modal_jobs.remove(self._job)
        self._job = None
