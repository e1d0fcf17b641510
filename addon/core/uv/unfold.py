# SPDX-License-Identifier: GPL-3.0-or-later
"""Isometric unfolding: lay the faces into the plane one by one across shared edges, keeping every length.

Each face is first drawn in its own plane (an orthonormal frame from its Newell normal and its first
edge, which keeps planar faces exactly isometric and counter-clockwise). A walk over the faces, across
edges that are manifold and not marked as seams, then places every face by the rigid motion that lays its
shared edge onto the parent's copy of that edge. Quads go first in straight strips — a spine from the
root across its most upright edges (round a cylinder), then ribs from every spine face — so that on a
grid the cuts run straight (one vertical seam down a tube, not a zigzag); the rest follows breadth first.
Every step is vectorised: all faces at the same step are placed at once. Edges the walk does not cross
are cuts; where the surface is flat around them their two sides land on each other and are welded, so
only the cuts the surface needs (the seam of a tube, the edges of a box's net) remain seams in UV.

Each island (a connected part of the walk) starts at its largest face, turned so that the object's +Z
runs up the UV's +v where that face is not horizontal; islands are then set side by side in rows.
"""

from dataclasses import dataclass

import numpy as np

from .. import meshdata
from ..errors import MeshError
from . import distortion

__all__ = ["Unfolding", "plane_coordinates", "unfold", "mapping_corners"]

# Corners of the same vertex whose unfolded positions differ by less than this share of the layout's
# size are one UV point (flat cuts close up exactly; a single-precision mesh unfolds with rounding of about
# a ten-millionth of its size, which faces laid from different sides do not share).
WELD_SHARE = 1e-6
# Space between islands, as a share of the largest island's size.
ISLAND_GAP = 0.02


@dataclass
class Unfolding:
    """``corner_xy (c, 2) float64``: unrolled coordinates in object units; ``island_of_face (f,) int64``;
    ``layers``: the depth of the deepest walk; ``cut_edges``: edges the walk did not cross whose sides did
    not land on each other (UV seams)."""

    corner_xy: np.ndarray
    island_of_face: np.ndarray
    layers: int
    cut_edges: int

    @property
    def islands(self) -> int:
        return int(self.island_of_face.max()) + 1 if self.island_of_face.size else 0


def _local_frames(positions, corner_vert, face_start, sizes, normals=None):
    """Every corner's coordinates in its face's plane: ``returns (c, 2) float64``, and the frames' origins
    ``(f, 3)`` and axes ``(f, 3)`` x2. ``normals (f, 3)``: the unit face normals, when known."""
    if normals is None:
        normals = meshdata.newell_normals(positions, corner_vert, face_start, np.float64)
    first = positions[corner_vert[face_start]]
    second = positions[corner_vert[face_start + 1]]
    axis_u = second - first
    axis_u -= normals * np.einsum("ij,ij->i", axis_u, normals)[:, None]
    length = np.linalg.norm(axis_u, axis=1, keepdims=True)
    np.divide(axis_u, length, out=axis_u, where=length > 0)
    axis_v = np.cross(normals, axis_u)
    face_of = np.repeat(np.arange(face_start.shape[0]), sizes)
    relative = positions[corner_vert] - first[face_of]
    local = np.stack([np.einsum("ij,ij->i", relative, axis_u[face_of]),
                      np.einsum("ij,ij->i", relative, axis_v[face_of])], axis=1)
    return local, normals, axis_u, axis_v


def plane_coordinates(positions, corner_vert, face_start) -> np.ndarray:
    """Each polygon drawn in its own plane, counter-clockwise: ``returns (c, 2) float64`` (isometric for
    planar polygons)."""
    positions = np.asarray(positions, dtype=np.float64)
    corner_vert = np.asarray(corner_vert, dtype=np.int64)
    face_start = np.asarray(face_start, dtype=np.int64)
    sizes = meshdata.face_sizes(face_start, corner_vert.shape[0]).astype(np.int64)
    return _local_frames(positions, corner_vert, face_start, sizes)[0]


def _half_links(mesh_edges, link_edge, face_of):
    """Both directions of every crossable edge: ``returns (source face, target face, source corner, target
    corner)`` arrays sorted by source face. ``link_edge (e,) bool`` marks the edges the walk may cross
    (each has exactly two corners)."""
    first, second = (corners[link_edge] for corners in mesh_edges.side_corners())
    source = np.concatenate([face_of[first], face_of[second]])
    target = np.concatenate([face_of[second], face_of[first]])
    source_corner = np.concatenate([first, second])
    target_corner = np.concatenate([second, first])
    order = np.argsort(source, kind="stable")
    return source[order], target[order], source_corner[order], target_corner[order]


def unfold(positions, corner_vert, face_start, seams=None, mesh_edges=None) -> Unfolding:
    """Unroll a polygon mesh (``positions (n, 3)``, ``corner_vert (c,)``, ``face_start (f,)``) into the
    plane; ``seams``: optional ``(k, 2)`` vertex pairs the walk must not cross; ``mesh_edges``: the mesh's
    :class:`meshdata.Edges` when the caller has them. ``returns`` :class:`Unfolding`.
    """
    positions = np.asarray(positions, dtype=np.float64)
    corner_vert = np.asarray(corner_vert, dtype=np.int64)
    face_start = np.asarray(face_start, dtype=np.int64)
    n_face, n_corner = face_start.shape[0], corner_vert.shape[0]
    if n_face == 0:
        raise MeshError("The mesh has no faces to unfold")
    sizes = meshdata.face_sizes(face_start, n_corner).astype(np.int64)
    face_of = np.repeat(np.arange(n_face), sizes)
    vectors = meshdata.area_vectors(meshdata.corner_coordinates(positions, corner_vert), face_start)
    area = 0.5 * np.sqrt(np.einsum("ij,ij->i", vectors, vectors))
    normals = np.divide(vectors, 2 * area[:, None], out=np.zeros_like(vectors), where=area[:, None] > 0)
    local, normals, axis_u, axis_v = _local_frames(positions, corner_vert, face_start, sizes, normals)
    if mesh_edges is None:
        mesh_edges = meshdata.edges(corner_vert, face_start)
    crossable = mesh_edges.faces == 2
    if seams is not None and len(seams):
        found = mesh_edges.lookup(seams)
        crossable[found[found >= 0]] = False
    source, target, source_corner, target_corner = _half_links(mesh_edges, crossable, face_of)
    following = mesh_edges.next_corner

    uv = np.zeros((n_corner, 2))
    placed = np.zeros(n_face, dtype=bool)
    island = np.full(n_face, -1, dtype=np.int64)
    components = meshdata.linked_components(
        np.concatenate([source, target]), np.concatenate([mesh_edges.corner_edge[source_corner]] * 2), n_face)
    # Roots: the largest face of each component (the smallest index among equals).
    order = np.lexsort((np.arange(n_face), -area, components))
    roots = order[np.r_[True, components[order][1:] != components[order][:-1]]]
    _place_roots(uv, local, roots, normals, axis_u, axis_v, face_start, sizes)
    placed[roots] = True
    island[roots] = np.arange(roots.shape[0])
    walk = _Walk(uv, local, corner_vert, following, face_start, sizes, source, target, source_corner,
                 target_corner, placed, island)
    # Quad strips first, so that the cuts of a grid run straight: a spine from each root across the edges
    # that run most nearly up (so the spine goes round a cylinder), then ribs from every spine face.
    quad_root = roots[sizes[roots] == 4]
    spine_exit = _upright_corners(positions, corner_vert, face_start, quad_root, normals)
    spine, spine_entry = walk.straight(np.concatenate([quad_root, quad_root]),
                                       np.concatenate([spine_exit, _turn(spine_exit, face_start, quad_root, 2)]))
    rib_faces = np.concatenate([quad_root, spine])
    rib_from = np.concatenate([spine_exit, spine_entry])
    walk.straight(np.concatenate([rib_faces, rib_faces]), np.concatenate(
        [_turn(rib_from, face_start, rib_faces, 1), _turn(rib_from, face_start, rib_faces, 3)]))
    # Then breadth first from everything placed, for the rest (triangles, n-gons, irregular regions).
    frontier = np.flatnonzero(placed)
    layers = walk.layers
    link_start = np.searchsorted(source, np.arange(n_face + 1))
    while frontier.size:
        counts = link_start[frontier + 1] - link_start[frontier]
        links = np.repeat(link_start[frontier] - (np.cumsum(counts) - counts), counts) + np.arange(counts.sum())
        links = links[~placed[target[links]]]
        if links.size == 0:
            break
        # A face reached from several parents takes the first (lowest link index: deterministic).
        new_faces, first = np.unique(target[links], return_index=True)
        walk.place(links[first], new_faces)
        frontier = new_faces
        layers += 1
    _arrange_islands(uv, island, face_of, roots.shape[0])
    cuts = _weld(uv, corner_vert, face_start)
    return Unfolding(uv, island, layers, cuts)


def _turn(corner, face_start, faces, steps):
    """The corner ``steps`` places on from ``corner`` around its quad ``faces``: ``(k,) int64``."""
    first = face_start[faces]
    return first + (corner - first + steps) % 4


def _upright_corners(positions, corner_vert, face_start, quads, normals):
    """For each quad, the corner whose edge runs most nearly along the object's +Z (or +Y for a quad
    facing up or down): crossing it and its opposite edge walks round a cylinder, not up it."""
    up = np.tile([0.0, 0.0, 1.0], (quads.shape[0], 1))
    up[np.abs(normals[quads, 2]) > 0.999] = [0.0, 1.0, 0.0]
    first = face_start[quads]
    best = np.zeros(quads.shape[0])
    chosen = first.copy()
    for k in range(2):  # edges k and k + 2 are opposite
        start, end = positions[corner_vert[first + k]], positions[corner_vert[first + k + 1]]
        direction = end - start
        length = np.linalg.norm(direction, axis=1)
        along = np.abs(np.einsum("ij,ij->i", direction, up)) / np.where(length > 0, length, 1.0)
        better = along > best + 1e-12
        chosen = np.where(better, first + k, chosen)
        best = np.where(better, along, best)
    return chosen


class _Walk:
    """Placing faces across links (see :func:`_place_children`), and walking quad strips straight on."""

    def __init__(self, uv, local, corner_vert, following, face_start, sizes, source, target, source_corner,
                 target_corner, placed, island):
        self.uv, self.local, self.corner_vert, self.following = uv, local, corner_vert, following
        self.face_start, self.sizes = face_start, sizes
        self.source, self.target = source, target
        self.source_corner, self.target_corner = source_corner, target_corner
        self.placed, self.island = placed, island
        self.link_of_corner = np.full(corner_vert.shape[0], -1, dtype=np.int64)
        self.link_of_corner[source_corner] = np.arange(source.shape[0])
        self.layers = 0

    def place(self, links, faces):
        _place_children(self.uv, self.local, self.corner_vert, self.following, self.source_corner[links],
                        self.target_corner[links], faces, self.face_start, self.sizes)
        self.placed[faces] = True
        self.island[faces] = self.island[self.source[links]]

    def straight(self, faces, exits):
        """From each quad in ``faces`` out through the edge at corner ``exits``, on through the opposite
        edge of every quad reached, until a boundary, a placed face or a face that is not a quad.
        ``returns (faces placed, the corner each was entered by)``."""
        reached, entered = [], []
        while faces.size:
            links = self.link_of_corner[exits]
            keep = links >= 0
            links = links[keep]
            keep = ~self.placed[self.target[links]]
            links = links[keep]
            if links.size == 0:
                break
            new_faces, first = np.unique(self.target[links], return_index=True)
            links = links[first]
            self.place(links, new_faces)
            self.layers += 1
            entry = self.target_corner[links]
            reached.append(new_faces)
            entered.append(entry)
            quad = self.sizes[new_faces] == 4
            faces, exits = new_faces[quad], _turn(entry[quad], self.face_start, new_faces[quad], 2)
        if not reached:
            empty = np.zeros(0, dtype=np.int64)
            return empty, empty
        return np.concatenate(reached), np.concatenate(entered)


def _place_roots(uv, local, roots, normals, axis_u, axis_v, face_start, sizes):
    """Put each root face down turned so that the object's +Z (+Y for a horizontal face) runs up +v."""
    up = np.tile([0.0, 0.0, 1.0], (roots.shape[0], 1))
    up[np.abs(normals[roots, 2]) > 0.999] = [0.0, 1.0, 0.0]
    a = np.einsum("ij,ij->i", up, axis_u[roots])
    b = np.einsum("ij,ij->i", up, axis_v[roots])
    # The turn that takes the in-plane direction (a, b) to (0, 1).
    turn = np.exp(1j * (np.pi / 2 - np.arctan2(b, a)))
    corners = mapping_corners(face_start, sizes, roots)
    owner = np.repeat(np.arange(roots.shape[0]), sizes[roots])
    placed = turn[owner] * (local[corners, 0] + 1j * local[corners, 1])
    uv[corners, 0] = placed.real
    uv[corners, 1] = placed.imag


def mapping_corners(face_start, sizes, faces) -> np.ndarray:
    """The corner indices of the given faces, face after face: ``returns (k,) int64``."""
    counts = sizes[faces]
    first = face_start[faces]
    return np.repeat(first - (np.cumsum(counts) - counts), counts) + np.arange(counts.sum())


def _place_children(uv, local, corner_vert, following, parent_corner, child_corner, faces, face_start, sizes):
    """Lay each face in ``faces`` onto its parent across the shared edge (vectorised over the layer).

    The parent's corner ``parent_corner`` runs from vertex A to vertex B (its next corner); the child's
    ``child_corner`` runs along the same edge, from B to A when both faces wind the same way (then a
    rotation lays it down) or from A to B when they do not (then the child is mirrored first, so that its
    UVs still wind like the parent's).
    """
    a_uv, b_uv = uv[parent_corner], uv[following[parent_corner]]
    vertex_a = corner_vert[parent_corner]
    child_next = following[child_corner]
    consistent = corner_vert[child_next] == vertex_a
    corner_a = np.where(consistent, child_next, child_corner)
    corner_b = np.where(consistent, child_corner, child_next)
    mirror = np.where(consistent, 1.0, -1.0)
    la = local[corner_a] * np.stack([np.ones_like(mirror), mirror], axis=1)
    lb = local[corner_b] * np.stack([np.ones_like(mirror), mirror], axis=1)
    # Complex numbers: the turn that maps the child's edge direction onto the parent's.
    want = (a_uv[:, 0] - b_uv[:, 0]) + 1j * (a_uv[:, 1] - b_uv[:, 1])
    have = (la[:, 0] - lb[:, 0]) + 1j * (la[:, 1] - lb[:, 1])
    turn = np.ones_like(want)
    np.divide(want, have, out=turn, where=have != 0)
    modulus = np.abs(turn)
    np.divide(turn, modulus, out=turn, where=modulus > 0)
    corners = mapping_corners(face_start, sizes, faces)
    owner = np.repeat(np.arange(faces.shape[0]), sizes[faces])
    point = local[corners, 0] + 1j * local[corners, 1] * mirror[owner]
    placed = (b_uv[owner, 0] + 1j * b_uv[owner, 1]) + turn[owner] * (point - (lb[owner, 0] + 1j * lb[owner, 1]))
    uv[corners, 0] = placed.real
    uv[corners, 1] = placed.imag
    # The shared corners take the parent's values exactly, so the edge is watertight bit for bit.
    uv[corner_a] = a_uv
    uv[corner_b] = b_uv


def _arrange_islands(uv, island, face_of, n_islands):
    """Move the islands into rows, tallest first, each starting at the origin of its own box."""
    corner_island = island[face_of]
    low = np.full((n_islands, 2), np.inf)
    high = np.full((n_islands, 2), -np.inf)
    np.minimum.at(low, corner_island, uv)
    np.maximum.at(high, corner_island, uv)
    size = high - low
    gap = ISLAND_GAP * float(size.max()) if n_islands > 1 else 0.0
    row_width = max(float(np.sqrt((size[:, 0] * size[:, 1]).sum())) * 1.3, float(size[:, 0].max()))
    offset = np.zeros((n_islands, 2))
    x = y = row_height = 0.0
    for index in np.lexsort((np.arange(n_islands), -size[:, 1])):  # islands, not faces: few
        if x > 0 and x + size[index, 0] > row_width:
            x, y, row_height = 0.0, y + row_height + gap, 0.0
        offset[index] = (x, y)
        x += size[index, 0] + gap
        row_height = max(row_height, size[index, 1])
    uv += (offset - low)[corner_island]


def _weld(uv, corner_vert, face_start) -> int:
    """Snap the corners of each vertex that landed on the same point (up to rounding: :data:`WELD_SHARE`
    of the layout's size) to one value, exactly, so that the layout's faces share their UV points;
    ``returns`` the number of edges the walk did not cross whose two sides still differ (the layout's
    seams)."""
    if uv.size:
        low, high = meshdata.column_bounds(uv)
        size = float((high - low).max())
    else:
        size = 0.0
    step = max(size * WELD_SHARE, np.finfo(np.float64).tiny)
    # The corners of each vertex in order of u, then v: those that landed together end up next to each
    # other, and runs of them that lie within a step are one point.
    order = np.lexsort((uv[:, 1], uv[:, 0], corner_vert))
    a, b = order[:-1], order[1:]
    close = (corner_vert[a] == corner_vert[b]) & (np.abs(uv[a] - uv[b]) <= step).all(axis=1)
    if close.any():
        group = meshdata.pair_components(a[close], b[close], uv.shape[0])
        first = np.full(int(group.max()) + 1, uv.shape[0], dtype=np.int64)
        reverse = np.arange(uv.shape[0])[::-1]
        first[group[reverse]] = reverse  # the lowest corner index of each point
        uv[:] = uv[first[group]]
    return int(np.count_nonzero(distortion.seam_edges(corner_vert, face_start, uv)[1]))
