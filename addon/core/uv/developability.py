# SPDX-License-Identifier: GPL-3.0-or-later
"""Can the surface be unrolled into the plane? Angle defects (discrete Gaussian curvature) and verdicts.

A surface unrolls without distortion exactly where its Gaussian curvature is zero. On a polygon mesh the
curvature sits at the vertices: the angle defect ``2 pi - sum of the corner angles`` at an interior
vertex (positive on a sphere, negative at a saddle, zero on a cylinder or a cone away from its apex). At a
boundary vertex ``pi - sum`` is the boundary's turning (geodesic curvature) and says nothing about
developability, so boundary vertices are reported apart.

An *island* is a set of faces connected across edges that are neither boundary, non-manifold nor
marked as seams; a vertex on such an edge is a boundary vertex of its island. Each island gets a
verdict: **flat** (no curved interior vertex: it unrolls as it is, cut only where its topology needs
it), **cone points** (curvature only at isolated vertices, like a cone's apex or the corners of a
subdivided box: it unrolls once a cut runs through each), or **curved** (curvature spread over the
surface, like a sphere or a torus: every unrolling distorts or overlaps).
"""

from dataclasses import dataclass, field

import numpy as np

from .. import meshdata

__all__ = ["corner_angles", "Island", "Report", "analyse"]

# Angle defects below this (radians) are flat: 1e-4 rad is 0.006 degrees, far above float rounding.
DEFAULT_TOLERANCE = 1e-4
# An island whose interior defects add up to more than this (radians; a sphere's add up to 4 pi) is curved
# even when every vertex is below the tolerance: rounding noise of either sign cancels far below it.
SPREAD_CURVATURE = 0.5
WORST_LISTED = 10
# (island, vertex) keys are numbered through a table of every possible key when there are at most this
# many per corner (plus DENSE_KEYS): no sort; past that, by np.unique.
DENSE_KEYS_PER_CORNER = 8
DENSE_KEYS = 1 << 20


def corner_angles(positions, corner_vert, face_start) -> np.ndarray:
    """The interior angle of each polygon at each corner, between the edges to the previous and the next
    corner: ``returns (c,) float64`` radians (0 where an edge has no length)."""
    positions = np.asarray(positions, dtype=np.float64)
    corner_vert = np.asarray(corner_vert, dtype=np.int64)
    n = corner_vert.shape[0]
    following = meshdata.next_corners(face_start, n)
    previous = np.empty_like(following)
    previous[following] = np.arange(n)
    angles = np.empty(n)
    columns = [np.ascontiguousarray(positions[:, k]) for k in range(3)]
    for first in range(0, n, CORNER_CHUNK):  # component by component, in cache-sized chunks
        part = slice(first, first + CORNER_CHUNK)
        here, after, before = corner_vert[part], corner_vert[following[part]], corner_vert[previous[part]]
        to_next = [c[after] - c[here] for c in columns]
        to_previous = [c[before] - c[here] for c in columns]
        cx = to_next[1] * to_previous[2] - to_next[2] * to_previous[1]
        cy = to_next[2] * to_previous[0] - to_next[0] * to_previous[2]
        cz = to_next[0] * to_previous[1] - to_next[1] * to_previous[0]
        dot = to_next[0] * to_previous[0] + to_next[1] * to_previous[1] + to_next[2] * to_previous[2]
        angles[part] = np.arctan2(np.sqrt(cx * cx + cy * cy + cz * cz), dot)  # in [0, pi]; exact at 90, 180
    return angles


# Corners whose angles are found at a time.
CORNER_CHUNK = 1 << 16


@dataclass
class Island:
    """One island's verdict: ``kind`` is 'FLAT', 'CONE_POINTS' or 'CURVED'."""

    index: int
    faces: int
    kind: str
    max_defect: float                 # the largest |defect| of an interior vertex (radians)
    total_curvature: float            # sum of interior defects (2 pi times the Euler characteristic if closed)
    positive: int                     # curved interior vertices with positive defect
    negative: int                     # ... and with negative defect
    worst: list = field(default_factory=list)  # [(vertex, defect)], largest |defect| first

    @property
    def developable(self) -> bool:
        return self.kind == "FLAT"

    @property
    def unrolls(self) -> bool:
        """Flat, or flat once cut through a few isolated cone points."""
        return self.kind in ("FLAT", "CONE_POINTS")

    @property
    def sign(self) -> str:
        """'POSITIVE' (sphere-like), 'NEGATIVE' (saddle-like), 'MIXED' (a torus) or 'ZERO'."""
        if self.positive and self.negative:
            return "MIXED"
        return "POSITIVE" if self.positive else "NEGATIVE" if self.negative else "ZERO"


@dataclass
class Report:
    """Developability of a whole mesh: per-vertex arrays and one :class:`Island` per island.

    ``defect (n,) float64``: angle defect of every vertex over all its faces (``nan`` for a vertex no
    face uses); ``boundary (n,) bool``: on a boundary, seam or non-manifold edge; ``curved (n,) bool``:
    interior with ``|defect| > tolerance``; ``island_of_face (f,) int64``.
    """

    defect: np.ndarray
    boundary: np.ndarray
    curved: np.ndarray
    island_of_face: np.ndarray
    islands: list
    tolerance: float
    non_manifold_edges: int
    loose_vertices: int

    @property
    def developable(self) -> bool:
        return all(island.developable for island in self.islands)

    @property
    def unrolls(self) -> bool:
        return all(island.unrolls for island in self.islands)

    @property
    def kind(self) -> str:
        kinds = {island.kind for island in self.islands}
        return "CURVED" if "CURVED" in kinds else "CONE_POINTS" if "CONE_POINTS" in kinds else "FLAT"

    def describe(self) -> str:
        curved = int(np.count_nonzero(self.curved))
        if self.kind == "FLAT":
            text = "developable: every interior vertex is flat"
        elif self.kind == "CONE_POINTS":
            text = f"developable once cut through {curved} cone point{'s' if curved != 1 else ''}"
        else:
            worst = max(self.islands, key=lambda island: island.max_defect)
            text = (f"not developable: {curved} curved vertices, curvature {worst.sign.lower()}, "
                    f"largest angle defect {np.degrees(worst.max_defect):.2f} degrees")
        text += f" ({len(self.islands)} island{'s' if len(self.islands) != 1 else ''})"
        if self.non_manifold_edges:
            text += f"; {self.non_manifold_edges} non-manifold edges treated as cuts"
        return text


def analyse(positions, corner_vert, face_start, seams=None, tolerance: float = DEFAULT_TOLERANCE,
            mesh_edges=None) -> Report:
    """Angle defects and verdicts for a polygon mesh (``positions (n, 3)``, ``corner_vert (c,)``,
    ``face_start (f,)``); ``seams``: optional ``(k, 2)`` vertex pairs of edges that are cut;
    ``mesh_edges``: the mesh's :class:`meshdata.Edges` when the caller has them.

    ``returns`` :class:`Report`.
    """
    positions = np.asarray(positions, dtype=np.float64)
    corner_vert = np.asarray(corner_vert, dtype=np.int64)
    face_start = np.asarray(face_start, dtype=np.int64)
    n_vert, n_corner, n_face = positions.shape[0], corner_vert.shape[0], face_start.shape[0]
    angles = corner_angles(positions, corner_vert, face_start)
    if mesh_edges is None:
        mesh_edges = meshdata.edges(corner_vert, face_start)
    cut = mesh_edges.faces != 2
    if seams is not None and len(seams):
        found = mesh_edges.lookup(seams)
        cut[found[found >= 0]] = True
    face_of_corner = np.repeat(np.arange(n_face), meshdata.face_sizes(face_start, n_corner))
    # Islands: faces joined across the edges that are not cut (each has exactly two face sides).
    side_first, side_last = mesh_edges.side_corners()
    joined = np.flatnonzero(~cut)
    island_of_face = meshdata.pair_components(face_of_corner[side_first[joined]], face_of_corner[side_last[joined]],
                                              n_face)

    # Angle sums per (island, vertex): a vertex shared by two islands is a boundary vertex of each.
    key = island_of_face[face_of_corner] * n_vert + corner_vert
    n_key = (int(island_of_face.max()) + 1 if n_face else 0) * n_vert
    if n_key <= DENSE_KEYS_PER_CORNER * n_corner + DENSE_KEYS:  # a table of every key: no sort
        present = np.zeros(n_key, dtype=bool)
        present[key] = True
        pair = np.flatnonzero(present)
        pair_of_corner = (np.cumsum(present) - 1)[key]
    else:
        pair, pair_of_corner = np.unique(key, return_inverse=True)
        pair_of_corner = pair_of_corner.reshape(-1)
    angle_sum = np.bincount(pair_of_corner, weights=angles, minlength=pair.shape[0])
    on_cut = np.zeros(pair.shape[0], dtype=bool)
    cut_corner = cut[mesh_edges.corner_edge]
    on_cut[pair_of_corner[cut_corner]] = True
    on_cut[pair_of_corner[mesh_edges.next_corner[cut_corner]]] = True
    pair_vertex, pair_island = pair % n_vert, pair // n_vert
    pair_defect = np.where(on_cut, np.pi, 2 * np.pi) - angle_sum

    defect = np.full(n_vert, np.nan)
    total_sum = np.bincount(corner_vert, weights=angles, minlength=n_vert)
    used = np.bincount(corner_vert, minlength=n_vert) > 0
    boundary = np.zeros(n_vert, dtype=bool)
    boundary[pair_vertex[on_cut]] = True
    defect[used] = np.where(boundary, np.pi, 2 * np.pi)[used] - total_sum[used]
    interior_pair = ~on_cut
    curved_pair = interior_pair & (np.abs(pair_defect) > tolerance)
    curved = np.zeros(n_vert, dtype=bool)
    curved[pair_vertex[curved_pair]] = True

    isolated = _isolated(curved, mesh_edges.vertices)
    islands = []
    n_islands = int(island_of_face.max()) + 1 if n_face else 0
    faces_per_island = np.bincount(island_of_face, minlength=n_islands)
    order = np.argsort(pair_island, kind="stable")
    bounds = np.searchsorted(pair_island[order], np.arange(n_islands + 1))
    for index in range(n_islands):
        members = order[bounds[index]:bounds[index + 1]]
        inner = members[interior_pair[members]]
        values = pair_defect[inner]
        bent = inner[curved_pair[inner]]
        if bent.size == 0 and abs(float(values.sum())) > SPREAD_CURVATURE:
            # Curvature spread too thin for any one vertex to show it (a sphere of millions of faces): the
            # defects add up (Gauss-Bonnet) where rounding noise, of either sign, cancels.
            bent = inner[np.sign(pair_defect[inner]) == np.sign(values.sum())]
            curved[pair_vertex[bent]] = True
            kind = "CURVED"
        elif bent.size == 0:
            kind = "FLAT"
        elif isolated[pair_vertex[bent]].all():
            kind = "CONE_POINTS"
        else:
            kind = "CURVED"
        ranked = bent[np.argsort(-np.abs(pair_defect[bent]), kind="stable")][:WORST_LISTED]
        islands.append(Island(
            index, int(faces_per_island[index]), kind, float(np.abs(values).max()) if values.size else 0.0,
            float(values.sum()), int(np.count_nonzero(pair_defect[bent] > 0)),
            int(np.count_nonzero(pair_defect[bent] < 0)),
            [(int(pair_vertex[i]), float(pair_defect[i])) for i in ranked]))
    return Report(defect, boundary, curved, island_of_face, islands, float(tolerance),
                  int(np.count_nonzero(mesh_edges.faces > 2)), int(np.count_nonzero(~used)))


def _isolated(curved, edge_vertices) -> np.ndarray:
    """``(n,) bool``: curved vertices none of whose edge neighbours is curved."""
    a, b = edge_vertices[:, 0], edge_vertices[:, 1]
    touching = np.zeros_like(curved)
    both = curved[a] & curved[b]
    touching[a[both]] = True
    touching[b[both]] = True
    return curved & ~touching
