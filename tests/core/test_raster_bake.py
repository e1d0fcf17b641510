# SPDX-License-Identifier: GPL-3.0-or-later
"""Rasterisation in UV space, islands, padding and baking."""

import numpy as np
import pytest

from addon.core import colour
from addon.core.errors import OptionError
from addon.core.io import images
from addon.core.meshdata import fan_triangles
from addon.core.texture import bake, procedural, raster
from addon.core.uv import mapping
from tests.core import meshes


def _centres(width, height):
    j, i = np.mgrid[0:height, 0:width]
    return np.stack([(i + 0.5) / width, (j + 0.5) / height], axis=-1).reshape(-1, 2)


def _point_sides(triangle_uvs, points):
    """Brute force, per triangle and point: strictly inside (1), on the boundary (0) or outside (-1)."""
    result = []
    for a, b, c in triangle_uvs:
        def side(p, q):
            return (q[0] - p[0]) * (points[:, 1] - p[1]) - (q[1] - p[1]) * (points[:, 0] - p[0])
        s = np.stack([side(a, b), side(b, c), side(c, a)], axis=1)
        s = np.where(np.abs(s) < 1e-12, 0.0, s)
        strictly = (s > 0).all(axis=1) | (s < 0).all(axis=1)
        closed = (s >= 0).all(axis=1) | (s <= 0).all(axis=1)
        result.append(np.where(strictly, 1, np.where(closed, 0, -1)))
    return np.array(result)


def test_every_texel_centre_inside_is_covered_exactly_once():
    # A fan of triangles around a vertex that sits exactly on a texel centre, with edges and vertices on
    # texel centres, one triangle wound the other way.
    width, height = 16, 16
    centre = (np.array([8, 8]) + 0.5) / 16
    ring = (np.array([[2, 2], [14, 3], [13, 13], [3, 12], [2, 7]]) + 0.5) / 16
    fan = [[centre, ring[k], ring[(k + 1) % 5]] for k in range(5)]
    fan[1] = [fan[1][0], fan[1][2], fan[1][1]]
    uv = np.array(fan)
    fragments = raster.rasterize(uv, (width, height))
    counts = np.bincount(fragments.texel, minlength=width * height)
    sides = _point_sides(uv, _centres(width, height))
    inside_some = (sides == 1).any(axis=0)
    # On an inner shared edge or the shared vertex the centre belongs to the interior of the fan's union;
    # on the union's outer boundary it may go either way (the top-left rule decides), but only once.
    points = _centres(width, height)
    on_outer = np.zeros(points.shape[0], dtype=bool)
    for k in range(5):
        p, q = ring[k], ring[(k + 1) % 5]
        cross = (q[0] - p[0]) * (points[:, 1] - p[1]) - (q[1] - p[1]) * (points[:, 0] - p[0])
        along = ((points - p) @ (q - p)) / ((q - p) @ (q - p))
        on_outer |= (np.abs(cross) < 1e-12) & (along >= -1e-12) & (along <= 1 + 1e-12)
    on_inner = ((sides == 0).any(axis=0)) & ~on_outer
    outside_all = (sides == -1).all(axis=0)
    assert counts.max() == 1
    assert (counts[inside_some | on_inner] == 1).all()
    assert (counts[outside_all] == 0).all()


def test_random_shared_edges_are_watertight():
    # Split the unit square into many triangles from random points: every centre exactly once.
    rng = np.random.default_rng(5)
    grid = 7
    corners = np.stack(np.meshgrid(np.linspace(0, 1, grid), np.linspace(0, 1, grid)), -1)
    corners[1:-1, 1:-1] += rng.uniform(-0.05, 0.05, (grid - 2, grid - 2, 2))
    triangles = []
    for i in range(grid - 1):
        for j in range(grid - 1):
            a, b, c, d = corners[i, j], corners[i, j + 1], corners[i + 1, j + 1], corners[i + 1, j]
            triangles += [[a, b, c], [a, c, d]]
    fragments = raster.rasterize(np.array(triangles), (37, 23))
    texels, counts = np.unique(fragments.texel, return_counts=True)
    assert counts.max() == 1 and texels.size == 37 * 23


def test_plane_positions_are_the_affine_map():
    # A plane whose UVs are an affine image of its positions: every texel's interpolated position must be
    # that affine map evaluated at the texel centre.
    positions = np.array([[0.0, 0.0, 1.0], [4.0, 0.0, 1.0], [4.0, 2.0, 1.0], [0.0, 2.0, 1.0]])
    triangles = np.array([[0, 1, 2], [0, 2, 3]])
    uv = positions[triangles][:, :, :2] / [4.0, 2.0]
    fragments = raster.rasterize(uv, (8, 4), supersample=1)
    points = fragments.interpolate(positions[triangles])
    centres = _centres(8, 4)[fragments.texel]
    np.testing.assert_allclose(points, np.column_stack([centres * [4.0, 2.0], np.ones(len(points))]), atol=1e-12)
    assert fragments.texel.size == 32
    np.testing.assert_allclose(fragments.bary.sum(axis=1), 1.0)


def test_supersampling_places_s_by_s_samples_per_texel():
    uv = np.array([[[0, 0], [1, 0], [1, 1]], [[0, 0], [1, 1], [0, 1]]], dtype=float)
    fragments = raster.rasterize(uv, (4, 4), supersample=3)
    np.testing.assert_array_equal(np.bincount(fragments.texel, minlength=16), np.full(16, 9))


def test_uv_islands():
    a = [[[0, 0], [0.2, 0], [0.2, 0.2]], [[0, 0], [0.2, 0.2], [0, 0.2]]]
    b = [[[0.5, 0.5], [0.7, 0.5], [0.7, 0.7]]]
    c = [[[0.7, 0.5], [0.9, 0.5], [0.7, 0.7]]]  # shares an edge with b
    labels = raster.uv_islands(np.array(a + b + c, dtype=float))
    np.testing.assert_array_equal(labels, [0, 0, 1, 1])


def test_tangent_frames_of_a_scaled_plane():
    positions = np.array([[0.0, 0, 0], [2, 0, 0], [0, 3, 0]])
    su, sv, normal = raster.tangent_frames(positions, [[0, 1, 2]], [[[0, 0], [1, 0], [0, 1]]])
    np.testing.assert_allclose(su, [[2, 0, 0]])
    np.testing.assert_allclose(sv, [[0, 3, 0]])
    np.testing.assert_allclose(normal, [[0, 0, 1]])


def _two_islands():
    positions = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    triangles = np.array([[0, 1, 2], [0, 2, 3]])
    left = np.array([[[0.1, 0.1], [0.4, 0.1], [0.4, 0.9]], [[0.1, 0.1], [0.4, 0.9], [0.1, 0.9]]])
    right = left + [0.5, 0.0]
    return np.concatenate([positions, positions + [5, 0, 0]]), np.concatenate([triangles, triangles + 4]), \
        np.concatenate([left, right])


def test_bake_matches_the_texture_at_texel_positions():
    positions, triangles, uv = _two_islands()
    image, coverage = bake.bake_texture(positions, triangles, uv, "CHECKER", {"scale": 3.0}, (32, 32), margin=0)
    fragments = raster.rasterize(uv, (32, 32))
    points = fragments.interpolate(positions[triangles])
    color, _, _ = procedural.TEXTURES["CHECKER"].evaluate(points, {"scale": 3.0})
    np.testing.assert_array_equal(coverage.reshape(-1)[fragments.texel], True)
    assert coverage.sum() == fragments.texel.size
    np.testing.assert_allclose(image.reshape(-1, len(bake.CHANNELS))[fragments.texel, :3], color)
    np.testing.assert_allclose(image.reshape(-1, len(bake.CHANNELS))[~coverage.reshape(-1)], 0.0)


def test_padding_fills_the_margin_and_never_crosses_islands():
    positions, triangles, uv = _two_islands()
    # One colour per island (the checker's cells are larger than each island), so bleeding shows.
    params = {"scale": 0.2, "color_a": (0.2, 0.2, 0.2), "color_b": (0.8, 0.8, 0.8)}
    image, coverage = bake.bake_texture(positions, triangles, uv, "CHECKER", params, (40, 20), margin=3)
    plain, plain_coverage = bake.bake_texture(positions, triangles, uv, "CHECKER", params, (40, 20), margin=0)
    np.testing.assert_array_equal(coverage, plain_coverage)
    # Covered texels keep their values exactly.
    np.testing.assert_array_equal(image[coverage], plain[coverage])
    # Padding reaches exactly 3 texels (Chebyshev distance) beyond the islands; alpha marks filled texels.
    filled = image[:, :, 4] > 0
    np.testing.assert_array_equal(filled, _chebyshev_distance(coverage) <= 3)
    # The left half holds the left island and its padding only, the right half the right island's.
    left = np.zeros_like(filled)
    left[:, :20] = True
    np.testing.assert_array_equal(np.unique(image[filled & left][:, 0]), [np.float32(0.2)])
    np.testing.assert_array_equal(np.unique(image[filled & ~left][:, 0]), [np.float32(0.8)])


def _chebyshev_distance(mask):
    distance = np.where(mask, 0, 10**6)
    for _ in range(max(mask.shape)):
        padded = np.pad(distance, 1, constant_values=10**6)
        neighbours = [padded[1 + dy:padded.shape[0] - 1 + dy, 1 + dx:padded.shape[1] - 1 + dx]
                      for dy in (-1, 0, 1) for dx in (-1, 0, 1)]
        updated = np.minimum(distance, np.min(neighbours, axis=0) + 1)
        if np.array_equal(updated, distance):
            break
        distance = updated
    return distance


def test_seam_repaired_uvs_wrap_around():
    mesh = meshes.uv_sphere(32, 16)
    uv, _ = mapping.map_mesh(mesh, mapping.MappingOptions(mapping="SPHERICAL"))
    corners = fan_triangles(mesh.face_start, mesh.n_corners)
    image, coverage = bake.bake_texture(mesh.positions, mesh.corner_vert[corners], uv[corners], "NOISE", None,
                                        (64, 32), margin=0)
    # Columns at both ends are covered: the seam faces' parts beyond u = 1 land at u near 0.
    assert coverage[4:-4, 0].all() and coverage[4:-4, -1].all()


def test_supersampled_bake_averages_samples():
    positions, triangles, uv = _two_islands()
    sharp, _ = bake.bake_texture(positions, triangles, uv, "CHECKER", {"scale": 7.0}, (16, 16), margin=0)
    smooth, coverage = bake.bake_texture(positions, triangles, uv, "CHECKER", {"scale": 7.0}, (16, 16),
                                         supersample=4, margin=0)
    assert set(np.unique(sharp[coverage][:, 0])) <= {0.0, 1.0}
    assert ((smooth[coverage][:, 0] > 0) & (smooth[coverage][:, 0] < 1)).any()


def test_absurd_requests_are_refused_before_work():
    positions, triangles, uv = _two_islands()
    with pytest.raises(OptionError, match="1 to 16384"):
        bake.bake_texture(positions, triangles, uv, "NOISE", resolution=(100000, 100000))
    with pytest.raises(OptionError, match="GiB"):
        bake.bake_texture(positions, triangles, uv, "NOISE", resolution=(16384, 16384), memory_limit=1 << 30)
    with pytest.raises(OptionError, match="There is no texture"):
        bake.bake_texture(positions, triangles, uv, "VELVET")


def test_cancel_stops_the_bake():
    positions, triangles, uv = _two_islands()
    with pytest.raises(InterruptedError):
        bake.bake_texture(positions, triangles, uv, "NOISE", resolution=(64, 64), progress=lambda done, total: False)


def test_marble_survives_png_and_exr(tmp_path):
    mesh = meshes.capped_cylinder(32)
    uv, _ = mapping.map_mesh(mesh, mapping.MappingOptions(mapping="CYLINDRICAL"))
    corners = fan_triangles(mesh.face_start, mesh.n_corners)
    image, _ = bake.bake_texture(mesh.positions, mesh.corner_vert[corners], uv[corners], "MARBLE", None, (64, 64))
    color = image[:, :, :3]
    images.write_image(tmp_path / "marble.png", color, kind="color", bits=8)
    images.write_image(tmp_path / "marble16.png", color, kind="color", bits=16)
    images.write_image(tmp_path / "marble.exr", color, kind="color", bits="half")
    images.write_image(tmp_path / "marble32.exr", color, kind="color", bits="float")
    # PNG stores sRGB-encoded code values: the round trip is exact to half a code value, in sRGB.
    encoded = colour.linear_to_srgb(color)
    np.testing.assert_allclose(colour.linear_to_srgb(images.read_image(tmp_path / "marble.png")), encoded,
                               atol=0.5 / 255 + 1e-6)
    np.testing.assert_allclose(colour.linear_to_srgb(images.read_image(tmp_path / "marble16.png")), encoded,
                               atol=0.5 / 65535 + 1e-6)
    np.testing.assert_allclose(images.read_image(tmp_path / "marble.exr"), color, rtol=1e-3, atol=1e-4)
    np.testing.assert_array_equal(images.read_image(tmp_path / "marble32.exr"), color)
