# SPDX-License-Identifier: GPL-3.0-or-later
"""Running a job's assets, each in a Blender process of its own: locally on a pool of ``workers``, or on
an existing Dask distributed cluster (:func:`run_dask`). One asset's corrupt file, exception, crash or
hang fails that asset alone, as its record says; nothing of a failed asset is kept.

:func:`run_asset` is the task both run (importable on Dask workers): a task dict in, a record dict out.
"""

import atexit
import hashlib
import json
import os
import signal
import sys
import tempfile
import threading
import time
import tomllib
from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor, wait
from pathlib import Path

from ..core.errors import TexturyError
from ..core.io import child, files

ROOT = Path(__file__).resolve().parents[2]
_LOCK = threading.Lock()
# How many lines of an asset's own printing its record keeps.
LOG_CHARACTERS = 2000


def textury_version() -> str:
    try:
        return tomllib.loads((ROOT / "blender_manifest.toml").read_text())["version"]
    except (OSError, KeyError, tomllib.TOMLDecodeError):
        return "unknown"


def file_hash(path) -> str:
    """SHA-256 of a file's bytes ('' when it cannot be read)."""
    digest = hashlib.sha256()
    try:
        with open(path, "rb") as handle:
            for block in iter(lambda: handle.read(1 << 20), b""):
                digest.update(block)
    except OSError:
        return ""
    return digest.hexdigest()


_RUN = {}


def run_folder() -> Path:
    """This process's private folder for running assets (made once, mode 0700): the assets' job folders
    (:func:`run_asset`) and ``bytecode``, where the assets' Blender processes keep the bytecode of
    Textury's modules, so that each worker compiles them once instead of every asset's Blender again when
    the source tree gets no ``__pycache__`` (read-only, or ``PYTHONDONTWRITEBYTECODE`` set); see
    :func:`addon.blender.asset_process.cached_bytecode`. A supervisor (:class:`child.Supervised`, with a
    worker that has nothing to do) holds it: it is removed when this process exits or dies, however it
    dies, with an asset's job folder made an instant before its own supervisor started."""
    with _LOCK:
        if "folder" not in _RUN:
            folder = Path(tempfile.mkdtemp(prefix="textury-run-"))
            (folder / "bytecode").mkdir()
            holder = child.Supervised([sys.executable, "-c", ""], folder)
            atexit.register(holder.close)
            _RUN["folder"] = folder
    return _RUN["folder"]


def bytecode_folder() -> str:
    """Where the assets' Blender processes keep Textury's bytecode (see :func:`run_folder`)."""
    return str(run_folder() / "bytecode")


def make_task(asset, out: Path, settings, threads=None, timeout=None, memory_limit=None) -> dict:
    """The plain data one asset's run needs (what a Dask worker is sent); ``memory_limit``: the bytes its
    bakes may use (None: a share of what is free when it bakes)."""
    return {"input": str(Path(asset.path).resolve()), "shown": str(asset.path), "id": asset.id,
            "out": str(Path(out).resolve()), "folder": str((Path(out) / asset.id).resolve()),
            "settings": settings.as_dict(), "settings_hash": settings.digest(), "threads": threads,
            "timeout": timeout, "memory_limit": memory_limit, "python": sys.executable}


def previous_record(task: dict) -> dict | None:
    """The asset's record from an earlier run when it still stands: ok, for the same input bytes and
    settings, every output in place (then the asset is skipped); else None. The input's hash is kept in
    ``task['input_hash']``, so that running the asset does not read the file again to hash it."""
    try:
        record = json.loads((Path(task["folder"]) / "record.json").read_text())
    except (OSError, ValueError):
        return None
    out = Path(task["out"])
    task["input_hash"] = file_hash(task["input"])
    if not (isinstance(record, dict) and record.get("status") == "ok"
            and record.get("input_hash") == task["input_hash"]
            and record.get("settings_hash") == task["settings_hash"] and record.get("outputs")
            and all((out / output).is_file() for output in record["outputs"])):
        return None
    return record


def run_asset(task: dict, on_event=None, stop: threading.Event | None = None) -> dict:
    """Run one asset in its own Blender process under a supervisor (:class:`child.Supervised`): the
    process is killed after ``task['timeout']`` seconds, when ``stop`` is set, or when this process dies.
    ``on_event(kind, **fields)`` hears 'stage' as the asset goes (on a Dask worker it goes to the
    cluster's event log when not given). ``returns`` the asset's record (see the README); an ok asset's
    record is also written to its folder as record.json."""
    on_event = on_event or _dask_events()
    began = time.monotonic()
    record = {"input": task["shown"], "id": task["id"], "status": "failed", "error": None, "outputs": [],
              "seconds": 0.0}
    asset_folder = Path(task["folder"])
    input_hash = task.get("input_hash") or file_hash(task["input"])
    job_folder = Path(tempfile.mkdtemp(prefix="textury-asset-", dir=run_folder()))
    (job_folder / "tmp").mkdir()
    (job_folder / "task.json").write_text(json.dumps(task), encoding="utf-8")
    # Blender's own temporary files and caches (the thumbnail it files for every .blend it saves, here
    # for a temporary name) go with the folder: nothing lands outside the output folder.
    env = dict(os.environ, TMPDIR=str(job_folder / "tmp"), XDG_CACHE_HOME=str(job_folder / "cache"),
               PYTHONPATH=os.pathsep.join([str(ROOT), *filter(None, [os.environ.get("PYTHONPATH")])]))
    env["TEXTURY_BYTECODE"] = bytecode_folder()
    if task.get("threads"):
        env["OMP_NUM_THREADS"] = str(task["threads"])
    messages = child.Messages(job_folder)
    said = {}

    def listen(elapsed=0.0):
        for message in messages.new():
            kind = message["type"]
            said[kind] = message
            if kind == "READY":
                said["ready_at"] = time.monotonic()
            elif kind == "STAGE" and on_event is not None:
                on_event("stage", id=task["id"], stage=message["stage"])
        return not (stop is not None and stop.is_set())

    command = [task.get("python") or sys.executable, "-m", "addon.blender.asset_process", str(job_folder)]
    log = ""
    try:
        with child.Supervised(command, job_folder, env=env) as job:
            try:
                status = job.wait(task.get("timeout"), listen)
                listen()
                record["error"] = _failure(status, said, job)
            except TimeoutError:
                record["error"] = (f"it took longer than the timeout of {task['timeout']:g} s; its Blender process "
                                   "was stopped")
            except InterruptedError:
                record["error"] = "the job was interrupted"
                record["status"] = "interrupted"
            log = (job.stdout() + job.stderr())[-LOG_CHARACTERS:]
    finally:
        if asset_folder.is_dir():  # what a killed or crashed Blender left in its private folder
            files.discard_abandoned_staging(asset_folder)
    if log.strip():
        record["log"] = log
    record["seconds"] = round(time.monotonic() - began, 3)
    record["input_hash"] = input_hash
    record["settings_hash"] = task["settings_hash"]
    if record["error"] is None:
        record = _finish(record, task, said, began)
    if record["status"] == "failed" and asset_folder.is_dir() and not any(asset_folder.iterdir()):
        asset_folder.rmdir()  # a failed asset leaves no empty folder either
    return record


def _failure(status: int, said: dict, job) -> str | None:
    """What went wrong, for people, or None when the asset was done."""
    if "DONE" in said:
        return None
    if "ERROR" in said:
        message = said["ERROR"]["message"]
        if said["ERROR"].get("internal"):
            message += "; the details are in the record's log"
        return message
    if status < 0:
        try:
            name = signal.Signals(-status).name
        except ValueError:
            name = f"signal {-status}"
        return f"Blender crashed ({name}) while working on it" + (
            f" (in its stage '{said['STAGE']['stage']}')" if "STAGE" in said else "")
    lines = [line for line in job.stderr().splitlines() if line.strip()]
    return f"its Blender process ended with status {status}" + (f": {lines[-1][:300]}" if lines else "")


def _finish(record: dict, task: dict, said: dict, began: float) -> dict:
    """An ok asset's record completed (outputs relative to OUT, hashes, versions, timings) and written to
    its folder as record.json (which is listed among its outputs)."""
    result = said["DONE"]["result"]
    out = Path(task["out"])
    outputs = [Path(path) for path in result["outputs"]]
    ready = said.get("ready_at")
    timings = {"start": round((ready - began) if ready else said["READY"]["seconds"], 4), **result["timings"]}
    record.update(status="ok", message=result["message"],
                  outputs=[path.resolve().relative_to(out).as_posix() for path in outputs])
    folder = Path(task["folder"])
    path = folder / "record.json"
    record["outputs"].append(path.relative_to(out).as_posix())
    details = {**record, "settings": task["settings"], "objects": result["objects"], "timings": timings,
               "output_hashes": {path.name: file_hash(path) for path in outputs},
               "blender": said.get("READY", {}).get("blender"), "textury": textury_version()}
    with files.atomic_write(path) as temporary:
        Path(temporary).write_text(json.dumps(details, indent=2, ensure_ascii=False) + "\n", encoding="utf-8")
    record.update(objects=result["objects"], timings=timings)
    return record


def _dask_events():
    """On a Dask worker: stages go to the cluster's event log (topic 'textury'); elsewhere None."""
    try:
        from distributed import get_worker  # noqa: PLC0415

        worker = get_worker()
    except (ImportError, ValueError):
        return None

    def tell(kind, **fields):
        try:
            worker.log_event("textury", {"event": kind, **fields})
        except Exception:  # noqa: BLE001  (progress must never fail an asset)
            pass

    return tell


def run_local(tasks, workers: int, on_start, on_event, on_record, stop: threading.Event,
              cores: int | None = None) -> None:
    """Run ``tasks`` on ``workers`` threads, each driving one asset's Blender process at a time;
    ``on_start(task)``, ``on_event(kind, **fields)`` and ``on_record(record)`` hear what happens (from the
    calling thread, except ``on_event``). Once ``stop`` is set (Ctrl-C) no asset starts, the running ones'
    processes are ended (an asset that finished meanwhile is still recorded) and this returns. With
    ``cores``, the last asset to start may use all of them: the others end while it runs, and their cores
    would be idle."""
    pending = list(tasks)
    running = {}
    with ThreadPoolExecutor(max_workers=max(1, workers)) as pool:
        while running or (pending and not stop.is_set()):
            while pending and len(running) < max(1, workers) and not stop.is_set():
                task = pending.pop(0)
                if cores and not pending and task.get("threads"):
                    task = {**task, "threads": cores}
                on_start(task)
                running[pool.submit(run_asset, task, on_event, stop)] = task
            done, _ = wait(list(running), timeout=0.2, return_when=FIRST_COMPLETED)
            for future in done:
                running.pop(future)
                record = future.result()
                if record["status"] != "interrupted":
                    on_record(record)


def run_dask(tasks, address: str, on_start, on_event, on_record, stop: threading.Event) -> None:
    """Run ``tasks`` on the Dask distributed cluster at ``address`` (``tcp://host:port``): each task runs
    :func:`run_asset` on a worker, in a Blender process there. A worker lost mid-task loses nothing: the
    scheduler runs the task again elsewhere, up to ``distributed.scheduler.allowed-failures`` times
    (3 by default); a task that has killed that many workers fails with that said. Once ``stop`` is set
    the tasks not finished are cancelled (those running end on their workers) and this returns."""
    try:
        from distributed import Client  # noqa: PLC0415
        from distributed import wait as wait_for  # noqa: PLC0415
    except ImportError:
        raise TexturyError("--scheduler needs Dask distributed: install dask[distributed]") from None
    try:
        client = Client(address, timeout=15)
    except (OSError, TimeoutError) as error:
        raise TexturyError(f"Could not reach the Dask scheduler at {address}: {error}") from None
    try:
        def heard(event):  # (time, message) from a worker's run_asset: its stages as they begin
            message = dict(event[1]) if isinstance(event[1], dict) else {}
            kind = message.pop("event", None)
            if kind is not None:
                on_event(kind, **message)

        client.subscribe_topic("textury", heard)
        run = f"{time.time_ns():x}"
        futures = {}
        for task in tasks:
            on_start(task)
            future = client.submit(run_asset, task, key=f"textury-{run}-{task['id']}", pure=False)
            futures[future] = task
        remaining = set(futures)
        while remaining:
            if stop.is_set():
                client.cancel(list(remaining))
                return
            try:
                done, _ = wait_for(list(remaining), timeout=0.5, return_when="FIRST_COMPLETED")
            except TimeoutError:
                continue
            for future in done:
                remaining.discard(future)
                on_record(_dask_record(future, futures[future]))
    finally:
        client.close()


def _dask_record(future, task: dict) -> dict:
    """A finished Dask task's record (a task that failed on the cluster's side becomes a failed asset)."""
    from distributed.scheduler import KilledWorker  # noqa: PLC0415

    failed = {"input": task["shown"], "id": task["id"], "status": "failed", "outputs": [], "seconds": 0.0}
    try:
        return future.result()
    except KilledWorker:
        return {**failed, "error": "its Dask worker died each time it ran it (it was given up after the "
                                   "scheduler's allowed failures)"}
    except Exception as error:  # noqa: BLE001  (this asset fails alone, whatever the cluster says)
        return {**failed, "error": f"its Dask task failed: {type(error).__name__}: {error}"}
