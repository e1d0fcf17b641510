# SPDX-License-Identifier: GPL-3.0-or-later
"""textury.bake_hypertexture in Blender: OpenVDB's distance on a sphere, the .vdb read back, the Volume
object round the mesh, tiny Cycles renders of fur and fire; where Blender has no OpenVDB module (the 4.2
bpy module), the clear message instead."""

import math
from pathlib import Path

import bpy
import numpy as np
import pytest

from addon.blender import operators, panels, volumes
from addon.core.io import images
from addon.core.texture import hypertexture
from tests.blender.helpers import select_only

HAVE_VDB = volumes.available() is None
needs_vdb = pytest.mark.skipif(not HAVE_VDB, reason="this Blender ships no OpenVDB module (4.2's bpy module)")


def _sphere(radius=1.0, subdivisions=5):
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=subdivisions, radius=radius)
    obj = bpy.context.active_object
    obj.name = "Ball"
    select_only(obj)
    return obj


@pytest.mark.skipif(HAVE_VDB, reason="this Blender has OpenVDB")
def test_without_openvdb_the_operator_says_why(scene, tmp_path):
    _sphere(subdivisions=2)
    reason = volumes.available()
    assert "OpenVDB" in reason and bpy.app.version_string in reason
    with pytest.raises(RuntimeError, match="OpenVDB"):
        bpy.ops.textury.bake_hypertexture(output_folder=str(tmp_path))
    assert not list(tmp_path.iterdir())
    layout_lines = []

    class Layout:
        def label(self, text="", icon=""):
            layout_lines.append(text)

    panels.TEXTURY_PT_hypertexture.draw(type("Panel", (), {"layout": Layout()})(), bpy.context)
    assert layout_lines == [reason]


@needs_vdb
def test_openvdbs_distance_on_a_sphere_is_within_half_a_voxel(scene):
    obj = _sphere()
    positions, triangles = volumes.read_triangles(obj)
    voxel = 0.05
    origin, shape = hypertexture.grid_shape(positions.min(0), positions.max(0), voxel, 0.3)
    distance = volumes.signed_distance(positions, triangles, origin, shape, voxel, 0.3)
    points = origin + voxel * np.indices(shape).reshape(3, -1).T
    exact = np.linalg.norm(points, axis=1) - 1.0
    band = (exact > -0.1) & (exact < 0.3)  # the narrow band: 0.3 outside, three voxels inside
    assert np.abs(distance.reshape(-1)[band] - exact[band]).max() < 0.5 * voxel


@needs_vdb
def test_the_vdb_reads_back_and_the_volume_sits_round_the_mesh(scene, tmp_path):
    obj = _sphere(subdivisions=3)
    obj.location = (1.0, 2.0, 3.0)
    settings = bpy.context.scene.textury
    settings.hyper_params.soft_shell.thickness = 0.3
    assert bpy.ops.textury.bake_hypertexture(hypertexture="SOFT_SHELL", voxel_size=0.05, output_folder=str(tmp_path),
                                             params_from_scene=True) == {"FINISHED"}
    path = tmp_path / "Ball_soft_shell.vdb"
    assert path.is_file() and not [p for p in tmp_path.iterdir() if p.name.startswith(".")]
    values, grid = volumes.read_vdb(path, "density")
    assert grid.name == "density"
    # The same values the kernel computes on the same grid, at the grid's own voxel size and origin.
    positions, triangles = volumes.read_triangles(obj)
    origin, shape = hypertexture.grid_shape(positions.min(0), positions.max(0), 0.05, 0.3 + 0.1)
    distance = volumes.signed_distance(positions, triangles, origin, shape, 0.05, 0.35)
    expected, _ = hypertexture.densities(hypertexture.HYPERTEXTURES["SOFT_SHELL"], distance, origin, 0.05,
                                         {"thickness": 0.3})
    np.testing.assert_allclose(values, expected[:values.shape[0], :values.shape[1], :values.shape[2]], atol=1e-6)
    assert grid.transform.voxelSize()[0] == pytest.approx(0.05)
    np.testing.assert_allclose(grid.transform.indexToWorld((0, 0, 0)), origin, atol=1e-6)
    volume = bpy.data.objects["Ball Soft Shell Hypertexture"]
    assert volume.type == "VOLUME" and volume.data.filepath == str(path)
    assert tuple(volume.matrix_world.translation) == pytest.approx((1.0, 2.0, 3.0))
    volume.data.grids.load()
    assert {grid.name for grid in volume.data.grids} == {"density"}
    bpy.context.view_layer.update()
    corners = np.array([tuple(c) for c in volume.bound_box])
    assert corners.min(0) == pytest.approx([-1.3] * 3, abs=0.12)
    assert corners.max(0) == pytest.approx([1.3] * 3, abs=0.12)
    # A second bake replaces the object, it does not pile up another, and shows the new grids: Blender
    # keeps what it read from a path for the session, so it reads the rewritten file under another name.
    settings.hyper_params.soft_shell.thickness = 0.6
    for _ in range(2):
        assert bpy.ops.textury.bake_hypertexture(hypertexture="SOFT_SHELL", voxel_size=0.05,
                                                 output_folder=str(tmp_path), params_from_scene=True) == {"FINISHED"}
        assert sum(o.type == "VOLUME" for o in bpy.data.objects) == 1
        volume = bpy.data.objects["Ball Soft Shell Hypertexture"]
        volume.data.grids.load()
        bpy.context.view_layer.update()
        corners = np.array([tuple(c) for c in volume.bound_box])
        assert (corners.max(0) > 1.5).all()  # the new, thicker shell (the first reached 1.3)
        assert Path(volume.data.filepath).name.startswith(".Ball_soft_shell.v")
        assert Path(volume.data.filepath).samefile(path)  # the same file, under a name not read before
    links = sorted(p.name for p in tmp_path.iterdir() if p.name.startswith("."))
    assert len(links) <= 2  # the links no volume reads any more are gone


def _render(scene, size=64, samples=8):
    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    scene.collection.objects.link(camera)
    camera.location = (0.0, -6.0, 0.0)
    camera.rotation_euler = (math.pi / 2, 0.0, 0.0)
    camera.data.lens = 60
    scene.camera = camera
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = samples
    scene.cycles.use_denoising = False
    scene.cycles.seed = 1
    scene.render.resolution_x = scene.render.resolution_y = size
    scene.render.resolution_percentage = 100
    scene.render.image_settings.file_format = "OPEN_EXR"
    bpy.ops.render.render()
    path = bpy.app.tempdir + "hyper.exr"
    bpy.data.images["Render Result"].save_render(path)
    bpy.data.objects.remove(camera)
    return images.read_image(path, kind="data")[:, :, :3].mean(axis=2)


def _lit_world(scene, strength):
    world = bpy.data.worlds.new("Light")
    scene.world = world
    world.color = (strength,) * 3
    if world.node_tree is not None:
        background = next(n for n in world.node_tree.nodes if n.type == "BACKGROUND")
        background.inputs["Color"].default_value = (strength, strength, strength, 1.0)
    world.cycles.sampling_method = "NONE"


@needs_vdb
def test_fur_changes_the_render_only_round_the_silhouette_and_fire_glows(scene, tmp_path):
    obj = _sphere(subdivisions=3)
    _lit_world(scene, 1.0)
    # The ball glows a flat grey, so that it looks the same whatever light the fur takes from it: what
    # changes is only what the fur hides.
    glow = bpy.data.materials.new("Glow")
    if glow.node_tree is None:
        glow.use_nodes = True
    glow.node_tree.nodes.clear()
    emission = glow.node_tree.nodes.new("ShaderNodeEmission")
    emission.inputs["Color"].default_value = (0.3, 0.3, 0.3, 1.0)
    glow.node_tree.links.new(emission.outputs["Emission"], glow.node_tree.nodes.new(
        "ShaderNodeOutputMaterial").inputs["Surface"])
    obj.data.materials.append(glow)
    bare = _render(scene)
    settings = bpy.context.scene.textury
    settings.hyper_params.fur.length = 0.25
    assert bpy.ops.textury.bake_hypertexture(hypertexture="FUR", voxel_size=0.03, output_folder=str(tmp_path),
                                             params_from_scene=True) == {"FINISHED"}
    furry = _render(scene)
    columns, rows = np.meshgrid(np.arange(64) + 0.5, np.arange(64) + 0.5)
    # The ball's outline on the picture: 60 mm lens, 36 mm sensor, 6 units away.
    radius_pixels = 1.0 / (6.0 * 36.0 / 60.0) * 64
    from_centre = np.hypot(columns - 32, rows - 32)
    difference = np.abs(furry - bare)
    shell_pixels = 0.25 / (6.0 * 36.0 / 60.0) * 64
    rim = difference[np.abs(from_centre - radius_pixels) < 4].mean()
    face = difference[from_centre < radius_pixels - 6].mean()
    halo = difference[(from_centre > radius_pixels + 1) & (from_centre < radius_pixels + shell_pixels - 1)]
    # Seen head on, a strand shows only its tip; at the silhouette a ray crosses the shell at a grazing
    # angle, through many strands: the change is round the outline, the face keeps most of its look, the
    # fur stands out beyond the bare outline and nothing changes beyond its reach.
    assert rim > 4 * face
    assert halo.mean() > 0.02
    assert difference[from_centre > radius_pixels + shell_pixels + 3].max() < 1e-6
    # Fire in the dark: it glows.
    for volume in [o for o in bpy.data.objects if o.type == "VOLUME"]:
        bpy.data.objects.remove(volume)
    bpy.context.view_layer.update()
    _lit_world(scene, 0.0)
    select_only(obj)
    assert bpy.ops.textury.bake_hypertexture(hypertexture="FIRE", voxel_size=0.04, output_folder=str(tmp_path),
                                             animate=True, frame_start=1, frame_end=2) == {"FINISHED"}
    assert (tmp_path / "Ball_fire_0001.vdb").is_file() and (tmp_path / "Ball_fire_0002.vdb").is_file()
    volume = bpy.data.objects["Ball Fire Hypertexture"]
    assert volume.data.is_sequence and volume.data.frame_duration == 2
    scene.frame_set(1)
    glow = _render(scene, samples=4)
    assert glow.max() > 0.05 and (glow > 0.01).mean() > 0.05  # a black world and no light: the fire's own glow


def test_the_operator_refuses_what_it_cannot_grow_on(scene, tmp_path):
    bpy.ops.object.empty_add()
    select_only(bpy.context.active_object)
    poll = operators.TEXTURY_OT_bake_hypertexture.poll(bpy.context)
    assert poll is False
