# SPDX-License-Identifier: GPL-3.0-or-later
"""Vectorised mesh generators for benchmarks and tests (any size in well under a second)."""

import numpy as np

from .meshdata import MeshArrays

__all__ = ["uv_sphere", "cone"]


def uv_sphere(segments: int = 32, rings: int = 16, radius: float = 1.0) -> MeshArrays:
    """A UV sphere with one vertex exactly at each pole, triangle fans around the poles and quads
    between, wound counter-clockwise seen from outside. ``segments * rings`` faces."""
    polar = np.pi * np.arange(1, rings) / rings
    azimuth = 2 * np.pi * np.arange(segments) / segments
    p, a = np.meshgrid(polar, azimuth, indexing="ij")
    ring = radius * np.stack([np.sin(p) * np.cos(a), np.sin(p) * np.sin(a), np.cos(p)], axis=-1).reshape(-1, 3)
    positions = np.concatenate([[[0.0, 0.0, radius]], ring, [[0.0, 0.0, -radius]]])
    bottom = positions.shape[0] - 1

    def ring_vertex(r, s):
        return 1 + (r - 1) * segments + s % segments

    s = np.arange(segments)
    top = np.stack([np.zeros(segments, dtype=np.int64), ring_vertex(1, s), ring_vertex(1, s + 1)], axis=1)
    r = np.arange(1, rings - 1)[:, None]
    quads = np.stack(
        [ring_vertex(r, s), ring_vertex(r + 1, s), ring_vertex(r + 1, s + 1), ring_vertex(r, s + 1)], axis=-1
    ).reshape(-1, 4)
    fan = np.stack([np.full(segments, bottom), ring_vertex(rings - 1, s + 1), ring_vertex(rings - 1, s)], axis=1)
    corner_vert = np.concatenate([top.ravel(), quads.ravel(), fan.ravel()]).astype(np.int32)
    sizes = np.concatenate([np.full(segments, 3), np.full(quads.shape[0], 4), np.full(segments, 3)])
    face_start = (np.cumsum(sizes) - sizes).astype(np.int32)
    return MeshArrays(positions, corner_vert, face_start, name="UVSphere")


def cone(segments: int = 32, rows: int = 8, radius: float = 1.0, height: float = 2.0) -> MeshArrays:
    """A cone's side standing on the origin, apex up: ``rows`` bands of quads and a triangle fan at the
    apex, wound counter-clockwise seen from outside; open at the base. ``segments * rows`` faces."""
    azimuth = 2 * np.pi * np.arange(segments) / segments
    level = np.arange(rows) / rows
    l, a = np.meshgrid(level, azimuth, indexing="ij")
    ring = np.stack([radius * (1 - l) * np.cos(a), radius * (1 - l) * np.sin(a), height * l], axis=-1).reshape(-1, 3)
    positions = np.concatenate([ring, [[0.0, 0.0, height]]])
    s = np.arange(segments)
    r = np.arange(rows - 1)[:, None]
    quads = np.stack([r * segments + s, r * segments + (s + 1) % segments, (r + 1) * segments + (s + 1) % segments,
                      (r + 1) * segments + s], axis=-1).reshape(-1, 4)
    top = (rows - 1) * segments
    fan = np.stack([top + s, top + (s + 1) % segments, np.full(segments, positions.shape[0] - 1)], axis=1)
    corner_vert = np.concatenate([quads.ravel(), fan.ravel()]).astype(np.int32)
    sizes = np.concatenate([np.full(quads.shape[0], 4), np.full(segments, 3)])
    face_start = (np.cumsum(sizes) - sizes).astype(np.int32)
    return MeshArrays(positions, corner_vert, face_start, name="Cone")
