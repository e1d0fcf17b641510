# SPDX-License-Identifier: GPL-3.0-or-later
"""Projection charts: an atlas in a fraction of a second, for the Atlas mapping's Fast preset.

The faces are sorted by the way they face: each takes the nearest of a set of directions (the 26
directions to the faces, edges and corners of a cube, moved by a few rounds of area-weighted k-means to
where the mesh's normals actually gather). A chart is a connected run of faces with the same direction,
joined across manifold edges that are not marked as seams; neighbouring charts then merge in pairs
while every face of the merged chart stays within :data:`MERGE_DEGREES` of its mean normal, and the
crumbs that pairing leaves join a larger neighbour where the bound still holds. Each chart is projected
orthographically onto the plane across its mean normal, which keeps lengths up to the tilt of each face
(a face tilted by t shrinks by cos t across the tilt and not at all along it), scaled by the factor that
makes the whole atlas's L2 stretch least (:func:`_even_scale`, a closed form), turned to its principal
axes and its smallest box, and the charts are nested into the unit square by their outlines
(:mod:`.nesting`) with a padding of whole texels.

Faces with a triangle tilted more than :data:`MAX_TILT_DEGREES` from their chart's plane become charts
of their own, so no face turns over. A chart of one face of four corners or more is unrolled along its
own triangles, each keeping its shape (a bent n-gon, a quad creased shut, a bow tie): no stretch at
all. Only a face that unrolls over itself (a band winding past a turn) is projected like any chart, or,
where it folds or its projection lies over itself too, drawn as a convex polygon. A chart can still fold
over itself where the surface winds round (a spiral ramp, an ear, a pleat in a scan). So the charts are
checked, laid side by side on shelves, before they are packed (packing only turns and moves a chart and
keeps charts apart, so nothing overlaps once packed that did not there): :func:`overlap.prove` clears
most charts from their vertices and boundaries; the faces of the others are searched exactly, or, when
they are much of the mesh, the faces the proof marks become charts of their own at once; every face that
lies over another of its chart becomes a chart of its own, what is left of the chart falls apart into
its connected pieces, and the charts are checked again.
The square is packed once, at the end.
"""

import functools
import math
from dataclasses import dataclass

import numpy as np

from .. import meshdata
from ..errors import MeshError
from . import distortion, nesting, overlap

__all__ = ["ChartLayout", "start_directions", "cluster_directions", "edge_faces", "layout"]

# k-means rounds that move the 26 starting directions to the mesh's own; each runs on at most
# _SAMPLE_FACES faces (a regular sample), the last assignment on every face.
KMEANS_ROUNDS = 3
_SAMPLE_FACES = 20000
MAX_TILT_DEGREES = 75.0
# A face of its own that cannot be unrolled (it would lie over itself) and whose triangles (slivers
# aside) are not all within FOLDED_DEGREES of the one direction that shows them best is folded over
# itself: no plane shows it without turning a triangle over or squeezing it to nothing, and it is laid
# out as a convex polygon instead. Up to that, it is projected (a triangle at 88 degrees keeps a
# thirtieth of its area: stretched, but far less than a big curved n-gon drawn round a circle).
FOLDED_DEGREES = 88.0
# Neighbouring charts merge, in pairs, while every face of the merged chart is sure to lie within
# MERGE_DEGREES of its mean normal (fewer, larger charts; the stretch stays below 1 / cos of it).
MERGE_DEGREES = 60.0
# ... but never across an edge where the surface folds by more than this (a crease: a box's edge).
CREASE_DEGREES = 60.0
MERGE_ROUNDS = 8
MERGE_PASSES = 2
# Charts of this many faces or fewer left after the pairing join a larger neighbour (see _absorb_small).
SMALL_CHART_FACES = 3
# Rounds of the check (proof, exact search of what it cannot clear, overlapping faces set apart); one
# clears every overlap, the others are a safeguard.
CHECK_ROUNDS = 4
# The share of the faces, in charts the proof cannot clear, up to which they are searched face by face
# (beyond it, the faces it marks become charts of their own: a layout costs less than that search).
SEARCHED_SHARE = 0.25
# Packings tried while the padding between charts and the square's side settle each other.
GAP_PASSES = 12
# Turns tried for each chart's box, evenly over a quarter turn (the principal axes are the first).
TURN_STEPS = 18
# ... and the turns that lay each chart's SIDE_TURNS longest border sides along an axis, of those at least
# SIDE_SHARE of the chart's extent (a part's straight edges; a scan's short sides say nothing).
SIDE_TURNS = 3
SIDE_SHARE = 0.25


@dataclass
class ChartLayout:
    """``corner_uv (c, 2) float64`` in the unit square; ``chart_of_face (f,) int64``; ``charts``;
    ``utilization``: the share of the square the charts cover; ``rounds``: layouts checked (1 + splits);
    ``overlapping``: faces the final check still found lying over another (0 unless every round failed)."""

    corner_uv: np.ndarray
    chart_of_face: np.ndarray
    charts: int
    utilization: float
    rounds: int
    overlapping: int = 0


def _lengths(vectors) -> np.ndarray:
    """The length of every row of ``vectors (n, 3)`` (faster than ``norm(axis=1)`` on tall arrays)."""
    return np.sqrt(np.einsum("ij,ij->i", vectors, vectors))


def _cross(a, b) -> np.ndarray:
    """Row by row cross products of ``a, b (n, 3)``: ``returns (n, 3)`` (np.cross's axis handling costs
    more than the products on the short arrays of charts)."""
    return np.stack([a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1], a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2],
                     a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]], axis=1)


def _group_sums(group, vectors, n_group) -> np.ndarray:
    """The sum of the rows of ``vectors (k, 3)`` in each of ``n_group`` groups (``group (k,) int``):
    ``returns (n_group, 3)``."""
    return np.stack([np.bincount(group, weights=vectors[:, k], minlength=n_group) for k in range(3)], axis=1)


def start_directions() -> np.ndarray:
    """The 26 unit directions from a cube's centre to its faces, edges and corners: ``(26, 3) float64``."""
    steps = np.array([(x, y, z) for x in (-1, 0, 1) for y in (-1, 0, 1) for z in (-1, 0, 1)
                      if (x, y, z) != (0, 0, 0)], dtype=np.float64)
    return steps / np.linalg.norm(steps, axis=1, keepdims=True)


def cluster_directions(area_vectors: np.ndarray, rounds: int = KMEANS_ROUNDS) -> np.ndarray:
    """Each face's direction: ``area_vectors (f, 3)`` (Newell vectors, twice the area along the normal);
    ``returns (f,) int64`` indices into the directions found (faces of zero area get the first)."""
    # The nearest direction has the largest dot product with the area vector itself: its length (the
    # face's area) scales every dot product alike, so no face is normalised; one scale for the whole
    # mesh keeps single precision clear of overflow.
    largest = float(np.abs(area_vectors).max(initial=0.0))
    vectors32 = (area_vectors * (1.0 / largest if largest > 0 else 1.0)).astype(np.float32)
    directions = start_directions()
    step = max(1, area_vectors.shape[0] // _SAMPLE_FACES)
    sample, weights = vectors32[::step], area_vectors[::step]
    for _ in range(rounds):
        nearest = np.argmax(sample @ directions.T.astype(np.float32), axis=1)
        sums = _group_sums(nearest, weights, directions.shape[0])
        size = _lengths(sums)
        kept = size > 0
        directions = sums[kept] / size[kept, None]
    return np.argmax(vectors32 @ directions.T.astype(np.float32), axis=1).astype(np.int64)


def edge_faces(mesh_edges: meshdata.Edges, face_of_corner: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The two faces of every edge: ``returns (first, second)``, each ``(e,) int64``: the faces of the
    edge's first and last corner (:meth:`meshdata.Edges.side_corners`), so both are the same face for an
    edge with one face side and two of its faces for a non-manifold edge (a loose edge gets face -1)."""
    first, last = mesh_edges.side_corners()
    return (np.where(first >= 0, face_of_corner[first], -1), np.where(last >= 0, face_of_corner[last], -1))


def _normals(area_sum) -> np.ndarray:
    """Each chart's unit normal from its summed area vector ``(k, 3)`` (+z where the sum is zero)."""
    length = _lengths(area_sum)[:, None]
    normal = np.divide(area_sum, length, out=np.zeros_like(area_sum), where=length > 0)
    normal[length[:, 0] <= 0] = (0.0, 0.0, 1.0)
    return normal


def _basis(area_sum):
    """An orthonormal frame per chart from its summed area vector: ``returns (normal, u axis, v axis)``."""
    normal = _normals(area_sum)
    helper = np.eye(3)[np.argmin(np.abs(normal), axis=1)]
    axis_u = _cross(helper, normal)
    axis_u /= _lengths(axis_u)[:, None]
    return normal, axis_u, _cross(normal, axis_u)


def _principal(axis_u, axis_v, normal, anchor, weight, chart, n_chart):
    """Turn each chart's axes to the principal axes of its faces (``anchor (f, 3)`` a point of each face,
    weighted by area), so that long charts lie along u and pack tightly."""
    u = np.einsum("ij,ij->i", anchor, axis_u[chart])
    v = np.einsum("ij,ij->i", anchor, axis_v[chart])

    def total(values):
        return np.bincount(chart, weights=weight * values, minlength=n_chart)

    mass = np.maximum(total(np.ones_like(u)), 1e-300)
    u -= (total(u) / mass)[chart]  # about each chart's centre: no cancellation far from the origin
    v -= (total(v) / mass)[chart]
    cuu, cvv, cuv = total(u * u), total(v * v), total(u * v)
    angle = 0.5 * np.arctan2(2 * cuv, cuu - cvv)
    cos, sin = np.cos(angle)[:, None], np.sin(angle)[:, None]
    turned = cos * axis_u + sin * axis_v
    return turned, _cross(normal, turned)


@dataclass
class _Projection:
    """Every chart projected onto its own plane, as :func:`_project` found it: the (u, v) of each vertex in
    its ``vertex_chart`` and of each ``border`` corner (a vertex on a border between charts, in its face's
    chart ``border_chart``); each chart's box ``low, size (k, 2)``, its projected ``area (k,)`` and axes;
    ``drawn (k,) bool``: the charts of one face laid out from their own triangles (:func:`_developed`) or,
    where those unroll over themselves and the face folds, as a convex polygon (:func:`_convex_corners`),
    rather than projected."""

    vertex_chart: np.ndarray
    border: np.ndarray
    border_chart: np.ndarray
    at_vertex: tuple
    at_border: tuple
    low: np.ndarray
    size: np.ndarray
    area: np.ndarray
    axis_u: np.ndarray
    axis_v: np.ndarray
    corner_chart: np.ndarray
    drawn: np.ndarray

    def corners(self, corner_vert, cos, sin, shift_u, shift_v, scale) -> np.ndarray:
        """Each chart turned (``cos, sin (k,)``), moved by ``shift_u, shift_v (k,)`` and scaled by ``scale``:
        ``returns corner_uv (c, 2)``, u' = (cos u - sin v + shift_u) / scale, v' = (sin u + cos v + shift_v) /
        scale."""
        (u_vertex, u_border), (v_vertex, v_border) = zip(self.at_vertex, self.at_border, strict=True)
        corner_uv = np.empty((self.corner_chart.shape[0], 2))
        vertex_chart, border_chart = self.vertex_chart, self.border_chart
        for k, (shift, a, b) in enumerate(((shift_u, cos, -sin), (shift_v, sin, cos))):
            at_vertex = (a[vertex_chart] * u_vertex + b[vertex_chart] * v_vertex + shift[vertex_chart]) / scale
            corner_uv[:, k] = at_vertex[corner_vert]
            at_border = a[border_chart] * u_border + b[border_chart] * v_border + shift[border_chart]
            corner_uv[self.border, k] = at_border / scale
        return corner_uv

    def local(self, corner_vert) -> np.ndarray:
        """Each corner's (u, v) in its chart, from the corner of the chart's box: ``returns (c, 2)``."""
        n_chart = self.size.shape[0]
        return self.corners(corner_vert, np.ones(n_chart), np.zeros(n_chart), -self.low[:, 0], -self.low[:, 1], 1.0)

    def side_by_side(self, corner_vert) -> np.ndarray:
        """The charts unturned, on shelves, apart from each other (the overlap check's layout: a face lies
        over another of its chart here exactly when it does once packed, which only turns and moves each
        chart by quarter turns and keeps charts apart): ``returns corner_uv (c, 2)`` in the charts' units."""
        n_chart = self.size.shape[0]
        x, y = _apart(self.size)
        one, zero = np.ones(n_chart), np.zeros(n_chart)
        return self.corners(corner_vert, one, zero, x - self.low[:, 0], y - self.low[:, 1], 1.0)


def _apart(size) -> tuple[np.ndarray, np.ndarray]:
    """Boxes ``size (k, 2)`` on shelves about as wide as tall, a hundredth of the largest side apart (so
    nothing in one box can touch another's): ``returns (x (k,), y (k,))``, each box's lower left corner."""
    gap = 0.01 * float(size.max(initial=0.0)) or 1.0
    return nesting.shelves(size, gap, math.sqrt(float(np.sum((size[:, 0] + gap) * (size[:, 1] + gap)))))


def _even_scale(chart, area_vectors, normal, n_chart) -> np.ndarray:
    """Each chart's scale ``(k,)`` that makes Sander's L2 stretch of the whole atlas least. Projected
    along its normal, a face tilted by t keeps lengths along the tilt's axis and shrinks by cos t across
    it: the map from texture to surface stretches by 1 and 1 / cos t, and a chart scaled by s by 1 / s
    and 1 / (s cos t). Over the mesh, L2^2 = (sum_k a_k / s_k^2) (sum_k b_k s_k^2) / A^2, with a_k the
    chart's sum of A (1 + 1 / cos^2 t) / 2 and b_k its sum of A cos t over its faces (A their areas);
    by Cauchy-Schwarz that is least, (sum_k sqrt(a_k b_k))^2 / A^2, at s_k^2 proportional to
    sqrt(a_k / b_k). A flat chart keeps scale 1; a chart whose faces all tilt by 30 degrees grows by 8 %,
    which also evens out the texels per unit of surface from chart to chart. Scale-free: angles only."""
    length = _lengths(area_vectors)
    facing = np.einsum("ij,ij->i", area_vectors, normal[chart])
    cos = np.clip(np.divide(facing, length, out=np.ones_like(length), where=length > 0),
                  math.cos(math.radians(MAX_TILT_DEGREES)), 1.0)
    a = np.bincount(chart, weights=length * 0.5 * (1.0 + 1.0 / cos ** 2), minlength=n_chart)
    b = np.bincount(chart, weights=length * cos, minlength=n_chart)
    ratio = np.divide(a, b, out=np.ones(n_chart), where=b > 0)
    return np.sqrt(np.sqrt(np.maximum(ratio, 1.0)))


def _project(points, corner_vert, xyz, face_start, face_of_corner, area_vectors, triangles, chart,
             boundary=None, unrolled=None, following=None) -> _Projection:
    """Project and turn the charts (see :class:`_Projection`). A chart of one face of four corners or more is
    unrolled along its triangles (:func:`_developed`; ``unrolled``: the :class:`_Unrolled` faces of this
    layout so far). One that would lie over itself unrolled is seen along the sum of its triangles' unit
    normals (``triangles``: their vectors, faces, corners and which are no slivers), which keeps every
    triangle of a folded polygon facing the plane, or, folded past that (:func:`_folded`) or lying over
    itself there too, laid out as a convex polygon. Each chart is turned to its principal axes, then, given
    the corners on the charts' borders (``boundary (k,)``, where the hull lies; ``following (c,)``: each
    corner's next in its face, so its border's long straight sides are tried too), to its smallest box
    (:func:`_smallest_box`), and scaled by :func:`_even_scale`.

    Most vertices lie in one chart: they are projected once, as vertices (``points (n, 3) float64``),
    and only the corners of vertices on a border between charts are projected corner by corner."""
    n_chart = int(chart.max()) + 1
    area_sum = _group_sums(chart, area_vectors, n_chart)
    areas = _lengths(area_sum) / 2  # each chart's area as projected (along its mean normal)
    alone = np.flatnonzero(np.bincount(chart, minlength=n_chart)[chart] == 1)
    drawn = np.zeros(n_chart, dtype=bool)
    shapes = []  # (faces, their corners, the corners' (u, v), the faces' areas) of the charts drawn
    if alone.size:
        area_sum[chart[alone]] = _balanced(*triangles[:2], triangles[3], alone)
        # Faces of four corners or more are unrolled along their triangles (a triangle's projection is
        # already exact); what unrolls over itself is projected, or drawn convex where it folds.
        sizes = meshdata.face_sizes(face_start, xyz[0].shape[0])
        many = alone[sizes[alone] > 3]
        if many.size:
            kept, *shape = (unrolled or _Unrolled(face_start.shape[0], xyz[0].shape[0])).of(many, face_start, xyz,
                                                                                              triangles)
            shapes.append((many[kept], *shape))
            drawn[chart[many[kept]]] = True
        rest = alone[~drawn[chart[alone]]]
        folded = rest[_folded(area_sum[chart[rest]], rest, face_start, xyz, triangles)] if rest.size else rest
        # One that unrolls over itself may also project over itself (a spiral ramp): then drawn convex.
        winding = np.setdiff1d(rest[sizes[rest] > 4], folded)
        if winding.size:
            folded = np.union1d(folded, winding[_projected_over_itself(winding, area_sum[chart[winding]], xyz,
                                                                        triangles)])
        if folded.size:
            shapes.append((folded, *_convex_corners(folded, face_start, xyz, triangles)))
            drawn[chart[folded]] = True
    normal, axis_u, axis_v = _basis(area_sum)
    anchor = np.stack([component[face_start] for component in xyz], axis=1)
    axis_u, axis_v = _principal(axis_u, axis_v, normal, anchor, _lengths(area_vectors), chart,
                                n_chart)
    corner_chart = chart[face_of_corner]
    if boundary is not None and boundary.size:
        axis_u, axis_v = _smallest_box(axis_u, axis_v, xyz, boundary, corner_chart[boundary], n_chart, following)
    scale = _even_scale(chart, area_vectors, normal, n_chart)
    axis_u, axis_v = axis_u * scale[:, None], axis_v * scale[:, None]
    areas = areas * scale ** 2
    vertex_chart = np.zeros(points.shape[0], dtype=np.int64)
    vertex_chart[corner_vert] = corner_chart  # one of each vertex's charts (any will do)
    border = np.flatnonzero(vertex_chart[corner_vert] != corner_chart)
    border_chart = corner_chart[border]
    used = np.zeros(points.shape[0], dtype=bool)
    used[corner_vert] = True
    low = np.full((n_chart, 2), np.inf)
    high = np.full((n_chart, 2), -np.inf)
    at_vertices, at_borders = [], []
    for k, axis in enumerate((axis_u, axis_v)):
        at_vertex = np.einsum("ij,ij->i", points, axis[vertex_chart])
        at_border = sum(component[border] * axis[border_chart, j] for j, component in enumerate(xyz))
        np.minimum.at(low[:, k], vertex_chart[used], at_vertex[used])
        np.maximum.at(high[:, k], vertex_chart[used], at_vertex[used])
        np.minimum.at(low[:, k], border_chart, at_border)
        np.maximum.at(high[:, k], border_chart, at_border)
        at_vertices.append(at_vertex)
        at_borders.append(at_border)
    in_border = np.full(corner_vert.shape[0], -1, dtype=np.int64)
    in_border[border] = np.arange(border.shape[0])
    for faces, corners, local, surface in shapes:  # drawn, not projected: each corner's (u, v) where it is kept
        if not faces.size:
            continue
        owner = chart[faces]
        at_corner = in_border[corners]
        own = at_corner < 0  # the corner's vertex has this chart as its own
        for k in range(2):
            at_vertices[k][corner_vert[corners[own]]] = local[own, k]
            at_borders[k][at_corner[~own]] = local[~own, k]
        low[owner], high[owner] = 0.0, np.maximum.reduceat(local, np.searchsorted(corners, face_start[faces]))
        areas[owner] = surface
    return _Projection(vertex_chart, border, border_chart, tuple(at_vertices), tuple(at_borders), low, high - low,
                       areas, axis_u, axis_v, corner_chart, drawn)


def _showing(vectors, face_of_triangle, n_face) -> np.ndarray:
    """Which triangles (``vectors (t, 3)``, ``face_of_triangle (t,)``) hold more than
    :data:`distortion.DEGENERATE_SHARE` of their face's surface: ``returns (t,) bool``. The others are
    slivers, which show no texture (the measure leaves them out) and whose normals are no guide."""
    length = _lengths(vectors)
    return length > distortion.DEGENERATE_SHARE * np.bincount(face_of_triangle, length, n_face)[face_of_triangle]


def _tilted_from(direction, vectors, face_of_triangle, showing, faces, degrees) -> np.ndarray:
    """Which of ``faces (k,)`` have a triangle (``vectors (t, 3)`` and ``face_of_triangle (t,)`` of all
    faces; slivers aside, ``showing (t,)`` from :func:`_showing`) tilted more than ``degrees`` from the
    face's ``direction (k, 3)``: ``returns (k,) bool``."""
    chosen = np.flatnonzero(np.isin(face_of_triangle, faces) & showing)
    where = np.searchsorted(faces, face_of_triangle[chosen])
    length = _lengths(vectors[chosen])
    facing = np.einsum("ij,ij->i", vectors[chosen], direction[where])
    bound = length * _lengths(direction)[where] * math.cos(math.radians(degrees))
    tilted = np.zeros(faces.shape[0], dtype=bool)
    tilted[where[(length > 0) & (facing <= bound)]] = True  # no direction at all (a flat bow tie): tilted
    return tilted


def _folded(direction, faces, face_start, xyz, triangles) -> np.ndarray:
    """Which of the ``faces (k,)``, each a chart of its own seen along its ``direction (k, 3)``, are laid
    out as convex polygons (:func:`_convex_corners`): those folded over themselves (a triangle tilted
    past :data:`FOLDED_DEGREES`), and those tilted past :data:`MAX_TILT_DEGREES` somewhere that the
    convex polygon stretches less (Sander's L2 over the face: a projection stretches a triangle tilted
    by t by 1 / cos t across the tilt) than the projection would. ``returns (k,) bool``."""
    vectors, face_of_triangle, corner_triangles, showing = triangles
    tilted = _tilted_from(direction, vectors, face_of_triangle, showing, faces, MAX_TILT_DEGREES)
    folded = _tilted_from(direction, vectors, face_of_triangle, showing, faces, FOLDED_DEGREES)
    weigh = tilted & ~folded
    if weigh.any():
        chosen = faces[weigh]
        rows = np.flatnonzero(np.isin(face_of_triangle, chosen) & showing)
        where = np.searchsorted(chosen, face_of_triangle[rows])
        area = _lengths(vectors[rows])
        cos = np.einsum("ij,ij->i", vectors[rows], direction[weigh][where]) / np.maximum(
            area * _lengths(direction[weigh])[where], 1e-300)
        projected = np.bincount(where, area * (1 + 1 / np.maximum(cos, 1e-3) ** 2) / 2, chosen.shape[0])
        corners, local, _ = _convex_corners(chosen, face_start, xyz, triangles)
        tri = corner_triangles[rows]
        points = np.stack([np.stack([c[tri[:, k]] for c in xyz], axis=1) for k in range(3)], axis=1)
        big, small, _, _ = distortion.triangle_jacobians(points, local[np.searchsorted(corners, tri)])
        stretch = np.where(np.isfinite(big) & np.isfinite(small), (big ** 2 + small ** 2) / 2, np.inf)
        convex = np.bincount(where, area * stretch, chosen.shape[0])
        folded[np.flatnonzero(weigh)[convex < projected]] = True
    return folded


def _convex_corners(faces, face_start, xyz, triangles):
    """A convex polygon for each of ``faces (k,)`` (folded over themselves: no plane shows all their
    triangles): the corners on a circle, as far apart round it as they are along the face's border, its
    area the face's surface area (``triangles``: the triangle vectors and their faces). Every triangle
    of a face lists its corners in the face's order, so each keeps its winding on a convex polygon.
    ``returns (corners (m,) of the faces in order, their (u, v) (m, 2) from the polygon's box's corner,
    each face's area (k,))``."""
    all_sizes = meshdata.face_sizes(face_start, xyz[0].shape[0])
    sizes = all_sizes[faces].astype(np.int64)
    corners = meshdata.face_corners(face_start, all_sizes, faces)
    first = np.cumsum(sizes) - sizes
    face_of = np.repeat(np.arange(faces.shape[0]), sizes)
    following = corners + 1
    following[first + sizes - 1] = corners[first]
    edge = np.sqrt(sum((c[following] - c[corners]) ** 2 for c in xyz))
    perimeter = np.add.reduceat(edge, first)
    along = np.cumsum(edge) - np.repeat(np.cumsum(edge)[first] - edge[first], sizes)  # from each face's start
    share = np.divide(along - edge, np.repeat(perimeter, sizes), out=np.repeat(1.0 / sizes, sizes) *
                      (np.arange(corners.shape[0]) - np.repeat(first, sizes)), where=np.repeat(perimeter, sizes) > 0)
    angle = 2 * math.pi * share
    vectors, face_of_triangle = triangles[:2]
    chosen = np.isin(face_of_triangle, faces)
    surface = 0.5 * np.bincount(np.searchsorted(faces, face_of_triangle[chosen]), weights=_lengths(vectors[chosen]),
                                minlength=faces.shape[0])
    step = np.diff(np.append(angle, 0.0))
    step[first + sizes - 1] = 2 * math.pi - angle[first + sizes - 1]
    spread = np.add.reduceat(np.sin(step), first)  # twice the area of the unit circle's polygon
    radius = np.sqrt(np.divide(2 * surface, spread, out=np.zeros_like(surface), where=spread > 1e-12))
    local = np.stack([np.cos(angle), np.sin(angle)], axis=1) * radius[face_of, None]
    local -= np.minimum.reduceat(local, first)[face_of]
    return corners, local, surface


class _Unrolled:
    """The faces unrolled so far in a layout (:func:`_developed`): a face's unrolling depends on the face
    alone, so each is unrolled once however often the charts are projected again."""

    def __init__(self, n_face, n_corner):
        self.known = np.zeros(n_face, dtype=bool)
        self.kept = np.zeros(n_face, dtype=bool)
        self.surface = np.zeros(n_face)
        self.local = np.zeros((n_corner, 2))

    def of(self, faces, face_start, xyz, triangles):
        """:func:`_developed` of ``faces (k,)``, sorted: ``returns`` the same four arrays."""
        new = faces[~self.known[faces]]
        if new.size:
            kept, corners, local, surface = _developed(new, face_start, xyz, triangles)
            self.known[new] = True
            self.kept[new[kept]] = True
            self.local[corners] = local
            self.surface[new[kept]] = surface
        kept = self.kept[faces]
        corners = meshdata.face_corners(face_start, meshdata.face_sizes(face_start, xyz[0].shape[0]), faces[kept])
        return kept, corners, self.local[corners], self.surface[faces[kept]]


def _developed(faces, face_start, xyz, triangles):
    """Each of ``faces (k,)`` (charts of one face) unrolled flat along its own triangles (``triangles``:
    their vectors, faces, corners and which are no slivers): the face's first triangle laid down as it is,
    then each triangle across the edge it shares with one already down, on the far side of it, so every
    triangle keeps its lengths, its angles and its winding, and the face shows no stretch however it
    bends or folds. A polygon's triangles meet along its diagonals as a tree, so each corner is placed
    once. A face that unrolls over itself (a bent strip winding round past a turn) is not kept, nor is a
    face of no area. ``returns (kept (k,) bool, corners (m,) of the kept faces in order, their (u, v)
    (m, 2) from the face's box's corner, turned to its smallest box, each kept face's area)``."""
    vectors, face_of_triangle, corner_triangles, _ = triangles
    n_corner, n_face = xyz[0].shape[0], face_start.shape[0]
    chosen = np.zeros(n_face, dtype=bool)
    chosen[faces] = True
    rows = np.flatnonzero(chosen[face_of_triangle])
    tri = corner_triangles[rows]
    owner = np.searchsorted(faces, face_of_triangle[rows])
    n_tri = rows.shape[0]
    # Neighbours across the diagonals: the two triangles of a face that hold the same two corners
    # (edge s of triangle t is entry 3 t + s, from its corner s to its next).
    ends = np.stack([tri, np.roll(tri, -1, axis=1)], axis=2).reshape(-1, 2)
    key = np.minimum(ends[:, 0], ends[:, 1]) * n_corner + np.maximum(ends[:, 0], ends[:, 1])
    order = np.argsort(key, kind="stable")
    same = np.flatnonzero(key[order][1:] == key[order][:-1])
    neighbour = np.full(3 * n_tri, -1, dtype=np.int64)
    neighbour[order[same]] = order[same + 1] // 3
    neighbour[order[same + 1]] = order[same] // 3
    neighbour = neighbour.reshape(n_tri, 3)
    uv = np.full((n_corner, 2), np.nan)
    placed = np.zeros(n_corner, dtype=bool)

    def distance(a, b):
        return np.sqrt(sum((c[b] - c[a]) ** 2 for c in xyz))

    def put(a, b, x):
        """Corner ``x`` of triangles ``(a, b, x)`` (in their winding, so x lies to the left of a to b),
        from the placed ``a`` and ``b``, as far from each as on the surface."""
        from_a, from_b = distance(a, x), distance(b, x)
        along = uv[b] - uv[a]
        base = np.sqrt(np.einsum("ij,ij->i", along, along))
        unit = np.divide(along, base[:, None], out=np.tile([1.0, 0.0], (a.shape[0], 1)), where=base[:, None] > 0)
        forward = (from_a ** 2 - from_b ** 2 + base ** 2) / (2 * np.where(base > 0, base, 1.0))
        up = np.sqrt(np.maximum(from_a ** 2 - forward ** 2, 0.0))
        uv[x] = uv[a] + forward[:, None] * unit + up[:, None] * np.stack([-unit[:, 1], unit[:, 0]], axis=1)
        placed[x] = True

    first = np.flatnonzero(np.r_[True, owner[1:] != owner[:-1]]) if n_tri else np.zeros(0, dtype=np.int64)
    a, b = tri[first, 0], tri[first, 1]
    uv[a] = 0.0
    uv[b, 0], uv[b, 1] = distance(a, b), 0.0
    placed[a] = placed[b] = True
    put(a, b, tri[first, 2])
    seen = np.zeros(n_tri, dtype=bool)
    seen[first] = True
    frontier = first
    while frontier.size:  # one step further from each face's first triangle per round
        reached = np.sort(neighbour[frontier].reshape(-1))  # a sort, not np.unique (which hashes, slower here)
        reached = reached[(reached >= 0) & np.r_[True, reached[1:] != reached[:-1]]]
        reached = reached[~seen[reached]]
        seen[reached] = True
        rows_new = tri[reached]
        missing = ~placed[rows_new]
        rows_new, missing = rows_new[missing.sum(axis=1) == 1], missing[missing.sum(axis=1) == 1]
        slot = missing.argmax(axis=1)
        here = np.arange(slot.shape[0])
        x, once = np.unique(rows_new[here, slot], return_index=True)  # a tree reaches each corner once
        put(rows_new[here, (slot + 1) % 3][once], rows_new[here, (slot + 2) % 3][once], x)
        frontier = reached
    sizes = meshdata.face_sizes(face_start, n_corner)
    corners = meshdata.face_corners(face_start, sizes, faces)
    sizes = sizes[faces].astype(np.int64)
    start = np.cumsum(sizes) - sizes
    surface = 0.5 * np.bincount(owner, weights=_lengths(vectors[rows]), minlength=faces.shape[0])
    kept = np.logical_and.reduceat(placed[corners], start) & (surface > 0)
    local = np.where(placed[corners, None], uv[corners], 0.0)
    local = _smallest_turn(_as_seen(local, corners, start, sizes, xyz, owner, vectors[rows]), start, sizes)
    # Faces of five corners or more may unroll over themselves (a quad's two triangles lie on either side
    # of their diagonal).
    over = kept & (sizes > 4)
    if over.any():
        at = np.zeros(n_corner, dtype=np.int64)
        at[corners] = np.arange(corners.shape[0])
        rows = np.flatnonzero(over[owner])
        kept[over] = ~_over_itself(local[at[tri[rows]]], np.searchsorted(np.flatnonzero(over), owner[rows]),
                                   int(np.count_nonzero(over)))
    take = np.repeat(kept, sizes)
    return kept, corners[take], local[take], surface[kept]


def _as_seen(local, corners, start, sizes, xyz, owner, vectors) -> np.ndarray:
    """Unrolled polygons ``local (m, 2)`` (of ``corners (m,)``; polygon k the ``sizes[k]`` rows from
    ``start[k]``) turned about their centres to lie as near as they can to their projection along their
    normals (the sum of their triangles' ``vectors``, ``owner (t,)`` the polygon of each), in the frame
    :func:`_basis` gives a chart of that normal: a least-squares turn, in closed form. A flat face then lies
    exactly as projected, whatever triangles it was unrolled along. ``returns (m, 2)``."""
    n_polygon = sizes.shape[0]
    _, axis_u, axis_v = _basis(_group_sums(owner, vectors, n_polygon))
    of = np.repeat(np.arange(n_polygon), sizes)
    seen = np.stack([sum(c[corners] * axis[of, k] for k, c in enumerate(xyz)) for axis in (axis_u, axis_v)], axis=1)

    def centred(points):
        return points - (np.add.reduceat(points, start) / sizes[:, None])[of]

    d, p = centred(local), centred(seen)
    angle = np.arctan2(np.add.reduceat(d[:, 0] * p[:, 1] - d[:, 1] * p[:, 0], start),
                       np.add.reduceat(d[:, 0] * p[:, 0] + d[:, 1] * p[:, 1], start))
    cos, sin = np.cos(angle)[of], np.sin(angle)[of]
    return np.stack([cos * d[:, 0] - sin * d[:, 1], sin * d[:, 0] + cos * d[:, 1]], axis=1)


def _smallest_turn(local, start, sizes) -> np.ndarray:
    """Polygons ``local (m, 2)`` (polygon k the ``sizes[k]`` rows from ``start[k]``) each turned to its
    smallest box (:func:`_least_box_turn`) and moved to that box's corner: ``returns (m, 2)``. Turns,
    never mirrors: every triangle keeps its winding."""
    if not local.shape[0]:
        return local
    owner = np.repeat(np.arange(sizes.shape[0]), sizes)
    ahead = np.arange(local.shape[0]) + 1
    ahead[start + sizes - 1] = start
    best_angle = _least_box_turn(local[:, 0], local[:, 1], start, tuple((local[ahead] - local).T))
    cos, sin = np.cos(best_angle)[owner], np.sin(best_angle)[owner]
    turned = np.stack([cos * local[:, 0] - sin * local[:, 1], sin * local[:, 0] + cos * local[:, 1]], axis=1)
    return turned - np.minimum.reduceat(turned, start)[owner]


def _projected_over_itself(faces, direction, xyz, triangles) -> np.ndarray:
    """Which of ``faces (k,)``, sorted, each projected onto the plane across its ``direction (k, 3)``, has
    two triangles (``triangles``: their vectors, faces and corners) lying over each other (see
    :func:`_over_itself`): ``returns (k,) bool``."""
    _, face_of_triangle, corner_triangles, _ = triangles
    chosen = np.zeros(int(face_of_triangle.max(initial=-1)) + 1, dtype=bool)
    chosen[faces] = True
    rows = np.flatnonzero(chosen[face_of_triangle])
    owner = np.searchsorted(faces, face_of_triangle[rows])
    _, axis_u, axis_v = _basis(direction)
    tri = corner_triangles[rows]
    uv = np.stack([sum(c[tri] * axis[owner, k, None] for k, c in enumerate(xyz)) for axis in (axis_u, axis_v)], axis=2)
    return _over_itself(uv, owner, faces.shape[0])


def _over_itself(triangle_uv, owner, n_polygon) -> np.ndarray:
    """Which of ``n_polygon`` polygons, each drawn by its triangles ``triangle_uv (t, 3, 2)`` (``owner (t,)``
    the polygon of each), has two triangles lying over each other: the polygons set side by side on
    shelves and their triangles searched exactly (:func:`overlap.faces`), each triangle as a face of its
    own, so triangles that only touch along an edge or at a corner do not count. ``returns (n_polygon,)
    bool``."""
    corners = triangle_uv.reshape(-1, 2)
    of = np.repeat(owner, 3)
    low = np.full((n_polygon, 2), np.inf)
    high = np.full((n_polygon, 2), -np.inf)
    for k in range(2):
        np.minimum.at(low[:, k], of, corners[:, k])
        np.maximum.at(high[:, k], of, corners[:, k])
    x, y = _apart(np.where(np.isfinite(high - low), high - low, 0.0))
    shift = np.stack([x, y], axis=1) - np.where(np.isfinite(low), low, 0.0)
    lying_over = overlap.faces(triangle_uv + shift[owner][:, None, :], np.arange(owner.shape[0]), owner.shape[0])
    return np.bincount(owner, lying_over, n_polygon) > 0


def _pack(projection: _Projection, corner_vert, following, gap_share, boundary=None, pockets=True):
    """Nest the projected charts into the unit square (``boundary (b,)``: the corners on the charts'
    borders, ``following (c,)``: each corner's next in its face; ``pockets``: whether charts may go into
    each other's holes, which needs every chart's border to bound exactly its faces, so no face lying
    over another): ``returns (corner_uv (c, 2), utilization)``."""
    size, low = projection.size, projection.low
    place, item, box, low = _nest(size, low, projection.corner_chart, projection.local(corner_vert), boundary,
                                  following, gap_share, pockets)
    # Each chart turned by its quarter turns and moved to its place: u' = cos u - sin v + shift, and so on
    # (a small chart packed in a bundle moves with it: its box is the bundle's, its corner offset in it).
    cos, sin, turn_u, turn_v = nesting.quarter_turn(place.turn[item], box[:, 0], box[:, 1])
    shift_u = turn_u + place.x[item] - cos * low[:, 0] + sin * low[:, 1]
    shift_v = turn_v + place.y[item] - sin * low[:, 0] - cos * low[:, 1]
    corner_uv = projection.corners(corner_vert, cos, sin, shift_u, shift_v, place.side)
    return corner_uv, float(projection.area.sum()) / place.side ** 2


def _nest(size, low, corner_chart, corner_local, boundary, following, gap_share, pockets=True):
    """Pack the charts by their outlines (:mod:`.nesting`): ``size (k, 2)`` and ``low (k, 2)`` each chart's
    box in its own (u, v), ``corner_local (c, 2)`` each corner's (u, v) from that box's corner;
    ``boundary (b,)`` the corners whose side is on a chart's border (``following``:
    each corner's next in its face), so the border segments run from each to its next. The smallest
    charts are first packed on shelves into bundles (:func:`nesting.bundles`), which are nested as boxes;
    with ``pockets``, charts also go into the holes of others (:func:`nesting.outlines`). ``returns
    (placement of the items, item (k,) of each chart, the item's box (k, 2), each chart's low corner moved
    by its offset in its item (k, 2))``."""
    n_chart = size.shape[0]
    if boundary is None:
        boundary = np.zeros(0, dtype=np.int64)
    chart = corner_chart[boundary]
    local = []
    for corners in (boundary, following[boundary]):
        local += [corner_local[corners, 0], corner_local[corners, 1]]
    u0, v0, u1, v1 = (np.clip(values, 0.0, size[chart, k % 2]) for k, values in enumerate(local))
    area = size[:, 0] * size[:, 1]
    # The gap follows from the square's side, known only once packed: first from the boxes alone at a
    # density on the low side of what nesting reaches (enough unless the charts are thousands of specks).
    # Then from the boxes with their gaps, side^2 = sum (w + g)(h + g) / density with g = share * side,
    # solved for the side (a quadratic) at the density the packing before reached.
    share = gap_share * 1.02
    total, perimeter, count = float(np.sum(area)), float(np.sum(size[:, 0] + size[:, 1])), n_chart
    side = math.sqrt(total / 0.7) or 1.0
    density = 1.0
    for _ in range(GAP_PASSES):  # the gap depends on the side, the side on the gap: rarely more than one pass
        gap = share * side
        cell = max(gap, side / nesting.COLUMNS, float(size.max()) / (4 * nesting.COLUMNS), 1e-300)
        small, across = nesting.bundled(size, cell, gap)
        bundle_of, offset, bundle_size = nesting.bundles(size[small], gap, across)
        n_big = int(np.count_nonzero(~small))
        item = np.empty(n_chart, dtype=np.int64)
        item[~small] = np.arange(n_big)
        item[small] = n_big + bundle_of
        item_size = np.concatenate([size[~small], bundle_size])
        # A chart's border segments, renumbered to its item; a bundle is its box (its floor and its roof),
        # and so is a chart without border segments (a closed run of faces, which the check later splits).
        keep = ~small[chart]
        bordered = np.bincount(item[chart[keep]], minlength=item_size.shape[0]) > 0
        boxed = np.flatnonzero(~bordered)
        zero, wide, tall = np.zeros(boxed.size), item_size[boxed, 0], item_size[boxed, 1]
        shapes = nesting.outlines(np.concatenate([item[chart[keep]], boxed, boxed]),
                                  np.concatenate([u0[keep], zero, zero]), np.concatenate([v0[keep], zero, tall]),
                                  np.concatenate([u1[keep], wide, wide]), np.concatenate([v1[keep], zero, tall]),
                                  item_size[:, 0], item_size[:, 1], cell, gap, hollow=bordered if pockets else None)
        place = nesting.nest(shapes, item_size[:, 0] * item_size[:, 1], gap)
        if gap >= gap_share * place.side * (1 - 1e-9):
            break
        # The density this packing reached, for the next side (a little less, so that it converges).
        boxes = total + perimeter * gap + count * gap ** 2
        density = min(density, 0.98 * boxes / place.side ** 2)
        lead = density - count * share ** 2
        if lead <= 0.25 * density:  # the gaps alone would fill most of the square
            break
        root = math.sqrt((perimeter * share) ** 2 + 4 * lead * total)
        side = max(place.side, (perimeter * share + root) / (2 * lead))
    if gap < gap_share * place.side * (1 - 1e-9):
        raise MeshError(f"The mesh falls into {n_chart} charts: more than fit in the atlas with {gap_share:.2%} "
                        "of its side between them; mark fewer seams or join the mesh's loose parts")
    box = item_size[item]
    moved = low.copy()
    moved[small] -= offset
    return place, item, box, moved


def _smallest_box(axis_u, axis_v, xyz, corners, corner_chart, n_chart, following=None):
    """Turn each chart's axes to its smallest box round the chart's ``corners (k,)`` (its border, so its
    hull; ``following (c,)``: each corner's next in its face, so the border's sides run from each corner
    to its next), as :func:`_least_box_turn` finds it: ``returns (u axis, v axis)``. Turns, never a
    mirror, so every face keeps its orientation."""
    order = np.argsort(corner_chart, kind="stable")
    corners, group = corners[order], corner_chart[order]
    start = np.flatnonzero(np.r_[True, group[1:] != group[:-1]])
    charts_here = group[start]
    u = sum(c[corners] * axis_u[group, k] for k, c in enumerate(xyz))
    v = sum(c[corners] * axis_v[group, k] for k, c in enumerate(xyz))
    sides = None
    if following is not None:
        ahead = following[corners]
        sides = (sum(c[ahead] * axis_u[group, k] for k, c in enumerate(xyz)) - u,
                 sum(c[ahead] * axis_v[group, k] for k, c in enumerate(xyz)) - v)
    angle = np.zeros(n_chart)
    angle[charts_here] = _least_box_turn(u, v, start, sides)
    cos, sin = np.cos(angle)[:, None], np.sin(angle)[:, None]
    return cos * axis_u - sin * axis_v, sin * axis_u + cos * axis_v


def _least_box_turn(u, v, start, sides=None) -> np.ndarray:
    """The turn in [0, 90) degrees that gives each group of points (``u, v (m,)``, group k from
    ``start[k]``) the box of least area, of :data:`TURN_STEPS` even steps and, given ``sides`` (``du, dv
    (m,)``, the side from each point along the group's outline), the turns that lay each group's
    :data:`SIDE_TURNS` longest sides (of at least :data:`SIDE_SHARE` of its extent) along an axis (a box
    of least area has a side along the hull's, so a part's long straight edges are where it usually is);
    a quarter turn more where that box stands taller than wide (lying down stacks best). Ties keep the
    earlier turn, the even steps first (no turn: the principal axes). ``returns (g,)`` radians."""
    n_group = start.shape[0]
    sizes = np.diff(np.r_[start, u.shape[0]])
    owner = np.repeat(np.arange(n_group), sizes)
    best_area = np.full(n_group, np.inf)
    best_angle = np.zeros(n_group)

    def weigh(angle, cos, sin, u, v, start, groups):
        """Keep the turn ``angle`` (with ``cos``, ``sin`` per point, or one for all) of the ``groups`` whose
        points ``u, v`` (from ``start``) it boxes in less area than any turn before."""
        turned_u, turned_v = cos * u - sin * v, sin * u + cos * v
        width = np.maximum.reduceat(turned_u, start) - np.minimum.reduceat(turned_u, start)
        height = np.maximum.reduceat(turned_v, start) - np.minimum.reduceat(turned_v, start)
        area = width * height
        better = area < best_area[groups] * (1 - 1e-9)
        best_area[groups[better]] = area[better]
        best_angle[groups[better]] = (angle[better] if np.ndim(angle) else angle) + np.where(
            height[better] > width[better], 0.5 * np.pi, 0.0)

    every = np.arange(n_group)
    for angle in np.arange(TURN_STEPS) * (0.5 * np.pi / TURN_STEPS):
        weigh(angle, math.cos(angle), math.sin(angle), u, v, start, every)
    if sides is None:
        return best_angle
    length = np.hypot(*sides)
    extent = np.maximum(np.maximum.reduceat(u, start) - np.minimum.reduceat(u, start),
                        np.maximum.reduceat(v, start) - np.minimum.reduceat(v, start))
    long_side = np.flatnonzero((length >= SIDE_SHARE * extent[owner]) & (length > 0))
    if not long_side.size:
        return best_angle
    # Only the groups with a long side are turned again, each by its longest sides in turn. Sides as long
    # as each other to a millionth of the extent rank in their order round the outline, so rounding never
    # picks a regular polygon's turn.
    groups = np.unique(owner[long_side])
    in_groups = np.zeros(n_group, dtype=bool)
    in_groups[groups] = True
    points = in_groups[owner]
    group_sizes = sizes[groups]
    group_start = np.cumsum(group_sizes) - group_sizes
    point_group = np.repeat(np.arange(groups.shape[0]), group_sizes)
    side_group = np.searchsorted(groups, owner[long_side])
    ranked = np.lexsort((-np.round(length[long_side] / extent[owner[long_side]], 6), side_group))
    first = np.searchsorted(side_group[ranked], np.arange(groups.shape[0]))
    rank = np.arange(ranked.shape[0]) - first[side_group[ranked]]
    for k in range(SIDE_TURNS):
        pick = long_side[ranked[rank == k]]
        along = np.zeros(groups.shape[0])
        along[np.searchsorted(groups, owner[pick])] = -np.arctan2(sides[1][pick], sides[0][pick]) % (0.5 * np.pi)
        weigh(along, np.cos(along)[point_group], np.sin(along)[point_group], u[points], v[points], group_start,
              groups)
    return best_angle


def layout(mesh: meshdata.MeshArrays, seams=None, resolution: int = 1024, padding: int = 2,
           progress=None) -> ChartLayout:
    """Projection charts for a polygon mesh (see :mod:`..meshdata`; validated); ``seams (k, 2)`` vertex
    pairs no chart may cross; ``padding`` texels between charts at ``resolution`` texels a side;
    ``progress(fraction)`` may return False to cancel (:class:`InterruptedError`). ``returns``
    :class:`ChartLayout`."""
    corner_vert = np.asarray(mesh.corner_vert, dtype=np.int64)
    face_start = np.asarray(mesh.face_start, dtype=np.int64)
    n_face, n_corner = face_start.shape[0], corner_vert.shape[0]
    if n_face == 0:
        raise MeshError("The mesh has no faces to lay out in charts")

    def report(fraction):
        if progress is not None and progress(fraction) is False:
            raise InterruptedError("The unwrap was cancelled")

    sizes = meshdata.face_sizes(face_start, n_corner).astype(np.int64)
    face_of_corner = np.repeat(np.arange(n_face), sizes)
    xyz = mesh.corner_xyz()
    area_vectors = mesh.area_vectors()
    if not (np.abs(area_vectors) > 0).any():
        raise MeshError("Every face of the mesh has zero area; there is nothing to lay out in charts")
    direction = cluster_directions(area_vectors)
    report(0.2)
    mesh_edges = mesh.mesh_edges()
    first, second = edge_faces(mesh_edges, face_of_corner)
    crossable = mesh_edges.faces == 2
    if seams is not None and len(seams):
        cut = mesh_edges.lookup(seams)
        crossable[cut[cut >= 0]] = False
    triangles = mesh.triangles()
    triangle_vectors, face_of_triangle = _triangle_vectors(xyz, triangles, sizes, area_vectors)
    showing = _showing(triangle_vectors, face_of_triangle, n_face)  # found once: every tilt test leaves slivers out
    points = np.asarray(mesh.positions, dtype=np.float64)
    project = functools.partial(_project, points, corner_vert, xyz, face_start, face_of_corner, area_vectors,
                                (triangle_vectors, face_of_triangle, triangles, showing),
                                unrolled=_Unrolled(n_face, n_corner), following=mesh_edges.next_corner)

    def split(kept, changed):
        """Charts again from the edges ``kept`` (within the charts), each face among the ``changed`` ones
        whose triangles turned away from its new chart's normal (a chart's normal moves as it splits) a
        chart of its own; the charts of the others stay as they were, and as they were checked:
        ``returns (chart, internal edges)``."""
        chart = meshdata.pair_components(first[kept], second[kept], n_face)
        return connected(chart, _detach_tilted(chart, area_vectors, triangle_vectors, face_of_triangle, showing,
                                               among=changed), kept)

    def connected(pieces, chart, joined):
        """The charts as connected pieces, joined across the edges ``joined`` within each, given the
        connected ``pieces`` of ``joined`` and ``chart``, those with faces detached (a chart a face left
        may fall apart): ``returns (chart, internal edges)``. A chart in pieces would be split only when
        next checked, and each piece then seen along its own normal, unchecked."""
        internal = joined & (chart[first] == chart[second])
        if chart is pieces:  # nothing was detached
            return chart, internal
        return meshdata.pair_components(first[internal], second[internal], n_face), internal

    def projected(chart, internal):
        """The charts projected, their border corners and their side-by-side layout for the check."""
        boundary = np.flatnonzero(~internal[mesh_edges.corner_edge])
        projection = project(chart, boundary)
        return projection, boundary, projection.side_by_side(corner_vert)

    _, pieces, joined = _connect(direction, first, second, crossable, area_vectors, merge=True)
    chart, internal = connected(pieces, _detach_tilted(pieces, area_vectors, triangle_vectors, face_of_triangle,
                                                       showing),
                                joined)
    projection, boundary, apart = projected(chart, internal)
    report(0.5)
    rounds = 1
    # The check runs on the charts side by side, before they are packed: packing only turns and moves each
    # chart, and keeps the charts apart, so what overlaps there overlaps once packed, and the square is
    # packed once, whatever the check splits.
    # Where the proof cannot clear a chart it marks the faces round the trouble: a vertex whose faces
    # wind round it more than once (a pleat in a scan), boundaries that cross. When the charts it marks
    # are a small part of the mesh they are searched face by face; when they are much of it (a scan
    # pleated all over), the marked faces become charts of their own at once (a search would take several
    # times longer), and what still overlaps is searched below.
    proof = overlap.prove(apart, corner_vert, face_start, mesh_edges, triangles=triangles)
    suspect = proof[0]
    recheck = meshdata.in_marked_groups(chart, suspect) if suspect.any() else suspect
    if not suspect.any():  # proved clean: no face lies over another
        overlapping = suspect
    elif np.count_nonzero(recheck) <= SEARCHED_SHARE * n_face:
        overlapping = overlap.layout_faces(apart, corner_vert, face_start, mesh_edges, one_way=True,
                                           within=chart, proof=proof, triangles=triangles)
    else:
        rounds += 1
        chart, internal = split(internal & ~suspect[first] & ~suspect[second], recheck)
        projection, boundary, apart = projected(chart, internal)
        overlapping = _overlapping(apart, corner_vert, face_start, mesh_edges, chart, recheck, triangles)
    report(0.6)
    # Every face that lies over another of its chart becomes a chart of its own, and what is left of each
    # chart falls apart into its connected pieces: no two faces that overlapped stay together.
    while overlapping.any() and rounds <= CHECK_ROUNDS:
        rounds += 1
        # First the overlapping faces become charts of their own, joined where they meet (a fold's
        # inner layer is often one piece); what still overlaps after that falls apart face by face.
        if rounds <= 3:
            kept = internal & (overlapping[first] == overlapping[second])
        else:
            kept = internal & ~overlapping[first] & ~overlapping[second]
        recheck = meshdata.in_marked_groups(chart, overlapping)
        chart, internal = split(kept, recheck)  # kept edges lie within charts
        projection, boundary, apart = projected(chart, internal)
        report(min(0.8, 0.6 + 0.05 * rounds))
        overlapping = _overlapping(apart, corner_vert, face_start, mesh_edges, chart, recheck, triangles)
    # A chart whose faces still lie over each other has no hole to tell by its border's crossings.
    corner_uv, covered = _pack(projection, corner_vert, mesh_edges.next_corner, padding / resolution, boundary,
                               pockets=not overlapping.any())
    return ChartLayout(corner_uv, chart, int(chart.max()) + 1, covered, rounds, int(np.count_nonzero(overlapping)))


def _overlapping(apart, corner_vert, face_start, mesh_edges, chart, faces, triangles) -> np.ndarray:
    """The faces that lie over another face of their chart, among ``faces (f,) bool`` (whole charts; the
    others were cleared before and have not changed since), in the charts' side-by-side layout ``apart``
    (charts apart from each other, so no face can lie over another chart's), each face the ``triangles``
    that tile it: ``returns (f,) bool``. The
    chosen faces are checked as a mesh of their own (the proof of :func:`overlap.prove` clears most charts
    at once; the faces of the others are searched pair by pair, exactly), at the same depth tolerance as
    the whole layout's."""
    n_face, n_corner = face_start.shape[0], corner_vert.shape[0]
    result = np.zeros(n_face, dtype=bool)
    chosen = np.flatnonzero(faces)
    if not chosen.size:
        return result
    sizes = meshdata.face_sizes(face_start, n_corner)
    corners = meshdata.face_corners(face_start, sizes, chosen)
    sub_start = np.concatenate([[0], np.cumsum(sizes[chosen], dtype=np.int64)[:-1]])
    sub_edges = meshdata.edges_from(mesh_edges.corner_edge[corners], mesh_edges.vertices, sub_start)
    sub_uv = apart[corners]
    # The depth tolerance is a share of the checked layout's bounding square: the same share of the whole.
    low, high = meshdata.column_bounds(apart)
    sub_low, sub_high = meshdata.column_bounds(sub_uv)
    whole, part = float((high - low).max()), float((sub_high - sub_low).max())
    resolution = overlap.DEFAULT_RESOLUTION * (part / whole if whole > 0 and part > 0 else 1.0)
    renumbered = np.full(n_corner, -1, dtype=np.int64)
    renumbered[corners] = np.arange(corners.shape[0])
    first_triangle = np.cumsum(sizes - 2, dtype=np.int64) - (sizes - 2)
    sub_triangles = renumbered[triangles[meshdata.face_corners(first_triangle, sizes - 2, chosen)]]
    result[chosen] = overlap.layout_faces(sub_uv, corner_vert[corners], sub_start, sub_edges, resolution=resolution,
                                          one_way=True, within=chart[chosen], triangles=sub_triangles)
    return result


def _triangle_vectors(xyz, triangles, sizes, area_vectors):
    """``returns (triangle vectors (t, 3): normal times twice the area of each triangle that tiles a face
    (``triangles (t, 3)``, see :func:`meshdata.polygon_triangles`), the face of each triangle (t,))``. A
    face's triangles add up to its Newell vector, so the last triangle of each face is that vector less
    the others (half the work on quads, none on triangles)."""
    n_face = sizes.shape[0]
    fan = sizes - 2
    face_of_triangle = np.repeat(np.arange(n_face), fan)
    vectors = np.empty((face_of_triangle.shape[0], 3))
    last = np.cumsum(fan) - 1
    vectors[last] = area_vectors
    others = fan - 1  # the triangles before each face's last
    if others.any():
        face = np.repeat(np.arange(n_face), others)
        step = np.arange(face.shape[0]) - np.repeat(np.cumsum(others) - others, others)
        rows = triangles[last[face] - (others[face] - step)]
        apex, near, far = rows[:, 0], rows[:, 1], rows[:, 2]
        x1, y1, z1 = (c[near] - c[apex] for c in xyz)
        x2, y2, z2 = (c[far] - c[apex] for c in xyz)
        partial = np.stack([y1 * z2 - z1 * y2, z1 * x2 - x1 * z2, x1 * y2 - y1 * x2], axis=1)
        vectors[last[face] - (others[face] - step)] = partial
        vectors[last] -= _group_sums(face, partial, n_face)
    return vectors, face_of_triangle


def _balanced(triangle_vectors, face_of_triangle, showing, faces) -> np.ndarray:
    """The sum of the unit normals of the triangles of ``faces (k,)`` (slivers left out: ``showing (t,)``,
    see :func:`_showing`): ``returns (k, 3)``."""
    chosen = np.isin(face_of_triangle, faces) & showing
    vectors = triangle_vectors[chosen]
    length = _lengths(vectors)
    unit = np.divide(vectors, length[:, None], out=np.zeros_like(vectors), where=length[:, None] > 0)
    where = np.searchsorted(faces, face_of_triangle[chosen])
    return _group_sums(where, unit, faces.shape[0])


def _connect(label, first, second, crossable, area_vectors, merge):
    """Charts: faces of the same label joined across crossable edges (``first``, ``second``: the faces of
    each edge), neighbouring charts then merged when ``merge`` (see :func:`_merge_neighbours`).
    ``returns (label, chart (f,) int64, joined (e,) bool)``."""
    joined = crossable & (label[first] == label[second])
    chart = meshdata.pair_components(first[joined], second[joined], label.shape[0])
    if merge:
        merged = _merge_neighbours(chart, first, second, crossable & _gentle(first, second, area_vectors),
                                   area_vectors)
        if merged is not None:  # whole neighbouring charts united: still connected, so just renumbered
            kept = np.zeros(int(chart.max()) + 1, dtype=bool)
            kept[merged] = True
            chart = (np.cumsum(kept) - 1)[merged[chart]]
            label = chart
            joined = crossable & (chart[first] == chart[second])
    return label, chart, joined


def _angle(a, b) -> np.ndarray:
    """The angle between unit vectors, row by row: ``returns (k,)`` radians."""
    return np.arccos(np.clip(np.einsum("ij,ij->i", a, b), -1.0, 1.0))


def _gentle(first, second, area_vectors) -> np.ndarray:
    """Edges whose two faces meet at less than :data:`CREASE_DEGREES` (``(e,) bool``): charts merge only
    across such edges, so a box's sides stay charts of their own instead of pairing up at 45 degrees."""
    length = _lengths(area_vectors)
    dot = np.einsum("ij,ij->i", area_vectors[first], area_vectors[second])
    return dot >= length[first] * length[second] * math.cos(math.radians(CREASE_DEGREES))


def _best_of(group, score, value, n_group) -> np.ndarray:
    """Per group, the least ``value`` among its entries of least ``score`` (``group, score, value (p,)``):
    ``returns (n_group,) int64``, -1 where a group has no entry. Two passes of ``ufunc.at``, where a
    three-key ``lexsort`` would take twenty times as long."""
    least = np.full(n_group, np.inf)
    np.minimum.at(least, group, score)
    tied = score == least[group]
    none = np.iinfo(np.int64).max
    best = np.full(n_group, none, dtype=np.int64)
    np.minimum.at(best, group[tied], value[tied].astype(np.int64))
    best[best == none] = -1
    return best


def _merge_neighbours(chart, first, second, crossable, area_vectors):
    """Unite neighbouring charts in pairs, each with the neighbour it fits best, while the merged chart's
    faces are sure to lie within :data:`MERGE_DEGREES` of its mean normal. Within a pass the test is a
    bound (the angle from the merged normal to each part's, plus the part's own widest angle); each of
    :data:`MERGE_PASSES` passes starts from the charts' exact widest angles. ``returns`` the chart each
    chart went into, or None when nothing merges."""
    n_chart = int(chart.max()) + 1
    sums = _group_sums(chart, area_vectors, n_chart)
    normal = _normals(sums)
    length = _lengths(area_vectors)
    across = crossable & (chart[first] != chart[second])
    one, two = chart[first[across]], chart[second[across]]
    pairs = meshdata.distinct(np.minimum(one, two) * n_chart + np.maximum(one, two))
    one, two = pairs // n_chart, pairs % n_chart
    limit = math.radians(MERGE_DEGREES)
    group = np.arange(n_chart)
    merged_any = False
    for _ in range(MERGE_PASSES):
        current = meshdata.roots(group)[chart]
        facing = np.einsum("ij,ij->i", area_vectors, normal[current]) / np.maximum(length, 1e-300)
        lowest = np.ones(n_chart)
        np.minimum.at(lowest, current, np.where(length > 0, facing, 1.0))
        spread = np.arccos(np.clip(lowest, -1.0, 1.0))  # each chart's widest angle from its mean normal
        merged = False
        for _ in range(MERGE_ROUNDS):
            if one.size == 0:
                break
            unit = _normals(sums[one] + sums[two])
            bound = np.maximum(_angle(unit, normal[one]) + spread[one], _angle(unit, normal[two]) + spread[two])
            fits = bound <= limit
            if not fits.any():
                break
            # Every chart's best fitting neighbour; pairs that choose each other merge.
            candidate_one, candidate_two, candidate_bound = one[fits], two[fits], bound[fits]
            chooser = np.concatenate([candidate_one, candidate_two])
            chosen = np.concatenate([candidate_two, candidate_one])
            scores = np.concatenate([candidate_bound, candidate_bound])
            best = _best_of(chooser, scores, chosen, n_chart)
            mutual = (best[candidate_one] == candidate_two) & (best[candidate_two] == candidate_one)
            if not mutual.any():
                break
            keep, gone = candidate_one[mutual], candidate_two[mutual]
            merged = True
            spread[keep] = candidate_bound[mutual]  # the merged chart's widest angle, as far as known
            sums[keep] += sums[gone]
            normal[keep] = _normals(sums[keep])
            group[gone] = keep
            # The pairs of the charts that merged now start from the chart they merged into.
            rename = np.arange(n_chart)
            rename[gone] = keep
            one, two = rename[one], rename[two]
            distinct = one != two
            pairs = meshdata.distinct(np.minimum(one, two)[distinct] * n_chart + np.maximum(one, two)[distinct])
            one, two = pairs // n_chart, pairs % n_chart
        if not merged:
            break
        merged_any = True
    merged_any |= _absorb_small(group, chart, first, second, crossable, area_vectors, length, limit)
    return meshdata.roots(group) if merged_any else None


def _absorb_small(group, chart, first, second, crossable, area_vectors, length, limit) -> bool:
    """Charts of at most :data:`SMALL_CHART_FACES` faces join their best fitting larger neighbour, all at
    once (pairs that must choose each other leave such crumbs round every large chart). A large chart
    takes its crumbs only if every face of the result is within ``limit`` radians of its mean normal,
    checked exactly. Changes ``group`` (each chart's parent) in place; ``returns`` whether any joined."""
    n_chart = group.shape[0]
    current = meshdata.roots(group)[chart]
    count = np.bincount(current, minlength=n_chart)
    small = (count > 0) & (count <= SMALL_CHART_FACES)
    across = crossable & (current[first] != current[second])
    one, two = current[first[across]], current[second[across]]
    one, two = np.concatenate([one, two]), np.concatenate([two, one])
    pick = small[one] & ~small[two]
    one, two = one[pick], two[pick]
    if not one.size:
        return False
    sums = _group_sums(current, area_vectors, n_chart)
    normal = _normals(sums)
    fit = np.einsum("ij,ij->i", normal[one], normal[two])
    best = _best_of(one, -fit, np.arange(one.shape[0]), n_chart)  # the first of the best fits
    crumb = np.flatnonzero(best >= 0)
    host = two[best[crumb]]
    into = np.arange(n_chart)
    into[crumb] = host
    merged = into[current]
    new_normal = _normals(_group_sums(merged, area_vectors, n_chart))
    facing = np.einsum("ij,ij->i", area_vectors, new_normal[merged])
    wrong = (length > 0) & (facing < length * math.cos(limit))
    refused = np.zeros(n_chart, dtype=bool)
    refused[merged[wrong]] = True
    accepted = ~refused[host]
    if not accepted.any():
        return False
    group[crumb[accepted]] = host[accepted]
    return True


def _detach_tilted(chart, area_vectors, triangle_vectors, face_of_triangle, showing, among=None):
    """Faces with a triangle tilted more than :data:`MAX_TILT_DEGREES` from their chart's mean normal
    become charts of their own (projected, they would shrink to slivers or turn over): ``area_vectors
    (f, 3)``, ``triangle_vectors (t, 3)`` (normals times twice the area), ``showing (t,)`` those that are
    no slivers (:func:`_showing`); ``among (f,) bool``: only these
    faces may go (charts of none of them keep every face); ``returns`` the new chart of each face."""
    n_chart = int(chart.max()) + 1
    area_sum = _group_sums(chart, area_vectors, n_chart)
    normal = _normals(area_sum)
    length = _lengths(triangle_vectors)
    facing = np.einsum("ij,ij->i", triangle_vectors, normal[chart[face_of_triangle]])
    tilted_triangle = (length > 0) & (facing <= length * math.cos(math.radians(MAX_TILT_DEGREES)))
    tilted_triangle &= showing
    if among is not None:
        tilted_triangle &= among[face_of_triangle]
    if not tilted_triangle.any():
        return chart
    tilted = np.zeros(chart.shape[0], dtype=bool)
    tilted[face_of_triangle[tilted_triangle]] = True
    chart = chart.copy()
    chart[tilted] = n_chart + np.arange(np.count_nonzero(tilted))
    _, chart = np.unique(chart, return_inverse=True)
    return chart.reshape(-1).astype(np.int64)
