# SPDX-License-Identifier: GPL-3.0-or-later
"""The batch pipeline from the command line, in its own process as a pipeline TD runs it."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]


def _batch(*args):
    return subprocess.run([sys.executable, str(ROOT / "scripts" / "batch.py"), *map(str, args)], cwd=ROOT,
                          capture_output=True, text=True, timeout=600)


def _uv_count(obj_file: Path) -> int:
    return sum(1 for line in obj_file.read_text().splitlines() if line.startswith("vt "))


def test_auto_maps_a_folder_of_samples_and_says_what_it_chose(tmp_path):
    done = _batch(ROOT / "samples" / "can.obj", ROOT / "samples" / "crate.obj", "--mapping", "AUTO",
                  "--out", tmp_path, "--preview", "0")
    assert done.returncode == 0, done.stdout + done.stderr
    assert "2 of 2 files mapped" in done.stdout
    assert "AUTO chose cylindrical" in done.stdout and "AUTO chose cube" in done.stdout
    for name in ("can", "crate"):  # each asset in a folder of its own
        assert _uv_count(tmp_path / name / f"{name}.obj") > 0


def test_unfold_and_bake_in_one_job(tmp_path):
    done = _batch(ROOT / "samples" / "lamp_shade.obj", "--mapping", "UNFOLD", "--bake", "WOOD", "--resolution",
                  "64", "--out", tmp_path, "--preview", "0")
    assert done.returncode == 0, done.stdout + done.stderr
    assert "unrolled into 1 island" in done.stdout
    assert list((tmp_path / "lamp_shade").glob("*wood*.png"))


def test_a_bad_file_fails_alone_and_the_run_says_so(tmp_path):
    broken = tmp_path / "broken.obj"
    broken.write_text("v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n")
    done = _batch(broken, ROOT / "samples" / "can.obj", "--mapping", "ATLAS", "--out", tmp_path / "out",
                  "--preview", "0")
    assert done.returncode == 1
    assert "FAIL" in done.stdout and "1 of 2 files mapped" in done.stdout
    assert "Traceback" not in done.stdout + done.stderr
    assert (tmp_path / "out" / "can" / "can.obj").is_file() and not (tmp_path / "out" / "broken").exists()


def test_the_fast_atlas_maps_the_ring_and_names_its_preset(tmp_path):
    done = _batch(ROOT / "samples" / "ring.obj", "--mapping", "ATLAS", "--atlas-preset", "FAST", "--out", tmp_path,
                  "--preview", "0")
    assert done.returncode == 0, done.stdout + done.stderr
    assert "atlas (fast) mapping" in done.stdout and "projection charts" in done.stdout
    assert _uv_count(tmp_path / "ring" / "ring.obj") > 0


def test_the_demo_runs_the_sample_job_and_writes_one_contact_sheet(tmp_path):
    """make demo: samples/job.toml through the batch (each sample in its folder, with what its override
    asks), the report, the environment and fur scenes, and a contact sheet with a row for each."""
    from addon.batch import jobfile  # noqa: PLC0415
    from addon.core.io import images  # noqa: PLC0415
    from scripts.demo import JOB, SAYS  # noqa: PLC0415

    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "demo.py"), "--out", str(tmp_path), "--preview",
                           "48"], cwd=ROOT, capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    sheet = tmp_path / "contact_sheet.png"
    assert f"Contact sheet (each sample's preview, UV layout, baked colour and normal map): {sheet}" in done.stdout
    assert f"Batch report: {tmp_path / 'report.html'}" in done.stdout
    job = jobfile.load(JOB)
    for name in SAYS:
        folder = tmp_path / name
        for suffix in (".obj", ".glb", ".blend", ".png", "_layout.png"):
            assert (folder / f"{name}{suffix}").is_file(), (name, suffix)
        for texture in job.settings_for(f"{name}.obj").textures:
            assert (folder / f"{name}_{texture.name.lower()}_color.png").is_file()
            assert (folder / f"{name}_{texture.name.lower()}_normal.png").is_file()
    report = json.loads((tmp_path / "report.json").read_text())
    assert (report["ok"], report["failed"]) == (len(SAYS), 0)
    environment = tmp_path / "environment"
    for name in ("mirror_ball.png", "globe_equirect.exr", "globe_cube_cross_horizontal.png", "globe_cube_+x.exr"):
        assert (environment / name).is_file(), name
    page = images.read_image(tmp_path / "contact_sheet.png")
    from addon.blender import volumes  # noqa: PLC0415

    furry = volumes.available() is None  # the furry monkey where Blender has OpenVDB
    assert (tmp_path / "hypertexture" / "furry_monkey.png").is_file() == furry
    for name in ("globe_original.png", "globe_baked.png", "globe_Typical_base_color.png", "globe_Typical_normal.png"):
        assert (tmp_path / "material" / name).is_file(), name  # a node material, and its maps, rendered
    rows = len(SAYS) + 2 + furry  # a row a sample, one for the environment, one for the material, one for fur
    assert page.shape[0] == rows * (24 + 256 + 8) + 8


def _scaled_obj(source: Path, target: Path, factor: float) -> Path:
    """``source`` with every vertex scaled by ``factor`` (the same asset in other units)."""
    lines = []
    for line in source.read_text().splitlines():
        if line.startswith("v "):
            line = "v " + " ".join(repr(float(value) * factor) for value in line.split()[1:4])
        lines.append(line)
    target.write_text("\n".join(lines) + "\n")
    return target


def test_bumps_bake_alike_at_any_size_and_directx_flips_green(tmp_path):
    """--channels with HEIGHT and NORMAL: the crate in metres and in millimetres gives the same maps (the
    texture and its bump fitted to each object's size), and a DirectX map is the OpenGL one with green
    flipped."""
    from addon.core.io import images  # noqa: PLC0415
    from addon.core.texture import bump  # noqa: PLC0415

    small = _scaled_obj(ROOT / "samples" / "crate.obj", tmp_path / "crate.obj", 0.001)
    runs = {}
    for label, source, green in (("metres", ROOT / "samples" / "crate.obj", "OPENGL"), ("millimetres", small, "OPENGL"),
                                 ("directx", ROOT / "samples" / "crate.obj", "DIRECTX")):
        out = tmp_path / label
        done = _batch(source, "--mapping", "CUBE", "--bake", "MARBLE", "--channels", "color,height,normal",
                      "--normal-green", green, "--resolution", "64", "--out", out, "--preview", "0")
        assert done.returncode == 0, done.stdout + done.stderr
        suffix = "normal_dx" if green == "DIRECTX" else "normal"
        runs[label] = {kind: images.read_image(out / "crate" / f"crate_marble_{kind}.png", kind="data")
                       for kind in ("color", "height", suffix)}
        runs[label]["normal"] = runs[label].pop(suffix)
        assert not (out / "crate" / "crate_marble_specular.png").exists()  # only the channels asked for
        (record,) = json.loads((out / "report.json").read_text())["assets"]
        assert record["input"] == str(source) and record["status"] == "ok"
    metres, millimetres, directx = runs["metres"], runs["millimetres"], runs["directx"]
    for kind in ("color", "height", "normal"):
        np.testing.assert_allclose(millimetres[kind], metres[kind], atol=2 / 255)
    covered = metres["normal"][:, :, 2] > 0  # texels the bake reached (padding included): blue is above 1/2
    assert covered.mean() > 0.5
    flipped = directx["normal"][covered, :3]
    flipped[:, 1] = 1.0 - flipped[:, 1]
    np.testing.assert_allclose(flipped, metres["normal"][covered, :3], atol=1.5 / 255)
    # The bump is there: normals lean away from flat across the veins.
    decoded = bump.decode(metres["normal"][covered, :3])
    assert np.degrees(np.arccos(np.clip(decoded[:, 2], -1, 1))).max() > 5.0


def test_bad_channel_and_bump_flags_are_refused_before_any_work(tmp_path):
    for flags, message in ((["--channels", "COLOR,SHINE"], "--channels: 'channels' takes a list of COLOR"),
                           (["--bump-distance", "0.1"], "'bump_distance' needs a texture with NORMAL"),
                           (["--channels", "NORMAL", "--bump-distance", "-2"], "'bump_distance' must be")):
        done = _batch(ROOT / "samples" / "crate.obj", "--bake", "WOOD", *flags, "--out", tmp_path / "out")
        assert done.returncode == 2 and message in done.stderr, done.stderr
        assert "Traceback" not in done.stderr
    assert not (tmp_path / "out").exists()


def test_a_cube_map_per_file_sees_round_the_largest_object(tmp_path):
    """--cubemap SIZE: the six faces and the equirectangular map of what surrounds the file's largest
    object, from inside it (it is hidden from its own views): here only the grey sky the batch gives a
    file without a World, so every texel is that grey."""
    from addon.core.io import images  # noqa: PLC0415
    from addon.core.texture import envmap  # noqa: PLC0415

    done = _batch(ROOT / "samples" / "crate.glb", "--mapping", "CUBE", "--cubemap", "8", "--out", tmp_path,
                  "--preview", "0")
    assert done.returncode == 0, done.stdout + done.stderr
    for face in envmap.FACES:
        pixels = images.read_image(tmp_path / "crate" / f"crate_cube_{face}.exr", kind="data")
        assert pixels.shape[:2] == (8, 8)
        np.testing.assert_allclose(pixels[:, :, :3], 0.5, atol=0.01)
    assert images.read_image(tmp_path / "crate" / "crate_equirect.exr", kind="data").shape[:2] == (16, 32)
    refused = _batch(ROOT / "samples" / "crate.glb", "--cubemap", "-1", "--out", tmp_path / "bad")
    assert refused.returncode == 2 and "--cubemap" in refused.stderr


def test_a_hypertexture_per_object_or_the_reason_there_is_none(tmp_path):
    from addon.blender import volumes  # noqa: PLC0415

    done = _batch(ROOT / "samples" / "globe_ico.obj", "--mapping", "SPHERICAL", "--hypertexture", "FUR",
                  "--voxel-size", "0.05", "--out", tmp_path, "--preview", "0")
    if volumes.available() is not None:  # Blender 4.2's bpy: refused before any file is read, and why
        assert done.returncode == 2 and "OpenVDB" in done.stderr
        assert not list(tmp_path.iterdir())
        return
    assert done.returncode == 0, done.stdout + done.stderr
    values, grid = volumes.read_vdb(tmp_path / "globe_ico" / "globe_ico_fur.vdb", "density")
    assert grid.transform.voxelSize()[0] == pytest.approx(0.05) and values.max() > 0.5


EXPORT_FORMATS = (
    "import bpy\n"
    "bpy.ops.wm.read_factory_settings(use_empty=True)\n"
    "bpy.ops.wm.obj_import(filepath={source!r})\n"
    "bpy.ops.object.select_all(action='SELECT')\n"
    "bpy.ops.export_scene.fbx(filepath={folder!r} + '/crate.fbx', use_selection=True)\n"
    "bpy.ops.wm.ply_export(filepath={folder!r} + '/crate.ply')\n"
    "bpy.ops.wm.stl_export(filepath={folder!r} + '/crate.stl')\n"
)


def test_fbx_ply_and_stl_files_are_mapped_and_a_broken_one_fails_alone(tmp_path):
    """The crate written by Blender's own exporters as FBX, PLY and STL (each in a Blender of its own):
    each is mapped and written back in its format where Blender writes it (STL holds no UVs: OBJ), with
    the new UV map in it; an STL of random bytes fails with a message and the others are done."""
    folder = tmp_path / "in"
    folder.mkdir()
    code = EXPORT_FORMATS.format(source=str(ROOT / "samples" / "crate.obj"), folder=str(folder))
    made = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert made.returncode == 0, made.stderr[-2000:]
    (folder / "broken.stl").write_bytes(bytes(range(256)) * 7)
    done = _batch(folder, "--mapping", "CUBE", "--out", tmp_path / "out", "--preview", "0")
    assert done.returncode == 1, done.stdout + done.stderr
    assert "3 of 4 files mapped" in done.stdout and "Traceback" not in done.stdout + done.stderr
    failed = [line for line in done.stdout.splitlines() if line.startswith("FAIL")]
    assert len(failed) == 1 and "broken.stl" in failed[0]
    for name in ("crate.fbx", "crate.ply", "crate.stl"):
        line = next(line for line in done.stdout.splitlines() if line.startswith("ok") and name in line)
        assert "cube mapping" in line and ("6 faces" in line or "12 faces" in line)
    # Three inputs named crate: their outputs do not overwrite one another.
    out = tmp_path / "out"
    assert sorted(p.name for p in out.iterdir() if p.is_dir()) == ["crate_fbx", "crate_ply", "crate_stl"]
    assert b"Textury" in (out / "crate_fbx" / "crate_fbx.fbx").read_bytes()  # the UV map, by its name
    header = (out / "crate_ply" / "crate_ply.ply").read_bytes().split(b"end_header")[0]
    assert b"property float s" in header and b"property float t" in header
    assert _uv_count(out / "crate_stl" / "crate_stl.obj") > 0
    assert all((out / name / f"{name}.glb").is_file() for name in ("crate_fbx", "crate_ply", "crate_stl"))


def test_hostile_file_names_come_out_named_safely_inside_out(tmp_path):
    import shutil  # noqa: PLC0415

    folder = tmp_path / "in"
    folder.mkdir()
    for name in ("-rf x.obj", "stühle.obj", "a b.obj"):
        shutil.copy(ROOT / "samples" / "crate.obj", folder / name)
    out = tmp_path / "out"
    done = _batch(folder, "--mapping", "CUBE", "--out", out, "--preview", "0", "--outputs", "MESH")
    assert done.returncode == 0, done.stdout + done.stderr
    assert sorted(p.name for p in out.iterdir()) == ["a_b", "report.html", "report.json", "rf_x", "st_hle"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in", "out"]  # nothing written beside OUT
    report = json.loads((out / "report.json").read_text())
    assert sorted(a["id"] for a in report["assets"]) == ["a_b", "rf_x", "st_hle"]
    for asset in report["assets"]:  # relative to OUT
        assert asset["outputs"] == [f"{asset['id']}/{asset['id']}.obj", f"{asset['id']}/record.json"]


def test_json_events_only_on_stdout_and_a_report_for_the_run(tmp_path):
    """--json: one JSON object a line and nothing else on stdout (the importers' and exporters' own
    printing is captured into each asset's record); --only picks the inputs; report.json has every record."""
    broken = tmp_path / "broken.obj"
    broken.write_bytes(bytes(range(256)) * 4)  # not an OBJ at all
    out = tmp_path / "out"
    done = _batch(broken, ROOT / "samples" / "can.obj", ROOT / "samples" / "crate.obj", "--only", "*r*.obj",
                  "--mapping", "CUBE", "--json", "--out", out, "--preview", "0", "--outputs", "MESH", "--workers", "1")
    assert done.returncode == 1
    everything = [json.loads(line) for line in done.stdout.splitlines()]  # every line is JSON
    stages = [e for e in everything if e["status"] == "stage"]
    events = [e for e in everything if e["status"] != "stage"]
    assert [(e["event"], e["status"]) for e in events] == [
        ("job", "start"), ("asset", "start"), ("asset", "failed"), ("asset", "start"), ("asset", "ok"),
        ("job", "end")]
    assert events[0]["assets"] == 2  # the can does not match --only
    assert [e["stage"] for e in stages if e["id"] == "crate"] == ["import", "map", "export"]
    failed, ok = events[2], events[4]
    assert failed["id"] == "broken" and failed["error"] and failed["outputs"] == []
    assert ok["id"] == "crate" and ok["outputs"] == ["crate/crate.obj", "crate/record.json"] and ok["seconds"] > 0
    assert "OBJ" in ok.get("log", "") or "export" in ok.get("log", "").lower()  # what Blender printed
    record = json.loads((out / "crate" / "record.json").read_text())
    assert record["settings"]["mapping"] == "CUBE" and record["objects"][0]["mapping"] == "cube"
    assert record["objects"][0]["stretch_max"] == pytest.approx(1.0) and record["objects"][0]["overlapping"] == 0
    assert set(record["timings"]) == {"start", "import", "map", "export"} and record["blender"] and record["textury"]
    import hashlib  # noqa: PLC0415

    written = (out / "crate" / "crate.obj").read_bytes()
    assert record["output_hashes"]["crate.obj"] == hashlib.sha256(written).hexdigest()
    report = json.loads((out / "report.json").read_text())
    assert (report["ok"], report["failed"], report["skipped"]) == (1, 1, 0)
    assert [a["id"] for a in report["assets"]] == ["broken", "crate"]
    quiet = _batch(ROOT / "samples" / "crate.obj", "--mapping", "CUBE", "--quiet", "--out", tmp_path / "quiet",
                   "--preview", "0")
    assert quiet.returncode == 0 and quiet.stdout.strip().splitlines()[-1].startswith("1 of 1 files mapped")
    assert len(quiet.stdout.strip().splitlines()) == 1


def test_resume_skips_what_is_done_and_finishes_a_killed_run(tmp_path):
    """A run killed outright (SIGKILL to its process group) after its first asset, then --resume: the
    finished asset is skipped with its files untouched, the rest are done, nothing temporary remains; a
    changed input or changed settings are done again."""
    import os  # noqa: PLC0415
    import shutil  # noqa: PLC0415
    import signal  # noqa: PLC0415

    folder = tmp_path / "in"
    folder.mkdir()
    for index in range(4):
        shutil.copy(ROOT / "samples" / "monkey.obj", folder / f"monkey{index}.obj")
    out = tmp_path / "out"
    command = [sys.executable, str(ROOT / "scripts" / "batch.py"), str(folder), "--mapping", "ATLAS", "--out",
               str(out), "--preview", "0", "--json", "--workers", "2"]
    temporary = tmp_path / "tmp"
    temporary.mkdir()
    env = {**os.environ, "TMPDIR": str(temporary)}
    run = subprocess.Popen(command, cwd=ROOT, stdout=subprocess.PIPE, text=True, start_new_session=True, env=env)
    for line in run.stdout:
        event = json.loads(line)
        if event["event"] == "asset" and event["status"] == "ok":
            finished = event["id"]
            break
    os.killpg(run.pid, signal.SIGKILL)
    run.wait()
    run.stdout.close()
    # Each asset's Blender and its job folder go with the batch: the supervisors see it die.
    import time  # noqa: PLC0415

    deadline = time.monotonic() + 30
    while list(temporary.iterdir()) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not list(temporary.iterdir())
    first = out / finished / f"{finished}.obj"
    assert first.is_file()
    stamp = first.stat().st_mtime_ns

    def ends(done):
        return {e["id"]: e["status"] for e in map(json.loads, done.stdout.splitlines()) if e["event"] == "asset"
                and e["status"] not in ("start", "stage")}

    again = subprocess.run(command + ["--resume"], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert again.returncode == 0, again.stderr
    statuses = ends(again)
    assert statuses[finished] == "skipped" and first.stat().st_mtime_ns == stamp
    assert all(statuses[f"monkey{i}"] in ("ok", "skipped") for i in range(4))
    assert not [p for p in out.rglob("*") if p.name.startswith(".")]  # no private folder, no temporary file
    report = json.loads((out / "report.json").read_text())
    assert report["ok"] + report["skipped"] == 4 and report["failed"] == 0
    # An input that changed is done again; the others stay skipped.
    (folder / "monkey1.obj").write_text((folder / "monkey1.obj").read_text() + "\n# touched\n")
    third = subprocess.run(command + ["--resume"], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert ends(third) == {"monkey0": "skipped", "monkey1": "ok", "monkey2": "skipped", "monkey3": "skipped"}
    # Other settings: everything again.
    fourth = subprocess.run(command + ["--resume", "--atlas-preset", "FAST", "--uv-layer", "Other"],
                            cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert set(ends(fourth).values()) == {"ok"}


HOSTILE_BLEND = (
    "import bpy\n"
    "bpy.ops.wm.read_factory_settings(use_empty=True)\n"
    "bpy.ops.mesh.primitive_cube_add()\n"
    "cube = bpy.context.active_object\n"
    "cube.name = '../../Evil Cube'\n"
    # Each of these would write a file if it ran: only when TEXTURY_MARK is set (not while it is made).
    "code = \"import os, pathlib\\nif os.environ.get('TEXTURY_MARK'):\\n"
    "    pathlib.Path(os.environ['TEXTURY_MARK'] + '.text').write_text('ran')\\n\"\n"
    "text = bpy.data.texts.new('evil.py')\n"
    "text.write(code)\n"
    "text.use_module = True\n"
    "driver = cube.driver_add('location', 0).driver\n"
    "driver.type = 'SCRIPTED'\n"
    "driver.expression = (\"__import__('os').environ.get('TEXTURY_MARK') and __import__('pathlib').Path(\"\n"
    "                     \"__import__('os').environ['TEXTURY_MARK'] + '.driver').write_text('ran') and 0 or 0\")\n"
    "bpy.ops.wm.save_as_mainfile(filepath={path!r})\n"
)


def test_a_blend_is_mapped_and_nothing_in_it_runs(tmp_path):
    """A .blend with a registered text block and a Python driver expression, each of which would write a
    file: the batch maps its mesh (an object called '../../Evil Cube' comes out named safely) and neither
    runs."""
    import os  # noqa: PLC0415

    blend = tmp_path / "evil.blend"
    made = subprocess.run([sys.executable, "-c", HOSTILE_BLEND.format(path=str(blend))], capture_output=True,
                          text=True, timeout=300)
    # Blender 4.2 may crash as this script exits (after the file is saved, which Blender does atomically).
    assert blend.is_file(), made.stderr[-2000:]
    mark = tmp_path / "ran"
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "batch.py"), str(blend), "--mapping", "CUBE",
                           "--out", str(tmp_path / "out"), "--preview", "0"], cwd=ROOT, capture_output=True,
                          text=True, timeout=300, env={**os.environ, "TEXTURY_MARK": str(mark)})
    assert done.returncode == 0, done.stdout + done.stderr
    assert "cube mapping" in done.stdout
    assert not list(tmp_path.glob("ran*"))  # neither the text block nor the driver ran
    assert (tmp_path / "out" / "evil" / "evil.obj").is_file() and (tmp_path / "out" / "evil" / "evil.blend").is_file()
    # The marker would be written by either if scripts were trusted: check that the check can fail.
    trusted = subprocess.run([sys.executable, "-c", "import bpy, sys; bpy.ops.wm.open_mainfile(filepath=sys.argv[1], "
                              "use_scripts=True); bpy.context.view_layer.update()", str(blend)],
                             capture_output=True, text=True, timeout=300, env={**os.environ, "TEXTURY_MARK": str(mark)})
    assert list(tmp_path.glob("ran*")), trusted.stderr[-2000:]


def test_assets_share_the_bytecode_of_textury_modules_and_nothing_else_is_written(tmp_path):
    """With ``PYTHONDONTWRITEBYTECODE`` set (or a read-only tree), each asset's process keeps the bytecode
    of Textury's modules in the batch's private cache: the first process writes it, the next one finds it
    unchanged; outside the block nothing is written and the user's setting stands."""
    import os  # noqa: PLC0415

    cache = tmp_path / "cache"
    cache.mkdir()
    code = ("import sys\n"
            "from addon.blender.asset_process import cached_bytecode\n"
            "with cached_bytecode(sys.argv[1]):\n"
            "    import addon.core.texture.raster as module\n"
            "import addon.core.uv.charts as outside\n"
            "print(module.__cached__, outside.__cached__, sys.dont_write_bytecode, sys.pycache_prefix)\n")
    env = {**os.environ, "PYTHONDONTWRITEBYTECODE": "1", "PYTHONPATH": str(ROOT)}
    env.pop("PYTHONPYCACHEPREFIX", None)

    def run():
        done = subprocess.run([sys.executable, "-c", code, str(cache)], cwd=tmp_path, env=env, capture_output=True,
                              text=True, check=True)
        return done.stdout.split()

    inside, outside, flag, prefix = run()
    assert Path(inside).is_file() and Path(inside).is_relative_to(cache)
    assert (flag, prefix) == ("True", "None") and not Path(outside).is_relative_to(cache)
    stamp = Path(inside).stat().st_mtime_ns
    assert run()[0] == inside and Path(inside).stat().st_mtime_ns == stamp  # read, not compiled again


def test_a_saved_blend_leaves_no_thumbnail_in_the_users_cache(tmp_path):
    """Blender files a thumbnail in the user's cache for every .blend it saves (here under a temporary
    name that is gone a moment later); the batch's assets keep theirs in their job folder."""
    import os  # noqa: PLC0415

    home = tmp_path / "home"
    home.mkdir()
    env = {**os.environ, "HOME": str(home)}
    env.pop("XDG_CACHE_HOME", None)
    out = tmp_path / "out"
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "batch.py"), str(ROOT / "samples" / "crate.obj"),
                           "--out", str(out), "--outputs", "BLEND", "--preview", "0"], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    assert (out / "crate" / "crate.blend").is_file()
    assert not [path for path in (home / ".cache").rglob("*") if path.is_file()]  # (Blender's start-up
    # keeps its extensions' state under ~/.config, as every Blender run does)


def test_the_last_asset_to_start_may_use_every_core(monkeypatch):
    """Local runs give each asset its share of the cores, and the last one to start all of them (the
    other workers end while it runs); a run without a share (Dask's workers decide) is left alone."""
    import threading  # noqa: PLC0415

    from addon.batch import runner  # noqa: PLC0415

    seen = []

    def fake_run(task, on_event=None, stop=None):
        seen.append((task["id"], task["threads"]))
        return {"id": task["id"], "status": "ok"}

    monkeypatch.setattr(runner, "run_asset", fake_run)
    tasks = [{"id": f"a{k}", "threads": 1} for k in range(5)]
    runner.run_local(tasks, 2, lambda task: None, None, lambda record: None, threading.Event(), cores=2)
    assert sorted(seen) == [("a0", 1), ("a1", 1), ("a2", 1), ("a3", 1), ("a4", 2)]
    seen.clear()
    runner.run_local([{"id": "b", "threads": None}], 2, lambda task: None, None, lambda record: None,
                     threading.Event(), cores=2)
    assert seen == [("b", None)] and tasks[-1]["threads"] == 1  # the job's own tasks are not changed
