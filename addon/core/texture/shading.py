# SPDX-License-Identifier: GPL-3.0-or-later
"""The reference lighting model (CONVENTIONS.md section 5), for lit previews of baked maps and for tests.

    C = ka + IL [ kd (L . N) + ks (R . V)^n ],   R = 2 N (N . L) - L

with negative dot products clamped to 0, kd the texture's colour and N the (bumped) normal.
"""

import numpy as np

from .bump import normalized

__all__ = ["reflect", "phong"]


def reflect(vectors, normals) -> np.ndarray:
    """``2 N (N . L) - L`` for ``vectors L (n, 3)`` about unit ``normals N (n, 3)``: ``returns (n, 3)``."""
    vectors = np.asarray(vectors, dtype=np.float64)
    normals = np.asarray(normals, dtype=np.float64)
    return 2.0 * normals * np.einsum("ij,ij->i", normals, vectors)[:, None] - vectors


def phong(normals, light, view, ka, kd, ks, shininess, intensity=1.0) -> np.ndarray:
    """Phong's shading at n points.

    ``normals (n, 3)`` (normalised here), ``light``: direction towards the light, ``view``: towards the
    viewer, each (3,) or (n, 3); ``ka``: ambient colour, ``kd``: diffuse colour, ``ks``: specular colour,
    each a number, (3,) or (n, 3); ``shininess`` the exponent n; ``intensity`` the light's IL.
    ``returns (n, 3) float64`` colours."""
    normals = normalized(normals)
    count = normals.shape[0]
    light = normalized(np.broadcast_to(np.asarray(light, dtype=np.float64), (count, 3)))
    view = normalized(np.broadcast_to(np.asarray(view, dtype=np.float64), (count, 3)))
    diffuse = np.maximum(np.einsum("ij,ij->i", light, normals), 0.0)
    mirror = reflect(light, normals)
    highlight = np.maximum(np.einsum("ij,ij->i", mirror, view), 0.0) ** float(shininess)

    def colour(value):
        return np.broadcast_to(np.asarray(value, dtype=np.float64), (count, 3))

    return colour(ka) + intensity * (colour(kd) * diffuse[:, None] + colour(ks) * highlight[:, None])
