# SPDX-License-Identifier: GPL-3.0-or-later
"""Long work on a worker thread with progress and Esc, shared by every operator that can take a while.

:class:`Job` runs ``work(progress)`` on a thread; ``progress(fraction)`` returns False once the user has
cancelled, and the core kernels then raise :class:`InterruptedError` between chunks. :class:`ModalJob` is
the operator side: it starts the job, polls it on a window timer, shows the fraction in the status bar and
the window manager's progress cursor, cancels on Esc, and reports the outcome. The work must not touch
Blender data (read everything before, write everything in ``finish``, both on the main thread).
"""

import threading
import traceback

from ..core.errors import TexturyError


class Job:
    """``work(progress)`` on a daemon thread; ``fraction``, ``result``, ``error`` read from the main thread."""

    def __init__(self, work):
        self._work = work
        self.fraction = 0.0
        self.result = None
        self.error = None
        self._cancel = threading.Event()
        self._thread = threading.Thread(target=self._run, name="Textury job", daemon=True)

    def _progress(self, fraction) -> bool:
        self.fraction = min(1.0, max(self.fraction, float(fraction)))
        return not self._cancel.is_set()

    def _run(self):
        try:
            self.result = self._work(self._progress)
        except (TexturyError, InterruptedError) as error:
            self.error = error
        except Exception as error:  # a defect: keep the trace for the console, give the user a sentence
            traceback.print_exc()
            self.error = RuntimeError(f"Textury hit an internal error ({type(error).__name__}: {error}); "
                                      "the console has the details")

    def start(self) -> "Job":
        self._thread.start()
        return self

    def cancel(self) -> None:
        self._cancel.set()

    @property
    def cancelled(self) -> bool:
        return self._cancel.is_set()

    @property
    def running(self) -> bool:
        return self._thread.is_alive()

    def wait(self, timeout=None) -> bool:
        """Block until the work ends (tests and background mode); ``returns`` whether it has ended."""
        self._thread.join(timeout)
        return not self._thread.is_alive()


class ModalJob:
    """Mixin for operators: ``return self.start_job(context, work, finish, label)`` from ``invoke``.

    ``finish(context, result)`` runs on the main thread when the work succeeded; an error from the work
    or from ``finish`` becomes an ERROR report (a cancel a WARNING), and the operator is CANCELLED.
    """

    job_interval = 0.1  # seconds between polls: the interface never waits longer than this for the job

    def start_job(self, context, work, finish, label):
        self._job = Job(work).start()
        self._job_finish, self._job_label = finish, label
        window_manager = context.window_manager
        self._job_timer = window_manager.event_timer_add(self.job_interval, window=context.window)
        window_manager.progress_begin(0, 1000)
        window_manager.modal_handler_add(self)
        self._job_status(context)
        return {"RUNNING_MODAL"}

    def _job_status(self, context, text=None):
        workspace = getattr(context, "workspace", None)
        if workspace is not None:
            if text is None and self._job is not None and self._job.running:
                text = f"{self._job_label}: {100 * self._job.fraction:.0f}%   (Esc to cancel)"
            workspace.status_text_set(text)

    def modal(self, context, event):
        job = self._job
        if event.type == "ESC" and event.value in ("PRESS", "NOTHING"):
            job.cancel()
        elif event.type != "TIMER":
            return {"PASS_THROUGH"}
        context.window_manager.progress_update(int(1000 * job.fraction))
        if job.running:
            self._job_status(context)
            return {"RUNNING_MODAL"}
        context.window_manager.event_timer_remove(self._job_timer)
        context.window_manager.progress_end()
        self._job_status(context, None)
        self._job = None
        if job.error is not None:
            cancelled = isinstance(job.error, InterruptedError)
            self.report({"WARNING"} if cancelled else {"ERROR"}, str(job.error))
            return {"CANCELLED"}
        try:
            self._job_finish(context, job.result)
        except TexturyError as error:
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        return {"FINISHED"}
