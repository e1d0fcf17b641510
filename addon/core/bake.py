# SPDX-License-Identifier: GPL-3.0-or-later
"""Bake procedural solid textures into images with NumPy kernels.

:func:`bake_texture` is the one entry point (the operator, the batch pipeline and the benchmarks call it):
rasterise the UV triangles, evaluate the texture at every covered sample's object-space position in
chunks (on a thread pool: NumPy releases the GIL), average the samples of each texel, then extend every
island outward by ``margin`` texels without ever mixing two islands or touching a covered texel.
"""

import os
import sys
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from . import procedural, raster
from .errors import OptionError

CHANNELS = ("R", "G", "B", "specular", "alpha")
MAX_SIDE = 16384
# What a bake holds, measured as the process's peak (``bench.py bake``, 2048 to 8192 texels a side, every
# channel set, format and supersampling alike; the files are encoded strip by strip): per texel, the sums of
# five channels (20 bytes), the sample count, the island (4 each) and the padding's masks, about 34 bytes
# in all; per worker thread, the chunks of samples it evaluates and the ones waiting to be added.
BYTES_PER_TEXEL = 36
BYTES_PER_WORKER = 56 << 20
SAMPLES_PER_CHUNK = 1 << 17
# A bake may take at most this share of the memory the machine has free when it starts.
MEMORY_SHARE = 0.9
# Where a texture's features are counted: OBJECT, per unit of object space (a texture's ``scale`` is
# features per unit, so the same settings look alike on parts of one size); FIT, across the object's
# bounding box (``scale`` features along its longest side, so the same settings look alike on a millimetre
# part and a museum scan).
SCALE_MODES = ("OBJECT", "FIT")


def texture_points(points, scale_mode: str = "OBJECT") -> np.ndarray:
    """The points at which a solid texture is evaluated: ``points (..., 3)`` as they are (OBJECT), or moved
    and scaled so that their box starts at the origin and its longest side is 1 (FIT)."""
    points = np.asarray(points, dtype=np.float64)
    if scale_mode == "OBJECT":
        return points
    if scale_mode != "FIT":
        raise OptionError(f"The scale mode must be one of {SCALE_MODES}, not {scale_mode!r}")
    flat = points.reshape(-1, 3)
    if not flat.size:
        return points
    low = flat.min(axis=0)
    size = float((flat.max(axis=0) - low).max())
    return (points - low) / (size if size > 0 else 1.0)
# Noise is interpolated in single precision for baking: within 1e-5 of float64, far below an 8- or 16-bit
# file's step or a half float's, and about twice as fast.
NOISE_PRECISION = np.float32


def memory_needed(width: int, height: int, threads=None) -> int:
    """The bytes a ``width`` x ``height`` bake needs at its peak (see :data:`BYTES_PER_TEXEL`)."""
    return int(width) * int(height) * BYTES_PER_TEXEL + (threads or _default_threads()) * BYTES_PER_WORKER


def available_memory() -> int | None:
    """The memory this machine has free now, in bytes (None where it cannot be told)."""
    try:
        with open("/proc/meminfo") as handle:  # Linux: what can be had without swapping
            for line in handle:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    if sys.platform == "win32":
        import ctypes  # noqa: PLC0415

        class _Status(ctypes.Structure):
            _fields_ = [("length", ctypes.c_ulong), ("load", ctypes.c_ulong), ("total", ctypes.c_ulonglong),
                        ("free", ctypes.c_ulonglong), ("page_total", ctypes.c_ulonglong),
                        ("page_free", ctypes.c_ulonglong), ("virtual_total", ctypes.c_ulonglong),
                        ("virtual_free", ctypes.c_ulonglong), ("extended", ctypes.c_ulonglong)]

        status = _Status(length=ctypes.sizeof(_Status))
        if ctypes.windll.kernel32.GlobalMemoryStatusEx(ctypes.byref(status)):
            return int(status.free)
        return None
    try:  # macOS and other Unixes: free pages (a lower bound: macOS also frees cached pages on demand)
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


def check_request(resolution, supersample=1, margin=16, memory_limit=None, threads=None) -> tuple[int, int]:
    """Reject absurd requests before any work: ``returns (width, height)`` or raises :class:`OptionError`.

    ``memory_limit``: bytes the bake may use (default: :data:`MEMORY_SHARE` of the memory free now)."""
    try:
        width, height = (int(value) for value in resolution)
    except (TypeError, ValueError):
        raise OptionError(f"resolution must be two whole numbers, not {resolution!r}") from None
    if not (1 <= width <= MAX_SIDE and 1 <= height <= MAX_SIDE):
        raise OptionError(f"A baked image must be 1 to {MAX_SIDE} texels on each side, not {width} x {height}")
    if int(supersample) != supersample or not 1 <= supersample <= 8:
        raise OptionError(f"Supersampling must be a whole number from 1 to 8, not {supersample}")
    if int(margin) != margin or not 0 <= margin <= 1024:
        raise OptionError(f"The margin must be a whole number of texels from 0 to 1024, not {margin}")
    needed = memory_needed(width, height, threads)
    if memory_limit is None:
        free = available_memory()
        memory_limit = None if free is None else int(free * MEMORY_SHARE)
    if memory_limit is not None and needed > memory_limit:
        raise OptionError(
            f"A {width} x {height} bake needs about {needed / 2**30:.1f} GiB of memory and "
            f"{memory_limit / 2**30:.1f} GiB can be had now; choose a smaller resolution or free some memory"
        )
    return width, height


def _default_threads() -> int:
    return max(1, min(8, os.cpu_count() or 1))


def bake_texture(positions, triangles, triangle_uvs, texture, params=None, resolution=(1024, 1024),
                 supersample=1, margin=16, t=0.0, seed=None, threads=None, progress=None,
                 memory_limit=None, repeat=True, scale_mode="OBJECT"):
    """Bake the procedural ``texture`` over the mesh's UV layout.

    ``positions : (n, 3)`` object-space vertices, ``triangles : (m, 3) int`` vertex indices,
    ``triangle_uvs : (m, 3, 2)`` the UVs of each triangle's corners; ``texture``: a name in
    :data:`procedural.TEXTURES`, ``params`` its parameters; ``resolution``: (width, height);
    ``supersample``: samples per texel along each axis (s x s per texel, averaged); ``margin``: texels of
    padding around each island; ``t``: time; ``repeat``: the image will be read with the REPEAT
    extension, so triangles outside the unit square (seam-repaired or tiled UVs) are baked where they
    wrap to; ``scale_mode``: see :data:`SCALE_MODES`. ``progress(done, total)`` is called between chunks
    and may return False to cancel (then :class:`InterruptedError` is raised).

    ``returns (image (H, W, 5) float32, coverage (H, W) bool)``: channels :data:`CHANNELS` (linear colour,
    specular, alpha); ``coverage`` marks texels with at least one sample inside a triangle.
    """
    width, height = check_request(resolution, supersample, margin, memory_limit, threads)
    spec = procedural.texture_spec(texture)
    values = spec.resolve(params)
    positions = np.asarray(positions, dtype=np.float64)
    triangles = np.asarray(triangles, dtype=np.int64)
    triangle_uvs = np.asarray(triangle_uvs, dtype=np.float64)
    if triangles.ndim != 2 or triangles.shape[1] != 3 or triangle_uvs.shape != (triangles.shape[0], 3, 2):
        raise OptionError("triangles must be (m, 3) and triangle UVs (m, 3, 2) for the same m")
    if triangles.size and (triangles.min() < 0 or triangles.max() >= positions.shape[0]):
        raise OptionError("a triangle points at a vertex that does not exist")
    corner_positions = positions[triangles]  # (m, 3, 3)
    if not np.isfinite(corner_positions).all():
        raise OptionError("the mesh has vertices with NaN or infinite coordinates")
    corner_positions = texture_points(corner_positions, scale_mode)

    n_texels = width * height
    sums = np.zeros((n_texels, len(CHANNELS)), dtype=np.float32)
    counts = np.zeros(n_texels, dtype=np.int32)
    island_of_triangle = raster.uv_islands(triangle_uvs)
    island = np.full(n_texels, -1, dtype=np.int32)
    if repeat:
        source, triangle_uvs = repeat_copies(triangle_uvs)
        corner_positions, island_of_triangle = corner_positions[source], island_of_triangle[source]

    def evaluate(group):
        fragments = chunks.cover(group)
        points = np.einsum("fc,fck->fk", fragments.bary, corner_positions[fragments.triangle])
        color, specular, alpha = spec.evaluate(points, values, t, seed, NOISE_PRECISION)
        return fragments, np.column_stack([color, specular, alpha])

    chunks = raster.FragmentPlan(triangle_uvs, (width, height), supersample, SAMPLES_PER_CHUNK)
    total = len(chunks)
    done = 0
    workers = threads or _default_threads()
    with ThreadPoolExecutor(max_workers=workers) as pool:
        pending = []
        for group in chunks.groups:
            pending.append(pool.submit(evaluate, group))
            if len(pending) >= 2 * workers:
                done = _accumulate(pending.pop(0).result(), sums, counts, island, island_of_triangle,
                                   supersample, done, total, progress)
        for future in pending:
            done = _accumulate(future.result(), sums, counts, island, island_of_triangle, supersample, done,
                               total, progress)
    coverage = counts > 0
    image = sums  # averaged in place: one image-sized buffer, not two
    np.divide(sums, counts[:, None], out=image, where=coverage[:, None])
    if margin:
        pad_islands(image, coverage, island, width, height, margin)
    return image.reshape(height, width, len(CHANNELS)), coverage.reshape(height, width)


def repeat_copies(triangle_uvs) -> tuple[np.ndarray, np.ndarray]:
    """Every triangle shifted by whole units so that together the copies cover its part of each tile
    in the unit square: ``returns (source (k,) int64, uvs (k, 3, 2))``."""
    lower = np.floor(triangle_uvs.min(axis=1))
    upper = np.floor(np.nextafter(triangle_uvs.max(axis=1), -np.inf))
    finite = np.isfinite(lower).all(axis=1) & np.isfinite(upper).all(axis=1)
    lower = np.where(finite[:, None], lower, 0).astype(np.int64)
    upper = np.where(finite[:, None], np.maximum(upper, lower), 0).astype(np.int64)
    span = upper - lower + 1
    copies = span[:, 0] * span[:, 1]
    if (copies == 1).all() and not lower.any():
        return np.arange(triangle_uvs.shape[0]), triangle_uvs
    if copies.sum() > 64 * triangle_uvs.shape[0] + 1024:
        raise OptionError("The UVs span too many tiles to bake; bake them without tiling")
    source = np.repeat(np.arange(triangle_uvs.shape[0]), copies)
    local = np.arange(source.shape[0]) - np.repeat(np.cumsum(copies) - copies, copies)
    shift = np.stack([lower[source, 0] + local % span[source, 0], lower[source, 1] + local // span[source, 0]], 1)
    return source, triangle_uvs[source] - shift[:, None, :]


def _accumulate(result, sums, counts, island, island_of_triangle, supersample, done, total, progress):
    fragments, samples = result
    if supersample == 1:
        # One sample per texel: plain stores. Where UV triangles overlap, the later triangle wins (as in a
        # Cycles bake); the order is the triangles' order, so the result is deterministic.
        sums[fragments.texel] = samples
        counts[fragments.texel] = 1
        island[fragments.texel] = island_of_triangle[fragments.triangle]
    else:
        texel, inverse = np.unique(fragments.texel, return_inverse=True)
        for channel in range(samples.shape[1]):
            sums[texel, channel] += np.bincount(inverse, weights=samples[:, channel], minlength=texel.size)
        counts[texel] += np.bincount(inverse, minlength=texel.size).astype(np.int32)
        np.maximum.at(island, fragments.texel, island_of_triangle[fragments.triangle].astype(np.int32))
    done += 1
    if progress is not None and progress(done, total) is False:
        raise InterruptedError("The bake was cancelled")
    return done


# Neighbour order for padding: the four edge neighbours first, then the diagonals.
_NEIGHBOURS = ((0, 1), (0, -1), (1, 0), (-1, 0), (1, 1), (1, -1), (-1, 1), (-1, -1))


def pad_islands(image, coverage, island, width, height, margin) -> None:
    """Extend each island outward by ``margin`` texels, in place.

    Ring by ring, every empty texel next to a filled one copies the value (and island) of its first
    filled neighbour in a fixed order, so values never mix between islands, covered texels never change,
    and the result is deterministic. Only the frontier is visited, so the cost follows the islands'
    perimeter, not the image size. ``image : (H * W, C)``, ``coverage``, ``island : (H * W,)``.
    """
    filled = coverage.copy()
    grid = filled.reshape(height, width)
    border = np.zeros_like(grid)
    empty = ~grid
    border[:-1] |= empty[1:]
    border[1:] |= empty[:-1]
    border[:, :-1] |= empty[:, 1:]
    border[:, 1:] |= empty[:, :-1]
    frontier = np.flatnonzero(grid & border)
    for _ in range(int(margin)):
        if frontier.size == 0:
            break
        row, column = np.divmod(frontier, width)
        candidates, sources = [], []
        for dy, dx in _NEIGHBOURS:
            r, c = row + dy, column + dx
            inside = (r >= 0) & (r < height) & (c >= 0) & (c < width)
            target = r[inside] * width + c[inside]
            free = ~filled[target]
            candidates.append(target[free])
            sources.append(frontier[inside][free])
        candidate = np.concatenate(candidates)
        source = np.concatenate(sources)
        frontier, first = np.unique(candidate, return_index=True)
        image[frontier] = image[source[first]]
        island[frontier] = island[source[first]]
        filled[frontier] = True
