# SPDX-License-Identifier: GPL-3.0-or-later
"""One batch asset in a Blender process of its own: ``python -m addon.blender.asset_process FOLDER``.

FOLDER (made by :func:`addon.batch.runner.run_asset`) holds ``task.json``: ``input``, ``id``,
``folder`` (the asset's output folder), ``settings`` (:meth:`AssetSettings.as_dict`) and ``threads``. The
process says READY once Blender is up, STAGE as each stage begins, then DONE with what the record needs or
ERROR with a message for people (:func:`addon.core.io.child.say`); whatever Blender prints goes to the job
folder's stdout.txt, never to the batch's own output.
"""

import json
import os
import sys
import time
import traceback
from contextlib import contextmanager
from pathlib import Path

STARTED = time.monotonic()


@contextmanager
def cached_bytecode(folder: str | None):
    """Textury's modules imported inside this block keep their bytecode in ``folder`` (the batch's private
    cache, :func:`addon.batch.runner.bytecode_folder`) and find it there in the next asset's process.
    Blender's own modules, imported before, keep the bytecode they were installed with."""
    if not folder:
        yield
        return
    saved = sys.pycache_prefix, sys.dont_write_bytecode
    sys.pycache_prefix, sys.dont_write_bytecode = folder, False
    try:
        yield
    finally:
        sys.pycache_prefix, sys.dont_write_bytecode = saved


def main(folder: Path) -> int:
    from ..core.io import child  # noqa: PLC0415

    task = json.loads((folder / "task.json").read_text(encoding="utf-8"))
    try:
        import bpy  # noqa: PLC0415

        with cached_bytecode(os.environ.get("TEXTURY_BYTECODE")):
            from ..batch import settings as settings_module  # noqa: PLC0415
            from ..core.errors import TexturyError  # noqa: PLC0415
            from . import pipeline  # noqa: PLC0415

        bpy.ops.wm.read_factory_settings(use_empty=True)
        child.say(folder, "READY", seconds=round(time.monotonic() - STARTED, 4), blender=bpy.app.version_string)
        settings = settings_module.from_dict(task["settings"])
        result = pipeline.process_asset(Path(task["input"]), Path(task["folder"]), task["id"], settings,
                                        say=lambda stage: child.say(folder, "STAGE", stage=stage),
                                        threads=task.get("threads"), memory_limit=task.get("memory_limit"))
        result["outputs"] = [str(path) for path in result["outputs"]]
        child.say(folder, "DONE", result=result)
    except TexturyError as error:
        child.say(folder, "ERROR", message=str(error))
    except Exception as error:  # a defect, or a Blender error nobody foresaw: this asset fails alone
        traceback.print_exc()
        child.say(folder, "ERROR", message=f"Textury hit an internal error ({type(error).__name__}: {error})",
                  internal=True)
    return 0


def leave(status: int) -> None:
    """End the process now, its printing flushed: everything the asset made is in place and said, so
    Blender's own tidying up at exit (freeing the scene, its add-ons, its caches) would only add time."""
    sys.stdout.flush()
    sys.stderr.flush()
    try:
        import ctypes  # noqa: PLC0415

        ctypes.CDLL(None).fflush(None)  # what Blender printed through C's buffered streams
    except (OSError, AttributeError):
        pass
    os._exit(status)


if __name__ == "__main__":
    leave(main(Path(sys.argv[1])))
