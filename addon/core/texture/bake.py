# SPDX-License-Identifier: GPL-3.0-or-later
"""Bake procedural solid textures into images with NumPy kernels.

:func:`bake_texture` is the one entry point (the operator, the batch pipeline and the benchmarks call it):
rasterise the UV triangles, evaluate the texture at every covered sample's object-space position in
chunks (on a thread pool: NumPy releases the GIL), average the samples of each texel, then extend every
island outward by ``margin`` texels without ever mixing two islands or touching a covered texel.
"""

import os
import sys
from collections.abc import Mapping
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from .. import meshdata
from ..errors import OptionError
from . import bump, procedural, raster, sampling

__all__ = ["memory_needed", "available_memory", "check_request", "default_threads", "bake_texture",
           "bake_height_image", "Interpolated", "bake_attributes", "bake_attribute_bump", "bake_attribute_normal_map",
           "texture_frame", "repeat_copies", "pad_islands", "CHANNELS", "NORMAL_CHANNELS", "MAX_SIDE", "MEMORY_SHARE",
           "SCALE_MODES"]

CHANNELS = ("R", "G", "B", "specular", "alpha", "height")
# With a normal map, its colour follows the other channels.
NORMAL_CHANNELS = ("normal_r", "normal_g", "normal_b")
MAX_SIDE = 16384
# What a bake holds, measured as the process's peak (``bench.py memory``, 2048 to 8192 texels a side, every
# channel set, format and supersampling alike; the files are encoded strip by strip): per texel, the sums of
# the channels (4 bytes each), the sample count, the island (4 each) and the padding's masks, about 16 bytes
# besides the sums; per worker thread, the chunks of samples it evaluates and the ones waiting to be added.
BYTES_PER_TEXEL_BESIDES_SUMS = 16
BYTES_PER_TEXEL = 4 * len(CHANNELS) + BYTES_PER_TEXEL_BESIDES_SUMS
BYTES_PER_WORKER = 56 << 20
# A normal map's chunks also hold the height's gradient, the interpolated frames and the bumped normals.
BYTES_PER_NORMAL_WORKER = 128 << 20
SAMPLES_PER_CHUNK = 1 << 17
# A bake may take at most this share of the memory the machine has free when it starts.
MEMORY_SHARE = 0.9
# Where a texture's features are counted: OBJECT, per unit of object space (a texture's ``scale`` is
# features per unit, so the same settings look alike on parts of one size); FIT, across the object's
# bounding box (``scale`` features along its longest side, so the same settings look alike on a millimetre
# part and a museum scan).
SCALE_MODES = ("OBJECT", "FIT")


# Noise is interpolated in single precision for baking: within 1e-5 of float64, far below an 8- or 16-bit
# file's step or a half float's, and about twice as fast.
NOISE_PRECISION = np.float32


def memory_needed(width: int, height: int, threads=None, channels: int = len(CHANNELS)) -> int:
    """The bytes a ``width`` x ``height`` bake of ``channels`` channels needs at its peak (see
    :data:`BYTES_PER_TEXEL`)."""
    per_texel = 4 * int(channels) + BYTES_PER_TEXEL_BESIDES_SUMS
    # Any other channel count than the plain bake's is a normal map's (with the colour, or from a height image).
    per_worker = BYTES_PER_WORKER if channels == len(CHANNELS) else BYTES_PER_NORMAL_WORKER
    return int(width) * int(height) * per_texel + (threads or default_threads()) * per_worker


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


def check_request(resolution, supersample=1, margin=16, memory_limit=None, threads=None,
                  channels: int = len(CHANNELS)) -> tuple[int, int]:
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
    needed = memory_needed(width, height, threads, channels)
    if memory_limit is None:
        free = available_memory()
        memory_limit = None if free is None else int(free * MEMORY_SHARE)
    if memory_limit is not None and needed > memory_limit:
        raise OptionError(
            f"A {width} x {height} bake needs about {needed / 2**30:.1f} GiB of memory and "
            f"{memory_limit / 2**30:.1f} GiB can be had now; choose a smaller resolution or free some memory"
        )
    return width, height


def default_threads() -> int:
    return max(1, min(8, os.cpu_count() or 1))


def bake_texture(positions, triangles, triangle_uvs, texture, params=None, resolution=(1024, 1024),
                 supersample=1, margin=16, t=0.0, seed=None, threads=None, progress=None,
                 memory_limit=None, repeat=True, scale_mode="OBJECT", normals=None):
    """Bake the procedural ``texture`` over the mesh's UV layout.

    ``positions : (n, 3)`` object-space vertices, ``triangles : (m, 3) int`` vertex indices,
    ``triangle_uvs : (m, 3, 2)`` the UVs of each triangle's corners; ``texture``: a name in
    :data:`procedural.TEXTURES`, ``params`` its parameters; ``resolution``: (width, height);
    ``supersample``: samples per texel along each axis (s x s per texel, averaged); ``margin``: texels of
    padding around each island; ``t``: time; ``repeat``: the image will be read with the REPEAT
    extension, so triangles outside the unit square (seam-repaired or tiled UVs) are baked where they
    wrap to; ``scale_mode``: see :data:`SCALE_MODES`; ``normals``: a :class:`bump.NormalBake` to bake the
    texture's height as a bump into a normal map in the same pass. ``progress(done, total)`` is called
    between chunks and may return False to cancel (then :class:`InterruptedError` is raised).

    ``returns (image (H, W, C) float32, coverage (H, W) bool)``: channels :data:`CHANNELS` (linear colour,
    specular, alpha, height), then with ``normals`` :data:`NORMAL_CHANNELS` (the normal map's colour);
    ``coverage`` marks texels with at least one sample inside a triangle.
    """
    spec = procedural.texture_spec(texture)
    values = spec.resolve(params)
    channels = len(CHANNELS) + (len(NORMAL_CHANNELS) if normals is not None else 0)
    job = _Job.make(positions, triangles, triangle_uvs, resolution, supersample, margin, memory_limit, threads,
                    channels, repeat, normals)
    frame = texture_frame(job.corner_positions, scale_mode)
    corner_points = (job.corner_positions - frame[0]) * frame[1]

    def evaluate(fragments):
        points = np.einsum("fc,fck->fk", fragments.bary, corner_points[fragments.triangle])
        shade = spec.shade(points, values, t, seed, NOISE_PRECISION, gradient=normals is not None)
        columns = [shade.color, shade.specular, shade.alpha, shade.height]
        if normals is not None:
            su, sv = job.su[fragments.triangle], job.sv[fragments.triangle]
            if shade.gradient is not None:
                # d h / d u = g . dP/du, with g per unit of texture space and P in object space.
                gradient = shade.gradient.astype(np.float64) * frame[1]
                slope_u, slope_v = np.einsum("kj,kj->k", gradient, su), np.einsum("kj,kj->k", gradient, sv)
            else:
                slope_u, slope_v = _footprint_slopes(spec, values, t, seed, points, su * frame[1],
                                                     sv * frame[1], job.width, job.height)
            columns.append(bump.bumped_colours(normals, job.source[fragments.triangle], fragments.bary, su, sv,
                                               slope_u, slope_v))
        return np.column_stack(columns)

    return job.run(evaluate, progress)


def bake_height_image(positions, triangles, triangle_uvs, height, normals, resolution=(1024, 1024),
                      supersample=1, margin=16, threads=None, progress=None, memory_limit=None, repeat=True,
                      wrap="REPEAT"):
    """Bake a height image laid out in the UV map into a normal map (Blender's Bump node fed by that
    image through that UV map).

    ``height : (h, w)`` float, row 0 at v = 0, read with ``wrap`` and bilinear filtering; its gradient is
    :func:`bump.height_gradients`, read the same way (:func:`sampling.sample`). ``normals`` a
    :class:`bump.NormalBake`; the other arguments as for :func:`bake_texture`.
    ``returns (image (H, W, 3) float32, coverage (H, W) bool)``, the normal map's colours."""
    slopes = np.stack(bump.height_gradients(height, wrap), axis=2).astype(np.float32)
    job = _Job.make(positions, triangles, triangle_uvs, resolution, supersample, margin, memory_limit, threads,
                    len(NORMAL_CHANNELS), repeat, normals)

    def evaluate(fragments):
        uv = np.einsum("fc,fck->fk", fragments.bary, job.triangle_uvs[fragments.triangle])
        slope = sampling.sample(slopes, uv, wrap)
        return bump.bumped_colours(normals, job.source[fragments.triangle], fragments.bary,
                                   job.su[fragments.triangle], job.sv[fragments.triangle], slope[:, 0], slope[:, 1])

    return job.run(evaluate, progress)


class Interpolated(Mapping):
    """The corner values (name -> ``(m, 3, k)``) of each fragment's ``source`` triangle blended by its
    weights ``bary (s, 3)``: ``(s, k)`` float64 per name, each computed when first read (a node tree that
    reads no normal interpolates none). With ``shift(name, value)`` and ``base`` (another
    :class:`Interpolated`), each value is ``shift`` of ``base``'s."""

    def __init__(self, corner_values: dict, source, bary, shift=None, base=None):
        self.corner_values, self.source, self.bary = corner_values, source, bary
        self.shift, self.base, self.done = shift, base, {}

    def __getitem__(self, name):
        if name not in self.done:
            if self.shift is not None:
                self.done[name] = self.shift(name, self.base[name])
            else:
                self.done[name] = np.einsum("fc,fck->fk", self.bary, self.corner_values[name][self.source])
        return self.done[name]

    def __iter__(self):
        return iter(self.corner_values)

    def __len__(self):
        return len(self.corner_values)


def bake_attributes(positions, triangles, triangle_uvs, corner_values: dict, function, channels: int,
                    resolution=(1024, 1024), supersample=1, margin=16, threads=None, progress=None,
                    memory_limit=None, repeat=True, sample_offset=(0.5, 0.5)):
    """Bake any function of interpolated corner values over the mesh's UV layout (a material's node
    tree, for one).

    ``corner_values``: name -> ``(m, 3, k)`` values at each triangle's corners (object positions,
    normals, other UV maps...), interpolated barycentrically at every sample; ``function(values)`` gets
    the dict of ``(s, k)`` float64 arrays at ``s`` samples and ``returns (s, channels)``. The other
    arguments as for :func:`bake_texture`; ``sample_offset``: where each sample sits in its cell (texel
    centres by default; Cycles' bakes sample at (0.501, 0.502), which parity tests align with).
    ``returns (image (H, W, channels) float32, coverage (H, W))``."""
    job = _Job.make(positions, triangles, triangle_uvs, resolution, supersample, margin, memory_limit, threads,
                    channels, repeat, None)
    job.sample_offset = sample_offset
    corner_values = {name: np.asarray(values, dtype=np.float64) for name, values in corner_values.items()}

    def evaluate(fragments):
        values = Interpolated(corner_values, job.source[fragments.triangle], fragments.bary)
        return np.asarray(function(values), dtype=np.float32).reshape(-1, channels)

    return job.run(evaluate, progress)


def bake_attribute_bump(positions, triangles, triangle_uvs, corner_values: dict, height_function, normals,
                        resolution=(1024, 1024), supersample=1, margin=16, threads=None, progress=None,
                        memory_limit=None, repeat=True, sample_offset=(0.5, 0.5), filter_width=1.0,
                        sign=1.0, attributes=None, attribute_channels: int = 0):
    """A normal map of a height that is any function of interpolated corner values (a node tree feeding
    a Bump node): the height is differentiated along the surface as Blender's Bump node does, one-sided
    over ``filter_width`` of a texel in u and in v (every corner value moved as it changes across its
    triangle), times ``sign`` (-1: inverted), and bumped as :func:`bump.bumped_colours` says.
    ``corner_values``: name -> ``(m, 3, 3)`` (the bake's UV map included as ``'uv'``),
    ``height_function(values) -> (s,)``; ``normals`` a :class:`bump.NormalBake`; the rest as for
    :func:`bake_attributes`. With ``attributes(values) -> (s, attribute_channels)`` other maps are baked in
    the same pass (one rasterising, padding and interpolation for all), their channels first.
    ``returns (colours (H, W, attribute_channels + 3) float32, coverage (H, W))``."""
    job = _Job.make(positions, triangles, triangle_uvs, resolution, supersample, margin, memory_limit, threads,
                    attribute_channels + len(NORMAL_CHANNELS), repeat, normals)
    job.sample_offset = sample_offset
    corner_values = {name: np.asarray(values, dtype=np.float64) for name, values in corner_values.items()}
    # How each value changes per unit of u and of v across its triangle (the UVs before any tile copy).
    original_uvs = np.asarray(triangle_uvs, dtype=np.float64)
    slopes = {name: bump.triangle_tangents(values, original_uvs) for name, values in corner_values.items()}
    steps = (filter_width / job.width, filter_width / job.height)

    def evaluate(fragments):
        source = job.source[fragments.triangle]
        values = Interpolated(corner_values, source, fragments.bary)
        here = np.asarray(height_function(values), dtype=np.float64)
        derivatives = []
        for axis, step in enumerate(steps):
            ahead = Interpolated(corner_values, source, fragments.bary,
                                 lambda name, value, axis=axis, step=step: value + step * slopes[name][axis][source],
                                 values)
            derivatives.append(sign * (np.asarray(height_function(ahead), dtype=np.float64) - here) / step)
        colours = bump.bumped_colours(normals, source, fragments.bary, job.su[fragments.triangle],
                                      job.sv[fragments.triangle], derivatives[0], derivatives[1])
        if attributes is None:
            return colours
        others = np.asarray(attributes(values), dtype=np.float32).reshape(-1, attribute_channels)
        return np.concatenate([others, colours], axis=1)

    return job.run(evaluate, progress)


def bake_attribute_normal_map(positions, triangles, triangle_uvs, corner_values: dict, colour_function, normals,
                              strength: float, resolution=(1024, 1024), supersample=1, margin=16, threads=None,
                              progress=None, memory_limit=None, repeat=True, sample_offset=(0.5, 0.5),
                              space: str = "TANGENT"):
    """A normal map of what a Normal Map node in ``space`` at ``strength`` makes of a colour that is any
    function of interpolated corner values (:func:`bump.normal_map_colours`); ``colour_function(values) ->
    (s, 3)``, ``normals`` a :class:`bump.NormalBake` (tangent space); the rest as for
    :func:`bake_attributes`. ``returns (colours (H, W, 3) float32, coverage (H, W))``."""
    job = _Job.make(positions, triangles, triangle_uvs, resolution, supersample, margin, memory_limit, threads,
                    len(NORMAL_CHANNELS), repeat, normals)
    job.sample_offset = sample_offset
    corner_values = {name: np.asarray(values, dtype=np.float64) for name, values in corner_values.items()}

    def evaluate(fragments):
        source = job.source[fragments.triangle]
        colour = np.asarray(colour_function(Interpolated(corner_values, source, fragments.bary)),
                            dtype=np.float32).reshape(-1, 3)
        return bump.normal_map_colours(normals, source, fragments.bary, colour, strength, space)

    return job.run(evaluate, progress)


def texture_frame(points, scale_mode: str = "OBJECT") -> tuple[np.ndarray, float]:
    """Where a solid texture is evaluated: ``returns (low (3,), factor)`` with the texture's point
    ``(p - low) * factor``: the object's own coordinates (OBJECT), or its box moved to the origin and its
    longest side scaled to 1 (FIT). ``points (..., 3)``."""
    if scale_mode == "OBJECT":
        return np.zeros(3), 1.0
    if scale_mode != "FIT":
        raise OptionError(f"The scale mode must be one of {SCALE_MODES}, not {scale_mode!r}")
    flat = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    if not flat.size:
        return np.zeros(3), 1.0
    low, high = meshdata.column_bounds(flat)
    size = float((high - low).max())
    return low, 1.0 / (size if size > 0 else 1.0)


def _footprint_slopes(spec, values, t, seed, points, su, sv, width, height):
    """A step texture's height differentiated over a texel's footprint: central differences half a texel
    along u and along v (``su, sv`` the tangents in texture space per unit of UV), as a renderer's bump
    does over a pixel's. ``returns (slope_u, slope_v) (k,)``."""
    slopes = []
    for tangent, step in ((su, 0.5 / width), (sv, 0.5 / height)):
        ahead = spec.shade(points + step * tangent, values, t, seed, NOISE_PRECISION).height
        behind = spec.shade(points - step * tangent, values, t, seed, NOISE_PRECISION).height
        slopes.append((ahead.astype(np.float64) - behind) / (2 * step))
    return slopes


class _Job:
    """One bake's checked inputs and its rasterise, evaluate, average and pad loop."""

    @classmethod
    def make(cls, positions, triangles, triangle_uvs, resolution, supersample, margin, memory_limit, threads,
             channels, repeat, normals):
        job = cls()
        job.width, job.height = check_request(resolution, supersample, margin, memory_limit, threads, channels)
        job.supersample, job.margin, job.threads, job.channels = supersample, margin, threads, channels
        job.sample_offset = (0.5, 0.5)  # texel centres (see raster.FragmentPlan)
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
        if normals is not None:
            normals.check(triangles.shape[0])
        island_of_triangle = raster.uv_islands(triangle_uvs)
        source = np.arange(triangles.shape[0])
        if repeat:
            source, triangle_uvs = repeat_copies(triangle_uvs)
        job.source, job.triangle_uvs = source, triangle_uvs
        job.corner_positions = corner_positions[source]
        job.island_of_triangle = island_of_triangle[source]
        if normals is not None:
            job.su, job.sv = bump.triangle_tangents(job.corner_positions, triangle_uvs)
        job.normals = normals
        return job

    def run(self, evaluate, progress):
        width, height, supersample = self.width, self.height, self.supersample
        n_texels = width * height
        sums = np.zeros((n_texels, self.channels), dtype=np.float32)
        counts = np.zeros(n_texels, dtype=np.int32)
        island = np.full(n_texels, -1, dtype=np.int32)
        chunks = raster.FragmentPlan(self.triangle_uvs, (width, height), supersample, SAMPLES_PER_CHUNK,
                                     self.sample_offset)

        def work(group):
            fragments = chunks.cover(group)
            return fragments, evaluate(fragments)

        total = len(chunks)
        done = 0
        workers = self.threads or default_threads()
        with ThreadPoolExecutor(max_workers=workers) as pool:
            pending = []
            for group in chunks.groups:
                pending.append(pool.submit(work, group))
                if len(pending) >= 2 * workers:
                    done = _accumulate(pending.pop(0).result(), sums, counts, island, self.island_of_triangle,
                                       supersample, done, total, progress)
            for future in pending:
                done = _accumulate(future.result(), sums, counts, island, self.island_of_triangle, supersample,
                                   done, total, progress)
        coverage = counts > 0
        image = sums  # averaged in place: one image-sized buffer, not two
        np.divide(sums, counts[:, None], out=image, where=coverage[:, None])
        if self.normals is not None and supersample > 1:
            _renormalize(image[:, -3:], self.normals.green)
        if self.margin:
            pad_islands(image, coverage, island, width, height, self.margin)
        return image.reshape(height, width, self.channels), coverage.reshape(height, width)


def _renormalize(colours, green) -> None:
    """Averaged normal-map colours made unit normals again, in place, strip by strip."""
    step = 1 << 18
    for first in range(0, colours.shape[0], step):
        strip = colours[first:first + step]
        strip[:] = bump.encode(bump.decode(strip, green), green)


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
