# SPDX-License-Identifier: GPL-3.0-or-later
"""Angle defects and developability verdicts on shapes whose curvature is known."""

import numpy as np
import pytest

from addon.core.uv import developability
from tests.core import meshes


def _analyse(mesh, seams=None):
    return developability.analyse(mesh.positions, mesh.corner_vert, mesh.face_start, seams)


def test_corner_angles_of_a_square_and_a_triangle():
    positions = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [3, 0, 0]])
    angles = developability.corner_angles(positions, np.array([0, 1, 2, 3, 1, 4, 2]), np.array([0, 4]))
    np.testing.assert_allclose(angles[:4], np.pi / 2)
    # The triangle (1, 0), (3, 0), (1, 1): a right angle, then atan(1/2), then the rest of pi.
    np.testing.assert_allclose(angles[4:], [np.pi / 2, np.arctan2(1, 2), np.pi / 2 - np.arctan2(1, 2)], atol=1e-12)
    assert angles[4:].sum() == pytest.approx(np.pi)


def test_the_sphere_is_curved_positively_everywhere_with_total_4_pi():
    report = _analyse(meshes.uv_sphere(24, 12))
    assert not report.developable and not report.unrolls and report.kind == "CURVED"
    (island,) = report.islands
    assert island.sign == "POSITIVE" and island.negative == 0
    assert island.total_curvature == pytest.approx(4 * np.pi)  # Gauss-Bonnet: 2 pi chi, chi = 2
    assert (report.defect > 0).all() and not report.boundary.any()
    assert len(island.worst) == developability.WORST_LISTED
    assert "not developable" in report.describe() and "positive" in report.describe()


def test_the_torus_is_positive_outside_negative_inside_and_totals_zero():
    mesh = meshes.torus(32, 16)
    report = _analyse(mesh)
    (island,) = report.islands
    assert island.kind == "CURVED" and island.sign == "MIXED"
    assert island.total_curvature == pytest.approx(0.0, abs=1e-9)  # chi = 0
    radius = np.hypot(mesh.positions[:, 0], mesh.positions[:, 1])
    assert (report.defect[radius > 1.05] > 0).all()
    assert (report.defect[radius < 0.95] < 0).all()


def test_the_side_of_a_cylinder_is_flat_and_its_rims_are_boundary():
    report = _analyse(meshes.tube(20, 5))
    assert report.developable and report.kind == "FLAT"
    mesh_z = meshes.tube(20, 5).positions[:, 2]
    np.testing.assert_array_equal(report.boundary, (mesh_z == 0) | (mesh_z == 2.0))
    interior = ~report.boundary
    np.testing.assert_allclose(report.defect[interior], 0.0, atol=1e-12)
    assert report.islands[0].max_defect < 1e-12


def test_a_cone_is_flat_but_for_its_apex():
    mesh = meshes.cone(24, 4, radius=1.0, height=1.5)
    report = _analyse(mesh)
    assert report.kind == "CONE_POINTS" and report.unrolls and not report.developable
    apex = mesh.positions.shape[0] - 1
    assert np.flatnonzero(report.curved).tolist() == [apex]
    # The apex's defect is what unrolling the cone leaves out: 2 pi (1 - sin(half angle)), approached by
    # the polygonal cone's own angles.
    assert report.islands[0].worst[0][0] == apex and report.islands[0].worst[0][1] > 0
    assert "cone point" in report.describe()
    # Without the apex (a lampshade) nothing is curved.
    assert _analyse(meshes.cone(24, 4, apex=False)).developable


def test_a_box_has_its_curvature_at_the_eight_corners():
    plain = _analyse(meshes.box(1))
    corners = np.abs(plain.defect - np.pi / 2) < 1e-12
    assert corners.sum() == 8 and plain.curved.sum() == 8
    assert plain.kind == "CURVED"  # on six quads every vertex is a corner, and corners touch
    divided = _analyse(meshes.box(3))
    assert divided.kind == "CONE_POINTS" and divided.curved.sum() == 8
    assert divided.islands[0].total_curvature == pytest.approx(4 * np.pi)


def test_seams_split_islands_and_make_their_vertices_boundary():
    mesh = meshes.capped_cylinder(12)
    whole = _analyse(mesh)
    assert whole.kind == "CURVED" and len(whole.islands) == 1  # the rims carry the curvature
    rims = np.array([[s, (s + 1) % 12] for s in range(12)] + [[12 + s, 12 + (s + 1) % 12] for s in range(12)])
    cut = _analyse(mesh, rims)
    assert len(cut.islands) == 3 and cut.developable
    assert sorted(island.faces for island in cut.islands) == [1, 1, 12]
    assert cut.boundary.all()


def test_non_manifold_edges_and_loose_vertices_are_counted():
    positions = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [9, 9, 9]])
    corner_vert = np.array([0, 1, 2, 1, 0, 3, 0, 1, 4])  # three triangles on the edge 0-1
    report = developability.analyse(positions, corner_vert, np.array([0, 3, 6]))
    assert report.non_manifold_edges == 1 and report.loose_vertices == 1
    assert np.isnan(report.defect[5]) and len(report.islands) == 3
    assert "non-manifold" in report.describe()


def test_curvature_spread_over_half_a_million_faces_is_still_curvature():
    # Each vertex of a fine sphere bends less than the tolerance, yet the sphere does not unroll.
    from addon.core import shapes  # noqa: PLC0415

    sphere = shapes.uv_sphere(700, 700)
    report = developability.analyse(sphere.positions, sphere.corner_vert, sphere.face_start)
    assert np.nanmax(np.abs(report.defect[~report.boundary])) < developability.DEFAULT_TOLERANCE
    assert report.kind == "CURVED" and not report.unrolls
    # A fine tube (flat, but for rounding) still unrolls.
    tube = meshes.tube(700, 300)
    assert developability.analyse(tube.positions, tube.corner_vert, tube.face_start).unrolls
