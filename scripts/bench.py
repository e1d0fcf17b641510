# SPDX-License-Identifier: GPL-3.0-or-later
"""Benchmarks, side by side with the tool a user would pick instead: ``python scripts/bench.py SUITE``.

Each suite times Textury and the alternative in the same run, several repetitions each, and prints the
median, the spread (fastest to slowest) and the ratio ours / theirs (below 1: Textury is faster). Results
go to benchmarks/results.json (one entry per suite, replaced when the suite runs again).

Suites:
  meshio   mesh data through the attribute API (what Textury uses) against the per-element
           ``mesh.vertices`` / ``mesh.loops`` / ``uv_layers`` paths, on a mesh of 1 M faces.
  mapping  ``textury.map_uv`` (read, compute, seam and pole repair, write) against Blender's
           ``uv.cylinder_project`` / ``sphere_project`` / ``cube_project`` on all faces of 1 M faces,
           plus the peak memory of Textury's mapping against the mesh's corner data.
  unwrap   ``textury.map_uv`` Atlas (Fast: projection charts; Balanced: xatlas) against
           ``uv.smart_project`` on the monkey subdivided to 126 k faces, and Unfold on a finely divided
           cone against ``uv.unwrap``; with the L2 stretch each achieves; with ``--corpus DIR`` the
           corpus suite's real meshes too.
  bake     ``bake_texture(..., 'FBM', octaves 6)`` on the globe sample at 2048 x 2048 (rasterising and
           padding included) against Cycles baking the equivalent Noise Texture into Emission, at 1 sample
           and, with 2 x 2 supersampling, against 16 samples; plus peak memory at 4096 x 4096.
  corpus   every real mesh of ``--corpus DIR`` (default tests/corpus): the Fast atlas and Auto against
           Smart UV Project, in turns, with each one's usage of the square (Smart UV Project's also with
           the Fast atlas's padding), L2 stretch and cleanliness.
  memory   a whole bake's peak resident memory at 2048, 4096 and 8192 texels a side against the estimate
           the memory check uses.
  budget   Auto's time against its 20 s budget on a UV sphere of 2 M faces.
  envmap   a cube map of 6 x 512^2 to an equirectangular 2048 x 1024 map against py360convert (and each
           one's PSNR against Cycles' own panorama); building the cube with Cycles against one panorama.
  hypertexture  the fur hypertexture's density round the globe on 256^3 voxels against Geometry Nodes'
           Volume Cube with a noise density; the peak memory of a 512^3 bake.
  material the typical node material (noise, ramp, Voronoi bump, map range) on the globe at 2048 x 2048:
           its three maps by Textury against Cycles' three one-sample bakes; identical output run to run.
  batch    the sample job and a corpus job with 2 workers against 1 worker (this machine's 2 cores), and
           each asset's overhead (process start, Blender's import, an empty scene) beside its work.
  bump     normal maps on the globe at 2048 x 2048: marble (with its colour, one pass) and a height image
           against Cycles' NORMAL bakes of the Bump node; one pass against Cycles' colour and normal bakes
           in a row; peak memory at 4096 x 4096 with every channel.
"""

import argparse
import json
import platform
import statistics
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results.json"


def measure(function, repeat: int) -> dict:
    """Run ``function`` ``repeat`` times; ``returns`` median, fastest and slowest seconds."""
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return _summary_of(times)


def _summary_of(times: list[float]) -> dict:
    return {"median": statistics.median(times), "min": min(times), "max": max(times), "runs": len(times)}


def row(case: str, ours: dict, theirs: dict, alternative: str, **extra) -> dict:
    return {"case": case, "ours": ours, "theirs": theirs, "alternative": alternative,
            "ratio": ours["median"] / theirs["median"], **extra}


def print_table(suite: str, rows: list[dict]) -> None:
    print(f"\n== {suite}")
    header = f"{'case':<34} {'Textury (s)':>22} {'alternative (s)':>22} {'ours/theirs':>11}  alternative"
    print(header)
    print("-" * len(header))
    for entry in rows:
        ours, theirs = entry["ours"], entry["theirs"]
        spread_ours = f"{ours['median']:.4f} [{ours['min']:.4f}-{ours['max']:.4f}]"
        spread_theirs = f"{theirs['median']:.4f} [{theirs['min']:.4f}-{theirs['max']:.4f}]"
        print(f"{entry['case']:<34} {spread_ours:>22} {spread_theirs:>22} {entry['ratio']:>11.2f}  "
              f"{entry['alternative']}")
        for key, value in entry.items():
            if key.startswith(("memory", "l2", "usage", "clean", "ratio_auto", "ratio_from", "psnr", "speedup",
                               "overhead", "identical")):
                print(f"{'':<34} {key}: {value}")


def big_sphere(faces: int):
    """A UV sphere of about ``faces`` faces as a Blender object, built in well under a second."""
    import bpy  # noqa: PLC0415

    from addon.blender import mesh_io  # noqa: PLC0415
    from addon.core import shapes  # noqa: PLC0415

    side = int(round(faces ** 0.5))
    arrays = shapes.uv_sphere(side, side)
    mesh = mesh_io.new_mesh("BenchSphere", arrays.positions, arrays.corner_vert, arrays.face_start)
    mesh.uv_layers.new(name="UVMap")
    obj = bpy.data.objects.new("BenchSphere", mesh)
    bpy.context.scene.collection.objects.link(obj)
    for other in bpy.context.view_layer.objects:
        other.select_set(False)
    obj.select_set(True)
    bpy.context.view_layer.objects.active = obj
    return obj


def corner_data_bytes(mesh) -> int:
    """Bytes of all the mesh's per-corner attributes (corner vertex and edge indices, UV maps...)."""
    sizes = {"INT": 4, "FLOAT": 4, "FLOAT2": 8, "FLOAT_VECTOR": 12, "BOOLEAN": 1, "FLOAT_COLOR": 16,
             "BYTE_COLOR": 4, "INT32_2D": 8, "INT8": 1}
    return sum(sizes.get(a.data_type, 4) * len(mesh.loops) for a in mesh.attributes if a.domain == "CORNER")


def suite_meshio(repeat: int, faces: int) -> list[dict]:
    obj = big_sphere(faces)
    mesh = obj.data
    n_vert, n_corner = len(mesh.vertices), len(mesh.loops)
    positions = np.empty(n_vert * 3, dtype=np.float32)
    corner_vert = np.empty(n_corner, dtype=np.int32)
    uv = np.random.default_rng(0).random(n_corner * 2).astype(np.float32)
    rows = []
    rows.append(row(
        "read positions",
        measure(lambda: mesh.attributes["position"].data.foreach_get("vector", positions), repeat),
        measure(lambda: mesh.vertices.foreach_get("co", positions), repeat),
        "mesh.vertices.foreach_get('co')"))
    rows.append(row(
        "read corner vertices",
        measure(lambda: mesh.attributes[".corner_vert"].data.foreach_get("value", corner_vert), repeat),
        measure(lambda: mesh.loops.foreach_get("vertex_index", corner_vert), repeat),
        "mesh.loops.foreach_get('vertex_index')"))
    rows.append(row(
        "write UV layer",
        measure(lambda: mesh.attributes["UVMap"].data.foreach_set("vector", uv), repeat),
        measure(lambda: mesh.uv_layers["UVMap"].data.foreach_set("uv", uv), repeat),
        "uv_layers[...].data.foreach_set('uv')"))
    rows.append(row(
        "read UV layer",
        measure(lambda: mesh.attributes["UVMap"].data.foreach_get("vector", uv), repeat),
        measure(lambda: mesh.uv_layers["UVMap"].data.foreach_get("uv", uv), repeat),
        "uv_layers[...].data.foreach_get('uv')"))
    for entry in rows:
        entry["faces"] = len(mesh.polygons)
    return rows


def _peak_mapping_memory(obj, kind: str) -> int:
    """Peak bytes NumPy allocates while Textury reads, maps and writes (tracemalloc sees NumPy's heap)."""
    from addon.blender import mesh_io  # noqa: PLC0415
    from addon.core.uv import mapping  # noqa: PLC0415

    tracemalloc.start()
    arrays = mesh_io.read_mesh(obj.data, normals=kind in ("CUBE", "CYLINDRICAL"))
    uv, _ = mapping.map_mesh(arrays, mapping.MappingOptions(mapping=kind))
    mesh_io.write_uv(obj.data, "Bench", uv)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return peak


def suite_mapping(repeat: int, faces: int) -> list[dict]:
    import bpy  # noqa: PLC0415

    import addon  # noqa: PLC0415

    addon.register()
    try:
        obj = big_sphere(faces)
        bpy.ops.textury.map_uv(mapping="PLANAR", uv_layer="Bench")  # create the layer outside the timing
        blender_ops = {"CYLINDRICAL": "cylinder_project", "SPHERICAL": "sphere_project", "CUBE": "cube_project"}
        rows = []
        for kind, operator_name in blender_ops.items():
            ours = measure(lambda kind=kind: bpy.ops.textury.map_uv(mapping=kind, uv_layer="Bench"), repeat)
            peak = _peak_mapping_memory(obj, kind)
            bpy.ops.object.mode_set(mode="EDIT")
            bpy.ops.mesh.select_all(action="SELECT")
            operator = getattr(bpy.ops.uv, operator_name)
            arguments = {} if kind == "CUBE" else {"direction": "ALIGN_TO_OBJECT"}
            theirs = measure(lambda operator=operator, arguments=arguments: operator(**arguments), repeat)
            bpy.ops.object.mode_set(mode="OBJECT")
            corner_data = corner_data_bytes(obj.data)
            own_corners = len(obj.data.loops) * (4 + 8)  # corner vertex index + the UV map written
            rows.append(row(
                f"{kind.lower()} mapping", ours, theirs, f"bpy.ops.uv.{operator_name} (Edit Mode, all faces)",
                faces=len(obj.data.polygons),
                memory_peak_mib=round(peak / 2**20, 1),
                memory_vs_corner_data=round(peak / corner_data, 2),
                memory_vs_corner_index_and_uv=round(peak / own_corners, 2),
            ))
        return rows
    finally:
        addon.unregister()


def _globe_arrays():
    """The globe sample's triangles in object space and its own UV map (Blender's sphere unwrap)."""
    from addon.blender import baking, pipeline  # noqa: PLC0415

    (obj,) = pipeline.import_mesh_file(ROOT / "samples" / "globe.obj")
    return obj, baking.read_bake_input(obj, "")


def _cycles_noise_bake(obj, size: int, samples: int):
    """The equivalent Cycles set-up: Object coordinates -> Noise Texture (Detail 5, six octaves) -> Emission,
    baked with EMIT into an Image Texture node, margin 16. ``returns`` a function that runs the bake."""
    import bpy  # noqa: PLC0415

    scene = bpy.context.scene
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = samples
    scene.render.bake.margin = 16
    material = bpy.data.materials.new("Bench Noise")
    material.use_nodes = True
    tree = material.node_tree
    tree.nodes.clear()
    coordinates = tree.nodes.new("ShaderNodeTexCoord")
    noise = tree.nodes.new("ShaderNodeTexNoise")
    noise.inputs["Scale"].default_value = 5.0
    noise.inputs["Detail"].default_value = 5.0
    emission = tree.nodes.new("ShaderNodeEmission")
    output = tree.nodes.new("ShaderNodeOutputMaterial")
    tree.links.new(coordinates.outputs["Object"], noise.inputs["Vector"])
    tree.links.new(noise.outputs["Fac"], emission.inputs["Color"])
    tree.links.new(emission.outputs["Emission"], output.inputs["Surface"])
    target = tree.nodes.new("ShaderNodeTexImage")
    target.image = bpy.data.images.get("Bench Bake") or bpy.data.images.new("Bench Bake", size, size, float_buffer=True)
    tree.nodes.active = target
    obj.data.materials.clear()
    obj.data.materials.append(material)
    for other in bpy.context.view_layer.objects:
        other.select_set(other == obj)
    bpy.context.view_layer.objects.active = obj
    return lambda: bpy.ops.object.bake(type="EMIT", margin=16)


def suite_bake(repeat: int, faces: int) -> list[dict]:
    from addon.core.texture import bake  # noqa: PLC0415

    obj, source = _globe_arrays()
    size = 2048
    params = {"octaves": 6, "scale": 5.0}

    def ours(supersample):
        return lambda: bake.bake_texture(source.positions, source.triangles, source.triangle_uvs, "FBM", params,
                                         (size, size), supersample=supersample, margin=16)

    rows = []
    ours_plain = measure(ours(1), repeat)
    cycles_one = measure(_cycles_noise_bake(obj, size, 1), repeat)
    rows.append(row("fbm 6 octaves 2048^2, no anti-aliasing", ours_plain, cycles_one,
                    "Cycles EMIT bake of Noise Texture (Detail 5), 1 sample"))
    ours_aa = measure(ours(2), max(1, repeat // 2))
    cycles_sixteen = measure(_cycles_noise_bake(obj, size, 16), max(1, repeat // 2))
    rows.append(row("fbm 6 octaves 2048^2, 2x2 supersampling", ours_aa, cycles_sixteen,
                    "Cycles EMIT bake, 16 samples"))
    tracemalloc.start()
    bake.bake_texture(source.positions, source.triangles, source.triangle_uvs, "FBM", params, (4096, 4096),
                      margin=16)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    rows[0]["memory_peak_mib_at_4096"] = round(peak / 2**20, 1)
    return rows


def _in_edit_mode(obj, operator, repeat, **kwargs) -> dict:
    """Time a Blender UV operator in Edit Mode on every face (entering Edit Mode not counted)."""
    import bpy  # noqa: PLC0415

    _make_active(obj)
    bpy.ops.object.mode_set(mode="EDIT")
    bpy.ops.mesh.select_all(action="SELECT")
    try:
        return measure(lambda: operator(**kwargs), repeat)
    finally:
        bpy.ops.object.mode_set(mode="OBJECT")


def _smart_from_object_mode(obj) -> None:
    """Smart UV Project from Object Mode, as a script runs it: into Edit Mode, every face selected, the
    projection, back to Object Mode (which writes the UVs into the mesh)."""
    import bpy  # noqa: PLC0415

    _make_active(obj)
    bpy.ops.object.mode_set(mode="EDIT")
    bpy.ops.mesh.select_all(action="SELECT")
    bpy.ops.uv.smart_project()
    bpy.ops.object.mode_set(mode="OBJECT")


def _make_active(obj) -> None:
    import bpy  # noqa: PLC0415

    bpy.context.view_layer.update()  # an object linked just now gets its place in the view layer
    for other in bpy.context.view_layer.objects:
        other.select_set(other == obj)
    bpy.context.view_layer.objects.active = obj


def _l2(obj) -> float:
    from addon.blender import mesh_io  # noqa: PLC0415
    from addon.core.uv import distortion  # noqa: PLC0415

    arrays = mesh_io.read_mesh(obj.data)
    uv = mesh_io.read_uv(obj.data, obj.data.uv_layers.active.name)
    # L2 stretch alone: the overlap search (0: not looked for) would only add time.
    return distortion.measure(arrays.positions, arrays.corner_vert, arrays.face_start, uv, 0).summary().l2


def suite_unwrap(repeat: int, faces: int) -> list[dict]:
    """The Atlas mapping (``textury.map_uv``: read, compute, write; each preset) against Smart UV Project on
    the monkey subdivided to over 100 k faces; unfolding of a finely divided cone against Unwrap. Distortion
    is Sander's L2 stretch. xatlas's presets run once (they take seconds), everything else ``repeat``
    times; Unwrap on the cone once (half a minute)."""
    import bpy  # noqa: PLC0415

    import addon  # noqa: PLC0415
    from addon.blender import mesh_io  # noqa: PLC0415
    from addon.core import shapes  # noqa: PLC0415

    addon.register()
    try:
        bpy.ops.mesh.primitive_monkey_add()
        monkey = bpy.context.active_object
        modifier = monkey.modifiers.new("Subdivision", "SUBSURF")
        modifier.levels = 4
        bpy.ops.object.modifier_apply(modifier=modifier.name)
        monkey.data.uv_layers.new(name="UVMap")
        rows = []
        # Fast and Smart UV Project take about as long, so they take turns, run after run: a slow spell of
        # the machine then touches both alike.
        fast_times, smart_times = [], []
        for _ in range(repeat):
            _make_active(monkey)
            fast_times.append(measure(lambda: bpy.ops.textury.map_uv(
                mapping="ATLAS", unwrap_preset="FAST", uv_layer="UVMap"), 1)["median"])
            smart_times.append(_in_edit_mode(monkey, bpy.ops.uv.smart_project, 1)["median"])
        smart_l2 = _l2(monkey)
        smart = _summary_of(smart_times)
        faces_text = f"monkey {len(monkey.data.polygons)} faces"
        _make_active(monkey)
        bpy.ops.textury.map_uv(mapping="ATLAS", unwrap_preset="FAST", uv_layer="UVMap")  # its layout, for L2
        rows.append(row(f"atlas fast (projection charts), {faces_text}", _summary_of(fast_times), smart,
                        "uv.smart_project", l2_ours=round(_l2(monkey), 4), l2_theirs=round(smart_l2, 4)))
        balanced = measure(lambda: bpy.ops.textury.map_uv(mapping="ATLAS", unwrap_preset="BALANCED",
                                                          uv_layer="UVMap"), 1)
        rows.append(row(f"atlas balanced (xatlas), {faces_text}", balanced, smart, "uv.smart_project",
                        l2_ours=round(_l2(monkey), 4), l2_theirs=round(smart_l2, 4)))
        side = int(round(faces ** 0.5))
        arrays_cone = shapes.cone(side, side)
        cone_mesh = mesh_io.new_mesh("BenchCone", arrays_cone.positions, arrays_cone.corner_vert,
                                     arrays_cone.face_start)
        cone = bpy.data.objects.new("BenchCone", cone_mesh)
        bpy.context.scene.collection.objects.link(cone)
        cone.data.uv_layers.new(name="UVMap")
        _make_active(cone)
        ours = measure(lambda: bpy.ops.textury.map_uv(mapping="UNFOLD", uv_layer="UVMap"), repeat)
        ours_l2 = _l2(cone)
        theirs = _in_edit_mode(cone, bpy.ops.uv.unwrap, 1)
        rows.append(row(f"unfold, cone {len(cone.data.polygons)} faces", ours, theirs, "uv.unwrap",
                        l2_ours=round(ours_l2, 6), l2_theirs=round(_l2(cone), 6)))
        return rows
    finally:
        addon.unregister()


def _import_largest(path):
    """The largest mesh object of a corpus file, imported as the batch pipeline imports it, selected."""
    import bpy  # noqa: PLC0415

    from addon.blender import pipeline  # noqa: PLC0415

    bpy.ops.wm.read_factory_settings(use_empty=True)
    obj = max(pipeline.import_mesh_file(path), key=lambda o: len(o.data.polygons))
    _make_active(obj)
    return obj


def _layout_facts(obj, layer) -> dict:
    """L2 stretch, the square's usage and whether the layout is clean (the product's exact check)."""
    from addon.blender import mesh_io  # noqa: PLC0415
    from addon.core.uv import distortion  # noqa: PLC0415

    arrays = mesh_io.read_mesh(obj.data, edges=True)
    summary = distortion.measure(arrays.positions, arrays.corner_vert, arrays.face_start,
                                 mesh_io.read_uv(obj.data, layer), mesh_edges=arrays.mesh_edges(),
                                 triangles=arrays.triangles()).summary()
    return {"l2": round(summary.l2, 4), "usage": round(summary.usage, 3), "clean": summary.clean,
            "overlapping": summary.overlapping, "flipped": summary.flipped, "collapsed": summary.degenerate}


def suite_corpus(repeat: int, faces: int, corpus: Path | None = None) -> list[dict]:
    """Every mesh of the corpus (``--corpus DIR``, default tests/corpus): the Atlas mapping's Fast preset
    and Auto, whole operator, against Smart UV Project, taking turns run after run; each row gives the ratio,
    the square's usage and L2 stretch of both, and whether each layout is clean. A last row sums up the
    median and the worst ratios."""
    import bpy  # noqa: PLC0415

    import addon  # noqa: PLC0415

    folder = Path(corpus) if corpus else ROOT / "tests" / "corpus"
    paths = sorted(p for p in folder.iterdir() if p.suffix.lower() in (".obj", ".glb", ".gltf"))
    addon.register()
    rows = []
    try:
        for path in paths:
            obj = _import_largest(path)
            layers = obj.data.uv_layers
            for name in ("Smart", "Fast", "Auto"):
                layers.new(name=name)
            fast, smart, automatic, from_object = [], [], [], []
            for _ in range(repeat):
                _make_active(obj)
                fast.append(measure(lambda: bpy.ops.textury.map_uv(mapping="ATLAS", unwrap_preset="FAST",
                                                                   uv_layer="Fast"), 1)["median"])
                automatic.append(measure(lambda: bpy.ops.textury.map_uv(mapping="AUTO", uv_layer="Auto"), 1)["median"])
                layers.active = layers["Smart"]
                smart.append(_in_edit_mode(obj, bpy.ops.uv.smart_project, 1)["median"])
                from_object.append(measure(lambda o=obj: _smart_from_object_mode(o), 1)["median"])
            theirs = _summary_of(smart)
            facts = {f"{key}_fast": value for key, value in _layout_facts(obj, "Fast").items()}
            facts.update({f"{key}_smart": value for key, value in _layout_facts(obj, "Smart").items()})
            facts.update({f"{key}_auto": value for key, value in _layout_facts(obj, "Auto").items()})
            # Smart UV Project's default margin is none; with the Fast atlas's own padding (2 texels at
            # 1024, as a fraction of the square) its usage is also given, for a like-for-like view.
            layers.new(name="SmartPadded")
            layers.active = layers["SmartPadded"]
            _in_edit_mode(obj, bpy.ops.uv.smart_project, 1, island_margin=2 / 1024, margin_method="FRACTION")
            facts["usage_smart_padded"] = _layout_facts(obj, "SmartPadded")["usage"]
            entry = row(f"atlas fast, {path.stem} {len(obj.data.polygons)} faces", _summary_of(fast), theirs,
                        "uv.smart_project", **facts)
            entry["auto"] = _summary_of(automatic)
            entry["ratio_auto"] = entry["auto"]["median"] / theirs["median"]
            # What a script or a pipeline pays for Smart UV Project's layout in the mesh: into Edit Mode,
            # every face selected, the projection, and back (the UVs reach the mesh only then).
            entry["smart_from_object_mode"] = _summary_of(from_object)
            entry["ratio_from_object_mode"] = entry["ours"]["median"] / entry["smart_from_object_mode"]["median"]
            entry["ratio_auto_from_object_mode"] = entry["auto"]["median"] / entry["smart_from_object_mode"]["median"]
            rows.append(entry)
    finally:
        addon.unregister()
    ratios = [r["ratio"] for r in rows]
    autos = [r["ratio_auto"] for r in rows]
    from_object = [r["ratio_from_object_mode"] for r in rows]
    autos_from_object = [r["ratio_auto_from_object_mode"] for r in rows]
    fuller = sum(r["usage_fast"] >= r["usage_smart"] for r in rows)
    fuller_padded = sum(r["usage_fast"] >= r["usage_smart_padded"] for r in rows)
    print(f"\ncorpus: Fast / Smart UV Project median {statistics.median(ratios):.2f}, worst {max(ratios):.2f}; "
          f"Auto / Smart UV Project median {statistics.median(autos):.2f}, worst {max(autos):.2f}; "
          f"Fast uses at least Smart UV Project's share of the square on {fuller} of {len(rows)} meshes "
          f"({fuller_padded} against Smart UV Project with the same padding)")
    print(f"corpus, Smart UV Project from Object Mode (Edit Mode in and out counted): Fast median "
          f"{statistics.median(from_object):.2f}, worst {max(from_object):.2f}; Auto median "
          f"{statistics.median(autos_from_object):.2f}, worst {max(autos_from_object):.2f}")
    return rows


def _peak_in_child(code: str) -> int:
    """The peak resident memory a fresh Python process reaches running ``code`` above where it started."""
    import subprocess  # noqa: PLC0415

    script = ("import resource, sys\n"
              "def rss():\n"
              "    for line in open('/proc/self/status'):\n"
              "        if line.startswith('VmRSS'): return int(line.split()[1]) * 1024\n"
              f"{code}\n")
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, cwd=ROOT, check=True)
    return int(done.stdout.strip().splitlines()[-1])


def suite_memory(repeat: int, faces: int) -> list[dict]:
    """The peak memory of a whole bake (the kernel and the PNG files it writes), measured as the process's
    peak resident memory above where it started, at 2048, 4096 and 8192 texels a side, against the
    estimate the memory check uses before any bake starts. Linux (reads /proc)."""
    from addon.core.texture import bake  # noqa: PLC0415

    rows = []
    for side in (2048, 4096, 8192):
        code = (
            "import numpy as np\n"
            "from pathlib import Path\n"
            "import tempfile\n"
            "from addon.core import meshdata, shapes\n"
            "from addon.core.uv import mapping\n"
            "from addon.blender import baking\n"
            "m = shapes.uv_sphere(64, 32)\n"
            "uv, _ = mapping.map_mesh(m, mapping.MappingOptions(mapping='SPHERICAL'))\n"
            "tri = meshdata.fan_triangles(m.face_start, m.n_corners)\n"
            "source = baking.BakeInput('s', m.positions, m.corner_vert[tri], uv[tri])\n"
            "base = rss()\n"
            "with tempfile.TemporaryDirectory() as out:\n"
            f"    baking.bake_frames(source, 'FBM', None, ({side}, {side}), 1, 16, [(None, 0.0)], Path(out), 'PNG8',"
            " ('COLOR', 'SPECULAR', 'ALPHA'))\n"
            "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024 - base)\n")
        peak = _peak_in_child(code)
        estimate = bake.memory_needed(side, side)
        rows.append({"case": f"bake {side}^2 peak memory", "ours": _summary_of([peak / 2**30]),
                     "theirs": _summary_of([estimate / 2**30]), "alternative": "the memory check's estimate (GiB)",
                     "ratio": peak / estimate, "memory_peak_gib": round(peak / 2**30, 2),
                     "memory_estimate_gib": round(estimate / 2**30, 2)})
    return rows


def suite_budget(repeat: int, faces: int) -> list[dict]:
    """Auto's time against its budget (20 s) on a UV sphere of ``--faces`` faces (2 M by default), the whole
    operator: the budget should hold within 10 %."""
    import bpy  # noqa: PLC0415

    import addon  # noqa: PLC0415

    addon.register()
    try:
        obj = big_sphere(max(faces, 2_000_000))
        budget = 20.0
        taken = measure(lambda: bpy.ops.textury.map_uv(mapping="AUTO", uv_layer="Budget", time_budget=budget), 1)
        return [row(f"auto on {len(obj.data.polygons)} faces, budget {budget:.0f} s", taken,
                    _summary_of([budget]), "its time budget")]
    finally:
        addon.unregister()


def _cycles_material(obj, name, height_of=None, colour_of=None):
    """A Cycles material on ``obj``: ``height_of(tree)`` into a Bump node (Distance 0.05) into the Principled
    BSDF's Normal, ``colour_of(tree)`` into an Emission; with the bake target node active."""
    import bpy  # noqa: PLC0415

    material = bpy.data.materials.new(name)
    if material.node_tree is None:
        material.use_nodes = True
    tree = material.node_tree
    tree.nodes.clear()
    output = tree.nodes.new("ShaderNodeOutputMaterial")
    if height_of is not None:
        bump = tree.nodes.new("ShaderNodeBump")
        bump.inputs["Distance"].default_value = 0.05
        bsdf = tree.nodes.new("ShaderNodeBsdfPrincipled")
        tree.links.new(height_of(tree), bump.inputs["Height"])
        tree.links.new(bump.outputs["Normal"], bsdf.inputs["Normal"])
        tree.links.new(bsdf.outputs["BSDF"], output.inputs["Surface"])
    else:
        emission = tree.nodes.new("ShaderNodeEmission")
        tree.links.new(colour_of(tree), emission.inputs["Color"])
        tree.links.new(emission.outputs["Emission"], output.inputs["Surface"])
    target = tree.nodes.new("ShaderNodeTexImage")
    target.image = bpy.data.images.get("Bench Bake") or bpy.data.images.new("Bench Bake", 2048, 2048,
                                                                           float_buffer=True)
    tree.nodes.active = target
    obj.data.materials.clear()
    obj.data.materials.append(material)
    return material


def _noise_of(tree):
    """Object coordinates -> Noise Texture (Detail 4: five octaves, as marble's default turbulence)."""
    coordinates = tree.nodes.new("ShaderNodeTexCoord")
    noise = tree.nodes.new("ShaderNodeTexNoise")
    noise.inputs["Scale"].default_value = 5.0
    noise.inputs["Detail"].default_value = 4.0
    tree.links.new(coordinates.outputs["Object"], noise.inputs["Vector"])
    return noise.outputs["Fac"]


def _cycles_bake(obj, material, kind):
    import bpy  # noqa: PLC0415

    scene = bpy.context.scene
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = 1
    obj.data.materials.clear()
    obj.data.materials.append(material)
    for other in bpy.context.view_layer.objects:
        other.select_set(other == obj)
    bpy.context.view_layer.objects.active = obj
    bpy.ops.object.bake(type=kind, margin=16, normal_space="TANGENT")


def suite_bump(repeat: int, faces: int) -> list[dict]:
    """Normal maps on the globe at 2048 x 2048 (rasterising and padding included, margin 16): marble
    (octaves 5) with its colour in one pass against Cycles' NORMAL bake of Noise Texture (Detail 4) through
    the Bump node, 1 sample; the same one pass against Cycles' colour bake and normal bake one after the
    other; a height image to a normal map against Cycles' NORMAL bake of that image through the Bump node;
    and the peak memory at 4096 x 4096 with every channel against the memory check's estimate."""
    import bpy  # noqa: PLC0415

    from addon.blender import baking  # noqa: PLC0415
    from addon.core.io import images  # noqa: PLC0415
    from addon.core.texture import bake, bump  # noqa: PLC0415

    obj, _ = _globe_arrays()
    source = baking.read_bake_input(obj, "", "TANGENT")
    normals = source.normal_bake(bump.BumpSettings(0.05, "TANGENT", "OPENGL"))
    size = 2048
    marble = {"octaves": 5}
    ours = measure(lambda: bake.bake_texture(source.positions, source.triangles, source.triangle_uvs, "MARBLE",
                                             marble, (size, size), margin=16, normals=normals), repeat)
    normal_material = _cycles_material(obj, "Bench Bump", height_of=_noise_of)
    colour_material = _cycles_material(obj, "Bench Colour", colour_of=_noise_of)
    cycles_normal = measure(lambda: _cycles_bake(obj, normal_material, "NORMAL"), repeat)
    both = measure(lambda: (_cycles_bake(obj, colour_material, "EMIT"), _cycles_bake(obj, normal_material, "NORMAL")),
                   max(1, repeat // 2))
    rows = [row("marble normal map (and colour) 2048^2", ours, cycles_normal,
                "Cycles NORMAL bake of Noise (Detail 4) through Bump, 1 sample"),
            row("marble colour + normal, one pass", ours, both, "Cycles EMIT bake then NORMAL bake")]
    import tempfile  # noqa: PLC0415

    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "height.exr"
        rows_, columns = np.mgrid[0:1024, 0:1024]
        height = 0.5 + 0.25 * np.sin(2 * np.pi * 8 * columns / 1024) * np.sin(2 * np.pi * 6 * rows_ / 1024)
        images.write_image(path, height[:, :, None].astype(np.float32), kind="data", bits="float")
        ours_image = measure(lambda: bake.bake_height_image(source.positions, source.triangles, source.triangle_uvs,
                                                            height, normals, (size, size), margin=16), repeat)

        def image_of(tree):
            texture = tree.nodes.new("ShaderNodeTexImage")
            texture.image = bpy.data.images.load(str(path), check_existing=True)
            texture.image.colorspace_settings.name = "Non-Color"
            return texture.outputs["Color"]

        image_material = _cycles_material(obj, "Bench Height", height_of=image_of)
        cycles_image = measure(lambda: _cycles_bake(obj, image_material, "NORMAL"), repeat)
    rows.append(row("height image to normal map 2048^2", ours_image, cycles_image,
                    "Cycles NORMAL bake of the image through Bump, 1 sample"))
    code = (
        "import numpy as np\n"
        "from pathlib import Path\n"
        "import tempfile\n"
        "from addon.core import meshdata, shapes\n"
        "from addon.core.texture import bump\n"
        "from addon.core.uv import mapping\n"
        "from addon.blender import baking\n"
        "m = shapes.uv_sphere(64, 32)\n"
        "uv, _ = mapping.map_mesh(m, mapping.MappingOptions(mapping='SPHERICAL'))\n"
        "tri = meshdata.fan_triangles(m.face_start, m.n_corners)\n"
        "n = len(tri)\n"
        "source = baking.BakeInput('s', m.positions, m.corner_vert[tri], uv[tri], np.tile([0, 0, 1.0], (n, 3, 1)),"
        " np.tile([1.0, 0, 0], (n, 3, 1)), np.ones((n, 3)))\n"
        "base = rss()\n"
        "with tempfile.TemporaryDirectory() as out:\n"
        "    baking.bake_frames(source, 'MARBLE', None, (4096, 4096), 1, 16, [(None, 0.0)], Path(out), 'PNG8',"
        " ('COLOR', 'SPECULAR', 'ALPHA', 'HEIGHT', 'NORMAL'), bump_settings=bump.BumpSettings())\n"
        "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024 - base)\n")
    peak = _peak_in_child(code)
    estimate = bake.memory_needed(4096, 4096, channels=len(bake.CHANNELS) + len(bake.NORMAL_CHANNELS))
    rows.append({"case": "every channel 4096^2 peak memory", "ours": _summary_of([peak / 2**30]),
                 "theirs": _summary_of([estimate / 2**30]), "alternative": "the memory check's estimate (GiB)",
                 "ratio": peak / estimate, "memory_peak_gib": round(peak / 2**30, 2),
                 "memory_estimate_gib": round(estimate / 2**30, 2)})
    return rows


def _environment_scene():
    """A procedural sky (noise over the direction's colour) and two emissive spheres, rendered by Cycles
    on the CPU at 4 samples with its default 1.5-pixel filter and no denoising."""
    import bpy  # noqa: PLC0415

    scene = bpy.context.scene
    world = bpy.data.worlds.new("Bench Sky")
    scene.world = world
    if world.node_tree is None:
        world.use_nodes = True
    tree = world.node_tree
    tree.nodes.clear()
    coordinates = tree.nodes.new("ShaderNodeTexCoord")
    noise = tree.nodes.new("ShaderNodeTexNoise")
    noise.inputs["Scale"].default_value = 3.0
    mix = tree.nodes.new("ShaderNodeMix")
    mix.data_type = "RGBA"
    mix.inputs["Factor"].default_value = 0.5
    background = tree.nodes.new("ShaderNodeBackground")
    output = tree.nodes.new("ShaderNodeOutputWorld")
    tree.links.new(coordinates.outputs["Generated"], noise.inputs["Vector"])
    tree.links.new(noise.outputs["Color"], mix.inputs[6])
    tree.links.new(coordinates.outputs["Generated"], mix.inputs[7])
    tree.links.new(mix.outputs[2], background.inputs["Color"])
    tree.links.new(background.outputs["Background"], output.inputs["Surface"])
    world.cycles.sampling_method = "NONE"
    for location, colour in (((3, 1, 0.5), (4.0, 1.0, 0.2)), ((-2, -3, 1.5), (0.2, 2.0, 4.0))):
        bpy.ops.mesh.primitive_uv_sphere_add(radius=0.8, location=location)
        material = bpy.data.materials.new("Bench Glow")
        if material.node_tree is None:
            material.use_nodes = True
        nodes = material.node_tree
        nodes.nodes.clear()
        emission = nodes.nodes.new("ShaderNodeEmission")
        emission.inputs["Color"].default_value = (*colour, 1.0)
        surface = nodes.nodes.new("ShaderNodeOutputMaterial")
        nodes.links.new(emission.outputs["Emission"], surface.inputs["Surface"])
        bpy.context.active_object.data.materials.append(material)
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = 4
    scene.cycles.use_denoising = False
    scene.cursor.location = (0, 0, 0)
    return scene


def _cycles_panorama(scene, width, height, path):
    import math  # noqa: PLC0415

    import bpy  # noqa: PLC0415

    camera = bpy.data.objects.new("Bench Panorama", bpy.data.cameras.new("Bench Panorama"))
    scene.collection.objects.link(camera)
    camera.data.type = "PANO"
    if hasattr(camera.data, "panorama_type"):
        camera.data.panorama_type = "EQUIRECTANGULAR"
    else:
        camera.data.cycles.panorama_type = "EQUIRECTANGULAR"
    camera.rotation_euler = (math.pi / 2, 0.0, -math.pi / 2)
    scene.camera = camera
    scene.render.resolution_x, scene.render.resolution_y = width, height
    scene.render.resolution_percentage = 100
    scene.render.image_settings.file_format = "OPEN_EXR"
    scene.render.image_settings.color_depth = "32"

    def render():
        bpy.ops.render.render()
        bpy.data.images["Render Result"].save_render(str(path))
    return render


def _psnr(ours, reference) -> float:
    return float(10 * np.log10(reference.max() ** 2 / np.mean((ours - reference) ** 2)))


def _py360_faces(faces):
    """Textury's faces arranged as py360convert reads a 'dict' cube: F (Blender +X) = +x, R (-Y) = +z,
    B (-X) = -x, L (+Y) = -z, U (+Z) = +y, D (-Z) = -y; U and D turned so that each meets F along its
    edge (found once by trying the four turns of each against the panorama, see suite_envmap)."""
    from addon.core.texture import envmap  # noqa: PLC0415

    named = dict(zip(envmap.FACES, faces, strict=True))
    return {"F": named["+x"], "R": named["+z"], "B": named["-x"], "L": named["-z"],
            "U": np.rot90(named["+y"], PY360_TURNS[0]), "D": np.rot90(named["-y"], PY360_TURNS[1])}


PY360_TURNS = (3, 1)  # quarter turns of U and D, counter-clockwise


def suite_envmap(repeat: int, faces: int) -> list[dict]:
    """Cube maps: a cube of 6 x 512^2 to an equirectangular 2048 x 1024 map by Textury and by
    py360convert's ``c2e`` on the same faces (with each one's PSNR against Cycles' own equirectangular
    panorama of the scene), and building the cube map with Cycles (six views) against rendering one
    panorama of the same texel density."""
    import tempfile  # noqa: PLC0415

    import bpy  # noqa: PLC0415
    import py360convert  # noqa: PLC0415  (a benchmark-only dependency: requirements/bench.txt)

    import addon  # noqa: PLC0415
    from addon.core.io import images  # noqa: PLC0415
    from addon.core.texture import envmap  # noqa: PLC0415

    addon.register()
    try:
        scene = _environment_scene()
        with tempfile.TemporaryDirectory() as folder:
            folder = Path(folder)
            build = measure(lambda: bpy.ops.textury.build_cubemap(
                center="CURSOR", resolution=512, output_folder=str(folder), image_format="EXR_FLOAT",
                equirect_width=0), 1)
            cube = np.stack([images.read_image(folder / f"cursor_cube_{face}.exr", kind="data")[::-1, :, :3]
                             for face in envmap.FACES])
            panorama = measure(_cycles_panorama(scene, 2048, 1024, folder / "panorama.exr"), 1)
            reference = images.read_image(folder / "panorama.exr", kind="data")[::-1, :, :3]
        ours = measure(lambda: envmap.cube_to_equirect(cube, 2048, 1024), repeat)
        arranged = _py360_faces(cube)
        theirs = measure(lambda: py360convert.c2e(arranged, 1024, 2048, mode="bilinear", cube_format="dict"),
                         repeat)
        ours_psnr = _psnr(envmap.cube_to_equirect(cube, 2048, 1024), reference)
        theirs_psnr = _psnr(np.asarray(py360convert.c2e(arranged, 1024, 2048, mode="bilinear", cube_format="dict"),
                                       dtype=np.float32), reference)
        return [row("cube 6 x 512^2 to equirect 2048 x 1024", ours, theirs, "py360convert.c2e (bilinear)",
                    psnr_ours_db=round(ours_psnr, 2), psnr_theirs_db=round(theirs_psnr, 2)),
                row("build a cube map 6 x 512^2 (Cycles, 4 samples)", build, panorama,
                    "one Cycles equirect panorama 2048 x 1024")]
    finally:
        addon.unregister()


def _fur_node_volume(obj, resolution, length):
    """Blender's own way to a comparable volume: a Geometry Nodes modifier on ``obj`` whose Volume Cube
    (``resolution`` voxels a side round the object grown by ``length``) takes its density from a Noise
    Texture at each voxel times a falloff with the distance to the mesh (Geometry Proximity).
    ``returns`` a function that evaluates it (the depsgraph realises the volume, headless)."""
    import bpy  # noqa: PLC0415

    tree = bpy.data.node_groups.new("Bench Fur", "GeometryNodeTree")
    tree.interface.new_socket("Geometry", in_out="INPUT", socket_type="NodeSocketGeometry")
    tree.interface.new_socket("Geometry", in_out="OUTPUT", socket_type="NodeSocketGeometry")
    nodes, link = tree.nodes, tree.links.new
    group_in, group_out = nodes.new("NodeGroupInput"), nodes.new("NodeGroupOutput")
    cube, proximity = nodes.new("GeometryNodeVolumeCube"), nodes.new("GeometryNodeProximity")
    position, noise = nodes.new("GeometryNodeInputPosition"), nodes.new("ShaderNodeTexNoise")
    falloff, product = nodes.new("ShaderNodeMapRange"), nodes.new("ShaderNodeMath")
    noise.inputs["Scale"].default_value = 60.0
    falloff.inputs["From Max"].default_value = length
    falloff.inputs["To Min"].default_value, falloff.inputs["To Max"].default_value = 1.0, 0.0
    product.operation = "MULTIPLY"
    link(group_in.outputs[0], proximity.inputs[0])
    link(position.outputs[0], proximity.inputs["Source Position"])
    link(proximity.outputs["Distance"], falloff.inputs["Value"])
    link(position.outputs[0], noise.inputs["Vector"])
    link(noise.outputs["Fac"], product.inputs[0])
    link(falloff.outputs["Result"], product.inputs[1])
    link(product.outputs[0], cube.inputs["Density"])
    corners = np.array([tuple(c) for c in obj.bound_box])
    cube.inputs["Min"].default_value = tuple(corners.min(0) - length)
    cube.inputs["Max"].default_value = tuple(corners.max(0) + length)
    for axis in "XYZ":
        cube.inputs[f"Resolution {axis}"].default_value = resolution
    link(cube.outputs[0], group_out.inputs[0])

    def evaluate():
        modifier = obj.modifiers.new("Bench Fur", "NODES")
        modifier.node_group = tree
        obj.evaluated_get(bpy.context.evaluated_depsgraph_get())
        obj.modifiers.remove(modifier)
    return evaluate


def suite_hypertexture(repeat: int, faces: int) -> list[dict]:
    """The fur hypertexture's density round the globe on 256^3 voxels (OpenVDB's distance and the NumPy
    density) against Geometry Nodes' Volume Cube with a noise-driven density on the same grid; and the
    peak memory of a whole 512^3 bake (distance, density and the .vdb file)."""
    from addon.blender import volumes  # noqa: PLC0415
    from addon.core.texture import hypertexture  # noqa: PLC0415

    if volumes.available() is not None:
        print(f"hypertexture: skipped: {volumes.available()}")
        return []
    obj, _ = _globe_arrays()
    positions, triangles = volumes.read_triangles(obj)
    length, side = 0.15, 256
    voxel = float((positions.max(0) - positions.min(0)).max() + 2 * length) / (side - 4)
    origin, shape = hypertexture.grid_shape(positions.min(0), positions.max(0), voxel, length + 2 * voxel)
    fur = hypertexture.HYPERTEXTURES["FUR"]

    def ours():
        distance = volumes.signed_distance(positions, triangles, origin, shape, voxel, length + voxel)
        hypertexture.densities(fur, distance, origin, voxel, {"length": length})

    rows = [row(f"fur density on {'x'.join(map(str, shape))} voxels", measure(ours, repeat),
                measure(_fur_node_volume(obj, side, length), max(1, repeat // 2)),
                "Geometry Nodes Volume Cube, noise x distance falloff")]
    code = (
        "import bpy, numpy as np, tempfile\n"
        "from pathlib import Path\n"
        "from addon.blender import volumes\n"
        "bpy.ops.wm.read_factory_settings(use_empty=True)\n"
        "bpy.ops.mesh.primitive_uv_sphere_add(segments=64, ring_count=32)\n"
        "obj = bpy.context.active_object\n"
        "prepared = volumes.read_triangles(obj)\n"
        "base = rss()\n"
        "with tempfile.TemporaryDirectory() as out:\n"
        "    volumes.bake(obj, 'FUR', {'length': 0.15}, 2.3 / 508, [(None, 0.0)], Path(out), prepared=prepared)\n"
        "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024 - base)\n")
    peak = _peak_in_child(code)
    estimate = hypertexture.memory_needed((512, 512, 512))
    rows.append({"case": "fur 512^3 peak memory", "ours": _summary_of([peak / 2**30]),
                 "theirs": _summary_of([estimate / 2**30]), "alternative": "the memory check's estimate (GiB)",
                 "ratio": peak / estimate, "memory_peak_gib": round(peak / 2**30, 2),
                 "memory_estimate_gib": round(estimate / 2**30, 2)})
    return rows


def _batch_run(inputs, flags, workers: int) -> tuple[float, list]:
    """One batch job in its own process with ``workers``: ``returns`` (seconds, the ok assets' records)."""
    import shutil  # noqa: PLC0415
    import subprocess  # noqa: PLC0415
    import tempfile  # noqa: PLC0415

    out = Path(tempfile.mkdtemp(prefix="textury-bench-batch-"))
    try:
        start = time.perf_counter()
        done = subprocess.run([sys.executable, str(ROOT / "scripts" / "batch.py"), *map(str, inputs), "--out", str(out),
                               "--workers", str(workers), "--quiet", *flags], cwd=ROOT, capture_output=True,
                              text=True, check=False)
        seconds = time.perf_counter() - start
        if done.returncode != 0:
            raise RuntimeError(f"the batch failed: {done.stdout[-2000:]} {done.stderr[-2000:]}")
        records = [json.loads(path.read_text()) for path in sorted(out.glob("*/record.json"))]
        return seconds, records
    finally:
        shutil.rmtree(out, ignore_errors=True)


def suite_batch(repeat: int, faces: int, corpus: Path | None = None) -> list[dict]:
    """The sample job (samples/job.toml over the bundled samples) and a corpus job (every real mesh, the
    Fast atlas, a preview each) with 2 workers against 1 worker, in turns in one run; and each asset's
    overhead (its process's start, Blender's import and an empty scene) beside its work, from the 1-worker
    runs' records."""
    corpus = Path(corpus) if corpus else ROOT / "tests" / "corpus"
    jobs = [("sample job", [ROOT / "samples"], ["--only", "*.obj", "--job", str(ROOT / "samples" / "job.toml")])]
    if corpus.is_dir():
        jobs.append(("corpus job", [corpus], ["--mapping", "ATLAS", "--preview", "64", "--outputs", "MESH,PREVIEW"]))
    rows = []
    for name, inputs, flags in jobs:
        times = {1: [], 2: []}
        overheads, works = [], []
        for _ in range(max(1, min(repeat, 3))):
            for workers in (1, 2):
                seconds, records = _batch_run(inputs, flags, workers)
                times[workers].append(seconds)
                if workers == 1:
                    for record in records:
                        timings = record["timings"]
                        overheads.append(timings["start"])
                        works.append(sum(value for key, value in timings.items() if key != "start"))
        entry = row(f"{name}: 2 workers vs 1", _summary_of(times[2]), _summary_of(times[1]),
                    "the same job on 1 worker (speed-up = 1 / ratio)")
        entry["speedup"] = round(1 / entry["ratio"], 2)
        rows.append(entry)
        rows.append({"case": f"{name}: per-asset overhead", "ours": _summary_of(overheads),
                     "theirs": _summary_of(works), "alternative": "the asset's work (its stages), seconds",
                     "ratio": statistics.median(overheads) / statistics.median(works),
                     "overhead_median_s": round(statistics.median(overheads), 3),
                     "overhead_max_s": round(max(overheads), 3)})
    return rows


def _cycles_material_bakes(obj, material, sockets, size, folder: Path):
    """Cycles' three bakes of the typical material at ``size``, one sample, margin 16: an Emission bake of
    what feeds Base Color and Roughness, a NORMAL bake; each saved as an 8-bit PNG in ``folder``, as a user
    must to have the map (Textury's side writes its three PNGs too)."""
    import bpy  # noqa: PLC0415

    scene = bpy.context.scene
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = 1
    tree = material.node_tree
    target = bpy.data.images.new("Bench Bake", size, size, float_buffer=True)
    node = tree.nodes.new("ShaderNodeTexImage")
    node.image = target
    tree.nodes.active = node
    output = next(n for n in tree.nodes if n.type == "OUTPUT_MATERIAL" and n.is_active_output)
    target.file_format = "PNG"

    def save(name):
        target.filepath_raw = str(Path(folder) / f"cycles_{name}.png")
        target.save()

    for name, socket in sockets.items():
        if socket is None:
            bpy.ops.object.bake(type="NORMAL", margin=16)
            save(name)
            continue
        emission = tree.nodes.new("ShaderNodeEmission")
        out = tree.nodes.new("ShaderNodeOutputMaterial")
        tree.links.new(socket, emission.inputs["Color"])
        tree.links.new(emission.outputs[0], out.inputs["Surface"])
        out.is_active_output = True
        bpy.ops.object.bake(type="EMIT", margin=16)
        save(name)
        tree.nodes.remove(emission)
        tree.nodes.remove(out)
        output.is_active_output = True
    tree.nodes.remove(node)
    bpy.data.images.remove(target)


def suite_material(repeat: int, faces: int, size: int = 2048) -> list[dict]:
    """The typical material (``scripts.demo.typical_material``) on the globe at 2048 x 2048: its three maps by
    Textury's node evaluation against Cycles' three one-sample bakes, in turns; and whether Textury's maps
    come out identical run to run."""
    import hashlib  # noqa: PLC0415
    import tempfile  # noqa: PLC0415

    import bpy  # noqa: PLC0415

    from addon.blender import node_bake  # noqa: PLC0415
    from scripts.demo import typical_material  # noqa: PLC0415

    obj, _ = _globe_arrays()
    for other in bpy.context.view_layer.objects:
        other.select_set(other == obj)
    bpy.context.view_layer.objects.active = obj
    material, sockets = typical_material(obj)
    plan = node_bake.read_material(material)
    ours_times, theirs_times, digests = [], [], set()
    with tempfile.TemporaryDirectory() as folder:
        for _ in range(max(1, repeat)):
            start = time.perf_counter()
            written = node_bake.bake_material(obj, plan, "", (size, size), 1, 16, Path(folder), "PNG8")
            ours_times.append(time.perf_counter() - start)
            digests.add(tuple(hashlib.sha256(Path(p).read_bytes()).hexdigest() for p in written.values()))
            start = time.perf_counter()
            _cycles_material_bakes(obj, material, sockets, size, Path(folder))
            theirs_times.append(time.perf_counter() - start)
    entry = row(f"typical material, 3 maps at {size}^2", _summary_of(ours_times), _summary_of(theirs_times),
                "Cycles: EMIT (Base Color), EMIT (Roughness), NORMAL bakes, 1 sample, each saved as PNG")
    entry["identical_runs"] = len(digests) == 1
    return [entry]


SUITES = {"meshio": suite_meshio, "mapping": suite_mapping, "bake": suite_bake, "unwrap": suite_unwrap,
          "corpus": suite_corpus, "memory": suite_memory, "budget": suite_budget, "bump": suite_bump,
          "envmap": suite_envmap, "hypertexture": suite_hypertexture, "batch": suite_batch,
          "material": suite_material}


def save(results: dict) -> None:
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    existing = json.loads(RESULTS.read_text()) if RESULTS.is_file() else {}
    existing.update(results)
    import bpy  # noqa: PLC0415

    existing["environment"] = {
        "blender": bpy.app.version_string, "python": platform.python_version(), "numpy": np.__version__,
        "machine": platform.machine(), "processor": platform.processor(), "date": time.strftime("%Y-%m-%d"),
    }
    RESULTS.write_text(json.dumps(existing, indent=2) + "\n")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("suite", nargs="?", default="all", choices=[*SUITES, "all"])
    parser.add_argument("--repeat", type=int, default=5, help="repetitions per measurement (default 5)")
    parser.add_argument("--faces", type=int, default=1_000_000, help="faces of the benchmark mesh")
    parser.add_argument("--corpus", type=Path, help="folder of real meshes for the corpus suite "
                                                     "(default: tests/corpus)")
    args = parser.parse_args(argv)
    import bpy  # noqa: PLC0415

    names = list(SUITES) if args.suite == "all" else [args.suite]
    results = {}
    for name in names:
        bpy.ops.wm.read_factory_settings(use_empty=True)
        if name == "corpus":
            results[name] = suite_corpus(args.repeat, args.faces, args.corpus)
        elif name == "batch":
            results[name] = suite_batch(args.repeat, args.faces, args.corpus)
        else:
            results[name] = SUITES[name](args.repeat, args.faces)
        if name == "unwrap" and args.corpus:  # the real meshes too, in the same run
            results[name] += suite_corpus(args.repeat, args.faces, args.corpus)
        print_table(name, results[name])
    save(results)
    print(f"\nwritten: {RESULTS}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
