# SPDX-License-Identifier: GPL-3.0-or-later
"""Closed-form values of the documented mappings (CONVENTIONS.md section 2) and their corner repairs."""

import numpy as np
import pytest

from addon.core.errors import MeshError, OptionError
from addon.core.meshdata import MeshArrays
from addon.core.uv import mapping
from tests.core import meshes


def test_planar_window_adds_origin():
    # Hand computed: x in [2, 6] -> u in [0.25, 0.75]; y in [-1, 1] -> v in [0.5, 1].
    points = [[2.0, -1.0, 9.0], [6.0, 1.0, 9.0], [3.0, 0.0, 9.0]]
    uv = mapping.planar(points, "Z", uv_min=(0.25, 0.5), uv_max=(0.75, 1.0))
    np.testing.assert_allclose(uv, [[0.25, 0.5], [0.75, 1.0], [0.375, 0.75]])


def test_planar_bounds_and_axes():
    bounds = ((0.0, 0.0, 0.0), (10.0, 20.0, 40.0))
    point = [[5.0, 5.0, 10.0]]
    np.testing.assert_allclose(mapping.planar(point, "Z", bounds), [[0.5, 0.25]])
    np.testing.assert_allclose(mapping.planar(point, "X", bounds), [[0.25, 0.25]])  # (y, z)
    np.testing.assert_allclose(mapping.planar(point, "Y", bounds), [[0.5, 0.25]])  # (x, z)
    # A 2D box works too, and a zero-extent axis maps to the centre instead of dividing by zero.
    np.testing.assert_allclose(mapping.planar(point, "Z", ((0, 0), (10, 0))), [[0.5, 0.5]])


@pytest.mark.parametrize(
    ("alpha_degrees", "expected_u"),
    [(0, 0.0), (45, 1 - 45 / 360), (90, 0.75), (180, 0.5), (225, 1 - 225 / 360), (270, 0.25), (315, 0.125)],
)
def test_cylindrical_both_branches(alpha_degrees, expected_u):
    # u = 1 - alpha / 2 pi whichever branch of the arccos formula applies (y > 0 or y <= 0).
    alpha = np.radians(alpha_degrees)
    radius = 3.0
    points = [[radius * np.cos(alpha), radius * np.sin(alpha), 1.5]]
    uv = mapping.cylindrical(points, height=6.0)
    np.testing.assert_allclose(uv, [[expected_u, 0.25]], atol=1e-12)
    mirrored = mapping.cylindrical(points, height=6.0, mirror_u=True)
    np.testing.assert_allclose(mirrored[0, 0], alpha / (2 * np.pi), atol=1e-12)


def test_cylindrical_direct_formula_values():
    # arccos(x / r) / 2 pi for y <= 0: the point (-1, -1) has arccos(-1/sqrt 2) = 3 pi / 4 -> u = 3/8.
    uv = mapping.cylindrical([[-1.0, -1.0, 0.0], [-1.0, 1.0, 2.0]])
    np.testing.assert_allclose(uv, [[3 / 8, 0.0], [1 - 3 / 8, 1.0]])


def test_cylindrical_own_radius_and_axis_points_are_finite():
    # Points at different radii on the same ray share u; a point on the axis stays finite.
    uv = mapping.cylindrical([[0.0, -1.0, 0.0], [0.0, -7.0, 1.0], [0.0, 0.0, 0.5]])
    assert np.isfinite(uv).all()
    np.testing.assert_allclose(uv[0, 0], uv[1, 0])
    np.testing.assert_allclose(uv[:, 1], [0.0, 1.0, 0.5])


def test_spherical_values():
    s = 1 / np.sqrt(2)
    points = [[2.0, 0.0, 0.0], [0.0, 2.0, 0.0], [s, 0.0, s], [0.0, -1.0, -1.0], [0.0, 0.0, 5.0], [0, 0, 0]]
    uv = mapping.spherical(points)
    expected = [[0.0, 0.5], [0.75, 0.5], [0.0, 0.75], [0.25, 0.25], [0.0, 1.0], [0.0, 0.5]]
    np.testing.assert_allclose(uv, expected, atol=1e-12)
    np.testing.assert_allclose(mapping.spherical(points[:2], mirror_u=True)[:, 0], [0.0, 0.25], atol=1e-12)


def test_on_axis_uses_relative_tolerance():
    points = np.array([[0.0, 0.0, 1.0], [1e-9, 0.0, -1.0], [1e-3, 0.0, 0.0]])
    np.testing.assert_array_equal(mapping.on_axis(points), [True, True, False])


def test_cube_sides_unmirrored_and_atlas_cells():
    box = ((-1.0, -1.0, -1.0), (1.0, 1.0, 1.0))
    # A point on each side, seen from outside: at the side's right-top quarter it lands at the cell's
    # (0.75, 0.75) point, so no side is mirrored.
    points = np.array(
        [[1, 0.5, 0.5], [-1, -0.5, 0.5], [-0.5, 1, 0.5], [0.5, -1, 0.5], [0.5, 0.5, 1], [0.5, -0.5, -1]],
        dtype=float,
    )
    normals = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], dtype=float)
    uv, side = mapping.cube(points, normals, atlas=False, bounds=box)
    np.testing.assert_array_equal(side, np.arange(6))
    np.testing.assert_allclose(uv, np.full((6, 2), 0.75))
    uv_atlas, _ = mapping.cube(points, normals, atlas=True, bounds=box)
    cell = mapping.CUBE_CELL
    usable = cell - 2 * mapping.CUBE_CELL_MARGIN
    for index, (column, row) in enumerate(mapping._CUBE_CELLS):
        expected = np.array([column, row]) * cell + mapping.CUBE_CELL_MARGIN + 0.75 * usable
        np.testing.assert_allclose(uv_atlas[index], expected)
    # Cells never overlap: every side's UVs stay inside its own cell.
    assert uv_atlas.max() <= 1.0


def test_cube_ties_go_to_x_then_y():
    normals = np.array([[1.0, 1.0, 1.0], [0.0, -1.0, 1.0]])
    _, side = mapping.cube(np.zeros((2, 3)), normals)
    np.testing.assert_array_equal(side, [0, 3])


def test_solid_coordinates():
    points = [[0.0, 0.0, 0.0], [2.0, 4.0, 8.0], [1.0, 1.0, 2.0]]
    np.testing.assert_allclose(mapping.solid(points), [[0, 0, 0], [1, 1, 1], [0.5, 0.25, 0.25]])
    np.testing.assert_allclose(mapping.solid([[3.0, 3.0, 3.0]], bounds=((0, 0, 0), (2, 2, 2))), [[1.5] * 3])


def test_wrap_modes():
    uv = np.array([[0.3, 1.2], [-0.2, 0.7]])
    np.testing.assert_allclose(mapping.wrap(uv, "REPEAT"), [[0.3, 0.2], [0.8, 0.7]])
    np.testing.assert_allclose(mapping.wrap(uv, "CLAMP"), [[0.3, 1.0], [0.0, 0.7]])
    np.testing.assert_allclose(mapping.wrap(uv, "MIRROR"), [[0.3, 0.8], [0.2, 0.7]])
    # Two tiles: (u * 2) mod 1.
    np.testing.assert_allclose(mapping.wrap(uv, "REPEAT", tiles=(2, 2)), [[0.6, 0.4], [0.6, 0.4]])
    # Use only the upper right quarter of the texture.
    np.testing.assert_allclose(
        mapping.wrap([[0.5, 0.5]], "CLAMP", window=((0.5, 0.5), (1.0, 1.0))), [[0.75, 0.75]]
    )
    with pytest.raises(OptionError):
        mapping.wrap(uv, "SPIRAL")


def test_repair_seams_and_poles():
    # Two triangles: one across the seam (0.95, 0.05, 0.9) and a pole triangle (pole, 0.2, 0.3).
    corner_u = np.array([0.95, 0.05, 0.9, 0.0, 0.2, 0.3])
    face_start = np.array([0, 3])
    repaired = mapping.repair_seams(corner_u, face_start)
    np.testing.assert_array_equal(repaired, [True, False])
    np.testing.assert_allclose(corner_u[:3], [0.95, 1.05, 0.9])
    pole = np.array([False, False, False, True, False, False])
    assert mapping.repair_poles(corner_u, pole, face_start) == 1
    np.testing.assert_allclose(corner_u[3], 0.25)


@pytest.mark.parametrize(
    ("mesh_name", "kind"),
    [
        ("uv_sphere", "SPHERICAL"),
        ("icosphere", "SPHERICAL"),
        ("capped_cylinder", "CYLINDRICAL"),
        ("torus", "CYLINDRICAL"),
        ("torus", "SPHERICAL"),
    ],
)
def test_map_mesh_is_finite_and_continuous(mesh_name, kind):
    mesh = getattr(meshes, mesh_name)()
    options = mapping.MappingOptions(mapping=kind, origin="OBJECT")
    uv, report = mapping.map_mesh(mesh, options)
    assert uv.dtype == np.float32 and uv.shape == (mesh.n_corners, 2)
    assert np.isfinite(uv).all()
    side_face = ~meshes.cap_faces(mesh) if report.cap_faces else np.ones(mesh.n_faces, bool)
    side = np.repeat(side_face, mesh.face_size())
    side_u = np.where(side, uv[:, 0], np.nan)
    u_range = np.fmax.reduceat(side_u, mesh.face_start) - np.fmin.reduceat(side_u, mesh.face_start)
    assert np.nanmax(u_range) <= 0.5
    assert report.seam_faces > 0
    # Turning the mesh half a turn moves the seam to the other side and shifts u by 0.5: every side face,
    # the repaired seam faces included, keeps its UV area and winding.
    turned, _ = mapping.map_mesh(meshes.rotated_half_turn(mesh), options)
    area = meshes.signed_uv_area(uv, mesh.face_start)
    turned_area = meshes.signed_uv_area(turned, mesh.face_start)
    np.testing.assert_allclose(area[side_face], turned_area[side_face], atol=1e-6)


def test_poles_take_u_from_their_face():
    mesh = meshes.icosphere()
    uv, report = mapping.map_mesh(mesh, mapping.MappingOptions(mapping="SPHERICAL"))
    assert report.pole_corners == 10  # five triangles meet at each of the two poles
    pole = mapping.on_axis(mesh.positions)[mesh.corner_vert]
    for corner in np.flatnonzero(pole):
        face = np.searchsorted(mesh.face_start, corner, side="right") - 1
        corners = np.arange(mesh.face_start[face], mesh.face_start[face] + 3)
        others = corners[corners != corner]
        np.testing.assert_allclose(uv[corner, 0], uv[others, 0].mean(), rtol=1e-6)


def _cap_corner(mesh):
    return np.repeat(meshes.cap_faces(mesh), mesh.face_size())


def test_cylinder_caps_are_discs_in_their_own_region():
    mesh = meshes.capped_cylinder(radius=2.0, height=3.0)
    uv, report = mapping.map_mesh(mesh, mapping.MappingOptions(mapping="CYLINDRICAL"))
    cap = _cap_corner(mesh)
    assert report.cap_faces == 2
    assert (uv[~cap, 1] <= 0.5 + 1e-6).all()
    assert (uv[cap, 1] >= 0.5).all()
    # The top cap's ring is a circle of radius 0.24 about (0.75, 0.75).
    top = cap & (mesh.positions[mesh.corner_vert][:, 2] > 1.0)
    np.testing.assert_allclose(np.hypot(uv[top, 0] - 0.75, uv[top, 1] - 0.75), 0.24, rtol=1e-5)
    # Without caps the whole square is the side's.
    uv_plain, report_plain = mapping.map_mesh(mesh, mapping.MappingOptions(mapping="CYLINDRICAL", caps=False))
    assert report_plain.cap_faces == 0 and uv_plain[:, 1].max() == pytest.approx(1.0)


def test_map_mesh_window_tiles_and_face_mask():
    mesh = meshes.capped_cylinder()
    options = mapping.MappingOptions(mapping="PLANAR", uv_min=(0.5, 0.5), uv_max=(1, 1), tiles=(2, 4))
    uv, _ = mapping.map_mesh(mesh, options)
    np.testing.assert_allclose(uv.min(axis=0), [1.0, 2.0], atol=1e-6)
    np.testing.assert_allclose(uv.max(axis=0), [2.0, 4.0], atol=1e-6)
    # Only the masked faces' corners change; the bounds come from the masked faces alone.
    previous = np.full((mesh.n_corners, 2), 7.0, dtype=np.float32)
    mask = np.zeros(mesh.n_faces, dtype=bool)
    mask[:3] = True
    out, report = mapping.map_mesh(mesh, mapping.MappingOptions(mapping="PLANAR"), mask, previous.copy())
    changed = np.repeat(mask, mesh.face_size())
    np.testing.assert_array_equal(out[~changed], previous[~changed])
    assert report.faces == 3
    np.testing.assert_allclose(out[changed].min(axis=0), [0, 0], atol=1e-6)
    np.testing.assert_allclose(out[changed].max(axis=0), [1, 1], atol=1e-6)


def test_bad_meshes_get_clear_errors():
    empty = MeshArrays(np.zeros((0, 3)), np.zeros(0, np.int32), np.zeros(0, np.int32), name="Empty")
    with pytest.raises(MeshError, match="'Empty' has no faces"):
        mapping.map_mesh(empty, mapping.MappingOptions())
    nan = meshes.capped_cylinder()
    nan.positions = nan.positions.copy()
    nan.positions[0] = np.nan
    with pytest.raises(MeshError, match="NaN"):
        mapping.map_mesh(nan, mapping.MappingOptions())
    with pytest.raises(OptionError):
        mapping.map_mesh(meshes.capped_cylinder(), mapping.MappingOptions(mapping="HELIX"))
    with pytest.raises(OptionError):
        mapping.map_mesh(meshes.capped_cylinder(), mapping.MappingOptions(tiles=(0, 1)))


def test_zero_radius_points_everywhere_stay_finite():
    # Every vertex on the axis: a degenerate "cylinder" must still produce finite UVs.
    positions = np.array([[0, 0, 0], [0, 0, 1], [0, 0, 2]], dtype=float)
    mesh = MeshArrays(positions, np.array([0, 1, 2], np.int32), np.array([0], np.int32))
    for kind in mapping.MAPPINGS:
        if kind == "ATLAS":  # xatlas is never handed a mesh without area: a clear error instead
            with pytest.raises(MeshError, match="zero area"):
                mapping.map_mesh(mesh, mapping.MappingOptions(mapping=kind))
            continue
        uv, _ = mapping.map_mesh(mesh, mapping.MappingOptions(mapping=kind))
        assert np.isfinite(uv).all()
