# SPDX-License-Identifier: GPL-3.0-or-later
"""The exact overlap search: closed cases, a brute-force reference over every pair, and its work on layouts
where every face lies over every other."""

import numpy as np
import pytest

from addon.core import meshdata
from addon.core.uv import distortion, overlap
from tests.core import meshes


def _depths(layout) -> np.ndarray:
    """Separating-axis depth of every pair of triangles ``(t, 3, 2)``, all t x t at once with no search
    structure: the reference. ``returns (t, t)``."""
    edges = np.roll(layout, -1, axis=1) - layout
    axes = np.stack([-edges[:, :, 1], edges[:, :, 0]], axis=2)
    axes /= np.linalg.norm(axes, axis=2, keepdims=True)
    depth = np.full((len(layout), len(layout)), np.inf)
    for owner in ("first", "second"):
        for k in range(3):
            axis = axes[:, k]  # (t, 2): the axes of the first triangle of each pair, or of the second
            along = np.einsum("tcd,sd->stc", layout, axis)  # every triangle on every triangle's axis
            low, high = along.min(axis=2), along.max(axis=2)  # (axis owner s, triangle t)
            # Pair (i, j): the axis belongs to i ("first") or to j ("second").
            own_low, own_high = np.diag(low), np.diag(high)
            if owner == "first":
                overlap_ij = np.minimum(own_high[:, None], high) - np.maximum(own_low[:, None], low)
            else:
                overlap_ij = (np.minimum(own_high[:, None], high) - np.maximum(own_low[:, None], low)).T
            depth = np.minimum(depth, overlap_ij)
    return depth


def _square(low, size):
    x, y = low
    return [[[x, y], [x + size, y], [x + size, y + size]], [[x, y], [x + size, y + size], [x, y + size]]]


def test_touching_squares_do_not_overlap_and_a_shifted_one_does():
    layout = np.array(_square((0, 0), 0.5) + _square((0.5, 0), 0.5) + _square((0, 0.5), 0.5)
                      + _square((0.25, 0.5), 0.5))
    face_of = np.repeat(np.arange(4), 2)
    np.testing.assert_array_equal(overlap.faces(layout, face_of, 4), [False, False, True, True])


def test_a_triangle_inside_another_overlaps_it_and_a_far_one_does_not():
    big = [[0, 0], [1, 0], [0, 1]]
    inside = [[0.1, 0.1], [0.2, 0.1], [0.1, 0.2]]
    far = [[0.9, 0.9], [1.0, 0.9], [1.0, 1.0]]
    np.testing.assert_array_equal(overlap.faces(np.array([big, inside, far], dtype=float), [0, 1, 2], 3),
                                  [True, True, False])


def test_depth_is_judged_against_a_texel_at_the_resolution():
    # Two squares overlapping by a strip of width w: an overlap when w exceeds a thousandth of a texel.
    for resolution, expected in ((2048, True), (64, False)):
        w = 1e-5  # 0.02 texel at 2048, 0.00064 texel at 64
        layout = np.array(_square((0, 0), 0.5) + _square((0.5 - w, 0), 0.5))
        found = overlap.faces(layout, np.repeat([0, 1], 2), 2, resolution=resolution)
        assert found.tolist() == [expected, expected]


def test_collapsed_and_nan_triangles_cover_nothing():
    layout = np.array([[[0, 0], [1, 0], [0, 1]], [[0.1, 0.1], [0.2, 0.2], [0.3, 0.3]],
                       [[np.nan, 0], [1, 0], [0, 1]]], dtype=float)
    assert not overlap.faces(layout, [0, 1, 2], 3).any()


def test_triangles_far_out_but_finite_are_still_searched():
    # Coordinates whose sum would overflow are finite all the same: the triangle inside still overlaps.
    big = np.array([[0, 0], [1, 0], [0, 1]], dtype=float) * 4e307 + 3e307
    inside = np.array([[0.1, 0.1], [0.2, 0.1], [0.1, 0.2]]) * 4e307 + 3e307
    np.testing.assert_array_equal(overlap.faces(np.array([big, inside]), [0, 1], 2), [True, True])


@pytest.mark.parametrize("seed", range(4))
def test_random_soups_agree_with_every_pair_tested_one_by_one(seed):
    # Triangles of many sizes (a few spanning the whole layout, many tiny, slivers), some faces of two.
    rng = np.random.default_rng(seed)
    count = 300
    size = np.exp(rng.uniform(np.log(1e-3), np.log(1.0), count))
    centre = 6 * rng.random((count, 2))
    shape = rng.normal(size=(count, 3, 2))
    shape[: count // 6, :, 1] *= 0.01  # slivers
    layout = centre[:, None, :] + size[:, None, None] * shape
    face_of = np.arange(count) // 2
    found = overlap.faces(layout, face_of, count // 2)
    side = np.ptp(layout.reshape(-1, 2), axis=0).max()
    tolerance = overlap.TEXEL_SHARE / 2048 * side
    depth = _depths(layout)
    np.fill_diagonal(depth, -np.inf)  # a triangle and itself (a face's two triangles may overlap each other)
    expected = np.zeros(count // 2, dtype=bool)
    unsure = np.zeros(count // 2, dtype=bool)
    i, j = np.nonzero(depth > tolerance * 1.01)
    expected[face_of[i]] = True
    i, j = np.nonzero((depth > tolerance * 0.99) & (depth <= tolerance * 1.01))
    unsure[face_of[i]] = unsure[face_of[j]] = True
    assert expected.any() and not expected.all()
    np.testing.assert_array_equal(found[~unsure], expected[~unsure])


def test_every_face_over_every_other_is_settled_in_near_linear_work():
    # Blender's UV Reset: each of 20 000 quads covers the whole square.
    faces = 20000
    layout = np.array(_square((0, 0), 1.0) * faces)
    stats = {}
    found = overlap.faces(layout, np.repeat(np.arange(faces), 2), faces, stats=stats)
    assert found.all()
    assert stats["pairs"] <= 8 * len(layout)


def test_a_clean_fine_grid_is_clean_in_near_linear_work():
    side = 150
    x, y = np.meshgrid(np.arange(side) / side, np.arange(side) / side)
    squares = [tri for low in zip(x.ravel(), y.ravel(), strict=True) for tri in _square(low, 1 / side)]
    layout = np.array(squares)
    stats = {}
    assert not overlap.faces(layout, np.repeat(np.arange(side * side), 2), side * side, stats=stats).any()
    assert stats["pairs"] <= 20 * len(layout)


def _grid(side):
    """A flat grid of side x side quads in the unit square: ``returns (positions, corner_vert, face_start)``."""
    x, y = np.meshgrid(np.linspace(0, 1, side + 1), np.linspace(0, 1, side + 1))
    positions = np.stack([x.ravel(), y.ravel(), np.zeros(x.size)], axis=1)
    index = np.arange((side + 1) ** 2).reshape(side + 1, side + 1)
    quads = np.stack([index[:-1, :-1], index[:-1, 1:], index[1:, 1:], index[1:, :-1]], axis=2).reshape(-1, 4)
    return positions, quads.reshape(-1), np.arange(0, quads.size, 4)


def _certified_and_exact(corner_uv, corner_vert, face_start):
    triangles = meshdata.fan_triangles(face_start, len(corner_vert))
    face_of = np.repeat(np.arange(len(face_start)), meshdata.face_sizes(face_start, len(corner_vert)) - 2)
    certified = overlap.certified_clean(corner_uv, corner_vert, face_start, meshdata.edges(corner_vert, face_start))
    return certified, overlap.faces(corner_uv[triangles], face_of, len(face_start)).any()


def test_the_quick_proof_never_calls_a_folded_layout_clean():
    # Grids bent into annulus sectors, some of more than a full turn (they lie over themselves without any
    # face turning over), some less, with a small random ripple.
    positions, corner_vert, face_start = _grid(12)
    rng = np.random.default_rng(7)
    outcomes = []
    for _ in range(60):
        p = positions[:, :2] + rng.uniform(0, 0.01) * np.sin(rng.uniform(1, 3) * 2 * np.pi * positions[:, 1::-1])
        turn = p[:, 0] * rng.uniform(np.pi, 4 * np.pi)
        radius = 1 + (1 - p[:, 1]) * rng.uniform(0.1, 1.0)  # outward as v falls: faces keep their winding
        uv = np.stack([radius * np.cos(turn), radius * np.sin(turn)], axis=1)
        corner_uv = uv[corner_vert]
        if (meshes.signed_uv_area(corner_uv, face_start) <= 0).any():
            continue  # the proof's precondition: no face turned over
        tri = meshdata.fan_triangles(face_start, len(corner_vert))
        d1, d2 = corner_uv[tri[:, 1]] - corner_uv[tri[:, 0]], corner_uv[tri[:, 2]] - corner_uv[tri[:, 0]]
        if (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0] <= 0).any():
            continue
        certified, overlapping = _certified_and_exact(corner_uv, corner_vert, face_start)
        assert not (certified and overlapping)
        outcomes.append((certified, overlapping))
    assert any(c for c, _ in outcomes) and any(o for _, o in outcomes)


def test_the_quick_proof_sees_charts_inside_charts_fans_over_a_turn_and_stacked_copies():
    positions, corner_vert, face_start = _grid(4)
    uv = positions[:, :2][corner_vert]
    assert _certified_and_exact(uv, corner_vert, face_start) == (True, False)
    # The same grid twice: apart, on top of each other, and a small copy inside the large one.
    two_vert = np.r_[corner_vert, corner_vert + len(positions)]
    two_start = np.r_[face_start, face_start + len(corner_vert)]
    for shift, scale, expected in ((1.5, 1.0, False), (0.0, 1.0, True), (0.3, 0.2, True)):
        stacked = np.r_[uv, uv * scale + shift]
        certified, overlapping = _certified_and_exact(stacked, two_vert, two_start)
        assert overlapping == expected and not (certified and overlapping)
    # A fan of 12 triangles round one vertex spanning one and a half turns: every face keeps its winding.
    angles = np.linspace(0, 3 * np.pi, 13)
    rim = np.stack([np.cos(angles), np.sin(angles)], axis=1) * np.linspace(1, 2, 13)[:, None]
    fan_uv = np.concatenate([[[0.0, 0.0]], rim])
    fan_vert = np.stack([np.zeros(12, int), np.arange(1, 13), np.arange(2, 14)], axis=1).reshape(-1)
    certified, overlapping = _certified_and_exact(fan_uv[fan_vert], fan_vert, np.arange(0, 36, 3))
    assert overlapping and not certified


def test_the_quick_proof_checks_the_angles_of_fans_that_meet_at_one_point():
    # Two triangles of different vertices that touch at one UV point, like the two sides of a split seam.
    corner_vert, face_start = np.arange(6), np.array([0, 3])
    apart = np.array([[0, 0], [1, 0], [0, 1], [0, 0], [-1, 0], [0, -1]], dtype=float)  # a bowtie
    assert _certified_and_exact(apart, corner_vert, face_start) == (True, False)
    over = np.array([[0, 0], [1, 0], [0, 1], [0, 0], [1, 0.5], [0.5, 1]], dtype=float)  # wedges overlap
    certified, overlapping = _certified_and_exact(over, corner_vert, face_start)
    assert overlapping and not certified


def test_a_polygon_winding_over_itself_overlaps_and_a_concave_one_does_not():
    # One face each: a spiral band of a turn and a half, flat in space as in UV (its triangles all keep
    # their winding, none flipped), and a comb (concave, simple). Only the spiral covers texels twice.
    angles = np.linspace(0.0, 3 * np.pi, 40)
    inner, outer = np.stack([np.cos(angles), np.sin(angles)], 1), np.stack([2 * np.cos(angles), 2 * np.sin(angles)], 1)
    spiral = np.r_[outer, inner[::-1]]
    teeth = 6
    comb = [(0.0, 0.0), (2.0 * teeth, 0.0)]
    for k in reversed(range(teeth)):  # teeth a unit wide and 3 tall, gaps down to 1
        comb += [(2.0 * k + 2.0, 3.0), (2.0 * k + 1.0, 3.0), (2.0 * k + 1.0, 1.0), (2.0 * k, 1.0)]
    for polygon, overlapping in ((spiral, True), (np.array(comb), False)):
        n = len(polygon)
        mesh = meshes._mesh(np.c_[polygon, np.zeros(n)], [list(range(n))], "Polygon")
        # The triangles across the band (a modeller's), or the comb's ears in its plane.
        if overlapping:
            i = np.arange(39)
            mesh.cache_triangles(np.concatenate([np.stack([i, i + 1, 79 - i], 1),
                                                 np.stack([i + 1, 78 - i, 79 - i], 1)]))
        uv = polygon * 0.01 + 0.5
        measured = distortion.measure(mesh.positions, mesh.corner_vert, mesh.face_start, uv,
                                      triangles=mesh.triangles()).summary()
        assert measured.flipped == 0 and measured.degenerate == 0
        assert (measured.overlapping == 1) == overlapping, measured.describe()
