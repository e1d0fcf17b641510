# SPDX-License-Identifier: GPL-3.0-or-later
"""Generate the bundled sample assets deterministically: ``python scripts/make_samples.py --out samples``.

Meshes come from Blender's own primitives (a can, a globe as UV sphere and icosphere, a crate, a lamp
shade, a ring, the monkey and a sign), written as OBJ, glTF binary and one .blend holding them all. The
UV test grid is an 8 x 8 grid of distinct colours labelled A1 (bottom left) to H8 (top right) with a small
bitmap font, so a mirrored or rotated mapping is visible at a glance.
"""

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]

GRID_CELLS = 8
GRID_SIZE = 512

# 5 x 7 glyphs for the grid labels: columns A to H, rows 1 to 8.
GLYPHS = {
    "A": ("01110", "10001", "10001", "11111", "10001", "10001", "10001"),
    "B": ("11110", "10001", "10001", "11110", "10001", "10001", "11110"),
    "C": ("01111", "10000", "10000", "10000", "10000", "10000", "01111"),
    "D": ("11110", "10001", "10001", "10001", "10001", "10001", "11110"),
    "E": ("11111", "10000", "10000", "11110", "10000", "10000", "11111"),
    "F": ("11111", "10000", "10000", "11110", "10000", "10000", "10000"),
    "G": ("01111", "10000", "10000", "10011", "10001", "10001", "01111"),
    "H": ("10001", "10001", "10001", "11111", "10001", "10001", "10001"),
    "1": ("00100", "01100", "00100", "00100", "00100", "00100", "01110"),
    "2": ("01110", "10001", "00001", "00010", "00100", "01000", "11111"),
    "3": ("11110", "00001", "00001", "01110", "00001", "00001", "11110"),
    "4": ("00010", "00110", "01010", "10010", "11111", "00010", "00010"),
    "5": ("11111", "10000", "11110", "00001", "00001", "10001", "01110"),
    "6": ("01110", "10000", "10000", "11110", "10001", "10001", "01110"),
    "7": ("11111", "00001", "00010", "00100", "01000", "01000", "01000"),
    "8": ("01110", "10001", "10001", "01110", "10001", "10001", "01110"),
}


def grid_cell_colour(column: int, row: int) -> np.ndarray:
    """The sRGB colour (0..1) of grid cell (column, row), row 0 at the bottom: red by column, green by row,
    blue as a checker. Every cell differs from every other by at least 1/7 in red or green."""
    checker = 0.85 if (column + row) % 2 else 0.15
    return np.array([column / (GRID_CELLS - 1), row / (GRID_CELLS - 1), checker])


def test_grid(size: int = GRID_SIZE) -> np.ndarray:
    """The UV test grid as ``(size, size, 3) float32`` sRGB values, row 0 at the bottom (v = 0)."""
    cell = size // GRID_CELLS
    image = np.empty((size, size, 3), dtype=np.float32)
    for row in range(GRID_CELLS):
        for column in range(GRID_CELLS):
            image[row * cell:(row + 1) * cell, column * cell:(column + 1) * cell] = grid_cell_colour(column, row)
    # Thin dark lines between cells.
    lines = (np.arange(size) % cell) == 0
    image[lines, :] = 0.05
    image[:, lines] = 0.05
    scale = max(1, cell // 32)
    for row in range(GRID_CELLS):
        for column in range(GRID_CELLS):
            label = "ABCDEFGH"[column] + str(row + 1)
            # Upper left quarter of the cell, so the cell's centre keeps its plain colour.
            x0 = column * cell + 2 * scale
            top = (row + 1) * cell - 2 * scale
            for k, char in enumerate(label):
                glyph = np.array([[bit == "1" for bit in line] for line in GLYPHS[char]])
                glyph = np.kron(glyph, np.ones((scale, scale), dtype=bool))[::-1]  # rows upwards
                h, w = glyph.shape
                x = x0 + k * (w + scale)
                block = image[top - h:top, x:x + w]
                block[glyph] = 1.0 if (column + row) % 2 == 0 else 0.0
    return image


def write_grid(path: Path) -> None:
    from addon.core import colour
    from addon.core.io import images

    images.write_image(path, colour.srgb_to_linear(test_grid()), kind="color", bits=8)


def scale_mesh(obj, factors) -> None:
    """Scale the mesh data itself (not the object), so local coordinates carry the size."""
    obj.data.transform([[factors[0], 0, 0, 0], [0, factors[1], 0, 0], [0, 0, factors[2], 0], [0, 0, 0, 1]])


def build_meshes():
    """Create the sample objects in an empty scene; returns them by sample name."""
    import bpy  # noqa: PLC0415

    bpy.ops.wm.read_factory_settings(use_empty=True)
    made = {}

    def keep(name):
        obj = bpy.context.active_object
        obj.name = obj.data.name = name
        made[name] = obj

    bpy.ops.mesh.primitive_cylinder_add(vertices=32, radius=0.5, depth=1.2, location=(0, 0, 0))
    keep("can")
    bpy.ops.mesh.primitive_uv_sphere_add(segments=24, ring_count=12, radius=1.0)
    keep("globe")
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=2, radius=1.0)
    keep("globe_ico")
    bpy.ops.mesh.primitive_cube_add(size=1.0)
    keep("crate")
    scale_mesh(made["crate"], (1.2, 0.8, 0.8))
    bpy.ops.mesh.primitive_cone_add(vertices=48, radius1=0.6, radius2=0.3, depth=0.5, end_fill_type="NOTHING")
    keep("lamp_shade")
    bpy.ops.mesh.primitive_torus_add(major_segments=32, minor_segments=12, major_radius=1.0, minor_radius=0.25)
    keep("ring")
    bpy.ops.mesh.primitive_monkey_add(size=2.0)
    keep("monkey")
    bpy.ops.mesh.primitive_plane_add(size=1.0)
    keep("sign")
    scale_mesh(made["sign"], (2.0, 1.0, 1.0))
    return made


def export(out: Path, made) -> list[Path]:
    import addon_utils  # noqa: PLC0415
    import bpy  # noqa: PLC0415

    addon_utils.enable("io_scene_gltf2", default_set=False)
    written = []
    for name, obj in made.items():
        bpy.ops.object.select_all(action="DESELECT")
        obj.select_set(True)
        bpy.context.view_layer.objects.active = obj
        obj_path = out / f"{name}.obj"
        bpy.ops.wm.obj_export(filepath=str(obj_path), export_selected_objects=True, export_materials=False)
        glb_path = out / f"{name}.glb"
        bpy.ops.export_scene.gltf(filepath=str(glb_path), export_format="GLB", use_selection=True,
                                  export_materials="NONE", export_animations=False)
        written += [obj_path, glb_path]
    blend_path = out / "samples.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend_path), compress=True, copy=True)
    written.append(blend_path)
    return written


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "samples")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    write_grid(args.out / "uv_grid.png")
    written = export(args.out, build_meshes())
    for path in [args.out / "uv_grid.png", *written]:
        print(f"{path}  {path.stat().st_size // 1024} KiB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
