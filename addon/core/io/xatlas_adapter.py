# SPDX-License-Identifier: GPL-3.0-or-later
"""The one adapter for xatlas: the library called in a child process, its settings per preset, and the
time it may take.

xatlas works on triangles and holds Python's lock while it runs, and some inputs make it crash. So every
call runs in a child Python process (the same interpreter, with the core package loaded from its folder,
without the add-on or Blender): the interface stays responsive, Esc kills the child, and a crash becomes
an error message instead of taking Blender down. What is done with its layout (seams, polygons split
across charts, retries) is :mod:`..uv.unwrap`.
"""

import json
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from ..errors import DependencyError, MeshError
from . import child

__all__ = ["run", "run_isolated", "time_limit"]

# About this many triangles per chart (0: no limit): small charts are fast to flatten and nearly flat.
_PRESET_CHART_TRIANGLES = {"BALANCED": 400, "QUALITY": 0}
_PRESET_ITERATIONS = {"BALANCED": 1, "QUALITY": 2}
_PRESET_BRUTE_FORCE = {"BALANCED": False, "QUALITY": True}
# The time xatlas may take when the caller sets no limit (see :func:`time_limit`).
TIME_LIMIT_SECONDS = 60.0
TIME_LIMIT_PER_TRIANGLE = 1e-3


def run(vertices, triangles, options: dict) -> dict:
    """Inside the child: call xatlas with ``options`` (an unwrap's options as a dict, with a retry's
    changes) and return plain arrays."""
    try:
        import xatlas  # noqa: PLC0415
    except ImportError as error:
        raise DependencyError("xatlas is not installed; reinstall the Textury extension") from error
    p = vertices[triangles].astype(np.float64)
    area = 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1).sum()
    chart, pack = xatlas.ChartOptions(), xatlas.PackOptions()
    target = _PRESET_CHART_TRIANGLES[options.get("preset_charts", options["preset"])] * options.get("chart_scale", 1)
    share = options["max_chart_area"] or target / max(len(triangles), 1)
    if 0 < share < 1:
        chart.max_chart_area = float(area * share)
    chart.max_iterations = options.get("iterations", _PRESET_ITERATIONS[options["preset"]])
    pack.bruteForce = options.get("brute_force", _PRESET_BRUTE_FORCE[options["preset"]])
    pack.resolution = int(options["resolution"])
    pack.padding = int(options["padding"])
    # xatlas's packer "rotates" a chart by swapping u and v, which mirrors it: keep charts as they are
    # (they are still turned to their hull's axis before packing).
    pack.rotate_charts = False
    chart.fix_winding = True  # LSCM may return a chart mirrored; this keeps every chart counter-clockwise
    start = time.perf_counter()
    atlas = xatlas.Atlas()
    atlas.add_mesh(vertices, triangles)
    atlas.generate(chart, pack)
    mapping, indices, uvs = (np.asarray(array) for array in atlas[0])
    chart_of_vertex = np.asarray(atlas.get_mesh_vertex_assignment(0)[1], dtype=np.int64)
    charts, utilization = atlas.chart_count, atlas.utilization
    return {"mapping": mapping.astype(np.int64), "indices": indices.astype(np.int64),
            "uvs": uvs.astype(np.float64), "chart_of_vertex": chart_of_vertex,
            "charts": np.int64(charts), "utilization": np.float64(utilization),
            "seconds": np.float64(time.perf_counter() - start)}


# The child: load the core package from its folder under a private name, run, write the result.
_CHILD = """
import importlib.util, sys, json
import numpy as np
folder, job = sys.argv[1], sys.argv[2]
spec = importlib.util.spec_from_file_location("_textury_core", folder + "/__init__.py",
                                              submodule_search_locations=[folder])
package = importlib.util.module_from_spec(spec)
sys.modules["_textury_core"] = package
spec.loader.exec_module(package)
from _textury_core.errors import TexturyError
from _textury_core.io import xatlas_adapter
data = np.load(job + "/in.npz")
options = json.loads(open(job + "/options.json").read())
try:
    result = xatlas_adapter.run(data["vertices"], data["triangles"], options)
except TexturyError as error:
    open(job + "/error.txt", "w").write(str(error))
    sys.exit(3)
np.savez(job + "/partial.npz", **result)
import os
os.replace(job + "/partial.npz", job + "/out.npz")
"""


def run_isolated(vertices, triangles, options: dict, progress=None, timeout=None) -> dict:
    """Run xatlas (:func:`run`, with ``options``) in a supervised child process (:mod:`.child`: it dies with
    Blender, and its folder goes with it). ``progress(fraction)`` is polled (an estimate: xatlas reports none) and
    may return False to cancel (:class:`InterruptedError`); ``timeout`` seconds end it too (:class:`TimeoutError`;
    by default :func:`time_limit` of the triangles). A crash in xatlas becomes :class:`MeshError`."""
    folder = str(Path(__file__).resolve().parents[1])  # the core package, loaded without the add-on
    job = tempfile.mkdtemp(prefix="textury-xatlas-")
    np.savez(os.path.join(job, "in.npz"), vertices=vertices, triangles=triangles)
    Path(job, "options.json").write_text(json.dumps(options))
    environment = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in sys.path if p))
    limit = time_limit(triangles.shape[0]) if timeout is None else timeout
    expected = 2.0 + 2e-5 * triangles.shape[0]  # seconds, for the progress estimate only

    def poll(elapsed):
        return progress is None or progress(min(0.95, elapsed / expected)) is not False

    with child.Supervised([sys.executable, "-c", _CHILD, folder, job], job, environment) as worker:
        try:
            status = worker.wait(limit, poll)
        except TimeoutError:
            raise TimeoutError(f"xatlas took longer than {limit:.0f} s") from None
        except InterruptedError:
            raise InterruptedError("The unwrap was cancelled") from None
        error_file = Path(job, "error.txt")
        if error_file.is_file():
            raise DependencyError(error_file.read_text())
        if status != 0 or not Path(job, "out.npz").is_file():
            how = f"signal {-status}" if status < 0 else f"exit status {status}"
            last = worker.stderr().strip().splitlines()[-1:] or [""]
            raise MeshError(f"xatlas stopped on this mesh ({how}) {last[0]}".strip()
                            + "; try Unfold, or clean the mesh (Merge by Distance, Delete Loose)")
        with np.load(os.path.join(job, "out.npz")) as data:
            return {key: data[key] for key in data.files}


def time_limit(triangles: int) -> float:
    """How long xatlas may take on a mesh of ``triangles`` when no limit is given: far beyond what it needs
    on any mesh it can lay out (about 1e-4 s a triangle here), so only a hang reaches it."""
    return TIME_LIMIT_SECONDS + TIME_LIMIT_PER_TRIANGLE * triangles
