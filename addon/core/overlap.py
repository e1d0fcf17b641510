# SPDX-License-Identifier: GPL-3.0-or-later
"""Which faces of a UV layout lie over another face: exact geometry, in time close to linear.

Two triangles overlap when their interiors share a region that cannot be pulled apart by less than a
tolerance: by the separating axis theorem, their projections onto each of the six edge normals overlap
by more than ``tolerance`` (so triangles that merely touch along an edge or at a corner, as neighbours
in a chart do, never count, and an overlap a thousandth of a texel deep does). The answer does not depend
on any raster resolution, so it is at least as fine as a check at any resolution a texture is baked at.

Candidate pairs come from a grid over the layout whose cells are about as wide and as tall as most
triangles' boxes (each axis on its own, so thin slivers stay in few cells); a pair is tested only in the
one cell that holds the lower left corner of the two boxes' intersection, so never twice. In each cell,
every triangle whose face is not yet known to overlap is compared with the cell's other triangles in
rounds (the next one along, then the one after...) until it finds one it overlaps: a layout where every
face lies over the others (Blender's UV Reset) is settled in the first rounds, not in n² tests.
"""

import numpy as np

# Depth below which two triangles count as touching, not overlapping, as a share of a texel at the
# check resolution (see :func:`faces`).
TEXEL_SHARE = 1e-3
# Cells per axis at the finest level are kept to this many (the grids are hashes, never allocated); the
# coarsest level has cells as large as the layout.
MAX_CELLS = 1 << 15
MAX_LEVEL = 16
# Pairs tested at once (memory stays bounded on any layout).
PAIR_CHUNK = 1 << 18


def faces(triangle_uvs, face_of, n_faces: int, resolution: int = 2048, cancel=None, stats=None,
          any_only: bool = False) -> np.ndarray:
    """The faces whose UV triangles overlap a triangle of another face: ``returns (f,) bool``.

    ``triangle_uvs : (t, 3, 2)``, ``face_of : (t,) int`` the face of each triangle. Depths are measured
    in the layout's bounding square; an overlap counts when it is deeper than :data:`TEXEL_SHARE` of a
    texel at ``resolution`` texels across that square. Triangles with NaN corners or no area are left
    out (they cover nothing). ``cancel()`` is called between rounds and may return True to stop
    (:class:`InterruptedError`). ``stats``: a dict that receives ``pairs``, the triangle pairs whose
    boxes were compared (the work done). With ``any_only`` the search stops at the first overlap found
    (the result then tells whether the layout is clean, not every face that overlaps).
    """
    result = np.zeros(n_faces, dtype=bool)
    tri = np.asarray(triangle_uvs, dtype=np.float64).reshape(-1, 3, 2)
    face_of = np.asarray(face_of, dtype=np.int64)
    if tri.shape[0] < 2:
        return result
    with np.errstate(invalid="ignore"):
        finite = np.isfinite(tri.reshape(-1, 6)).all(axis=1)
    low = tri[finite].reshape(-1, 2).min(axis=0) if finite.any() else np.zeros(2)
    side = float((tri[finite].reshape(-1, 2).max(axis=0) - low).max()) if finite.any() else 0.0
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
    test = _PairTest(x, y, box_low, box_high, face_of, grid, tolerance)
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

    def __init__(self, x, y, box_low, box_high, face_of, grid, tolerance):
        self.x, self.y, self.low, self.high = x, y, box_low, box_high
        self.face_of, self.grid, self.tolerance = face_of, grid, tolerance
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
        keep = face_of[a] != face_of[b]
        corner = np.maximum(self.low[a], self.low[b])
        keep &= (np.minimum(self.high[a], self.high[b]) - corner > self.tolerance).all(axis=1)
        # Each pair in one cell only: at the level of the larger triangle, where the boxes' intersection starts.
        level = np.maximum(self.grid.level[a], self.grid.level[b])
        keep &= self.grid.cell_of(corner, level) == cell
        a, b = a[keep], b[keep]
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
            need = np.ceil(np.log2(np.maximum(extent / self.base, 1e-300))).max(axis=1)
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
        occupied = np.unique(cell)
        parts = [(triangle, cell, np.zeros(triangle.shape[0], dtype=bool))]
        for level in np.unique(self.level)[1:]:
            below = np.flatnonzero(self.level < level)
            looking, where = self._cells(below, np.full(below.shape[0], level))
            hit = np.isin(where, occupied)
            parts.append((looking[hit], where[hit], np.ones(np.count_nonzero(hit), dtype=bool)))
        return tuple(np.concatenate(column) for column in zip(*parts, strict=True))


# Cells with up to this many triangles have all their pairs tested at once; fuller ones go in rounds.
SMALL_CELL = 32


class _PairTest:
    """The narrow phase over triangle pairs: coordinates ``x, y (3, t)``, boxes, faces, the grid."""

    def __init__(self, x, y, box_low, box_high, face_of, grid, tolerance):
        self.x, self.y, self.low, self.high = x, y, box_low, box_high
        self.face_of, self.grid, self.tolerance = face_of, grid, tolerance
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
        keep = face_of[a] != face_of[b]
        corner = np.maximum(self.low[a], self.low[b])
        keep &= (np.minimum(self.high[a], self.high[b]) - corner > self.tolerance).all(axis=1)
        # Each pair in one cell only: at the level of the larger triangle, where the boxes' intersection starts.
        level = np.maximum(self.grid.level[a], self.grid.level[b])
        keep &= self.grid.cell_of(corner, level) == cell
        a, b = a[keep], b[keep]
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


def _cell_of(points, cell_size) -> np.ndarray:
    """The grid cell of points ``(k, 2)`` in the unit square, as one integer each: ``returns (k,) int64``."""
    column = np.minimum((points[:, 0] / cell_size[0]).astype(np.int64), MAX_CELLS - 1)
    row = np.minimum((points[:, 1] / cell_size[1]).astype(np.int64), MAX_CELLS - 1)
    return row * MAX_CELLS + column


