# SPDX-License-Identifier: GPL-3.0-or-later
"""Textures stored in tables: 1D, 2D and 3D grids sampled with wrap modes (CONVENTIONS.md section 3).

Two coordinate spaces:

- index space (the lecture's): texel (i, j) sits exactly at integer coordinates (u, v) = (i, j);
  :func:`bilinear` works here.
- normalised space (GPU, Blender, OpenImageIO): texel (i, j) has its centre at ((i + 0.5) / W,
  (j + 0.5) / H); :func:`sample`, :func:`sample_1d` and :func:`trilinear` work here.

Tables are ``(H, W, C)`` (or ``(H, W)``), row 0 at v = 0; volumes ``(D, H, W, C)``; any number of channels.
Wrap modes: 'REPEAT' (period N), 'CLAMP' (edge texel continues), 'MIRROR' (period 2N, each edge texel
repeated once at the turn, as OpenGL's mirrored repeat), 'BLACK' (zero outside).
"""

import numpy as np

from ..errors import OptionError

__all__ = ["wrap_index", "bilinear", "bicubic", "sample", "sample_1d", "trilinear"]

WRAP_MODES = ("REPEAT", "CLAMP", "MIRROR", "BLACK")
FILTERS = ("BILINEAR", "NEAREST", "BICUBIC")


def wrap_index(index: np.ndarray, size: int, mode: str) -> tuple[np.ndarray, np.ndarray | None]:
    """Map integer texel indices into ``[0, size)``: ``returns (index, valid)``, ``valid`` a bool mask for
    'BLACK' (None otherwise)."""
    if mode == "REPEAT":
        return np.mod(index, size), None
    if mode == "CLAMP":
        return np.clip(index, 0, size - 1), None
    if mode == "MIRROR":
        period = np.mod(index, 2 * size)
        return np.where(period < size, period, 2 * size - 1 - period), None
    if mode == "BLACK":
        valid = (index >= 0) & (index < size)
        return np.clip(index, 0, size - 1), valid
    raise OptionError(f"wrap must be one of {WRAP_MODES}, not {mode!r}")


def _channels_last(table: np.ndarray, spatial: int) -> tuple[np.ndarray, bool]:
    """The table with a channel axis (added when missing) and whether it was added."""
    table = np.asarray(table)
    if table.ndim == spatial:
        return table[..., None], True
    if table.ndim != spatial + 1:
        raise OptionError(f"expected a table with {spatial} axes (and optionally channels), not shape {table.shape}")
    return table, False


def _fetch(table, indices, valid):
    """Texels at integer ``indices`` (one index array per axis, table order), zero where not ``valid``."""
    values = table[tuple(indices)].astype(np.float64)
    if valid is not None:
        values *= valid[..., None]
    return values


def _linear_weights(coordinate, size, mode):
    """Lower and upper texel index (wrapped), the weight of the upper one, and validity masks."""
    low = np.floor(coordinate)
    weight = coordinate - low
    low = low.astype(np.int64)
    i0, valid0 = wrap_index(low, size, mode)
    i1, valid1 = wrap_index(low + 1, size, mode)
    return i0, i1, weight, valid0, valid1


def _and(a, b):
    if a is None:
        return b
    if b is None:
        return a
    return a & b


def bilinear(texture, u, v, wrap="REPEAT") -> np.ndarray:
    """Bilinear interpolation in index space: integer (u, v) sit exactly on texels.

    First along u between T(floor u, floor v) and T(floor u + 1, floor v), and between T(floor u, floor v + 1)
    and T(floor u + 1, floor v + 1); then along v between the two results.
    ``texture : (H, W[, C])``, ``u, v`` arrays of one shape S; ``returns S + (C,)`` (or S) float64.
    """
    table, squeeze = _channels_last(texture, 2)
    height, width = table.shape[:2]
    u, v = np.broadcast_arrays(np.asarray(u, dtype=np.float64), np.asarray(v, dtype=np.float64))
    i0, i1, fu, vi0, vi1 = _linear_weights(u, width, wrap)
    j0, j1, fv, vj0, vj1 = _linear_weights(v, height, wrap)
    fu, fv = fu[..., None], fv[..., None]
    bottom = (1 - fu) * _fetch(table, (j0, i0), _and(vi0, vj0)) + fu * _fetch(table, (j0, i1), _and(vi1, vj0))
    top = (1 - fu) * _fetch(table, (j1, i0), _and(vi0, vj1)) + fu * _fetch(table, (j1, i1), _and(vi1, vj1))
    out = (1 - fv) * bottom + fv * top
    return out[..., 0] if squeeze else out


def _bspline_weights(t):
    """The uniform cubic B-spline's weights of the four texels round a point ``t`` in [0, 1) past the
    second one: ``(1 - t)³/6, (3t³ - 6t² + 4)/6, (-3t³ + 3t² + 3t + 1)/6, t³/6`` (they sum to 1)."""
    t2, t3 = t * t, t * t * t
    return ((1 - t) ** 3 / 6, (3 * t3 - 6 * t2 + 4) / 6, (-3 * t3 + 3 * t2 + 3 * t + 1) / 6, t3 / 6)


def bicubic(texture, u, v, wrap="REPEAT") -> np.ndarray:
    """Cubic B-spline interpolation in index space over the 4 x 4 texels round (u, v) (Cycles' Cubic
    image interpolation: smooth, and softer than the texels, since a B-spline does not pass through
    them). ``texture : (H, W[, C])``, ``u, v`` arrays of one shape S; ``returns S + (C,)`` (or S)."""
    table, squeeze = _channels_last(texture, 2)
    height, width = table.shape[:2]
    u, v = np.broadcast_arrays(np.asarray(u, dtype=np.float64), np.asarray(v, dtype=np.float64))
    iu, iv = np.floor(u), np.floor(v)
    wu, wv = _bspline_weights(u - iu), _bspline_weights(v - iv)
    iu, iv = iu.astype(np.int64), iv.astype(np.int64)
    columns = [wrap_index(iu + k - 1, width, wrap) for k in range(4)]
    rows = [wrap_index(iv + k - 1, height, wrap) for k in range(4)]
    out = 0.0
    for (j, valid_j), weight_v in zip(rows, wv, strict=True):
        across = 0.0
        for (i, valid_i), weight_u in zip(columns, wu, strict=True):
            across = across + weight_u[..., None] * _fetch(table, (j, i), _and(valid_i, valid_j))
        out = out + weight_v[..., None] * across
    return out[..., 0] if squeeze else out


def sample(texture, uv, wrap="REPEAT", filter="BILINEAR") -> np.ndarray:
    """Sample in normalised space, texel centres at ((i + 0.5) / W, (j + 0.5) / H).

    ``texture : (H, W[, C])``, ``uv : (..., 2)``; ``filter`` 'BILINEAR', 'NEAREST' or 'BICUBIC';
    ``returns (..., C)`` (or ``(...)``) float64.
    """
    table, squeeze = _channels_last(texture, 2)
    height, width = table.shape[:2]
    uv = np.asarray(uv, dtype=np.float64)
    if filter == "BILINEAR":
        out = bilinear(table, uv[..., 0] * width - 0.5, uv[..., 1] * height - 0.5, wrap)
    elif filter == "BICUBIC":
        out = bicubic(table, uv[..., 0] * width - 0.5, uv[..., 1] * height - 0.5, wrap)
    elif filter == "NEAREST":
        i, valid_i = wrap_index(np.floor(uv[..., 0] * width).astype(np.int64), width, wrap)
        j, valid_j = wrap_index(np.floor(uv[..., 1] * height).astype(np.int64), height, wrap)
        out = _fetch(table, (j, i), _and(valid_i, valid_j))
    else:
        raise OptionError(f"filter must be one of {FILTERS}, not {filter!r}")
    return out[..., 0] if squeeze else out


def sample_1d(table, t, wrap="CLAMP") -> np.ndarray:
    """Linear interpolation in a 1D table in normalised space (entry k centred at (k + 0.5) / N), e.g. a
    colour ramp. ``table : (N[, C])``, ``t`` any shape S; ``returns S + (C,)`` (or S) float64."""
    table, squeeze = _channels_last(table, 1)
    size = table.shape[0]
    t = np.asarray(t, dtype=np.float64)
    i0, i1, weight, valid0, valid1 = _linear_weights(t * size - 0.5, size, wrap)
    weight = weight[..., None]
    out = (1 - weight) * _fetch(table, (i0,), valid0) + weight * _fetch(table, (i1,), valid1)
    return out[..., 0] if squeeze else out


def trilinear(volume, uvw, wrap="REPEAT") -> np.ndarray:
    """Trilinear interpolation in a 3D grid in normalised space: ``volume : (D, H, W[, C])`` indexed
    [w, v, u], ``uvw : (..., 3)``; ``returns (..., C)`` (or ``(...)``) float64. Interpolates along u, then
    v, then w."""
    table, squeeze = _channels_last(volume, 3)
    depth, height, width = table.shape[:3]
    uvw = np.asarray(uvw, dtype=np.float64)
    i0, i1, fu, vi0, vi1 = _linear_weights(uvw[..., 0] * width - 0.5, width, wrap)
    j0, j1, fv, vj0, vj1 = _linear_weights(uvw[..., 1] * height - 0.5, height, wrap)
    k0, k1, fw, vk0, vk1 = _linear_weights(uvw[..., 2] * depth - 0.5, depth, wrap)
    fu, fv, fw = fu[..., None], fv[..., None], fw[..., None]

    def plane(k, valid_k):
        bottom = (1 - fu) * _fetch(table, (k, j0, i0), _and(_and(vi0, vj0), valid_k)) \
            + fu * _fetch(table, (k, j0, i1), _and(_and(vi1, vj0), valid_k))
        top = (1 - fu) * _fetch(table, (k, j1, i0), _and(_and(vi0, vj1), valid_k)) \
            + fu * _fetch(table, (k, j1, i1), _and(_and(vi1, vj1), valid_k))
        return (1 - fv) * bottom + fv * top

    out = (1 - fw) * plane(k0, vk0) + fw * plane(k1, vk1)
    return out[..., 0] if squeeze else out
