# SPDX-License-Identifier: GPL-3.0-or-later
"""Batch jobs as a pipeline TD runs them: job files, broken and hostile inputs, one Blender process per
asset (a crash or a hang fails that asset alone), Dask, and the HTML report in a real browser."""

import json
import os
import shutil
import signal
import socket
import struct
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SAMPLES = ROOT / "samples"
BATCH = [sys.executable, str(ROOT / "scripts" / "batch.py")]


def _batch(*args, env=None, timeout=600):
    return subprocess.run([*BATCH, *map(str, args)], cwd=ROOT, capture_output=True, text=True, timeout=timeout,
                          env=env)


def _statuses(out: Path) -> dict:
    return {a["id"]: a for a in json.loads((out / "report.json").read_text())["assets"]}


def _glb_json(path: Path) -> dict:
    """The JSON chunk of a GLB file (its header: magic, version, length; then the JSON chunk)."""
    data = path.read_bytes()
    magic, version, _ = struct.unpack_from("<4sII", data, 0)
    assert magic == b"glTF" and version == 2
    length, kind = struct.unpack_from("<I4s", data, 12)
    assert kind == b"JSON"
    return json.loads(data[20:20 + length])


def test_a_job_over_the_samples_and_broken_inputs(tmp_path):
    """Random bytes named .obj, a 0-byte file, text named .glb, an OBJ whose object is called '../../x',
    two chair.obj in different folders, names with spaces and non-ASCII: the good ones ok (the outputs of
    each in its own folder, a .glb with its maps embedded, a .blend whose images are found beside it),
    the broken ones failed with clear errors, nothing written outside OUT, exit status 1."""
    inputs = tmp_path / "in"
    for folder in ("a", "b", "odd"):
        (inputs / folder).mkdir(parents=True)
    shutil.copy(SAMPLES / "crate.obj", inputs / "a" / "chair.obj")
    shutil.copy(SAMPLES / "can.obj", inputs / "b" / "chair.obj")
    shutil.copy(SAMPLES / "ring.obj", inputs / "odd" / "ring ünïcode.obj")
    (inputs / "odd" / "noise.obj").write_bytes(bytes(range(256)) * 16)
    (inputs / "odd" / "empty.obj").write_bytes(b"")
    (inputs / "odd" / "text.glb").write_text("this is not a glTF file\n")
    escape = (SAMPLES / "crate.obj").read_text().replace("o crate", "o ../../x")
    (inputs / "odd" / "escape.obj").write_text(escape if "../../x" in escape else "o ../../x\n" + escape)
    job = tmp_path / "job.toml"
    job.write_text('mapping = "CUBE"\nresolution = 32\npreview = 24\n'
                   '[[override]]\nmatch = "b/*"\nmapping = "CYLINDRICAL"\n'
                   '[[override.textures]]\nname = "MARBLE"\nchannels = ["COLOR", "NORMAL"]\n')
    out = tmp_path / "out"
    done = _batch(inputs, "--job", job, "--out", out, "--workers", "2")
    assert done.returncode == 1, done.stdout + done.stderr
    assert "Traceback" not in done.stdout + done.stderr
    records = _statuses(out)
    assert {i: r["status"] for i, r in records.items()} == {
        "a_chair": "ok", "b_chair": "ok", "odd_ring__n_code": "ok", "odd_escape": "ok",
        "odd_noise": "failed", "odd_empty": "failed", "odd_text": "failed"}
    # Random bytes: the OBJ reader finds nothing, or stray lines that make no face.
    assert "holds no mesh" in records["odd_noise"]["error"] or "has no faces" in records["odd_noise"]["error"]
    empty = records["odd_empty"]["error"]  # 5.x: Blender cannot map a 0-byte file; 4.2 reads nothing from it
    assert "'empty.obj'" in empty and ("could not be imported" in empty or "holds no mesh" in empty)
    assert "could not be imported" in records["odd_text"]["error"] and "glTF" in records["odd_text"]["error"]
    # Nothing outside OUT, no folder for a failed asset, the object called '../../x' named safely.
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in", "job.toml", "out"]
    assert sorted(p.name for p in out.iterdir()) == ["a_chair", "b_chair", "odd_escape", "odd_ring__n_code",
                                                     "report.html", "report.json"]
    assert all(path.resolve().is_relative_to(out.resolve()) for path in out.rglob("*"))
    assert not [p for p in out.rglob("*") if p.name.startswith(".")]
    mask = os.umask(0o022)
    os.umask(mask)
    modes = {oct(path.stat().st_mode & 0o777) for path in out.rglob("*") if path.is_file()}
    assert modes == {oct(0o666 & ~mask)}  # the usual permissions, not a temporary file's private ones
    # The override baked marble into the can alone; its .glb carries the maps inside it.
    assert not list((out / "a_chair").glob("*marble*"))
    glb = _glb_json(out / "b_chair" / "b_chair.glb")
    assert len(glb["images"]) == 2 and all("bufferView" in image for image in glb["images"])
    (material,) = glb["materials"]
    assert "baseColorTexture" in material["pbrMetallicRoughness"] and "normalTexture" in material
    # The .blend finds its images beside it wherever the folder goes.
    moved = shutil.copytree(out / "b_chair", tmp_path / "elsewhere")
    shutil.rmtree(out / "b_chair")
    probe = ("import bpy, sys\nbpy.ops.wm.open_mainfile(filepath=sys.argv[1], load_ui=False, use_scripts=False)\n"
             "for image in bpy.data.images:\n    if image.source == 'FILE':\n"
             "        print('IMAGE', image.filepath, image.size[0], image.has_data or image.pixels[0] is not None)\n")
    opened = subprocess.run([sys.executable, "-c", probe, str(moved / "b_chair.blend")], capture_output=True,
                            text=True, timeout=300)
    shown = [line.split() for line in opened.stdout.splitlines() if line.startswith("IMAGE")]
    assert sorted(name for _, name, _, _ in shown) == ["//b_chair_marble_color.png", "//b_chair_marble_normal.png"]
    assert all(size == "32" for _, _, size, _ in shown), opened.stdout + opened.stderr[-2000:]


def test_job_file_mistakes_stop_the_run_before_any_asset(tmp_path):
    for text, says in (("resolution = 64\nmapping = 'SQUARE'\n", "line 2: 'mapping' takes one of"),
                       ("[[textures]]\nname = 'WOOD'\nrings = -3\n", "line 3: texture WOOD"),
                       ("colour = 'red'\n", "line 1: unknown key 'colour'")):
        job = tmp_path / "job.toml"
        job.write_text(text)
        done = _batch(SAMPLES / "crate.obj", "--job", job, "--out", tmp_path / "out")
        assert done.returncode == 2 and says in done.stderr and "Traceback" not in done.stderr, done.stderr
        assert not (tmp_path / "out").exists()
    missing = _batch(SAMPLES / "crate.obj", "--job", tmp_path / "nowhere.toml", "--out", tmp_path / "out")
    assert missing.returncode == 2 and "Could not read the job file" in missing.stderr


def _heavy_job(tmp_path) -> Path:
    """A job whose monkey bakes for minutes (4096 texels a side, 16 samples each); the crate is quick."""
    job = tmp_path / "job.toml"
    job.write_text('mapping = "CUBE"\npreview = 0\noutputs = ["MESH"]\n[[override]]\nmatch = "monkey.obj"\n'
                   'mapping = "ATLAS"\nresolution = 4096\nsupersampling = 4\n[[override.textures]]\nname = "MARBLE"\n')
    return job


def test_a_hung_asset_is_stopped_at_the_timeout_and_the_others_complete(tmp_path):
    out = tmp_path / "out"
    done = _batch(SAMPLES / "monkey.obj", SAMPLES / "crate.obj", "--job", _heavy_job(tmp_path), "--timeout", "6",
                  "--out", out, "--workers", "2")
    assert done.returncode == 1, done.stdout + done.stderr
    records = _statuses(out)
    assert records["crate"]["status"] == "ok"
    assert records["monkey"]["status"] == "failed" and "longer than the timeout of 6 s" in records["monkey"]["error"]
    assert 6 <= records["monkey"]["seconds"] < 30
    assert not (out / "monkey").exists() or not [p for p in (out / "monkey").rglob("*")]


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="signals the Linux way")
def test_a_crashing_blender_fails_its_asset_alone(tmp_path):
    """A segmentation fault in one asset's Blender (sent to it while it bakes): that asset fails saying
    Blender crashed and in which stage; the other asset is done."""
    temporary = tmp_path / "tmp"
    temporary.mkdir()
    out = tmp_path / "out"
    run = subprocess.Popen([*BATCH, str(SAMPLES / "monkey.obj"), str(SAMPLES / "crate.obj"), "--job",
                            str(_heavy_job(tmp_path)), "--out", str(out), "--workers", "2"], cwd=ROOT,
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                           env={**os.environ, "TMPDIR": str(temporary)})
    try:
        deadline = time.monotonic() + 120
        victim = None
        while victim is None and time.monotonic() < deadline:
            for folder in temporary.glob("textury-run-*/textury-asset-*"):
                task = folder / "task.json"
                messages = folder / "messages.jsonl"
                if (task.is_file() and '"id": "monkey"' in task.read_text() and messages.is_file()
                        and "bake marble" in messages.read_text() and (folder / "worker.pid").is_file()):
                    victim = int((folder / "worker.pid").read_text())
            time.sleep(0.05)
        assert victim is not None, "the monkey's bake never started"
        os.kill(victim, signal.SIGSEGV)
        output = run.communicate(timeout=300)[0]
    finally:
        if run.poll() is None:
            run.kill()
    assert run.returncode == 1, output
    records = _statuses(out)
    assert records["crate"]["status"] == "ok"
    assert records["monkey"]["error"] == "Blender crashed (SIGSEGV) while working on it (in its stage 'bake marble')"
    assert "Traceback" not in output


def test_a_bake_beyond_the_memory_allowed_is_refused_for_its_asset_alone(tmp_path):
    """--memory: the job's bakes share it (each of the workers' assets its part); the crate's 2048-texel
    bake needs more than 50 MiB and fails with the usual message; the can, with nothing to bake, is done."""
    job = tmp_path / "job.toml"
    job.write_text('preview = 0\noutputs = ["MESH"]\n[[override]]\nmatch = "crate.obj"\nmapping = "CUBE"\n'
                   'resolution = 2048\n[[override.textures]]\nname = "WOOD"\n')
    out = tmp_path / "out"
    done = _batch(SAMPLES / "crate.obj", SAMPLES / "can.obj", "--job", job, "--memory", "0.05", "--workers", "1",
                  "--out", out)
    assert done.returncode == 1, done.stdout + done.stderr
    records = _statuses(out)
    assert records["can"]["status"] == "ok"
    assert "A 2048 x 2048 bake needs about" in records["crate"]["error"]
    assert "choose a smaller resolution" in records["crate"]["error"] and not (out / "crate").exists()


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def test_a_job_on_dask_survives_a_worker_killed_while_it_works(tmp_path):
    """A scheduler and two workers on 127.0.0.1; the job through --scheduler; the worker running an asset
    is killed (with its whole process group) in the middle of it: the scheduler runs that asset again on
    the other worker and every asset completes."""
    pytest.importorskip("distributed")
    dask = Path(sys.executable).parent / "dask"
    port = _free_port()
    started = []

    def start(command, env=None):
        process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                   start_new_session=True, env=env)
        started.append(process)
        return process

    try:
        start([str(dask), "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"])
        homes = []
        for index in range(2):
            home = tmp_path / f"worker{index}"
            home.mkdir()
            homes.append(home)
            start([str(dask), "worker", f"tcp://127.0.0.1:{port}", "--nthreads", "1", "--nworkers", "1",
                   "--no-dashboard", "--name", f"w{index}", "--host", "127.0.0.1"],
                  env={**os.environ, "TMPDIR": str(home)})
        out = tmp_path / "out"
        inputs = [SAMPLES / f"{name}.obj" for name in ("monkey", "crate", "can", "ring")]
        run = subprocess.Popen([*BATCH, *map(str, inputs), "--scheduler", f"tcp://127.0.0.1:{port}", "--out",
                                str(out), "--mapping", "ATLAS", "--bake", "WOOD", "--resolution", "512",
                                "--preview", "0", "--outputs", "MESH", "--json"], cwd=ROOT,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        deadline = time.monotonic() + 180
        killed = None
        while killed is None and time.monotonic() < deadline and run.poll() is None:
            for index, home in enumerate(homes):
                if any("bake wood" in (folder / "messages.jsonl").read_text()
                       for folder in home.glob("textury-run-*/textury-asset-*")
                       if (folder / "messages.jsonl").is_file()):
                    os.killpg(started[1 + index].pid, signal.SIGKILL)
                    killed = index
                    break
            time.sleep(0.05)
        assert killed is not None, "no worker was seen working"
        stdout, stderr = run.communicate(timeout=400)
        assert run.returncode == 0, stdout[-3000:] + stderr[-3000:]
        events = [json.loads(line) for line in stdout.splitlines()]
        assert events[-1]["event"] == "job" and events[-1]["ok"] == 4 and events[-1]["failed"] == 0
        # The workers' stages reach the job's event stream; nothing went wrong on the way.
        assert {e["id"] for e in events if e["status"] == "stage" and e["stage"] == "bake wood"} == {
            "monkey", "crate", "can", "ring"}
        assert "Traceback" not in stderr, stderr[-3000:]
        for name in ("monkey", "crate", "can", "ring"):
            assert (out / name / f"{name}.obj").is_file() and (out / name / f"{name}_wood_color.png").is_file()
        assert not [p for p in out.rglob("*") if p.name.startswith(".")]
    finally:
        for process in started:
            try:
                os.killpg(process.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            process.wait()


def test_the_html_report_opens_in_a_browser_with_a_thumbnail_per_asset(tmp_path):
    browser = next((shutil.which(name) for name in ("chromium", "chromium-browser", "google-chrome")
                    if shutil.which(name)), None)
    out = tmp_path / "out"
    broken = tmp_path / "broken.obj"
    broken.write_bytes(bytes(range(256)) * 2)
    done = _batch(SAMPLES / "crate.obj", SAMPLES / "can.obj", broken, "--mapping", "AUTO", "--preview", "32",
                  "--outputs", "MESH,PREVIEW", "--out", out)
    assert done.returncode == 1
    page = (out / "report.html").read_text()
    assert page.count("class='thumbnail'") == 3 and "holds no mesh" in page
    assert "http://" not in page and "https://" not in page  # self-contained
    if browser is None:
        pytest.skip("no Chromium on PATH: the HTML report was checked as text but not opened in a browser")
    dom = subprocess.run([browser, "--headless", "--no-sandbox", "--disable-gpu", "--virtual-time-budget=10000",
                          "--dump-dom", (out / "report.html").as_uri()], capture_output=True, text=True, timeout=120)
    assert dom.returncode == 0, dom.stderr[-2000:]
    assert 'data-assets="3"' in dom.stdout and 'data-thumbnails-shown="3"' in dom.stdout, dom.stdout[:3000]
    assert "data-script-errors" not in dom.stdout  # the page's own script ran without an error


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="a pseudo-terminal the Linux way")
def test_people_at_a_terminal_get_a_progress_bar_stage_lines_and_a_summary_table(tmp_path):
    import fcntl  # noqa: PLC0415
    import pty  # noqa: PLC0415
    import termios  # noqa: PLC0415

    primary, secondary = pty.openpty()
    fcntl.ioctl(secondary, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 120, 0, 0))  # a terminal's size
    run = subprocess.Popen([*BATCH, str(SAMPLES / "crate.obj"), str(SAMPLES / "can.obj"), "--mapping", "CUBE",
                            "--preview", "0", "--outputs", "MESH", "--out", str(tmp_path / "out")], cwd=ROOT,
                           stdout=subprocess.PIPE, stderr=secondary, text=True)
    os.close(secondary)
    drawn = b""
    while True:
        try:
            chunk = os.read(primary, 4096)
        except OSError:  # the batch has closed its end
            break
        if not chunk:
            break
        drawn += chunk
    os.close(primary)
    stdout = run.communicate(timeout=300)[0]
    assert run.returncode == 0, stdout
    bar = drawn.decode(errors="replace")
    assert "2/2" in bar and "ok=2" in bar and "failed=0" in bar and "running=" in bar, bar[-2000:]
    assert "  crate: map" in stdout and "  can: export" in stdout  # a line per stage
    table = stdout[stdout.index("asset "):]
    assert "status" in table and "seconds" in table and "\ncan " in table and "\ncrate " in table


NODE_BLEND = (
    "import bpy, sys\n"
    "bpy.ops.wm.read_factory_settings(use_empty=True)\n"
    "bpy.ops.mesh.primitive_plane_add(size=2.0)\n"
    "obj = bpy.context.active_object\n"
    "obj.name = 'Tile'\n"
    "material = bpy.data.materials.new('Painted')\n"
    "material.use_nodes = True\n"
    "obj.data.materials.append(material)\n"
    "tree = material.node_tree\n"
    "bsdf = next(n for n in tree.nodes if n.type == 'BSDF_PRINCIPLED')\n"
    "source = tree.nodes.new('ShaderNodeTexGradient' if sys.argv[2] == 'good' else 'ShaderNodeTexVoronoi')\n"
    "if sys.argv[2] != 'good':\n"
    "    source.voronoi_dimensions = '1D'\n"
    "tree.links.new(source.outputs['Color'], bsdf.inputs['Base Color'])\n"
    "noise = tree.nodes.new('ShaderNodeTexNoise')\n"
    "tree.links.new(noise.outputs['Fac'], bsdf.inputs['Roughness'])\n"
    "bpy.ops.wm.save_as_mainfile(filepath=sys.argv[1])\n"
)


def test_a_job_bakes_the_assets_own_materials(tmp_path):
    """bake_material in a job: a .blend whose material is made of nodes Textury evaluates gets one map per
    input it feeds, named after the asset, and its .glb carries them; one with a 1D Voronoi fails,
    naming the node and the input."""
    inputs = tmp_path / "in"
    inputs.mkdir()
    for name in ("good", "wavy"):
        made = subprocess.run([sys.executable, "-c", NODE_BLEND, str(inputs / f"{name}.blend"), name],
                              capture_output=True, text=True, timeout=300)
        assert (inputs / f"{name}.blend").is_file(), made.stderr[-2000:]
    job = tmp_path / "job.toml"
    job.write_text('mapping = "PLANAR"\nbake_material = true\nresolution = 32\npreview = 0\n'
                   'outputs = ["GLB", "BLEND"]\n')
    out = tmp_path / "out"
    done = _batch(inputs, "--job", job, "--out", out)
    assert done.returncode == 1, done.stdout + done.stderr
    records = _statuses(out)
    assert records["good"]["status"] == "ok", records["good"]
    assert sorted(p.name for p in (out / "good").glob("*.png")) == ["good_Painted_base_color.png",
                                                                     "good_Painted_roughness.png"]
    glb = _glb_json(out / "good" / "good.glb")
    assert len(glb["images"]) == 2
    assert "Base Color is fed by 'Voronoi Texture' (TexVoronoi)" in records["wavy"]["error"]
