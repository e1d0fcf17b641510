# SPDX-License-Identifier: GPL-3.0-or-later
"""The exact overlap search: closed cases, a brute-force reference over every pair, and its work on layouts
where every face lies over every other."""

import numpy as np
import pytest

from addon.core import overlap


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
    depth[face_of[:, None] == face_of[None, :]] = -np.inf  # a face's own triangles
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
