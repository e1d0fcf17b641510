# SPDX-License-Identifier: GPL-3.0-or-later
"""xatlas's atlases: charts, parametrisation and packing for meshes that cannot be unrolled.

xatlas itself is called through its one adapter, :mod:`..io.xatlas_adapter`, in a child process (a crash
or a hang there becomes an error, never Blender's). Triangles of polygons are handed over as the
triangles that tile each face (:func:`meshdata.polygon_triangles`); marked seams are honoured by giving
the vertices on them one copy per side, so no chart can cross them.

xatlas splits vertices where charts meet; its output is mapped back to face corners through the
triangle each corner belongs to. xatlas charts triangles, so it may put two triangles of one polygon in
different charts, which a polygon's corners cannot follow: such a polygon joins its first triangle's
chart, its other triangles keeping their flattened shapes, laid on across the diagonals (reported as
``split_faces``; about 3 % of the quads of a subdivided monkey). Every layout is then checked: an island
that such a polygon made overlap another moves beside the atlas, a polygon that still overlaps its own
island becomes an island of its own, and when xatlas itself laid charts over each other it runs again
with smaller charts (:data:`ATTEMPTS`).
"""

from dataclasses import asdict, dataclass

import numpy as np

from .. import meshdata
from ..errors import MeshError, OptionError
from ..io import xatlas_adapter
from . import distortion, unfold

__all__ = ["UnwrapOptions", "UnwrapResult", "prepare", "unwrap", "PRESETS"]

# xatlas's presets (the Atlas mapping's Fast preset is :mod:`.charts`, not xatlas).
PRESETS = ("BALANCED", "QUALITY")
# What changes from one try to the next when xatlas lays charts over each other (see :func:`unwrap`):
# smaller charts (a multiple of the preset's size), or fewer chart-growing iterations. Every retry is
# cheaper than the try before it; none starts once the tries so far took RETRY_SECONDS.
ATTEMPTS = {
    "BALANCED": ({}, {"chart_scale": 0.25}, {"chart_scale": 0.1}),
    "QUALITY": ({}, {"iterations": 1}, {"iterations": 1, "brute_force": False, "preset_charts": "BALANCED"}),
}
RETRY_SECONDS = 5.0
# How far the copies of a seam's vertices are moved apart, as a share of the mesh's size (float32 keeps
# about 1e-7 of it).
SEAM_NUDGE = 1e-5


@dataclass
class UnwrapOptions:
    """``preset`` picks chart and packing settings: BALANCED (charts of a few hundred triangles), QUALITY
    (xatlas's own defaults, fewer and larger charts, brute-force packing); ``padding`` texels between charts at
    ``resolution`` texels a side; ``respect_seams`` keeps charts from crossing marked seams;
    ``max_chart_area`` overrides the preset's share of the surface per chart when positive."""

    preset: str = "BALANCED"
    resolution: int = 1024
    padding: int = 2
    respect_seams: bool = True
    max_chart_area: float = 0.0

    def check(self) -> None:
        if self.preset not in PRESETS:
            raise OptionError(f"The unwrap preset must be one of {PRESETS}, not {self.preset!r}")
        if not 16 <= int(self.resolution) <= 16384:
            raise OptionError(f"The atlas resolution must be 16 to 16384 texels, not {self.resolution}")
        if not 0 <= int(self.padding) <= 64:
            raise OptionError(f"Chart padding must be 0 to 64 texels, not {self.padding}")
        if not 0 <= float(self.max_chart_area) <= 1:
            raise OptionError("The largest chart area is a share of the surface, from 0 to 1")


@dataclass
class UnwrapResult:
    """``corner_uv (c, 2) float64`` in the unit square; ``chart_of_face (f,) int64``; ``charts``;
    ``split_faces``: polygons whose triangles xatlas put in different charts; ``utilization``: the share
    of the atlas the charts cover; ``seconds``: the child's time inside xatlas; ``tries``: xatlas runs;
    ``problems``: faces still flipped, overlapping or collapsed in the layout kept (0 unless every try had
    some)."""

    corner_uv: np.ndarray
    chart_of_face: np.ndarray
    charts: int
    split_faces: int
    utilization: float
    seconds: float
    tries: int = 1
    problems: int = 0


def _split_along_seams(corner_vert, face_start, seams):
    """One vertex copy per side of the seams: ``returns (new vertex of each corner (c,), original vertex of
    each new vertex (m,))``. Corners of a vertex stay together when they are linked across non-seam edges."""
    mesh_edges = meshdata.edges(corner_vert, face_start)
    cut = np.ones(mesh_edges.vertices.shape[0], dtype=bool)
    cut[mesh_edges.faces == 2] = False
    found = mesh_edges.lookup(seams)
    cut[found[found >= 0]] = True
    # Two corners of the same vertex are linked when they sit at the two ends of a non-cut edge's sides:
    # corner c (start of its edge) and the other side's corner that ends at the same vertex.
    n = corner_vert.shape[0]
    following = mesh_edges.next_corner
    edge = mesh_edges.corner_edge
    crossing = np.flatnonzero(~cut[edge])
    order = np.argsort(edge[crossing], kind="stable")
    sides = crossing[order]
    one, two = sides[0::2], sides[1::2]
    same = corner_vert[one] == corner_vert[two]  # faces wound against each other
    pairs_a = np.concatenate([np.stack([one, np.where(same, two, following[two])], 1),
                              np.stack([following[one], np.where(same, following[two], two)], 1)])
    element = np.concatenate([np.arange(n), pairs_a[:, 0], pairs_a[:, 1]])
    link = np.concatenate([np.arange(n), n + np.arange(pairs_a.shape[0]), n + np.arange(pairs_a.shape[0])])
    wedge = meshdata.linked_components(element, link, n)
    original = np.zeros(int(wedge.max()) + 1 if n else 0, dtype=np.int64)
    original[wedge] = corner_vert
    return wedge, original


def _apart(positions, original, vertex_of_corner, corner_vert, face_start) -> np.ndarray:
    """The split vertices' positions, every copy after the first moved a hair (SEAM_NUDGE of the mesh's
    size) towards the middle of its own faces: xatlas joins vertices at the same position back together
    (it treats them as one), and then lets charts grow across the seam."""
    vertices = positions[original].copy()
    sizes = meshdata.face_sizes(face_start, corner_vert.shape[0])
    face_of_corner = np.repeat(np.arange(face_start.shape[0]), sizes)
    centre = np.add.reduceat(positions[corner_vert], face_start, axis=0) / sizes[:, None]
    towards = np.zeros_like(vertices)
    np.add.at(towards, vertex_of_corner, centre[face_of_corner] - positions[corner_vert])
    copies = np.ones(vertices.shape[0], dtype=bool)
    copies[np.unique(original, return_index=True)[1]] = False  # the first copy of each vertex stays put
    length = np.linalg.norm(towards, axis=1, keepdims=True)
    low, high = meshdata.column_bounds(positions[corner_vert])
    step = SEAM_NUDGE * float((high - low).max() or 1.0)
    moved = copies[:, None] & (length > 0)
    vertices += np.where(moved, towards / np.where(length > 0, length, 1.0) * step, 0.0)
    return vertices


def prepare(positions, corner_vert, face_start, seams=None, respect_seams=True):
    """What xatlas is given: ``returns (vertices (m, 3) float32, triangles (t, 3) uint32, triangle corners
    (t, 3) int64)`` or raises :class:`MeshError` for input xatlas must not see. The vertices are centred
    and scaled to a unit size (the layout does not depend on the mesh's units)."""
    positions = np.asarray(positions, dtype=np.float64)
    corner_vert = np.asarray(corner_vert, dtype=np.int64)
    face_start = np.asarray(face_start, dtype=np.int64)
    if face_start.shape[0] == 0:
        raise MeshError("The mesh has no faces to unwrap")
    if not np.isfinite(positions[corner_vert]).all():
        raise MeshError("The mesh has vertices with NaN or infinite coordinates; fix or delete them first")
    if positions.shape[0] >= 2**32 - 1 or corner_vert.shape[0] >= 2**31:
        raise MeshError("The mesh is too large for xatlas")
    triangle_corners = meshdata.polygon_triangles(meshdata.corner_coordinates(positions, corner_vert), face_start)
    if respect_seams and seams is not None and len(seams):
        vertex_of_corner, original = _split_along_seams(corner_vert, face_start, seams)
        vertices = _apart(positions, original, vertex_of_corner, corner_vert, face_start)
    else:
        vertex_of_corner, vertices = corner_vert, positions
    # xatlas works in single precision with tolerances in absolute units: it sees the mesh moved to the
    # origin and scaled to a unit size, so millimetres and kilometres give the same layout.
    low, high = meshdata.column_bounds(positions[corner_vert])
    size = float((high - low).max()) or 1.0
    vertices = (np.asarray(vertices, dtype=np.float64) - (low + high) / 2) / size
    triangles = vertex_of_corner[triangle_corners]
    corners = positions[corner_vert[triangle_corners]]
    doubled = np.linalg.norm(np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]), axis=1)
    if not (doubled > 0).any():
        raise MeshError("Every face of the mesh has zero area; there is nothing for xatlas to unwrap")
    return (np.ascontiguousarray(vertices, dtype=np.float32), np.ascontiguousarray(triangles, dtype=np.uint32),
            triangle_corners)


def _close_split_faces(corner_uv, triangle_uv, triangle_corners, chart_of_triangle, first_of_face,
                       face_of_triangle) -> int:
    """Give every polygon whose triangles xatlas put in different charts the chart of its first
    triangle: each later triangle keeps its own flattened shape from xatlas (``triangle_uv (t, 3, 2)``)
    and is laid by a rotation and scale onto the diagonal it shares with the triangles before it (its
    first two corners, see :func:`meshdata.polygon_triangles`), in place. ``returns`` the number of
    polygons closed this way."""
    split = chart_of_triangle != chart_of_triangle[first_of_face[face_of_triangle]]
    faces = meshdata.distinct(face_of_triangle[split])
    if faces.size == 0:
        return 0
    in_split = np.isin(face_of_triangle, faces)
    fan_index = np.arange(face_of_triangle.shape[0]) - first_of_face[face_of_triangle]
    # Position by position in the face (polygons have few corners): triangle j needs those before it placed.
    for step in range(1, int(fan_index[in_split].max(initial=0)) + 1):
        triangle = np.flatnonzero(in_split & (fan_index == step))
        shape = triangle_uv[triangle]  # corners 0, j + 1, j + 2 of the face, as xatlas flattened them
        start, end = corner_uv[triangle_corners[triangle, 0]], corner_uv[triangle_corners[triangle, 1]]
        want = (end[:, 0] - start[:, 0]) + 1j * (end[:, 1] - start[:, 1])
        have = (shape[:, 1, 0] - shape[:, 0, 0]) + 1j * (shape[:, 1, 1] - shape[:, 0, 1])
        turn = np.divide(want, have, out=np.ones_like(want), where=have != 0)
        far = (shape[:, 2, 0] - shape[:, 0, 0]) + 1j * (shape[:, 2, 1] - shape[:, 0, 1])
        placed = start[:, 0] + 1j * start[:, 1] + turn * far
        corner_uv[triangle_corners[triangle, 2], 0] = placed.real
        corner_uv[triangle_corners[triangle, 2], 1] = placed.imag
    return int(faces.size)


def _split_faces(chart_of_triangle, first_of_face, face_of_triangle) -> np.ndarray:
    """``(f,) bool``: polygons whose triangles xatlas put in more than one chart."""
    split = np.zeros(first_of_face.shape[0], dtype=bool)
    split[face_of_triangle[chart_of_triangle != chart_of_triangle[first_of_face[face_of_triangle]]]] = True
    return split


def _detach_faces(corner_uv, positions, corner_vert, face_start, faces) -> None:
    """Give each of ``faces`` its own island, drawn in its plane at the texel density it had, in place."""
    sizes = meshdata.face_sizes(face_start, corner_vert.shape[0]).astype(np.int64)
    counts = sizes[faces]
    corners = np.repeat(face_start[faces] - (np.cumsum(counts) - counts), counts) + np.arange(counts.sum())
    sub_start = np.cumsum(counts) - counts
    local = unfold.plane_coordinates(positions, corner_vert[corners], sub_start)
    before = np.abs(_shoelace(corner_uv[corners], sub_start))
    surface = np.abs(_shoelace(local, sub_start))
    scale = np.sqrt(np.divide(before, surface, out=np.zeros_like(before), where=surface > 0))
    corner_uv[corners] = local * np.repeat(scale, counts)[:, None]


def _shoelace(points, face_start) -> np.ndarray:
    """Signed area of each polygon of 2-D ``points (c, 2)``: ``returns (f,)``."""
    following = meshdata.next_corners(face_start, points.shape[0])
    return 0.5 * np.add.reduceat(points[:, 0] * points[following, 1] - points[following, 0] * points[:, 1],
                                 face_start)


def _move_islands(corner_uv, triangle_corners, island_of_triangle, faces, face_of_triangle, gap) -> None:
    """Take the UV islands that hold the ``faces`` (``(f,) bool``) out of the atlas and set them in a
    column beside it, then fit everything back into the unit square (one scale), in place. A polygon
    closed across a chart border reaches into a neighbouring chart; this keeps xatlas's packing for all
    the others. ``island_of_triangle (t,)`` labels the islands."""
    moving = meshdata.distinct(island_of_triangle[faces[face_of_triangle]])
    corner_island = np.full(corner_uv.shape[0], -1, dtype=np.int64)
    corner_island[triangle_corners.reshape(-1)] = np.repeat(island_of_triangle, 3)
    x = float(corner_uv[:, 0].max()) + gap
    y = 0.0
    column = 0.0
    chosen = np.flatnonzero(np.isin(corner_island, moving))
    chosen = chosen[np.argsort(corner_island[chosen], kind="stable")]
    bounds = np.searchsorted(corner_island[chosen], np.append(moving, moving[-1] + 1) if moving.size else [0])
    for index in range(moving.shape[0]):  # islands, not faces: a handful
        corners = chosen[bounds[index]:bounds[index + 1]]
        low = corner_uv[corners].min(axis=0)
        size = corner_uv[corners].max(axis=0) - low
        if y > 0 and y + size[1] > 1.0:
            x, y, column = x + column + gap, 0.0, 0.0
        corner_uv[corners] += np.array([x, y]) - low
        y += size[1] + gap
        column = max(column, float(size[0]))
    side = float(max(corner_uv.max(axis=0).max(), 1.0))
    corner_uv /= side


def unwrap(positions, corner_vert, face_start, seams=None, options: UnwrapOptions | None = None,
           progress=None, timeout=None) -> UnwrapResult:
    """Unwrap a polygon mesh with xatlas: ``returns`` :class:`UnwrapResult` (UVs per face corner).

    ``positions (n, 3)``, ``corner_vert (c,)``, ``face_start (f,)``; ``seams (k, 2)`` vertex pairs.
    """
    options = options or UnwrapOptions()
    options.check()
    corner_vert = np.asarray(corner_vert, dtype=np.int64)
    face_start = np.asarray(face_start, dtype=np.int64)
    n_face = face_start.shape[0]
    sizes = meshdata.face_sizes(face_start, corner_vert.shape[0]).astype(np.int64)
    face_of_triangle = np.repeat(np.arange(n_face), sizes - 2)
    first_of_face = np.cumsum(sizes - 2) - (sizes - 2)
    vertices, triangles, triangle_corners = prepare(positions, corner_vert, face_start, seams, options.respect_seams)
    best = None
    seconds = 0.0
    tries = 0
    # xatlas sometimes lays charts over each other; then it tries again with other settings (ATTEMPTS)
    # and keeps the first clean layout, or the one with the fewest flipped and overlapping faces.
    for change in ATTEMPTS[options.preset]:
        attempt = _attempt(positions, corner_vert, face_start, vertices, triangles, triangle_corners, options,
                           change, progress, timeout, first_of_face, face_of_triangle)
        seconds += attempt[-1]
        tries += 1
        if best is None or attempt[0] < best[0]:
            best = attempt
        if attempt[0] == 0 or seconds > RETRY_SECONDS:
            break
    problems, corner_uv, chart_of_face, charts, closed, utilization, _ = best
    return UnwrapResult(corner_uv, chart_of_face, charts, closed, utilization, seconds, tries, problems)


def _attempt(positions, corner_vert, face_start, vertices, triangles, triangle_corners, options, change, progress,
             timeout, first_of_face, face_of_triangle):
    """One xatlas run mapped back to corners: ``returns (problems, corner_uv, chart_of_face, charts,
    closed polygons, utilization, seconds)``; problems counts flipped and overlapping faces."""
    result = xatlas_adapter.run_isolated(vertices, triangles, dict(asdict(options), **(change or {})), progress,
                                         timeout)
    indices, uvs, mapping = result["indices"], result["uvs"], result["mapping"]
    if indices.shape != triangles.shape or not np.array_equal(mapping[indices], triangles.astype(np.int64)):
        raise MeshError("xatlas returned triangles that do not match the mesh; try Unfold instead")
    chart_of_triangle = result["chart_of_vertex"][indices[:, 0]]
    corner_uv = np.zeros((corner_vert.shape[0], 2))
    # Later triangles first, so that every corner keeps the UV of the first triangle it belongs to.
    corner_uv[triangle_corners[::-1].reshape(-1)] = uvs[indices[::-1].reshape(-1)]
    closed = _close_split_faces(corner_uv, uvs[indices], triangle_corners, chart_of_triangle, first_of_face,
                                face_of_triangle)
    # A closed polygon can reach a little past the atlas: fit the layout back into the unit square
    # (one scale for both axes, so nothing distorts).
    low = min(0.0, float(corner_uv.min()))
    high = max(1.0, float(corner_uv.max()))
    if low < 0.0 or high > 1.0:
        corner_uv -= low
        corner_uv /= high - low
    measured = distortion.measure(positions, corner_vert, face_start, corner_uv, triangles=triangle_corners)
    gap = options.padding / options.resolution
    if closed and measured.overlapping.any():
        # Islands are xatlas's charts, each closed polygon with the chart of its first triangle.
        island_of_face = chart_of_triangle[first_of_face]
        _move_islands(corner_uv, triangle_corners, island_of_face[face_of_triangle], measured.overlapping,
                      face_of_triangle, gap)
        measured = distortion.measure(positions, corner_vert, face_start, corner_uv, triangles=triangle_corners)
        # What still overlaps lies inside its own island: such polygons become islands of their own.
        split = _split_faces(chart_of_triangle, first_of_face, face_of_triangle)
        stuck = measured.overlapping & split
        if stuck.any():
            _detach_faces(corner_uv, positions, corner_vert, face_start, np.flatnonzero(stuck))
            island_of_face = island_of_face.copy()
            island_of_face[stuck] = island_of_face.max() + 1 + np.arange(np.count_nonzero(stuck))
            _move_islands(corner_uv, triangle_corners, island_of_face[face_of_triangle], stuck, face_of_triangle, gap)
            measured = distortion.measure(positions, corner_vert, face_start, corner_uv, triangles=triangle_corners)
    problems = int(np.count_nonzero(measured.flipped | measured.overlapping | measured.degenerate))
    return (problems, corner_uv, chart_of_triangle[first_of_face], int(result["charts"]), closed,
            float(result["utilization"]), float(result["seconds"]))
