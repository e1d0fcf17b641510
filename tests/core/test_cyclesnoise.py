# SPDX-License-Identifier: GPL-3.0-or-later
"""Blender's noise in NumPy: the lookup3 hash against a plain Python one written from Jenkins' paper,
Perlin noise's lattice and continuity, the fractals' closed cases. (Cycles itself is the reference in
tests/blender/test_bake_material.py.)"""

import numpy as np
import pytest

from addon.core.texture import cyclesnoise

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


def _brute_f1(coord, randomness):
    """Voronoi F1 (Euclidean) written as Cycles' loop, one point at a time in float32: the cell's point,
    the first of the nearest in x-fastest order."""
    distances, cells = [], []
    for point, weight in zip(coord, randomness, strict=True):
        cell = np.floor(point)
        local = (point - cell).astype(np.float32)
        best, chosen = np.float32(8.0), None
        for dz in (-1, 0, 1):
            for dy in (-1, 0, 1):
                for dx in (-1, 0, 1):
                    offset = np.array([dx, dy, dz], dtype=np.float32)
                    hashed = cyclesnoise.hash_cells((cell + offset).astype(np.int32)[None])[0]
                    difference = (offset + hashed * weight) - local
                    distance = np.sqrt(np.float32(difference[0] * difference[0] + difference[1] * difference[1])
                                       + difference[2] * difference[2])
                    if distance < best:
                        best, chosen = distance, cell + offset
        distances.append(best)
        cells.append(chosen)
    return np.array(distances, dtype=np.float32), np.array(cells)


@pytest.mark.parametrize("randomness", [1.0, 0.5, 0.0])
def test_voronoi_f1_equals_the_plain_loop_with_and_without_its_colour_and_position(randomness, monkeypatch):
    rng = np.random.default_rng(11)
    coord = np.concatenate([rng.uniform(-4, 4, size=(300, 3)),  # and grid points, where cells tie
                            np.round(rng.uniform(-4, 4, size=(100, 3)) * 2) / 2]).astype(np.float32)
    weight = np.full(len(coord), randomness, dtype=np.float32)
    ones = np.ones(len(coord), dtype=np.float32)
    expected, cells = _brute_f1(coord, weight)
    monkeypatch.setattr(cyclesnoise, "CACHE_BLOCK", 64)  # several blocks
    distance, colour, position, _ = cyclesnoise.voronoi_texture(coord, "F1", "EUCLIDEAN", ones, 0.0, 0.5, 2.0,
                                                                  ones, ones, weight, False)
    assert np.array_equal(distance, expected)
    hashed = cyclesnoise.hash_cells(cells.astype(np.int32))
    assert np.array_equal(colour, hashed)  # the winning cell's colour: its hash
    np.testing.assert_allclose(position[:, :3], cells + hashed * weight[:, None], atol=1e-5)
    alone = cyclesnoise.voronoi_texture(coord, "F1", "EUCLIDEAN", ones, 0.0, 0.5, 2.0, ones, ones, weight, False,
                                        extras=False)
    assert np.array_equal(alone[0], expected) and alone[1] is None and alone[2] is None


@pytest.mark.parametrize("feature", ["F1", "F2", "SMOOTH_F1"])
def test_voronoi_distance_alone_is_the_distance_of_the_whole_node(feature):
    rng = np.random.default_rng(3)
    coord = rng.uniform(-3, 3, size=(2000, 3)).astype(np.float32)
    ones = np.ones(len(coord), dtype=np.float32)
    weight = rng.uniform(0, 1, len(coord)).astype(np.float32)
    args = (coord, feature, "EUCLIDEAN", 2.5 * ones, 2.5, 0.5, 2.0, ones, ones, weight, True)
    whole = cyclesnoise.voronoi_texture(*args)
    alone = cyclesnoise.voronoi_texture(*args, extras=False)
    assert np.array_equal(whole[0], alone[0]) and alone[1] is None


@pytest.mark.parametrize("d", [1, 2, 3, 4])
def test_perlin_tabulated_and_hashed_per_point_agree_bit_for_bit_in_any_blocks(d, monkeypatch):
    rng = np.random.default_rng(d)
    near = rng.uniform(-3, 3, size=(5000, d)).astype(np.float32)  # a small box: the lattice is tabulated
    assert cyclesnoise.Lattice.around([np.floor(near[:, k]).astype(np.int64) for k in range(d)], 0, 1) is not None
    tabulated = cyclesnoise.perlin(near)
    monkeypatch.setattr(cyclesnoise.Lattice, "around", classmethod(lambda cls, *args, **kwargs: None))
    assert np.array_equal(cyclesnoise.perlin(near), tabulated)  # every corner hashed per point
    monkeypatch.setattr(cyclesnoise, "CACHE_BLOCK", 777)
    assert np.array_equal(cyclesnoise.perlin(near), tabulated)


def test_a_lattice_hashes_its_box_as_the_cells_would_be_hashed_one_by_one():
    columns = [np.array([-3, 2, 0]), np.array([5, 5, 7]), np.array([-1, -2, -1])]
    lattice = cyclesnoise.Lattice.around(columns, 1, 1)
    cells = lattice.cells
    assert np.array_equal(lattice.hashed(), cyclesnoise.hash_uint(*(c.astype(np.uint32) for c in cells)))
    for k in range(3):  # and each point's own cell is where ``at`` points
        assert np.array_equal(cells[k][lattice.at([0, 0, 0])], columns[k])
