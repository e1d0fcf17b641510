# SPDX-License-Identifier: GPL-3.0-or-later
"""The triangles that tile each face (meshdata.polygon_triangles), and the layouts of meshes whose faces
are concave n-gons or folded over themselves: checked against the polygons themselves (their shoelace
areas, which no triangulation enters, and points inside them by their winding numbers)."""

import numpy as np
import pytest

from addon.core import meshdata
from addon.core.errors import MeshError
from addon.core.uv import charts, distortion, mapping
from tests.core import meshes


def _in_plane(points, rng):
    """Polygon corners ``points (k, 2)`` set into a random plane in space, turned and moved: (x, y, z)."""
    frame, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    if np.linalg.det(frame) < 0:
        frame[:, 0] *= -1  # a rotation, so the winding round the plane's normal stays counter-clockwise
    placed = np.c_[points, np.zeros(len(points))] @ frame.T + rng.normal(size=3) * 10
    return tuple(np.ascontiguousarray(placed[:, k]) for k in range(3)), frame[:, 2]


def _winding(polygon, point) -> int:
    """How often the closed ``polygon (k, 2)`` winds round ``point (2,)`` (counter-clockwise positive)."""
    angles = np.arctan2(polygon[:, 1] - point[1], polygon[:, 0] - point[0])
    turn = np.diff(np.r_[angles, angles[0]])
    return int(round(float(np.sum((turn + np.pi) % (2 * np.pi) - np.pi)) / (2 * np.pi)))


def _star(k, rng):
    """A random simple polygon: corners round a centre at increasing angles, no gap a half turn or more."""
    while True:
        angles = np.sort(rng.uniform(0, 2 * np.pi, k))
        if np.max(np.diff(np.r_[angles, angles[0] + 2 * np.pi])) < 0.9 * np.pi:
            radius = rng.uniform(0.2, 1.0, k)
            return np.stack([radius * np.cos(angles), radius * np.sin(angles)], axis=1)


def _comb(teeth):
    """A comb: a spine along the bottom and ``teeth`` teeth up, no corner sees all the others."""
    points = [(0.0, 0.0), (2.0 * teeth + 1, 0.0), (2.0 * teeth + 1, 1.0)]
    for tooth in range(teeth, 0, -1):
        x = 2.0 * tooth
        points += [(x, 1.0), (x, 4.0), (x - 1, 4.0), (x - 1, 1.0)]
    return np.array(points + [(0.0, 1.0)])


def _spiral(turns, steps):
    """A thick spiral: a strip wound ``turns`` times, its outer edge out and its inner edge back."""
    t = np.linspace(0, 2 * np.pi * turns, steps)
    outer = np.stack([(2 + t) * np.cos(t), (2 + t) * np.sin(t)], axis=1)
    inner = np.stack([(1 + t) * np.cos(t), (1 + t) * np.sin(t)], axis=1)
    return np.concatenate([outer, inner[::-1]])


POLYGONS = {"comb": _comb(5), "spiral": _spiral(2.5, 60), **{f"star {k}": _star(k, np.random.default_rng(k))
                                                             for k in (4, 5, 7, 12, 40)}}


@pytest.mark.parametrize("name", POLYGONS)
def test_the_triangles_of_a_polygon_tile_it_in_any_plane(name):
    polygon = POLYGONS[name]
    k = polygon.shape[0]
    xyz, normal = _in_plane(polygon, np.random.default_rng(3))
    triangles = meshdata.polygon_triangles(xyz, np.array([0]))
    assert triangles.shape == (k - 2, 3)
    points = np.stack(xyz, axis=1)[triangles]
    facing = np.cross(points[:, 1] - points[:, 0], points[:, 2] - points[:, 0]) @ normal
    # Every triangle faces the way the polygon does (or has no area: three corners in a row, as along the
    # comb's spine), they add up to its area, and each lies inside it.
    area = meshes.polygon_area(polygon)
    assert (facing > -1e-12 * area).all()
    assert 0.5 * facing.sum() == pytest.approx(area, rel=1e-9)
    centres = polygon[triangles].mean(axis=1)
    assert all(_winding(polygon, centre) == 1 for centre, twice in zip(centres, facing, strict=True) if twice > 1e-9)
    # Each triangle lists its corners in the polygon's order, and each after the first adds one corner
    # across an edge of the triangles before it.
    for row in triangles:
        assert ((np.roll(row, -np.argmin(row))[1:] - np.min(row)) > 0).all()
        a, b, c = np.roll(row, -np.argmin(row))
        assert a < b < c
    seen, edges = set(triangles[0]), {frozenset(e) for e in ((0, 1), (1, 2), (2, 0)) for e in [triangles[0][list(e)]]}
    for row in triangles[1:]:
        assert row[0] in seen and row[1] in seen and row[2] not in seen
        assert frozenset(row[:2]) in edges
        seen.add(row[2])
        edges |= {frozenset(row[[0, 2]]), frozenset(row[[1, 2]]), frozenset(row[:2])}


def test_convex_faces_keep_their_fans_and_polygons_of_many_sizes_are_cut_together():
    rng = np.random.default_rng(9)
    polygons = [_star(k, rng) for k in (3, 4, 5, 5, 9, 9, 9, 16)] + [_comb(3), _spiral(1.5, 20)]
    convex = [np.stack([np.cos(t), np.sin(t)], axis=1) for t in (np.linspace(0, 2 * np.pi, k, endpoint=False)
                                                                for k in (3, 4, 6, 11))]
    polygons += convex
    corners = np.concatenate(polygons)
    xyz = (corners[:, 0], corners[:, 1], np.zeros(corners.shape[0]))
    sizes = np.array([len(p) for p in polygons])
    face_start = np.cumsum(sizes) - sizes
    together = meshdata.polygon_triangles(xyz, face_start)
    alone = np.concatenate([meshdata.polygon_triangles(tuple(c[s:s + n] for c in xyz), np.array([0])) + s
                            for s, n in zip(face_start, sizes, strict=True)])
    np.testing.assert_array_equal(together, alone)
    fan = meshdata.fan_triangles(face_start, corners.shape[0])
    first = np.cumsum(sizes - 2) - (sizes - 2)
    for start, count in zip(first[-4:], (sizes - 2)[-4:], strict=True):
        np.testing.assert_array_equal(together[start:start + count], fan[start:start + count])


def _polygons_clean(mesh, corner_uv):
    """Every face's UV polygon turns the way the face does with a fair share of the texture (shoelace
    areas against the surface's, no triangulation involved), and no grid point lies in two UV polygons."""
    sizes = meshdata.face_sizes(mesh.face_start, mesh.n_corners)
    uv = np.asarray(corner_uv, dtype=np.float64)
    areas = np.array([meshes.polygon_area(uv[s:s + n]) for s, n in zip(mesh.face_start, sizes, strict=True)])
    surface = np.linalg.norm(mesh.area_vectors(), axis=1) / 2
    share = areas / surface / (areas.sum() / surface.sum())
    grid = np.stack(np.meshgrid(np.linspace(0, 1, 97), np.linspace(0, 1, 97)), axis=-1).reshape(-1, 2)
    covered = np.zeros(grid.shape[0], dtype=int)
    for s, n in zip(mesh.face_start, sizes, strict=True):
        polygon = uv[s:s + n]
        low, high = polygon.min(axis=0), polygon.max(axis=0)
        near = np.flatnonzero(((grid >= low) & (grid <= high)).all(axis=1))
        covered[near] += [abs(_winding(polygon, point)) for point in grid[near]]
    return share.min() > 0.2 and (covered <= 1).all()


def test_the_fast_atlas_lays_out_concave_ngons_whose_fans_turn_over():
    mesh = meshes.l_blocks()
    fan = meshdata.fan_triangles(mesh.face_start, mesh.n_corners)
    assert (mesh.triangles() != fan).any()  # the L's fan from its first corner turns over
    corner_uv, report = mapping.map_mesh(mesh, mapping.MappingOptions(mapping="ATLAS", unwrap_preset="FAST"))
    assert _polygons_clean(mesh, corner_uv)
    measured = distortion.measure(mesh.positions, mesh.corner_vert, mesh.face_start, corner_uv)
    assert measured.summary().clean and measured.summary().l2 < 1.01
    # A sheet that bends by less than the tilt allowed is one chart: the concave faces do not split it.
    assert charts.layout(mesh).charts == 1


def test_a_face_folded_over_itself_gets_a_convex_polygon_of_its_own():
    # Two quads of a strip, and between them a bow tie (a quad whose corners cross: its triangles face
    # opposite ways) and a quad creased shut: no plane shows them without turning a triangle over.
    positions = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 1, 0], [2, 0, 0], [3, 0, 0], [3, 1, 0],
                 [2, 0.02, 0.999], [4, 0, 0], [4, 1, 0]]
    faces = [[0, 1, 2, 3], [1, 4, 5, 2], [5, 6, 7, 4], [6, 9, 10, 8], [8, 10, 7, 6]]
    mesh = meshes._mesh(positions, faces, "Folded")
    corner_uv, _ = mapping.map_mesh(mesh, mapping.MappingOptions(mapping="ATLAS", unwrap_preset="FAST"))
    measured = distortion.measure(mesh.positions, mesh.corner_vert, mesh.face_start, corner_uv)
    assert measured.summary().clean, measured.summary().describe()
    assert (corner_uv >= 0).all() and (corner_uv <= 1).all()


def _unrolling_nothing(monkeypatch):
    """The Fast atlas as it was before faces were unrolled: every face of its own is projected (or drawn
    convex)."""
    monkeypatch.setattr(charts, "_developed", lambda faces, *rest: (
        np.zeros(faces.shape[0], dtype=bool), np.zeros(0, dtype=np.int64), np.zeros((0, 2)), np.zeros(0)))


def test_without_unrolling_and_the_convex_polygon_a_bow_tie_is_refused(monkeypatch):
    positions = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 1, 0], [2, 0, 0]]
    mesh = meshes._mesh(positions, [[0, 1, 2, 3], [1, 4, 5, 2]], "BowTie")
    _unrolling_nothing(monkeypatch)
    monkeypatch.setattr(charts, "_tilted_from", lambda direction, *rest: np.zeros(direction.shape[0], dtype=bool))
    with pytest.raises(MeshError, match="flipped|collapsed"):
        mapping.map_mesh(mesh, mapping.MappingOptions(mapping="ATLAS", unwrap_preset="FAST"))


def _band(degrees, corners_per_row=15, height=0.4):
    """One polygon: a band round the z axis through ``degrees`` of a unit circle, ``height`` tall, its
    lower row forwards and its upper row back."""
    angles = np.radians(np.linspace(0.0, degrees, corners_per_row))
    lower = np.stack([np.cos(angles), np.sin(angles), np.zeros_like(angles)], axis=1)
    upper = lower[::-1] + [0.0, 0.0, height]
    return meshes._mesh(np.r_[lower, upper], [list(range(2 * corners_per_row))], "Band")


def _lengths_kept(mesh, corner_uv):
    """Every triangle's three side lengths in UV over the same on the surface: ``returns (t, 3)``."""
    tri = mesh.triangles()
    xyz = mesh.positions[mesh.corner_vert[tri]]
    uv = corner_uv[tri]
    return np.stack([np.linalg.norm(uv[:, k] - uv[:, k - 1], axis=1) / np.linalg.norm(xyz[:, k] - xyz[:, k - 1], axis=1)
                     for k in range(3)], axis=1)


def test_a_bent_ngon_of_its_own_unrolls_with_no_stretch_at_all(monkeypatch):
    # A band bent round 220 degrees of a cylinder, one polygon: no plane shows it without squeezing its
    # ends to slivers; unrolled along its triangles, every triangle keeps its sides in proportion.
    mesh = _band(220.0)
    corner_uv, _ = mapping.map_mesh(mesh, mapping.MappingOptions(mapping="ATLAS", unwrap_preset="FAST"))
    ratio = _lengths_kept(mesh, corner_uv)
    assert np.ptp(ratio) < 1e-4 * ratio.mean()  # single-precision UVs: short sides carry 1e-5
    summary = distortion.measure(mesh.positions, mesh.corner_vert, mesh.face_start, corner_uv).summary()
    assert summary.clean and abs(summary.l2 - 1.0) < 1e-6
    assert (corner_uv >= 0).all() and (corner_uv <= 1).all()
    _unrolling_nothing(monkeypatch)  # as before: projected or drawn convex, and stretched
    before, _ = mapping.map_mesh(mesh, mapping.MappingOptions(mapping="ATLAS", unwrap_preset="FAST"))
    assert distortion.measure(mesh.positions, mesh.corner_vert, mesh.face_start, before).summary().l2 > 1.1


def test_faces_of_their_own_in_a_mesh_unroll_each_with_its_own_triangles():
    # Bands bent by different amounts, side by side and apart: each its own chart, each unrolled exactly.
    rng = np.random.default_rng(5)
    positions, faces = [], []
    for k, degrees in enumerate((30.0, 120.0, 200.0, 300.0)):
        band = _band(degrees, corners_per_row=int(rng.integers(4, 20)))
        faces.append(list(range(len(positions), len(positions) + len(band.positions))))
        positions.extend(band.positions + [5.0 * k, 0.0, 0.0])
    mesh = meshes._mesh(positions, faces, "Bands")
    corner_uv, _ = mapping.map_mesh(mesh, mapping.MappingOptions(mapping="ATLAS", unwrap_preset="FAST"))
    ratio = _lengths_kept(mesh, corner_uv)
    assert np.ptp(ratio) < 1e-4 * ratio.mean()  # one scale for all: the atlas stretches none of them
    assert distortion.measure(mesh.positions, mesh.corner_vert, mesh.face_start, corner_uv).summary().clean


def _ramp(turns=1.5, steps=40, rise=0.05):
    """One polygon: a spiral ramp between radii 1 and 2 winding ``turns`` times round the z axis,
    rising ``rise`` per turn (so it never meets itself in space)."""
    angles = np.linspace(0.0, 2 * np.pi * turns, steps)
    z = rise * angles / (2 * np.pi)
    inner = np.stack([np.cos(angles), np.sin(angles), z], axis=1)
    outer = (np.stack([2 * np.cos(angles), 2 * np.sin(angles), z], axis=1))[::-1]
    mesh = meshes._mesh(np.r_[inner, outer], [list(range(2 * steps))], "Ramp")
    # Its triangles across the ramp, from the inner edge to the outer, as a modeller's would be (so all
    # face down, the polygon's way: seen from below, it is no fold).
    i = np.arange(steps - 1)
    outer_at = 2 * steps - 1 - i  # the outer corner at the angle of inner corner i
    mesh.cache_triangles(np.concatenate([np.stack([i, i + 1, outer_at], axis=1),
                                         np.stack([i + 1, outer_at - 1, outer_at], axis=1)]))
    return mesh


def _most_windings(mesh, corner_uv) -> int:
    """The most times any point of a fine grid over the square is wound round by one face's UV polygon."""
    grid = np.stack(np.meshgrid(np.linspace(0, 1, 81), np.linspace(0, 1, 81)), axis=-1).reshape(-1, 2)
    sizes = meshdata.face_sizes(mesh.face_start, mesh.n_corners)
    return max(abs(_winding(corner_uv[s:s + n], point)) for s, n in zip(mesh.face_start, sizes, strict=True)
               for point in grid)


def test_a_face_that_unrolls_and_projects_over_itself_is_drawn_convex(monkeypatch):
    # A spiral ramp of a turn and a half: unrolled or seen from above, it lies over itself.
    mesh = _ramp()
    corner_uv, _ = mapping.map_mesh(mesh, mapping.MappingOptions(mapping="ATLAS", unwrap_preset="FAST"))
    assert _most_windings(mesh, corner_uv) == 1
    assert distortion.measure(mesh.positions, mesh.corner_vert, mesh.face_start, corner_uv).summary().clean
    kept = charts._developed(np.array([0]), mesh.face_start, mesh.corner_xyz(), _triangles_of(mesh))[0]
    assert not kept.any()
    # Projected anyway, it lies over itself, and the layout's exact check (a face's triangles against each
    # other too) refuses it rather than write it.
    monkeypatch.setattr(charts, "_projected_over_itself", lambda faces, *rest: np.zeros(faces.shape[0], dtype=bool))
    with pytest.raises(MeshError, match="overlapping"):
        mapping.map_mesh(mesh, mapping.MappingOptions(mapping="ATLAS", unwrap_preset="FAST"))


def _triangles_of(mesh):
    """The triangles as the Fast atlas hands them round: their vectors, faces, corners and which show."""
    sizes = meshdata.face_sizes(mesh.face_start, mesh.n_corners).astype(np.int64)
    vectors, face_of = charts._triangle_vectors(mesh.corner_xyz(), mesh.triangles(), sizes, mesh.area_vectors())
    return vectors, face_of, mesh.triangles(), np.ones(face_of.shape[0], dtype=bool)


# A plate 4 by 1 with a bump on one long side near its end: its principal axes lean off its long edges,
# and its smallest box lies along them.
# (Its corners start at the bump, so that the long edge is not where unrolling starts.)
_PLATE = [(3.3, 1.3), (3.0, 1.0), (0.0, 1.0), (0.0, 0.0), (4.0, 0.0), (4.0, 1.0), (3.6, 1.0)]


@pytest.mark.parametrize("as_fan", [False, True])
def test_a_parts_long_straight_edge_lies_along_an_axis(as_fan):
    # One n-gon (a chart of one face, unrolled) or a fan of triangles round a point inside (a chart of
    # many faces, projected), set in a random plane: either way its long bottom edge ends up along u or v.
    rng = np.random.default_rng(11)
    outline = np.array(_PLATE)
    points = np.r_[outline, [[3.3, 0.5]]] if as_fan else outline  # the fan faces all one way
    xyz, _ = _in_plane(points, rng)
    positions = np.stack(xyz, axis=1)
    n = len(outline)
    faces = [[n, k, (k + 1) % n] for k in range(n)] if as_fan else [list(range(n))]
    mesh = meshes._mesh(positions, faces, "Plate")
    corner_uv, _ = mapping.map_mesh(mesh, mapping.MappingOptions(mapping="ATLAS", unwrap_preset="FAST"))
    assert charts.layout(mesh).charts == 1
    uv_of_vertex = np.zeros((len(positions), 2))
    uv_of_vertex[mesh.corner_vert] = corner_uv
    edge = uv_of_vertex[4] - uv_of_vertex[3]
    assert np.abs(edge).min() < 1e-5 * np.abs(edge).max()
    # ... which gives it a box no larger than the plate's own, 4 by 1.3, in the plate's units.
    du, dv = np.ptp(uv_of_vertex[:n], axis=0)
    scale = np.hypot(*edge) / 4.0
    assert du * dv <= 4.0 * 1.3 * scale ** 2 * (1 + 1e-5)
