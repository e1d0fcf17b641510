# SPDX-License-Identifier: GPL-3.0-or-later
"""Blender's noise in NumPy: the lookup3 hash against a plain Python one written from Jenkins' paper,
Perlin noise's lattice and continuity, the fractals' closed cases. (Cycles itself is the reference in
tests/blender/test_bake_material.py.)"""

import numpy as np
import pytest

from addon.core import cyclesnoise

MASK = 0xFFFFFFFF


def _rot(x, k):
    return ((x << k) | (x >> (32 - k))) & MASK


def _lookup3(*keys):
    """Bob Jenkins' lookup3 for up to three words and the four-word variant Cycles uses, on Python ints."""
    a = b = c = (0xDEADBEEF + (len(keys) << 2) + 13) & MASK
    if len(keys) == 4:
        a, b, c = (a + keys[0]) & MASK, (b + keys[1]) & MASK, (c + keys[2]) & MASK
        for shift_c, shift_a, shift_b in ((4, 6, 8), (16, 19, 4)):
            a = (a - c) & MASK
            a ^= _rot(c, shift_c)
            c = (c + b) & MASK
            b = (b - a) & MASK
            b ^= _rot(a, shift_a)
            a = (a + c) & MASK
            c = (c - b) & MASK
            c ^= _rot(b, shift_b)
            b = (b + a) & MASK
        a = (a + keys[3]) & MASK
    else:
        words = list(keys) + [0] * (3 - len(keys))
        a, b, c = (a + words[0]) & MASK, (b + words[1]) & MASK, (c + words[2]) & MASK
    for first, second, k in (("c", "b", 14), ("a", "c", 11), ("b", "a", 25), ("c", "b", 16), ("a", "c", 4),
                             ("b", "a", 14), ("c", "b", 24)):
        values = {"a": a, "b": b, "c": c}
        values[first] = ((values[first] ^ values[second]) - _rot(values[second], k)) & MASK
        a, b, c = values["a"], values["b"], values["c"]
    return c


@pytest.mark.parametrize("count", [1, 2, 3, 4])
def test_the_hash_is_jenkins_lookup3(count):
    rng = np.random.default_rng(count)
    keys = rng.integers(0, 2**32, size=(200, count), dtype=np.uint64).astype(np.uint32)
    ours = cyclesnoise.hash_uint(*keys.T)
    assert ours.dtype == np.uint32
    assert [int(v) for v in ours] == [_lookup3(*map(int, row)) for row in keys]


def test_perlin_noise_is_zero_on_the_lattice_continuous_across_cells_and_bounded():
    lattice = np.array([[0, 0, 0], [3, -2, 7], [-5, 1, 1]], dtype=np.float32)
    np.testing.assert_allclose(cyclesnoise.perlin(lattice), 0.0, atol=1e-6)
    for d in (1, 2, 3, 4):
        edge = np.full((1, d), 2.0, dtype=np.float32)
        below, above = edge - np.float32(1e-4), edge + np.float32(1e-4)
        assert abs(float(cyclesnoise.perlin(below)[0] - cyclesnoise.perlin(above)[0])) < 1e-2
        points = np.random.default_rng(d).uniform(-50, 50, size=(20000, d)).astype(np.float32)
        values = cyclesnoise.snoise(points)
        assert np.abs(values).max() <= 1.05 and values.std() > 0.1


def test_fbm_with_no_detail_is_the_noise_and_normalised_to_half_plus_half():
    points = np.random.default_rng(5).uniform(-10, 10, size=(1000, 3)).astype(np.float32)
    ones = np.ones(1000, dtype=np.float32)
    plain = cyclesnoise.fbm(points, 0 * ones, 0.5 * ones, 2 * ones, normalize=False)
    np.testing.assert_allclose(plain, cyclesnoise.snoise(points), atol=1e-7)
    normal = cyclesnoise.fbm(points, 0 * ones, 0.5 * ones, 2 * ones, normalize=True)
    np.testing.assert_allclose(normal, 0.5 * cyclesnoise.snoise(points) + 0.5, atol=1e-6)
    # Detail 1.5 lies halfway between Detail 1 and Detail 2.
    one, two, half = (cyclesnoise.fbm(points, v * ones, 0.5 * ones, 2 * ones, True) for v in (1.0, 2.0, 1.5))
    np.testing.assert_allclose(half, (one + two) / 2, atol=1e-6)


def test_white_noise_depends_on_the_bits_alone():
    points = np.array([[0.25, 0.5, 1.0], [0.25, 0.5, 1.0], [-0.25, 0.5, 1.0]], dtype=np.float32)
    value, colour = cyclesnoise.white_noise(points)
    assert value[0] == value[1] != value[2] and colour.shape == (3, 3)
    assert ((0 <= colour) & (colour <= 1)).all()
