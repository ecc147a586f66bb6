"""Long operators that keep Blender responsive: the work on a thread, progress, Esc to cancel.

An operator built on :class:`BackgroundWork` splits its work in three (``plan`` returns them
as a :class:`Work`):

* ``plan(context)`` (main thread): read and check the Blender data and the operator's
  properties, copying what the work needs into plain values;
* ``work.compute()`` (any thread): the core call, numpy and scipy only, no ``bpy``;
* ``work.finish(result)`` (main thread): write the results, return the report lines.

``execute`` (scripts, ``EXEC_DEFAULT``, background Blender) runs the three in a row, with the
progress cursor on big meshes. ``invoke`` from the UI runs ``compute`` on a worker thread
(numpy and scipy release the GIL) and a :class:`Runner` follows it on a timer: Blender's
progress cursor and a status-bar line with the percentage, viewport navigation still works,
other input waits, and **Esc** cancels. The core's :func:`core.progress.checkpoint` calls stop
the thread within one chunk or iteration, and because nothing is written before ``finish``,
a cancelled run leaves the file as it was.
"""

from __future__ import annotations

import bpy

import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from ..core import CrestlineError
from ..core.progress import Cancelled, reporting
from . import mesh_io

#: below this many vertices invoke runs the work at once (a thread would only add overhead)
MODAL_MIN_VERTICES = 20_000
#: seconds between the runner's looks at the thread
POLL_SECONDS = 0.1
#: events the viewport keeps while the work runs (orbit, pan, zoom); other input waits
NAVIGATION = frozenset({
    "MOUSEMOVE", "INBETWEEN_MOUSEMOVE", "MIDDLEMOUSE", "WHEELUPMOUSE", "WHEELDOWNMOUSE", "WHEELINMOUSE",
    "WHEELOUTMOUSE", "TRACKPADPAN", "TRACKPADZOOM", "MOUSEROTATE", "MOUSESMARTZOOM", "NDOF_MOTION",
    "WINDOW_DEACTIVATE", "TIMER", "TIMER_REPORT", "TIMERREGION",
})
ERRORS = (CrestlineError, mesh_io.MeshInputError)

Messages = list[tuple[str, str]]  # (report level, text)


@dataclass
class Work:
    """What a long operator does, split for a worker thread (see the module docstring)."""

    compute: Callable[[], Any]
    finish: Callable[[Any], Messages]
    size: int  # vertices: small work runs at once
    what: str  # the status line: "Extracting feature lines"
    target: Any = None  # the Blender object the results go to, checked before finish

    def check_target(self) -> None:
        """Refuse to write when the target went away (deleted, undone) while the work ran."""
        if self.target is None:
            return
        try:
            self.target.name  # noqa: B018 - a removed datablock raises ReferenceError here
        except ReferenceError:
            raise CrestlineError("the object was removed while Crestline was computing: nothing was written") from None


class Job:
    """``compute()`` on a daemon thread, its progress fraction and cooperative cancellation."""

    def __init__(self, compute: Callable[[], Any]):
        self.fraction = 0.0
        self._compute = compute
        self._stop = threading.Event()
        self._result: Any = None
        self._error: BaseException | None = None
        self._thread = threading.Thread(target=self._run, name="crestline-job", daemon=True)

    def start(self) -> Job:
        self._thread.start()
        return self

    def _hook(self, fraction: float) -> bool:
        self.fraction = fraction
        return self._stop.is_set()

    def _run(self) -> None:
        try:
            with reporting(self._hook):
                self._result = self._compute()
        except BaseException as ex:  # handed to the main thread by result()
            self._error = ex

    @property
    def done(self) -> bool:
        return not self._thread.is_alive()

    def cancel(self, wait: float = 10.0) -> bool:
        """Ask the work to stop at its next checkpoint; True once the thread has ended."""
        self._stop.set()
        self._thread.join(wait)
        return self.done

    def result(self) -> Any:
        if self._error is not None:
            raise self._error
        return self._result


def _deliver(report: Callable[[set, str], None], messages: Messages) -> None:
    for level, text in messages:
        report({level}, text)


def run_now(op, context, work: Work) -> set[str]:
    """The three steps in a row on this thread, with the progress cursor on big meshes."""
    wm = context.window_manager
    big = work.size >= MODAL_MIN_VERTICES
    if big:
        wm.progress_begin(0, 100)
    try:
        with reporting(lambda f: wm.progress_update(int(100 * f)) if big else None):
            result = work.compute()
        work.check_target()
        _deliver(op.report, work.finish(result))
    except ERRORS as ex:
        op.report({"ERROR"}, str(ex))
        return {"CANCELLED"}
    finally:
        if big:
            wm.progress_end()
    return {"FINISHED"}


class Runner:
    """Follows one :class:`Job` from an operator's modal handler: ``step`` per event."""

    def __init__(self, work: Work, report: Callable[[set, str], None], label: str):
        self.work, self.report, self.label = work, report, label
        self.job: Job | None = None
        self._timer = None
        self._t0 = 0.0

    def start(self, context) -> None:
        wm = context.window_manager
        self._t0 = time.perf_counter()
        self.job = Job(self.work.compute).start()
        self._timer = wm.event_timer_add(POLL_SECONDS, window=context.window)
        wm.progress_begin(0, 100)
        self._status(context)

    def _status(self, context) -> None:
        text = f"Crestline: {self.work.what}... {int(100 * self.job.fraction)}%  (Esc to cancel)"
        if context.workspace is not None:
            context.workspace.status_text_set(text)
        if context.area is not None:
            context.area.header_text_set(text)

    def stop(self, context) -> None:
        """Remove the timer, the progress cursor and the status text (idempotent)."""
        wm = context.window_manager
        if self._timer is not None:
            wm.event_timer_remove(self._timer)
            self._timer = None
            wm.progress_end()
            if context.workspace is not None:
                context.workspace.status_text_set(None)
            if context.area is not None:
                context.area.header_text_set(None)

    def cancel(self, context) -> set[str]:
        self.job.cancel()
        self.stop(context)
        self.report({"INFO"}, f"{self.label}: cancelled, nothing was changed")
        return {"CANCELLED"}

    def step(self, context, event_type: str, event_value: str = "NOTHING") -> set[str]:
        """One modal event: Esc cancels, timers look at the job, navigation passes through."""
        if event_type == "ESC" and event_value == "PRESS":
            return self.cancel(context)
        if not self.job.done:
            if event_type in ("TIMER", "TIMER_REPORT", "TIMERREGION"):
                context.window_manager.progress_update(int(100 * self.job.fraction))
                self._status(context)
            return {"PASS_THROUGH"} if event_type in NAVIGATION else {"RUNNING_MODAL"}
        self.stop(context)
        try:
            result = self.job.result()
            self.work.check_target()
            _deliver(self.report, self.work.finish(result))
        except Cancelled:
            self.report({"INFO"}, f"{self.label}: cancelled, nothing was changed")
            return {"CANCELLED"}
        except ERRORS as ex:
            self.report({"ERROR"}, str(ex))
            return {"CANCELLED"}
        return {"FINISHED"}


class BackgroundWork:
    """Mixin for operators whose ``plan(context) -> Work`` may take seconds to compute."""

    def plan(self, context) -> Work:  # pragma: no cover - every operator defines it
        raise NotImplementedError

    def execute(self, context):
        try:
            work = self.plan(context)
        except ERRORS as ex:
            self.report({"ERROR"}, str(ex))
            return {"CANCELLED"}
        return run_now(self, context, work)

    def invoke(self, context, event):
        if hasattr(self, "take_scene_defaults"):  # common.SceneDefaults: unset options from the sidebar
            self.take_scene_defaults(context)
        if bpy.app.background or context.window is None:
            return self.execute(context)
        try:
            work = self.plan(context)
        except ERRORS as ex:
            self.report({"ERROR"}, str(ex))
            return {"CANCELLED"}
        if work.size < MODAL_MIN_VERTICES:
            return run_now(self, context, work)
        self._runner = Runner(work, self.report, self.bl_label)
        self._runner.start(context)
        context.window_manager.modal_handler_add(self)
        return {"RUNNING_MODAL"}

    def modal(self, context, event):
        return self._runner.step(context, event.type, event.value)

    def cancel(self, context):
        """Blender ends the modal operator (file loaded, window closed): stop the thread."""
        runner = getattr(self, "_runner", None)
        if runner is not None and runner.job is not None:
            runner.job.cancel()
            runner.stop(context)
