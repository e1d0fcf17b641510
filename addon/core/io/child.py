# SPDX-License-Identifier: GPL-3.0-or-later
"""Work in a child process that never outlives its parent and takes its folder with it.

A native library that holds Python's lock, hangs or crashes (xatlas) runs in a *worker* process started
by a small *supervisor* (this file, run as a script with the standard library alone). The supervisor
watches a pipe from the parent: when the parent closes it, after reading the results, or dies in any
way (a crash, Ctrl-C, SIGKILL: the system closes the pipe then), the supervisor kills the worker if it is
still running, deletes the job's folder and exits. On Linux the worker also dies with the supervisor
(parent-death signal). The parent uses :class:`Supervised`::

    with Supervised([sys.executable, "-c", code, folder], folder) as job:
        status = job.wait(timeout, progress)    # the worker's exit status
        ...read the results from folder...
    # the folder is gone, and so are both processes

Files in the job folder: ``worker.pid``, ``stdout.txt`` and ``stderr.txt`` (what the worker printed),
``status`` (its exit status once it has ended), and ``messages.jsonl``: the worker's typed messages
(:func:`say` there, :class:`Messages` here), one JSON object a line, each with its ``type``.
"""

import json
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

__all__ = ["Supervised", "say", "Messages"]

POLL_SECONDS = 0.02
# How long the parent waits for the supervisor to tidy up before it kills the whole process group.
TIDY_SECONDS = 5.0


class Supervised:
    """A worker ``command`` (a list, as for :class:`subprocess.Popen`) run under the supervisor for the job
    folder ``folder`` (which must exist and belongs to the job from now on); ``env`` its environment."""

    def __init__(self, command, folder, env=None):
        self.folder = Path(folder)
        options = {"start_new_session": True} if os.name == "posix" else {
            "creationflags": subprocess.CREATE_NEW_PROCESS_GROUP}
        self.process = subprocess.Popen([sys.executable, str(Path(__file__).resolve()), str(self.folder), "--",
                                         *command], stdin=subprocess.PIPE, stdout=subprocess.DEVNULL,
                                        stderr=subprocess.DEVNULL, env=env, **options)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def status(self) -> int | None:
        """The worker's exit status once it has ended (negative: killed by that signal), else None."""
        path = self.folder / "status"
        if not path.is_file():
            return None if self.process.poll() is None else -9
        try:
            return int(path.read_text() or "-9")
        except ValueError:
            return None

    def wait(self, timeout=None, progress=None) -> int:
        """Wait for the worker: ``returns`` its exit status. ``timeout`` seconds end it with
        :class:`TimeoutError`; ``progress(elapsed seconds)`` is called on every poll and may return False
        to stop it (:class:`InterruptedError`)."""
        start = time.monotonic()
        while (status := self.status()) is None:
            elapsed = time.monotonic() - start
            if timeout is not None and elapsed > timeout:
                self.close()
                raise TimeoutError(f"it took longer than {timeout:.0f} s")
            if progress is not None and progress(elapsed) is False:
                self.close()
                raise InterruptedError("it was cancelled")
            time.sleep(POLL_SECONDS)
        return status

    def stderr(self) -> str:
        path = self.folder / "stderr.txt"
        return path.read_text(errors="replace") if path.is_file() else ""

    def stdout(self) -> str:
        path = self.folder / "stdout.txt"
        return path.read_text(errors="replace") if path.is_file() else ""

    def close(self) -> None:
        """Tell the supervisor to end the worker and remove the folder, and wait for it to have done so."""
        if self.process.stdin is not None and not self.process.stdin.closed:
            try:
                self.process.stdin.close()
            except OSError:
                pass
        try:
            self.process.wait(TIDY_SECONDS)
        except subprocess.TimeoutExpired:  # a supervisor that does not answer: end the whole group
            _kill_group(self.process.pid)
            self.process.wait()
        shutil.rmtree(self.folder, ignore_errors=True)


MESSAGES = "messages.jsonl"


def say(folder, kind: str, **fields) -> None:
    """In the worker: one typed message (``kind``: 'READY', 'STAGE', 'DONE', 'ERROR') to the parent."""
    with open(Path(folder) / MESSAGES, "a", encoding="utf-8") as stream:
        stream.write(json.dumps({"type": kind, **fields}, default=str) + "\n")


class Messages:
    """In the parent: the worker's messages as they come (:meth:`new`, each a dict with its ``type``)."""

    def __init__(self, folder):
        self.path = Path(folder) / MESSAGES
        self.offset = 0

    def new(self) -> list:
        try:
            with open(self.path, "rb") as stream:
                stream.seek(self.offset)
                data = stream.read()
        except OSError:
            return []
        complete = data[:data.rfind(b"\n") + 1]  # a line still being written waits for the next call
        self.offset += len(complete)
        found = []
        for line in complete.decode("utf-8", errors="replace").splitlines():
            try:
                message = json.loads(line)
            except ValueError:
                continue
            if isinstance(message, dict) and "type" in message:
                found.append(message)
        return found


def _kill_group(pid: int) -> None:
    try:
        if os.name == "posix":
            os.killpg(pid, signal.SIGKILL)
        else:
            subprocess.run(["taskkill", "/F", "/T", "/PID", str(pid)], capture_output=True, check=False)
    except OSError:
        pass


def _die_with_parent() -> None:
    """In the worker, before it runs (Linux): be killed when the supervisor dies, however it dies."""
    try:
        import ctypes  # noqa: PLC0415

        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


def _supervise(folder: Path, command: list) -> None:
    with open(folder / "stderr.txt", "wb") as errors, open(folder / "stdout.txt", "wb") as output:
        worker = subprocess.Popen(command, stdin=subprocess.DEVNULL, stdout=output, stderr=errors,
                                  preexec_fn=_die_with_parent if sys.platform.startswith("linux") else None)
    (folder / "worker.pid").write_text(str(worker.pid))
    parent_gone = threading.Event()

    def watch():  # the pipe from the parent ends when the parent closes it or dies
        try:
            while sys.stdin.buffer.read(4096):
                pass
        finally:
            parent_gone.set()

    threading.Thread(target=watch, daemon=True).start()
    while worker.poll() is None:
        if parent_gone.wait(POLL_SECONDS):
            worker.kill()
            worker.wait()
            break
    partial = folder / "status.partial"
    partial.write_text(str(worker.returncode))
    os.replace(partial, folder / "status")
    parent_gone.wait()  # the parent reads the results, then closes the pipe (or is gone already)
    for _ in range(100):  # again while a job's worker inside it, ending too, still writes (at most 5 s)
        shutil.rmtree(folder, ignore_errors=True)
        if not folder.exists():
            break
        time.sleep(0.05)


if __name__ == "__main__":
    _supervise(Path(sys.argv[1]), sys.argv[sys.argv.index("--") + 1:])
