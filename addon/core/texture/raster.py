# SPDX-License-Identifier: GPL-3.0-or-later
"""Rasterise triangles in UV space into the texel grid of an image.

Texel (i, j) of a ``W x H`` image has its centre at ((i + 0.5) / W, (j + 0.5) / H); with supersampling
``s`` each texel holds an ``s x s`` grid of samples at ((i + (a + 0.5) / s) / W, (j + (b + 0.5) / s) / H).
A sample is covered by a triangle when it lies inside it; a sample exactly on a shared edge or vertex
belongs to exactly one triangle (the top-left rule, evaluated on a canonical orientation of each edge so
that both neighbours compute bit-identical edge functions). Work is produced in chunks of at most
``max_samples`` samples, so memory stays bounded whatever the resolution.
"""

from dataclasses import dataclass

import numpy as np

from .. import meshdata
from ..errors import OptionError

__all__ = ["Fragments", "FragmentPlan", "iter_fragments", "rasterize", "uv_islands", "tangent_frames"]


@dataclass
class Fragments:
    """Covered samples: ``texel (k,) int64`` flat index ``j * W + i``, ``triangle (k,) int64`` and
    ``bary (k, 3) float64``, the weights of the triangle's corners 0, 1, 2 (summing to 1)."""

    texel: np.ndarray
    triangle: np.ndarray
    bary: np.ndarray

    def interpolate(self, corner_values: np.ndarray) -> np.ndarray:
        """``corner_values : (m, 3, k)`` per triangle corner -> ``(fragments, k)`` at each sample."""
        values = corner_values[self.triangle]
        return np.einsum("fc,fck->fk", self.bary, values)


def _check(triangle_uvs, resolution, supersample):
    triangle_uvs = np.asarray(triangle_uvs, dtype=np.float64)
    if triangle_uvs.ndim != 3 or triangle_uvs.shape[1:] != (3, 2):
        raise OptionError(f"triangle UVs must have shape (m, 3, 2), not {triangle_uvs.shape}")
    width, height = (int(r) for r in resolution)
    if width < 1 or height < 1:
        raise OptionError(f"resolution must be positive, not {resolution}")
    if int(supersample) != supersample or supersample < 1:
        raise OptionError(f"supersample must be a whole number of at least 1, not {supersample}")
    return triangle_uvs, width, height, int(supersample)


class FragmentPlan:
    """The chunks of work for rasterising ``triangle_uvs : (m, 3, 2)`` on a ``(W, H)`` grid: ``len()`` is
    the number of chunks; :meth:`cover` turns one chunk into :class:`Fragments` (thread-safe, so chunks
    can be covered in parallel); iterating covers them in order.

    Triangles with NaN or infinite UVs, or of zero area, cover nothing. ``offset``: where in its cell
    each sample sits, in cells (the centre, (0.5, 0.5), unless a comparison with another baker's sample
    positions needs otherwise).
    """

    def __init__(self, triangle_uvs, resolution, supersample=1, max_samples=1 << 20, offset=(0.5, 0.5)):
        self.groups, self._context = _plan(triangle_uvs, resolution, supersample, max_samples, offset)

    def __len__(self):
        return len(self.groups)

    def cover(self, group) -> Fragments:
        return _cover(self._context, group)

    def __iter__(self):
        for group in self.groups:
            fragments = self.cover(group)
            if fragments.texel.size:
                yield fragments


def iter_fragments(triangle_uvs, resolution, supersample=1, max_samples=1 << 20):
    """Yield :class:`Fragments` chunk by chunk; see :class:`FragmentPlan`."""
    return iter(FragmentPlan(triangle_uvs, resolution, supersample, max_samples))


def _plan(triangle_uvs, resolution, supersample, max_samples, offset=(0.5, 0.5)):
    triangle_uvs, width, height, s = _check(triangle_uvs, resolution, supersample)
    # Sample space: sample (a, b) of the supersampled grid sits at the integer point (a, b). Bounds are
    # found corner by corner (reductions over the short corner axis are slow); only triangles that
    # cover a sample get edge tables, which matters for many small triangles on a coarse grid.
    scale = np.array([width * s, height * s], dtype=np.float64)
    corners = triangle_uvs * scale - np.asarray(offset, dtype=np.float64)
    (x0, y0), (x1, y1), (x2, y2) = ((corners[:, k, 0], corners[:, k, 1]) for k in range(3))
    with np.errstate(invalid="ignore"):
        finite = np.isfinite(x0 + y0 + x1 + y1 + x2 + y2)
        area = (x1 - x0) * (y2 - y0) - (y1 - y0) * (x2 - x0)
        usable = finite & (area != 0)
        low_x = np.ceil(np.minimum(np.minimum(x0, x1), x2))
        low_y = np.ceil(np.minimum(np.minimum(y0, y1), y2))
        high_x = np.floor(np.maximum(np.maximum(x0, x1), x2))
        high_y = np.floor(np.maximum(np.maximum(y0, y1), y2))
        usable &= (high_x >= np.maximum(low_x, 0)) & (low_x <= scale[0] - 1)
        usable &= (high_y >= np.maximum(low_y, 0)) & (low_y <= scale[1] - 1)
    live = np.flatnonzero(usable)
    corners, area = corners[live], area[live]
    low = np.stack([np.maximum(low_x[live], 0), np.maximum(low_y[live], 0)], axis=1).astype(np.int64)
    high = np.stack([np.minimum(high_x[live], scale[0] - 1), np.minimum(high_y[live], scale[1] - 1)],
                    axis=1).astype(np.int64)
    columns = high[:, 0] - low[:, 0] + 1
    rows = high[:, 1] - low[:, 1] + 1
    # Work items: a triangle, or a band of its rows when its box alone exceeds max_samples.
    bands = np.ceil(columns * rows / max_samples).astype(np.int64)
    band_rows = np.ceil(rows / bands).astype(np.int64)
    item_triangle = np.repeat(np.arange(corners.shape[0]), bands)
    item_band = np.arange(item_triangle.shape[0]) - np.repeat(np.cumsum(bands) - bands, bands)
    item_row0 = low[item_triangle, 1] + item_band * band_rows[item_triangle]
    item_rows = np.minimum(band_rows[item_triangle], high[item_triangle, 1] + 1 - item_row0)
    item_samples = item_rows * columns[item_triangle]
    keep = item_samples > 0
    items = tuple(array[keep] for array in (item_triangle, item_row0, item_samples))
    # Group items into chunks of at most max_samples samples (a single item may reach it alone).
    total = np.cumsum(items[2])
    chunk_of = (total - items[2]) // max_samples
    boundaries = np.flatnonzero(np.diff(chunk_of)) + 1
    groups = [group for group in np.split(np.arange(items[0].shape[0]), boundaries) if group.size]
    return groups, (_edge_tables(corners, area), live, low, columns, items, width, s)


def _edge_tables(corners, area):
    """Per triangle and edge (the edge opposite each corner of the counter-clockwise order): the edge's
    canonical start point and direction, the sign that turns the canonical edge function into the
    triangle's, and whether the edge is top-left. Contiguous 1-D tables, one per quantity and edge."""
    ordered = corners.copy()
    clockwise = area < 0
    ordered[clockwise, 1], ordered[clockwise, 2] = corners[clockwise, 2], corners[clockwise, 1]
    tables = []
    for k in range(3):
        start, end = ordered[:, (k + 1) % 3], ordered[:, (k + 2) % 3]
        # Both neighbours of an edge evaluate it from its lexicographically smaller end: bitwise equal.
        swap = (start[:, 0] > end[:, 0]) | ((start[:, 0] == end[:, 0]) & (start[:, 1] > end[:, 1]))
        p = np.where(swap[:, None], end, start)
        q = np.where(swap[:, None], start, end)
        direction = end - start
        top_left = (direction[:, 1] < 0) | ((direction[:, 1] == 0) & (direction[:, 0] < 0))
        tables.append(tuple(np.ascontiguousarray(x) for x in (
            p[:, 0], p[:, 1], q[:, 0] - p[:, 0], q[:, 1] - p[:, 1], np.where(swap, -1.0, 1.0), top_left)))
    return tables, clockwise, np.abs(area)


def _row_spans(tables, tri, y, first, last):
    """Per row ``y`` of triangle ``tri``: the columns ``[first, last]`` that can be inside, narrowed from the
    bounding box to where every edge function is at least about zero (one column of slack each side, so
    rounding never loses a sample: the exact test runs on every column kept)."""
    lo, hi = first.astype(np.float64), last.astype(np.float64)
    for px, py, dx, dy, sign, _ in tables:
        # The edge value along the row is offset - slope * x, with slope = sign * dy.
        slope = np.take(dy, tri) * np.take(sign, tri)
        offset = np.take(sign, tri) * (np.take(dx, tri) * (y - np.take(py, tri))) + slope * np.take(px, tri)
        with np.errstate(divide="ignore", invalid="ignore"):
            bound = offset / slope
        upper = slope > 0
        lower = slope < 0
        hi = np.where(upper, np.minimum(hi, np.floor(bound) + 1), hi)
        lo = np.where(lower, np.maximum(lo, np.ceil(bound) - 1), lo)
    hi = np.minimum(hi, last)
    lo = np.maximum(lo, first)
    valid = np.isfinite(lo) & np.isfinite(hi) & (hi >= lo)
    return np.where(valid, lo, 0).astype(np.int64), np.where(valid, hi - lo + 1, 0).astype(np.int64)


def _cover(context, group) -> Fragments:
    """The covered samples of one chunk of work items."""
    (tables, clockwise, twice_area), live, low, columns, (item_triangle, item_row0, item_samples), width, s = context
    triangle, row0 = item_triangle[group], item_row0[group]
    rows = item_samples[group] // columns[triangle]
    # One entry per row of each item, then only the columns of each row's span.
    row_triangle = np.repeat(triangle, rows)
    row_y = np.repeat(row0, rows) + (np.arange(row_triangle.shape[0]) - np.repeat(np.cumsum(rows) - rows, rows))
    first = low[row_triangle, 0]
    start, count = _row_spans(tables, row_triangle, row_y.astype(np.float64), first, first + columns[row_triangle] - 1)
    total = int(count.sum())
    tri = np.repeat(row_triangle, count)
    a = np.repeat(start - (np.cumsum(count) - count), count) + np.arange(total)
    b = np.repeat(row_y, count)
    x, y = a.astype(np.float64), b.astype(np.float64)
    inside = np.ones(total, dtype=bool)
    edge = np.empty((total, 3))
    for k, (px, py, dx, dy, sign, top_left) in enumerate(tables):
        value = np.take(dx, tri) * (y - np.take(py, tri)) - np.take(dy, tri) * (x - np.take(px, tri))
        value *= np.take(sign, tri)
        inside &= (value > 0) | ((value == 0) & np.take(top_left, tri))
        edge[:, k] = value
    tri, edge, a, b = tri[inside], edge[inside], a[inside], b[inside]
    bary = edge / np.take(twice_area, tri)[:, None]
    flipped = np.take(clockwise, tri)
    bary[flipped, 1], bary[flipped, 2] = bary[flipped, 2].copy(), bary[flipped, 1].copy()
    texel = (b // s) * width + (a // s)
    return Fragments(texel, live[tri], bary)


def rasterize(triangle_uvs, resolution, supersample=1) -> Fragments:
    """All covered samples at once (for small grids and tests); see :func:`iter_fragments`."""
    chunks = list(iter_fragments(triangle_uvs, resolution, supersample))
    if not chunks:
        empty = np.zeros(0, dtype=np.int64)
        return Fragments(empty, empty, np.zeros((0, 3)))
    return Fragments(*(np.concatenate([getattr(c, name) for c in chunks]) for name in ("texel", "triangle", "bary")))


def uv_islands(triangle_uvs) -> np.ndarray:
    """Connected components of triangles that share a UV edge (both end points identical in UV).

    ``triangle_uvs : (m, 3, 2)``; ``returns (m,) int64`` labels 0 .. islands - 1, numbered in order of
    each island's first triangle.
    """
    triangle_uvs = np.asarray(triangle_uvs, dtype=np.float64)
    m = triangle_uvs.shape[0]
    if m == 0:
        return np.zeros(0, dtype=np.int64)
    _, point = np.unique(triangle_uvs.reshape(-1, 2), axis=0, return_inverse=True)
    point = point.reshape(m, 3).astype(np.int64)
    first, second = point, np.roll(point, -1, axis=1)
    key = (np.minimum(first, second) * (point.max() + 1) + np.maximum(first, second)).reshape(-1)
    owner = np.repeat(np.arange(m), 3)
    return meshdata.linked_components(owner, key, m)


def tangent_frames(positions, triangles, triangle_uvs) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per-triangle surface tangents ``Su = dP/du``, ``Sv = dP/dv`` and the unit normal.

    ``positions : (n, 3)``, ``triangles : (m, 3)``, ``triangle_uvs : (m, 3, 2)``;
    ``returns (Su (m, 3), Sv (m, 3), N (m, 3))`` float64 (zero where the UV triangle is degenerate).
    """
    p = np.asarray(positions, dtype=np.float64)[np.asarray(triangles)]
    uv = np.asarray(triangle_uvs, dtype=np.float64)
    e1, e2 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    d1, d2 = uv[:, 1] - uv[:, 0], uv[:, 2] - uv[:, 0]
    det = d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]
    inverse = np.zeros_like(det)
    np.divide(1.0, det, out=inverse, where=det != 0)
    su = (e1 * d2[:, 1:2] - e2 * d1[:, 1:2]) * inverse[:, None]
    sv = (e2 * d1[:, 0:1] - e1 * d2[:, 0:1]) * inverse[:, None]
    normal = np.cross(e1, e2)
    length = np.linalg.norm(normal, axis=1, keepdims=True)
    np.divide(normal, length, out=normal, where=length > 0)
    return su, sv, normal
