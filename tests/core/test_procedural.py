# SPDX-License-Identifier: GPL-3.0-or-later
"""Perlin's improved noise against his reference implementation, and the textures built on it."""

import numpy as np
import pytest

from addon.core.errors import OptionError
from addon.core.texture import procedural


def test_perlin_reproduces_the_reference_values_exactly():
    # Published outputs of Perlin's Java reference (ImprovedNoise, 2002), compared bit for bit.
    points = [[3.14, 42, 7], [-4.20, 10, 6], [0.5, 0.5, 0.5], [0.1, 0.1, 0.1], [1, 1, 1], [-1, -1, -1]]
    expected = [0.13691995878400012, 0.14208000000000043, -0.25, 0.1861607143544832, 0.0, 0.0]
    assert procedural.perlin(points).tolist() == expected
    assert procedural.fade(0.75) == 0.896484375


def test_perlin_is_zero_on_the_lattice_and_periodic():
    rng = np.random.default_rng(7)
    lattice = rng.integers(-300, 300, size=(100, 3)).astype(float)
    np.testing.assert_array_equal(procedural.perlin(lattice), 0.0)
    points = rng.random((100, 3)) * 50
    np.testing.assert_allclose(procedural.perlin(points + 256.0), procedural.perlin(points), atol=1e-12)


def test_seed_reshuffles_and_is_deterministic():
    points = np.random.default_rng(1).random((1000, 3)) * 10
    a, b = procedural.perlin(points, seed=5), procedural.perlin(points, seed=5)
    assert a.tobytes() == b.tobytes()
    assert not np.allclose(a, procedural.perlin(points))
    assert not np.allclose(a, procedural.perlin(points, seed=6))


def test_fbm_and_turbulence_follow_their_definitions():
    points = np.random.default_rng(2).random((500, 3)) * 4
    octaves, lacunarity, gain = 5, 2.5, 0.6
    fbm = sum(gain ** i * procedural.perlin(points * lacunarity ** i) for i in range(octaves))
    turbulence = sum(gain ** i * np.abs(procedural.perlin(points * lacunarity ** i)) for i in range(octaves))
    np.testing.assert_allclose(procedural.fbm(points, octaves, lacunarity, gain), fbm, rtol=0, atol=1e-15)
    np.testing.assert_allclose(procedural.turbulence(points, octaves, lacunarity, gain), turbulence, atol=1e-15)


def test_single_precision_stays_within_1e5_of_the_reference_across_chunks():
    rng = np.random.default_rng(8)
    # More points than one chunk holds, far from the origin too: the lattice is found in float64.
    points = np.concatenate([rng.random((procedural._CHUNK + 777, 3)) * 20, rng.random((500, 3)) * 1e4 - 5e3])
    for function, kwargs in ((procedural.perlin, {}), (procedural.noise, {"t": 1.3}),
                             (procedural.fbm, {"octaves": 6}), (procedural.turbulence, {"octaves": 4})):
        single = function(points, dtype=np.float32, **kwargs)
        double = function(points, **kwargs)
        assert single.dtype == np.float32 and double.dtype == np.float64
        assert np.abs(single - double).max() < 1e-5, function.__name__
    # Chunks join seamlessly: every value equals the one computed on its own.
    joint = range(procedural._CHUNK - 2, procedural._CHUNK + 2)
    alone = np.array([procedural.perlin(points[i:i + 1])[0] for i in joint])
    np.testing.assert_array_equal(procedural.perlin(points)[joint.start:joint.stop], alone)
    with pytest.raises(OptionError, match="float64 or float32"):
        procedural.perlin(points, dtype=np.float16)


def test_time_is_continuous_and_integer_times_are_reference_slices():
    points = np.random.default_rng(3).random((200, 3)) * 5
    np.testing.assert_array_equal(procedural.noise(points, 0.0), procedural.perlin(points))
    np.testing.assert_array_equal(procedural.noise(points, 2.0),
                                  procedural.perlin(points + 2.0 * procedural._TIME_OFFSET))
    near = procedural.noise(points, 1.0 - 1e-9)
    np.testing.assert_allclose(near, procedural.noise(points, 1.0), atol=1e-6)
    assert not np.allclose(procedural.noise(points, 0.5), procedural.noise(points, 0.0))


def test_every_texture_evaluates_with_its_defaults():
    points = np.random.default_rng(4).random((300, 3)) * 2 - 1
    for name, spec in procedural.TEXTURES.items():
        color, specular, alpha = spec.evaluate(points)
        assert color.shape == (300, 3) and color.dtype == np.float32, name
        assert np.isfinite(color).all() and (color >= 0).all(), name
        assert specular.shape == (300,) and alpha.shape == (300,), name
        again = spec.evaluate(points)[0]
        assert again.tobytes() == color.tobytes(), name
    assert set(procedural.TEXTURES) >= {"NOISE", "FBM", "TURBULENCE", "MARBLE", "WOOD", "GRANITE", "CHECKER",
                                        "STRIPES", "DASHES"}


def test_checker_stripes_and_dashes_closed_form():
    checker = procedural.TEXTURES["CHECKER"]
    color, _, _ = checker.evaluate([[0.5, 0.5, 0.5], [1.5, 0.5, 0.5], [1.5, 1.5, 0.5]])
    np.testing.assert_array_equal(color, [[1, 1, 1], [0, 0, 0], [1, 1, 1]])
    stripes = procedural.TEXTURES["STRIPES"]
    # 4 stripes per unit, duty 0.5: x = 0.1 is stripe, x = 0.2 gap (alpha cut out by gap_alpha 0).
    color, _, alpha = stripes.evaluate([[0.1, 0, 0], [0.2, 0, 0]], {"gap_alpha": 0.0})
    np.testing.assert_array_equal(alpha, [1.0, 0.0])
    np.testing.assert_allclose(color[0], [1, 1, 1])
    dashes = procedural.TEXTURES["DASHES"]
    _, _, alpha = dashes.evaluate([[0.1, 0.0, 0], [0.3, 0.0, 0], [0.1, 0.2, 0]], {"background_alpha": 0.0})
    np.testing.assert_array_equal(alpha, [1.0, 0.0, 0.0])


def test_parameters_are_checked():
    fbm = procedural.TEXTURES["FBM"]
    assert fbm.resolve({"octaves": 3})["octaves"] == 3
    with pytest.raises(OptionError, match="octaves"):
        fbm.resolve({"octaves": 100})
    with pytest.raises(OptionError, match="no parameter"):
        fbm.resolve({"detail": 5})
    with pytest.raises(OptionError, match="whole number"):
        fbm.resolve({"octaves": 2.5})
    with pytest.raises(OptionError, match="There is no texture"):
        procedural.texture_spec("PLAID")


def test_color_ramp():
    ramp = procedural.color_ramp([0.0, 0.25, 0.5, 2.0], [0.0, 0.5, 1.0], [[0, 0, 0], [1, 0, 0], [1, 1, 1]])
    np.testing.assert_allclose(ramp, [[0, 0, 0], [0.5, 0, 0], [1, 0, 0], [1, 1, 1]])
