# SPDX-License-Identifier: GPL-3.0-or-later
"""Polygon meshes as flat NumPy arrays, the form in which Blender's attribute API hands them over.

A mesh with ``n`` vertices, ``f`` faces and ``c`` corners (face-vertex pairs, Blender's "loops") is

- ``positions``   : (n, 3) float32 or float64, object-local coordinates
- ``corner_vert`` : (c,) int32, the vertex of each corner
- ``face_start``  : (f,) int32, index of each face's first corner; faces own consecutive corners
- ``face_normals``: (f, 3) float32, unit normals (optional; computed by Newell's method when missing)

Everything here is vectorised; nothing loops over faces or corners in Python.
"""

from dataclasses import dataclass, field

import numpy as np

from .errors import MeshError

__all__ = ["MeshArrays", "face_sizes", "face_corners", "validate", "newell_normals", "corner_coordinates",
           "area_vectors", "finite_rows", "column_bounds", "distinct", "in_marked_groups", "fan_triangles",
           "polygon_triangles", "next_corners", "Edges", "edges", "edges_from", "linked_components", "pair_components",
           "roots", "problems"]


@dataclass
class MeshArrays:
    """The arrays of one mesh; see the module docstring for shapes and dtypes."""

    positions: np.ndarray
    corner_vert: np.ndarray
    face_start: np.ndarray
    face_normals: np.ndarray | None = None
    name: str = "mesh"
    # What several steps of one job need, computed once (the arrays are not changed after creation).
    _cache: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    @property
    def n_corners(self) -> int:
        return int(self.corner_vert.shape[0])

    @property
    def n_faces(self) -> int:
        return int(self.face_start.shape[0])

    def face_size(self) -> np.ndarray:
        """Corners per face, ``returns (f,) int32``."""
        return face_sizes(self.face_start, self.n_corners)

    def normals(self) -> np.ndarray:
        """Unit face normals, ``returns (f, 3)``: the stored ones, or Newell's normals when none are stored."""
        if self.face_normals is None:
            self.face_normals = newell_normals(self.positions, self.corner_vert, self.face_start)
        return self.face_normals

    def corner_xyz(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The corners' x, y and z, ``returns`` three ``(c,) float64`` arrays."""
        if "corner_xyz" not in self._cache:
            self._cache["corner_xyz"] = corner_coordinates(self.positions, self.corner_vert)
        return self._cache["corner_xyz"]

    def area_vectors(self) -> np.ndarray:
        """Each face's normal times twice its area (see :func:`area_vectors`): ``returns (f, 3) float64``."""
        if "area_vectors" not in self._cache:
            self._cache["area_vectors"] = area_vectors(self.corner_xyz(), self.face_start)
        return self._cache["area_vectors"]

    def triangles(self) -> np.ndarray:
        """Triangles that tile each face: the ones the mesh came with (Blender's own, see
        :meth:`cache_triangles`), else :func:`polygon_triangles`: ``returns (t, 3) int64`` corners."""
        if "triangles" not in self._cache:
            self._cache["triangles"] = polygon_triangles(self.corner_xyz(), self.face_start, self.area_vectors())
        return self._cache["triangles"]

    def mesh_edges(self) -> "Edges":
        """The mesh's edges, see :func:`edges` (or the mesh's own table, see :meth:`cache_edges`)."""
        if "edges" not in self._cache:
            self._cache["edges"] = edges(self.corner_vert, self.face_start)
        return self._cache["edges"]

    def cache_edges(self, table: "Edges") -> None:
        """Keep the mesh's own edge table (see :func:`edges_from`) for :meth:`mesh_edges`."""
        self._cache["edges"] = table

    def cache_triangles(self, corners: np.ndarray) -> None:
        """Keep the mesh's own triangles ``(t, 3)`` corners, ordered as :func:`polygon_triangles` orders
        them, for :meth:`triangles`."""
        self._cache["triangles"] = np.asarray(corners, dtype=np.int64)


def face_sizes(face_start: np.ndarray, n_corners: int) -> np.ndarray:
    """Corners per face from the offsets: ``face_start : (f,) int``, ``returns (f,) int32``."""
    sizes = np.empty(face_start.shape[0], dtype=np.int32)
    if sizes.size:
        sizes[:-1] = np.diff(face_start)
        sizes[-1] = n_corners - face_start[-1]
    return sizes


def face_corners(face_start: np.ndarray, sizes: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """The corner indices of the given faces, face after face: ``returns (k,) int64``."""
    counts = sizes[faces].astype(np.int64)
    first = face_start[faces].astype(np.int64)
    shift = np.repeat(first - (np.cumsum(counts) - counts), counts)
    return shift + np.arange(int(counts.sum()))


def validate(mesh: MeshArrays) -> np.ndarray:
    """Raise :class:`MeshError` with a message for people when the mesh cannot be mapped.

    Checks: at least one face, every face with three or more corners, corner indices in range, and
    finite coordinates on every vertex that a face uses. ``returns (n,) bool``, the vertices faces use.
    """
    if mesh.n_faces == 0 or mesh.n_corners == 0:
        raise MeshError(f"'{mesh.name}' has no faces; a texture mapping needs a mesh with faces")
    sizes = mesh.face_size()
    if sizes.min() < 3:
        raise MeshError(f"'{mesh.name}' has a face with fewer than three corners")
    n_vert = mesh.positions.shape[0]
    if mesh.corner_vert.min() < 0 or mesh.corner_vert.max() >= n_vert:
        raise MeshError(f"'{mesh.name}' has a face corner that points at a vertex that does not exist")
    used = np.zeros(n_vert, dtype=bool)
    used[mesh.corner_vert] = True
    finite = finite_rows(mesh.positions)
    bad = np.count_nonzero(used & ~finite)
    if bad:
        raise MeshError(
            f"'{mesh.name}' has {bad} vertices with NaN or infinite coordinates; fix or delete them first"
        )
    return used


def newell_normals(positions: np.ndarray, corner_vert: np.ndarray, face_start: np.ndarray,
                   dtype=np.float32) -> np.ndarray:
    """Unit face normals by Newell's method, robust for non-planar polygons.

    ``positions : (n, 3)``, ``corner_vert : (c,) int``, ``face_start : (f,) int``; ``returns (f, 3)`` of
    ``dtype`` (computed in float64 from :func:`area_vectors`; zero for faces of zero area).
    """
    if face_start.shape[0] == 0:
        return np.zeros((0, 3), dtype=dtype)
    normal = area_vectors(corner_coordinates(positions, corner_vert), face_start)
    length = np.sqrt(np.einsum("ij,ij->i", normal, normal))[:, None]
    np.divide(normal, length, out=normal, where=length > 0)
    return normal.astype(dtype, copy=False)


def corner_coordinates(positions, corner_vert) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The corners' x, y and z: ``returns`` three ``(c,) float64`` arrays."""
    positions = np.asarray(positions, dtype=np.float64)
    return tuple(np.ascontiguousarray(positions[:, k])[corner_vert] for k in range(3))


def area_vectors(corner_xyz, face_start) -> np.ndarray:
    """Newell's vector of every face, its normal times twice its area: ``corner_xyz`` the corners'
    x, y and z as three ``(c,) float64`` arrays, ``face_start (f,)``; ``returns (f, 3) float64``.

    Triangles and quads, most faces of most meshes, take the cross product of their edges or diagonals
    (the same vector, a quarter of the work); other polygons sum Newell's terms corner by corner."""
    x, y, z = corner_xyz
    n_face = len(face_start)
    if not n_face:
        return np.zeros((0, 3))
    face_start = np.asarray(face_start, dtype=np.int64)
    sizes = face_sizes(face_start, x.shape[0])
    vectors = np.empty((n_face, 3))
    for size, (a, b, c, d) in ((3, (1, 0, 2, 0)), (4, (2, 0, 3, 1))):
        faces = np.flatnonzero(sizes == size)
        if faces.size == n_face:
            faces = slice(None)  # every face: no gathers
        first = face_start[faces]
        # (p_a - p_b) x (p_c - p_d): a triangle's two edges from its first corner, a quad's diagonals.
        ux, uy, uz = (t[first + a] - t[first + b] for t in corner_xyz)
        wx, wy, wz = (t[first + c] - t[first + d] for t in corner_xyz)
        vectors[faces, 0] = uy * wz - uz * wy
        vectors[faces, 1] = uz * wx - ux * wz
        vectors[faces, 2] = ux * wy - uy * wx
    other = sizes > 4
    if other.any():
        following = next_corners(face_start, x.shape[0])
        xn, yn, zn = x[following], y[following], z[following]
        vectors[other] = np.stack([np.add.reduceat((y - yn) * (z + zn), face_start),
                                   np.add.reduceat((z - zn) * (x + xn), face_start),
                                   np.add.reduceat((x - xn) * (y + yn), face_start)], axis=1)[other]
    return vectors


def finite_rows(values: np.ndarray) -> np.ndarray:
    """Which rows of ``values (n, k)`` hold only finite numbers: ``returns (n,) bool``. All of them at
    once in the common case, else column by column (``all(axis=1)`` over a tall, narrow array is several
    times slower)."""
    finite = np.isfinite(values)
    if finite.all():
        return np.ones(values.shape[0], dtype=bool)
    rows = finite[:, 0].copy()
    for k in range(1, values.shape[1]):
        rows &= finite[:, k]
    return rows


def column_bounds(values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The least and the greatest value of each column of ``values (n, k)``: ``returns (low (k,), high
    (k,)) float64``. Column by column: ``min(axis=0)`` over a tall, narrow array is about ten times slower.
    ``values`` must have at least one row."""
    columns = range(values.shape[1])
    return (np.array([values[:, k].min() for k in columns], dtype=np.float64),
            np.array([values[:, k].max() for k in columns], dtype=np.float64))


def distinct(values) -> np.ndarray:
    """The distinct values of an integer array, sorted, as ``np.unique(values)`` gives them, by one sort:
    NumPy 2's ``unique`` without an inverse, index or counts goes through a hash table, which on integer
    arrays is several times slower than sorting them (90 ms against 7 ms for 300 000 values)."""
    ordered = np.sort(np.asarray(values).reshape(-1))
    return ordered[np.r_[True, ordered[1:] != ordered[:-1]]] if ordered.size else ordered


def in_marked_groups(group, marked) -> np.ndarray:
    """Every entry of each group that holds a ``marked`` entry (``group (n,) int``, ``marked (n,) bool``):
    ``returns (n,) bool``; the faces of the charts a check marked, say."""
    return np.isin(group, distinct(group[marked]))


def fan_triangles(face_start: np.ndarray, n_corners: int) -> np.ndarray:
    """Split every face into a fan of triangles over its corners.

    ``returns (t, 3) int64`` corner indices; each face of ``k`` corners gives ``k - 2`` triangles.
    """
    sizes = face_sizes(face_start, n_corners).astype(np.int64)
    n_tri = sizes - 2
    tri_face_start = np.repeat(face_start.astype(np.int64), n_tri)
    first_tri = np.cumsum(n_tri) - n_tri
    k = np.arange(int(n_tri.sum())) - np.repeat(first_tri, n_tri)
    return np.stack([tri_face_start, tri_face_start + k + 1, tri_face_start + k + 2], axis=1)


# A triangle whose corner angles' sine is below this is a sliver (three corners all but in a row).
SLIVER_SINE = 1e-3


def polygon_triangles(corner_xyz, face_start, area=None) -> np.ndarray:
    """Triangles that tile each polygon, as Blender triangulates faces to render them: ``corner_xyz`` the
    corners' x, y and z (three ``(c,) float64`` arrays; for UVs, z zero), ``face_start (f,)``, ``area``
    the faces' Newell vectors when the caller has them; ``returns (t, 3) int64`` corner indices, in the
    order of :func:`fan_triangles` (each face's ``k - 2`` triangles together, faces in order), each wound
    as its face; each triangle after a face's first adds one corner to the ones before it (its first two
    corners are corners of an earlier triangle of the face, and their edge one of that triangle's), as the
    fan's triangle ``(0, j + 1, j + 2)`` adds corner ``j + 2``.

    A face keeps its fan from its first corner where every fan triangle faces the way the face does and
    none is a sliver (:data:`SLIVER_SINE`; all convex polygons without corners along their edges, most
    others); elsewhere a concave polygon's fan reaches outside it and covers its neighbours, so its
    triangles would look flipped or overlapping where the polygon is neither, and a sliver's normal is
    no guide to its face's. Those faces are cut into ears in the plane across their normal
    (:func:`_ear_clipped`), slivers last."""
    n_corners = corner_xyz[0].shape[0]
    face_start = np.asarray(face_start, dtype=np.int64)
    triangles = fan_triangles(face_start, n_corners)
    sizes = face_sizes(face_start, n_corners).astype(np.int64)
    if not (sizes > 3).any():
        return triangles
    if area is None:
        area = area_vectors(corner_xyz, face_start)
    face_of_triangle = np.repeat(np.arange(face_start.shape[0]), sizes - 2)
    normal = area[face_of_triangle]
    a, b, c = (triangles[:, k] for k in range(3))
    e1 = [t[b] - t[a] for t in corner_xyz]
    e2 = [t[c] - t[a] for t in corner_xyz]
    facing = ((e1[1] * e2[2] - e1[2] * e2[1]) * normal[:, 0] + (e1[2] * e2[0] - e1[0] * e2[2]) * normal[:, 1]
              + (e1[0] * e2[1] - e1[1] * e2[0]) * normal[:, 2])
    # The fan turns over (a concave polygon), or lays a sliver along three corners in a row (a corner
    # along a straight edge next to the first): a sliver's own normal is any way at all, and in another
    # plane it may turn over or vanish.
    spread = np.sqrt(sum(e * e for e in e1) * sum(e * e for e in e2) * np.einsum("ij,ij->i", normal, normal))
    concave = np.zeros(face_start.shape[0], dtype=bool)
    concave[face_of_triangle[facing < SLIVER_SINE * spread]] = True
    concave &= np.einsum("ij,ij->i", area, area) > 0
    if not concave.any():
        return triangles
    first_triangle = np.cumsum(sizes - 2) - (sizes - 2)
    for k in np.unique(sizes[concave]).tolist():  # faces of one size at a time, all at once
        faces = np.flatnonzero(concave & (sizes == k))
        corners = face_start[faces][:, None] + np.arange(k)
        unit = area[faces] / np.linalg.norm(area[faces], axis=1, keepdims=True)
        # Any two axes across the normal, right-handed round it, so the winding in the plane is the face's.
        helper = np.where(np.abs(unit[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
        axis_u = np.cross(helper, unit)
        axis_u /= np.linalg.norm(axis_u, axis=1, keepdims=True)
        axis_v = np.cross(unit, axis_u)
        points = np.stack([corner_xyz[j][corners] for j in range(3)], axis=2)
        plane = np.stack([np.einsum("fkj,fj->fk", points, axis) for axis in (axis_u, axis_v)], axis=2)
        local = _ear_clipped(plane)
        rows = first_triangle[faces][:, None] + np.arange(k - 2)
        triangles[rows.reshape(-1)] = np.take_along_axis(corners[:, None, :].repeat(k - 2, axis=1), local,
                                                         axis=2).reshape(-1, 3)
    return triangles


def _ear_clipped(plane) -> np.ndarray:
    """Ear clipping of polygons of one size at once: ``plane (p, k, 2)`` each polygon's corners in its own
    plane, counter-clockwise; ``returns (p, k - 2, 3) int64`` their triangles as corner numbers.

    An ear is a corner whose triangle with its two neighbours turns counter-clockwise and holds no other
    corner left strictly inside; ears that are slivers (:data:`SLIVER_SINE`) wait while there are others.
    Each round cuts every other ear along each polygon at once (ears at an even place among
    the corners left, so no two cut together are neighbours: their triangles cannot overlap, since each
    cut's diagonal leaves the other ear on one side); then only the neighbours of the cut ears can have
    changed, and only they are tested again. A polygon with ears at odd places only loses its first ear;
    one without an ear (one that crosses itself) its first corner left. The triangles come last cut
    first, each as (next, previous, ear corner): every ear adds its corner to the polygon left after its
    round, across that polygon's edge."""
    count, k = plane.shape[:2]
    every = np.arange(count)
    before = np.tile(np.roll(np.arange(k), 1), (count, 1))
    after = np.tile(np.roll(np.arange(k), -1), (count, 1))
    left = np.ones((count, k), dtype=bool)
    x, y = plane[:, :, 0], plane[:, :, 1]

    def ears(rows, candidate):
        """Whether each corner ``candidate (m,)`` of polygon ``rows (m,)`` is an ear now: ``(m,) bool``."""
        behind, ahead = before[rows, candidate], after[rows, candidate]
        ax, ay, bx, by = x[rows, behind], y[rows, behind], x[rows, candidate], y[rows, candidate]
        cx, cy = x[rows, ahead], y[rows, ahead]
        turn = (bx - ax) * (cy - by) - (by - ay) * (cx - bx)
        ear = left[rows, candidate] & (turn > 0)
        # (m, corner): strictly inside the candidate's triangle, and still in the polygon? (A corner on
        # the cut itself, a straight corner along it, stays a corner of the polygon left: no harm.)
        px, py = x[rows], y[rows]
        inside = left[rows].copy()
        for x0, y0, x1, y1 in ((ax, ay, bx, by), (bx, by, cx, cy), (cx, cy, ax, ay)):
            inside &= (x1 - x0)[:, None] * (py - y0[:, None]) - (y1 - y0)[:, None] * (px - x0[:, None]) > 0
        slot = np.arange(rows.shape[0])
        for own in (candidate, behind, ahead):
            inside[slot, own] = False
        ear &= ~inside.any(axis=1)
        fat = turn >= SLIVER_SINE * np.hypot(bx - ax, by - ay) * np.hypot(cx - bx, cy - by)
        return ear, ear & fat

    rows, corners = np.repeat(every, k), np.tile(np.arange(k), count)
    block = max(1, (1 << 22) // k)  # candidates tested at once: a few million cells
    found = [ears(rows[first:first + block], corners[first:first + block]) for first in range(0, rows.shape[0], block)]
    ear = np.concatenate([one for one, _ in found]).reshape(count, k)
    fat = np.concatenate([two for _, two in found]).reshape(count, k)
    out = np.empty((count, k - 2, 3), dtype=np.int64)
    cut = np.zeros(count, dtype=np.int64)  # triangles cut from each polygon so far
    while (cut < k - 3).any():
        place = np.cumsum(left, axis=1) - 1  # each corner's place among the corners left
        remaining = k - cut
        even = (place % 2 == 0) & ~((remaining % 2 == 1)[:, None] & (place == remaining[:, None] - 1))
        # Ears that are no slivers at even places; else the first such ear, else the first ear, else
        # (a polygon that crosses itself) the first corner.
        chosen = fat & even
        none = ~chosen.any(axis=1) & (cut < k - 3)
        pick = np.where(fat[none].any(axis=1), fat[none].argmax(axis=1),
                        np.where(ear[none].any(axis=1), ear[none].argmax(axis=1), left[none].argmax(axis=1)))
        chosen[none, pick] = True
        # Never more than the triangles a polygon has left to give (three corners stay for the last).
        chosen &= np.cumsum(chosen, axis=1) <= (k - 3 - cut)[:, None]
        poly, corner = np.nonzero(chosen)
        order = cut[poly] + (np.cumsum(chosen, axis=1)[poly, corner] - 1)
        behind, ahead = before[poly, corner], after[poly, corner]
        out[poly, k - 3 - order] = np.stack([ahead, behind, corner], axis=1)
        cut += chosen.sum(axis=1)
        left[poly, corner] = False
        ear[poly, corner] = fat[poly, corner] = False
        after[poly, behind] = ahead
        before[poly, ahead] = behind
        near_poly, near = np.concatenate([poly, poly]), np.concatenate([behind, ahead])
        ear[near_poly, near], fat[near_poly, near] = ears(near_poly, near)
    last = left.argmax(axis=1)
    out[:, 0] = np.stack([before[every, last], last, after[every, last]], axis=1)
    return out


def next_corners(face_start: np.ndarray, n_corners: int) -> np.ndarray:
    """The next corner of the same face for every corner (the last wraps to the first): ``(c,) int64``."""
    following = np.arange(1, n_corners + 1, dtype=np.int64)
    if face_start.shape[0]:
        following[np.asarray(face_start, dtype=np.int64) + face_sizes(face_start, n_corners) - 1] = face_start
    return following


@dataclass
class Edges:
    """The edges of a polygon mesh, from its corners.

    ``corner_edge (c,) int64``: the edge from each corner to the next corner of its face;
    ``vertices (e, 2) int64``: each edge's vertices, smaller index first; ``faces (e,) int64``: how many
    face sides use the edge (1: boundary, 2: manifold, more: non-manifold); ``next_corner (c,)``.
    """

    corner_edge: np.ndarray
    vertices: np.ndarray
    faces: np.ndarray
    next_corner: np.ndarray
    _sides: tuple | None = field(default=None, init=False, repr=False, compare=False)

    def side_corners(self) -> tuple[np.ndarray, np.ndarray]:
        """The first and the last corner along every edge: ``returns (first, last)``, each ``(e,) int64``;
        an edge's two sides when it is manifold, the same corner twice on a boundary edge (-1 for both
        on a loose edge). Found once per edge table (the arrays are shared: do not change them)."""
        if self._sides is None:
            count = self.corner_edge.shape[0]
            first = np.full(self.faces.shape[0], -1, dtype=np.int64)
            last = np.full(self.faces.shape[0], -1, dtype=np.int64)
            if count:
                order = np.argsort(self.corner_edge, kind="stable")  # corners by edge, in corner order
                edge = self.corner_edge[order]
                starts = np.flatnonzero(np.r_[True, edge[1:] != edge[:-1]])
                ends = np.r_[starts[1:], count] - 1
                first[edge[starts]] = order[starts]
                last[edge[starts]] = order[ends]
            self._sides = (first, last)
        return self._sides

    def lookup(self, pairs) -> np.ndarray:
        """Edge index of each vertex pair ``(k, 2)`` in either order, -1 where the mesh has no such edge."""
        pairs = np.sort(np.asarray(pairs, dtype=np.int64).reshape(-1, 2), axis=1)
        if not self.vertices.shape[0] or not pairs.shape[0]:
            return np.full(pairs.shape[0], -1, dtype=np.int64)
        stride = int(max(self.vertices.max(), pairs.max())) + 1
        keys = self.vertices[:, 0] * stride + self.vertices[:, 1]
        wanted = pairs[:, 0] * stride + pairs[:, 1]
        order = None
        if (keys[1:] < keys[:-1]).any():  # Blender's own edge order is not sorted
            order = np.argsort(keys, kind="stable")
            keys = keys[order]
        where = np.clip(np.searchsorted(keys, wanted), 0, keys.shape[0] - 1)
        found = keys[where] == wanted
        if order is not None:
            where = order[where]
        return np.where(found, where, -1)


def edges(corner_vert: np.ndarray, face_start: np.ndarray) -> Edges:
    """The mesh's edges and which corners run along them; see :class:`Edges`."""
    corner_vert = np.asarray(corner_vert, dtype=np.int64)
    following = next_corners(face_start, corner_vert.shape[0])
    pairs = np.sort(np.stack([corner_vert, corner_vert[following]], axis=1), axis=1)
    stride = int(corner_vert.max()) + 1 if corner_vert.size else 1
    unique, corner_edge, counts = np.unique(pairs[:, 0] * stride + pairs[:, 1], return_inverse=True,
                                            return_counts=True)
    vertices = np.stack([unique // stride, unique % stride], axis=1)
    return Edges(corner_edge.reshape(-1), vertices, counts, following)


def edges_from(corner_edge, edge_vertices, face_start) -> Edges:
    """:class:`Edges` from a mesh's own edge table (Blender's ``.corner_edge`` and ``.edge_verts``), in its
    order: ``corner_edge (c,) int``, ``edge_vertices (e, 2) int``. Loose edges count no face sides."""
    corner_edge = np.asarray(corner_edge, dtype=np.int64)
    pairs = np.asarray(edge_vertices, dtype=np.int64).reshape(-1, 2)
    vertices = np.stack([np.minimum(pairs[:, 0], pairs[:, 1]), np.maximum(pairs[:, 0], pairs[:, 1])], axis=1)
    counts = np.bincount(corner_edge, minlength=vertices.shape[0])
    return Edges(corner_edge, vertices, counts, next_corners(face_start, corner_edge.shape[0]))


def linked_components(element, link, n: int) -> np.ndarray:
    """Connected components of ``n`` elements joined through shared links.

    ``element : (k,) int`` and ``link : (k,) int`` pair each element with a link it touches (an edge, a
    UV point...); elements touching the same link are connected. ``returns (n,) int64`` labels 0 .. m-1,
    numbered in order of each component's first element (see :func:`pair_components`).
    """
    element = np.asarray(element, dtype=np.int64)
    if not element.size:
        return np.arange(n, dtype=np.int64)
    # Every element is joined to the first element that touches the same link.
    _, first, inverse = np.unique(np.asarray(link), return_index=True, return_inverse=True)
    return pair_components(element, element[first][inverse.reshape(-1)], n)


def pair_components(first, second, n: int) -> np.ndarray:
    """Connected components of ``n`` elements joined in pairs ``first[k]``, ``second[k]`` (``(k,) int``):
    ``returns (n,) int64`` labels 0 .. m-1 in order of each component's first element. Each round hooks
    every label onto the smallest label it is paired with, then jumps pointers."""
    label = np.arange(n, dtype=np.int64)
    first = np.asarray(first, dtype=np.int64)
    second = np.asarray(second, dtype=np.int64)
    while first.size:
        a, b = label[first], label[second]
        if np.array_equal(a, b):
            break
        # Only writes that lower a label; where a label is lowered several times one of them wins, any
        # smaller label in the same component, which is all the rounds need (and far faster than
        # minimum.at). A no-op write must never win over a lowering one, or the rounds could stall.
        smaller = np.minimum(a, b)
        for side in (a, b):
            lower = smaller < label[side]
            label[side[lower]] = smaller[lower]
        for _ in range(2):
            label = label[label]
    label = roots(label)
    # Labels only ever fall to another element of the component, so each root is its component's first
    # element: numbering the roots in order numbers the components in order of their first elements.
    rank = np.cumsum(label == np.arange(n)) - 1
    return rank[label]


def roots(label) -> np.ndarray:
    """Follow every pointer ``label (n,) int`` (each element's parent; a root points to itself, and the
    pointers have no cycles but those) to its root: ``returns (n,) int64``."""
    while True:
        jumped = label[label]
        if np.array_equal(jumped, label):
            return label
        label = jumped


def problems(mesh: MeshArrays, used=None) -> list[str]:
    """What an unfolding or an atlas should tell the user about the mesh, as sentences (empty when
    nothing): faces of zero area, non-manifold edges, loose vertices. The mesh must have passed
    :func:`validate`; ``used (n,) bool``, what it returned, saves finding the used vertices again."""
    notes = []
    flat = int(np.count_nonzero(~(np.abs(mesh.area_vectors()) @ np.ones(3) > 0)))
    if flat:
        notes.append(f"{flat} faces of zero area (their UVs collapse; Merge by Distance removes them)")
    shared = mesh.mesh_edges().faces
    non_manifold = int(np.count_nonzero(shared > 2))
    if non_manifold:
        notes.append(f"{non_manifold} non-manifold edges (treated as cuts)")
    if used is None:
        used = np.bincount(mesh.corner_vert, minlength=mesh.positions.shape[0]) > 0
    loose = int(np.count_nonzero(~used))
    if loose:
        notes.append(f"{loose} loose vertices (ignored; Delete Loose removes them)")
    return notes
