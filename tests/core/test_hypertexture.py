# SPDX-License-Identifier: GPL-3.0-or-later
"""Hypertextures in NumPy: bias and gain on their closed forms, each density's shell on a sphere's exact
distance field, the grid and the memory check."""

import numpy as np
import pytest

from addon.core.errors import OptionError
from addon.core.texture import hypertexture


def test_bias_and_gain_are_perlin_and_hofferts():
    t = np.linspace(0, 1, 101)
    for b in (0.1, 0.3, 0.7, 0.9):
        assert hypertexture.bias(b, 0.5) == pytest.approx(b)
        np.testing.assert_allclose(hypertexture.bias(b, t), t ** (np.log(b) / np.log(0.5)))
    for g in (0.1, 0.3, 0.7, 0.9):
        assert hypertexture.gain(g, 0.5) == pytest.approx(0.5)
        np.testing.assert_allclose(hypertexture.gain(g, [0.0, 1.0]), [0.0, 1.0], atol=1e-12)
        assert np.all(np.diff(hypertexture.gain(g, t)) >= -1e-12)  # monotone
    np.testing.assert_allclose(hypertexture.gain(0.5, t), t, atol=1e-12)  # g = 0.5 is the identity
    # gain > 0.5 steepens the middle: values below 0.5 go down, above go up.
    assert hypertexture.gain(0.8, 0.25) < 0.25 and hypertexture.gain(0.8, 0.75) > 0.75


def _sphere_field(radius=1.0, voxel=0.05, margin=0.4):
    origin, shape = hypertexture.grid_shape([-radius] * 3, [radius] * 3, voxel, margin)
    index = np.indices(shape).reshape(3, -1).T
    points = origin + voxel * index
    return (np.linalg.norm(points, axis=1) - radius).reshape(shape).astype(np.float32), origin, shape, points


def test_the_soft_shell_is_one_at_the_surface_nothing_beyond_and_monotone_between():
    distance, origin, shape, points = _sphere_field()
    params = {"thickness": 0.2, "noise": 0.0}
    density, temperature = hypertexture.densities(hypertexture.HYPERTEXTURES["SOFT_SHELL"], distance, origin, 0.05,
                                                  params)
    assert temperature is None and density.shape == shape
    d = distance.reshape(-1)
    values = density.reshape(-1)
    assert np.all(values[d <= 0] == 1.0) and np.all(values[d >= 0.2] == 0.0)
    shell = (d > 0) & (d < 0.2)
    order = np.argsort(d[shell])
    assert np.all(np.diff(values[shell][order]) <= 1e-6)  # falls with the distance
    assert 0 < values[shell].min() < values[shell].max() < 1


def _plane_field(size=24, layers=12, voxel=0.02):
    """The ground z = 0 seen from above: distance = z, normals +Z, surface points (x, y, 0)."""
    origin = np.array([0.0, 0.0, 0.5 * voxel])
    shape = (size, size, layers)
    z = origin[2] + voxel * np.arange(layers)
    return np.broadcast_to(z, shape).astype(np.float32).copy(), origin, voxel


def test_fur_grows_straight_strands_that_thin_towards_their_tips():
    distance, origin, voxel = _plane_field()
    fur, _ = hypertexture.densities(hypertexture.HYPERTEXTURES["FUR"], distance, origin, voxel,
                                    {"length": 0.2, "density_scale": 30.0, "coverage": 0.3})
    columns = fur.reshape(-1, fur.shape[2])
    grown = columns[:, 0] > 0
    assert 0.15 < grown.mean() < 0.45  # strands from about the share of the surface asked for
    # Straight along the normal: a column has a strand at every height below the tip, or none at all.
    below_tip = columns[:, :9]  # heights up to 0.17 < 0.2
    assert np.array_equal(below_tip > 0, np.repeat(grown[:, None], 9, axis=1))
    assert np.all(np.diff(columns[grown], axis=1) <= 1e-6)  # thinning towards the tip
    assert np.all(columns[:, 10:] == 0)  # nothing above the strand length (0.2)


def test_fire_is_hot_near_the_surface_and_moves_with_time():
    distance, origin, voxel = _plane_field(layers=24)
    fire = hypertexture.HYPERTEXTURES["FIRE"]
    density, temperature = hypertexture.densities(fire, distance, origin, voxel, {"height": 0.4})
    assert temperature is not None and temperature.max() > 0.3
    assert np.all(temperature <= density + 1e-6)
    profile = temperature.mean(axis=(0, 1))
    assert profile[0] > profile[len(profile) // 2] > profile[-1]  # hottest at the surface
    later, _ = hypertexture.densities(fire, distance, origin, voxel, {"height": 0.4}, t=0.5)
    assert np.abs(later - density).max() > 0.1


def test_moss_is_solid_below_its_height_field_and_empty_above():
    distance, origin, voxel = _plane_field(layers=8, voxel=0.02)
    density, _ = hypertexture.densities(hypertexture.HYPERTEXTURES["MOSS"], distance, origin, voxel,
                                        {"thickness": 0.12, "softness": 1e-5, "scale": 20.0})
    columns = density.reshape(-1, density.shape[2])
    assert np.all(np.diff(columns, axis=1) <= 1e-6)  # never more moss above than below
    assert np.mean((columns > 0) & (columns < 1)) < 0.01  # solid or empty, but for the top's softness
    heights = (columns > 0.5).sum(axis=1)
    assert heights.min() < heights.max()  # a relief, not a flat layer
    assert np.all(columns[:, 6:] == 0)  # nothing above the tallest (0.12)


def test_grids_and_their_memory_are_checked_before_any_work():
    origin, shape = hypertexture.grid_shape([0, 0, 0], [1, 2, 3], 0.1, 0.2)
    np.testing.assert_allclose(origin, [-0.15, -0.15, -0.15])
    assert shape == (14, 24, 34)
    with pytest.raises(OptionError, match="voxel size"):
        hypertexture.grid_shape([0, 0, 0], [1, 1, 1], 0.0, 0.1)
    with pytest.raises(OptionError, match="larger voxel size"):
        hypertexture.check_grid((4096, 4096, 4096))
    with pytest.raises(OptionError, match="GiB"):
        hypertexture.check_grid((512, 512, 512), memory_limit=1 << 30)
    hypertexture.check_grid((64, 64, 64), memory_limit=1 << 30)
    with pytest.raises(OptionError, match="no parameter"):
        hypertexture.HYPERTEXTURES["FUR"].resolve({"colour": 1})
