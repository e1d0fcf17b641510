# SPDX-License-Identifier: GPL-3.0-or-later
"""Which faces of a UV layout lie over another face, or over themselves (a polygon whose triangles lie
over each other where it winds round): exact geometry, in time close to linear.

Two triangles overlap when their interiors share a region that cannot be pulled apart by less than a
tolerance: by the separating axis theorem, their projections onto each of the six edge normals overlap
by more than ``tolerance`` (so triangles that merely touch along an edge or at a corner, as neighbours
in a chart do, never count, and an overlap a thousandth of a texel deep does). The answer does not depend
on any raster resolution, so it is at least as fine as a check at any resolution a texture is baked at.

Candidate pairs come from grids at several levels, each twice as coarse as the one before (level 0's
cells as wide and as tall as the median triangle's box, each axis on its own): a triangle belongs to the
finest level whose cells hold its box in 2 x 2 of them, and looks into the coarser levels' occupied cells
for larger triangles, so a layout of tiny and huge triangles alike costs near-linear work. A pair is
tested only in the one cell that holds the lower left corner of the two boxes' intersection, so never
twice. In a crowded cell every triangle whose face is not yet known to overlap is compared with the
cell's own triangles in rounds (the next one along, then the one after...) until it finds one it
overlaps: a layout where every face lies over the others (Blender's UV Reset) is settled in the first
rounds, not in n² tests.

Most layouts never get that far: :func:`layout_faces` first tries :func:`suspects`, a proof from the
vertices and boundaries alone that a layout whose faces all keep their winding covers nothing twice.
"""

import numpy as np

from .. import meshdata

__all__ = ["faces", "layout_faces", "certified_clean", "prove", "suspects", "DEFAULT_RESOLUTION"]

# Depth below which two triangles count as touching, not overlapping, as a share of a texel at the
# check resolution (see :func:`faces`), DEFAULT_RESOLUTION texels across the layout unless told.
TEXEL_SHARE = 1e-3
DEFAULT_RESOLUTION = 2048
# Cells per axis at the finest level are kept to this many (the grids are hashes, never allocated); the
# coarsest level has cells as large as the layout.
MAX_CELLS = 1 << 15
MAX_LEVEL = 16
# Pairs tested at once (memory stays bounded on any layout).
PAIR_CHUNK = 1 << 18
# A face whose UVs hold less than this share of the mean face's area covers nothing (see :func:`suspects`).
EMPTY_SHARE = 1e-12
# The most, in radians, that the angles round a UV point may add up to past a turn and pass as rounding.
ANGLE_SLACK = 1e-4


def faces(triangle_uvs, face_of, n_faces: int, resolution: float = DEFAULT_RESOLUTION, cancel=None, stats=None,
          any_only: bool = False, shared=None) -> np.ndarray:
    """The faces whose UV triangles overlap another triangle, of another face or of their own (triangles
    of a face that only touch along a side or at a corner, as a face's own do, never count): ``returns
    (f,) bool``.

    ``triangle_uvs : (t, 3, 2)``, ``face_of : (t,) int`` the face of each triangle. Depths are measured
    in the layout's bounding square; an overlap counts when it is deeper than :data:`TEXEL_SHARE` of a
    texel at ``resolution`` texels across that square. Triangles with NaN corners or no area are left
    out (they cover nothing). ``cancel()`` is called between rounds and may return True to stop
    (:class:`InterruptedError`). ``stats``: a dict that receives ``pairs``, the triangle pairs whose
    boxes were compared (the work done). With ``any_only`` the search stops at the first overlap found
    (the result then tells whether the layout is clean, not every face that overlaps). ``shared``:
    ``(point (t, 3) int, safe (g,) bool)``, the UV point of each triangle corner and the points where the
    faces are known not to overlap (see :func:`layout_faces`); triangles that share such a point are not
    compared.
    """
    result = np.zeros(n_faces, dtype=bool)
    tri = np.asarray(triangle_uvs, dtype=np.float64).reshape(-1, 3, 2)
    face_of = np.asarray(face_of, dtype=np.int64)
    if tri.shape[0] < 2:
        return result
    finite = meshdata.finite_rows(tri.reshape(-1, 6))
    if finite.any():
        low, high = meshdata.column_bounds(tri[finite].reshape(-1, 2))
        side = float((high - low).max())
    else:
        low, side = np.zeros(2), 0.0
    if side <= 0:
        return result
    tri = (tri - low) / side
    e1, e2 = tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
    twice_area = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    tolerance = TEXEL_SHARE / resolution
    # A triangle thinner than the tolerance everywhere cannot hold an overlap deeper than it.
    longest = np.sqrt(np.maximum.reduce([(e1 ** 2).sum(1), (e2 ** 2).sum(1), ((e2 - e1) ** 2).sum(1)]))
    with np.errstate(invalid="ignore", divide="ignore"):
        keep = finite & (np.abs(twice_area) > tolerance * longest)
    if np.count_nonzero(keep) < 2:
        return result
    index = np.flatnonzero(keep)
    tri, face_of = tri[index], face_of[index]
    if shared is not None:
        shared = (np.asarray(shared[0])[index], shared[1])
    x, y = np.ascontiguousarray(tri[:, :, 0].T), np.ascontiguousarray(tri[:, :, 1].T)  # (3, t) each
    box_low = np.stack([np.minimum(np.minimum(x[0], x[1]), x[2]), np.minimum(np.minimum(y[0], y[1]), y[2])], 1)
    box_high = np.stack([np.maximum(np.maximum(x[0], x[1]), x[2]), np.maximum(np.maximum(y[0], y[1]), y[2])], 1)
    grid = _Grid(box_low, box_high)
    triangle, cell, probe = grid.entries()
    order = np.lexsort((triangle, probe, cell))
    triangle, cell, probe = triangle[order], cell[order], probe[order]
    start = np.flatnonzero(np.r_[True, cell[1:] != cell[:-1]])
    size = np.diff(np.r_[start, cell.shape[0]])
    # Per entry: where its cell's own triangles start and how many there are (they come first, before the
    # smaller triangles that look in from finer levels), and its place among its kind.
    first = np.repeat(start, size)
    owned = np.repeat(np.add.reduceat(~probe, start), size)
    place = np.arange(cell.shape[0]) - first - np.where(probe, owned, 0)
    test = _PairTest(x, y, box_low, box_high, face_of, grid, tolerance, shared)
    found = np.zeros(n_faces, dtype=bool)
    # Cells with few triangles of their own: every pair at once (own with later own, looking in with own).
    few = owned <= SMALL_CELL
    partners = np.where(probe, owned, owned - 1 - place) * few
    mine = np.repeat(np.arange(cell.shape[0]), partners)
    rank = np.arange(mine.shape[0]) - np.repeat(np.cumsum(partners) - partners, partners)
    other = first[mine] + np.where(probe[mine], rank, place[mine] + 1 + rank)
    for chunk in range(0, mine.shape[0], PAIR_CHUNK):
        if cancel is not None and cancel():
            raise InterruptedError("The overlap check was cancelled")
        part = slice(chunk, chunk + PAIR_CHUNK)
        test.run(triangle[mine[part]], triangle[other[part]], cell[mine[part]], found)
        if any_only and found.any():
            active = np.zeros(0, dtype=np.int64)
            break
    else:
        active = np.flatnonzero(~few)
    # Crowded cells: each entry against the cell's own triangles one after the other, in rounds. An own
    # triangle stops once its face is known to overlap (a pair of own triangles is met from both sides, so
    # a face found early never holds the others up): Blender's UV Reset takes a round or two. A triangle
    # looking in from a finer level is met from its side only, so it goes on while its partner is unknown.
    step = 0
    while active.size and not (any_only and found.any()):
        if cancel is not None and cancel():
            raise InterruptedError("The overlap check was cancelled")
        reach = np.where(probe[active], owned[active], owned[active] - 1)
        active = active[(reach > step) & (probe[active] | ~found[face_of[triangle[active]]])]
        for chunk in range(0, active.shape[0], PAIR_CHUNK):
            mine = active[chunk:chunk + PAIR_CHUNK]
            partner = first[mine] + (place[mine] + np.where(probe[mine], step, step + 1)) % owned[mine]
            a, b = triangle[mine], triangle[partner]
            open_pair = ~(found[face_of[a]] & found[face_of[b]])
            test.run(a[open_pair], b[open_pair], cell[mine[open_pair]], found)
        step += 1
    if stats is not None:
        stats["pairs"] = test.pairs
    return found


# Cells with up to this many triangles have all their pairs tested at once; fuller ones go in rounds.
SMALL_CELL = 32


class _PairTest:
    """The narrow phase over triangle pairs: coordinates ``x, y (3, t)``, boxes, faces, the grid."""

    def __init__(self, x, y, box_low, box_high, face_of, grid, tolerance, shared=None):
        self.x, self.y, self.low, self.high = x, y, box_low, box_high
        self.face_of, self.grid, self.tolerance = face_of, grid, tolerance
        if shared is not None:  # corners at points where the faces are in order count as no point at all
            point, safe = shared
            self.point = np.where(safe[point], point, -1 - np.arange(point.size).reshape(point.shape))
        else:
            self.point = None
        # Unit normals of the three edges (corner k to corner k + 1).
        nx, ny = -(np.roll(y, -1, axis=0) - y), np.roll(x, -1, axis=0) - x
        length = np.hypot(nx, ny)
        length[length == 0] = 1.0
        self.nx, self.ny = nx / length, ny / length
        self.pairs = 0

    def run(self, a, b, cell, found) -> None:
        """Test the pairs ``a, b`` (triangle indices) met in ``cell``; mark the faces that overlap."""
        face_of = self.face_of
        self.pairs += a.shape[0]
        keep = a != b  # two triangles of one face may lie over each other too (a polygon winding round)
        corner = np.maximum(self.low[a], self.low[b])
        depth = np.minimum(self.high[a], self.high[b]) - corner
        keep &= (depth[:, 0] > self.tolerance) & (depth[:, 1] > self.tolerance)
        # Each pair in one cell only: at the level of the larger triangle, where the boxes' intersection starts.
        level = np.maximum(self.grid.level[a], self.grid.level[b])
        keep &= self.grid.cell_of(corner, level) == cell
        a, b = a[keep], b[keep]
        if self.point is not None:  # two triangles at a point where the faces are in order are apart
            pa, pb = self.point[a], self.point[b]
            apart = np.zeros(a.shape[0], dtype=bool)
            for i in range(3):
                for j in range(3):
                    apart |= (pa[:, i] == pb[:, j]) & (pa[:, i] >= 0)
            a, b = a[~apart], b[~apart]
        if not a.size:
            return
        ax, ay, bx, by = self.x[:, a], self.y[:, a], self.x[:, b], self.y[:, b]
        inside = np.ones(a.shape[0], dtype=bool)
        for owner in (a, b):
            for edge in range(3):
                nx, ny = self.nx[edge, owner], self.ny[edge, owner]
                pa = ax * nx + ay * ny
                pb = bx * nx + by * ny
                top = np.minimum(np.maximum(np.maximum(pa[0], pa[1]), pa[2]),
                                 np.maximum(np.maximum(pb[0], pb[1]), pb[2]))
                bottom = np.maximum(np.minimum(np.minimum(pa[0], pa[1]), pa[2]),
                                    np.minimum(np.minimum(pb[0], pb[1]), pb[2]))
                inside &= top - bottom > self.tolerance
        found[face_of[a[inside]]] = True
        found[face_of[b[inside]]] = True


class _Grid:
    """Grids at several levels, each twice as coarse as the one before: every triangle belongs to the
    finest level whose cells are at least as wide and as tall as its box (so it lies in at most 2 x 2
    cells there), and looks into the cells of every coarser level that holds triangles, where it may
    meet larger ones. Level 0's cells are as wide and as tall as the median box."""

    def __init__(self, box_low, box_high):
        self.low, self.high = box_low, box_high
        extent = box_high - box_low
        self.base = np.maximum(np.median(extent, axis=0), 1.0 / MAX_CELLS)
        with np.errstate(divide="ignore"):
            steps = np.ceil(np.log2(np.maximum(extent / self.base, 1e-300)))
            need = np.maximum(steps[:, 0], steps[:, 1])
        self.level = np.clip(need, 0, MAX_LEVEL).astype(np.int64)

    def cell_of(self, points, level) -> np.ndarray:
        """The cell of points ``(k, 2)`` at ``level (k,)`` as one integer each: ``returns (k,) int64``."""
        size = self.base * np.exp2(level)[:, None]
        column, row = (np.minimum((points / size).astype(np.int64), MAX_CELLS - 1)).T
        return (level * MAX_CELLS + row) * MAX_CELLS + column

    def _cells(self, triangles, level):
        """The cells at ``level (k,)`` that the boxes of ``triangles (k,)`` touch (about 2 x 2 each at most,
        as their level is at most that one): ``returns (triangle (m,), cell (m,))``."""
        size = self.base * np.exp2(level)[:, None]
        first = np.minimum((self.low[triangles] / size).astype(np.int64), MAX_CELLS - 1)
        last = np.minimum((self.high[triangles] / size).astype(np.int64), MAX_CELLS - 1)
        span = last - first + 1
        count = span[:, 0] * span[:, 1]
        triangle = np.repeat(triangles, count)
        offset = np.arange(triangle.shape[0]) - np.repeat(np.cumsum(count) - count, count)
        span, first, level = np.repeat(span, count, axis=0), np.repeat(first, count, axis=0), np.repeat(level, count)
        column = first[:, 0] + offset % span[:, 0]
        row = first[:, 1] + offset // span[:, 0]
        return triangle, (level * MAX_CELLS + row) * MAX_CELLS + column

    def entries(self):
        """``returns (triangle, cell, probe)`` (each ``(m,)``): every triangle in the cells of its own
        level (``probe`` False), and in the occupied cells of the coarser levels (``probe`` True)."""
        everyone = np.arange(self.level.shape[0])
        triangle, cell = self._cells(everyone, self.level)
        occupied = meshdata.distinct(cell)
        parts = [(triangle, cell, np.zeros(triangle.shape[0], dtype=bool))]
        for level in meshdata.distinct(self.level)[1:]:
            below = np.flatnonzero(self.level < level)
            looking, where = self._cells(below, np.full(below.shape[0], level))
            hit = np.isin(where, occupied)
            parts.append((looking[hit], where[hit], np.ones(np.count_nonzero(hit), dtype=bool)))
        return tuple(np.concatenate(column) for column in zip(*parts, strict=True))


def layout_faces(corner_uv, corner_vert, face_start, mesh_edges=None, resolution: float = DEFAULT_RESOLUTION,
                 one_way=False, any_only=False, cancel=None, within=None, proof=None, triangles=None) -> np.ndarray:
    """The faces of a polygon layout that lie over another face or over themselves (see :func:`faces`):
    ``returns (f,) bool``.

    ``one_way``: the caller knows that every triangle keeps its winding (none flipped or collapsed); then
    the proof of :func:`suspects` is tried first, and when it clears the layout nothing more is done. The
    exact search (:func:`faces`) skips every pair of triangles that share a UV point where the faces were
    found in order (that part of the proof holds for any layout). ``within (f,) int``: charts kept apart
    from each other (as a packed atlas's are), so only the charts the proof cannot clear are searched.
    ``corner_uv (c, 2)``, ``corner_vert (c,)``, ``face_start (f,)``; ``mesh_edges``: the mesh's
    :class:`meshdata.Edges` (found here when not given); ``proof``: what :func:`prove` returned for this
    layout, when the caller has it (``one_way`` only); ``triangles (t, 3)``: the corners of the triangles
    that tile each face (the mesh's :func:`meshdata.polygon_triangles`; by default the UV polygons' own);
    the rest as for :func:`faces`.
    """
    n_faces = len(face_start)
    if triangles is None:
        uv = np.asarray(corner_uv, dtype=np.float64)
        triangles = meshdata.polygon_triangles((uv[:, 0], uv[:, 1], np.zeros(uv.shape[0])), face_start)
    face_of = np.repeat(np.arange(n_faces), meshdata.face_sizes(face_start, len(corner_vert)) - 2)
    tri_uv = np.asarray(corner_uv)[triangles]
    if mesh_edges is None:
        mesh_edges = meshdata.edges(corner_vert, face_start)
    # The proof's first part (the faces round each UV point) holds whatever the winding; the rest of it
    # only when every face keeps its winding.
    if proof is not None and one_way:
        suspect, group, safe = proof
    else:
        suspect, group, safe = _prove(corner_uv, corner_vert, face_start, mesh_edges, first_only=within is None,
                                      points_only=not one_way, resolution=resolution, triangles=triangles)
    if one_way and not suspect.any():
        return suspect
    shared = (group[triangles], safe)
    if one_way and within is not None:  # only the charts the proof could not clear
        picked = meshdata.in_marked_groups(within, suspect)[face_of]
        return faces(tri_uv[picked], face_of[picked], n_faces, resolution, cancel, any_only=any_only,
                     shared=(shared[0][picked], safe))
    if one_way and any_only:  # an overlap among the suspects alone settles it, at a fraction of the cost
        picked = suspect[face_of]
        found = faces(tri_uv[picked], face_of[picked], n_faces, resolution, cancel, any_only=True,
                      shared=(shared[0][picked], safe))
        if found.any():
            return found
    return faces(tri_uv, face_of, n_faces, resolution, cancel, any_only=any_only, shared=shared)


def certified_clean(corner_uv, corner_vert, face_start, mesh_edges) -> bool:
    """A quick proof that no face lies over another, for a layout whose triangles all keep their winding
    (none flipped or collapsed, which the caller has checked): True when proved, False when it could not
    be (the layout may still be clean; :func:`faces` then decides, exactly). See :func:`suspects`."""
    return not suspects(corner_uv, corner_vert, face_start, mesh_edges, first_only=True).any()


def prove(corner_uv, corner_vert, face_start, mesh_edges, resolution: float = DEFAULT_RESOLUTION, triangles=None):
    """The whole proof of :func:`suspects` with what the exact search reuses: ``returns (suspects (f,)
    bool, corner group (c,), safe (g,) bool)``, to hand to :func:`layout_faces` as ``proof``; ``triangles``
    as for :func:`layout_faces` (then a concave polygon that they tile is proved like any other)."""
    return _prove(corner_uv, corner_vert, face_start, mesh_edges, resolution=resolution, triangles=triangles)


def suspects(corner_uv, corner_vert, face_start, mesh_edges, first_only=False) -> np.ndarray:
    """The faces near which a layout might cover the plane twice: ``returns (f,) bool``, none when the
    layout is proved clean. The triangles must all keep their winding (none flipped or collapsed).

    Such a layout covers a point twice only if (1) the faces meeting at a UV point overlap there (they
    wind round a vertex more than once, or two fans at one point lie over each other), (2) the boundaries
    of the charts cross or touch away from such points, or (3) a boundary loop lies where other faces
    already cover the plane. (1) is the corners' angles round each UV point, (2) a grid-hashed test of the
    boundary segments, (3) one winding count per connected boundary. All three look at vertices and
    boundaries only, so this takes a fraction of :func:`faces`'s time. What is marked: the faces at such
    points and segments, and every face on a boundary whose winding count is wrong; anything unusual (a
    concave polygon corner, an edge whose faces are wound against each other) marks its faces too. An
    overlap of a whole chart that lies inside another marks only the inner one.

    ``corner_uv (c, 2)``, ``corner_vert (c,)``, ``face_start (f,)``, ``mesh_edges``: :class:`meshdata.Edges`.
    With ``first_only`` it returns as soon as it has marked anything (when only a proof is wanted).
    """
    return _prove(corner_uv, corner_vert, face_start, mesh_edges, first_only)[0]


def _prove(corner_uv, corner_vert, face_start, mesh_edges, first_only=False, points_only=False,
           resolution=DEFAULT_RESOLUTION, triangles=None):
    """:func:`suspects`, and what the exact search can use: ``returns (marked (f,) bool, group (c,) int64,
    safe (g,) bool)``: each corner's UV point and, per point, whether the faces meeting there were found
    not to overlap there (then two triangles that share the point cannot overlap at all: each lies in its
    own angle at the point). With ``points_only`` only that first part is done. Given the ``triangles
    (t, 3)`` that tile each face, a reflex corner of a face they tile in UV (every one of them turning
    counter-clockwise) takes its angle past a half turn, and its triangles at the corner lie inside it;
    without them, or where they do not tile the face, a reflex corner is left to the exact search."""
    stored = np.ascontiguousarray(np.asarray(corner_uv, dtype=np.float32))  # as a UV map stores it
    uv = stored.astype(np.float64)
    corner_vert = np.asarray(corner_vert, dtype=np.int64)
    n = corner_vert.shape[0]
    n_face = len(face_start)
    face_of_corner = np.repeat(np.arange(n_face), meshdata.face_sizes(face_start, n))
    marked = np.zeros(n_face, dtype=bool)
    following = mesh_edges.next_corner
    # Corner groups: the corners at one UV point (of one vertex, or of copies of it, as split meshes have).
    bits = stored.view(np.int64).reshape(-1)
    by_point = np.argsort(bits)
    new_point = np.r_[True, bits[by_point][1:] != bits[by_point][:-1]] if n else np.zeros(0, dtype=bool)
    group = np.empty(n, dtype=np.int64)
    group[by_point] = np.cumsum(new_point) - 1
    point_start = np.flatnonzero(new_point)
    n_group = point_start.shape[0]
    # Boundary sides: every side of a boundary or non-manifold edge, and both sides of a manifold edge
    # whose faces disagree on its UVs (a seam).
    side_first, side_last = mesh_edges.side_corners()
    edge = mesh_edges.corner_edge
    two_sided = mesh_edges.faces[edge] == 2
    one, two = side_first[edge], side_last[edge]
    other = np.where(one == np.arange(n), two, one)
    wound_apart = corner_vert[other] != corner_vert  # the other side runs the other way, as it should
    marked[face_of_corner[two_sided & ~wound_apart]] = True
    joined = two_sided & wound_apart & (group[following[other]] == group) & (group[other] == group[following])
    boundary = np.flatnonzero(~joined)
    # (1) Each corner's face covers the angle from the edge to its next corner round to the edge to its
    # previous one. Round a point with one fan of faces (no boundary there, or one boundary gap) those
    # angles add up to at most a turn; where several fans meet at one point, their angles must not overlap.
    previous = np.empty_like(following)
    previous[following] = np.arange(n)
    # Column by column (u, then v): per-row work on (c, 2) arrays costs several times more.
    u, v = np.ascontiguousarray(uv[:, 0]), np.ascontiguousarray(uv[:, 1])
    next_u, next_v = u[following] - u, v[following] - v
    previous_u, previous_v = u[previous] - u, v[previous] - v
    angle = np.arctan2(next_u * previous_v - next_v * previous_u, next_u * previous_u + next_v * previous_v)
    # Faces with no area in UV cover nothing: their corners take no angle at any point.
    twice_area = np.add.reduceat(u * v[following] - u[following] * v, face_start)
    empty = np.abs(twice_area) <= EMPTY_SHARE * np.abs(twice_area).sum() / max(n_face, 1)
    present = ~empty[face_of_corner]
    angle = np.where(present, angle, 0.0)
    if triangles is not None and (angle < 0).any():
        a, b, c = (uv[triangles[:, k]] for k in range(3))
        turning = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
        fan = meshdata.face_sizes(face_start, n) - 2
        first_triangle = np.cumsum(fan) - fan
        # Tiled: no triangle turns the other way deeper than the tolerance (a sliver of three corners
        # along an edge that bends a little may turn over by a hair in another plane: its twice area is
        # its depth times its longest side).
        low, high = meshdata.column_bounds(uv)
        depth = TEXEL_SHARE / resolution * float((high - low).max())
        longest = np.sqrt(np.maximum.reduce([((q - r) ** 2).sum(axis=1) for q, r in ((a, b), (b, c), (c, a))]))
        turned = (turning < -depth * longest).astype(np.int8)
        tiled = np.maximum.reduceat(turned, first_triangle) == 0 if turning.size else np.zeros(n_face, dtype=bool)
        reflex = present & (angle < 0) & tiled[face_of_corner]
        angle = np.where(reflex, angle + 2 * np.pi, angle)
    folded = present & (angle <= 0)
    marked[face_of_corner[folded]] = True  # a reflex corner of a face not known to be tiled, or a flat one
    # Angles a hair past a turn (rounding: the map holds single precision) are let through where they could
    # only make an overlap shallower than the tolerance: its depth is the excess angle times the edge's
    # length, so each point allows the tolerance over its longest edge.
    uv_low, uv_high = meshdata.column_bounds(uv) if n else (np.zeros(2), np.zeros(2))
    side = float((uv_high - uv_low).max()) or 1.0
    edge_length = np.sqrt(next_u ** 2 + next_v ** 2)
    longest = np.maximum.reduceat(edge_length[by_point], point_start) if n else np.zeros(0)
    # ... but never more than ANGLE_SLACK: tiny faces in a large layout (a sculpt's n-gons) allowed a
    # thousandth of a radian let an overlap deeper than the tolerance through.
    slack = np.minimum(TEXEL_SHARE / resolution * side / np.maximum(longest, 1e-300), ANGLE_SLACK)
    bad_group = np.bincount(group, weights=angle, minlength=n_group) > 2 * np.pi + slack
    bad_group[group[folded]] = True
    pinched = np.flatnonzero(np.isin(group, np.flatnonzero(np.bincount(group[boundary], minlength=n_group) > 1))
                             & present)
    if pinched.size:
        heading = np.mod(np.arctan2(next_v[pinched], next_u[pinched]), 2 * np.pi)
        order = np.lexsort((heading, group[pinched]))
        where, begin = group[pinched][order], heading[order]
        reach = begin + angle[pinched][order]
        new = np.r_[True, where[1:] != where[:-1]]
        clash = np.zeros(order.shape[0], dtype=bool)
        allowed = slack[where]
        clash[1:] = ~new[1:] & (begin[1:] < reach[:-1] - allowed[1:])
        ends = np.r_[np.flatnonzero(new)[1:] - 1, order.shape[0] - 1]
        clash[new] |= begin[new] + 2 * np.pi < reach[ends] - allowed[new]  # the first and the last round it
        bad_group[where[clash]] = True
    marked[face_of_corner[bad_group[group]]] = True
    proof = (marked, group, ~bad_group)
    if points_only or (first_only and marked.any()):
        return proof
    if not boundary.size:  # a closed surface laid out without a cut: it cannot lie flat without folding
        marked[:] = True
        return proof
    start, end = group[boundary], group[following[boundary]]
    a, b = uv[boundary], uv[following[boundary]]
    # (2) Boundary segments that meet anywhere but at the UV point they share.
    marked[face_of_corner[boundary[_segments_meet(a, b, start, end)]]] = True
    if first_only and marked.any():
        return proof
    # (3) One point inside each connected boundary, next to it: covered exactly once.
    loop = meshdata.pair_components(start, end, n_group)[start]
    _, pick = np.unique(loop, return_index=True)
    corner = boundary[pick]
    probe = (uv[corner] + uv[following[corner]] + uv[previous[corner]]) / 3  # inside the corner's own face
    wrong = np.flatnonzero(_winding(a, b, np.unique(loop, return_inverse=True)[1].reshape(-1), probe) != 1)
    marked[face_of_corner[boundary[np.isin(loop, wrong)]]] = True
    return proof


def _segments_meet(a, b, start, end) -> np.ndarray:
    """The segments ``a -> b`` (``(s, 2)`` each) that meet another one, other than one that shares an end
    group with it (``start``, ``end``: the corner groups at their ends): ``returns (s,) bool``. Segments
    are hashed into a grid about as fine as they are long, and only segments that share a cell are
    compared; where that would take too long, every segment is returned."""
    count = a.shape[0]
    low, high = np.minimum(a, b), np.maximum(a, b)
    origin = meshdata.column_bounds(low)[0]
    side = float((meshdata.column_bounds(high)[1] - origin).max()) or 1.0
    extent = high - low
    longest = np.maximum(extent[:, 0], extent[:, 1])
    cells = int(np.clip(side / max(float(np.quantile(longest, 0.9)), side / 4096), 1, 4096))
    first = np.clip(((low - origin) / side * cells).astype(np.int64), 0, cells - 1)
    last = np.clip(((high - origin) / side * cells).astype(np.int64), 0, cells - 1)
    span = last - first + 1
    covered = span[:, 0] * span[:, 1]
    if covered.sum() > 64 * count:
        return np.ones(count, dtype=bool)  # segments far longer than most: left to the exact search
    segment = np.repeat(np.arange(count), covered)
    offset = np.arange(segment.shape[0]) - np.repeat(np.cumsum(covered) - covered, covered)
    cell = (first[segment, 1] + offset // span[segment, 0]) * cells + first[segment, 0] + offset % span[segment, 0]
    order = np.argsort(cell, kind="stable")
    cell, segment = cell[order], segment[order]
    run_end = np.searchsorted(cell, cell, side="right")
    partners = run_end - np.arange(cell.shape[0]) - 1
    if partners.sum() > 256 * count:
        return np.ones(count, dtype=bool)
    left = np.repeat(np.arange(cell.shape[0]), partners)
    right = left + 1 + np.arange(left.shape[0]) - np.repeat(np.cumsum(partners) - partners, partners)
    i, j = segment[left], segment[right]
    shared = (start[i] == start[j]) | (start[i] == end[j]) | (end[i] == start[j]) | (end[i] == end[j])
    i, j = i[~shared], j[~shared]
    meet = np.minimum(high[i], high[j]) - np.maximum(low[i], low[j])
    boxes = (meet[:, 0] >= 0) & (meet[:, 1] >= 0)
    i, j = i[boxes], j[boxes]
    meeting = np.zeros(count, dtype=bool)
    if not i.size:
        return meeting

    def orient(p, q, r):
        return (q[:, 0] - p[:, 0]) * (r[:, 1] - p[:, 1]) - (q[:, 1] - p[:, 1]) * (r[:, 0] - p[:, 0])

    o1, o2 = orient(a[i], b[i], a[j]), orient(a[i], b[i], b[j])
    o3, o4 = orient(a[j], b[j], a[i]), orient(a[j], b[j], b[i])
    # Closed segments meet unless one lies strictly on one side of the other's line (boxes already meet,
    # so collinear segments with overlapping boxes meet too).
    meet = (o1 * o2 <= 0) & (o3 * o4 <= 0)
    meeting[i[meet]] = True
    meeting[j[meet]] = True
    return meeting


def _winding(a, b, loop, points) -> np.ndarray:
    """How many times the segments ``a -> b`` (``(s, 2)``; ``loop (s,)`` the boundary each belongs to) wind
    round each of ``points (p, 2)``: ``returns (p,) int64``. A horizontal ray from each point counts upward
    crossings to its right as +1 and downward ones as -1. Only boundaries whose box holds the point can
    wind round it: the boxes are hashed into a grid, and each point meets the segments of those alone."""
    n_loop = int(loop.max()) + 1
    order = np.argsort(loop, kind="stable")
    a, b, loop = a[order], b[order], loop[order]
    loop_start = np.searchsorted(loop, np.arange(n_loop))
    loop_count = np.bincount(loop, minlength=n_loop)
    low = np.minimum(np.minimum.reduceat(a, loop_start), np.minimum.reduceat(b, loop_start))
    high = np.maximum(np.maximum.reduceat(a, loop_start), np.maximum.reduceat(b, loop_start))
    point_low, point_high = meshdata.column_bounds(points)
    origin = np.minimum(meshdata.column_bounds(low)[0], point_low)
    side = float(max((meshdata.column_bounds(high)[1] - origin).max(), (point_high - origin).max())) or 1.0
    cells = int(np.clip(np.sqrt(n_loop), 1, 1024))
    while True:
        first = np.clip(((low - origin) / side * cells).astype(np.int64), 0, cells - 1)
        last = np.clip(((high - origin) / side * cells).astype(np.int64), 0, cells - 1)
        span = last - first + 1
        covered = span[:, 0] * span[:, 1]
        if covered.sum() <= 16 * n_loop + 1024 or cells == 1:
            break
        cells = max(1, cells // 2)
    box = np.repeat(np.arange(n_loop), covered)
    offset = np.arange(box.shape[0]) - np.repeat(np.cumsum(covered) - covered, covered)
    cell = (first[box, 1] + offset // span[box, 0]) * cells + first[box, 0] + offset % span[box, 0]
    by_cell = np.argsort(cell, kind="stable")
    cell, box = cell[by_cell], box[by_cell]
    where = np.clip(((points - origin) / side * cells).astype(np.int64), 0, cells - 1)
    point_cell = where[:, 1] * cells + where[:, 0]
    begin, finish = np.searchsorted(cell, point_cell, "left"), np.searchsorted(cell, point_cell, "right")
    counts = finish - begin
    point = np.repeat(np.arange(points.shape[0]), counts)
    rank = np.arange(point.shape[0]) - np.repeat(np.cumsum(counts) - counts, counts)
    candidate = box[np.repeat(begin, counts) + rank]
    at, box_low, box_high = points[point], low[candidate], high[candidate]
    inside = ((at[:, 0] >= box_low[:, 0]) & (at[:, 1] >= box_low[:, 1]) & (at[:, 0] <= box_high[:, 0])
              & (at[:, 1] <= box_high[:, 1]))
    point, candidate = point[inside], candidate[inside]
    # Every segment of each candidate boundary against its point.
    counts = loop_count[candidate]
    pair_point = np.repeat(point, counts)
    seg = np.repeat(loop_start[candidate], counts) + np.arange(pair_point.shape[0]) - np.repeat(
        np.cumsum(counts) - counts, counts)
    px, py = points[pair_point, 0], points[pair_point, 1]
    ax, ay, bx, by = a[seg, 0], a[seg, 1], b[seg, 0], b[seg, 1]
    turn = (bx - ax) * (py - ay) - (by - ay) * (px - ax)
    up = (ay <= py) & (by > py) & (turn > 0)
    down = (by <= py) & (ay > py) & (turn < 0)
    return np.bincount(pair_point, weights=up.astype(np.int64) - down, minlength=points.shape[0]).astype(np.int64)
