# SPDX-License-Identifier: GPL-3.0-or-later
"""Headless batch jobs over mesh files: ``python scripts/batch.py INPUT... --out OUT [--job JOB.toml] [flags]``.

INPUT is any mix of OBJ, glTF / GLB, FBX, PLY, STL and .blend files and folders (searched recursively; a
.blend is opened with nothing of it allowed to run). Each asset runs in a Blender process of its own, on
``--workers`` local processes or a Dask cluster (``--scheduler``), and gets a folder ``OUT/<asset id>/``: the
mesh with its new UV map, a .glb with the baked maps embedded, a .blend with the materials wired, the images,
a preview and record.json. ``OUT/report.json`` and ``OUT/report.html`` report the job. One bad file fails
alone; the exit status is 0 when every asset is ok or skipped, 1 when any failed, 2 for a usage or
job-file error (found before any asset starts).
"""

import argparse
import json
import os
import signal
import sys
import threading
import time
from pathlib import Path

from addon.batch import assets as assets_module
from addon.batch import jobfile, report, runner
from addon.batch import settings as settings_module
from addon.core.errors import TexturyError
from addon.core.io import files
from addon.core.texture import procedural


class Log:
    """What the run says as it goes: lines for people and a progress bar ('text'), only failures and the
    summary ('quiet'), or one JSON object a line and nothing else ('json': job start, each asset's start,
    stages and end, job end). Blender never prints here: each asset's printing is kept in its record."""

    def __init__(self, mode: str = "text"):
        self.mode = mode
        self.lock = threading.Lock()
        self.bar = None
        self.stream = sys.stdout

    def start_bar(self, total: int) -> None:
        if self.mode == "text":
            from tqdm import tqdm  # noqa: PLC0415

            # tqdm draws on a terminal only (disable=None): logs and pipes get the lines alone.
            self.bar = tqdm(total=total, unit="asset", file=sys.stderr, disable=None, dynamic_ncols=True)

    def emit(self, **event) -> None:
        if self.mode == "json":
            with self.lock:
                print(json.dumps(event, ensure_ascii=False), file=self.stream, flush=True)

    def text(self, line: str, always: bool = False) -> None:
        if self.mode == "text" or (always and self.mode == "quiet"):
            with self.lock:
                if self.bar is not None:
                    self.bar.write(line, file=self.stream)
                else:
                    print(line, file=self.stream, flush=True)

    def progress(self, done: int, failed: int, running: int) -> None:
        if self.bar is not None:
            with self.lock:
                self.bar.n = done
                self.bar.set_postfix(ok=done - failed, failed=failed, running=running, refresh=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None


def parser_for() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("inputs", nargs="+", help="mesh files or folders (searched recursively)")
    parser.add_argument("--out", type=Path, required=True, help="output folder")
    parser.add_argument("--job", type=Path, help="a job file (TOML; samples/job.toml shows every key)")
    parser.add_argument("--bake", type=str.upper, choices=sorted(procedural.TEXTURES),
                        help="bake this solid texture (instead of the job file's textures)")
    parser.add_argument("--texture-scale", type=float,
                        help="the baked textures' Scale: features per unit, or along the object with scale mode FIT")
    parser.add_argument("--channels", type=lambda text: [part.strip() for part in text.split(",") if part.strip()],
                        help="the maps each texture bakes, comma-separated, from "
                             + ", ".join(settings_module.CHANNELS) + " (default: COLOR,SPECULAR)")
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1,
                        help="assets worked on at once, each in its own Blender process (default: the cores)")
    parser.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                        help="run the assets on this Dask distributed cluster instead of local processes")
    parser.add_argument("--memory", type=float, metavar="GIB",
                        help="the memory the job's bakes may take together (default: 90 %% of what is free as the "
                             "job starts); each of the workers' assets gets its share, a bake that needs more is "
                             "refused")
    parser.add_argument("--timeout", type=float, metavar="SECONDS",
                        help="stop an asset's Blender after this long; the asset fails saying so")
    parser.add_argument("--only", metavar="GLOB", help="only the inputs whose file name (or path below its "
                                                       "folder, with '/') matches GLOB")
    parser.add_argument("--json", action="store_true",
                        help="one JSON object a line on stdout (job start, each asset's start, stages and end, job "
                             "end), nothing else")
    parser.add_argument("--quiet", action="store_true", help="say only what failed and the summary")
    parser.add_argument("--resume", action="store_true",
                        help="skip the assets whose record.json says ok, for the same input bytes and settings, "
                             "with their outputs in place")
    settings_module.add_arguments(parser)
    return parser


def flag_textures(args):
    """How ``--bake``, ``--texture-scale`` and ``--channels`` change the job's textures: None (not at
    all) or a function of them."""
    if args.bake is None and args.texture_scale is None and args.channels is None:
        return None

    def change(textures):
        if args.bake is not None:
            textures = [settings_module.texture_from({"name": args.bake})]
        elif args.texture_scale is not None and not textures:
            raise TexturyError("--texture-scale needs --bake or textures in the job file")
        elif args.channels is not None and not textures:
            raise TexturyError("--channels needs --bake or textures in the job file")
        changed = []
        for texture in textures:
            table = {"name": texture.name, "channels": list(texture.channels), **texture.params}
            if args.texture_scale is not None:
                table["scale"] = args.texture_scale
            if args.channels is not None:
                table["channels"] = args.channels
            try:
                changed.append(settings_module.texture_from(table))
            except TexturyError as error:
                flag = "--channels" if "channels" in str(error) else "--texture-scale"
                raise TexturyError(f"{flag}: {error}") from None
        return changed

    return change


def check_with_blender(all_settings) -> None:
    """The checks only Blender can answer (its attribute names, its OpenVDB), made in this process before
    any asset starts; raises :class:`TexturyError`."""
    if all(s.uv_layer == settings_module.BY_KEY["uv_layer"].default and s.hypertexture is None
           for s in all_settings):
        return  # the default layer name is known to be good: no need to start Blender here
    sys.stdout.flush()
    kept = os.dup(1)
    os.dup2(2, 1)  # Blender prints as it starts: to stderr, so that stdout stays the job's own
    try:
        from addon.blender import mesh_io, volumes  # noqa: PLC0415

        for name in sorted({s.uv_layer for s in all_settings}):
            mesh_io.check_name(name)
        if any(s.hypertexture for s in all_settings) and volumes.available() is not None:
            raise TexturyError(volumes.available())
    finally:
        sys.stdout.flush()
        os.dup2(kept, 1)
        os.close(kept)


def plan(args, parser):
    """Everything checked before any asset starts: ``returns (out, assets, tasks)``; a mistake ends the run
    with status 2 and its message."""
    try:
        job = jobfile.load(args.job) if args.job else jobfile.Job()
        flags = settings_module.given(args)
        changing = flag_textures(args)
        if args.workers < 1:
            raise TexturyError("--workers takes 1 or more")
        if args.timeout is not None and not args.timeout > 0:
            raise TexturyError("--timeout takes a positive number of seconds")
        if args.memory is not None and not 0 < args.memory < 1e6:
            raise TexturyError("--memory takes a positive number of GiB")
        found = assets_module.collect(args.inputs, args.only)
        if not found:
            raise TexturyError("no OBJ, glTF, FBX, PLY, STL or .blend files found in the inputs"
                               + (f" that match --only {args.only!r}" if args.only else ""))
        per_asset = []
        for asset in found:
            try:
                per_asset.append(job.settings_for(asset.relative, flags, changing))
            except TexturyError as error:
                raise TexturyError(f"{asset.relative}: {error}" if job.overrides else str(error)) from None
        check_with_blender(per_asset)
        out = files.ensure_folder(files.output_folder(str(args.out), None))
    except TexturyError as error:
        parser.error(str(error))
    workers = 1 if args.scheduler else min(args.workers, len(found))
    threads = None if args.scheduler else max(1, (os.cpu_count() or 1) // workers)
    memory = memory_share(args.memory, workers, args.scheduler)
    tasks = [runner.make_task(asset, out, chosen, threads, args.timeout, memory)
             for asset, chosen in zip(found, per_asset, strict=True)]
    return out, workers, tasks


def memory_share(gib, workers: int, scheduler) -> int | None:
    """The bytes each asset's bakes may use: ``gib`` (or the usual share of the memory free now) over the
    ``workers`` that run at once; on Dask None (each worker weighs its own machine's memory)."""
    if scheduler:
        return None if gib is None else int(gib * 2**30)
    if gib is None:
        from addon.core.texture import bake  # noqa: PLC0415

        free = bake.available_memory()
        return None if free is None else int(free * bake.MEMORY_SHARE / workers)
    return int(gib * 2**30 / workers)


def work_estimate(task: dict) -> float:
    """A rough size of an asset's work, to start the biggest first (so that no long asset runs alone at
    the end of a parallel job): texels baked, pixels rendered and the file's bytes."""
    chosen = task["settings"]
    frames = 1 if chosen["frames"] is None else chosen["frames"][1] - chosen["frames"][0] + 1
    texels = len(chosen["textures"]) * frames * (chosen["resolution"] * chosen["supersampling"]) ** 2
    pixels = chosen["preview"] ** 2 * 16 + chosen["cubemap"] ** 2 * 6 * 16
    try:
        size = Path(task["input"]).stat().st_size
    except OSError:
        size = 0
    return texels + pixels + 10 * size


def summary_table(records) -> str:
    """The records as a table for people: id, status, seconds, what was done or what went wrong."""
    width = max([len(r["id"]) for r in records] + [5])
    lines = [f"{'asset':<{width}}  {'status':<7}  {'seconds':>7}  result", "-" * (width + 40)]
    for record in records:
        said = record.get("error") or record.get("message") or ""
        lines.append(f"{record['id']:<{width}}  {record['status']:<7}  {record.get('seconds', 0):>7.1f}  {said[:110]}")
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = parser_for()
    args = parser.parse_args(argv)
    log = Log("json" if args.json else "quiet" if args.quiet else "text")
    out, workers, tasks = plan(args, parser)
    for path in (out / "report.json", out / "report.html"):  # what runs killed outright left behind
        files.discard_abandoned_writes(path)
    for folder in {Path(task["folder"]) for task in tasks}:
        if folder.is_dir():
            files.discard_abandoned_staging(folder)
            files.discard_abandoned_writes(folder / "record.json")
    records = []
    order = {task["id"]: index for index, task in enumerate(tasks)}
    state = {"running": 0}
    log.emit(event="job", status="start", assets=len(tasks), out=str(out), workers=workers,
             scheduler=args.scheduler)
    log.start_bar(len(tasks))
    to_run = []
    for task in tasks:
        before = runner.previous_record(task) if args.resume else None
        if before is None:
            to_run.append(task)
            continue
        record = {**{key: before[key] for key in ("input", "id", "outputs", "message", "input_hash", "settings_hash")
                     if key in before}, "status": "skipped", "error": None, "seconds": 0.0}
        records.append(record)
        log.emit(event="asset", **record)
        log.text(f"skip {record['input']}: done before, its input and settings unchanged")
    report.write_json(out, records)

    def on_start(task):
        state["running"] += 1
        log.emit(event="asset", status="start", input=task["shown"], id=task["id"])
        log.progress(len(records), report.counts(records)["failed"], state["running"])

    def on_event(kind, **fields):
        log.emit(event="asset", status=kind, **fields)
        log.text(f"  {fields.get('id')}: {fields.get('stage')}")

    def on_record(record):
        state["running"] = max(0, state["running"] - 1)
        records.append(record)
        records.sort(key=lambda r: order[r["id"]])  # the report lists the assets in the inputs' order
        report.write_json(out, records)
        log.emit(event="asset", **{key: value for key, value in record.items() if key not in ("objects",)})
        if record["status"] == "ok":
            log.text(f"ok   {record['input']}: {record.get('message', '')}")
        else:
            log.text(f"FAIL {record['input']}: {record['error']}", always=True)
        log.progress(len(records), report.counts(records)["failed"], state["running"])

    if workers > 1 or args.scheduler:
        to_run.sort(key=work_estimate, reverse=True)
    began = time.monotonic()
    stop = threading.Event()

    caught = []

    def interrupted(signum, frame):  # Ctrl-C or SIGTERM: no asset starts, those running stop
        caught.append(signum)
        stop.set()
        signal.signal(signal.SIGINT, signal.default_int_handler)  # a second Ctrl-C stops at once

    before = {number: signal.signal(number, interrupted) for number in (signal.SIGINT, signal.SIGTERM)}
    try:
        if args.scheduler:
            runner.run_dask(to_run, args.scheduler, on_start, on_event, on_record, stop)
        else:
            runner.run_local(to_run, workers, on_start, on_event, on_record, stop, cores=os.cpu_count())
    except TexturyError as error:
        log.close()
        print(f"error: {error}", file=sys.stderr)
        return 2
    finally:
        for number, handler in before.items():
            signal.signal(number, handler)
    if stop.is_set():
        log.close()
        report.write_json(out, records)
        report.write_html(out, records)
        counted = report.counts(records)
        log.emit(event="job", status="interrupted", **counted)
        said = "Ctrl-C" if caught[0] == signal.SIGINT else signal.Signals(caught[0]).name
        log.text(f"\ninterrupted: {counted['ok']} of {len(tasks)} files mapped into {out} before {said}; "
                 "nothing of the assets at hand was kept", always=True)
        return 128 + caught[0]
    log.close()
    path = report.write_json(out, records)
    page = report.write_html(out, records)
    counted = report.counts(records)
    log.emit(event="job", status="end", **counted, report=str(path), html=str(page),
             seconds=round(time.monotonic() - began, 3))
    log.text("\n" + summary_table(records))  # for people only: text mode
    done = counted["ok"] + counted["skipped"]
    log.text(f"{done} of {len(tasks)} files mapped into {out}"
             + (f" ({counted['skipped']} done before and skipped)" if counted["skipped"] else "")
             + f" (report: {page})", always=True)
    return 1 if counted["failed"] else 0


if __name__ == "__main__":
    sys.exit(main())
