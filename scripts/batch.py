# SPDX-License-Identifier: GPL-3.0-or-later
"""Headless batch mapping of mesh files: ``python scripts/batch.py INPUT... --out DIR [options]``.

INPUT is any mix of OBJ, glTF / GLB, FBX, PLY, STL and .blend files and folders (a folder means every such file
in it; a .blend is opened with nothing of it allowed to run).
Each file is imported, mapped into the UV map ``--uv-layer`` with the same code as the operator, written
to DIR/<name>.obj (texture coordinates = the new UV map) and, with ``--grid``, previewed in a small Cycles
render DIR/<name>.png. One bad file is reported and skipped; the exit status is 1 if any file failed.
"""

import argparse
import fnmatch
import hashlib
import json
import os
import sys
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path

from addon.core import bake, bump, files, mapping, procedural
from addon.core.errors import TexturyError

MESH_SUFFIXES = (".obj", ".glb", ".gltf", ".fbx", ".ply", ".stl", ".blend")
DEFAULT_CHANNELS = ("COLOR", "SPECULAR")


def collect_inputs(inputs) -> list[Path]:
    """The mesh files named by ``inputs`` (files, or folders searched one level deep), sorted by name."""
    found = []
    for item in map(Path, inputs):
        if item.is_dir():
            found += sorted(p for p in item.iterdir() if p.suffix.lower() in MESH_SUFFIXES)
        else:
            found.append(item)
    return found


def hypertexture_names():
    from addon.core import hypertexture  # noqa: PLC0415

    return hypertexture.HYPERTEXTURES


CHANNEL_NAMES = ("COLOR", "SPECULAR", "ALPHA", "HEIGHT", "NORMAL")


def _channels(text: str) -> tuple:
    """``--channels``: comma-separated channel names, in the order the bake writes them."""
    chosen = {item.strip().upper() for item in text.split(",") if item.strip()}
    unknown = sorted(chosen - set(CHANNEL_NAMES))
    if unknown or not chosen:
        raise argparse.ArgumentTypeError(f"choose channels from {', '.join(CHANNEL_NAMES)}, not {text!r}")
    return tuple(name for name in CHANNEL_NAMES if name in chosen)


def output_names(sources) -> dict:
    """A safe name (:func:`files.safe_name`) for each input's outputs, unique in the run: its stem, else
    (two inputs of one stem) the stem and its format (``crate_fbx``), else also its folder's name, else a
    number."""
    names = {}
    taken = set()
    for source in sources:
        stem = files.safe_name(source.stem)
        options = [stem] if sum(files.safe_name(s.stem).lower() == stem.lower() for s in sources) == 1 else []
        options += [f"{stem}_{source.suffix.lstrip('.').lower()}",
                    f"{files.safe_name(source.parent.name)}_{stem}_{source.suffix.lstrip('.').lower()}"]
        name = next((option for option in options if option.lower() not in taken), None)
        counter = 2
        while name is None or name.lower() in taken:
            name = f"{options[-1]}_{counter}"
            counter += 1
        taken.add(name.lower())
        names[source] = name
    return names


def add_mapping_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--mapping", default="CYLINDRICAL", type=str.upper,
                        choices=(*mapping.MAPPINGS, "AUTO", *mapping.OLD_NAMES),
                        help="AUTO tries every mapping that fits and keeps the best clean one (XATLAS is the "
                             "old name of ATLAS)")
    parser.add_argument("--atlas-preset", default="FAST", choices=mapping.ATLAS_PRESETS,
                        help="the Atlas mapping's preset: FAST (projection charts), BALANCED or QUALITY (xatlas)")
    parser.add_argument("--ignore-seams", action="store_true", help="unfold and xatlas may cross marked seams")
    parser.add_argument("--axis", default="Z", choices=mapping.AXES)
    parser.add_argument("--origin", default="BOUNDS", choices=mapping.ORIGINS)
    parser.add_argument("--tiles", type=float, nargs=2, default=(1.0, 1.0), metavar=("U", "V"))
    parser.add_argument("--window", type=float, nargs=4, default=(0.0, 0.0, 1.0, 1.0),
                        metavar=("UMIN", "VMIN", "UMAX", "VMAX"))
    parser.add_argument("--mirror-u", action="store_true", help="u = alpha / 2 pi, readable from outside")
    parser.add_argument("--no-seam-repair", action="store_true")
    parser.add_argument("--no-pole-repair", action="store_true")
    parser.add_argument("--no-caps", action="store_true", help="map cylinder caps with the side's formula")
    parser.add_argument("--cube-full", action="store_true", help="every cube side on the whole UV square")


def options_from(args, mapping_name=None) -> mapping.MappingOptions:
    chosen = mapping_name or args.mapping
    if chosen in mapping.OLD_NAMES:
        print(f"note: --mapping {chosen} is now called {mapping.OLD_NAMES[chosen]}")
        chosen = mapping.OLD_NAMES[chosen]
    options = mapping.MappingOptions(
        mapping="PLANAR" if chosen == "AUTO" else chosen, auto=chosen == "AUTO", axis=args.axis,
        origin=args.origin,
        uv_min=tuple(args.window[:2]), uv_max=tuple(args.window[2:]), tiles=tuple(args.tiles),
        mirror_u=args.mirror_u, fix_seams=not args.no_seam_repair, fix_poles=not args.no_pole_repair,
        caps=not args.no_caps, cube_atlas=not args.cube_full, unwrap_preset=args.atlas_preset,
        respect_seams=not args.ignore_seams,
    )
    options.check()
    return options


class Log:
    """What the run says as it goes: lines for people (``mode`` 'text'), nothing but failures and the
    summary ('quiet'), or one JSON object a line ('json': job start, each asset's start and end, job end;
    nothing else reaches stdout). In 'quiet' and 'json' each asset's own printing (Blender's importers and
    renderer print) is captured, and kept in the asset's record ('log', its last lines)."""

    def __init__(self, mode: str = "text"):
        self.mode = mode
        self.stream = sys.stdout
        if mode != "text":
            # Our lines go to the real stdout; everything else printed to it (Blender's start-up, importers,
            # renderer) goes to each asset's capture, or nowhere between assets.
            sys.stdout.flush()
            self.stream = os.fdopen(os.dup(1), "w", buffering=1, encoding="utf-8")
            self._nowhere = os.open(os.devnull, os.O_WRONLY)
            os.dup2(self._nowhere, 1)

    def emit(self, **event) -> None:
        if self.mode == "json":
            print(json.dumps(event, ensure_ascii=False), file=self.stream, flush=True)

    def text(self, line: str, always: bool = False) -> None:
        if self.mode == "text" or (always and self.mode == "quiet"):
            print(line, file=self.stream, flush=True)

    @contextmanager
    def asset(self):
        """Around one asset: its printing captured (quiet, json) into ``holder['log']``."""
        holder = {"log": ""}
        if self.mode == "text":
            yield holder
            return
        sys.stdout.flush()
        with tempfile.TemporaryFile() as capture:
            os.dup2(capture.fileno(), 1)
            try:
                yield holder
            finally:
                sys.stdout.flush()
                _flush_c_stdio()
                os.dup2(self._nowhere, 1)
                capture.seek(0)
                holder["log"] = capture.read().decode(errors="replace")[-2000:]


def _flush_c_stdio() -> None:
    """Blender prints through C's stdio, which keeps its own buffer: flush it while stdout is captured."""
    try:
        import ctypes  # noqa: PLC0415

        ctypes.CDLL(None).fflush(None)
    except (OSError, AttributeError):
        pass


def record_of(result, name: str, out: Path, seconds: float, log: str = "") -> dict:
    """An asset's record, as in ``report.json`` and the JSON end event."""
    outputs = []
    for path in result.outputs:
        try:
            outputs.append(Path(path).resolve().relative_to(out.resolve()).as_posix())
        except ValueError:
            outputs.append(str(path))
    entry = {"input": str(result.source), "id": name, "status": "ok" if result.ok else "failed",
             "error": None if result.ok else result.message, "outputs": outputs, "seconds": round(seconds, 3)}
    if log:
        entry["log"] = log
    return entry


def _file_hash(path) -> str:
    digest = hashlib.sha256()
    try:
        with open(path, "rb") as handle:
            for block in iter(lambda: handle.read(1 << 20), b""):
                digest.update(block)
    except OSError:
        return ""
    return digest.hexdigest()


def _still_good(record: dict, digest: str, settings_hash: str, out: Path) -> bool:
    """Whether an earlier record stands: ok, for these input bytes and settings, its outputs all there."""
    return (record.get("status") in ("ok", "skipped") and digest and record.get("input_hash") == digest
            and record.get("settings_hash") == settings_hash and record.get("outputs")
            and all((out / output).is_file() for output in record["outputs"]))


def settings_hash_of(args) -> str:
    """A hash of everything that decides an asset's outputs (every option but the inputs, the output folder
    and how the run reports)."""
    kept = {key: value for key, value in sorted(vars(args).items())
            if key not in ("inputs", "out", "resume", "json", "quiet", "only")}
    return hashlib.sha256(json.dumps(kept, default=str, sort_keys=True).encode()).hexdigest()[:16]


def previous_records(out: Path) -> dict:
    """The records of an earlier run's ``OUT/report.json`` by id (none when it is missing or unreadable)."""
    try:
        report = json.loads((Path(out) / "report.json").read_text())
        return {record["id"]: record for record in report.get("assets", []) if isinstance(record, dict)
                and "id" in record}
    except (OSError, ValueError, TypeError, KeyError):
        return {}


def write_report(out: Path, records: list) -> Path:
    """``OUT/report.json``: every asset's record and the counts, written atomically."""
    report = {"assets": records, "ok": sum(r["status"] == "ok" for r in records),
              "failed": sum(r["status"] == "failed" for r in records),
              "skipped": sum(r["status"] == "skipped" for r in records)}
    path = Path(out) / "report.json"
    with files.atomic_write(path) as temporary:
        Path(temporary).write_text(json.dumps(report, indent=2, ensure_ascii=False) + "\n")
    return path


def run_jobs(jobs, out_dir: Path, uv_layer: str, grid, preview: int, resolution: int = 512,
             texture_params=None, scale_mode: str = "FIT", layout_size: int = 0, results=None,
             channels=DEFAULT_CHANNELS, bump_settings=None, cubemap_size: int = 0, hypertexture=None,
             voxel_size=None, log: Log | None = None, records=None, previous=None, settings_hash="",
             report_to: Path | None = None) -> int:
    """Run ``jobs`` (source path, MappingOptions, texture name or None[, the name of its outputs]); print one
    line per file; ``returns`` the number of failures (each result is appended to ``results`` when given).
    ``channels``: the maps each bake writes; with 'NORMAL', ``bump_settings`` (a :class:`bump.BumpSettings`
    whose distance may be None: see :func:`pipeline.bump_for`).
    With ``previous`` (records by id, from an earlier run's report), an asset whose record there is ok, for
    the same input bytes and ``settings_hash``, with every output still in place, is skipped. With
    ``report_to``, the report is written again after each asset, so a run that is killed leaves the
    records of what it finished. Ctrl-C stops after cleaning up the file at hand (:class:`KeyboardInterrupt`
    goes on to the caller, with ``done`` and ``failures`` on it)."""
    import bpy

    from addon.blender import pipeline

    log = log or Log()
    bpy.ops.wm.read_factory_settings(use_empty=True)
    failures = done = 0
    try:
        for source, options, texture, *named in jobs:
            name = named[0] if named else files.safe_name(Path(source).stem)
            digest = _file_hash(source)
            before = (previous or {}).get(name)
            if before is not None and _still_good(before, digest, settings_hash, Path(out_dir)):
                record = {**before, "status": "skipped", "seconds": 0.0}
                if records is not None:
                    records.append(record)
                    if report_to is not None:
                        write_report(report_to, records)
                log.emit(event="asset", **record)
                log.text(f"skip {source}: done before, its input and settings unchanged")
                done += 1
                continue
            log.emit(event="asset", status="start", input=str(source), id=name)
            began = time.monotonic()
            with log.asset() as captured:
                result = pipeline.map_file(source, out_dir, options, uv_layer, grid, preview, texture,
                                           texture_params, resolution=resolution, scale_mode=scale_mode,
                                           name=named[0] if named else None, layout_size=layout_size,
                                           channels=channels, bump_settings=bump_settings,
                                           cubemap_size=cubemap_size, hypertexture=hypertexture,
                                           voxel_size=voxel_size)
            record = record_of(result, name, Path(out_dir), time.monotonic() - began, captured["log"])
            record.update(input_hash=digest, settings_hash=settings_hash)
            if results is not None:
                results.append(result)
            if records is not None:
                records.append(record)
                if report_to is not None:
                    write_report(report_to, records)
            log.emit(event="asset", **record)
            status = "ok  " if result.ok else "FAIL"
            log.text(f"{status} {source}: {result.message}", always=not result.ok)
            for output in result.outputs:
                log.text(f"       -> {output}")
            failures += not result.ok
            done += 1
    except KeyboardInterrupt as interrupt:
        interrupt.done, interrupt.failures = done, failures
        raise
    return failures


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("inputs", nargs="+", help="mesh files or folders")
    parser.add_argument("--out", type=Path, required=True, help="output folder")
    parser.add_argument("--uv-layer", default="Textury", help="UV map to write (default: Textury)")
    parser.add_argument("--grid", type=Path, help="image to preview the mapping with (e.g. samples/uv_grid.png)")
    parser.add_argument("--preview", type=int, default=128, help="preview size in pixels, 0 for none")
    parser.add_argument("--bake", type=str.upper, choices=sorted(procedural.TEXTURES),
                        help="bake this solid texture too")
    parser.add_argument("--resolution", type=int, default=512, help="baked image size in texels (default 512)")
    parser.add_argument("--texture-scale", type=float,
                        help="the baked texture's Scale: features per unit, or along the object with --scale-mode FIT")
    parser.add_argument("--scale-mode", default="FIT", type=str.upper, choices=bake.SCALE_MODES,
                        help="FIT (default): the texture's features across each object's bounding box, so a "
                             "millimetre part and a museum scan look alike; OBJECT: per unit of object space")
    parser.add_argument("--channels", default=",".join(DEFAULT_CHANNELS), type=_channels,
                        help="the maps to bake, comma-separated, from " + ", ".join(CHANNEL_NAMES)
                             + " (default: COLOR,SPECULAR)")
    parser.add_argument("--bump-distance", type=float,
                        help="with NORMAL: the Bump node's Distance in world units (default: with --scale-mode "
                             "FIT 2 %% of each object's size, so any size looks alike; with OBJECT 0.1)")
    parser.add_argument("--normal-space", default="TANGENT", type=str.upper, choices=("TANGENT", "OBJECT"))
    parser.add_argument("--normal-green", default="OPENGL", type=str.upper, choices=("OPENGL", "DIRECTX"),
                        help="OPENGL (Blender, glTF) or DIRECTX (green down; files named _normal_dx)")
    parser.add_argument("--cubemap", type=int, default=0, metavar="SIZE",
                        help="also render a cube map of what surrounds each file's largest object (SIZE pixels a "
                             "face, Cycles): OUT/<name>_cube_<face>.exr and <name>_equirect.exr")
    parser.add_argument("--hypertexture", type=str.upper, choices=sorted(hypertexture_names()),
                        help="also bake this hypertexture round each object into OUT/<name>_<hypertexture>.vdb "
                             "(its default parameters, in object units; needs Blender's OpenVDB, 5.x)")
    parser.add_argument("--voxel-size", type=float,
                        help="the hypertexture's voxel size in object units (default: the object's longest side "
                             "over 128)")
    parser.add_argument("--only", metavar="GLOB", help="only the inputs whose file name matches GLOB")
    parser.add_argument("--json", action="store_true",
                        help="one JSON object a line on stdout (job start, each asset's start and end, job end), "
                             "nothing else; each asset's own printing is kept in its record")
    parser.add_argument("--quiet", action="store_true", help="say only what failed and the summary")
    parser.add_argument("--resume", action="store_true",
                        help="skip the inputs OUT/report.json records as done, with the same input bytes and "
                             "settings and their outputs still there")
    add_mapping_arguments(parser)
    args = parser.parse_args(argv)
    log = Log("json" if args.json else "quiet" if args.quiet else "text")  # before Blender starts printing
    if not 0 <= args.cubemap <= 8192:
        parser.error("--cubemap must be between 0 (none) and 8192 pixels a face")
    if not 0 <= args.preview <= 4096:
        parser.error("--preview must be between 0 and 4096 pixels")
    if not 1 <= args.resolution <= bake.MAX_SIDE:
        parser.error(f"--resolution must be between 1 and {bake.MAX_SIDE} texels")
    try:
        options = options_from(args)
        params = None
        if args.texture_scale is not None:
            if args.bake is None:
                parser.error("--texture-scale needs --bake")
            params = procedural.TEXTURES[args.bake].resolve({"scale": args.texture_scale})
        bump_settings = None
        if "NORMAL" in args.channels:
            bump_settings = bump.BumpSettings(args.bump_distance, args.normal_space, args.normal_green)
            if args.bump_distance is not None:
                bump_settings.check()
        elif args.bump_distance is not None:
            parser.error("--bump-distance needs NORMAL in --channels")
        out = files.ensure_folder(files.output_folder(str(args.out), None))
        from addon.blender import mesh_io  # noqa: PLC0415  (imports bpy: after the quick checks)

        mesh_io.check_name(args.uv_layer)
        if args.voxel_size is not None and not (args.hypertexture and args.voxel_size > 0):
            parser.error("--voxel-size needs --hypertexture and a positive size")
        if args.hypertexture:
            from addon.blender import volumes  # noqa: PLC0415

            if volumes.available() is not None:
                parser.error(volumes.available())
    except TexturyError as error:
        parser.error(str(error))
    sources = collect_inputs(args.inputs)
    if args.only:
        sources = [source for source in sources if fnmatch.fnmatch(source.name, args.only)]
    if not sources:
        parser.error("no OBJ, glTF, FBX, PLY, STL or .blend files found in the inputs"
                     + (f" that match --only {args.only!r}" if args.only else ""))
    records = []
    files.discard_abandoned_staging(out)  # what a run killed outright left behind
    log.emit(event="job", status="start", assets=len(sources), out=str(out))
    try:
        names = output_names(sources)
        failures = run_jobs([(source, options, args.bake, names[source]) for source in sources], out, args.uv_layer,
                            args.grid, args.preview, args.resolution, params, args.scale_mode,
                            channels=args.channels, bump_settings=bump_settings, cubemap_size=args.cubemap,
                            hypertexture=args.hypertexture, voxel_size=args.voxel_size, log=log, records=records,
                            previous=previous_records(out) if args.resume else None,
                            settings_hash=settings_hash_of(args), report_to=out)
    except KeyboardInterrupt as interrupt:
        files.discard_staging()
        done, failures = getattr(interrupt, "done", 0), getattr(interrupt, "failures", 0)
        write_report(out, records)
        log.emit(event="job", status="interrupted", ok=done - failures, failed=failures, skipped=0)
        log.text(f"\ninterrupted: {done - failures} of {len(sources)} files mapped into {out} before Ctrl-C; "
                 "nothing of the file at hand was kept", always=True)
        return 130
    report = write_report(out, records)
    skipped = sum(record["status"] == "skipped" for record in records)
    log.emit(event="job", status="end", ok=len(sources) - failures - skipped, failed=failures, skipped=skipped,
             report=str(report))
    log.text(f"{len(sources) - failures} of {len(sources)} files mapped into {out}"
             + (f" ({skipped} done before and skipped)" if skipped else "") + f" (report: {report})", always=True)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
