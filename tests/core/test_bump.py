# SPDX-License-Identifier: GPL-3.0-or-later
"""Bump maps in NumPy: Blinn's perturbation on closed forms, gradients of heights, encodings, Phong."""

import numpy as np
import pytest

from addon.core.errors import OptionError
from addon.core.texture import bake, bump, procedural, sampling, shading

SIDE = 2.0  # the test plane's side in object units: |Su| = |Sv| = SIDE
PLANE = np.array([[0, 0, 0], [SIDE, 0, 0], [SIDE, SIDE, 0], [0, SIDE, 0]], dtype=float)
PLANE_TRIANGLES = np.array([[0, 1, 2], [0, 2, 3]])
PLANE_UVS = PLANE[PLANE_TRIANGLES][:, :, :2] / SIDE


def _flat_plane(distance, space="TANGENT", green="OPENGL", matrix=None):
    """The plane's normal-map inputs: normal +Z, MikkTSpace tangent +X (along u), sign +1."""
    return bump.NormalBake(np.tile([0.0, 0.0, 1.0], (2, 3, 1)), np.tile([1.0, 0.0, 0.0], (2, 3, 1)),
                           np.ones((2, 3)), matrix, distance, space, green)


def _tilt_towards_minus_u(colour):
    normal = bump.decode(colour.reshape(1, 3))[0]
    return np.degrees(np.arctan2(-normal[0], normal[2])), normal


@pytest.mark.parametrize(("slope", "distance"), [(0.8, 0.5), (-2.0, 0.1), (3.0, 1.0)])
def test_a_height_ramp_tilts_the_normal_by_the_closed_form(slope, distance):
    """h = a u on a plane tilts the normal by atan(a d / |Su|) towards -Su, and not at all across it."""
    side = 64
    height = np.tile((np.arange(side) + 0.5) / side * slope, (side, 1))
    image, coverage = bake.bake_height_image(PLANE, PLANE_TRIANGLES, PLANE_UVS, height, _flat_plane(distance),
                                             (side, side), margin=0, wrap="CLAMP")
    assert coverage.all()
    expected = np.degrees(np.arctan(slope * distance / SIDE))
    for row, column in ((32, 32), (10, 50), (50, 7)):
        tilt, normal = _tilt_towards_minus_u(image[row, column])
        assert tilt == pytest.approx(expected, abs=1e-4)
        assert normal[1] == pytest.approx(0.0, abs=1e-6)


def test_the_course_shortcut_turns_the_bump_by_ninety_degrees():
    """N + Bu Sv - Bv Su (the shortcut) tilts a u-ramp's normal along v; Blinn's formula tilts it along -u."""
    normal = np.array([[0.0, 0.0, 1.0]])
    su, sv = np.array([[SIDE, 0.0, 0.0]]), np.array([[0.0, SIDE, 0.0]])
    bu, bv = np.array([0.5]), np.array([0.0])
    blinn = bump.perturb(normal, su, sv, bu, bv)[0]
    shortcut = bump.normalized(normal + bu[:, None] * sv - bv[:, None] * su)[0]
    assert blinn[0] < 0 and blinn[1] == pytest.approx(0.0)
    assert shortcut[0] == pytest.approx(0.0) and shortcut[1] > 0
    blinn_direction = blinn[:2] / np.linalg.norm(blinn[:2])
    shortcut_direction = shortcut[:2] / np.linalg.norm(shortcut[:2])
    assert np.degrees(np.arccos(np.dot(blinn_direction, shortcut_direction))) == pytest.approx(90.0)


def test_perturb_is_the_bump_nodes_normalize_n_minus_d_grad_h():
    """For any tangents of the triangle, Blinn's N' equals normalize(n - d grad_s h) with grad_s h the
    height's gradient along the surface (what Blender's Bump node computes)."""
    rng = np.random.default_rng(4)
    n = 200
    su, sv = rng.normal(size=(n, 3)), rng.normal(size=(n, 3))
    normal = bump.normalized(np.cross(su, sv))
    gradient = rng.normal(size=(n, 3))  # the height's 3D gradient
    distance = 0.3
    bu = distance * np.einsum("ij,ij->i", gradient, su)
    bv = distance * np.einsum("ij,ij->i", gradient, sv)
    surface = gradient - normal * np.einsum("ij,ij->i", gradient, normal)[:, None]
    np.testing.assert_allclose(bump.perturb(normal, su, sv, bu, bv), bump.normalized(normal - distance * surface),
                               atol=1e-12)


@pytest.mark.parametrize("wrap", ["REPEAT", "CLAMP", "MIRROR"])
def test_height_gradients_are_central_differences_with_the_wrap(wrap):
    rng = np.random.default_rng(1)
    height = rng.random((5, 7))
    bu, bv = bump.height_gradients(height, wrap)
    # inside: (h[i + 1] - h[i - 1]) / (2 / W)
    assert bu[2, 3] == pytest.approx((height[2, 4] - height[2, 2]) * 7 / 2)
    assert bv[2, 3] == pytest.approx((height[3, 3] - height[1, 3]) * 5 / 2)
    beyond_left = {"REPEAT": height[:, -1], "CLAMP": height[:, 0], "MIRROR": height[:, 0]}[wrap]
    np.testing.assert_allclose(bu[:, 0], (height[:, 1] - beyond_left) * 7 / 2)
    beyond_top = {"REPEAT": height[0], "CLAMP": height[-1], "MIRROR": height[-1]}[wrap]
    np.testing.assert_allclose(bv[-1], (beyond_top - height[-2]) * 5 / 2)
    with pytest.raises(OptionError):
        bump.height_gradients(height, "CLIP")


def test_bilinear_reads_texel_centres_and_blends_between_them():
    image = np.arange(12, dtype=float).reshape(3, 4)
    centres = np.array([[(1 + 0.5) / 4, (2 + 0.5) / 3]])
    assert sampling.sample(image, centres)[0] == pytest.approx(image[2, 1])
    halfway = np.array([[2 / 4, (1 + 0.5) / 3]])  # between columns 1 and 2 of row 1
    assert sampling.sample(image, halfway)[0] == pytest.approx((image[1, 1] + image[1, 2]) / 2)
    wrapped = np.array([[0.5 / 4 - 1.0, 0.5 / 3 + 2.0]])
    assert sampling.sample(image, wrapped, "REPEAT")[0] == pytest.approx(image[0, 0])


def test_tangent_space_round_trips_through_the_frame_the_normal_map_node_decodes_with():
    rng = np.random.default_rng(2)
    n = 300
    shading_normal = rng.normal(size=(n, 3)) * 0.9  # interpolated: not unit length
    tangent = rng.normal(size=(n, 3))
    signs = np.where(rng.random(n) < 0.5, -1.0, 1.0)
    target = bump.normalized(shading_normal + 0.3 * rng.normal(size=(n, 3)))
    coordinates = bump.to_tangent_space(target, tangent, signs, shading_normal)
    bitangent = signs[:, None] * np.cross(shading_normal, tangent)
    decoded = bump.normalized(coordinates[:, :1] * tangent + coordinates[:, 1:2] * bitangent
                              + coordinates[:, 2:] * shading_normal)
    np.testing.assert_allclose(decoded, target, atol=1e-9)
    for green in bump.GREENS:
        np.testing.assert_allclose(bump.decode(bump.encode(coordinates, green), green), coordinates, atol=1e-6)


def test_directx_flips_green_only():
    up = np.array([[0.0, 0.6, 0.8]])
    np.testing.assert_allclose(bump.encode(up, "OPENGL"), [[0.5, 0.8, 0.9]], atol=1e-7)
    np.testing.assert_allclose(bump.encode(up, "DIRECTX"), [[0.5, 0.2, 0.9]], atol=1e-7)


def test_a_flat_height_bakes_the_flat_colour_and_object_space_is_the_normal_itself():
    flat = np.full((8, 8), 0.5)
    image, _ = bake.bake_height_image(PLANE, PLANE_TRIANGLES, PLANE_UVS, flat, _flat_plane(1.0), (16, 16), margin=0)
    np.testing.assert_allclose(image.reshape(-1, 3), np.tile([0.5, 0.5, 1.0], (256, 1)), atol=1e-6)
    ramp = np.tile((np.arange(16) + 0.5) / 16, (16, 1))
    tangent, _ = bake.bake_height_image(PLANE, PLANE_TRIANGLES, PLANE_UVS, ramp, _flat_plane(0.4), (16, 16),
                                        margin=0, wrap="CLAMP")
    rotated = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # the object turned 90 degrees
    world, _ = bake.bake_height_image(PLANE, PLANE_TRIANGLES, PLANE_UVS, ramp,
                                      _flat_plane(0.4, "OBJECT", matrix=rotated), (16, 16), margin=0, wrap="CLAMP")
    # On this plane the tangent frame is the object's axes, and object space does not turn with the object.
    np.testing.assert_allclose(world[8, 8], tangent[8, 8], atol=1e-6)


def test_world_scale_halves_the_tilt():
    """Distance is in world units: the object scaled by 2 has half the slope per world unit."""
    ramp = np.tile((np.arange(32) + 0.5) / 32, (32, 1))
    plain, _ = bake.bake_height_image(PLANE, PLANE_TRIANGLES, PLANE_UVS, ramp, _flat_plane(1.0), (32, 32), margin=0,
                                      wrap="CLAMP")
    scaled, _ = bake.bake_height_image(PLANE, PLANE_TRIANGLES, PLANE_UVS, ramp,
                                       _flat_plane(1.0, matrix=2 * np.eye(3)), (32, 32), margin=0, wrap="CLAMP")
    assert np.tan(np.radians(_tilt_towards_minus_u(plain[16, 16])[0])) == pytest.approx(1 / SIDE, rel=1e-5)
    assert np.tan(np.radians(_tilt_towards_minus_u(scaled[16, 16])[0])) == pytest.approx(1 / (2 * SIDE), rel=1e-5)


@pytest.mark.parametrize("texture", [name for name, spec in procedural.TEXTURES.items() if spec.analytic])
def test_analytic_height_gradients_match_finite_differences(texture):
    rng = np.random.default_rng(3)
    points = rng.uniform(-2, 2, (3000, 3))
    spec = procedural.TEXTURES[texture]
    params = {"scale": 1.7}
    shade = spec.shade(points, params, 0.4, 9, np.float64, gradient=True)
    step = 1e-4
    differences = np.stack([
        (spec.shade(points + step * axis, params, 0.4, 9).height.astype(float)
         - spec.shade(points - step * axis, params, 0.4, 9).height.astype(float)) / (2 * step)
        for axis in np.eye(3)], axis=1)
    error = np.abs(shade.gradient - differences).max(axis=1) / (1 + np.abs(differences).max(axis=1))
    # Most points are far from a crease (|noise| in turbulence, a vein's cusp); there the two agree closely.
    assert np.median(error) < 1e-3
    assert np.mean(error < 1e-2) > 0.95


def test_the_solid_bake_bumps_marble_by_its_closed_form_and_reports_its_height():
    """Marble with strength 0 and sharpness 1 is 0.5 + 0.5 sin(2 pi f x): on the plane its slope along u is
    known, so the baked normal is too."""
    frequency, distance, side = 0.25, 0.5, 64
    params = {"strength": 0.0, "sharpness": 1.0, "frequency": frequency}
    image, _ = bake.bake_texture(PLANE, PLANE_TRIANGLES, PLANE_UVS, "MARBLE", params, (side, side), margin=0,
                                 normals=_flat_plane(distance))
    for column in (5, 32, 60):
        x = (column + 0.5) / side * SIDE
        slope = 0.5 * np.cos(2 * np.pi * frequency * x) * 2 * np.pi * frequency
        expected = bump.normalized(np.array([[-distance * slope, 0.0, 1.0]]))[0]
        np.testing.assert_allclose(bump.decode(image[20, column, 6:9][None])[0], expected, atol=1e-5)
        assert image[20, column, 5] == pytest.approx(0.5 + 0.5 * np.sin(2 * np.pi * frequency * x), abs=1e-5)


def test_step_textures_bump_at_their_edges_over_a_texel():
    image, _ = bake.bake_texture(PLANE, PLANE_TRIANGLES, PLANE_UVS, "STRIPES", {"frequency": 1.0}, (64, 64),
                                 margin=0, normals=_flat_plane(0.01))
    tilted = np.flatnonzero(np.abs(bump.decode(image[32, :, 6:9])[:, 0]) > 1e-6)
    # Stripe edges at x = 0.5, 1.0, 1.5 (and 2.0) fall between texels 15|16, 31|32, 47|48, 63|64.
    np.testing.assert_array_equal(tilted, [15, 31, 47, 63])
    # The stripe is the raised part: going from stripe to gap (x up) the surface drops, the normal leans +x.
    assert bump.decode(image[32, 15, 6:9][None])[0, 0] > 0


def test_bad_normal_inputs_are_refused():
    for settings in (bump.BumpSettings(-1.0), bump.BumpSettings(float("nan")), bump.BumpSettings(0.1, "WORLD"),
                     bump.BumpSettings(0.1, "TANGENT", "UP")):
        with pytest.raises(OptionError):
            settings.check()
    with pytest.raises(OptionError, match="tangents"):
        bake.bake_height_image(PLANE, PLANE_TRIANGLES, PLANE_UVS, np.zeros((4, 4)),
                               bump.NormalBake(np.zeros((2, 3, 3))), (8, 8))


def test_phong_on_closed_forms():
    n = np.array([[0.0, 0.0, 1.0]])
    # Light along N, viewer along N: ka + kd + ks.
    np.testing.assert_allclose(shading.phong(n, [0, 0, 1], [0, 0, 1], 0.1, 0.5, 0.25, 10), [[0.85] * 3])
    # Grazing and behind: only the ambient term (negative dot products clamp to 0).
    np.testing.assert_allclose(shading.phong(n, [1, 0, 0], [1, 0, 0], 0.1, 0.5, 0.0, 10), [[0.1] * 3], atol=1e-12)
    # The highlight peaks at the mirror direction of the light.
    light = np.array([1.0, 0.0, 1.0]) / np.sqrt(2)
    angles = np.radians(np.linspace(-80, 80, 161))
    views = np.stack([np.sin(angles), np.zeros_like(angles), np.cos(angles)], axis=1)
    lit = shading.phong(np.repeat(n, 161, axis=0), light, views, 0.0, 0.0, 1.0, 20)[:, 0]
    assert np.degrees(angles[np.argmax(lit)]) == pytest.approx(-45.0)
    assert lit.max() == pytest.approx(1.0)


def test_a_bumped_planes_shading_matches_its_analytic_normal_field():
    """Phong on the baked normal map (decoded) against Phong on the closed-form bumped normals."""
    frequency, distance, side = 0.5, 0.3, 48
    params = {"strength": 0.0, "sharpness": 1.0, "frequency": frequency}
    image, _ = bake.bake_texture(PLANE, PLANE_TRIANGLES, PLANE_UVS, "MARBLE", params, (side, side), margin=0,
                                 supersample=1, normals=_flat_plane(distance))
    x = (np.arange(side) + 0.5) / side * SIDE
    slope = 0.5 * np.cos(2 * np.pi * frequency * x) * 2 * np.pi * frequency
    analytic = bump.normalized(np.stack([-distance * slope, np.zeros(side), np.ones(side)], axis=1))
    light, view = [0.6, 0.0, 0.8], [0.0, 0.0, 1.0]
    expected = shading.phong(analytic, light, view, 0.05, [0.8, 0.7, 0.6], 0.5, 30)
    baked = shading.phong(bump.decode(image[24, :, 6:9]), light, view, 0.05, [0.8, 0.7, 0.6], 0.5, 30)
    np.testing.assert_allclose(baked, expected, atol=2e-3)
    # The bumps show: the shading varies across the veins by more than a file's step.
    assert np.ptp(baked[:, 0]) > 0.1
