# SPDX-License-Identifier: GPL-3.0-or-later
"""Bump mapping: heights to perturbed normals, and normals to the colours of normal maps.

The conventions are those of CONVENTIONS.md section 4. A bump changes the direction of the
normal, not the colour: Blinn's perturbation ``N' = N + (Bu (N x Sv) - Bv (N x Su)) / |N|`` with the
surface tangents ``Su = dP/du`` and ``Sv = dP/dv``. With a unit shading normal n the divisor is
``n . (Su x Sv)``; with ``Bu = d dh/du`` and ``Bv = d dh/dv`` this is exactly Blender's Bump node at
Strength 1 and Distance d: ``normalize(n - d grad_s h)``, the height's gradient along the surface in world
units. The formula does not depend on which two tangents of the triangle are used, so a solid texture's
3D gradient g enters through its derivatives along them, ``g . Su`` and ``g . Sv``.

Normal maps: tangent space in Blender's MikkTSpace frame (``B = sign (N x T)``), green up (OpenGL) or
down (DirectX), or object space; ``rgb = n / 2 + 1 / 2``, stored as Non-Color.
"""

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..errors import OptionError

__all__ = ["height_gradients", "triangle_tangents", "perturb", "normalized", "to_tangent_space", "normal_map_colours",
           "encode", "decode", "BumpSettings", "NormalBake", "bumped_colours", "NORMAL_SPACES", "GREENS"]

WRAPS = ("REPEAT", "CLAMP", "MIRROR")
NORMAL_SPACES = ("TANGENT", "OBJECT")
GREENS = ("OPENGL", "DIRECTX")
_PAD_MODE = {"REPEAT": "wrap", "CLAMP": "edge", "MIRROR": "symmetric"}
# Below this |n . (Su x Sv)| (relative to |Su| |Sv|) a triangle has no usable tangents: its normal stays.
_DEGENERATE = 1e-12


def height_gradients(height, wrap: str = "REPEAT") -> tuple[np.ndarray, np.ndarray]:
    """Central differences of a height image per unit of u and v.

    ``height : (H, W)`` with row 0 at v = 0 (the project's image layout), read with ``wrap`` ('REPEAT',
    'CLAMP' or 'MIRROR') beyond its borders. ``returns (bu (H, W), bv (H, W)) float64``:
    ``bu = (h[i + 1] - h[i - 1]) / (2 / W)``, ``bv = (h[j + 1] - h[j - 1]) / (2 / H)``."""
    if wrap not in _PAD_MODE:
        raise OptionError(f"The wrap must be one of {WRAPS}, not {wrap!r}")
    height = np.asarray(height, dtype=np.float64)
    if height.ndim != 2 or 0 in height.shape:
        raise OptionError(f"A height image must be (H, W), not {height.shape}")
    rows, columns = height.shape
    padded = np.pad(height, 1, mode=_PAD_MODE[wrap])
    bu = (padded[1:-1, 2:] - padded[1:-1, :-2]) * (columns / 2.0)
    bv = (padded[2:, 1:-1] - padded[:-2, 1:-1]) * (rows / 2.0)
    return bu, bv


def triangle_tangents(corner_positions, corner_uvs) -> tuple[np.ndarray, np.ndarray]:
    """The surface tangents of each triangle: ``Su = dP/du``, ``Sv = dP/dv``.

    ``corner_positions : (m, 3, 3)``, ``corner_uvs : (m, 3, 2)``; ``returns (su (m, 3), sv (m, 3))``
    float64, zero for triangles whose UVs have no area."""
    corner_positions = np.asarray(corner_positions, dtype=np.float64)
    corner_uvs = np.asarray(corner_uvs, dtype=np.float64)
    e1 = corner_positions[:, 1] - corner_positions[:, 0]
    e2 = corner_positions[:, 2] - corner_positions[:, 0]
    d1 = corner_uvs[:, 1] - corner_uvs[:, 0]
    d2 = corner_uvs[:, 2] - corner_uvs[:, 0]
    det = d1[:, 0] * d2[:, 1] - d2[:, 0] * d1[:, 1]
    inverse = np.zeros_like(det)
    np.divide(1.0, det, out=inverse, where=det != 0)
    su = (e1 * d2[:, 1:2] - e2 * d1[:, 1:2]) * inverse[:, None]
    sv = (e2 * d1[:, 0:1] - e1 * d2[:, 0:1]) * inverse[:, None]
    return su, sv


def perturb(normals, su, sv, bu, bv) -> np.ndarray:
    """Blinn's perturbed normal, normalised.

    ``normals : (n, 3)`` unit shading normals, ``su, sv : (n, 3)`` surface tangents, ``bu, bv : (n,)``
    the bump's slopes along them (distance times the height's derivative in u and v):
    ``N' = n + (bu (n x sv) - bv (n x su)) / (n . (su x sv))``. Where the tangents are degenerate the
    normal is returned as it is. ``returns (n, 3) float64``."""
    def columns(vectors):
        return _columns(np.asarray(vectors, dtype=np.float64))

    bumped = _perturb(columns(normals), columns(su), columns(sv), np.asarray(bu, dtype=np.float64),
                      np.asarray(bv, dtype=np.float64))
    return np.stack(_unit(bumped), axis=1)


def normalized(vectors, fallback=(0.0, 0.0, 1.0)) -> np.ndarray:
    """``vectors : (n, 3)`` scaled to unit length; zero or non-finite ones become ``fallback``.
    ``returns (n, 3) float64``."""
    return np.stack(_unit(_columns(np.asarray(vectors, dtype=np.float64)), fallback), axis=1)


def to_tangent_space(normals, tangents, signs, shading_normals) -> np.ndarray:
    """Object-space ``normals : (n, 3)`` in the frame Blender's Normal Map node decodes with: T the
    interpolated MikkTSpace tangent, N the interpolated shading normal (neither renormalised),
    ``B = sign (N x T)``; ``returns (n, 3)`` unit coordinates ``c`` with ``c . (T, B, N)`` along ``normals``
    (flat (0, 0, 1) where the frame is degenerate)."""
    def columns(vectors):
        return _columns(np.asarray(vectors, dtype=np.float64))

    coordinates = _tangent_coordinates(columns(normals), columns(tangents), np.asarray(signs, dtype=np.float64),
                                       columns(shading_normals))
    return np.stack(coordinates, axis=1)


# Vectors as three columns (x, y, z) of 1-D arrays: the per-texel algebra without (n, 3) reductions, which
# NumPy runs several times slower than plain elementwise arithmetic.

def _columns(vectors):
    return vectors[:, 0], vectors[:, 1], vectors[:, 2]


def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _cross(a, b):
    return a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]


def _unit(vector, fallback=(0.0, 0.0, 1.0)):
    length = np.sqrt(_dot(vector, vector))
    good = np.isfinite(length) & (length > 0)
    inverse = np.divide(1.0, length, out=np.zeros_like(length), where=good)
    return tuple(np.where(good, component * inverse, default) for component, default in zip(vector, fallback,
                                                                                               strict=True))


def _transform(matrix, vector):
    """``matrix (3, 3) @ vector`` for a vector in columns."""
    return tuple(matrix[row, 0] * vector[0] + matrix[row, 1] * vector[1] + matrix[row, 2] * vector[2]
                 for row in range(3))


def _perturb(normal, su, sv, bu, bv):
    """Blinn's formula on columns (not normalised); degenerate tangents leave the normal as it is."""
    jacobian = _dot(normal, _cross(su, sv))
    scale = np.sqrt(_dot(su, su) * _dot(sv, sv))
    usable = np.abs(jacobian) > _DEGENERATE * np.maximum(scale, np.finfo(np.float32).tiny)
    factor = np.divide(1.0, jacobian, out=np.zeros_like(jacobian), where=usable)
    along_v, along_u = _cross(normal, sv), _cross(normal, su)
    weight_v, weight_u = bu * factor, bv * factor
    return tuple(n + weight_v * v - weight_u * u for n, v, u in zip(normal, along_v, along_u, strict=True))


# The Normal Map node's spaces: what its colour is read in ('BLENDER_' ones with y and z negated).
NORMAL_MAP_SPACES = ("TANGENT", "OBJECT", "WORLD", "BLENDER_OBJECT", "BLENDER_WORLD")


def normal_map_colours(spec: "NormalBake", triangle, bary, colour, strength: float,
                       space: str = "TANGENT") -> np.ndarray:
    """What a Normal Map node in ``space`` makes of ``colour (k, 3)`` (its Color input at fragments of
    ``triangle (k,)`` with weights ``bary (k, 3)``) at ``strength``, as the normal map's colours in
    ``spec``'s frame, following Cycles: the colour read as ``2 c - 1`` in the interpolated tangent frame
    (T, sign N x T, N; none renormalised; tangent space), in object space or in world space (the Blender
    ones with y and z negated), made unit and taken to world space, blended with the unit shading normal by
    the Strength (``normalize(N_s + s (N - N_s))``), then expressed in the bake's frame.
    ``returns (k, 3) float32`` colours."""
    if space not in NORMAL_MAP_SPACES:
        raise OptionError(f"The Normal Map's space must be one of {NORMAL_MAP_SPACES}, not {space!r}")
    single = np.float32
    bary = bary.astype(single)
    shading = _interpolate(bary, spec.single_normals[triangle])
    tangents = _interpolate(bary, spec.single_tangents[triangle])
    signs = np.einsum("kc,kc->k", bary, spec.single_signs[triangle])
    read = [single(2.0) * (np.asarray(colour[:, j], dtype=single) - single(0.5)) for j in range(3)]
    if space.startswith("BLENDER_"):
        read = [read[0], -read[1], -read[2]]
    linear = spec.linear
    inverse_transpose = np.linalg.inv(linear).T.astype(single)
    if space == "TANGENT":
        bitangent = tuple(signs * component for component in _cross(shading, tangents))
        normal = _unit(tuple(read[0] * t + read[1] * b + read[2] * n
                             for t, b, n in zip(tangents, bitangent, shading, strict=True)))
        world = _unit(_transform(inverse_transpose, normal))
    elif space.endswith("OBJECT"):
        world = _unit(_transform(inverse_transpose, tuple(read)))
    else:
        world = _unit(tuple(read))
    world_shading = _unit(_transform(inverse_transpose, shading))
    blended = _unit(tuple(ns + (n - ns) * single(strength) for n, ns in zip(world, world_shading, strict=True)))
    vector = _tangent_coordinates(_transform(linear.T.astype(single), blended), tangents, signs, shading)
    return _colours(vector, spec.green)


def _colours(vector, green: str) -> np.ndarray:
    """Unit vector columns as a normal map's ``(k, 3)`` float32 colours, green flipped for 'DIRECTX'."""
    colours = np.empty((vector[0].shape[0], 3), dtype=np.float32)
    for j, component in enumerate(vector):
        colours[:, j] = component * 0.5 + 0.5
    if green == "DIRECTX":
        colours[:, 1] = 1.0 - colours[:, 1]
    return colours


def _weaken(bumped, normal, strength: float):
    """The Bump node's Strength: the bumped normal made unit, blended with the unit shading ``normal`` by
    ``strength`` and made unit again (Strength 1: ``bumped`` as it is)."""
    if strength == 1.0:
        return bumped
    keep = np.float32(1.0 - strength)
    return _unit(tuple(np.float32(strength) * b + keep * n for b, n in zip(_unit(bumped), normal, strict=True)))


def _tangent_coordinates(target, tangent, sign, frame_normal):
    """``target`` in the frame (T, B = sign (N x T), N): unit coordinates, flat where degenerate."""
    flip = np.where(sign < 0, -1.0, 1.0).astype(tangent[0].dtype)
    bitangent = tuple(flip * component for component in _cross(frame_normal, tangent))
    # The inverse of the matrix with columns T, B, N has rows (B x N, N x T, T x B) / det; the unit
    # result only needs det's sign.
    rows = (_cross(bitangent, frame_normal), _cross(frame_normal, tangent), _cross(tangent, bitangent))
    det = _dot(tangent, rows[0])
    orientation = np.where(det < 0, -1.0, 1.0).astype(det.dtype)
    usable = np.abs(det) > 1e-20
    coordinates = tuple(np.where(usable, _dot(row, target) * orientation, flat)
                        for row, flat in zip(rows, (0.0, 0.0, 1.0), strict=True))
    return _unit(coordinates)


def _interpolate(bary, corners):
    """``corners (k, 3, 3)`` (each fragment's triangle's corner vectors) blended by ``bary (k, 3)``."""
    weights = bary[:, 0], bary[:, 1], bary[:, 2]
    return tuple(weights[0] * corners[:, 0, j] + weights[1] * corners[:, 1, j] + weights[2] * corners[:, 2, j]
                 for j in range(3))


def encode(vectors, green: str = "OPENGL") -> np.ndarray:
    """Unit ``vectors : (n, 3)`` as normal-map colours ``rgb = v / 2 + 1 / 2``; with 'DIRECTX' the green
    channel is flipped (y down). ``returns (n, 3) float32``."""
    if green not in GREENS:
        raise OptionError(f"The green channel must be one of {GREENS}, not {green!r}")
    colours = np.asarray(vectors, dtype=np.float64) * 0.5 + 0.5
    if green == "DIRECTX":
        colours[:, 1] = 1.0 - colours[:, 1]
    return colours.astype(np.float32)


def decode(colours, green: str = "OPENGL") -> np.ndarray:
    """The inverse of :func:`encode`: ``colours : (n, 3)`` to unit vectors ``(n, 3) float64``."""
    if green not in GREENS:
        raise OptionError(f"The green channel must be one of {GREENS}, not {green!r}")
    vectors = np.asarray(colours, dtype=np.float64) * 2.0 - 1.0
    if green == "DIRECTX":
        vectors[:, 1] = -vectors[:, 1]
    return normalized(vectors)


@dataclass(frozen=True)
class BumpSettings:
    """How a normal map is made: the Bump node's ``distance`` (world units), ``space`` (one of
    :data:`NORMAL_SPACES`) and ``green`` (one of :data:`GREENS`)."""

    distance: float = 0.1
    space: str = "TANGENT"
    green: str = "OPENGL"

    def check(self) -> "BumpSettings":
        """Raise :class:`OptionError` for a setting out of range; ``returns`` self."""
        if self.space not in NORMAL_SPACES:
            raise OptionError(f"The normal space must be one of {NORMAL_SPACES}, not {self.space!r}")
        if self.green not in GREENS:
            raise OptionError(f"The green channel must be one of {GREENS}, not {self.green!r}")
        if not (np.isfinite(self.distance) and 0 <= self.distance <= 1e6):
            raise OptionError(f"The bump distance must be from 0 to 1e6 world units, not {self.distance}")
        return self


@dataclass(frozen=True)
class NormalBake:
    """What a normal map needs from one object, besides its triangles and UVs.

    ``corner_normals : (m, 3, 3)`` object-space shading normals per triangle corner (Blender's corner
    normals: smooth, flat, sharp edges and custom normals alike); ``corner_tangents : (m, 3, 3)`` and
    ``corner_signs : (m, 3)`` the MikkTSpace tangents and bitangent signs of the UV map (tangent space
    only); ``matrix : (3, 3)`` the object's linear transform to world space (the bump's distance is in
    world units); ``distance`` the Bump node's Distance; ``space`` one of :data:`NORMAL_SPACES`;
    ``green`` one of :data:`GREENS`; ``strength`` the Bump node's Strength (0: the shading normal, 1: the
    bumped one; between, their blend made a unit vector again, in world space as Cycles does)."""

    corner_normals: np.ndarray
    corner_tangents: np.ndarray | None = None
    corner_signs: np.ndarray | None = None
    matrix: np.ndarray | None = None
    distance: float = 0.1
    space: str = "TANGENT"
    green: str = "OPENGL"
    strength: float = 1.0

    def check(self, triangles: int) -> "NormalBake":
        """Raise :class:`OptionError` for inconsistent inputs; ``returns`` self."""
        BumpSettings(self.distance, self.space, self.green).check()
        if not (math.isfinite(self.strength) and self.strength >= 0):
            raise OptionError(f"the bump's strength must be 0 or more, not {self.strength!r}")
        if np.shape(self.corner_normals) != (triangles, 3, 3):
            raise OptionError("corner normals must be (m, 3, 3), one per triangle corner")
        if self.space == "TANGENT" and (np.shape(self.corner_tangents) != (triangles, 3, 3)
                                        or np.shape(self.corner_signs) != (triangles, 3)):
            raise OptionError("a tangent-space normal map needs (m, 3, 3) tangents and (m, 3) signs")
        if self.matrix is not None and (np.shape(self.matrix) != (3, 3) or not np.isfinite(self.matrix).all()
                                        or abs(np.linalg.det(self.matrix)) < 1e-300):
            raise OptionError("the object's matrix must be an invertible 3 x 3 matrix")
        return self

    @property
    def linear(self) -> np.ndarray:
        return np.eye(3) if self.matrix is None else np.asarray(self.matrix, dtype=np.float64)

    @cached_property
    def single_normals(self) -> np.ndarray:
        return np.ascontiguousarray(self.corner_normals, dtype=np.float32)

    @cached_property
    def single_tangents(self) -> np.ndarray:
        return np.ascontiguousarray(self.corner_tangents, dtype=np.float32)

    @cached_property
    def single_signs(self) -> np.ndarray:
        return np.ascontiguousarray(self.corner_signs, dtype=np.float32)


def bumped_colours(spec: NormalBake, triangle, bary, su, sv, slope_u, slope_v) -> np.ndarray:
    """The normal map's colours at fragments.

    ``triangle (k,)`` and ``bary (k, 3)``: each fragment's triangle and weights; ``su, sv : (k, 3)`` the
    object-space surface tangents of its triangle; ``slope_u, slope_v : (k,)`` the height's derivatives in
    u and v (per unit of UV). The shading normal, the bump (in world space, with ``spec.distance``) and
    the frame all follow Cycles: interpolated corner values, not renormalised for the frame. Computed in
    single precision (a normal map's 8 or 16 bits are far coarser). ``returns (k, 3) float32`` colours."""
    single = np.float32
    bary = bary.astype(single)
    shading = _interpolate(bary, spec.single_normals[triangle])
    su, sv = _columns(su.astype(single)), _columns(sv.astype(single))
    slope_u = (spec.distance * slope_u).astype(single)
    slope_v = (spec.distance * slope_v).astype(single)
    if spec.matrix is None:
        bumped = _weaken(_perturb(_unit(shading), su, sv, slope_u, slope_v), _unit(shading), spec.strength)
    else:
        linear = spec.linear
        inverse_transpose = np.linalg.inv(linear).T.astype(single)
        world_normal = _unit(_transform(inverse_transpose, shading))
        world = _perturb(world_normal, _transform(linear.astype(single), su), _transform(linear.astype(single), sv),
                         slope_u, slope_v)
        bumped = _transform(linear.T.astype(single), _weaken(world, world_normal, spec.strength))  # n_o ~ M^T N_w
    if spec.space == "OBJECT":
        vector = _unit(bumped)
    else:
        tangents = _interpolate(bary, spec.single_tangents[triangle])
        signs = np.einsum("kc,kc->k", bary, spec.single_signs[triangle])
        vector = _tangent_coordinates(bumped, tangents, signs, shading)
    return _colours(vector, spec.green)
