# SPDX-License-Identifier: GPL-3.0-or-later
"""Blender's own noise, vectorised: the Jenkins lookup3 hashes Cycles seeds everything with, its Perlin
noise in 1 to 4 dimensions, the five fractal types of the Noise Texture node and the White Noise node
(CONVENTIONS.md section 8 states the formulas). Arithmetic is single precision, as in Cycles, so the
lattice cells and hashes come out the same.

Arrays: a point set is ``(n, d)`` float32 with ``d`` the dimension; every function returns ``(n,)``
float32 unless it says otherwise.
"""

import numpy as np

__all__ = ["hash_uint", "hash_to_float", "hash_floats", "Lattice", "perlin", "snoise", "random_offset", "Octaves",
           "fbm", "multi_fractal", "hetero_terrain", "hybrid_multi_fractal", "ridged_multi_fractal", "fractal",
           "noise_texture", "white_noise", "hash_cells", "voronoi_octave", "voronoi_distance_to_edge",
           "voronoi_n_sphere_radius", "voronoi_texture", "FRACTALS", "VORONOI_FEATURES", "VORONOI_METRICS"]

_SEEDS = {1: 0xdeadbeef + (1 << 2) + 13, 2: 0xdeadbeef + (2 << 2) + 13, 3: 0xdeadbeef + (3 << 2) + 13,
          4: 0xdeadbeef + (4 << 2) + 13}
_SCALES = {1: 0.2500, 2: 0.6616, 3: 0.9820, 4: 0.8344}  # Perlin's output into about -1..1, per dimension


def _rot(x, k):
    return (x << np.uint32(k)) | (x >> np.uint32(32 - k))


def _final(a, b, c):
    c ^= b
    c -= _rot(b, 14)
    a ^= c
    a -= _rot(c, 11)
    b ^= a
    b -= _rot(a, 25)
    c ^= b
    c -= _rot(b, 16)
    a ^= c
    a -= _rot(c, 4)
    b ^= a
    b -= _rot(a, 14)
    c ^= b
    c -= _rot(b, 24)
    return c


def _mix(a, b, c):
    a -= c
    a ^= _rot(c, 4)
    c += b
    b -= a
    b ^= _rot(a, 6)
    a += c
    c -= b
    c ^= _rot(b, 8)
    b += a
    a -= c
    a ^= _rot(c, 16)
    c += b
    b -= a
    b ^= _rot(a, 19)
    a += c
    c -= b
    c ^= _rot(b, 4)
    b += a
    return a, b, c


def hash_uint(*keys) -> np.ndarray:
    """Jenkins' lookup3 hash of 1 to 4 ``uint32`` arrays (Cycles' ``hash_uint``..``hash_uint4``)."""
    keys = [np.asarray(key).astype(np.uint32) for key in keys]
    shape = np.broadcast(*keys).shape
    start = np.uint32(_SEEDS[len(keys)] & 0xFFFFFFFF)
    a, b, c = (np.full(shape, start, dtype=np.uint32) for _ in range(3))
    with np.errstate(over="ignore"):
        if len(keys) == 4:
            a += keys[0]
            b += keys[1]
            c += keys[2]
            a, b, c = _mix(a, b, c)
            a += keys[3]
        else:
            for target, key in zip((a, b, c), keys, strict=False):
                target += key
        return _final(a, b, c)


def _bits(values) -> np.ndarray:
    return np.ascontiguousarray(values, dtype=np.float32).view(np.uint32)


def hash_to_float(*keys) -> np.ndarray:
    """A hash of uint32 keys as a float in [0, 1] (Cycles' ``uint_to_float_incl``)."""
    return (hash_uint(*keys).astype(np.float32) * np.float32(1.0 / 0xFFFFFFFF)).astype(np.float32)


def hash_floats(*values) -> np.ndarray:
    """Float32 values hashed by their bits into [0, 1] (``hash_float_to_float`` .. ``hash_float4``)."""
    return hash_to_float(*(_bits(v) for v in values))


def _fade(t):
    return t * t * t * (t * (t * np.float32(6.0) - np.float32(15.0)) + np.float32(10.0))


# Perlin's gradient at a corner hashed to h, as coefficients (-1, 0 or 1, or 1..8 in 1D) of the corner
# offset's components: Cycles' branches pick two components (three in 4D), negate them by h's low bits and
# add them in axis order, so the products with these coefficients, added in axis order, give its sums
# exactly (the left-out component adds a zero).
def _gradient_table(d: int) -> np.ndarray:
    h = np.arange({1: 16, 2: 8, 3: 16, 4: 32}[d])
    sign = lambda bit: np.where(h & bit, -1.0, 1.0)  # noqa: E731
    table = np.zeros((len(h), d), dtype=np.float32)
    if d == 1:
        table[:, 0] = sign(8) * (1 + (h & 7))
    elif d == 2:
        first = h < 4
        table[:, 0] = np.where(first, sign(1), 2.0 * sign(2))
        table[:, 1] = np.where(first, 2.0 * sign(2), sign(1))
    elif d == 3:
        u = np.where(h < 8, 0, 1)
        v = np.where(h < 4, 1, np.where((h == 12) | (h == 14), 0, 2))
        table[h, u] += sign(1)
        table[h, v] += sign(2)
    else:
        for axis_of, bit in ((np.where(h < 24, 0, 1), 1), (np.where(h < 16, 1, 2), 2), (np.where(h < 8, 2, 3), 4)):
            table[h, axis_of] += sign(bit)
    return table


_GRADIENTS = {d: _gradient_table(d) for d in (1, 2, 3, 4)}
_GRADIENT_MASKS = {1: 15, 2: 7, 3: 15, 4: 31}
# A hashed lattice is tabulated (each cell hashed once, then gathered per sample) when the box of cells a
# point set reaches holds at most this many cells per point, or this many in all. Perlin noise hashes 2^d
# corners per point otherwise, so its table pays up to 2^(d-1) cells per point (half the break-even, for
# the table's memory and its gathers).
TABLE_CELLS_PER_POINT = 2
TABLE_CELLS_AT_LEAST = 4096


class Lattice:
    """The integer cells a point set reaches: from ``low`` below to ``high`` above each point's cell
    (``columns``: d int arrays of length n) along every axis. :meth:`around` gives one when their box is
    small enough to hash each cell once (:attr:`cells`, d int64 arrays over the box) and gather per point
    (:meth:`at`)."""

    def __init__(self, origin, extent, columns):
        self.origin, self.extent = origin, extent
        self.strides = [int(np.prod(extent[:k])) for k in range(len(extent))]  # x fastest
        base = np.zeros(len(columns[0]), dtype=np.int64)
        for column, start, stride in zip(columns, origin, self.strides, strict=True):
            base += (column - start) * stride if stride != 1 else column - start
        self.base = base

    @classmethod
    def around(cls, columns, low: int, high: int, per_point: int = TABLE_CELLS_PER_POINT):
        n = len(columns[0])
        if n == 0:
            return None
        origin = [int(column.min()) - low for column in columns]
        extent = [int(column.max()) + high - start + 1 for column, start in zip(columns, origin, strict=True)]
        if float(np.prod(np.asarray(extent, dtype=np.float64))) > max(per_point * n, TABLE_CELLS_AT_LEAST):
            return None
        return cls(origin, extent, columns)

    @property
    def cells(self) -> list:
        grids = np.meshgrid(*[np.arange(e, dtype=np.int64) for e in self.extent[::-1]], indexing="ij")
        return [g.ravel() + start for g, start in zip(reversed(grids), self.origin, strict=True)]

    def hashed(self) -> np.ndarray:
        """:func:`hash_uint` of every cell's coordinates (as C wraps ints to uints), flat in :attr:`cells`'
        order: the axes broadcast against each other, so no coordinate arrays of the box are made."""
        d = len(self.extent)
        axes = []
        for k, (start, e) in enumerate(zip(self.origin, self.extent, strict=True)):
            shape = [1] * d
            shape[d - 1 - k] = e  # x varies fastest in the flat order
            axes.append(np.arange(start, start + e, dtype=np.int64).astype(np.uint32).reshape(shape))
        return hash_uint(*axes).ravel()

    def shift(self, offset) -> int:
        """How far the flat index moves for a step of ``offset`` (d integers) from a cell."""
        return sum(int(o) * stride for o, stride in zip(offset, self.strides, strict=True))

    def at(self, offset) -> np.ndarray:
        """The flat index into :attr:`cells` of each point's cell plus ``offset``: d integers for every
        point, or ``(n, d)``, one row per point."""
        offset = np.asarray(offset)
        if offset.ndim == 2:
            return self.base + offset.astype(np.int64) @ np.asarray(self.strides, dtype=np.int64)
        shift = self.shift(offset)
        return self.base + shift if shift else self.base


# Perlin noise and Voronoi's F1 work block by block of at most this many points once their lattice is
# tabulated, so that their dozens of intermediate arrays stay in a core's cache. One thread alone runs
# Perlin fastest at 8 to 16 thousand (1.8x over 131 072 at once); with two threads sharing NumPy's lock,
# smaller blocks lose that again to the more frequent hand-overs, and this size was best in the bake.
CACHE_BLOCK = 1 << 16


def perlin(points) -> np.ndarray:
    """Cycles' Perlin noise at ``points (n, d)`` (unscaled, about -1..1 times a dimension's factor)."""
    points = np.asarray(points, dtype=np.float32)
    n, d = points.shape
    columns = [np.ascontiguousarray(points[:, k]) for k in range(d)]
    cells = [np.floor(column) for column in columns]
    index = [cell.astype(np.int64) for cell in cells]
    table, mask = _GRADIENTS[d], np.uint32(_GRADIENT_MASKS[d])
    corners = [[(c >> k) & 1 for k in range(d)] for c in range(1 << d)]  # corner c's bit k: +1 along axis k
    lattice = Lattice.around(index, 0, 1, max(TABLE_CELLS_PER_POINT, 1 << (d - 1)))
    if lattice is not None:  # each lattice point's gradient once, then gathered
        hashed = lattice.hashed() & mask
        gradients = [np.ascontiguousarray(table[hashed, k]) for k in range(d)]
        shifts = [lattice.shift(offsets) for offsets in corners]
    else:
        gradients = [np.ascontiguousarray(table[:, k]) for k in range(d)]
    result = np.empty(n, dtype=np.float32)
    for first in range(0, n, CACHE_BLOCK):
        rows = slice(first, first + CACHE_BLOCK)
        near = [column[rows] - cell[rows] for column, cell in zip(columns, cells, strict=True)]
        far = [f - np.float32(1.0) for f in near]
        if lattice is not None:
            base = lattice.base[rows]
        else:
            corner0 = [cell[rows].astype(np.uint32) for cell in index]
        # Corner values, then mixed axis by axis, x first.
        values = []
        for c, offsets in enumerate(corners):
            if lattice is not None:
                at = base + shifts[c] if shifts[c] else base
            else:
                at = hash_uint(*(corner0[k] + np.uint32(offsets[k]) for k in range(d))) & mask
            value = np.take(gradients[0], at, mode="clip") * (far[0] if offsets[0] else near[0])  # valid indices
            for k in range(1, d):
                value = value + np.take(gradients[k], at, mode="clip") * (far[k] if offsets[k] else near[k])
            values.append(value)
        for k in range(d):
            w = _fade(near[k])
            one = np.float32(1.0) - w
            values = [values[i] * one + values[i + 1] * w for i in range(0, len(values), 2)]
        result[rows] = values[0]
    return result


def snoise(points) -> np.ndarray:
    """Signed noise about -1..1: Perlin repeated every 100000 units (as Cycles does, for precision) and
    scaled by the dimension's factor."""
    points = np.asarray(points, dtype=np.float32)
    if not np.abs(points).max(initial=0.0) < 100000.0:  # fmod leaves smaller values as they are
        points = np.fmod(points, np.float32(100000.0))
    return np.float32(_SCALES[points.shape[1]]) * perlin(points)


def random_offset(seed: float, dimensions: int) -> np.ndarray:
    """Cycles' seed offset of a noise texture's distortion and colour channels, each in [100, 200]."""
    def one(*keys):
        return float(hash_floats(*(np.array([key], dtype=np.float32) for key in keys))[0])

    if dimensions == 1:
        return np.array([np.float32(100.0) + np.float32(one(seed)) * np.float32(100.0)], dtype=np.float32)
    return np.array([np.float32(100.0) + np.float32(one(seed, axis)) * np.float32(100.0)
                     for axis in range(dimensions)], dtype=np.float32)


def _octaves(detail):
    return int(np.floor(np.max(detail))) if detail.size else 0


class Octaves:
    """The noise of point sets at their octaves' scales, kept while one chunk of samples is evaluated, so
    that another fBm of the same points reuses them: two Noise nodes reading the same coordinates at one
    Scale and Lacunarity (a Base Color's and a Roughness's, differing in Detail) share their first
    octaves. ``key`` names the point set (what its node reads), ``scale`` the octave's float32 factor."""

    def __init__(self):
        self.values = {}

    def noise(self, key, scale, p) -> np.ndarray:
        value = self.values.get((key, scale))
        if value is None:
            value = self.values[(key, scale)] = snoise(scale * p)
        return value


def fbm(p, detail, roughness, lacunarity, normalize: bool, shared=None):
    """Fractal Brownian motion (Detail octaves and a blend into the next); per-sample parameters.
    ``shared``: ``(Octaves, key)`` to take the octaves from, where Detail and Lacunarity are one value for
    every sample."""
    amp = np.ones_like(detail)
    maxamp = np.zeros_like(detail)
    total = np.zeros_like(detail)
    whole = np.floor(detail)
    uniform = detail.size > 0 and detail.min() == detail.max() and lacunarity.min() == lacunarity.max()
    if uniform:  # one Detail and Lacunarity: every sample takes every octave, at one scale per octave
        scale, step = np.float32(1.0), np.float32(lacunarity[0])

        def octave(scale):
            return shared[0].noise(shared[1], scale, p) if shared is not None else snoise(scale * p)

        for _ in range(_octaves(detail) + 1):
            t = octave(scale)
            total = total + t * amp
            maxamp = maxamp + amp
            amp = amp * roughness
            scale = scale * step
    else:
        fscale = np.ones_like(detail)
        for i in range(_octaves(detail) + 1):
            active = i <= whole
            t = snoise(fscale[:, None] * p)
            total = np.where(active, total + t * amp, total)
            maxamp = np.where(active, maxamp + amp, maxamp)
            amp = np.where(active, amp * roughness, amp)
            fscale = np.where(active, fscale * lacunarity, fscale)
    rmd = detail - whole
    plain = np.float32(0.5) * total / maxamp + np.float32(0.5) if normalize else total
    if not np.any(rmd != 0):  # a whole Detail: no blend into a next octave
        return plain
    t = octave(scale) if uniform else snoise(fscale[:, None] * p)
    total2 = total + t * amp
    if normalize:
        blended = plain + rmd * (np.float32(0.5) * total2 / (maxamp + amp) + np.float32(0.5) - plain)
    else:
        blended = total + rmd * (total2 - total)
    return np.where(rmd != 0, blended, plain)


def multi_fractal(p, detail, roughness, lacunarity):
    value = np.ones_like(detail)
    power = np.ones_like(detail)
    whole = np.floor(detail)
    p = p.copy()
    for i in range(_octaves(detail) + 1):
        active = i <= whole
        value = np.where(active, value * (power * snoise(p) + 1.0), value)
        power = np.where(active, power * roughness, power)
        p = np.where(active[:, None], p * lacunarity[:, None], p)
    rmd = detail - whole
    if not np.any(rmd != 0):
        return value
    return np.where(rmd != 0, value * (rmd * power * snoise(p) + 1.0), value)


def hetero_terrain(p, detail, roughness, lacunarity, offset):
    power = roughness.copy()
    value = offset + snoise(p)
    p = p * lacunarity[:, None]
    whole = np.floor(detail)
    for i in range(1, _octaves(detail) + 1):
        active = i <= whole
        increment = (snoise(p) + offset) * power * value
        value = np.where(active, value + increment, value)
        power = np.where(active, power * roughness, power)
        p = np.where(active[:, None], p * lacunarity[:, None], p)
    rmd = detail - whole
    if not np.any(rmd != 0):
        return value
    increment = (snoise(p) + offset) * power * value
    return np.where(rmd != 0, value + rmd * increment, value)


def hybrid_multi_fractal(p, detail, roughness, lacunarity, offset, gain):
    power = np.ones_like(detail)
    value = np.zeros_like(detail)
    weight = np.ones_like(detail)
    whole = np.floor(detail)
    p = p.copy()
    for i in range(_octaves(detail) + 1):
        active = (weight > 0.001) & (i <= whole)
        weight = np.where(active, np.minimum(weight, 1.0), weight)
        signal = (snoise(p) + offset) * power
        power = np.where(active, power * roughness, power)
        value = np.where(active, value + weight * signal, value)
        weight = np.where(active, weight * gain * signal, weight)
        p = np.where(active[:, None], p * lacunarity[:, None], p)
    rmd = detail - whole
    last = (rmd != 0) & (weight > 0.001)
    if not np.any(last):
        return value
    signal = (snoise(p) + offset) * power
    return np.where(last, value + rmd * np.minimum(weight, 1.0) * signal, value)


def ridged_multi_fractal(p, detail, roughness, lacunarity, offset, gain):
    power = roughness.copy()
    signal = offset - np.abs(snoise(p))
    signal = signal * signal
    value = signal.copy()
    whole = np.floor(detail)
    p = p.copy()
    for i in range(1, _octaves(detail) + 1):
        active = i <= whole
        p = np.where(active[:, None], p * lacunarity[:, None], p)
        weight = np.clip(signal * gain, 0.0, 1.0)
        fresh = offset - np.abs(snoise(p))
        fresh = fresh * fresh * weight
        signal = np.where(active, fresh, signal)
        value = np.where(active, value + fresh * power, value)
        power = np.where(active, power * roughness, power)
    return value


FRACTALS = ("FBM", "MULTIFRACTAL", "HYBRID_MULTIFRACTAL", "RIDGED_MULTIFRACTAL", "HETERO_TERRAIN")


def fractal(kind: str, p, detail, roughness, lacunarity, offset, gain, normalize: bool, shared=None):
    """One of :data:`FRACTALS` of the noise at ``p (n, d)`` (``shared``: see :func:`fbm`)."""
    if kind == "FBM":
        return fbm(p, detail, roughness, lacunarity, normalize, shared)
    if kind == "MULTIFRACTAL":
        return multi_fractal(p, detail, roughness, lacunarity)
    if kind == "HYBRID_MULTIFRACTAL":
        return hybrid_multi_fractal(p, detail, roughness, lacunarity, offset, gain)
    if kind == "RIDGED_MULTIFRACTAL":
        return ridged_multi_fractal(p, detail, roughness, lacunarity, offset, gain)
    return hetero_terrain(p, detail, roughness, lacunarity, offset)


def noise_texture(p, kind: str, detail, roughness, lacunarity, offset, gain, distortion, normalize: bool,
                  color: bool = True, shared=None):
    """Blender's Noise Texture node at ``p (n, d)`` (already scaled): ``returns (value (n,), colour (n, 3)
    or None)``; the per-sample parameters are ``(n,)`` float32 (Detail clamped to 0..15 and Roughness to
    0 or more, as the node does). ``shared``: ``(Octaves, key)``, ``key`` naming ``p`` and the
    Distortion (what the node reads), to share octaves with other Noise nodes of the same points."""
    p = np.asarray(p, dtype=np.float32)
    d = p.shape[1]
    detail = np.clip(detail, 0.0, 15.0).astype(np.float32)
    roughness = np.maximum(roughness, 0.0).astype(np.float32)
    lacunarity, offset, gain, distortion = (np.asarray(v, dtype=np.float32) for v in (lacunarity, offset, gain,
                                                                                        distortion))
    if np.any(distortion != 0):
        shift = np.column_stack([snoise(p + random_offset(float(axis), d)) for axis in range(d)])
        p = np.where((distortion != 0)[:, None], p + shift * distortion[:, None], p)
    args = (detail, roughness, lacunarity, offset, gain, normalize)
    value = fractal(kind, p, *args, shared).astype(np.float32)
    if not color:
        return value, None
    first = d  # the colour channels' seeds follow the distortion's
    channels = [value] + [fractal(kind, p + random_offset(float(first + k), d), *args,
                                  None if shared is None else (shared[0], (shared[1], "colour", k)))
                          for k in range(2)]
    return value, np.column_stack(channels).astype(np.float32)


def white_noise(p) -> tuple:
    """Blender's White Noise node at ``p (n, d)``: ``returns (value (n,), colour (n, 3))``, each the
    hash of the coordinates' float32 bits (so it matches Cycles where those bits match)."""
    p = np.asarray(p, dtype=np.float32)
    d = p.shape[1]
    columns = [p[:, k] for k in range(d)]
    value = hash_floats(*columns)
    one, two = np.float32(1.0), np.float32(2.0)
    if d == 1:
        colour = [value, hash_floats(columns[0], np.full_like(columns[0], one)),
                  hash_floats(columns[0], np.full_like(columns[0], two))]
    elif d == 2:
        colour = [value, hash_floats(*columns, np.full_like(columns[0], one)),
                  hash_floats(*columns, np.full_like(columns[0], two))]
    elif d == 3:
        colour = [value, hash_floats(*columns, np.full_like(columns[0], one)),
                  hash_floats(*columns, np.full_like(columns[0], two))]
    else:
        x, y, z, w = columns
        colour = [value, hash_floats(z, x, w, y), hash_floats(w, z, y, x)]
    return value, np.column_stack(colour)


# --- Voronoi (Worley) noise, as Blender's Voronoi Texture node computes it -----------------------------

def _pcg(cells):
    """Cycles' PCG hash of integer cells ``(n, d)`` int32 (2 to 4 components; signed, wrapping, as its
    OSL-compatible variant), each component masked to 31 bits."""
    with np.errstate(over="ignore"):
        v = [cells[:, k].astype(np.int32) * np.int32(1664525) + np.int32(1013904223) for k in range(cells.shape[1])]
        d = len(v)
        for _ in range(2):
            if d == 2:
                v[0] = v[0] + v[1] * np.int32(1664525)
                v[1] = v[1] + v[0] * np.int32(1664525)
            elif d == 3:
                v[0] = v[0] + v[1] * v[2]
                v[1] = v[1] + v[2] * v[0]
                v[2] = v[2] + v[0] * v[1]
            else:
                v[0] = v[0] + v[1] * v[3]
                v[1] = v[1] + v[2] * v[0]
                v[2] = v[2] + v[0] * v[1]
                v[3] = v[3] + v[1] * v[2]
            if _ == 0:
                v = [x ^ (x >> np.int32(16)) for x in v]
    return np.column_stack([x & np.int32(0x7FFFFFFF) for x in v])


def hash_cells(cells) -> np.ndarray:
    """Integer cells ``(n, d)`` to floats in [0, 1] per component (Cycles' ``hash_int*_to_float*``)."""
    hashed = _pcg(cells).astype(np.float32)
    return (hashed * np.float32(1.0 / np.float32(0x7FFFFFFF))).astype(np.float32)


def _cell_points(cells, d, scheme):
    """The feature point offset in [0, 1]^d of each integer cell ``(n, d)`` int32, and its colour
    ``(n, 3)``, as Blender's Voronoi Texture hashes them: Blender 5.0 changed the cell hash from lookup3
    on the cells' float bits (``scheme`` 'LOOKUP3', 2D and 3D only: 4.x's 4D is not matched) to PCG on
    their integers ('PCG')."""
    if scheme == "LOOKUP3":
        columns = [cells[:, k].astype(np.float32) for k in range(d)]
        one, two = (np.full_like(columns[0], np.float32(v)) for v in (1.0, 2.0))
        hashed = np.column_stack([hash_floats(*columns), hash_floats(*columns, one), hash_floats(*columns, two)])
        return hashed[:, :d], hashed
    point = hash_cells(cells)
    if d == 2:  # 2D cells take their colour from (x, y, 0)
        return point, hash_cells(np.column_stack([cells, np.zeros(len(cells), dtype=np.int32)]))
    return point, point[:, :3]


class _Cells:
    """The feature points (and colours) of the cells within ``reach`` of each point's cell ``index (n, d)``
    int32: hashed once per cell of their box when it is small (:class:`Lattice`) and gathered, else hashed
    per point."""

    def __init__(self, index, d: int, scheme: str, reach: int):
        self.index, self.d, self.scheme = index, d, scheme
        self.lattice = Lattice.around([index[:, k] for k in range(d)], reach, reach)
        if self.lattice is not None:
            point, self.colours = _cell_points(np.column_stack(self.lattice.cells).astype(np.int32), d, scheme)
            self.table = [np.ascontiguousarray(point[:, k]) for k in range(d)]

    def point_columns(self, offset) -> list:
        """The feature point offsets of each point's cell plus ``offset`` (d integers), as d columns."""
        if self.lattice is not None:
            at = self.lattice.at(offset)
            return [np.take(column, at, mode="clip") for column in self.table]  # ``at`` lies in the table
        hashed, _ = _cell_points(self.index + np.asarray(offset, dtype=np.int32), self.d, self.scheme)
        return [hashed[:, k] for k in range(self.d)]

    def points(self, offset) -> np.ndarray:
        return np.column_stack(self.point_columns(offset))

    def points_and_colours(self, offsets):
        """Feature point offsets ``(n, d)`` and colours ``(n, 3)`` of each point's cell plus ``offsets``
        (d integers for every point, or ``(n, d)``, one row per point)."""
        if self.lattice is None:
            return _cell_points(self.index + np.asarray(offsets).astype(np.int32), self.d, self.scheme)
        at = self.lattice.at(offsets)
        return np.column_stack([np.take(column, at) for column in self.table]), np.take(self.colours, at, axis=0)


def _metric_columns(difference, metric, exponent):
    """The distance of the absolute differences ``difference`` (d columns; for EUCLIDEAN the signed ones
    do, squared), summed in axis order."""
    if metric == "CHEBYCHEV":
        total = difference[0]
        for column in difference[1:]:
            total = np.maximum(total, column)
        return total
    if metric == "MINKOWSKI":
        with np.errstate(all="ignore"):
            total = difference[0] ** exponent
            for column in difference[1:]:
                total = total + column ** exponent
            return total ** (1.0 / exponent)
    if metric == "MANHATTAN":
        total = difference[0]
        for column in difference[1:]:
            total = total + column
        return total
    return np.sqrt(_sum_of_squares(difference))


def _sum_of_squares(columns):
    """``c₀² + c₁² + ...`` of the columns, added in axis order (a squared Euclidean length)."""
    total = columns[0] * columns[0]
    for column in columns[1:]:
        total = total + column * column
    return total


def _metric_distance(a, b, metric, exponent):
    difference = np.abs(a - b)
    if metric == "MANHATTAN":
        return difference.sum(axis=1)
    if metric == "CHEBYCHEV":
        return difference.max(axis=1)
    if metric == "MINKOWSKI":
        with np.errstate(all="ignore"):
            return (difference ** exponent[:, None]).sum(axis=1) ** (1.0 / exponent)
    return np.sqrt((difference * difference).sum(axis=1))


def _offsets(d, reach):
    """Cell offsets in Cycles' loop order (x fastest), ``-reach..reach`` along each axis."""
    axis = np.arange(-reach, reach + 1, dtype=np.float32)
    grids = np.meshgrid(*([axis] * d), indexing="ij")  # grids[0] slowest
    return np.stack([g.ravel() for g in reversed(grids)], axis=1)


def _smoothstep01(x):
    t = np.clip(x, 0.0, 1.0)
    return np.where(x < 0, 0.0, np.where(x >= 1, 1.0, t * t * (3.0 - 2.0 * t)))


def _cells(coord):
    """The integer cell of each point and the point within it."""
    cell = np.floor(coord)
    return cell, cell.astype(np.int32), (coord - cell).astype(np.float32)


def voronoi_octave(coord, feature, metric, exponent, randomness, smoothness, scheme="PCG", extras=True):
    """One octave of F1, F2 or SMOOTH_F1 at ``coord (n, d)``: ``returns (distance (n,), colour (n, 3),
    position (n, d))``; without ``extras`` the colour and position are None (not computed)."""
    cell, index, local = _cells(coord)
    n, d = coord.shape
    if feature == "SMOOTH_F1":
        distance = np.full(n, 8.0, dtype=np.float32)
        colour = np.zeros((n, 3), dtype=np.float32)
        position = np.zeros((n, d), dtype=np.float32)
        cells = _Cells(index, d, scheme, 2)
        offsets = _offsets(d, 2)
        for count, offset in enumerate(offsets):
            if extras:
                hashed, cell_colour = cells.points_and_colours(offset.astype(np.int32))
            else:
                hashed = cells.points(offset.astype(np.int32))
            point = offset + hashed * randomness[:, None]
            to_point = _metric_distance(point, local, metric, exponent)
            with np.errstate(all="ignore"):
                h = np.ones(n, dtype=np.float32) if count == 0 else _smoothstep01(
                    0.5 + 0.5 * (distance - to_point) / smoothness)
            correction = smoothness * h * (1.0 - h)
            distance = distance + h * (to_point - distance) - correction
            if not extras:
                continue
            correction = correction / (1.0 + 3.0 * smoothness)
            colour = colour + h[:, None] * (cell_colour - colour) - correction[:, None]
            position = position + h[:, None] * (point - position) - correction[:, None]
        return (distance, colour, cell + position) if extras else (distance, None, None)
    # The nearest and second nearest cells by index into the offsets (Cycles' loop order, strict "closer
    # than"), then their points gathered once more: cheaper than carrying every candidate's point along.
    offsets = _offsets(d, 1)
    cells = _Cells(index, d, scheme, 1)
    locals_ = [np.ascontiguousarray(local[:, k]) for k in range(d)]
    if feature == "F1" and metric == "EUCLIDEAN" and cells.lattice is not None:
        first, first_index = _nearest_euclidean(cells, offsets, locals_, randomness, extras)
        if not extras:
            return first, None, None
        offset = offsets[first_index]
        hashed, colour = cells.points_and_colours(offset)
        return first, colour, offset + hashed * randomness[:, None] + cell
    first = np.full(n, 8.0, dtype=np.float32)
    second = np.full(n, 8.0, dtype=np.float32)
    first_index = np.zeros(n, dtype=np.int8)
    second_index = np.zeros(n, dtype=np.int8)
    scaled = not np.all(randomness == 1.0)  # times one leaves the hashed points as they are
    for k, offset in enumerate(offsets):
        hashed = cells.point_columns(offset.astype(np.int32))
        difference = [(offset[j] + (hashed[j] * randomness if scaled else hashed[j])) - locals_[j] for j in range(d)]
        to_point = _metric_columns(difference if metric == "EUCLIDEAN" else [np.abs(v) for v in difference],
                                   metric, exponent)
        closer = to_point < first
        if feature == "F2":
            between = ~closer & (to_point < second)
            second = np.where(closer, first, np.where(between, to_point, second))
            second_index = np.where(closer, first_index, np.where(between, np.int8(k), second_index))
        first = np.where(closer, to_point, first)
        first_index = np.where(closer, np.int8(k), first_index)
    chosen, target = (second_index, second) if feature == "F2" else (first_index, first)
    if not extras:
        return target, None, None
    offset = offsets[chosen]
    hashed, colour = cells.points_and_colours(offset)
    point = offset + hashed * randomness[:, None]
    return target, colour, point + cell


def _nearest_euclidean(cells, offsets, locals_, randomness, indexed: bool = True):
    """F1 by Euclidean distance over ``offsets`` (Cycles' loop order, strict "closer than"): ``returns
    (distance (n,), index into offsets (n,) int8, or None without ``indexed``)``. Every cell is tried at
    every sample: on this machine that is cheaper than choosing the samples a cell could win at. Without
    the index the squared distances are compared and one square root taken: the least distance is the
    same (the root is monotonic), only which of two cells at a rounded-equal distance won is not kept."""
    n, d = len(locals_[0]), len(locals_)
    scaled = not np.all(randomness == 1.0)
    shifts = [cells.lattice.shift(offset) for offset in offsets]
    distance = np.empty(n, dtype=np.float32)
    index = np.empty(n, dtype=np.int8) if indexed else None
    for start in range(0, n, CACHE_BLOCK):  # block by block, in cache (as Perlin noise)
        rows = slice(start, start + CACHE_BLOCK)
        base, local = cells.lattice.base[rows], [column[rows] for column in locals_]
        weight = randomness[rows] if scaled else None
        first = np.full(len(base), 8.0 * 8.0 if not indexed else 8.0, dtype=np.float32)
        first_index = np.zeros(len(base), dtype=np.int8) if indexed else None
        for k, offset in enumerate(offsets):
            at = base + shifts[k] if shifts[k] else base
            hashed = [np.take(column, at, mode="clip") for column in cells.table]  # ``at`` lies in the table
            candidate = _sum_of_squares([(offset[j] + (hashed[j] * weight if scaled else hashed[j])) - local[j]
                                         for j in range(d)])
            if not indexed:
                np.minimum(first, candidate, out=first)
                continue
            to_point = np.sqrt(candidate)
            closer = to_point < first
            np.copyto(first, to_point, where=closer)
            np.copyto(first_index, np.int8(k), where=closer)
        if indexed:
            distance[rows], index[rows] = first, first_index
        else:
            distance[rows] = np.sqrt(first)
    return distance, index


def voronoi_distance_to_edge(coord, randomness, scheme="PCG"):
    cell, index, local = _cells(coord)
    n, d = coord.shape
    closest = np.zeros((n, d), dtype=np.float32)
    best = np.full(n, 8.0, dtype=np.float32)
    vectors = []
    cells = _Cells(index, d, scheme, 1)
    for offset in _offsets(d, 1):
        hashed = cells.points(offset.astype(np.int32))
        to_point = offset + hashed * randomness[:, None] - local
        vectors.append(to_point)
        length = (to_point * to_point).sum(axis=1)
        closer = length < best
        best = np.where(closer, length, best)
        closest = np.where(closer[:, None], to_point, closest)
    edge = np.full(n, 8.0, dtype=np.float32)
    for to_point in vectors:
        perpendicular = to_point - closest
        length = (perpendicular * perpendicular).sum(axis=1)
        with np.errstate(all="ignore"):
            unit = perpendicular / np.sqrt(length)[:, None]
            distance = (((closest + to_point) / 2.0) * unit).sum(axis=1)
        edge = np.where(length > 0.0001, np.minimum(edge, distance), edge)
    return edge


def voronoi_n_sphere_radius(coord, randomness, scheme="PCG"):
    cell, index, local = _cells(coord)
    n, d = coord.shape
    closest = np.zeros((n, d), dtype=np.float32)
    closest_offset = np.zeros((n, d), dtype=np.float32)
    best = np.full(n, 8.0, dtype=np.float32)
    cells = _Cells(index, d, scheme, 2)
    for offset in _offsets(d, 1):
        hashed = cells.points(offset.astype(np.int32))
        point = offset + hashed * randomness[:, None]
        distance = np.sqrt(((point - local) ** 2).sum(axis=1))
        closer = distance < best
        best = np.where(closer, distance, best)
        closest = np.where(closer[:, None], point, closest)
        closest_offset = np.where(closer[:, None], offset, closest_offset)
    best = np.full(n, 8.0, dtype=np.float32)
    neighbour = np.zeros((n, d), dtype=np.float32)
    for offset in _offsets(d, 1):
        if not offset.any():
            continue
        shifted = offset + closest_offset
        hashed, _ = cells.points_and_colours(shifted)
        point = shifted + hashed * randomness[:, None]
        distance = np.sqrt(((closest - point) ** 2).sum(axis=1))
        closer = distance < best
        best = np.where(closer, distance, best)
        neighbour = np.where(closer[:, None], point, neighbour)
    return np.sqrt(((neighbour - closest) ** 2).sum(axis=1)) / 2.0


VORONOI_FEATURES = ("F1", "F2", "SMOOTH_F1", "DISTANCE_TO_EDGE", "N_SPHERE_RADIUS")
VORONOI_METRICS = ("EUCLIDEAN", "MANHATTAN", "CHEBYCHEV", "MINKOWSKI")


def voronoi_texture(coord, feature, metric, scale, detail: float, roughness: float, lacunarity: float,
                    smoothness, exponent, randomness, normalize: bool, scheme: str = "PCG", extras: bool = True):
    """Blender's Voronoi Texture node at ``coord (n, d)`` (d 2 to 4, not yet scaled): ``returns
    (distance (n,), colour (n, 3), position (n, d), radius (n,))``. Detail, Roughness and Lacunarity are
    one value for all samples (their octave loop); the rest are ``(n,)``; ``scheme`` the cell hash
    (Blender 5.0 and newer 'PCG', older 'LOOKUP3'). Without ``extras`` (nobody reads them) F1, F2 and
    Smooth F1 leave out the colour and position: they come back as None."""
    coord = (np.asarray(coord, dtype=np.float32) * scale[:, None]).astype(np.float32)
    n, d = coord.shape
    detail = float(np.clip(detail, 0.0, 15.0))
    roughness = float(np.clip(roughness, 0.0, 1.0))
    randomness = np.clip(randomness, 0.0, 1.0).astype(np.float32)
    smoothness = np.clip(smoothness / 2.0, 0.0, 0.5).astype(np.float32)
    zero_input = detail == 0.0 or roughness == 0.0 or lacunarity == 0.0
    radius = np.zeros(n, dtype=np.float32)
    if feature == "N_SPHERE_RADIUS":
        radius = voronoi_n_sphere_radius(coord, randomness, scheme)
        return np.zeros(n), np.zeros((n, 3)), np.zeros((n, max(3, d))), radius
    if feature == "DISTANCE_TO_EDGE":
        amplitude, peak, octave_scale = 1.0, 0.5 + 0.5 * randomness, 1.0
        distance = np.full(n, 8.0, dtype=np.float32)
        for i in range(int(np.ceil(detail)) + 1):
            octave = voronoi_distance_to_edge(coord * np.float32(octave_scale), randomness, scheme)
            if zero_input:
                distance = octave
                break
            if i <= detail:
                peak = peak + amplitude * ((0.5 + 0.5 * randomness) / octave_scale - peak)
                distance = distance + amplitude * (np.minimum(distance, octave / octave_scale) - distance)
                octave_scale *= lacunarity
                amplitude *= roughness
            else:
                remainder = detail - np.floor(detail)
                if remainder != 0.0:
                    lerp_peak = peak + amplitude * ((0.5 + 0.5 * randomness) / octave_scale - peak)
                    peak = peak + remainder * (lerp_peak - peak)
                    lerp = distance + amplitude * (np.minimum(distance, octave / octave_scale) - distance)
                    distance = distance + remainder * (np.minimum(distance, lerp) - distance)
        if normalize:
            distance = distance / peak
        return distance, np.zeros((n, 3)), np.zeros((n, max(3, d))), radius
    amplitude, peak, octave_scale = 1.0, 0.0, 1.0
    distance = np.zeros(n, dtype=np.float32)
    colour = np.zeros((n, 3), dtype=np.float32) if extras else None
    position = np.zeros((n, d), dtype=np.float32) if extras else None
    for i in range(int(np.ceil(detail)) + 1):
        o_distance, o_colour, o_position = voronoi_octave(coord * np.float32(octave_scale), feature, metric,
                                                          exponent, randomness, smoothness, scheme, extras)
        if zero_input:
            peak, distance, colour, position = 1.0, o_distance, o_colour, o_position
            break
        if i <= detail:
            peak += amplitude
            distance = distance + o_distance * amplitude
            if extras:
                colour = colour + o_colour * amplitude
                position = position + amplitude * (o_position / octave_scale - position)
            octave_scale *= lacunarity
            amplitude *= roughness
        else:
            remainder = detail - np.floor(detail)
            if remainder != 0.0:
                peak = peak + remainder * amplitude
                distance = distance + remainder * o_distance * amplitude
                if extras:
                    colour = colour + remainder * o_colour * amplitude
                    mixed = position + amplitude * (o_position / octave_scale - position)
                    position = position + remainder * (mixed - position)
    if normalize:
        half = (0.5 + 0.5 * randomness)[:, None] * np.ones((1, d), dtype=np.float32)
        max_distance = _metric_distance(np.zeros((n, d), dtype=np.float32), half, metric, exponent) * (
            2.0 if feature == "F2" else 1.0)
        distance = distance / (peak * max_distance)
        if extras:
            colour = colour / peak
    if not extras:
        return distance, None, None, radius
    with np.errstate(all="ignore"):
        position = np.where(scale[:, None] != 0, position / scale[:, None], 0.0)
    full = np.zeros((n, max(3, d)), dtype=np.float32)
    full[:, :d] = position
    return distance, colour, full, radius
