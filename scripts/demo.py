# SPDX-License-Identifier: GPL-3.0-or-later
"""The demo: the job ``samples/job.toml`` over every bundled sample (each gets the mapping that fits its
shape, some a solid texture with its bump, all a preview, a UV layout, a .glb and a .blend), then a cube
map scene, a furry monkey and a material made of Blender's nodes baked to maps, and every preview, UV
layout, baked colour and normal map on one contact sheet: ``python scripts/demo.py --out out/demo``
(``make demo``)."""

import argparse
import math
import sys
from pathlib import Path

import numpy as np

from addon.batch import jobfile
from scripts import batch

ROOT = Path(__file__).resolve().parents[1]
SAMPLES = ROOT / "samples"
JOB = SAMPLES / "job.toml"

# What the contact sheet says of each sample (the job file decides what is done to it). Labels are meant to
# be read from outside, so the can and the globe run u with the angle (Mirror U); where no analytic mapping
# fits, Auto finds the best clean layout and says why.
SAYS = {
    "can": "cylindrical, Mirror U: the label reads from outside",
    "crate": "cube atlas: 3 x 2 cells of a third, the top third empty; wood",
    "globe": "spherical, Mirror U",
    "globe_ico": "spherical, Mirror U; granite",
    "lamp_shade": "unfolded: every length kept",
    "monkey": "Auto (picks the Fast atlas); marble",
    "ring": "Auto (picks the Fast atlas); marble",
    "sign": "planar in the grid's lower half: square cells",
}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "out" / "demo")
    parser.add_argument("--preview", type=int, help="preview size in pixels (default: the job file's)")
    parser.add_argument("--workers", type=int, help="assets at once (default: the cores)")
    args = parser.parse_args(argv)
    flags = [str(SAMPLES), "--only", "*.obj", "--job", str(JOB), "--out", str(args.out), "--quiet"]
    flags += ["--preview", str(args.preview)] if args.preview is not None else []
    flags += ["--workers", str(args.workers)] if args.workers is not None else []
    print(f"Running the job {JOB.relative_to(ROOT)} over the samples ...", flush=True)
    failed = batch.main(flags)
    preview = args.preview or jobfile.load(JOB).values.get("preview", 256)
    environment = environment_scene(args.out / "environment", preview)
    furry = furry_sample(args.out / "hypertexture", max(64, preview // 2))
    material = material_sample(args.out / "material", preview)
    sheet = write_sheet(args.out, environment, furry, material)
    print(f"\nDemo outputs (each sample's folder: OBJ, .glb and .blend with the new UVs, baked marble, wood and "
          f"granite colour and normal maps, preview, UV layout, record.json; a cube map and the mirror ball that "
          f"shows it, fur on the monkey, a node material baked to maps) are in {args.out.resolve()}\n"
          f"Batch report: {(args.out / 'report.html').resolve()}\n"
          f"Contact sheet (each sample's preview, UV layout, baked colour and normal map): {sheet.resolve()}")
    return 1 if failed else 0


def environment_scene(out: Path, preview: int) -> dict:
    """A small scene (the crate, the can and the ring round the globe, each showing the UV grid through its
    own mapping), a cube map rendered from the globe's centre (the globe hidden from its own views), and
    the globe made a mirror that looks the map up by the reflection vector, rendered. ``returns`` the
    paths: 'render', 'equirect', 'cross'."""
    import bpy  # noqa: PLC0415

    from addon.blender import cubemap, materials, pipeline, uvmap  # noqa: PLC0415
    from addon.core.io import files, images  # noqa: PLC0415
    from addon.core.texture import envmap  # noqa: PLC0415
    from addon.core.uv import mapping  # noqa: PLC0415

    bpy.ops.wm.read_factory_settings(use_empty=True)
    files.ensure_folder(out)
    grid = materials.load_image(str(SAMPLES / "uv_grid.png"))
    placed = {"crate": ("CUBE", (2.4, 0.6, 0.0), {}), "can": ("CYLINDRICAL", (-1.0, 2.3, 0.0), {"mirror_u": True}),
              "ring": ("ATLAS", (0.4, -2.4, 0.0), {})}
    objects = []
    for sample, (kind, location, options) in placed.items():
        (obj,) = pipeline.import_mesh_file(SAMPLES / f"{sample}.obj")
        uvmap.map_objects([obj], mapping.MappingOptions(mapping=kind, **options), "Textury")
        materials.show_image(obj, grid, "Textury", "REPEAT")
        obj.location = location
        objects.append(obj)
    (ball,) = pipeline.import_mesh_file(SAMPLES / "globe.obj")
    ball.data.shade_smooth()
    objects.append(ball)
    scene = bpy.context.scene
    world = bpy.data.worlds.new("Demo Sky")
    scene.world = world
    if world.node_tree is None:
        world.use_nodes = True
    background = next(n for n in world.node_tree.nodes if n.type == "BACKGROUND")
    background.inputs["Color"].default_value = (0.45, 0.6, 0.85, 1.0)
    sun = bpy.data.objects.new("Demo Sun", bpy.data.lights.new("Demo Sun", "SUN"))
    sun.data.energy = 3.0
    sun.rotation_euler = (math.radians(40), math.radians(-25), math.radians(-20))
    scene.collection.objects.link(sun)
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.use_denoising = False
    written = pipeline.build_cubemap(objects, out, "globe", 128, samples=16, around=ball)
    cubemap.set_material(ball, written[-1])
    faces = np.stack([images.read_image(out / f"globe_cube_{face}.exr")[::-1] for face in envmap.FACES])
    cross = images.write_image(out / "globe_cube_cross_horizontal.png", np.ascontiguousarray(
        envmap.assemble(faces, "CROSS_HORIZONTAL")[::-1]), kind="color")
    equirect = images.write_image(out / "globe_equirect.png", images.read_image(out / "globe_equirect.exr"),
                                  kind="color")
    render = pipeline.render_preview(objects, out / "mirror_ball.png", preview, samples=32)
    print(f"environment: a cube map of the crate, the can and the ring from the globe's centre, and the globe "
          f"as a mirror that shows it: {render}")
    return {"render": render, "equirect": equirect, "cross": cross}


def furry_sample(out: Path, preview: int):
    """The monkey grown a fur hypertexture (voxels of 1/128 of its size), rendered: ``returns`` the
    render's path, or None where Blender has no OpenVDB (then it says so)."""
    import bpy  # noqa: PLC0415

    from addon.blender import pipeline, volumes  # noqa: PLC0415
    from addon.core.io import files  # noqa: PLC0415

    if volumes.available() is not None:
        print(f"hypertexture: skipped: {volumes.available()}")
        return None
    bpy.ops.wm.read_factory_settings(use_empty=True)
    files.ensure_folder(out)
    (monkey,) = pipeline.import_mesh_file(SAMPLES / "monkey.obj")
    monkey.data.shade_smooth()
    pipeline.bake_hypertexture(monkey, "FUR", out, "monkey")
    render = pipeline.render_preview([monkey], out / "furry_monkey.png", preview, samples=32)
    print(f"hypertexture: the monkey with fur (a Volume object from {out / 'monkey_fur.vdb'}): {render}")
    return render


def typical_material(obj):
    """A material made of Blender's own nodes on ``obj``: Noise (Detail 5) -> Color Ramp -> Base Color;
    Voronoi F1 -> Bump -> Normal; Noise -> Map Range -> Roughness. ``returns (material, {input: the socket
    that feeds it, None for Normal})``."""
    import bpy  # noqa: PLC0415

    material = bpy.data.materials.new("Typical")
    if material.node_tree is None:
        material.use_nodes = True
    obj.data.materials.clear()
    obj.data.materials.append(material)
    tree = material.node_tree
    bsdf = next(n for n in tree.nodes if n.type == "BSDF_PRINCIPLED")
    noise = tree.nodes.new("ShaderNodeTexNoise")
    noise.inputs["Detail"].default_value = 5.0
    ramp = tree.nodes.new("ShaderNodeValToRGB")
    ramp.color_ramp.elements[0].color = (0.05, 0.12, 0.35, 1.0)
    ramp.color_ramp.elements[1].color = (0.95, 0.75, 0.3, 1.0)
    tree.links.new(noise.outputs["Fac"], ramp.inputs["Fac"])
    tree.links.new(ramp.outputs["Color"], bsdf.inputs["Base Color"])
    voronoi = tree.nodes.new("ShaderNodeTexVoronoi")
    bump = tree.nodes.new("ShaderNodeBump")
    bump.inputs["Distance"].default_value = 0.05
    tree.links.new(voronoi.outputs["Distance"], bump.inputs["Height"])
    tree.links.new(bump.outputs["Normal"], bsdf.inputs["Normal"])
    second = tree.nodes.new("ShaderNodeTexNoise")
    remap = tree.nodes.new("ShaderNodeMapRange")
    remap.inputs["To Min"].default_value, remap.inputs["To Max"].default_value = 0.3, 0.8
    tree.links.new(second.outputs["Fac"], remap.inputs["Value"])
    tree.links.new(remap.outputs["Result"], bsdf.inputs["Roughness"])
    return material, {"Base Color": ramp.outputs["Color"], "Roughness": remap.outputs["Result"], "Normal": None}


def material_sample(out: Path, preview: int) -> dict:
    """The globe with :func:`typical_material`, baked by Textury into maps (``textury.bake_material``,
    256 texels a side), rendered by Cycles with its original node material and with the baked copy:
    ``returns`` the paths: 'original', 'baked', 'base_color', 'normal'."""
    import bpy  # noqa: PLC0415

    import addon  # noqa: PLC0415
    from addon.blender import pipeline  # noqa: PLC0415
    from addon.core.io import files  # noqa: PLC0415

    bpy.ops.wm.read_factory_settings(use_empty=True)
    addon.register()
    try:
        files.ensure_folder(out)
        (globe,) = pipeline.import_mesh_file(SAMPLES / "globe.obj")
        globe.data.shade_smooth()
        material, _ = typical_material(globe)
        original = pipeline.render_preview([globe], out / "globe_original.png", preview, samples=32)
        result = bpy.ops.textury.bake_material(resolution=(256, 256), output_folder=str(out), image_format="PNG8")
        if result != {"FINISHED"}:
            raise RuntimeError(f"the material bake did not finish: {result}")
        baked = pipeline.render_preview([globe], out / "globe_baked.png", preview, samples=32)
    finally:
        addon.unregister()
    stem = f"globe_{material.name}"
    print(f"material: the globe's node material baked into maps by Textury ({out}), rendered with its nodes "
          f"({original.name}) and with the maps ({baked.name})")
    return {"original": original, "baked": baked, "base_color": out / f"{stem}_base_color.png",
            "normal": out / f"{stem}_normal.png"}


def write_sheet(out: Path, environment=None, furry=None, material=None) -> Path:
    """The contact sheet of the demo: a row per sample (its folder's preview, layout and colour and normal
    maps); with ``environment`` a last row: the mirror ball, its equirectangular map and its cube's cross."""
    from addon.core.io import images  # noqa: PLC0415  (after bpy has set up the process)
    from addon.core.texture import sheet  # noqa: PLC0415  (after bpy has set up the process)

    rows = []
    for name, says in SAYS.items():
        folder = out / name
        if not folder.is_dir():
            continue
        pictures = [folder / f"{name}.png", folder / f"{name}_layout.png",
                    next(iter(sorted(folder.glob("*_color.png"))), None),
                    next(iter(sorted(folder.glob("*_normal.png"))), None)]
        rows.append((f"{name}: {says}", [_shown(p) if p is not None and p.is_file() else None for p in pictures]))
    if furry:
        rows.append(("hypertexture: fur grown on the monkey, an OpenVDB volume rendered by Cycles", [_shown(furry)]))
    if material:
        rows.append(("material: Blender nodes rendered by Cycles, the same baked to maps by Textury, its colour and "
                     "normal maps", [_shown(material[key]) for key in ("original", "baked", "base_color", "normal")]))
    if environment:
        rows.append(("environment: the globe mirrors a cube map rendered from its centre (its map, its cube)",
                     [_shown(environment[key]) for key in ("render", "equirect", "cross")]))
    return images.write_image(out / "contact_sheet.png", sheet.contact_sheet(rows), kind="color")


def _shown(path):
    """A picture for the sheet, as an image viewer shows the file: a normal map's stored values are its
    colours (the sheet is sRGB-encoded, so they are decoded first to come back unchanged)."""
    from addon.core import colour  # noqa: PLC0415
    from addon.core.io import images  # noqa: PLC0415

    if path is None:
        return None
    if path.name.endswith("_normal.png"):
        return colour.srgb_to_linear(images.read_image(path, kind="data"))
    return images.read_image(path)


if __name__ == "__main__":
    sys.exit(main())
