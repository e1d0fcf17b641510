# SPDX-License-Identifier: GPL-3.0-or-later
"""Bilinear, nearest, 1D and trilinear sampling: hand-computed grids and OpenImageIO as a reference."""

import numpy as np
import OpenImageIO as oiio
import pytest

from addon.core.io import images
from addon.core.texture import sampling

# A 3 x 2 texture T(u, v) = texture[v, u]: row v = 0 is [0, 10, 20], row v = 1 is [100, 110, 120].
GRID = np.array([[0.0, 10.0, 20.0], [100.0, 110.0, 120.0]])


def test_bilinear_index_space_hand_computed():
    # Integer coordinates sit on texels.
    np.testing.assert_allclose(sampling.bilinear(GRID, [0, 2, 1], [0, 1, 1]), [0, 120, 110])
    # u = 0.5, v = 0.25: along u 5 and 105, then along v 5 + 0.25 * 100.
    np.testing.assert_allclose(sampling.bilinear(GRID, 0.5, 0.25), 30.0)
    np.testing.assert_allclose(sampling.bilinear(GRID, 1.75, 0.5), 0.5 * 17.5 + 0.5 * 117.5)


@pytest.mark.parametrize(
    ("wrap", "expected"),
    [
        # u = 2.5 lies between texel 2 (20) and texel 3, which is texel 0 (REPEAT), 2 (CLAMP), 2 (MIRROR),
        # or black; v = 0.
        ("REPEAT", 10.0), ("CLAMP", 20.0), ("MIRROR", 20.0), ("BLACK", 10.0),
    ],
)
def test_bilinear_wrap_modes_at_the_edge(wrap, expected):
    np.testing.assert_allclose(sampling.bilinear(GRID, 2.5, 0.0, wrap), expected)


def test_wrap_indices():
    index = np.arange(-4, 7)
    np.testing.assert_array_equal(sampling.wrap_index(index, 3, "REPEAT")[0], [2, 0, 1, 2, 0, 1, 2, 0, 1, 2, 0])
    np.testing.assert_array_equal(sampling.wrap_index(index, 3, "CLAMP")[0], [0, 0, 0, 0, 0, 1, 2, 2, 2, 2, 2])
    np.testing.assert_array_equal(sampling.wrap_index(index, 3, "MIRROR")[0], [2, 2, 1, 0, 0, 1, 2, 2, 1, 0, 0])
    np.testing.assert_array_equal(sampling.wrap_index(index, 3, "BLACK")[1], [0, 0, 0, 0, 1, 1, 1, 0, 0, 0, 0])


def test_normalised_space_texel_centres():
    # The centre of texel (1, 1) is ((1 + 0.5) / 3, (1 + 0.5) / 2).
    np.testing.assert_allclose(sampling.sample(GRID, [[1.5 / 3, 0.75]]), [110.0])
    np.testing.assert_allclose(sampling.sample(GRID, [[1.5 / 3, 0.75]], filter="NEAREST"), [110.0])
    # Halfway between the centres of texels 0 and 1 on row 0.
    np.testing.assert_allclose(sampling.sample(GRID, [[1.0 / 3, 0.25]]), [5.0])
    # Nearest picks the texel the point falls in, wrapped.
    np.testing.assert_allclose(sampling.sample(GRID, [[1.1, 0.25]], filter="NEAREST"), [0.0])


def test_channels_are_kept():
    rgb = np.stack([GRID, 2 * GRID, 3 * GRID], axis=-1)
    np.testing.assert_allclose(sampling.sample(rgb, [[1.0 / 3, 0.25]]), [[5.0, 10.0, 15.0]])


def test_sample_1d_and_trilinear():
    table = np.array([0.0, 1.0, 4.0])
    np.testing.assert_allclose(sampling.sample_1d(table, [0.5, 1.0 / 3, 1.0]), [1.0, 0.5, 4.0])
    volume = np.arange(8, dtype=float).reshape(2, 2, 2)  # value = 4 w + 2 v + u at texel (u, v, w)
    # The centre of the volume is halfway between all eight texels: their mean.
    np.testing.assert_allclose(sampling.trilinear(volume, [[0.5, 0.5, 0.5]], "CLAMP"), [3.5])
    # At texel centre (u=1, v=0, w=1): 4 + 0 + 1.
    np.testing.assert_allclose(sampling.trilinear(volume, [[0.75, 0.25, 0.75]]), [5.0])
    # Linear along each axis: a quarter of the way from texel w=0 to w=1 (CLAMP keeps the edge).
    np.testing.assert_allclose(sampling.trilinear(volume, [[0.25, 0.25, 0.375]], "CLAMP"), [1.0])


@pytest.mark.parametrize(("wrap", "oiio_wrap"), [("REPEAT", "Periodic"), ("CLAMP", "Clamp"), ("BLACK", "Black"),
                                                  ("MIRROR", "Mirror")])
def test_bilinear_matches_openimageio(tmp_path, wrap, oiio_wrap):
    rng = np.random.default_rng(11)
    texture = rng.random((8, 16, 3)).astype(np.float32)
    path = tmp_path / "table.exr"
    images.write_image(path, texture, kind="data", bits="float")
    system = oiio.TextureSystem(False)
    options = oiio.TextureOpt()
    options.interpmode = oiio.InterpMode.Bilinear
    options.mipmode = oiio.MipMode.NoMIP
    options.swrap = options.twrap = getattr(oiio.Wrap, oiio_wrap)
    uv = rng.random((200, 2)) * 3 - 1
    ours = sampling.sample(texture, uv, wrap)
    # OpenImageIO's t runs from the file's top row; our v from the bottom row.
    reference = np.array([system.texture(str(path), options, s, 1.0 - t, 0, 0, 0, 0, 3) for s, t in uv])
    np.testing.assert_allclose(ours, reference, atol=1e-5)


def test_bicubic_is_the_cubic_b_spline():
    """The B-spline keeps constants and reproduces a linear ramp exactly (away from the edges), and at a
    texel smooths it with weights 1/6, 4/6, 1/6 of its neighbours: a lone bright texel reads 4/6 there."""
    ramp = np.tile(np.arange(8, dtype=np.float64), (6, 1))  # value = column index
    u = np.linspace(1.0, 6.0, 23)
    np.testing.assert_allclose(sampling.bicubic(ramp, u, np.full_like(u, 2.5), "CLAMP"), u, atol=1e-12)
    np.testing.assert_allclose(sampling.bicubic(np.full((5, 5, 2), 0.3), u / 2, u / 3, "REPEAT"), 0.3, atol=1e-12)
    spike = np.zeros((5, 5))
    spike[2, 2] = 1.0
    assert sampling.bicubic(spike, np.array([2.0]), np.array([2.0]), "BLACK")[0] == pytest.approx((4 / 6) ** 2)
    assert sampling.bicubic(spike, np.array([3.0]), np.array([2.0]), "BLACK")[0] == pytest.approx(4 / 36)
    centre = sampling.sample(spike, np.array([[0.5, 0.5]]), "BLACK", "BICUBIC")  # texel (2, 2)'s centre
    assert centre[0] == pytest.approx((4 / 6) ** 2)


def test_box_projection_weights_sum_to_one_and_survive_a_broken_normal():
    """Box projection's face weights: one face alone along an axis, a third each on the diagonal with a
    Blend, X alone without one, always summing to 1; a zero or NaN normal (a collapsed face) reads X
    alone instead of putting NaN in the map."""
    from addon.core.texture import shadernodes  # noqa: PLC0415

    rng = np.random.default_rng(3)
    normals = np.concatenate([rng.normal(size=(500, 3)), [[0, 0, 2.0], [0, -1.0, 0], [1, 1, 1.0], [0, 0, 0],
                                                          [np.nan, 0, 1]]])
    for blend in (0.0, 0.25, 1.0):
        weights = shadernodes._box_weights(normals, blend)
        np.testing.assert_allclose(weights.sum(axis=1), 1.0, atol=1e-12)
        assert (weights >= 0).all()
        np.testing.assert_array_equal(weights[-5:-3], [[0, 0, 1], [0, 1, 0]])
        np.testing.assert_array_equal(weights[-2:], [[1, 0, 0], [1, 0, 0]])
        expected = [1 / 3, 1 / 3, 1 / 3] if blend > 0 else [1, 0, 0]
        np.testing.assert_allclose(weights[-3], expected, atol=1e-12)
