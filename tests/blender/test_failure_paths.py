# SPDX-License-Identifier: GPL-3.0-or-later
"""The failure paths a user hits: each gets a clear message, loses nothing and leaves nothing behind,
through the operators and the command line, on both Blender versions."""

import errno
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import bpy
import numpy as np
import pytest

from addon.blender import mesh_io
from addon.core.io import files
from addon.core.texture import bake
from tests.blender.helpers import SAMPLES, load_sample, select_only, uv_of

ROOT = Path(__file__).resolve().parents[2]
CORPUS = ROOT / "tests" / "corpus"


def _bake(**options):
    defaults = {"texture": "MARBLE", "uv_layer": "UVMap", "resolution": (16, 16), "margin": 1}
    return bpy.ops.textury.bake_solid(**{**defaults, **options})


# Baking in an unsaved file, and folders that cannot be written.

def test_a_bake_into_the_unsaved_files_folder_is_refused_and_writes_nothing(scene, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    load_sample("can")
    assert not bpy.data.filepath
    with pytest.raises(RuntimeError, match="not saved yet: save the file first"):
        _bake(output_folder="//textures")
    assert not list(Path(bpy.app.tempdir or tmp_path).glob("textures")) and not list(tmp_path.iterdir())


def test_a_bake_into_a_saved_files_folder_lands_beside_it(scene, tmp_path):
    load_sample("can")
    bpy.ops.wm.save_as_mainfile(filepath=str(tmp_path / "scene.blend"))
    assert _bake(output_folder="//textures") == {"FINISHED"}
    assert (tmp_path / "textures" / "can_marble_color.png").is_file()


def test_an_empty_folder_is_refused_and_a_home_folder_is_expanded(scene, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    load_sample("can")
    with pytest.raises(RuntimeError, match="Choose an output folder"):
        _bake(output_folder="  ")
    assert not list(tmp_path.iterdir())
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert _bake(output_folder="~/maps") == {"FINISHED"}
    assert (tmp_path / "home" / "maps" / "can_marble_color.png").is_file() and not (tmp_path / "~").exists()


@pytest.mark.parametrize("case", ["file as folder", "below a file", "name taken by a folder"])
def test_folders_that_cannot_hold_the_files_are_messages(scene, tmp_path, case):
    load_sample("can")
    blocker = tmp_path / "taken"
    if case == "name taken by a folder":
        (tmp_path / "out" / "can_marble_color.png").mkdir(parents=True)
        folder, expected = tmp_path / "out", "a folder of that name is in the way"
    else:
        blocker.write_text("not a folder")
        folder = blocker if case == "file as folder" else blocker / "below"
        expected = "a file of that name is in the way|a file stands where a folder is needed"
    with pytest.raises(RuntimeError, match=expected):
        _bake(output_folder=str(folder))
    assert not [p for p in tmp_path.rglob("*") if p.name.startswith(".")]  # no temporary file left


def test_a_frame_whose_name_is_taken_stops_the_sequence_before_any_file(scene, tmp_path):
    load_sample("can")
    (tmp_path / "can_marble_color_0003.png").mkdir()
    with pytest.raises(RuntimeError, match="can_marble_color_0003.png': a folder of that name is in the way"):
        _bake(output_folder=str(tmp_path), animate=True, frame_start=1, frame_end=4)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["can_marble_color_0003.png"]


@pytest.mark.skipif(hasattr(os, "geteuid") and os.geteuid() == 0, reason="the superuser may write anywhere")
def test_a_read_only_folder_is_a_message(scene, tmp_path):
    load_sample("can")
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o555)
    try:
        with pytest.raises(RuntimeError, match="permission denied"):
            _bake(output_folder=str(locked))
    finally:
        locked.chmod(0o755)


@pytest.mark.parametrize(("number", "reason"), [(errno.EACCES, "permission denied"), (errno.ENOSPC, "disk is full"),
                                                (errno.EROFS, "read-only")])
def test_what_the_system_refuses_is_said_in_words_and_leaves_no_file(tmp_path, monkeypatch, number, reason):
    # The system's refusals, even for a superuser, on the rename that puts a file in place.
    def refuse(*_):
        raise OSError(number, os.strerror(number))

    monkeypatch.setattr(os, "replace", refuse)
    from addon.core.io import images  # noqa: PLC0415

    with pytest.raises(files.TexturyError, match=f"Could not write '.*map.png': .*{reason}"):
        images.write_image(tmp_path / "map.png", np.zeros((4, 4, 3), np.float32))
    assert not list(tmp_path.iterdir())


def test_written_files_get_the_usual_permissions(scene, tmp_path):
    load_sample("can")
    assert _bake(output_folder=str(tmp_path)) == {"FINISHED"}
    mode = (tmp_path / "can_marble_color.png").stat().st_mode & 0o777
    assert mode == files.NEW_FILE_MODE and mode & 0o044  # readable by others, like any new file


# Out-of-range values and memory.

@pytest.mark.parametrize(("options", "message"), [
    ({"resolution": (100000, 100000)}, "1 to 16384 texels"), ({"resolution": (0, 64)}, "1 to 16384 texels"),
    ({"resolution": (-1, 64)}, "1 to 16384 texels"), ({"supersample": 0}, "from 1 to 8"),
    ({"supersample": 9}, "from 1 to 8"), ({"margin": 5000}, "from 0 to 1024"), ({"seed": -7}, "seed"),
])
def test_values_out_of_range_are_errors_with_the_range_not_clamps(scene, tmp_path, options, message):
    load_sample("can")
    with pytest.raises(RuntimeError, match=message):
        _bake(output_folder=str(tmp_path), **options)
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("side", [8192, 16384])
def test_huge_bakes_are_weighed_against_the_memory_they_need_before_any_work(side):
    needed = bake.memory_needed(side, side, threads=2)
    assert needed == side * side * bake.BYTES_PER_TEXEL + 2 * bake.BYTES_PER_WORKER
    with pytest.raises(bake.OptionError, match=f"needs about {needed / 2**30:.1f} GiB"):
        bake.check_request((side, side), memory_limit=needed - 1, threads=2)
    assert bake.check_request((side, side), memory_limit=needed, threads=2) == (side, side)
    free = bake.available_memory()
    assert free is None or free > 0


# Names that belong to Blender.

@pytest.mark.parametrize("name", ["uv_seam", "custom_normal", "sharp_edge", "position", ".corner_vert"])
def test_blenders_own_names_are_refused_and_nothing_changes(scene, name):
    obj = load_sample("can")
    before = sorted(obj.data.attributes.keys())
    with pytest.raises(RuntimeError, match="one of Blender's own attribute names"):
        bpy.ops.textury.map_uv(mapping="CYLINDRICAL", uv_layer=name)
    assert sorted(obj.data.attributes.keys()) == before


def test_blenders_own_names_come_from_the_running_blender():
    owned = mesh_io.blender_owned_names()
    # What every supported version keeps its seams, sharpness and materials in, found by asking it.
    seams = ".uv_seam" if bpy.app.version < (5, 0, 0) else "uv_seam"
    assert {seams, "sharp_edge", "sharp_face", "material_index", "position"} <= owned
    assert not [mesh for mesh in bpy.data.meshes if mesh.name.startswith(".textury-probe")]


def test_names_at_the_length_limit_are_kept_and_longer_ones_refused(scene):
    obj = load_sample("can")
    limit = mesh_io.name_limit()
    assert limit == (67 if bpy.app.version < (5, 0, 0) else 1024)
    at_limit = "L" * limit
    assert bpy.ops.textury.map_uv(mapping="CYLINDRICAL", uv_layer=at_limit) == {"FINISHED"}
    assert at_limit in obj.data.uv_layers
    before = sorted(obj.data.attributes.keys())
    with pytest.raises(RuntimeError, match=f"up to {limit} bytes"):
        bpy.ops.textury.map_uv(mapping="CYLINDRICAL", uv_layer="L" * (limit + 1))
    assert sorted(obj.data.attributes.keys()) == before


# Images checked before anything is written.

@pytest.mark.parametrize("kind", ["missing", "corrupt"])
def test_a_bad_image_leaves_the_uv_map_and_the_images_as_they_were(scene, tmp_path, kind):
    obj = load_sample("can")
    before = uv_of(obj.data, "UVMap").copy()
    images_before = set(bpy.data.images)
    path = tmp_path / "label.png"
    if kind == "corrupt":
        path.write_bytes(b"\x89PNG\r\n\x1a\n" + os.urandom(200))
    with pytest.raises(RuntimeError, match="could not be read|does not exist"):
        bpy.ops.textury.map_uv(mapping="CYLINDRICAL", uv_layer="UVMap", image=str(path))
    assert uv_of(obj.data, "UVMap").tobytes() == before.tobytes()
    assert set(bpy.data.images) == images_before


def test_a_loose_vertex_with_nan_does_not_stop_a_bake(scene, tmp_path):
    obj = load_sample("can")
    mesh = obj.data
    mesh.vertices.add(1)
    mesh.vertices[-1].co = (float("nan"), 0.0, 0.0)
    assert bpy.ops.textury.map_uv(mapping="CYLINDRICAL", uv_layer="UVMap") == {"FINISHED"}
    assert _bake(output_folder=str(tmp_path)) == {"FINISHED"}


# Analyse on a layout where every face lies over the others.

def test_analyse_measures_a_fully_overlapping_layout_of_20000_faces(scene):
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=142, y_subdivisions=142, size=2.0)
    obj = bpy.context.active_object
    select_only(obj)
    bpy.ops.object.mode_set(mode="EDIT")
    bpy.ops.mesh.select_all(action="SELECT")
    bpy.ops.uv.reset()  # Blender's own: every face covers the whole square
    bpy.ops.object.mode_set(mode="OBJECT")
    faces = len(obj.data.polygons)  # 141 or 142 a side, as the version counts subdivisions
    assert faces >= 141 * 141
    assert bpy.ops.textury.analyze(candidates=False) == {"FINISHED"}
    text = bpy.context.scene.textury.analysis_text
    assert f"{faces} overlapping faces" in text


# Child processes and the batch.

def _batch(*args, env=None, **popen):
    return subprocess.Popen([sys.executable, str(ROOT / "scripts" / "batch.py"), *map(str, args)], cwd=ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env, **popen)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    status = Path(f"/proc/{pid}/status")
    return not (status.is_file() and "State:\tZ" in status.read_text())


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads processes the Linux way")
def test_killing_a_batch_in_the_middle_of_xatlas_leaves_no_process_and_no_folder(tmp_path):
    temporary = tmp_path / "tmp"
    temporary.mkdir()
    env = dict(os.environ, TMPDIR=str(temporary))
    batch = _batch(CORPUS / "nefertiti.obj", "--mapping", "ATLAS", "--atlas-preset", "QUALITY", "--preview", "0",
                   "--out", tmp_path / "out", env=env)
    try:
        deadline = time.monotonic() + 120
        job = None
        while time.monotonic() < deadline and job is None:
            # The asset's Blender has its temporary folder inside its own job folder there.
            found = [p for p in temporary.rglob("textury-xatlas-*") if (p / "worker.pid").is_file()]
            job = found[0] if found else None
            time.sleep(0.05)
        assert job is not None, "xatlas never started"
        worker = int((job / "worker.pid").read_text())
        assert _alive(worker)
        batch.send_signal(signal.SIGKILL)
        batch.wait()
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline and (job.exists() or _alive(worker)):
            time.sleep(0.05)
        assert not _alive(worker) and not job.exists()
    finally:
        if batch.poll() is None:
            batch.kill()
        batch.stdout.close()


@pytest.mark.parametrize(("number", "said"), [(signal.SIGINT, "Ctrl-C"), (signal.SIGTERM, "SIGTERM")])
def test_ctrl_c_or_sigterm_in_the_batch_stops_with_a_summary_and_its_status(tmp_path, number, said):
    """Ctrl-C (or a farm's SIGTERM) in the middle: no asset starts, those running are stopped and kept
    out of the report, the reports are written, the status is 128 + the signal's number."""
    out = tmp_path / "out"
    inputs = [SAMPLES / f"{name}.obj" for name in ("can", "globe", "crate", "ring", "monkey", "lamp_shade")] * 3
    batch = _batch(*inputs, "--mapping", "AUTO", "--bake", "WOOD", "--resolution", "256", "--preview", "0",
                   "--out", out)
    lines = []
    for line in batch.stdout:
        lines.append(line)
        if line.startswith("ok "):
            batch.send_signal(number)
            break
    rest = batch.stdout.read()
    batch.stdout.close()
    text = "".join(lines) + rest
    assert batch.wait(120) == 128 + number, text
    assert f"before {said}" in text and "Traceback" not in text and "TypeError" not in text
    report = json.loads((out / "report.json").read_text())
    assert 1 <= report["ok"] < len(inputs) and (out / "report.html").is_file()
    assert not [p for p in out.rglob("*") if p.name.startswith(".")]  # no private folder, no temporary file


def test_a_broken_grid_image_fails_that_file_and_leaves_none_of_its_outputs(tmp_path):
    grid = tmp_path / "grid.png"
    grid.write_bytes(b"\x89PNG\r\n\x1a\n" + os.urandom(100))
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "batch.py"), str(SAMPLES / "can.obj"), "--out",
                           str(tmp_path / "out"), "--grid", str(grid), "--preview", "32"],
                          cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert done.returncode == 1 and "FAIL" in done.stdout and "could not be read" in done.stdout
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["report.html", "report.json"]  # no output
    report = json.loads((tmp_path / "out" / "report.json").read_text())
    assert report["failed"] == 1 and report["assets"][0]["status"] == "failed"
    assert "could not be read" in report["assets"][0]["error"] and report["assets"][0]["outputs"] == []


def test_a_reserved_or_overlong_uv_map_name_is_refused_before_any_file(tmp_path):
    for name in ("uv_seam", "N" * (mesh_io.name_limit() + 1)):
        done = subprocess.run([sys.executable, str(ROOT / "scripts" / "batch.py"), str(SAMPLES / "can.obj"), "--out",
                               str(tmp_path / "out"), "--uv-layer", name], cwd=ROOT, capture_output=True, text=True,
                              timeout=300)
        assert done.returncode == 2 and "Traceback" not in done.stderr
        assert "Blender's own attribute names" in done.stderr or "bytes long" in done.stderr
    assert not (tmp_path / "out").exists() or not list((tmp_path / "out").iterdir())


def test_the_repository_carries_its_licence():
    text = (ROOT / "LICENSE").read_text()
    assert "GNU GENERAL PUBLIC LICENSE" in text and "Version 3" in text
    header = (ROOT / "addon" / "__init__.py").read_text().splitlines()[0]
    assert header == "# SPDX-License-Identifier: GPL-3.0-or-later"
