# SPDX-License-Identifier: GPL-3.0-or-later
"""Blender's own noise, vectorised: the Jenkins lookup3 hashes Cycles seeds everything with, its Perlin
noise in 1 to 4 dimensions, the five fractal types of the Noise Texture node and the White Noise node
(CONVENTIONS.md section 8 states the formulas). Arithmetic is single precision, as in Cycles, so the
lattice cells and hashes come out the same.

Arrays: a point set is ``(n, d)`` float32 with ``d`` the dimension; every function returns ``(n,)``
float32 unless it says otherwise.
"""

import numpy as np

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


def _negate(value, condition):
    return np.where(condition != 0, -value, value)


def _grad(h, f):
    """Cycles' gradient of the hashed corner ``h`` for the offset ``f`` ((n, d) float32)."""
    d = f.shape[1]
    if d == 1:
        h = h & 15
        g = (1 + (h & 7)).astype(np.float32)
        return _negate(g, h & 8) * f[:, 0]
    if d == 2:
        h = h & 7
        u = np.where(h < 4, f[:, 0], f[:, 1])
        v = np.float32(2.0) * np.where(h < 4, f[:, 1], f[:, 0])
        return _negate(u, h & 1) + _negate(v, h & 2)
    if d == 3:
        h = h & 15
        u = np.where(h < 8, f[:, 0], f[:, 1])
        vt = np.where((h == 12) | (h == 14), f[:, 0], f[:, 2])
        v = np.where(h < 4, f[:, 1], vt)
        return _negate(u, h & 1) + _negate(v, h & 2)
    h = h & 31
    u = np.where(h < 24, f[:, 0], f[:, 1])
    v = np.where(h < 16, f[:, 1], f[:, 2])
    s = np.where(h < 8, f[:, 2], f[:, 3])
    return _negate(u, h & 1) + _negate(v, h & 2) + _negate(s, h & 4)


def perlin(points) -> np.ndarray:
    """Cycles' Perlin noise at ``points (n, d)`` (unscaled, about -1..1 times a dimension's factor)."""
    points = np.asarray(points, dtype=np.float32)
    cell = np.floor(points)
    frac = (points - cell).astype(np.float32)
    corner0 = cell.astype(np.int64).astype(np.uint32)  # two's complement wrap, as C's int to uint
    d = points.shape[1]
    weights = _fade(frac)
    # Corner values, corner c's bit k set = +1 along axis k; then mixed axis by axis, x first.
    values = []
    for c in range(1 << d):
        offsets = [(c >> k) & 1 for k in range(d)]
        keys = [corner0[:, k] + np.uint32(offsets[k]) for k in range(d)]
        shifted = frac - np.asarray(offsets, dtype=np.float32)
        values.append(_grad(hash_uint(*keys), shifted))
    for k in range(d):
        w = weights[:, k]
        one = np.float32(1.0) - w
        values = [values[i] * one + values[i + 1] * w for i in range(0, len(values), 2)]
    return values[0].astype(np.float32)


def snoise(points) -> np.ndarray:
    """Signed noise about -1..1: Perlin repeated every 100000 units (as Cycles does, for precision) and
    scaled by the dimension's factor."""
    points = np.fmod(np.asarray(points, dtype=np.float32), np.float32(100000.0))
    return (np.float32(_SCALES[points.shape[1]]) * perlin(points)).astype(np.float32)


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


def fbm(p, detail, roughness, lacunarity, normalize: bool):
    """Fractal Brownian motion (Detail octaves and a blend into the next); per-sample parameters."""
    fscale = np.ones_like(detail)
    amp = np.ones_like(detail)
    maxamp = np.zeros_like(detail)
    total = np.zeros_like(detail)
    whole = np.floor(detail)
    for i in range(_octaves(detail) + 1):
        active = i <= whole
        t = snoise(fscale[:, None] * p)
        total = np.where(active, total + t * amp, total)
        maxamp = np.where(active, maxamp + amp, maxamp)
        amp = np.where(active, amp * roughness, amp)
        fscale = np.where(active, fscale * lacunarity, fscale)
    rmd = detail - whole
    t = snoise(fscale[:, None] * p)
    total2 = total + t * amp
    if normalize:
        plain = np.float32(0.5) * total / maxamp + np.float32(0.5)
        blended = plain + rmd * (np.float32(0.5) * total2 / (maxamp + amp) + np.float32(0.5) - plain)
    else:
        plain = total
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


def fractal(kind: str, p, detail, roughness, lacunarity, offset, gain, normalize: bool):
    """One of :data:`FRACTALS` of the noise at ``p (n, d)``."""
    if kind == "FBM":
        return fbm(p, detail, roughness, lacunarity, normalize)
    if kind == "MULTIFRACTAL":
        return multi_fractal(p, detail, roughness, lacunarity)
    if kind == "HYBRID_MULTIFRACTAL":
        return hybrid_multi_fractal(p, detail, roughness, lacunarity, offset, gain)
    if kind == "RIDGED_MULTIFRACTAL":
        return ridged_multi_fractal(p, detail, roughness, lacunarity, offset, gain)
    return hetero_terrain(p, detail, roughness, lacunarity, offset)


def noise_texture(p, kind: str, detail, roughness, lacunarity, offset, gain, distortion, normalize: bool,
                  color: bool = True):
    """Blender's Noise Texture node at ``p (n, d)`` (already scaled): ``returns (value (n,), colour (n, 3)
    or None)``; the per-sample parameters are ``(n,)`` float32 (Detail clamped to 0..15 and Roughness to
    0 or more, as the node does)."""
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
    value = fractal(kind, p, *args).astype(np.float32)
    if not color:
        return value, None
    first = d  # the colour channels' seeds follow the distortion's
    channels = [value] + [fractal(kind, p + random_offset(float(first + k), d), *args) for k in range(2)]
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
