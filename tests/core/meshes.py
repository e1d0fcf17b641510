# SPDX-License-Identifier: GPL-3.0-or-later
"""Small meshes built with NumPy alone, so the core tier needs no Blender.

Every face winds counter-clockwise seen from outside (outward normals), as Blender's primitives do.
"""

import numpy as np

from addon.core import shapes
from addon.core.meshdata import MeshArrays


def _mesh(positions, faces, name):
    sizes = np.array([len(face) for face in faces], dtype=np.int32)
    face_start = (np.cumsum(sizes) - sizes).astype(np.int32)
    corner_vert = np.concatenate([np.asarray(face, dtype=np.int32) for face in faces])
    return MeshArrays(np.asarray(positions, dtype=np.float64), corner_vert, face_start, name=name)


def uv_sphere(segments=16, rings=8, radius=1.0):
    """A UV sphere with one vertex at each pole and triangle fans around them."""
    return shapes.uv_sphere(segments, rings, radius)


def icosphere():
    """An icosahedron with vertices exactly at the poles (0, 0, +-1), like Blender's icosphere."""
    z = 1 / np.sqrt(5)
    r = 2 / np.sqrt(5)
    positions = [[0.0, 0.0, 1.0]]
    positions += [[r * np.cos(2 * np.pi * k / 5), r * np.sin(2 * np.pi * k / 5), z] for k in range(5)]
    positions += [[r * np.cos(2 * np.pi * (k + 0.5) / 5), r * np.sin(2 * np.pi * (k + 0.5) / 5), -z]
                  for k in range(5)]
    positions.append([0.0, 0.0, -1.0])
    faces = []
    for k in range(5):
        upper, upper_next = 1 + k, 1 + (k + 1) % 5
        lower, lower_next = 6 + k, 6 + (k + 1) % 5
        faces.append([0, upper, upper_next])
        faces.append([upper, lower, upper_next])
        faces.append([upper_next, lower, lower_next])
        faces.append([11, lower_next, lower])
    return _mesh(positions, faces, "Icosphere")


def capped_cylinder(segments=16, radius=1.0, height=2.0):
    """A cylinder standing on the origin along +Z with one n-gon cap at each end."""
    angles = 2 * np.pi * np.arange(segments) / segments
    ring = np.stack([radius * np.cos(angles), radius * np.sin(angles)], axis=1)
    positions = np.concatenate(
        [np.column_stack([ring, np.zeros(segments)]), np.column_stack([ring, np.full(segments, height)])]
    )
    faces = [[s, (s + 1) % segments, segments + (s + 1) % segments, segments + s] for s in range(segments)]
    faces.append(list(range(segments - 1, -1, -1)))  # bottom, facing -Z
    faces.append(list(range(segments, 2 * segments)))  # top, facing +Z
    return _mesh(positions, faces, "Cylinder")


def torus(major_segments=24, minor_segments=12, major_radius=1.0, minor_radius=0.25):
    """A torus about the Z axis."""
    positions = []
    for i in range(major_segments):
        theta = 2 * np.pi * i / major_segments
        for j in range(minor_segments):
            phi = 2 * np.pi * j / minor_segments
            distance = major_radius + minor_radius * np.cos(phi)
            positions.append([distance * np.cos(theta), distance * np.sin(theta), minor_radius * np.sin(phi)])

    def vertex(i, j):
        return (i % major_segments) * minor_segments + j % minor_segments

    faces = [[vertex(i, j), vertex(i + 1, j), vertex(i + 1, j + 1), vertex(i, j + 1)]
             for i in range(major_segments) for j in range(minor_segments)]
    return _mesh(positions, faces, "Torus")


def tube(segments=16, rows=4, radius=1.0, height=2.0):
    """A cylinder's side alone (open at both ends), ``rows`` bands of quads standing on the origin."""
    angles = 2 * np.pi * np.arange(segments) / segments
    positions = [[radius * np.cos(a), radius * np.sin(a), height * r / rows] for r in range(rows + 1) for a in angles]
    faces = [[r * segments + s, r * segments + (s + 1) % segments, (r + 1) * segments + (s + 1) % segments,
              (r + 1) * segments + s] for r in range(rows) for s in range(segments)]
    return _mesh(positions, faces, "Tube")


def cone(segments=24, rows=3, radius=1.0, height=1.5, apex=True):
    """A cone's side, apex up on +Z (a fan of triangles at the apex; without it, a truncated cone)."""
    angles = 2 * np.pi * np.arange(segments) / segments
    rows_of = range(rows)
    positions = [[radius * (1 - r / rows) * np.cos(a), radius * (1 - r / rows) * np.sin(a), height * r / rows]
                 for r in rows_of for a in angles]
    faces = [[r * segments + s, r * segments + (s + 1) % segments, (r + 1) * segments + (s + 1) % segments,
              (r + 1) * segments + s] for r in range(rows - 1) for s in range(segments)]
    if apex:
        positions.append([0.0, 0.0, height])
        top = (rows - 1) * segments
        faces += [[top + s, top + (s + 1) % segments, len(positions) - 1] for s in range(segments)]
    return _mesh(positions, faces, "Cone")


def box(divisions=1, size=(2.0, 1.0, 0.5)):
    """A closed box centred on the origin, each side a grid of ``divisions`` x ``divisions`` quads."""
    n = divisions
    grid = np.linspace(-1.0, 1.0, n + 1)
    positions, faces, index = [], [], {}

    def vertex(point):
        key = tuple(np.round(point, 9))
        if key not in index:
            index[key] = len(positions)
            positions.append(point)
        return index[key]

    half = np.asarray(size) / 2
    for axis in range(3):
        for sign in (-1.0, 1.0):
            u_axis, v_axis = (axis + 1) % 3, (axis + 2) % 3
            if sign < 0:
                u_axis, v_axis = v_axis, u_axis  # keep the winding counter-clockwise seen from outside
            for i in range(n):
                for j in range(n):
                    corners = []
                    for di, dj in ((0, 0), (1, 0), (1, 1), (0, 1)):
                        point = np.zeros(3)
                        point[axis] = sign
                        point[u_axis], point[v_axis] = grid[i + di], grid[j + dj]
                        corners.append(vertex(point * half))
                    faces.append(corners)
    return _mesh(positions, faces, "Box")


def signed_uv_area(corner_uv, face_start):
    """Signed area of each face in UV space (shoelace formula): ``returns (f,) float64``."""
    uv = np.asarray(corner_uv, dtype=np.float64)
    n = uv.shape[0]
    sizes = np.diff(np.append(face_start, n))
    following = np.arange(1, n + 1)
    following[face_start + sizes - 1] = face_start
    cross = uv[:, 0] * uv[following, 1] - uv[following, 0] * uv[:, 1]
    return 0.5 * np.add.reduceat(cross, face_start)


def cap_faces(mesh):
    """Faces whose normal is along Z."""
    return np.abs(mesh.normals()[:, 2]) > 0.98


def rotated_half_turn(mesh):
    """The same mesh turned 180 degrees about Z (its cylindrical and spherical u shift by exactly 0.5)."""
    positions = mesh.positions * np.array([-1.0, -1.0, 1.0])
    return MeshArrays(positions, mesh.corner_vert, mesh.face_start, name=mesh.name)


def l_blocks(blocks=6, radius=30.0):
    """A sheet of 2 x 2 blocks of unit cells, each block an L of three cells (a concave octagon whose
    fan from its first corner turns over at its reflex corner) and a square, bent round a cylinder of
    ``radius`` about the y axis: n-gons, concave, slightly non-planar, with corners along straight edges
    where the blocks meet, as a CAD export or a limited dissolve leaves them."""
    side = 2 * blocks + 1
    x, y = np.meshgrid(np.arange(side, dtype=np.float64), np.arange(side, dtype=np.float64), indexing="ij")
    angle = x.reshape(-1) / radius
    positions = np.stack([radius * np.sin(angle), y.reshape(-1), radius * (1 - np.cos(angle))], axis=1)

    def vertex(i, j):
        return i * side + j

    faces = []
    for bi in range(blocks):
        for bj in range(blocks):
            i, j = 2 * bi, 2 * bj
            ell = [(1, 2), (0, 2), (0, 1), (0, 0), (1, 0), (2, 0), (2, 1), (1, 1)]
            faces.append([vertex(i + a, j + b) for a, b in ell])
            faces.append([vertex(i + a, j + b) for a, b in [(1, 1), (2, 1), (2, 2), (1, 2)]])
    return _mesh(positions, faces, "LBlocks")  # counter-clockwise seen from the cylinder's axis (+z)


def polygon_area(points) -> float:
    """The signed area of a closed polygon ``points (k, 2)`` by the shoelace formula."""
    x, y = points[:, 0], points[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))
