# SPDX-License-Identifier: GPL-3.0-or-later
"""Environment maps: cube maps, sphere maps, equirectangular maps, their conversions and lookups.

Frames and tables are those of CONVENTIONS.md sections 1 and 6. Directions given in Blender's frame
(+Z up) are ``(X, Y, Z)``; the cube frame is ``(x, y, z) = (X, Z, -Y)`` (+y up). A cube map is
``faces (6, S, S, C)`` in :data:`FACES` order, each face as seen from the cube's centre looking along its
axis, **rows top to bottom** as image files store them (so a face is written as it is). Equirectangular
and sphere maps are ``(H, W, C)`` with row 0 at the top as well. Every lookup is bilinear at texel
centres; on a cube it is continuous across edges and corners (a lookup next to an edge blends texels of
both faces), and supersampling averages s x s directions per output texel for minification.
"""

import os
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from ..errors import OptionError
from .shading import reflect as _reflect

__all__ = ["blender_to_cube", "cube_to_blender", "reflect", "cube_face_uv", "cube_direction", "sphere_map_uv",
           "sphere_map_direction", "equirect_direction", "equirect_position", "padded_faces", "sample_cube",
           "cube_to_equirect", "equirect_to_cube", "cube_to_sphere_map", "sphere_map_to_cube", "lookup_reflection",
           "assemble", "disassemble", "to_engine_faces", "from_engine_faces", "FACES", "FORWARD", "UP", "LAYOUTS"]

FACES = ("+x", "-x", "+y", "-y", "+z", "-z")
# Per face, in the cube frame: the axis it looks along, its right (u) and its up (v) directions.
FORWARD = np.array([(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)], dtype=np.float64)
RIGHT = np.array([(0, 0, 1), (0, 0, -1), (1, 0, 0), (1, 0, 0), (-1, 0, 0), (1, 0, 0)], dtype=np.float64)
UP = np.array([(0, 1, 0), (0, 1, 0), (0, 0, 1), (0, 0, -1), (0, 1, 0), (0, 1, 0)], dtype=np.float64)
LAYOUTS = ("FACES", "CROSS_HORIZONTAL", "CROSS_VERTICAL", "STRIP")
# Where each face sits in a cross, in face-size cells (column, row from the top), and how many quarter
# turns it is rotated (counter-clockwise). The horizontal cross is the view from inside, facing -z
# (forward in the cube frame): -x, -z, +x, +z in a row, +y above -z and -y below it; the vertical cross
# hangs +z below -y, turned half round so that every edge meets its neighbour.
_CROSS = {
    "CROSS_HORIZONTAL": ((4, 3), {"+y": (1, 0, 0), "-x": (0, 1, 0), "-z": (1, 1, 0), "+x": (2, 1, 0),
                                  "+z": (3, 1, 0), "-y": (1, 2, 0)}),
    "CROSS_VERTICAL": ((3, 4), {"+y": (1, 0, 0), "-x": (0, 1, 0), "-z": (1, 1, 0), "+x": (2, 1, 0),
                                "-y": (1, 2, 0), "+z": (1, 3, 2)}),
}
# OpenGL / Vulkan / KTX2 / DDS cube maps: the same six faces in the same order (+X, -X, +Y, -Y, +Z, -Z of
# a Y-up world, which is the cube frame), but each face mirrored, as the specification's face selection
# table reads them (s to the right, t down): the x and z faces left to right, the y faces top to bottom.
_ENGINE_FLIP = ("columns", "columns", "rows", "rows", "columns", "columns")
_CHUNK = 1 << 18


def blender_to_cube(directions) -> np.ndarray:
    """Blender-frame ``directions (n, 3)`` in the cube frame: ``(X, Y, Z) -> (X, Z, -Y)``."""
    d = np.asarray(directions, dtype=np.float64)
    return np.stack([d[..., 0], d[..., 2], -d[..., 1]], axis=-1)


def cube_to_blender(directions) -> np.ndarray:
    """Cube-frame ``directions (n, 3)`` in Blender's frame: ``(x, y, z) -> (x, -z, y)``."""
    d = np.asarray(directions, dtype=np.float64)
    return np.stack([d[..., 0], -d[..., 2], d[..., 1]], axis=-1)


def reflect(normals, view_dirs) -> np.ndarray:
    """The reflection vector ``R = 2 N (N . V) - V`` for unit ``normals`` and ``view_dirs (n, 3)``
    pointing from the surface to the viewer."""
    return _reflect(view_dirs, normals)


def cube_face_uv(directions) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The cube-map texel coordinates of cube-frame ``directions (n, 3)``: ``returns (face (n,) int,
    u (n,), v (n,))``, u to the right and v up in [0, 1]. The largest component picks the face (ties go
    to x, then y, then z); ``u = (a + c) / 2c``, ``v = (b + c) / 2c`` with a, b the components along the
    face's right and up and c the largest magnitude. A zero direction reads the middle of face +x."""
    d = np.asarray(directions, dtype=np.float64).reshape(-1, 3)
    return _face_uv(d[:, 0], d[:, 1], d[:, 2])


def _face_uv(x, y, z):
    """:func:`cube_face_uv` on the components as separate arrays (any float dtype, kept): the face
    table written out as selections, so no per-texel gathers."""
    ax, ay, az = np.abs(x), np.abs(y), np.abs(z)
    along_x = (ax >= ay) & (ax >= az)
    along_y = ~along_x & (ay >= az)
    face = np.where(along_x, (x < 0).astype(np.int8), np.where(along_y, 2 + (y < 0), 4 + (z < 0))).astype(np.int64)
    c = np.where(along_x, ax, np.where(along_y, ay, az))
    # The face table: a (right) and b (up) per face, in FACES order.
    a = np.where(along_x, np.where(x < 0, -z, z), np.where(along_y, x, np.where(z < 0, x, -x)))
    b = np.where(along_x, y, np.where(along_y, np.where(y < 0, -z, z), y))
    half = np.divide(0.5, c, out=np.zeros_like(c), where=c > 0)
    return face, a * half + 0.5, b * half + 0.5


def cube_direction(face, u, v) -> np.ndarray:
    """The inverse of :func:`cube_face_uv`: unit cube-frame directions ``(n, 3)`` through ``(u, v)`` of
    ``face`` (an index into :data:`FACES`, or arrays of them)."""
    face = np.asarray(face, dtype=np.int64)
    u, v = np.broadcast_arrays(np.asarray(u, dtype=np.float64), np.asarray(v, dtype=np.float64))
    face = np.broadcast_to(face, u.shape)
    direction = FORWARD[face] + (2 * u - 1)[..., None] * RIGHT[face] + (2 * v - 1)[..., None] * UP[face]
    return direction / np.linalg.norm(direction, axis=-1, keepdims=True)


def sphere_map_uv(directions) -> tuple[np.ndarray, np.ndarray]:
    """The sphere (reflection) map's coordinates of unit Blender-frame ``directions (n, 3)``:
    ``u = (1 + atan2(Rx, Ry) / pi) / 2``, ``v = (Rz + 1) / 2`` (v linear in Rz: an equal-area map)."""
    d = np.asarray(directions, dtype=np.float64).reshape(-1, 3)
    return 0.5 * (1.0 + np.arctan2(d[:, 0], d[:, 1]) / np.pi), (np.clip(d[:, 2], -1.0, 1.0) + 1.0) / 2.0


def sphere_map_direction(u, v) -> np.ndarray:
    """The inverse of :func:`sphere_map_uv`: unit Blender-frame directions ``(n, 3)``."""
    u, v = np.broadcast_arrays(np.asarray(u, dtype=np.float64), np.asarray(v, dtype=np.float64))
    z = np.clip(2.0 * v - 1.0, -1.0, 1.0)
    phi = np.pi * (2.0 * u - 1.0)
    ring = np.sqrt(1.0 - z * z)
    return np.stack([ring * np.sin(phi), ring * np.cos(phi), z], axis=-1)


def equirect_direction(column, row, width, height) -> np.ndarray:
    """Blender-frame unit directions of equirectangular image positions, exactly as the World's
    Environment Texture reads them: ``column, row`` in texels from the left and from the top (a texel's
    centre is at + 0.5); longitude ``phi = 2 pi (0.5 - column / W)`` from +X towards +Y, latitude
    ``theta = pi (0.5 - row / H)``: the centre column looks along +X, the left quarter along +Y, row 0 up."""
    phi = 2 * np.pi * (0.5 - np.asarray(column, dtype=np.float64) / width)
    theta = np.pi * (0.5 - np.asarray(row, dtype=np.float64) / height)
    phi, theta = np.broadcast_arrays(phi, theta)
    return np.stack([np.cos(theta) * np.cos(phi), np.cos(theta) * np.sin(phi), np.sin(theta)], axis=-1)


def equirect_position(directions, width, height) -> tuple[np.ndarray, np.ndarray]:
    """The inverse of :func:`equirect_direction`: ``returns (column, row)`` positions (texel units, from
    the left and from the top) of unit Blender-frame ``directions (n, 3)``."""
    d = np.asarray(directions, dtype=np.float64).reshape(-1, 3)
    phi = np.arctan2(d[:, 1], d[:, 0])
    theta = np.arcsin(np.clip(d[:, 2], -1.0, 1.0))
    return (0.5 - phi / (2 * np.pi)) * width, (0.5 - theta / np.pi) * height


def _check_faces(faces) -> np.ndarray:
    faces = np.asarray(faces, dtype=np.float32)
    if faces.ndim == 3:
        faces = faces[..., None]
    if faces.ndim != 4 or faces.shape[0] != 6 or faces.shape[1] != faces.shape[2] or faces.shape[1] < 1:
        raise OptionError(f"A cube map is six square faces (6, S, S, C), not {faces.shape}")
    return faces


def padded_faces(faces) -> np.ndarray:
    """``faces (6, S, S, C)`` with a border of one texel taken from the neighbouring faces (what each
    border texel's direction sees there), so bilinear lookups blend across edges and corners:
    ``returns (6, S + 2, S + 2, C) float32``."""
    faces = _check_faces(faces)
    size = faces.shape[1]
    padded = np.zeros((6, size + 2, size + 2, faces.shape[3]), dtype=np.float32)
    padded[:, 1:-1, 1:-1] = faces
    positions = np.arange(-1, size + 1)
    edge = np.array([-1, size])
    inner = positions[1:-1]
    rows = np.concatenate([np.repeat(edge, positions.size), np.tile(inner, 2)])
    columns = np.concatenate([np.tile(positions, 2), np.repeat(edge, inner.size)])
    for face in range(6):
        u = (columns + 0.5) / size
        v = 1.0 - (rows + 0.5) / size
        other, ou, ov = cube_face_uv(cube_direction(face, u, v))
        # The neighbour's own texels, clamped to its face: the border sees just across the edge.
        padded[face, rows + 1, columns + 1] = _bilinear_within(faces, other, ou, ov)
    return padded


def _bilinear_within(faces, face, u, v):
    size = faces.shape[1]
    x = np.clip(u * size - 0.5, 0.0, size - 1.0)
    y = np.clip((1.0 - v) * size - 0.5, 0.0, size - 1.0)
    x0 = np.minimum(np.floor(x).astype(np.int64), size - 1)
    y0 = np.minimum(np.floor(y).astype(np.int64), size - 1)
    x1, y1 = np.minimum(x0 + 1, size - 1), np.minimum(y0 + 1, size - 1)
    fx, fy = (x - x0)[:, None], (y - y0)[:, None]
    top = faces[face, y0, x0] * (1 - fx) + faces[face, y0, x1] * fx
    bottom = faces[face, y1, x0] * (1 - fx) + faces[face, y1, x1] * fx
    return top * (1 - fy) + bottom * fy


def sample_cube(padded, directions) -> np.ndarray:
    """Bilinear lookups of cube-frame ``directions (n, 3)`` in a cube map made by :func:`padded_faces`:
    ``returns (n, C) float32``."""
    d = np.asarray(directions).reshape(-1, 3)
    return _sample_columns(padded, d[:, 0], d[:, 1], d[:, 2])


def _sample_columns(padded, x, y, z):
    """:func:`sample_cube` on the direction's components as separate arrays."""
    size = padded.shape[1] - 2
    side = size + 2
    face, u, v = _face_uv(x, y, z)
    column = u * size + 0.5  # - 0.5 for texel centres, + 1 for the border
    row = size + 0.5 - v * size
    x0 = np.clip(np.floor(column), 0, size).astype(np.int64)
    y0 = np.clip(np.floor(row), 0, size).astype(np.int64)
    fx = np.clip(column - x0, 0.0, 1.0).astype(np.float32)[:, None]
    fy = np.clip(row - y0, 0.0, 1.0).astype(np.float32)[:, None]
    flat = padded.reshape(-1, padded.shape[3])
    index = (face * side + y0) * side + x0
    top = flat.take(index, axis=0)
    top += (flat.take(index + 1, axis=0) - top) * fx
    bottom = flat.take(index + side, axis=0)
    bottom += (flat.take(index + side + 1, axis=0) - bottom) * fx
    top += (bottom - top) * fy
    return top


def _bilinear_image(image, x, y):
    """``image (H, W, C)`` at positions ``x, y`` in texel units (texel centres at + 0.5), rows from the
    top; x wraps (a longitude, or a sphere map's angle), y clamps."""
    height, width = image.shape[:2]
    x = x - 0.5
    y = np.clip(y - 0.5, 0.0, height - 1.0)
    x0 = np.floor(x).astype(np.int64)
    y0 = np.minimum(np.floor(y).astype(np.int64), height - 1)
    fx, fy = (x - x0)[:, None].astype(np.float32), (y - y0)[:, None].astype(np.float32)
    x0, x1 = np.mod(x0, width), np.mod(x0 + 1, width)
    y1 = np.minimum(y0 + 1, height - 1)
    top = image[y0, x0] * (1 - fx) + image[y0, x1] * fx
    bottom = image[y1, x0] * (1 - fx) + image[y1, x1] * fx
    return top * (1 - fy) + bottom * fy


def _resample(shape, channels, directions_of, lookup, supersample) -> np.ndarray:
    """An image ``shape = (H, W)`` whose texel (row from the top, column) is the mean of ``lookup`` over
    ``supersample`` x ``supersample`` directions ``directions_of(rows, columns)`` (positions in texels)."""
    supersample = _check_supersample(supersample)
    height, width = shape
    out = np.zeros((height * width, channels), dtype=np.float32)
    offsets = (np.arange(supersample) + 0.5) / supersample
    rows_per_chunk = max(1, _CHUNK // max(width * supersample * supersample, 1))
    for first in range(0, height, rows_per_chunk):
        rows = np.arange(first, min(height, first + rows_per_chunk))
        block = np.zeros((rows.size * width, channels), dtype=np.float32)
        for dy in offsets:
            for dx in offsets:
                r, c = np.meshgrid(rows + dy, np.arange(width) + dx, indexing="ij")
                block += lookup(directions_of(r.reshape(-1), c.reshape(-1)))
        out[first * width:(first + rows.size) * width] = block / (supersample * supersample)
    return out.reshape(height, width, channels)


def cube_to_equirect(faces, width: int, height: int | None = None, supersample: int = 1) -> np.ndarray:
    """A cube map as the equirectangular image Blender's World Environment Texture reads:
    ``returns (height, width, C) float32``, row 0 at the top (+Z); ``height`` defaults to width / 2.

    Directions come row by row from the latitude's and the longitude's sines and cosines (no per-texel
    trigonometry), in single precision, on a thread per core (NumPy lets go of Python's lock)."""
    padded = padded_faces(faces)
    width = int(width)
    height = int(height or max(1, width // 2))
    _check_size(width, height)
    supersample = _check_supersample(supersample)
    channels = padded.shape[3]
    out = np.empty((height, width, channels), dtype=np.float32)
    offsets = (np.arange(supersample) + 0.5) / supersample
    longitudes = [2 * np.pi * (0.5 - (np.arange(width) + dx) / width) for dx in offsets]
    cos_phi = [np.cos(phi).astype(np.float32) for phi in longitudes]
    sin_phi = [np.sin(phi).astype(np.float32) for phi in longitudes]
    rows_per_chunk = max(1, _CHUNK // width)

    def work(first):
        rows = np.arange(first, min(height, first + rows_per_chunk))
        block = None
        for dy in offsets:
            theta = np.pi * (0.5 - (rows + dy) / height)
            cos_theta = np.cos(theta).astype(np.float32)[:, None]
            sin_theta = np.sin(theta).astype(np.float32)[:, None]
            for k in range(supersample):
                # Blender (X, Y, Z) = (cos t cos p, cos t sin p, sin t); the cube frame is (X, Z, -Y).
                x = (cos_theta * cos_phi[k]).reshape(-1)
                y = np.broadcast_to(sin_theta, (rows.size, width)).reshape(-1)
                z = (-(cos_theta * sin_phi[k])).reshape(-1)
                sampled = _sample_columns(padded, x, y, z)
                block = sampled if block is None else block + sampled
        if supersample > 1:
            block *= 1.0 / (supersample * supersample)
        out[rows[0]:rows[-1] + 1] = block.reshape(rows.size, width, channels)

    with ThreadPoolExecutor(max_workers=_threads()) as pool:
        list(pool.map(work, range(0, height, rows_per_chunk)))
    return out


def _threads() -> int:
    return max(1, min(8, os.cpu_count() or 1))


def _check_supersample(supersample) -> int:
    supersample = int(supersample)
    if supersample < 1 or supersample > 8:
        raise OptionError(f"Supersampling is 1 to 8 samples a side, not {supersample}")
    return supersample


def equirect_to_cube(equirect, size: int, supersample: int = 1) -> np.ndarray:
    """An equirectangular image (row 0 at the top, as the Environment Texture reads it) as a cube map
    ``(6, size, size, C) float32``."""
    image = _check_image(equirect)
    height, width = image.shape[:2]

    def lookup(directions):
        columns, rows = equirect_position(cube_to_blender(directions), width, height)
        return _bilinear_image(image, columns, rows)

    return _faces_from(lookup, int(size), image.shape[2], supersample)


def cube_to_sphere_map(faces, size: int, supersample: int = 1) -> np.ndarray:
    """A cube map as a sphere (reflection) map ``(size, size, C) float32``, row 0 at the top (v = 1)."""
    padded = padded_faces(faces)
    size = int(size)
    _check_size(size, size)
    return _resample((size, size), padded.shape[3],
                     lambda rows, columns: blender_to_cube(sphere_map_direction(columns / size, 1.0 - rows / size)),
                     lambda directions: sample_cube(padded, directions), supersample)


def sphere_map_to_cube(sphere, size: int, supersample: int = 1) -> np.ndarray:
    """A sphere map (row 0 at the top) as a cube map ``(6, size, size, C) float32``."""
    image = _check_image(sphere)
    height, width = image.shape[:2]

    def lookup(directions):
        u, v = sphere_map_uv(cube_to_blender(directions))
        return _bilinear_image(image, u * width, (1.0 - v) * height)

    return _faces_from(lookup, int(size), image.shape[2], supersample)


def _faces_from(lookup, size, channels, supersample) -> np.ndarray:
    _check_size(size, size)
    faces = np.empty((6, size, size, channels), dtype=np.float32)
    for face in range(6):
        faces[face] = _resample((size, size), channels,
                                lambda rows, columns, face=face: cube_direction(face, columns / size,
                                                                                1.0 - rows / size),
                                lookup, supersample)
    return faces


def _check_image(image) -> np.ndarray:
    image = np.asarray(image, dtype=np.float32)
    if image.ndim == 2:
        image = image[:, :, None]
    if image.ndim != 3 or 0 in image.shape:
        raise OptionError(f"An image is (H, W, C), not {image.shape}")
    return image


def _check_size(width, height):
    if not (1 <= width <= 16384 and 1 <= height <= 16384):
        raise OptionError(f"An environment map is 1 to 16384 texels a side, not {width} x {height}")


def lookup_reflection(faces, normals, view_dirs) -> np.ndarray:
    """Environment mapping: the colour a mirror shows, the cube map's value along the reflection of the
    Blender-frame ``view_dirs (n, 3)`` (surface to viewer) about unit ``normals (n, 3)``:
    ``returns (n, C) float32``."""
    return sample_cube(padded_faces(faces), blender_to_cube(reflect(normals, view_dirs)))


def assemble(faces, layout: str) -> np.ndarray:
    """The six faces in one image: 'CROSS_HORIZONTAL' (4S x 3S), 'CROSS_VERTICAL' (3S x 4S) or 'STRIP'
    (6S x S, :data:`FACES` order); rows top first, empty cells black. ``returns (H, W, C) float32``."""
    faces = _check_faces(faces)
    size = faces.shape[1]
    if layout == "STRIP":
        return np.concatenate(list(faces), axis=1)
    if layout not in _CROSS:
        raise OptionError(f"A single-image layout is one of CROSS_HORIZONTAL, CROSS_VERTICAL, STRIP, not {layout!r}")
    (columns, rows), cells = _CROSS[layout]
    image = np.zeros((rows * size, columns * size, faces.shape[3]), dtype=np.float32)
    for name, (column, row, turns) in cells.items():
        image[row * size:(row + 1) * size, column * size:(column + 1) * size] = np.rot90(
            faces[FACES.index(name)], turns)
    return image


def disassemble(image, layout: str) -> np.ndarray:
    """The inverse of :func:`assemble`: ``returns faces (6, S, S, C)``."""
    image = _check_image(image)
    if layout == "STRIP":
        size = image.shape[0]
        return np.stack([image[:, k * size:(k + 1) * size] for k in range(6)])
    if layout not in _CROSS:
        raise OptionError(f"A single-image layout is one of CROSS_HORIZONTAL, CROSS_VERTICAL, STRIP, not {layout!r}")
    (columns, rows), cells = _CROSS[layout]
    size = image.shape[1] // columns
    faces = np.empty((6, size, size, image.shape[2]), dtype=np.float32)
    for name, (column, row, turns) in cells.items():
        faces[FACES.index(name)] = np.rot90(image[row * size:(row + 1) * size, column * size:(column + 1) * size],
                                            -turns)
    return faces


def to_engine_faces(faces) -> np.ndarray:
    """The one conversion to engines' cube maps (OpenGL, Vulkan, KTX2, DDS): the faces in the order
    +X, -X, +Y, -Y, +Z, -Z of a Y-up world (the cube frame), each as the OpenGL face selection table reads
    it (s right, t down): ``returns (6, S, S, C)``, rows top first."""
    faces = _check_faces(faces)
    return np.stack([face[:, ::-1] if flip == "columns" else face[::-1] for face, flip in zip(faces, _ENGINE_FLIP,
                                                                                          strict=True)])


def from_engine_faces(faces) -> np.ndarray:
    """The inverse of :func:`to_engine_faces` (each flip is its own inverse)."""
    return to_engine_faces(faces)
