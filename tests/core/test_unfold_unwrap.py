# SPDX-License-Identifier: GPL-3.0-or-later
"""Isometric unfolding, the xatlas adapter and AUTO on meshes whose answers are known."""

import numpy as np
import pytest

from addon.core.errors import MeshError, OptionError
from addon.core.io import xatlas_adapter
from addon.core.uv import auto, distortion, mapping, unfold, unwrap
from tests.core import meshes


def _measure(mesh, uv):
    return distortion.measure(mesh.positions, mesh.corner_vert, mesh.face_start, uv)


@pytest.mark.parametrize("mesh", [meshes.tube(24, 6), meshes.cone(32, 5), meshes.cone(16, 3, apex=False)],
                         ids=["cylinder side", "cone", "lampshade"])
def test_developable_surfaces_unfold_isometrically(mesh):
    result = unfold.unfold(mesh.positions, mesh.corner_vert, mesh.face_start)
    measured = _measure(mesh, result.corner_xy)
    assert measured.scale == pytest.approx(1.0, abs=1e-12)  # lengths are kept, not just their ratios
    np.testing.assert_allclose(measured.stretch_max, 1.0, atol=1e-9)
    np.testing.assert_allclose(measured.stretch_min, 1.0, atol=1e-9)
    summary = measured.summary()
    assert summary.clean and result.islands == 1
    # Through the planar formula into the unit square (float32 UVs): still within 1e-5 of an isometry.
    uv, report = mapping.map_mesh(mesh, mapping.MappingOptions(mapping="UNFOLD"))
    assert uv.min() >= 0 and uv.max() <= 1 and "1 island" in report.summary()
    assert abs(_measure(mesh, uv).summary().linf - 1) < 1e-5


def test_the_side_of_a_tube_has_one_cut_from_rim_to_rim():
    mesh = meshes.tube(24, 6)
    result = unfold.unfold(mesh.positions, mesh.corner_vert, mesh.face_start)
    edges, seam = distortion.seam_edges(mesh.corner_vert, mesh.face_start, result.corner_xy)
    # One straight cut: one edge per band of quads, all on the same vertical line of the tube.
    assert result.cut_edges == seam.sum() == 6
    ends = mesh.positions[edges.vertices[seam]]
    np.testing.assert_allclose(ends[:, :, :2], np.broadcast_to(ends[0, 0, :2], ends[:, :, :2].shape), atol=1e-12)
    width, height = np.ptp(result.corner_xy, axis=0)
    assert width == pytest.approx(24 * 2 * np.sin(np.pi / 24))  # the unrolled perimeter
    assert height == pytest.approx(2.0)  # +Z runs up +v


def test_a_box_unfolds_into_a_net():
    mesh = meshes.box(1, size=(2.0, 1.0, 0.5))
    result = unfold.unfold(mesh.positions, mesh.corner_vert, mesh.face_start)
    measured = _measure(mesh, result.corner_xy)
    assert measured.summary().clean and result.islands == 1
    np.testing.assert_allclose(measured.stretch_max, 1.0, atol=1e-12)
    # A net of six rectangles: its area is the box's; of the seven cut edges of a cube's net, those split
    # at both ends are seams (an edge ending at a leaf of the cut tree is not split there).
    assert np.abs(measured.uv_area).sum() == pytest.approx(2 * (2 * 1 + 2 * 0.5 + 1 * 0.5))
    assert 0 < result.cut_edges <= 7


def test_seams_split_the_walk_into_islands_laid_side_by_side():
    mesh = meshes.capped_cylinder(12)
    rims = np.array([[s, (s + 1) % 12] for s in range(12)] + [[12 + s, 12 + (s + 1) % 12] for s in range(12)])
    result = unfold.unfold(mesh.positions, mesh.corner_vert, mesh.face_start, rims)
    assert result.islands == 3
    assert _measure(mesh, result.corner_xy).summary().clean


def test_the_walk_is_vectorised_by_layers():
    mesh = meshes.tube(200, 100)  # 20 000 faces
    result = unfold.unfold(mesh.positions, mesh.corner_vert, mesh.face_start)
    assert result.layers < 400  # one NumPy step per layer of the breadth-first walk, not per face
    assert _measure(mesh, result.corner_xy).summary().linf == pytest.approx(1.0, abs=1e-9)


def test_xatlas_unwraps_a_torus_without_flips_or_overlaps():
    mesh = meshes.torus(32, 16)
    result = unwrap.unwrap(mesh.positions, mesh.corner_vert, mesh.face_start)
    summary = _measure(mesh, result.corner_uv).summary()
    assert summary.clean and summary.l2 < 1.1
    assert result.charts >= 1 and result.corner_uv.min() >= 0 and result.corner_uv.max() <= 1


def test_xatlas_charts_never_cross_marked_seams():
    mesh = meshes.torus(24, 12)
    minor = [[j, (j + 1) % 12] for j in range(12)]  # one minor circle (vertex (i, j) is i * 12 + j)
    major = [[i * 12, ((i + 1) % 24) * 12] for i in range(24)]  # the outer equator
    ring = np.array(minor + major)
    result = unwrap.unwrap(mesh.positions, mesh.corner_vert, mesh.face_start, ring)
    mesh_edges, seam = distortion.seam_edges(mesh.corner_vert, mesh.face_start, result.corner_uv)
    assert seam[mesh_edges.lookup(ring)].all()


def test_a_crash_or_a_cancel_in_xatlas_is_an_error_not_the_end(monkeypatch):
    mesh = meshes.torus(12, 6)
    monkeypatch.setattr(xatlas_adapter, "_CHILD", "import os; os.abort()")
    with pytest.raises(MeshError, match="xatlas stopped on this mesh"):
        unwrap.unwrap(mesh.positions, mesh.corner_vert, mesh.face_start)
    monkeypatch.setattr(xatlas_adapter, "_CHILD", "import time; time.sleep(60)")
    with pytest.raises(InterruptedError):
        unwrap.unwrap(mesh.positions, mesh.corner_vert, mesh.face_start, progress=lambda fraction: False)
    with pytest.raises(TimeoutError):
        unwrap.unwrap(mesh.positions, mesh.corner_vert, mesh.face_start, timeout=0.2)


def test_bad_meshes_never_reach_xatlas():
    mesh = meshes.torus(12, 6)
    positions = mesh.positions.copy()
    positions[3] = np.nan
    with pytest.raises(MeshError, match="NaN"):
        unwrap.unwrap(positions, mesh.corner_vert, mesh.face_start)
    with pytest.raises(MeshError, match="no faces"):
        unwrap.unwrap(positions, np.zeros(0, np.int32), np.zeros(0, np.int32))


def test_auto_picks_what_fits_the_shape():
    options = mapping.MappingOptions()
    assert auto.choose(meshes.uv_sphere(24, 12), options).mapping == "SPHERICAL"
    assert auto.choose(meshes.capped_cylinder(24), options).mapping in ("CYLINDRICAL", "UNFOLD")
    assert auto.choose(meshes.cone(24, 4, apex=False), options).mapping == "UNFOLD"
    torus = auto.choose(meshes.torus(24, 12), options)
    assert torus.mapping == "ATLAS" and torus.chosen.mapping == "FAST"
    assert _measure(meshes.torus(24, 12), torus.corner_uv).summary().clean
    assert torus.reason.startswith("atlas (fast): the clean layout") and "not clean" in torus.reason
    # With xatlas among the candidates (a Balanced preset) it is tried too.
    balanced = auto.choose(meshes.torus(24, 12), mapping.MappingOptions(unwrap_preset="BALANCED"))
    assert any(c.mapping == "XATLAS" and c.summary is not None for c in balanced.candidates)


def test_a_spent_budget_still_gives_the_clean_fast_atlas_and_says_so():
    choice = auto.choose(meshes.torus(24, 12), mapping.MappingOptions(unwrap_preset="BALANCED"), budget=1e-9)
    assert choice.chosen.mapping == "FAST" and choice.chosen.clean
    skipped = [c for c in choice.candidates if c.mapping != "FAST"]
    assert skipped and all("budget" in c.note and c.summary is None for c in skipped)
    assert "the time budget ran out" in choice.reason
    with pytest.raises(OptionError, match="time budget"):
        auto.choose(meshes.torus(24, 12), mapping.MappingOptions(), budget=0.0)


def test_bad_meshes_get_clear_notes_or_errors():
    # A zero-area face, a loose vertex and three faces on one edge.
    positions = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [9, 9, 9], [2, 0, 0]])
    corner_vert = np.array([0, 1, 2, 1, 0, 3, 0, 1, 4, 0, 1, 6])
    face_start = np.array([0, 3, 6, 9])
    mesh = meshes.MeshArrays(positions, corner_vert, face_start)
    for kind, preset in (("UNFOLD", "BALANCED"), ("ATLAS", "BALANCED"), ("ATLAS", "FAST")):
        mesh = meshes.MeshArrays(positions, corner_vert, face_start)  # nothing cached from the run before
        uv, report = mapping.map_mesh(mesh, mapping.MappingOptions(mapping=kind, unwrap_preset=preset))
        text = report.summary()
        assert np.isfinite(uv).all()
        assert "1 faces of zero area" in text and "non-manifold edges" in text and "1 loose vertices" in text
    broken = meshes.MeshArrays(np.where(np.arange(7)[:, None] == 2, np.nan, positions), corner_vert, face_start)
    for call in (lambda: auto.choose(broken, mapping.MappingOptions()),
                 lambda: mapping.map_mesh(broken, mapping.MappingOptions(mapping="UNFOLD")),
                 lambda: mapping.map_mesh(broken, mapping.MappingOptions(mapping="ATLAS", unwrap_preset="FAST"))):
        with pytest.raises(MeshError, match="NaN"):
            call()
    flat = meshes.MeshArrays(np.zeros((4, 3)), np.array([0, 1, 2, 0, 2, 3]), np.array([0, 3]))
    with pytest.raises(MeshError, match="zero area"):
        mapping.map_mesh(flat, mapping.MappingOptions(mapping="ATLAS", unwrap_preset="FAST"))


def test_auto_stops_xatlas_at_the_end_of_its_budget(monkeypatch):
    monkeypatch.setattr(xatlas_adapter, "_CHILD", "import time; time.sleep(60)")
    monkeypatch.setattr(auto, "XATLAS_SECONDS_PER_TRIANGLE", 0.0)
    candidates, _ = auto.evaluate(meshes.torus(12, 6), mapping.MappingOptions(unwrap_preset="BALANCED"), budget=1.5)
    xatlas = next(c for c in candidates if c.mapping == "XATLAS")
    assert xatlas.note.startswith("stopped:") and "time budget" in xatlas.note and xatlas.summary is None


@pytest.mark.parametrize("scale", [1e12, 1e-9])
def test_xatlas_gives_the_same_clean_layout_at_any_size(scale):
    torus = meshes.torus(16, 8)
    big = meshes.MeshArrays(torus.positions * scale, torus.corner_vert, torus.face_start)
    uv, report = mapping.map_mesh(big, mapping.MappingOptions(mapping="ATLAS", unwrap_preset="BALANCED"))
    reference, _ = mapping.map_mesh(torus, mapping.MappingOptions(mapping="ATLAS", unwrap_preset="BALANCED"))
    assert "xatlas:" in report.summary() and _measure(torus, uv).summary().clean
    np.testing.assert_allclose(uv, reference, atol=1e-5)


def test_a_stray_face_far_away_still_gets_a_clean_atlas_within_the_time_limit(monkeypatch):
    # One face a billion units from the rest: xatlas sees the rest shrunk to a point and gives up (or
    # collapses it), and the Fast atlas, which packs charts by their own sizes, takes over.
    torus = meshes.torus(16, 8)
    positions = np.concatenate([torus.positions, [[1e9, 0, 0], [1e9, 1, 0], [1e9, 0, 1]]])
    corner_vert = np.concatenate([torus.corner_vert, len(torus.positions) + np.arange(3)])
    face_start = np.append(torus.face_start, len(torus.corner_vert))
    stray = meshes.MeshArrays(positions, corner_vert, face_start)
    monkeypatch.setattr(xatlas_adapter, "TIME_LIMIT_SECONDS", 20.0)
    monkeypatch.setattr(xatlas_adapter, "TIME_LIMIT_PER_TRIANGLE", 0.0)
    uv, report = mapping.map_mesh(stray, mapping.MappingOptions(mapping="ATLAS", unwrap_preset="BALANCED"))
    assert "so the Fast atlas was used instead" in report.summary() and "projection charts" in report.summary()
    assert np.isfinite(uv).all() and _measure(stray, uv).summary().clean


def test_an_ngon_of_two_thousand_corners_maps_cleanly_in_every_atlas():
    angle = np.linspace(0, 2 * np.pi, 2000, endpoint=False)
    disc = meshes.MeshArrays(np.stack([np.cos(angle), np.sin(angle), np.zeros(2000)], axis=1), np.arange(2000),
                             np.array([0]))
    for preset in ("FAST", "BALANCED"):
        uv, report = mapping.map_mesh(disc, mapping.MappingOptions(mapping="ATLAS", unwrap_preset=preset))
        summary = _measure(disc, uv).summary()
        assert summary.clean and summary.l2 == pytest.approx(1.0, abs=1e-3), (preset, report.summary())
        assert 0.5 < summary.usage <= 1.0


def test_an_unfolding_that_would_lie_over_itself_is_an_error_not_a_layout():
    # A flat strip wound one and a half times round: developable, yet unrolled it covers itself.
    from tests.core.test_charts import _ramp  # noqa: PLC0415

    ramp = _ramp(turns=1.5, rise=0.0)
    with pytest.raises(MeshError, match="overlapping faces.*does not unroll into the plane without folding"):
        mapping.map_mesh(ramp, mapping.MappingOptions(mapping="UNFOLD"))
