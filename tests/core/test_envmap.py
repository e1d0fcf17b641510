# SPDX-License-Identifier: GPL-3.0-or-later
"""Environment maps in NumPy: the face table, round trips between layouts, continuity across edges,
engines' face selection table, equirectangular and sphere maps, reflection lookups."""

import numpy as np
import pytest

from addon.core.errors import OptionError
from addon.core.texture import envmap

# CONVENTIONS.md section 6, written out again: face -> (forward, right (a), up (b)) in the cube frame.
TABLE = {"+x": ((1, 0, 0), (0, 0, 1), (0, 1, 0)), "-x": ((-1, 0, 0), (0, 0, -1), (0, 1, 0)),
         "+y": ((0, 1, 0), (1, 0, 0), (0, 0, 1)), "-y": ((0, -1, 0), (1, 0, 0), (0, 0, -1)),
         "+z": ((0, 0, 1), (-1, 0, 0), (0, 1, 0)), "-z": ((0, 0, -1), (1, 0, 0), (0, 1, 0))}


def _field(directions_cube):
    """A smooth colour for every direction: (d + 1) / 2 plus a gentle wave, three channels."""
    d = np.asarray(directions_cube, dtype=np.float64)
    return ((d + 1) / 2 + 0.1 * np.sin(3 * d[:, [1, 2, 0]])).astype(np.float32)


def _cube_of(field, size):
    """A cube map whose texel centres hold ``field`` of their directions."""
    faces = np.empty((6, size, size, 3), dtype=np.float32)
    columns, rows = np.meshgrid(np.arange(size), np.arange(size))
    for face in range(6):
        u, v = (columns + 0.5) / size, 1.0 - (rows + 0.5) / size
        faces[face] = field(envmap.cube_direction(face, u.reshape(-1), v.reshape(-1))).reshape(size, size, 3)
    return faces


def _random_directions(n, seed=0):
    d = np.random.default_rng(seed).normal(size=(n, 3))
    return d / np.linalg.norm(d, axis=1, keepdims=True)


def test_the_face_table_is_the_conventions_table():
    for name, (forward, right, up) in TABLE.items():
        forward, right, up = (np.array(x, dtype=float) for x in (forward, right, up))
        for a, b in ((0.0, 0.0), (0.5, 0.0), (0.0, -0.25), (0.9, 0.7), (-0.6, 0.3)):
            face, u, v = envmap.cube_face_uv((forward + a * right + b * up)[None])
            assert envmap.FACES[face[0]] == name
            assert u[0] == pytest.approx((a + 1) / 2) and v[0] == pytest.approx((b + 1) / 2)


def test_ties_go_to_x_then_y_then_z():
    assert envmap.FACES[envmap.cube_face_uv([[1.0, 1.0, 1.0]])[0][0]] == "+x"
    assert envmap.FACES[envmap.cube_face_uv([[0.2, -1.0, 1.0]])[0][0]] == "-y"
    assert envmap.FACES[envmap.cube_face_uv([[0.0, 0.0, -1.0]])[0][0]] == "-z"


def test_face_coordinates_and_directions_round_trip():
    directions = _random_directions(5000)
    face, u, v = envmap.cube_face_uv(directions)
    np.testing.assert_allclose(envmap.cube_direction(face, u, v), directions, atol=1e-6)
    faces = np.random.default_rng(1).integers(0, 6, 3000)
    u, v = np.random.default_rng(2).random((2, 3000)) * 0.999 + 0.0005
    again = envmap.cube_face_uv(envmap.cube_direction(faces, u, v))
    np.testing.assert_array_equal(again[0], faces)
    np.testing.assert_allclose(again[1], u, atol=1e-6)
    np.testing.assert_allclose(again[2], v, atol=1e-6)


def test_the_frames_are_a_rotation_and_the_lecture_top_is_blenders_up():
    axes = np.eye(3)
    matrix = envmap.blender_to_cube(axes).T
    assert np.linalg.det(matrix) == pytest.approx(1.0)
    np.testing.assert_allclose(envmap.cube_to_blender(envmap.blender_to_cube(_random_directions(10))),
                               _random_directions(10), atol=1e-12)
    assert envmap.FACES[envmap.cube_face_uv(envmap.blender_to_cube([[0, 0, 1.0]]))[0][0]] == "+y"
    assert envmap.FACES[envmap.cube_face_uv(envmap.blender_to_cube([[0, 1.0, 0]]))[0][0]] == "-z"


def test_equirect_positions_are_blenders_environment_texture():
    width, height = 64, 32
    centre = envmap.equirect_direction(width / 2, height / 2, width, height)
    np.testing.assert_allclose(centre, [1.0, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(envmap.equirect_direction(width / 4, height / 2, width, height), [0, 1.0, 0],
                               atol=1e-12)
    np.testing.assert_allclose(envmap.equirect_direction(3, 0, width, height), [0, 0, 1.0], atol=1e-12)
    directions = _random_directions(2000, 3)
    columns, rows = envmap.equirect_position(directions, width, height)
    np.testing.assert_allclose(envmap.equirect_direction(columns, rows, width, height), directions, atol=1e-9)


def test_sphere_map_is_the_documented_formula_and_round_trips():
    u, v = envmap.sphere_map_uv([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])
    np.testing.assert_allclose(u[:3], [0.5, 0.75, 0.5])
    np.testing.assert_allclose(v, [0.5, 0.5, 1.0, 0.5])
    assert u[3] == pytest.approx(1.0)
    directions = _random_directions(2000, 4)
    np.testing.assert_allclose(envmap.sphere_map_direction(*envmap.sphere_map_uv(directions)), directions,
                               atol=1e-9)


def test_lookups_are_continuous_across_edges_and_corners():
    """Directions sweeping over an edge and round a corner read the smooth field as well there as inside a
    face: the border texels come from the neighbours."""
    size = 32
    padded = envmap.padded_faces(_cube_of(_field, size))
    steps = np.linspace(-0.3, 0.3, 801)
    edge = np.stack([np.ones_like(steps), np.full_like(steps, 0.3), 1.0 + steps], 1)  # over the +x / +z edge
    corner = np.stack([np.ones_like(steps), 1.0 + steps, 1.0 - steps], 1)  # through the corner of +x, +y, +z
    for sweep in (edge, corner):
        sweep = sweep / np.linalg.norm(sweep, axis=1, keepdims=True)
        error = np.abs(envmap.sample_cube(padded, sweep) - _field(sweep)).max()
        assert error < 2e-3  # a lookup clamped to each face is off by 7e-3 here
    # Inside a face the same lookups are as good: the edges are no worse than the interiors.
    inside = np.stack([np.ones(100), np.linspace(-0.5, 0.5, 100), np.full(100, 0.2)], 1)
    inside /= np.linalg.norm(inside, axis=1, keepdims=True)
    assert np.abs(envmap.sample_cube(padded, inside) - _field(inside)).max() < 2e-3


def test_equirect_and_sphere_map_round_trips_on_smooth_maps():
    size = 48
    faces = _cube_of(_field, size)
    equirect = envmap.cube_to_equirect(faces, 192, supersample=2)
    assert equirect.shape == (96, 192, 3)
    columns, rows = np.meshgrid(np.arange(192) + 0.5, np.arange(96) + 0.5)
    expected = _field(envmap.blender_to_cube(envmap.equirect_direction(columns.reshape(-1), rows.reshape(-1), 192,
                                                                       96)))
    np.testing.assert_allclose(equirect.reshape(-1, 3), expected, atol=5e-3)
    np.testing.assert_allclose(envmap.equirect_to_cube(equirect, size, supersample=2), faces, atol=1e-2)
    sphere = envmap.cube_to_sphere_map(faces, 96, supersample=2)
    error = np.abs(envmap.sphere_map_to_cube(sphere, size, supersample=2) - faces)
    # The sphere map squeezes each pole into one row (v linear in Rz): a few texels round +Z and -Z blur.
    assert np.mean(error < 2e-2) > 0.995 and error.max() < 0.1


@pytest.mark.parametrize("layout", ["CROSS_HORIZONTAL", "CROSS_VERTICAL", "STRIP"])
def test_layouts_round_trip_and_crosses_meet_at_their_edges(layout):
    size = 16
    faces = _cube_of(_field, size)
    image = envmap.assemble(faces, layout)
    np.testing.assert_array_equal(envmap.disassemble(image, layout), faces)
    if layout == "CROSS_HORIZONTAL":
        assert image.shape[:2] == (3 * size, 4 * size)
        # Across every seam of the middle row and above and below -z, neighbours differ as little as inside.
        step = np.abs(np.diff(image[size:2 * size], axis=1)).max()
        assert step < 0.15
        column = image[:, size:2 * size]
        assert np.abs(np.diff(column, axis=0)).max() < 0.15
    if layout == "CROSS_VERTICAL":
        column = image[:, size:2 * size]
        assert np.abs(np.diff(column, axis=0)).max() < 0.15


def test_engine_faces_read_through_the_opengl_face_selection_table():
    """The OpenGL specification's table (major axis -> face, sc, tc), s to the right and t down the
    image, reads the exported faces as the cube map reads its own."""
    size = 32
    faces = _cube_of(_field, size)
    engine = envmap.to_engine_faces(faces)
    directions = _random_directions(3000, 5)
    rx, ry, rz = directions.T
    table = [  # face index, sc, tc, ma for each major axis and sign
        (rx > 0, 0, -rz, -ry, rx), (rx < 0, 1, rz, -ry, rx), (ry > 0, 2, rx, rz, ry),
        (ry < 0, 3, rx, -rz, ry), (rz > 0, 4, rx, -ry, rz), (rz < 0, 5, -rx, -ry, rz)]
    axis = np.argmax(np.abs(directions), axis=1)
    values = np.empty((directions.shape[0], 3), dtype=np.float32)
    for index, (sign_ok, face, sc, tc, ma) in enumerate(table):
        chosen = (axis == index // 2) & sign_ok
        s = (sc[chosen] / np.abs(ma[chosen]) + 1) / 2
        t = (tc[chosen] / np.abs(ma[chosen]) + 1) / 2
        column = np.clip(np.floor(s * size).astype(int), 0, size - 1)
        row = np.clip(np.floor(t * size).astype(int), 0, size - 1)
        values[chosen] = engine[face, row, column]
    # Nearest texels against the field: within a texel's variation.
    assert np.abs(values - _field(directions)).max() < 0.1
    np.testing.assert_array_equal(envmap.from_engine_faces(engine), faces)
    # Without the mirroring the table reads the wrong texels.
    wrong = faces[0, np.clip(np.floor((-rz / np.abs(rx) + 1) / 2 * size).astype(int), 0, size - 1),
                  np.clip(np.floor((-rz / np.abs(rx) + 1) / 2 * size).astype(int), 0, size - 1)]
    assert np.abs(wrong[(axis == 0) & (rx > 0)] - _field(directions)[(axis == 0) & (rx > 0)]).max() > 0.1


def test_reflection_lookup_is_the_mirror_direction():
    size = 32
    faces = _cube_of(_field, size)
    normals = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    views = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 1.0]]) / np.array([[1.0], [1.0], [np.sqrt(2)]])
    expected_blender = np.array([[0.0, 0.0, 1.0], [0.0, -1.0, 0.0], [-1.0, 0.0, 1.0]]) / np.array(
        [[1.0], [1.0], [np.sqrt(2)]])
    np.testing.assert_allclose(envmap.reflect(normals, views), expected_blender, atol=1e-12)
    looked = envmap.lookup_reflection(faces, normals, views)
    np.testing.assert_allclose(looked, _field(envmap.blender_to_cube(expected_blender)), atol=5e-3)


def test_bad_shapes_and_sizes_are_refused():
    with pytest.raises(OptionError):
        envmap.cube_to_equirect(np.zeros((5, 4, 4, 3)), 16)
    with pytest.raises(OptionError):
        envmap.cube_to_equirect(np.zeros((6, 4, 4, 3)), 100000)
    with pytest.raises(OptionError):
        envmap.assemble(np.zeros((6, 4, 4, 3)), "CROSS_DIAGONAL")
