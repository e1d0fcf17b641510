# SPDX-License-Identifier: GPL-3.0-or-later
"""Projection charts (the Atlas mapping's Fast preset) on meshes whose answers are known."""

import numpy as np
import pytest

from addon.core import meshdata
from addon.core.errors import MeshError
from addon.core.uv import charts, distortion, mapping, overlap
from tests.core import meshes


def _measure(mesh, uv):
    return distortion.measure(mesh.positions, mesh.corner_vert, mesh.face_start, uv)


def _grid(columns, rows, height=None):
    """A plane of quads over [0, columns] x [0, rows]; ``height(x, y)`` lifts it."""
    x, y = np.meshgrid(np.arange(columns + 1.0), np.arange(rows + 1.0), indexing="xy")
    z = np.zeros_like(x) if height is None else height(x, y)
    positions = np.stack([x.ravel(), y.ravel(), z.ravel()], axis=1)
    faces = [(r * (columns + 1) + c, r * (columns + 1) + c + 1, (r + 1) * (columns + 1) + c + 1,
              (r + 1) * (columns + 1) + c) for r in range(rows) for c in range(columns)]
    return meshes._mesh(positions, faces, "Grid")


def _ramp(turns=1.5, steps_per_turn=24, inner=1.0, outer=2.0, rise=0.3):
    """A spiral ramp (a strip of a helicoid): every face looks up, and seen from above it lies over
    itself after one turn."""
    steps = int(turns * steps_per_turn)
    angle = np.linspace(0.0, 2 * np.pi * turns, steps + 1)
    rings = []
    for radius in (inner, outer):
        rings.append(np.stack([radius * np.cos(angle), radius * np.sin(angle), rise * angle / (2 * np.pi)], axis=1))
    positions = np.concatenate(rings)
    faces = [(k, k + 1, steps + 2 + k, steps + 1 + k)[::-1] for k in range(steps)]
    return meshes._mesh(positions, faces, "Ramp")


def _charts_are_apart(layout, mesh, gap):
    """Every two charts at least ``gap`` apart along u or v: the faces' sides are sampled at a tenth of
    the gap, and no two samples of different charts come closer (charts are nested, so their boxes may
    overlap; the outlines may not)."""
    sizes = meshdata.face_sizes(mesh.face_start, mesh.corner_vert.shape[0])
    corner_chart = np.repeat(layout.chart_of_face, sizes)
    following = np.arange(1, mesh.corner_vert.shape[0] + 1)
    following[np.r_[mesh.face_start[1:], mesh.corner_vert.shape[0]] - 1] = mesh.face_start
    a, b = layout.corner_uv, layout.corner_uv[following]
    steps = np.maximum(np.ceil(np.abs(b - a).max(axis=1) / (gap / 10)).astype(int), 1)
    owner = np.repeat(np.arange(a.shape[0]), steps + 1)
    t = (np.arange(owner.shape[0]) - np.repeat(np.cumsum(steps + 1) - (steps + 1), steps + 1)) / steps[owner]
    points = a[owner] + t[:, None] * (b - a)[owner]
    chart = corner_chart[owner]
    cell = np.floor(points / gap).astype(np.int64)
    for dx in (-1, 0, 1):
        for dy in (-1, 0, 1):
            key = (cell[:, 0] + dx) * 1_000_003 + cell[:, 1] + dy
            own = cell[:, 0] * 1_000_003 + cell[:, 1]
            order = np.argsort(own)
            begin = np.searchsorted(own[order], key, "left")
            end = np.searchsorted(own[order], key, "right")
            count = end - begin
            i = np.repeat(np.arange(points.shape[0]), count)
            j = order[np.repeat(begin, count) + np.arange(i.shape[0]) - np.repeat(np.cumsum(count) - count, count)]
            other = chart[i] != chart[j]
            distance = np.abs(points[i[other]] - points[j[other]]).max(axis=1)
            assert distance.min(initial=np.inf) >= gap * 0.9 * (1 - 1e-6)


def test_a_flat_plane_is_one_chart_kept_exactly():
    mesh = _grid(6, 4)
    layout = charts.layout(mesh)
    measured = _measure(mesh, layout.corner_uv)
    assert layout.charts == 1 and layout.rounds == 1
    np.testing.assert_allclose(measured.stretch_max, 1.0, atol=1e-12)
    np.testing.assert_allclose(measured.stretch_min, 1.0, atol=1e-12)
    # Turned to its principal axes (the long side along u) and fitted into the square with its padding.
    width, height = np.ptp(layout.corner_uv, axis=0)
    assert 1 - 2.1 / 1024 < width <= 1 - 2 / 1024 and height == pytest.approx(width * 4 / 6)
    assert layout.corner_uv.min() >= 1 / 1024 * (1 - 1e-9)  # half the padding from the border


def test_a_box_becomes_six_exact_charts_with_padding_between():
    mesh = meshes.box(2, size=(2.0, 1.0, 0.5))
    layout = charts.layout(mesh, resolution=256, padding=4)
    measured = _measure(mesh, layout.corner_uv)
    assert layout.charts == 6
    # Each side is seen straight on: lengths are kept exactly, up to the atlas's one scale.
    np.testing.assert_allclose(measured.stretch_max, 1.0, atol=1e-9)
    np.testing.assert_allclose(measured.stretch_min, 1.0, atol=1e-9)
    assert measured.summary().clean
    _charts_are_apart(layout, mesh, 4 / 256)
    assert layout.utilization == pytest.approx(np.abs(measured.uv_area).sum(), rel=1e-9)


@pytest.mark.parametrize("mesh", [meshes.torus(48, 24), meshes.uv_sphere(32, 16), meshes.icosphere()],
                         ids=["torus", "sphere", "icosphere"])
def test_curved_meshes_get_clean_charts_of_low_stretch(mesh):
    layout = charts.layout(mesh)
    measured = _measure(mesh, layout.corner_uv)
    summary = measured.summary()
    assert summary.flipped == 0 and summary.overlapping == 0 and summary.degenerate == 0
    assert layout.corner_uv.min() >= 0 and layout.corner_uv.max() <= 1
    # No face is seen more than MAX_TILT_DEGREES off: its stretch stays below 1 / cos of that tilt.
    assert summary.linf < 1 / np.cos(np.radians(charts.MAX_TILT_DEGREES))
    assert summary.l2 < 1.05
    _charts_are_apart(layout, mesh, 2 / 1024)


def test_seams_cut_charts():
    mesh = _grid(6, 4)
    seam = np.array([[3 + 7 * r, 3 + 7 * (r + 1)] for r in range(4)])  # the line x = 3 from bottom to top
    layout = charts.layout(mesh, seams=seam)
    assert layout.charts == 2
    x = mesh.positions[mesh.corner_vert[mesh.face_start], 0]
    assert np.array_equal(layout.chart_of_face, (x >= 3).astype(int)) or np.array_equal(
        layout.chart_of_face, (x < 3).astype(int))


def test_a_spiral_ramp_that_lies_over_itself_is_cut_until_nothing_overlaps():
    mesh = _ramp()
    normals = meshdata.newell_normals(mesh.positions, mesh.corner_vert, mesh.face_start, np.float64)
    assert (normals[:, 2] > 0.8).all()  # every face looks up: one direction, one chart before the check
    layout = charts.layout(mesh)
    summary = _measure(mesh, layout.corner_uv).summary()
    assert layout.rounds > 1 and layout.charts >= 2
    assert summary.overlapping == 0 and summary.flipped == 0


def test_the_fold_check_clears_a_ring_and_an_annulus_and_catches_a_ramp_of_more_than_a_turn():
    ring = _ramp(turns=1.0, steps_per_turn=24)  # exactly one turn: the ends meet, nothing overlaps
    more = _ramp(turns=1.25, steps_per_turn=24)
    for mesh, folded in ((ring, False), (more, True)):
        uv = mesh.positions[mesh.corner_vert, :2]
        mesh_edges = meshdata.edges(mesh.corner_vert, mesh.face_start)
        assert overlap.certified_clean(uv, mesh.corner_vert, mesh.face_start, mesh_edges) == (not folded)
        found = overlap.layout_faces(uv, mesh.corner_vert, mesh.face_start, mesh_edges, one_way=True)
        assert found.any() == folded
    # An annulus (two loops, the hole turning clockwise) covers nothing twice.
    annulus = meshes.tube(24, 1)  # seen along its axis it is a circle: flatten it into a ring
    flat = annulus.positions.copy()
    scale = np.where(flat[:, 2] > 0, 2.0, 1.0)
    flat[:, :2] *= scale[:, None]
    uv = flat[annulus.corner_vert, :2]
    signed = meshes.signed_uv_area(uv, annulus.face_start)
    if (signed < 0).all():  # the tube's faces may run the other way round: mirror to keep them positive
        uv = uv * np.array([1.0, -1.0])
    assert (meshes.signed_uv_area(uv, annulus.face_start) > 0).all()
    mesh_edges = meshdata.edges(annulus.corner_vert, annulus.face_start)
    assert overlap.certified_clean(uv, annulus.corner_vert, annulus.face_start, mesh_edges)


@pytest.mark.parametrize("graph", ["random", "chain backwards", "star", "two stars"])
def test_pair_components_agree_with_linked_components(graph):
    rng = np.random.default_rng(3)
    n = 500
    if graph == "random":
        first, second = rng.integers(0, n, 400), rng.integers(0, n, 400)
    elif graph == "chain backwards":  # the smallest label has the longest way to go
        first, second = np.arange(n - 1, 0, -1), np.arange(n - 2, -1, -1)
    elif graph == "star":  # one label hooked by every pair at once
        first, second = np.full(n - 1, n - 1), np.arange(n - 1)
    else:
        first = np.concatenate([np.full(200, 499), np.full(200, 250), [499]])
        second = np.concatenate([np.arange(200), np.arange(260, 460), [250]])
    by_pairs = meshdata.pair_components(first, second, n)
    element = np.concatenate([first, second])
    link = np.concatenate([np.arange(first.shape[0]), np.arange(first.shape[0])])
    assert np.array_equal(by_pairs, meshdata.linked_components(element, link, n))


def test_area_vectors_are_newell_normals_times_twice_the_area():
    mesh = meshes.torus(12, 6)
    vectors = meshdata.area_vectors(mesh.corner_xyz(), mesh.face_start)
    normals = meshdata.newell_normals(mesh.positions, mesh.corner_vert, mesh.face_start, np.float64)
    np.testing.assert_allclose(vectors / np.linalg.norm(vectors, axis=1, keepdims=True), normals, atol=1e-12)
    triangles = meshdata.fan_triangles(mesh.face_start, mesh.n_corners)
    p = mesh.positions[mesh.corner_vert[triangles]]
    doubled = np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)
    planar_quads = np.add.reduceat(doubled, np.arange(0, doubled.shape[0], 2))
    np.testing.assert_allclose(np.linalg.norm(vectors, axis=1), planar_quads, rtol=1e-9)


def test_the_fast_atlas_preset_maps_through_projection_charts():
    mesh = meshes.torus(48, 24)
    uv, report = mapping.map_mesh(mesh, mapping.MappingOptions(mapping="ATLAS", unwrap_preset="FAST"))
    assert "projection charts" in report.summary()
    summary = _measure(mesh, uv).summary()
    assert summary.clean and summary.l2 < 1.05


def test_triangle_vectors_follow_the_triangles_that_tile_each_face():
    mesh = meshes._mesh(np.random.default_rng(5).normal(size=(9, 3)), [[0, 1, 2], [2, 3, 4, 5], [5, 6, 7, 8, 0, 1]],
                        "Mixed")
    sizes = meshdata.face_sizes(mesh.face_start, mesh.n_corners).astype(np.int64)
    corners = mesh.triangles()
    vectors, face_of = charts._triangle_vectors(mesh.corner_xyz(), corners, sizes, mesh.area_vectors())
    p = mesh.positions[mesh.corner_vert[corners]]
    np.testing.assert_allclose(vectors, np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), atol=1e-12)
    assert face_of.tolist() == [0, 1, 1, 2, 2, 2, 2]


def test_area_vectors_of_triangles_quads_and_ngons_agree_with_newell():
    rng = np.random.default_rng(11)
    mesh = meshes._mesh(rng.normal(size=(12, 3)), [[0, 1, 2], [3, 4, 5, 6], [6, 7, 8, 9, 10, 11, 0], [1, 5, 9, 2]],
                        "Mixed")
    x, y, z = mesh.corner_xyz()
    following = meshdata.next_corners(mesh.face_start, mesh.n_corners)
    p = np.stack([x, y, z], axis=1)
    newell = np.add.reduceat(np.cross(p, p[following]), mesh.face_start, axis=0)  # sum of p_i x p_(i+1)
    np.testing.assert_allclose(meshdata.area_vectors(mesh.corner_xyz(), mesh.face_start), newell, atol=1e-12)


@pytest.mark.parametrize("mesh", [meshes.torus(48, 24), meshes.uv_sphere(32, 16)], ids=["torus", "sphere"])
def test_neighbouring_charts_merge_while_every_face_stays_within_the_bound(mesh):
    layout = charts.layout(mesh)
    vectors = mesh.area_vectors()
    # Before merging: one chart per connected run of faces with the same direction.
    direction = charts.cluster_directions(vectors)
    mesh_edges = meshdata.edges(mesh.corner_vert, mesh.face_start)
    sizes = meshdata.face_sizes(mesh.face_start, mesh.n_corners)
    first, second = charts.edge_faces(mesh_edges, np.repeat(np.arange(mesh.n_faces), sizes))
    joined = (mesh_edges.faces == 2) & (direction[first] == direction[second])
    runs = meshdata.pair_components(first[joined], second[joined], mesh.n_faces).max() + 1
    assert layout.charts < runs
    # After: every face of a chart within MERGE_DEGREES of the chart's mean normal.
    sums = np.stack([np.bincount(layout.chart_of_face, weights=vectors[:, k]) for k in range(3)], axis=1)
    normal = sums / np.linalg.norm(sums, axis=1, keepdims=True)
    unit = vectors / np.linalg.norm(vectors, axis=1, keepdims=True)
    angle = np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", unit, normal[layout.chart_of_face]), -1, 1)))
    assert angle.max() <= charts.MERGE_DEGREES + 1e-9


def test_the_fast_atlas_can_be_cancelled():
    calls = []

    def progress(fraction):
        calls.append(fraction)
        return False  # Esc at the first report

    with pytest.raises(InterruptedError):
        charts.layout(meshes.torus(24, 12), progress=progress)
    assert calls == [pytest.approx(0.2)]


def test_a_chart_far_from_the_origin_is_laid_out_as_near_it():
    near = _grid(6, 4)
    far = meshes._mesh(near.positions + np.array([1e6, -2e6, 5e5]), [list(near.corner_vert[s:s + 4])
                       for s in near.face_start], "Far")
    a, b = charts.layout(near), charts.layout(far)
    np.testing.assert_allclose(a.corner_uv, b.corner_uv, atol=1e-7)


def test_a_square_chart_is_turned_to_its_smallest_box_not_mirrored():
    square = _grid(4, 4)  # principal axes say nothing about a square: every direction is one
    turn = np.radians(30.0)
    rotation = np.array([[np.cos(turn), -np.sin(turn), 0], [np.sin(turn), np.cos(turn), 0], [0, 0, 1]])
    mesh = meshes._mesh(square.positions @ rotation.T, [list(square.corner_vert[s:s + 4]) for s in square.face_start],
                        "Turned")
    layout = charts.layout(mesh)
    measured = _measure(mesh, layout.corner_uv)
    width, height = np.ptp(layout.corner_uv, axis=0)
    assert np.abs(measured.uv_area).sum() == pytest.approx(width * height, rel=1e-9)  # sides along u and v
    assert measured.summary().clean and (measured.uv_area > 0).all()  # turned, never mirrored


def _soup(count, seed=0):
    """``count`` loose triangles scattered in a box, each a chart of its own (a mesh exported without
    shared vertices)."""
    rng = np.random.default_rng(seed)
    corners = rng.uniform(0, 100, (count, 1, 3)) + rng.normal(0, 0.5, (count, 3, 3))
    return meshdata.MeshArrays(corners.reshape(-1, 3), np.arange(3 * count, dtype=np.int64),
                               np.arange(0, 3 * count, 3, dtype=np.int64))


def test_a_soup_of_loose_triangles_keeps_its_padding_however_many_charts():
    # Hundreds of specks at a coarse resolution: the gaps take much of the square, and the side they
    # need is found (not crept up on), with every chart a full padding from the next.
    mesh = _soup(300)
    layout = charts.layout(mesh, resolution=64, padding=2)
    assert layout.charts == 300 and layout.overlapping == 0
    assert layout.corner_uv.min() >= 0 and layout.corner_uv.max() <= 1
    _charts_are_apart(layout, mesh, 2 / 64)


def test_more_loose_triangles_than_fit_with_their_padding_is_a_clear_error():
    with pytest.raises(MeshError, match="falls into 2000 charts"):
        charts.layout(_soup(2000), resolution=64, padding=2)


def test_a_chart_without_a_border_is_packed_as_its_box(monkeypatch):
    # A quad doubled with the same winding shares all its edges with its copy: one chart, no border. The
    # check splits it before packing; packed unsplit (the proof made to clear it), it still keeps a padding
    # from the other chart.
    positions = np.array([[0, 0, 0], [2, 0, 0], [2, 2, 0], [0, 2, 0],
                          [3, 0, 0.2], [4, 0, 0.2], [4, 1, 0.2], [3, 1, 0.2]], dtype=float)
    mesh = meshdata.MeshArrays(positions, np.array([0, 1, 2, 3, 0, 1, 2, 3, 4, 5, 6, 7]), np.array([0, 4, 8]))
    layout = charts.layout(mesh, resolution=64, padding=2)
    assert layout.overlapping == 0 and layout.charts == 3
    assert layout.chart_of_face[0] != layout.chart_of_face[1]
    original = overlap.prove

    def cleared(*args, **kwargs):
        marked, group, safe = original(*args, **kwargs)
        assert marked[:2].all()  # the doubled quad is what the proof marks
        return np.zeros_like(marked), group, safe

    monkeypatch.setattr(overlap, "prove", cleared)
    unsplit = charts.layout(mesh, resolution=64, padding=2)
    assert unsplit.charts == 2 and unsplit.chart_of_face[0] == unsplit.chart_of_face[1]
    doubled, other = unsplit.corner_uv[:8], unsplit.corner_uv[8:]
    apart = max((other.min(axis=0) - doubled.max(axis=0)).max(), (doubled.min(axis=0) - other.max(axis=0)).max())
    assert apart >= 2 / 64 * (1 - 1e-6)


def _roof_and_square(tilt_degrees):
    """A unit square far from a roof of two unit squares tilted by +-tilt about their common ridge (one
    chart, seen along the vertical): ``returns (mesh, faces of the roof)``."""
    c, h = np.cos(np.radians(tilt_degrees)), np.sin(np.radians(tilt_degrees))
    roof = [[-c, 0, 0], [0, 0, h], [c, 0, 0], [-c, 1, 0], [0, 1, h], [c, 1, 0]]
    square = [[10, 0, 0], [11, 0, 0], [11, 1, 0], [10, 1, 0]]
    corner_vert = np.array([0, 1, 4, 3, 1, 2, 5, 4, 6, 7, 8, 9])
    mesh = meshdata.MeshArrays(np.array(roof + square, dtype=float), corner_vert, np.array([0, 4, 8]))
    return mesh, np.array([0, 1])


def _scaled_chart(uv, corners, factor):
    centre = uv[corners].mean(axis=0)
    scaled = uv.copy()
    scaled[corners] = centre + factor * (uv[corners] - centre)
    return scaled


def test_each_chart_is_scaled_to_the_least_l2_stretch_of_the_atlas():
    tilt = np.radians(25.0)
    mesh, roof = _roof_and_square(25.0)
    layout = charts.layout(mesh)
    assert layout.charts == 2 and layout.chart_of_face[0] == layout.chart_of_face[1] != layout.chart_of_face[2]
    measured = _measure(mesh, layout.corner_uv)
    assert measured.summary().clean
    # The closed form: the roof, projected, shrinks by cos t across the ridge; the map from texture to
    # surface then stretches by 1 and 1 / cos t, and L2 over the atlas is least with the roof scaled by
    # s, s^4 = ((1 + 1 / cos^2 t) / 2) / cos t, against the flat square's 1.
    s = (((1 + 1 / np.cos(tilt) ** 2) / 2) / np.cos(tilt)) ** 0.25
    uv_area = np.abs(measured.uv_area)
    assert uv_area[:2].sum() / uv_area[2] == pytest.approx(2 * s ** 2 * np.cos(tilt), rel=1e-9)
    # ... and no other scale of the roof stretches less (the independent measure of L2).
    l2 = measured.summary().l2
    corners = np.arange(8)
    for factor in (0.97, 0.99, 1.01, 1.03):
        assert _measure(mesh, _scaled_chart(layout.corner_uv, corners, factor)).summary().l2 > l2


def test_small_charts_go_into_a_rings_hole_and_keep_the_padding():
    # A flat square frame (a 10 x 10 grid with its middle 6 x 6 cut out) and loose unit squares: the
    # squares are charts of their own, and some go into the frame's hole, still the padding from it.
    frame = _grid(10, 10)
    keep = [k for k in range(100) if not (2 <= k % 10 < 8 and 2 <= k // 10 < 8)]
    faces = [tuple(frame.corner_vert[4 * k:4 * k + 4]) for k in keep]
    positions = [frame.positions]
    for k in range(40):
        base = frame.positions.shape[0] + 4 * k
        x = 20.0 + 2 * k
        positions.append(np.array([[x, 0, 0], [x + 1, 0, 0], [x + 1, 1, 0], [x, 1, 0]]))
        faces.append((base, base + 1, base + 2, base + 3))
    mesh = meshes._mesh(np.concatenate(positions), faces, "Frame and squares")
    layout = charts.layout(mesh, resolution=1024, padding=2)
    summary = _measure(mesh, layout.corner_uv).summary()
    assert summary.overlapping == 0 and summary.flipped == 0 and summary.degenerate == 0
    _charts_are_apart(layout, mesh, 2 / 1024)
    frame_uv = layout.corner_uv[:4 * len(keep)]
    inner = np.isin(mesh.corner_vert[:4 * len(keep)], [r * 11 + c for r in range(2, 9) for c in range(2, 9)])
    low, high = frame_uv[inner].min(axis=0), frame_uv[inner].max(axis=0)
    squares = layout.corner_uv[4 * len(keep):].reshape(-1, 4, 2)
    inside = ((squares.min(axis=1) > low) & (squares.max(axis=1) < high)).all(axis=1)
    assert inside.sum() >= 4


def test_charts_that_still_overlap_get_no_pockets(monkeypatch):
    # When the check has no rounds left and faces still lie over others (made so here: every face found
    # overlapping), a chart's border's crossings no longer tell its inside from a hole, so nothing is put
    # in its pockets.
    seen = []
    outlines = charts.nesting.outlines

    def recorded(*args, **kwargs):
        seen.append(kwargs.get("hollow"))
        return outlines(*args, **kwargs)

    monkeypatch.setattr(charts.nesting, "outlines", recorded)
    clean = charts.layout(_ramp())
    assert clean.overlapping == 0 and seen[-1] is not None

    def everything(apart, *args, **kwargs):
        return np.ones(len(args[1]), dtype=bool)  # face_start: one per face

    monkeypatch.setattr(charts, "CHECK_ROUNDS", 0)
    monkeypatch.setattr(charts, "_overlapping", everything)
    monkeypatch.setattr(charts.overlap, "layout_faces", everything)
    overlapping = charts.layout(_ramp())
    assert overlapping.overlapping > 0 and seen[-1] is None
