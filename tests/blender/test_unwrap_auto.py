# SPDX-License-Identifier: GPL-3.0-or-later
"""UNFOLD, ATLAS and AUTO through textury.map_uv on the bundled samples."""

import bpy
import numpy as np
import pytest

from addon.core.uv import distortion
from tests.blender.helpers import load_sample, map_selected_faces, slow_arrays, uv_of


def _summary(obj, layer):
    arrays = slow_arrays(obj.data)
    return distortion.measure(arrays.positions, arrays.corner_vert, arrays.face_start, uv_of(obj.data, layer)).summary()


@pytest.mark.parametrize(("sample", "expected"), [
    ("can", ("Cylindrical", "Unfold")), ("globe", ("Spherical",)), ("globe_ico", ("Spherical",)),
    ("crate", ("Cube",)), ("lamp_shade", ("Unfold",)), ("ring", ("Atlas",)), ("monkey", ("Atlas",)),
])
def test_auto_chooses_what_fits_each_sample_and_says_why(scene, sample, expected, capsys):
    obj = load_sample(sample)
    assert bpy.ops.textury.map_uv(mapping="AUTO", uv_layer="Auto") == {"FINISHED"}
    summary = _summary(obj, "Auto")
    assert summary.flipped == 0 and summary.degenerate == 0
    if expected == ("Atlas",):  # the atlas keeps every chart apart
        assert summary.overlapping == 0
    assert np.isfinite(uv_of(obj.data, "Auto")).all()
    chosen = {"Cylindrical": "cylindrical", "Unfold": "unfold", "Spherical": "spherical", "Cube": "cube",
              "Atlas": "atlas (fast)"}
    assert any(f"AUTO chose {chosen[name]}:" in message for name in expected for message in _reports(capsys))


def _reports(capsys):
    """The operator's reports as Blender prints them in background mode."""
    return [line for line in capsys.readouterr().out.splitlines() if "AUTO chose" in line] or [""]


def test_unfold_of_the_lamp_shade_keeps_lengths(scene):
    obj = load_sample("lamp_shade")
    assert bpy.ops.textury.map_uv(mapping="UNFOLD", uv_layer="Unrolled") == {"FINISHED"}
    summary = _summary(obj, "Unrolled")
    assert abs(summary.linf - 1) < 1e-5 and summary.clean


@pytest.mark.parametrize("preset", ["FAST", "BALANCED", "QUALITY"])
def test_every_atlas_preset_gives_the_monkey_clean_charts(scene, preset):
    obj = load_sample("monkey")
    assert bpy.ops.textury.map_uv(mapping="ATLAS", uv_layer="Atlas", unwrap_preset=preset) == {"FINISHED"}
    summary = _summary(obj, "Atlas")
    assert summary.clean and summary.l2 < 1.2
    uv = uv_of(obj.data, "Atlas")
    assert uv.min() >= 0 and uv.max() <= 1


def test_xatlas_writes_only_the_named_layer(scene):
    obj = load_sample("monkey")
    before = uv_of(obj.data, obj.data.uv_layers.active.name).copy() if obj.data.uv_layers else None
    assert bpy.ops.textury.map_uv(mapping="ATLAS", uv_layer="Atlas") == {"FINISHED"}
    assert _summary(obj, "Atlas").flipped == 0
    if before is not None:
        assert uv_of(obj.data, obj.data.uv_layers[0].name).tobytes() == before.tobytes()


@pytest.mark.parametrize(("kind", "preset"), [("UNFOLD", "BALANCED"), ("ATLAS", "BALANCED"), ("ATLAS", "FAST"),
                                             ("AUTO", "BALANCED")])
def test_edit_mode_unwraps_only_the_selected_faces(scene, kind, preset):
    obj = load_sample("lamp_shade")
    mesh = obj.data
    assert bpy.ops.textury.map_uv(mapping="PLANAR", uv_layer="UVMap") == {"FINISHED"}
    selected = np.zeros(len(mesh.polygons), dtype=bool)
    selected[: len(selected) // 2] = True
    original, uv, corner_selected = map_selected_faces(obj, selected, mapping=kind, unwrap_preset=preset)
    assert uv[~corner_selected].tobytes() == original[~corner_selected].tobytes()
    assert not np.allclose(uv[corner_selected], original[corner_selected])
    assert np.isfinite(uv).all()


def _grid_object(cuts=5):
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=cuts + 1, y_subdivisions=cuts + 1, size=2.0)
    return bpy.context.active_object


def test_seams_and_edges_are_read_from_blenders_own_tables(scene):
    from addon.blender import mesh_io  # noqa: PLC0415
    from addon.core import meshdata  # noqa: PLC0415

    obj = load_sample("monkey")
    mesh = obj.data
    assert mesh_io.read_seams(mesh).shape == (0, 2)  # no mark: no seam attribute at all
    marked = np.arange(0, len(mesh.edges), 7)
    for index in marked:
        mesh.edges[int(index)].use_seam = True
    # Against the per-element path, edge by edge.
    expected = sorted(tuple(sorted(mesh.edges[int(i)].vertices)) for i in marked)
    assert sorted(tuple(sorted(pair)) for pair in mesh_io.read_seams(mesh).tolist()) == expected
    arrays = mesh_io.read_mesh(mesh, edges=True)
    table = arrays.mesh_edges()
    found = meshdata.edges(arrays.corner_vert, arrays.face_start)
    assert sorted(map(tuple, table.vertices[table.faces > 0].tolist())) == sorted(map(tuple, found.vertices.tolist()))
    # Every corner's edge joins its vertex and the next corner's; lookups find Blender's own edge index.
    ends = np.sort(np.stack([arrays.corner_vert, arrays.corner_vert[table.next_corner]], axis=1), axis=1)
    assert np.array_equal(table.vertices[table.corner_edge], ends)
    assert np.array_equal(table.lookup(mesh_io.read_seams(mesh)), np.sort(marked))


def test_the_fast_atlas_cuts_along_marked_seams(scene):
    from addon.blender import mesh_io  # noqa: PLC0415

    obj = _grid_object()
    mesh = obj.data
    line = [e.index for e in mesh.edges
            if all(abs(mesh.vertices[v].co.x) < 1e-6 for v in e.vertices)]  # the middle line x = 0
    assert len(line) == 6
    for index in line:
        mesh.edges[index].use_seam = True
    assert bpy.ops.textury.map_uv(mapping="ATLAS", unwrap_preset="FAST", uv_layer="Atlas") == {"FINISHED"}
    arrays = slow_arrays(mesh)
    uv = uv_of(mesh, "Atlas")
    edges, seam = distortion.seam_edges(arrays.corner_vert, arrays.face_start, uv)
    cut = {tuple(pair) for pair in edges.vertices[seam].tolist()}
    assert cut == {tuple(sorted(mesh.edges[i].vertices)) for i in line}
    summary = _summary(obj, "Atlas")
    assert summary.clean and summary.linf == pytest.approx(1.0, abs=1e-5)  # a flat grid, seen straight on
    # The same grid with the seams ignored is one chart: no cut at all.
    assert bpy.ops.textury.map_uv(mapping="ATLAS", unwrap_preset="FAST", uv_layer="Atlas",
                                  respect_seams=False) == {"FINISHED"}
    assert not distortion.seam_edges(arrays.corner_vert, arrays.face_start, uv_of(mesh, "Atlas"))[1].any()
    assert mesh_io.read_seams(mesh).shape == (6, 2)  # the marks are the user's: left as they were
