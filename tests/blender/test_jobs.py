# SPDX-License-Identifier: GPL-3.0-or-later
"""The modal worker-thread path of long operators, driven headless with a recording window manager.

Background Blender has no window, so the operators run ``execute`` there; these tests drive the same
``ModalJob`` state machine that ``invoke`` uses in a window, event by event.
"""

import threading
import time
from types import SimpleNamespace

import numpy as np

from addon.blender.jobs import Job, ModalJob
from addon.core.texture import bake


class Recorder:
    """Stands in for the window manager and the workspace, and keeps what the job asked of them."""

    def __init__(self):
        self.calls = []

    def __getattr__(self, name):
        def record(*args, **kwargs):
            self.calls.append((name, args))
            return name
        return record

    def names(self):
        return [name for name, _ in self.calls]


class FakeOperator(ModalJob):
    def __init__(self):
        self.reports = []
        self.finished = None

    def report(self, kind, message):
        self.reports.append((next(iter(kind)), message))


def _context():
    return SimpleNamespace(window="window", window_manager=Recorder(), workspace=Recorder())


def _event(kind, value="NOTHING"):
    return SimpleNamespace(type=kind, value=value)


def _drive(operator, context, events, limit=30.0):
    """Send the events, then timer events until the operator ends; ``returns`` its final state."""
    for event in events:
        state = operator.modal(context, event)
    deadline = time.monotonic() + limit
    while state == {"RUNNING_MODAL"}:
        assert time.monotonic() < deadline, "the job never ended"
        time.sleep(0.01)
        state = operator.modal(context, _event("TIMER"))
    return state


def test_a_job_reports_progress_and_finishes_on_the_main_thread():
    gate = threading.Event()

    def work(progress):
        for step in range(1, 5):
            gate.wait()
            assert progress(step / 4)
        return "baked"

    operator, context = FakeOperator(), _context()
    finished_on = []
    finish = lambda context, result: finished_on.append((threading.current_thread(), result))  # noqa: E731
    assert operator.start_job(context, work, finish, "Baking") == {"RUNNING_MODAL"}
    assert operator.modal(context, _event("MOUSEMOVE")) == {"PASS_THROUGH"}
    assert operator.modal(context, _event("TIMER")) == {"RUNNING_MODAL"}
    gate.set()
    assert _drive(operator, context, [_event("TIMER")]) == {"FINISHED"}
    assert finished_on == [(threading.main_thread(), "baked")]
    names = context.window_manager.names()
    assert names[:3] == ["event_timer_add", "progress_begin", "modal_handler_add"]
    assert names[-2:] == ["event_timer_remove", "progress_end"]
    updates = [args[0] for name, args in context.window_manager.calls if name == "progress_update"]
    assert updates == sorted(updates) and updates[-1] == 1000
    status = [args[0] for _, args in context.workspace.calls]
    assert status[0].startswith("Baking: 0%") and "Esc" in status[0]
    assert status[-1] is None  # the status bar is given back
    assert operator.reports == []


def test_escape_cancels_a_real_bake_between_chunks():
    positions = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    triangles = np.array([[0, 1, 2], [0, 2, 3]])
    uvs = positions[triangles][:, :, :2]
    started = threading.Event()

    def work(progress):
        def tracked(done, total):
            started.set()
            return progress(done / total)
        return bake.bake_texture(positions, triangles, uvs, "FBM", {"octaves": 8}, (1024, 1024),
                                 supersample=4, progress=tracked, threads=1)

    operator, context = FakeOperator(), _context()
    operator.start_job(context, work, lambda context, result: setattr(operator, "finished", result), "Baking")
    assert started.wait(30)
    state = _drive(operator, context, [_event("ESC", "PRESS")])
    assert state == {"CANCELLED"}
    assert operator.finished is None
    assert operator.reports == [("WARNING", "The bake was cancelled")]
    assert "event_timer_remove" in context.window_manager.names()


def test_errors_from_the_work_or_the_finish_become_reports_not_tracebacks():
    from addon.core.errors import OptionError

    def failing(progress):
        raise OptionError("Choose a smaller resolution")

    operator, context = FakeOperator(), _context()
    operator.start_job(context, failing, None, "Baking")
    assert _drive(operator, context, [_event("TIMER")]) == {"CANCELLED"}
    assert operator.reports == [("ERROR", "Choose a smaller resolution")]

    def defect(progress):
        return np.zeros(3)[7]

    operator = FakeOperator()
    operator.start_job(context, defect, None, "Baking")
    assert _drive(operator, context, [_event("TIMER")]) == {"CANCELLED"}
    kind, message = operator.reports[0]
    assert kind == "ERROR" and "internal error (IndexError" in message and "console" in message

    def bad_finish(context, result):
        raise OptionError("The folder is read-only")

    operator = FakeOperator()
    operator.start_job(context, lambda progress: 1, bad_finish, "Baking")
    assert _drive(operator, context, [_event("TIMER")]) == {"CANCELLED"}
    assert operator.reports == [("ERROR", "The folder is read-only")]


def test_a_job_can_be_waited_for_without_a_window():
    job = Job(lambda progress: progress(0.5) and 42).start()
    assert job.wait(10) and job.result == 42 and job.fraction == 0.5 and not job.running
