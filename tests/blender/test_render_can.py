# SPDX-License-Identifier: GPL-3.0-or-later
"""An independent check of the cylindrical mapping: Cycles renders the can with the UV test grid.

A tiny orthographic camera looks at one spot of the can's side; the rendered colour must be the grid
cell that the documented formula puts there (u = 1 - alpha / 2 pi, v = z / h squeezed under the caps).
"""

import math

import bpy
import numpy as np
import pytest
from mathutils import Vector

from addon.core.io import images
from scripts.make_samples import GRID_CELLS, grid_cell_colour
from tests.blender.helpers import SAMPLES, load_sample

RADIUS, HEIGHT, BOTTOM = 0.5, 1.2, -0.6  # the can sample's dimensions


def _emit_texture(material):
    """Show the Image Texture node's colour as emission, so the pixel is the texel, unlit."""
    tree = material.node_tree
    emission = tree.nodes.new("ShaderNodeEmission")
    output = next(n for n in tree.nodes if n.type == "OUTPUT_MATERIAL")
    tree.links.new(tree.nodes["Textury Image"].outputs["Color"], emission.inputs["Color"])
    tree.links.new(emission.outputs["Emission"], output.inputs["Surface"])


def _render_spot(scene, alpha, z, path):
    direction = Vector((math.cos(alpha), math.sin(alpha), 0.0))
    target = Vector((RADIUS * math.cos(alpha), RADIUS * math.sin(alpha), z))
    camera_data = bpy.data.cameras.new("Probe")
    camera_data.type = "ORTHO"
    camera_data.ortho_scale = 0.02
    camera = bpy.data.objects.new("Probe", camera_data)
    camera.location = target + 3.0 * direction
    camera.rotation_euler = (-direction).to_track_quat("-Z", "Y").to_euler()
    scene.collection.objects.link(camera)
    scene.camera = camera
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = 1
    scene.cycles.use_denoising = False
    scene.render.resolution_x = scene.render.resolution_y = 8
    scene.render.resolution_percentage = 100
    scene.render.dither_intensity = 0.0
    scene.view_settings.view_transform = "Standard"
    scene.view_settings.look = "None"
    scene.render.image_settings.file_format = "PNG"
    scene.render.filepath = str(path)
    bpy.ops.render.render(write_still=True)
    return images.read_image(path, kind="data")


@pytest.mark.render
@pytest.mark.parametrize(("mirror_u", "column"), [(False, 2), (True, 5)])
def test_rendered_can_shows_the_expected_grid_cell(scene, tmp_path, mirror_u, column):
    obj = load_sample("can")
    grid = str(SAMPLES / "uv_grid.png")
    result = bpy.ops.textury.map_uv(mapping="CYLINDRICAL", uv_layer="Label", image=grid, mirror_u=mirror_u)
    assert result == {"FINISHED"}
    _emit_texture(obj.active_material)
    # Aim at the centre of cell (column C or F, row 2): documented u = 1 - alpha / 2 pi = 2.5 / 8, so
    # alpha = 247.5 degrees; mirrored, the same spot reads u = alpha / 2 pi = 5.5 / 8.
    alpha = 2 * math.pi * (1 - 2.5 / GRID_CELLS)
    row = 1
    v_side = (row + 0.5) / GRID_CELLS  # the side fills v in [0, 0.5] below the cap discs
    z = BOTTOM + HEIGHT * v_side / 0.5
    pixels = _render_spot(scene, alpha, z, tmp_path / "spot.png")
    expected = grid_cell_colour(column, row)
    np.testing.assert_allclose(pixels[:, :, :3].reshape(-1, 3), np.tile(expected, (64, 1)), atol=3 / 255)


@pytest.mark.render
@pytest.mark.parametrize(("demo_mirror_u", "reads"), [(True, "left to right"), (False, "right to left")])
def test_the_demos_can_label_reads_left_to_right_from_outside(scene, tmp_path, demo_mirror_u, reads):
    """The demo job's can (Mirror U) reads left to right from outside; the documented u = 1 - angle / 2 pi
    reads mirrored."""
    from addon.batch import jobfile  # noqa: PLC0415
    from scripts.demo import JOB  # noqa: PLC0415

    chosen = jobfile.load(JOB).settings_for("can.obj")
    kind = chosen.mapping
    assert kind == "CYLINDRICAL" and chosen.mirror_u
    mirror_u = chosen.mirror_u if demo_mirror_u else False
    obj = load_sample("can")
    assert bpy.ops.textury.map_uv(mapping=kind, uv_layer="Label", image=str(SAMPLES / "uv_grid.png"),
                                  mirror_u=mirror_u) == {"FINISHED"}
    _emit_texture(obj.active_material)
    # Walk round the front half of the can from a viewer's left to their right (the angle rises: seen from
    # outside, the surface to the right of a point lies anticlockwise from it, seen from above), looking at
    # the middle of a grid cell each time; the cell's column is its red (CONVENTIONS: A at u = 0).
    z = BOTTOM + HEIGHT * (1.5 / GRID_CELLS) / 0.5  # the middle of row 2, on the side under the caps
    columns = []
    for k in (4, 5, 6, 7):
        alpha = 2 * math.pi * (k + 0.5) / GRID_CELLS
        pixels = _render_spot(scene, alpha, z, tmp_path / f"spot{k}.png")
        columns.append(int(np.rint(pixels[:, :, 0].mean() * (GRID_CELLS - 1))))
    expected = [4, 5, 6, 7] if reads == "left to right" else [3, 2, 1, 0]
    assert columns == expected
