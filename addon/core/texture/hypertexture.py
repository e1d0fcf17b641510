# SPDX-License-Identifier: GPL-3.0-or-later
"""Hypertextures (Perlin and Hoffert, 1989): densities in a shell around a surface, sampled on a voxel grid.

A hypertexture is a density ``D(d, p)`` over the signed distance d to the surface (negative inside) and
the point p: the distance sets the shell, Perlin and Hoffert's ``bias`` and ``gain`` shape it, and a
solid texture modulates it. Each one is described declaratively (:class:`HypertextureSpec`, with the same
:class:`procedural.Param` as the solid textures), so the panel and the batch are generated from it.

Grids are ``(nx, ny, nz)`` float32 arrays of signed distance in object units, sampled at voxel centres
``origin + (i, j, k) * voxel``; densities come out the same shape, in [0, 1].
"""

import math
from dataclasses import dataclass, field
from statistics import NormalDist

import numpy as np

from ..errors import OptionError
from . import bake, procedural
from .procedural import Param

__all__ = ["bias", "gain", "Field", "HypertextureSpec", "hypertexture_spec", "grid_shape", "memory_needed",
           "check_grid", "densities", "HYPERTEXTURES"]

# What a density needs per voxel: the distance (4 bytes), the density and, for fire, the temperature (4
# each), and the surface frame and noise of the slab at work (about 60 bytes a voxel of one slab).
BYTES_PER_VOXEL = 12
SLAB_BYTES_PER_VOXEL = 64
MAX_VOXELS = 1 << 31


def bias(b, t):
    """Perlin and Hoffert's bias: ``t ** (ln b / ln 0.5)``; ``bias(b, 0.5) = b``, 0 and 1 stay put."""
    t = np.clip(np.asarray(t, dtype=np.float64), 0.0, 1.0)
    b = float(np.clip(b, 1e-6, 1 - 1e-6))
    return np.power(t, math.log(b) / math.log(0.5))


def gain(g, t):
    """Perlin and Hoffert's gain: ``bias(1 - g, 2t) / 2`` below one half, ``1 - bias(1 - g, 2 - 2t) / 2``
    above; ``gain(g, 0.5) = 0.5``, and g = 0.5 leaves t as it is."""
    t = np.clip(np.asarray(t, dtype=np.float64), 0.0, 1.0)
    low = bias(1.0 - g, 2.0 * t) / 2.0
    high = 1.0 - bias(1.0 - g, 2.0 - 2.0 * t) / 2.0
    return np.where(t < 0.5, low, high)


@dataclass(frozen=True)
class Field:
    """What a density sees on a slab of voxels: ``distance (n,)``, object-space ``points (n, 3)``, the
    outward ``normals (n, 3)`` (the distance's gradient) and the nearest ``surface`` points ``(n, 3)``."""

    distance: np.ndarray
    points: np.ndarray
    normals: np.ndarray
    surface: np.ndarray


@dataclass(frozen=True)
class HypertextureSpec:
    """A hypertexture: its name, a label and description for people, its parameters, whether it has a
    temperature (emission) besides its density, and its function ``(field, values, t, seed) -> (density,
    temperature or None)``."""

    name: str
    label: str
    description: str
    params: tuple
    hot: bool
    function: object = field(repr=False, compare=False)

    def resolve(self, params=None) -> dict:
        """Defaults filled in and every value checked (see :func:`procedural.resolve_params`)."""
        return procedural.resolve_params(self.name, self.params, params)

    @property
    def shell(self) -> str:
        """The name of the parameter that sets how far above the surface the density reaches."""
        return self.params[0].name


def _noise(points, scale, t, seed, octaves=1, absolute=False):
    return procedural.layered(points * scale, octaves, 2.0, 0.5, t, seed, np.float32, absolute)


def _soft_shell(f: Field, v, t, seed):
    height = np.clip(1.0 - f.distance / v["thickness"], 0.0, 1.0)
    height = np.clip(height + v["noise"] * _noise(f.points, v["noise_scale"], t, seed, 3), 0.0, 1.0)
    density = gain(v["gain"], bias(v["bias"], height))
    return np.where(f.distance <= 0, 1.0, np.where(f.distance >= v["thickness"], 0.0, density)), None


# Perlin noise's spread (its standard deviation over space, measured): with it the noise level above which
# a given share of the surface lies, since the noise's values are spread about like a normal law's.
NOISE_SPREAD = 0.27


def _fur(f: Field, v, t, seed):
    # Strands: noise over the surface point only, so each strand runs straight along the normal; they grow
    # where the noise is above the level that leaves ``coverage`` of the surface above it.
    level = NOISE_SPREAD * NormalDist().inv_cdf(1.0 - min(max(v["coverage"], 1e-4), 1 - 1e-4))
    above = (_noise(f.surface, v["density_scale"], 0.0, seed) - level) / (0.25 * NOISE_SPREAD)
    strand = np.clip(above, 0.0, 1.0)
    along = np.clip(f.distance / v["length"], 0.0, 1.0)
    density = strand * bias(v["bias"], 1.0 - along)
    return np.where((f.distance < 0) | (f.distance > v["length"]), 0.0, density), None


def _fire(f: Field, v, t, seed):
    rising = f.points - np.array([0.0, 0.0, v["speed"] * t])  # the turbulence moves up (+Z) as time goes on
    turbulence = procedural.layered(rising * v["scale"], v["octaves"], 2.0, 0.5, 0.0, seed, np.float32, True)
    turbulence /= sum(0.5 ** o for o in range(int(v["octaves"])))
    height = np.clip(1.0 - f.distance / v["height"], 0.0, 1.0)
    flame = np.clip(height - v["flicker"] * turbulence, 0.0, 1.0)
    density = gain(v["gain"], bias(v["bias"], flame))
    density = np.where((f.distance < 0) | (f.distance > v["height"]), 0.0, density)
    return density, density * height  # hot near the surface, cooling as it rises


def _moss(f: Field, v, t, seed):
    relief = 0.5 + 0.5 * procedural.layered(f.surface * v["scale"], 4, 2.0, 0.5, t, seed, np.float32, False)
    top = v["thickness"] * np.clip(relief, 0.0, 1.0)
    density = np.clip((top - f.distance) / max(v["softness"], 1e-9), 0.0, 1.0)  # solid below, empty above
    return np.where(f.distance < 0, 0.0, density), None


def _shell(name, default, description):
    return Param(name, "float", default, 1e-6, 1e6, description)


HYPERTEXTURES = {spec.name: spec for spec in (
    HypertextureSpec("SOFT_SHELL", "Soft Shell", "A fuzzy object: density falling from 1 at the surface to 0 at "
                     "the shell's thickness, shaped by bias and gain and stirred by noise",
                     (_shell("thickness", 0.2, "How far above the surface the density reaches (object units)"),
                      Param("bias", "float", 0.5, 0.01, 0.99, "Perlin and Hoffert's bias: below 0.5 thinner"),
                      Param("gain", "float", 0.5, 0.01, 0.99, "Perlin and Hoffert's gain: above 0.5 a harder edge"),
                      Param("noise", "float", 0.3, 0.0, 2.0, "How much noise moves the density"),
                      Param("noise_scale", "float", 4.0, 1e-3, 1e4, "Noise features per object unit")),
                     False, _soft_shell),
    HypertextureSpec("FUR", "Fur", "Thin strands along the normal from fine noise over the surface, thinning "
                     "towards their tips",
                     (_shell("length", 0.15, "Strand length above the surface (object units)"),
                      Param("density_scale", "float", 12.0, 1e-3, 1e5, "Strands per object unit across the surface"),
                      Param("coverage", "float", 0.08, 0.01, 1.0, "Share of the surface strands grow from"),
                      Param("bias", "float", 0.35, 0.01, 0.99, "How fast the strands thin towards their tips")),
                     False, _fur),
    HypertextureSpec("FIRE", "Fire", "Turbulence rising (+Z) over time, hot near the surface: density and "
                     "temperature",
                     (_shell("height", 0.4, "How high the flames reach above the surface (object units)"),
                      Param("scale", "float", 3.0, 1e-3, 1e4, "Turbulence features per object unit"),
                      Param("octaves", "int", 4, 1, 10, "Octaves of turbulence"),
                      Param("flicker", "float", 0.8, 0.0, 4.0, "How much the turbulence tears the flames"),
                      Param("speed", "float", 1.0, -1e3, 1e3, "Object units the turbulence rises per unit of time"),
                      Param("bias", "float", 0.4, 0.01, 0.99, "Perlin and Hoffert's bias of the flame profile"),
                      Param("gain", "float", 0.6, 0.01, 0.99, "Perlin and Hoffert's gain of the flame profile")),
                     True, _fire),
    HypertextureSpec("MOSS", "Moss", "A noise height field above the surface: solid below it, empty above",
                     (_shell("thickness", 0.1, "The tallest moss above the surface (object units)"),
                      Param("scale", "float", 10.0, 1e-3, 1e5, "Tufts per object unit"),
                      Param("softness", "float", 0.01, 1e-6, 1e3, "How soft the top of the moss is (object units)")),
                     False, _moss),
)}


def hypertexture_spec(name: str) -> HypertextureSpec:
    try:
        return HYPERTEXTURES[name]
    except KeyError:
        raise OptionError(f"There is no hypertexture {name!r}; choose one of {', '.join(HYPERTEXTURES)}") from None


def grid_shape(low, high, voxel: float, margin: float) -> tuple[np.ndarray, tuple]:
    """The grid round a box ``[low, high]`` grown by ``margin`` on every side, with cubic voxels of side
    ``voxel``: ``returns (origin (3,) of the first voxel's centre, (nx, ny, nz))``."""
    if not (np.isfinite(voxel) and voxel > 0):
        raise OptionError(f"The voxel size must be a positive length, not {voxel}")
    low = np.asarray(low, dtype=np.float64) - margin
    high = np.asarray(high, dtype=np.float64) + margin
    counts = np.maximum(1, np.ceil((high - low) / voxel - 1e-9).astype(np.int64))  # 2.4 / 0.1 is 24, not 25
    return low + 0.5 * voxel, tuple(int(c) for c in counts)


def memory_needed(shape, hot=False, threads=None) -> int:
    """Bytes a density of ``shape`` voxels needs at its peak: the grids and one slab per thread."""
    voxels = int(np.prod(shape))
    slab = int(shape[0]) * int(shape[1]) * SLAB_BYTES_PER_VOXEL
    return voxels * (BYTES_PER_VOXEL + (4 if hot else 0)) + (threads or bake.default_threads()) * slab


def check_grid(shape, hot=False, memory_limit=None, threads=None) -> None:
    """Refuse a grid too large for this machine before any work, with the size it would need."""
    voxels = int(np.prod(shape))
    if voxels > MAX_VOXELS:
        raise OptionError(f"A {' x '.join(map(str, shape))} grid has {voxels:,} voxels; at most {MAX_VOXELS:,}: "
                          "choose a larger voxel size")
    needed = memory_needed(shape, hot, threads)
    if memory_limit is None:
        free = bake.available_memory()
        memory_limit = None if free is None else int(free * bake.MEMORY_SHARE)
    if memory_limit is not None and needed > memory_limit:
        raise OptionError(f"A {' x '.join(map(str, shape))} grid needs about {needed / 2**30:.1f} GiB of memory and "
                          f"{memory_limit / 2**30:.1f} GiB can be had now; choose a larger voxel size")


def densities(spec: HypertextureSpec, distance, origin, voxel: float, params=None, t=0.0, seed=None,
              progress=None, threads=None):
    """The hypertexture ``spec`` over a grid of signed distances ``distance (nx, ny, nz)`` (object units,
    negative inside) whose first voxel's centre is ``origin``: ``returns (density, temperature or None)``,
    float32 grids of the same shape, computed a z-slab at a time (``progress(done, total)`` may return
    False to cancel: :class:`InterruptedError`)."""
    from concurrent.futures import ThreadPoolExecutor  # noqa: PLC0415

    values = spec.resolve(params)
    distance = np.asarray(distance, dtype=np.float32)
    if distance.ndim != 3:
        raise OptionError(f"A distance grid is (nx, ny, nz), not {distance.shape}")
    nx, ny, nz = distance.shape
    # The outward normal is the distance's gradient (a level set's gradient has unit length).
    density = np.zeros(distance.shape, dtype=np.float32)
    temperature = np.zeros(distance.shape, dtype=np.float32) if spec.hot else None
    xs = origin[0] + voxel * np.arange(nx)
    ys = origin[1] + voxel * np.arange(ny)

    def slab(k):
        low, high = max(k - 1, 0), min(k + 2, nz)
        block = distance[:, :, low:high]
        gx, gy, gz = np.gradient(block, voxel, axis=(0, 1, 2)) if block.shape[2] > 1 else (
            *np.gradient(block, voxel, axis=(0, 1)), np.zeros_like(block))
        index = k - low
        normal = np.stack([gx[:, :, index], gy[:, :, index], gz[:, :, index]], axis=-1).reshape(-1, 3)
        length = np.linalg.norm(normal, axis=1, keepdims=True)
        normal = np.divide(normal, length, out=np.zeros_like(normal), where=length > 0)
        d = block[:, :, index].reshape(-1).astype(np.float64)
        px, py = np.meshgrid(xs, ys, indexing="ij")
        points = np.stack([px.reshape(-1), py.reshape(-1), np.full(px.size, origin[2] + voxel * k)], axis=1)
        surface = points - d[:, None] * normal
        found, heat = spec.function(Field(d, points, normal, surface), values, t, seed)
        density[:, :, k] = np.asarray(found, dtype=np.float32).reshape(nx, ny)
        if temperature is not None:
            temperature[:, :, k] = np.asarray(heat, dtype=np.float32).reshape(nx, ny)

    done = 0
    with ThreadPoolExecutor(max_workers=threads or bake.default_threads()) as pool:
        for _ in pool.map(slab, range(nz)):
            done += 1
            if progress is not None and progress(done, nz) is False:
                raise InterruptedError("The hypertexture was cancelled")
    return density, temperature
