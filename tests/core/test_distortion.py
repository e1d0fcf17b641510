# SPDX-License-Identifier: GPL-3.0-or-later
"""Distortion metrics against Jacobians worked out by hand on single triangles."""

import numpy as np
import pytest

from addon.core.errors import OptionError
from addon.core.uv import distortion

# The surface triangle: a right triangle in the z = 0 plane with legs 1 (x) and 1 (y).
SURFACE = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]])


def _one(uv):
    return distortion.triangle_jacobians(SURFACE[None], np.asarray(uv, dtype=float)[None])


def test_a_pure_scale_has_equal_singular_values():
    # uv = 2 * (x, y): the texture-to-surface map is (x, y) = uv / 2, so G = g = 1/2.
    big, small, signed, surface = _one([[0, 0], [2, 0], [0, 2]])
    assert big[0] == pytest.approx(0.5) and small[0] == pytest.approx(0.5)
    assert signed[0] == pytest.approx(2.0) and surface[0] == pytest.approx(0.5)
    # Normalised by the layout's scale, a uniform scale is no distortion at all.
    measured = distortion.measure(SURFACE, np.arange(3), np.array([0]), np.array([[0, 0], [2, 0], [0, 2.0]]))
    assert measured.scale == pytest.approx(2.0)
    np.testing.assert_allclose([measured.stretch_max[0], measured.stretch_min[0], measured.l2[0],
                                measured.angle[0], measured.area_ratio[0]], 1.0)


def test_a_shear_has_the_singular_values_of_its_inverse():
    # uv = (x + s y, y): the surface from texture map is x = u - s v, y = v, i.e. the matrix [[1, -s], [0, 1]].
    s = 0.75
    big, small, _, _ = _one([[0, 0], [1, 0], [s, 1]])
    expected = np.linalg.svd(np.array([[1, -s], [0, 1]]), compute_uv=False)
    np.testing.assert_allclose([big[0], small[0]], expected)
    assert big[0] * small[0] == pytest.approx(1.0)  # a shear keeps area
    summary = distortion.measure(SURFACE, np.arange(3), np.array([0]), np.array([[0, 0], [1, 0], [s, 1.0]])).summary()
    assert summary.angle_mean == pytest.approx(expected[0] / expected[1])
    assert summary.l2 == pytest.approx(np.sqrt((expected ** 2).sum() / 2))
    assert summary.area_mean == pytest.approx(1.0) and summary.flipped == 0


def test_an_anisotropic_scale():
    # u = 2x, v = y/2: the map back is diag(1/2, 2), so G = 2, g = 1/2 and the area is kept.
    big, small, _, _ = _one([[0, 0], [2, 0], [0, 0.5]])
    assert big[0] == pytest.approx(2.0) and small[0] == pytest.approx(0.5)


def test_a_mirrored_triangle_is_flipped_with_the_same_stretch():
    big, small, signed, _ = _one([[0, 0], [-1, 0], [0, 1]])
    assert signed[0] == pytest.approx(-0.5)
    assert big[0] == pytest.approx(1.0) and small[0] == pytest.approx(1.0)
    measured = distortion.measure(SURFACE, np.arange(3), np.array([0]), np.array([[0, 0], [-1, 0], [0, 1.0]]))
    assert measured.flipped.tolist() == [True]
    assert measured.summary().flipped == 1 and not measured.summary().clean


def test_collapsed_uvs_are_degenerate_not_nan():
    measured = distortion.measure(SURFACE, np.arange(3), np.array([0]), np.array([[0, 0], [1, 1], [2, 2.0]]))
    assert measured.degenerate.tolist() == [True] and not measured.flipped.any()
    summary = measured.summary()
    assert summary.degenerate == 1 and summary.share_distorted == 1.0


def test_a_quad_split_along_its_diagonal_and_overlaps():
    # Two unit squares side by side in 3D; in UV the second is laid onto the first: both overlap.
    positions = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 0, 0], [2, 1, 0]])
    corner_vert = np.array([0, 1, 2, 3, 1, 4, 5, 2])
    face_start = np.array([0, 4])
    apart = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [1, 0], [2, 0], [2, 1], [1, 1.0]])
    measured = distortion.measure(positions, corner_vert, face_start, apart)
    assert not measured.overlapping.any() and measured.summary().clean
    np.testing.assert_allclose(measured.l2, 1.0)
    stacked = apart.copy()
    stacked[4:] -= [1.0, 0.0]
    assert distortion.measure(positions, corner_vert, face_start, stacked).overlapping.tolist() == [True, True]
    half = apart.copy()
    half[4:] -= [0.5, 0.0]
    assert distortion.measure(positions, corner_vert, face_start, half).summary().overlapping == 2


def test_face_colours_follow_the_ramp_and_mark_problems():
    positions = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [3, 0, 0], [4, 0, 0], [3, 1, 0]])
    corner_vert = np.arange(6)
    face_start = np.array([0, 3])
    # Face 0 an isometry, face 1 mirrored.
    uv = np.array([[0, 0], [1, 0], [0, 1], [3, 0], [2, 0], [3, 1.0]])
    measured = distortion.measure(positions, corner_vert, face_start, uv)
    colours = distortion.face_colours(measured)
    assert colours.dtype == np.float32 and colours.shape == (2, 4)
    np.testing.assert_allclose(colours[0, :3], distortion._RAMP_COLOURS[0])
    np.testing.assert_allclose(colours[1], distortion.FLIPPED_COLOUR)
    # Twice as long along u: normalised, G = sqrt 2 and g = 1 / sqrt 2, so STRETCH sits halfway up the
    # log scale (between green at 1.25 and red at 2) and ANGLE (G / g = 2) is red; the area is kept: blue.
    stretched = distortion.measure(positions[:3], np.arange(3), np.array([0]), np.array([[0, 0], [2, 0], [0, 1.0]]))
    halfway = (0.5 - np.log2(1.25)) / (1 - np.log2(1.25))
    expected_red = 0.1 + halfway * (1.0 - 0.1)
    assert distortion.face_colours(stretched, "STRETCH")[0, 0] == pytest.approx(expected_red, abs=1e-6)
    np.testing.assert_allclose(distortion.face_colours(stretched, "ANGLE")[0, :3], distortion._RAMP_COLOURS[2])
    np.testing.assert_allclose(distortion.face_colours(stretched, "AREA")[0, :3], distortion._RAMP_COLOURS[0],
                               atol=1e-6)
    with pytest.raises(OptionError):
        distortion.face_colours(measured, "COLOUR")
