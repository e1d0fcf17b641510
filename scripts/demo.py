# SPDX-License-Identifier: GPL-3.0-or-later
"""The demo: map every bundled sample with the mapping that fits its shape, export it with the new UVs,
preview it with the UV test grid (or its baked solid texture, colour and bump), and put every preview, UV
layout, baked colour and normal map on one contact sheet:
``python scripts/demo.py --out out/demo`` (``make demo``)."""

import argparse
import math
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

from scripts import batch

ROOT = Path(__file__).resolve().parents[1]
SAMPLES = ROOT / "samples"

# The shape decides the mapping (the course material's rule); where no analytic mapping fits, Auto finds
# the best clean layout (the unfolding for the developable lamp shade, the Fast atlas for the ring and the
# monkey) and says why. Labels are meant to be read from outside, so the can and the globe run u with the
# angle (Mirror U); the can is shown once more with the documented u = 1 - angle / 2 pi, which reads
# mirrored from outside. The sign is twice as wide as it is tall, so it takes the grid's lower half and its
# cells stay square. Some samples also get a solid texture.
DEMO = (  # (outputs' name, sample, mapping, options, texture, what the sheet says)
    ("can", "can", "CYLINDRICAL", {"mirror_u": True}, None, "cylindrical, Mirror U: the label reads from outside"),
    ("can_documented_u", "can", "CYLINDRICAL", {}, None,
     "cylindrical as documented, u = 1 - angle/2pi: reads mirrored from outside"),
    ("lamp_shade", "lamp_shade", "UNFOLD", {}, None, "unfolded: every length kept"),
    ("globe", "globe", "SPHERICAL", {"mirror_u": True}, None, "spherical, Mirror U"),
    ("globe_ico", "globe_ico", "SPHERICAL", {"mirror_u": True}, "GRANITE", "spherical, Mirror U; granite"),
    ("crate", "crate", "CUBE", {}, "WOOD", "cube atlas: 3 x 2 cells of a third, the top third empty; wood"),
    ("monkey", "monkey", "AUTO", {}, "MARBLE", "Auto (picks the Fast atlas); marble"),
    ("ring", "ring", "AUTO", {}, "MARBLE", "Auto (picks the Fast atlas); marble"),
    ("sign", "sign", "PLANAR", {"uv_max": (1.0, 0.5)}, None, "planar in the grid's lower half: square cells"),
)


# Every texture is baked with its bump too: the previews show it lit from the sun's side (upper left).
CHANNELS = ("COLOR", "SPECULAR", "NORMAL")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "out" / "demo")
    parser.add_argument("--preview", type=int, default=512, help="preview size in pixels (default 512)")
    batch.add_mapping_arguments(parser)
    args = parser.parse_args(argv)
    jobs = [(SAMPLES / f"{sample}.obj", replace(batch.options_from(args, kind), **options), texture, name)
            for name, sample, kind, options, texture, _ in DEMO]
    results = []
    failures = batch.run_jobs(jobs, args.out, "Textury", SAMPLES / "uv_grid.png", args.preview,
                              layout_size=args.preview, results=results, channels=CHANNELS)
    environment = environment_scene(args.out / "environment", args.preview)
    furry = furry_sample(args.out / "hypertexture", max(64, args.preview // 2))
    sheet = write_sheet(args.out, results, environment, furry)
    print(f"\nDemo outputs (OBJ with the new UVs, baked marble, wood and granite colour and normal maps, previews, "
          f"UV layouts, a cube map and the mirror ball that shows it, fur on the monkey) are in "
          f"{args.out.resolve()}\nContact sheet (each sample's preview, UV layout, baked colour and normal map): "
          f"{sheet.resolve()}")
    return 1 if failures else 0


def environment_scene(out: Path, preview: int) -> dict:
    """A small scene (the crate, the can and the ring round the globe, each showing the UV grid through its
    own mapping), a cube map rendered from the globe's centre (the globe hidden from its own views), and
    the globe made a mirror that looks the map up by the reflection vector, rendered. ``returns`` the
    paths: 'render', 'equirect', 'cross'."""
    import bpy  # noqa: PLC0415

    from addon.blender import cubemap, materials, pipeline, uvmap  # noqa: PLC0415
    from addon.core import envmap, files, images, mapping  # noqa: PLC0415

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
    render = pipeline.render_preview(objects, out / "mirror_ball.png", preview)
    print(f"environment: a cube map of the crate, the can and the ring from the globe's centre, and the globe "
          f"as a mirror that shows it: {render}")
    return {"render": render, "equirect": equirect, "cross": cross}


def furry_sample(out: Path, preview: int):
    """The monkey grown a fur hypertexture (voxels of 1/128 of its size), rendered: ``returns`` the
    render's path, or None where Blender has no OpenVDB (then it says so)."""
    import bpy  # noqa: PLC0415

    from addon.blender import pipeline, volumes  # noqa: PLC0415
    from addon.core import files  # noqa: PLC0415

    if volumes.available() is not None:
        print(f"hypertexture: skipped: {volumes.available()}")
        return None
    bpy.ops.wm.read_factory_settings(use_empty=True)
    files.ensure_folder(out)
    (monkey,) = pipeline.import_mesh_file(SAMPLES / "monkey.obj")
    monkey.data.shade_smooth()
    pipeline.bake_hypertexture(monkey, "FUR", out, "monkey")
    render = pipeline.render_preview([monkey], out / "furry_monkey.png", preview)
    print(f"hypertexture: the monkey with fur (a Volume object from {out / 'monkey_fur.vdb'}): {render}")
    return render


def write_sheet(out: Path, results, environment=None, furry=None) -> Path:
    """The contact sheet of the demo's results: a row per sample, its preview, layout and colour and normal
    maps; with ``environment`` a last row: the mirror ball, its equirectangular map and its cube's cross."""
    from addon.core import images, sheet  # noqa: PLC0415  (after bpy has set up the process)

    says = {name: text for name, _, _, _, _, text in DEMO}
    rows = []
    for result in results:
        name = next((n for n in says if result.outputs and Path(result.outputs[0]).stem == n), None)
        if name is None:
            continue
        made = {Path(path).name: Path(path) for path in result.outputs}
        pictures = [made.get(f"{name}.png"), made.get(f"{name}_layout.png"),
                    next((p for n, p in made.items() if n.endswith("_color.png")), None),
                    next((p for n, p in made.items() if n.endswith("_normal.png")), None)]
        rows.append((f"{name}: {says[name]}", [_shown(p) for p in pictures]))
    if furry:
        rows.append(("hypertexture: fur grown on the monkey, an OpenVDB volume rendered by Cycles", [_shown(furry)]))
    if environment:
        rows.append(("environment: the globe mirrors a cube map rendered from its centre (its map, its cube)",
                     [_shown(environment[key]) for key in ("render", "equirect", "cross")]))
    return images.write_image(out / "contact_sheet.png", sheet.contact_sheet(rows), kind="color")


def _shown(path):
    """A picture for the sheet, as an image viewer shows the file: a normal map's stored values are its
    colours (the sheet is sRGB-encoded, so they are decoded first to come back unchanged)."""
    from addon.core import colour, images  # noqa: PLC0415

    if path is None:
        return None
    if path.name.endswith("_normal.png"):
        return colour.srgb_to_linear(images.read_image(path, kind="data"))
    return images.read_image(path)


if __name__ == "__main__":
    sys.exit(main())
