# SPDX-License-Identifier: GPL-3.0-or-later
"""Procedural solid textures: Perlin's improved noise, fBm, turbulence and the classic textures on them.

A solid texture is a function ``texture(x, y, z)`` evaluated at every point of the surface. Each texture
here is described declaratively (:class:`TextureSpec`: name, typed parameters with defaults and ranges)
so that the panel, the batch job file and the documentation are generated from one place, and each takes
a time ``t`` so that it animates: time is a fourth noise dimension (see :func:`noise`).

All points are ``(n, 3) float64``; every texture returns linear colour ``(n, 3)``, specular ``(n,)`` and
alpha ``(n,)`` as float32. Kernels are deterministic: same input and seed, same bits.
"""

from dataclasses import dataclass, field

import numpy as np

from ..errors import OptionError

__all__ = ["fade", "layered", "perlin", "noise", "fbm", "turbulence", "color_ramp", "smoothstep", "Param",
           "resolve_params", "TextureSpec", "Shade", "texture_spec", "TEXTURES"]

# Ken Perlin's permutation (the reference implementation of "Improving Noise", SIGGRAPH 2002).
PERLIN_PERMUTATION = np.array([
    151, 160, 137, 91, 90, 15, 131, 13, 201, 95, 96, 53, 194, 233, 7, 225, 140, 36, 103, 30, 69, 142, 8, 99, 37,
    240, 21, 10, 23, 190, 6, 148, 247, 120, 234, 75, 0, 26, 197, 62, 94, 252, 219, 203, 117, 35, 11, 32, 57, 177,
    33, 88, 237, 149, 56, 87, 174, 20, 125, 136, 171, 168, 68, 175, 74, 165, 71, 134, 139, 48, 27, 166, 77, 146,
    158, 231, 83, 111, 229, 122, 60, 211, 133, 230, 220, 105, 92, 41, 55, 46, 245, 40, 244, 102, 143, 54, 65, 25,
    63, 161, 1, 216, 80, 73, 209, 76, 132, 187, 208, 89, 18, 169, 200, 196, 135, 130, 116, 188, 159, 86, 164, 100,
    109, 198, 173, 186, 3, 64, 52, 217, 226, 250, 124, 123, 5, 202, 38, 147, 118, 126, 255, 82, 85, 212, 207, 206,
    59, 227, 47, 16, 58, 17, 182, 189, 28, 42, 223, 183, 170, 213, 119, 248, 152, 2, 44, 154, 163, 70, 221, 153,
    101, 155, 167, 43, 172, 9, 129, 22, 39, 253, 19, 98, 108, 110, 79, 113, 224, 232, 178, 185, 112, 104, 218, 246,
    97, 228, 251, 34, 242, 193, 238, 210, 144, 12, 191, 179, 162, 241, 81, 51, 145, 235, 249, 14, 239, 107, 49,
    192, 214, 31, 181, 199, 106, 157, 184, 84, 204, 176, 115, 121, 50, 45, 127, 4, 150, 254, 138, 236, 205, 93,
    222, 114, 67, 29, 24, 72, 243, 141, 128, 195, 78, 66, 215, 61, 156, 180,
], dtype=np.int64)

# The reference's grad(): the low four bits of the hash pick one of twelve edge directions (four repeated).
_GRADIENTS = np.array([
    [1, 1, 0], [-1, 1, 0], [1, -1, 0], [-1, -1, 0], [1, 0, 1], [-1, 0, 1], [1, 0, -1], [-1, 0, -1],
    [0, 1, 1], [0, -1, 1], [0, 1, -1], [0, -1, -1], [1, 1, 0], [0, -1, 1], [-1, 1, 0], [0, -1, -1],
], dtype=np.float64)

# Time steps move through space by this offset per unit of time (t = 0 is the reference noise itself).
_TIME_OFFSET = np.array([37.719, 17.133, 91.371])
_CHUNK = 1 << 15


class _Tables:
    """The doubled permutation and the gradient components it selects, for one seed."""

    def __init__(self, seed):
        permutation = PERLIN_PERMUTATION if seed is None else np.random.default_rng(seed).permutation(256)
        self.p = np.concatenate([permutation, permutation]).astype(np.intp)
        hashed = _GRADIENTS[self.p & 15]
        self.gradients = {
            dtype: tuple(np.ascontiguousarray(hashed[:, k], dtype=dtype) for k in range(3))
            for dtype in (np.float64, np.float32)
        }


_TABLES: dict = {}
PRECISIONS = (np.float64, np.float32)


def _tables(seed) -> _Tables:
    if seed not in _TABLES:
        _TABLES[seed] = _Tables(seed)
    return _TABLES[seed]


def fade(t):
    """Perlin's quintic ease curve ``6t^5 - 15t^4 + 10t^3``."""
    return t * t * t * (t * (t * 6 - 15) + 10)


def _fade_inplace(t):
    """:func:`fade` with the same operations in the same order (bit-identical), in two temporaries."""
    inner = t * 6
    inner -= 15
    inner *= t
    inner += 10
    cube = t * t
    cube *= t
    cube *= inner
    return cube


def _lerp(t, a, b):
    return a + t * (b - a)


def _lerp_into(t, a, b):
    """``a + t * (b - a)``, bit-identical to :func:`_lerp`, computed in ``b``'s storage."""
    b -= a
    b *= t
    b += a
    return b


def _perlin_chunk(coordinates: np.ndarray, tables: _Tables, dtype) -> np.ndarray:
    """The reference algorithm on one chunk of ``coordinates : (3, n)`` (x, y, z rows): the lattice cell in
    float64 and integers, the position in the cell and all the interpolation in ``dtype``. In float64 the
    operations are the reference's, in its order, so the values are its values; float32 halves the
    memory traffic for baking."""
    p = tables.p
    gx, gy, gz = tables.gradients[dtype]
    cell = np.floor(coordinates)
    local = coordinates - cell  # in float64: exact, whatever the magnitude
    x, y, z = local.astype(dtype, copy=False)
    xi, yi, zi = cell.astype(np.intp)
    xi &= 255
    yi &= 255
    zi &= 255
    u, v, w = _fade_inplace(x), _fade_inplace(y), _fade_inplace(z)
    a = p.take(xi, mode="wrap")
    a += yi
    b = p.take(xi + 1, mode="wrap")
    b += yi
    # mode="wrap" skips the bounds check (every index is in range); the values are the same.
    aa, ab = p.take(a, mode="wrap"), p.take(a + 1, mode="wrap")
    ba, bb = p.take(b, mode="wrap"), p.take(b + 1, mode="wrap")
    for hashed in (aa, ab, ba, bb):
        hashed += zi
    x1, y1, z1 = x - 1, y - 1, z - 1

    def grad(h, px, py, pz):
        total = gx.take(h, mode="wrap")
        total *= px
        term = gy.take(h, mode="wrap")
        term *= py
        total += term
        term = gz.take(h, out=term, mode="wrap")
        term *= pz
        total += term
        return total

    near = _lerp_into(v, _lerp_into(u, grad(aa, x, y, z), grad(ba, x1, y, z)),
                      _lerp_into(u, grad(ab, x, y1, z), grad(bb, x1, y1, z)))
    for hashed in (aa, ab, ba, bb):
        hashed += 1
    far = _lerp_into(v, _lerp_into(u, grad(aa, x, y, z1), grad(ba, x1, y, z1)),
                     _lerp_into(u, grad(ab, x, y1, z1), grad(bb, x1, y1, z1)))
    return _lerp_into(w, near, far)


def _perlin_chunk_gradient(coordinates: np.ndarray, tables: _Tables, dtype) -> tuple:
    """The noise of :func:`_perlin_chunk` and its exact gradient on one chunk of ``coordinates : (3, n)``:
    ``returns (value (n,), gradient (3, n))`` of ``dtype``.

    The noise is ``sum_c W_c(u, v, w) (g_c . (p - c))`` over the cell's eight corners c, with trilinear
    weights W_c of the faded coordinates; its derivative along x is the same blend of the gradients' x
    components plus ``fade'(x)`` times the blend's derivative in u (likewise y and z)."""
    p = tables.p
    gx, gy, gz = tables.gradients[dtype]
    cell = np.floor(coordinates)
    x, y, z = (coordinates - cell).astype(dtype, copy=False)
    xi, yi, zi = (cell.astype(np.intp) & 255)
    u, v, w = fade(x), fade(y), fade(z)
    du, dv, dw = (30 * t * t * (t * (t - 2) + 1) for t in (x, y, z))
    a = p.take(xi, mode="wrap") + yi
    b = p.take(xi + 1, mode="wrap") + yi
    corners = [p.take(a, mode="wrap") + zi, p.take(b, mode="wrap") + zi,
               p.take(a + 1, mode="wrap") + zi, p.take(b + 1, mode="wrap") + zi]
    corners += [h + 1 for h in corners]  # order: 000, 100, 010, 110, 001, 101, 011, 111 (x fastest)
    x1, y1, z1 = x - 1, y - 1, z - 1
    offsets = [(x, y, z), (x1, y, z), (x, y1, z), (x1, y1, z), (x, y, z1), (x1, y, z1), (x, y1, z1), (x1, y1, z1)]
    components = [[table.take(h, mode="wrap") for table in (gx, gy, gz)] for h in corners]
    dots = [cx * ox + cy * oy + cz * oz for (cx, cy, cz), (ox, oy, oz) in zip(components, offsets, strict=True)]

    def blend(values):
        near = _lerp(v, _lerp(u, values[0], values[1]), _lerp(u, values[2], values[3]))
        far = _lerp(v, _lerp(u, values[4], values[5]), _lerp(u, values[6], values[7]))
        return near, far

    near, far = blend(dots)
    value = _lerp(w, near, far)
    along_u = _lerp(w, _lerp(v, dots[1] - dots[0], dots[3] - dots[2]), _lerp(v, dots[5] - dots[4], dots[7] - dots[6]))
    along_v = _lerp(w, _lerp(u, dots[2], dots[3]) - _lerp(u, dots[0], dots[1]),
                    _lerp(u, dots[6], dots[7]) - _lerp(u, dots[4], dots[5]))
    along_w = far - near
    gradient = np.empty((3,) + value.shape, dtype=dtype)
    for k, (fade_slope, along) in enumerate(((du, along_u), (dv, along_v), (dw, along_w))):
        gradient[k] = _lerp(w, *blend([component[k] for component in components]))
        gradient[k] += fade_slope * along
    return value, gradient


def _check_precision(dtype):
    dtype = np.dtype(dtype).type
    if dtype not in PRECISIONS:
        raise OptionError(f"noise is computed in float64 or float32, not {np.dtype(dtype).name}")
    return dtype


def _time_slices(t):
    """The whole-time slices a time ``t`` blends: ``returns (here, there, blend)``: the offset (3,) of the
    slice at or below ``t`` (None at t = 0), the next slice's offset and the fade weight towards it (both
    None at a whole time)."""
    step = np.floor(t)
    fraction = float(t - step)
    here = step * _TIME_OFFSET if step else None
    if fraction == 0.0:
        return here, None, None
    return here, (step + 1) * _TIME_OFFSET, fade(fraction)


def layered(points, octaves, lacunarity, gain, t, seed, dtype, absolute, gradient=False):
    """``sum_i gain^i * f(noise(lacunarity^i * p, t))`` with f the identity or abs, chunk by chunk: each
    chunk's points stay in cache through all the octaves and time slices. ``returns (n,)`` of ``dtype``;
    with ``gradient`` also its exact gradient, ``(value (n,), gradient (n, 3))`` (for |noise|, sign(noise)
    times the noise's, zero where it is zero)."""
    dtype = _check_precision(dtype)
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    tables = _tables(seed)
    here, there, blend = _time_slices(t)
    out = np.empty(points.shape[0], dtype=dtype)
    out_gradient = np.empty((points.shape[0], 3), dtype=dtype) if gradient else None

    def kernel(coordinates):
        if gradient:
            return _perlin_chunk_gradient(coordinates, tables, dtype)
        return _perlin_chunk(coordinates, tables, dtype), None

    for first in range(0, points.shape[0], _CHUNK):
        chunk = np.ascontiguousarray(points[first:first + _CHUNK].T)
        total = None
        total_gradient = np.zeros((3, chunk.shape[1]), dtype=dtype) if gradient else None
        for octave in range(int(octaves)):
            frequency = lacunarity ** octave
            scaled = chunk * frequency if octave else chunk
            layer, slope = kernel(scaled + here[:, None] if here is not None else scaled)
            if there is not None:
                later, later_slope = kernel(scaled + there[:, None])
                layer = _lerp(dtype(blend), layer, later)
                if gradient:
                    slope = _lerp(dtype(blend), slope, later_slope)
            if absolute:
                if gradient:
                    slope *= np.sign(layer)
                np.abs(layer, out=layer)
            if gradient:
                total_gradient += dtype(gain ** octave * frequency) * slope
            if total is None and octave == 0:
                total = layer  # gain^0 == 1: the first octave as it is
                continue
            layer *= gain ** octave
            total += layer
        out[first:first + _CHUNK] = 0 if total is None else total
        if gradient:
            out_gradient[first:first + _CHUNK] = total_gradient.T
    return (out, out_gradient) if gradient else out


def perlin(points, seed=None, dtype=np.float64) -> np.ndarray:
    """Perlin's improved noise (2002), value for value his reference implementation in float64.

    ``points : (n, 3)``, ``returns (n,)`` of ``dtype`` in about [-1, 1]; zero at every integer lattice
    point. ``seed``: None for Perlin's permutation, an integer for a reshuffled one. ``dtype`` float32
    keeps the lattice exact (cells are found in float64) and interpolates in single precision: about
    twice as fast, within 1e-5 of the float64 values.
    """
    return layered(points, 1, 1.0, 1.0, 0.0, seed, dtype, absolute=False)


def noise(points, t=0.0, seed=None, dtype=np.float64) -> np.ndarray:
    """Noise in space and time: at integer times the reference noise, shifted by ``t * offset``; between
    them the two neighbouring slices blended by Perlin's fade, so the texture moves smoothly.

    ``points : (n, 3)``, ``t`` a number; ``returns (n,)`` of ``dtype``. ``noise(p, 0) == perlin(p)``.
    """
    return layered(points, 1, 1.0, 1.0, t, seed, dtype, absolute=False)


def fbm(points, octaves=6, lacunarity=2.0, gain=0.5, t=0.0, seed=None, dtype=np.float64) -> np.ndarray:
    """Fractional Brownian motion: ``sum_i gain^i * noise(lacunarity^i * p)`` over ``octaves`` octaves."""
    return layered(points, octaves, lacunarity, gain, t, seed, dtype, absolute=False)


def turbulence(points, octaves=6, lacunarity=2.0, gain=0.5, t=0.0, seed=None, dtype=np.float64) -> np.ndarray:
    """Perlin's turbulence: ``sum_i gain^i * |noise(lacunarity^i * p)|``."""
    return layered(points, octaves, lacunarity, gain, t, seed, dtype, absolute=True)


def _amplitude(octaves, gain) -> float:
    return float(sum(gain ** octave for octave in range(int(octaves)))) or 1.0


def color_ramp(values, positions, colors) -> np.ndarray:
    """Piecewise-linear colour ramp: ``values : (n,)`` in [0, 1] (clamped), stops at increasing
    ``positions : (k,)`` with ``colors : (k, 3)``; ``returns (n, 3) float64``."""
    values = np.clip(np.asarray(values, dtype=np.float64), 0.0, 1.0)
    positions = np.asarray(positions, dtype=np.float64)
    colors = np.asarray(colors, dtype=np.float64)
    return np.stack([np.interp(values, positions, colors[:, k]) for k in range(colors.shape[1])], axis=1)


def _two_colors(values, low, high) -> np.ndarray:
    return color_ramp(values, [0.0, 1.0], [low, high])


def smoothstep(edge0, edge1, x):
    t = np.clip((x - edge0) / (edge1 - edge0), 0.0, 1.0)
    return t * t * (3 - 2 * t)


@dataclass(frozen=True)
class Param:
    """One typed texture parameter: ``kind`` is 'float', 'int', 'color' (linear RGB) or 'enum'."""

    name: str
    kind: str
    default: object
    minimum: float | None = None
    maximum: float | None = None
    description: str = ""
    items: tuple = ()

    def check(self, value):
        """The value converted to the parameter's type, or :class:`OptionError` saying what is wrong."""
        if self.kind == "enum":
            if value not in self.items:
                raise OptionError(f"'{self.name}' must be one of {self.items}, not {value!r}")
            return value
        if self.kind == "color":
            color = np.asarray(value, dtype=np.float64)
            if color.shape != (3,) or not np.isfinite(color).all() or (color < 0).any():
                raise OptionError(f"'{self.name}' must be three non-negative numbers (linear RGB)")
            return tuple(float(c) for c in color)
        try:
            number = int(value) if self.kind == "int" else float(value)
        except (TypeError, ValueError):
            raise OptionError(f"'{self.name}' must be a number, not {value!r}") from None
        if self.kind == "int" and number != value:
            raise OptionError(f"'{self.name}' must be a whole number, not {value!r}")
        if not np.isfinite(number):
            raise OptionError(f"'{self.name}' must be finite")
        if self.minimum is not None and number < self.minimum or self.maximum is not None and number > self.maximum:
            raise OptionError(f"'{self.name}' must lie in [{self.minimum}, {self.maximum}], not {number}")
        return number


def resolve_params(owner: str, declared, params=None) -> dict:
    """``params`` (a mapping of names to values) against the :class:`Param` tuple ``declared`` of
    ``owner``: defaults filled in, every value checked, unknown names an error naming what it takes."""
    params = dict(params or {})
    known = {p.name for p in declared}
    unknown = sorted(set(params) - known)
    if unknown:
        raise OptionError(f"{owner} has no parameter {', '.join(unknown)}; it takes {', '.join(sorted(known))}")
    return {p.name: p.check(params.get(p.name, p.default)) for p in declared}


@dataclass(frozen=True)
class TextureSpec:
    """A procedural texture: its name, a label and description for people, and its parameters."""

    name: str
    label: str
    description: str
    params: tuple
    function: object = field(repr=False, compare=False)

    def resolve(self, params=None) -> dict:
        """Defaults filled in and every value checked; unknown names are an error, not silently dropped."""
        return resolve_params(self.name, self.params, params)

    def evaluate(self, points, params=None, t=0.0, seed=None, dtype=np.float64):
        """``returns (color (n, 3), specular (n,), alpha (n,))`` float32 at ``points : (n, 3)``; ``dtype`` is
        the precision of the noise inside (float32 for baking: the result is float32 either way)."""
        shade = self.shade(points, params, t, seed, dtype)
        return shade.color, shade.specular, shade.alpha

    def shade(self, points, params=None, t=0.0, seed=None, dtype=np.float64, gradient=False) -> "Shade":
        """Everything the texture gives at ``points : (n, 3)`` (see :class:`Shade`); with ``gradient``, the
        height's gradient per unit of ``points`` too, where the texture has one in closed form
        (:attr:`analytic`; otherwise it stays None and :mod:`bump` differentiates the height)."""
        values = self.resolve(params)
        points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        color, specular, alpha, height, slope = self.function(points * values["scale"], values, t, seed,
                                                              _check_precision(dtype), bool(gradient))
        n = points.shape[0]

        def column(value):
            return np.ascontiguousarray(np.broadcast_to(np.asarray(value, dtype=np.float32), (n,)))

        if slope is not None:
            slope = (np.asarray(slope, dtype=np.float64) * values["scale"]).astype(np.float32)
        return Shade(color.astype(np.float32), column(specular), column(alpha), column(height), slope)

    @property
    def analytic(self) -> bool:
        """Whether :meth:`shade` gives the height's gradient in closed form (the Perlin-based textures)."""
        return self.name not in _STEP_TEXTURES


@dataclass(frozen=True)
class Shade:
    """A texture's values at n points, float32: ``color (n, 3)`` linear, ``specular``, ``alpha`` and
    ``height (n,)`` in [0, 1] (the pattern's value before the colours), ``gradient (n, 3)`` the height's
    gradient per unit of the points given (None unless asked for and known in closed form)."""

    color: np.ndarray
    specular: np.ndarray
    alpha: np.ndarray
    height: np.ndarray
    gradient: np.ndarray | None = None


# Textures whose heights are steps (their gradients are zero or infinite): bumps from them are differentiated
# over a texel's footprint, as a renderer's bump does.
_STEP_TEXTURES = frozenset({"CHECKER", "STRIPES", "DASHES"})


def _scale():
    return Param("scale", "float", 1.0, 1e-4, 1e4, "Texture frequency: how many features per unit of object space")


def _octaves(default=6):
    return Param("octaves", "int", default, 1, 16, "Number of noise octaves summed")


def _lacunarity():
    return Param("lacunarity", "float", 2.0, 1.0, 8.0, "Frequency factor from one octave to the next")


def _gain():
    return Param("gain", "float", 0.5, 0.0, 1.0, "Amplitude factor from one octave to the next (roughness)")


def _color(name, default, description):
    return Param(name, "color", default, description=description)


def _specular(default=0.5):
    return Param("specular", "float", default, 0.0, 1.0, "Specular level of the surface")


AXIS_INDEX = {"X": 0, "Y": 1, "Z": 2}


def _noise_field(p, t, seed, dtype, gradient, octaves=1, lacunarity=1.0, gain=1.0, absolute=False):
    """A layered noise and, when ``gradient`` is set, its exact gradient (else None)."""
    if gradient:
        return layered(p, octaves, lacunarity, gain, t, seed, dtype, absolute, gradient=True)
    return layered(p, octaves, lacunarity, gain, t, seed, dtype, absolute), None


def _clipped(value, slope):
    """A height clipped to [0, 1]: ``returns (height, gradient)``; the gradient is zero where it clips."""
    height = np.clip(value, 0.0, 1.0)
    if slope is not None:
        slope = slope * ((value > 0) & (value < 1))[:, None]
    return height, slope


def _smoothstep_slope(edge0, edge1, x):
    """The derivative of :func:`smoothstep` in ``x``."""
    t = np.clip((x - edge0) / (edge1 - edge0), 0.0, 1.0)
    return 6 * t * (1 - t) / (edge1 - edge0)


# Each texture function takes the scaled points ``p (n, 3)``, its resolved values ``v``, the time, seed and
# noise precision, and whether to compute its height's gradient (in units of p), and returns
# (colour, specular, alpha, height, gradient or None). The height is the pattern's value before colours.


def _noise_texture(p, v, t, seed, dtype, gradient):
    value, slope = _noise_field(p, t, seed, dtype, gradient)
    height, slope = _clipped(0.5 + 0.5 * value, None if slope is None else 0.5 * slope)
    return _two_colors(height, v["color_low"], v["color_high"]), v["specular"], 1.0, height, slope


def _fbm_texture(p, v, t, seed, dtype, gradient):
    total, slope = _noise_field(p, t, seed, dtype, gradient, v["octaves"], v["lacunarity"], v["gain"])
    amplitude = _amplitude(v["octaves"], v["gain"])
    height, slope = _clipped(0.5 + 0.5 * total / amplitude, None if slope is None else slope * (0.5 / amplitude))
    return _two_colors(height, v["color_low"], v["color_high"]), v["specular"], 1.0, height, slope


def _turbulence_texture(p, v, t, seed, dtype, gradient):
    total, slope = _noise_field(p, t, seed, dtype, gradient, v["octaves"], v["lacunarity"], v["gain"], True)
    amplitude = _amplitude(v["octaves"], v["gain"])
    height, slope = _clipped(total / amplitude, None if slope is None else slope / amplitude)
    return _two_colors(height, v["color_low"], v["color_high"]), v["specular"], 1.0, height, slope


def _marble(p, v, t, seed, dtype, gradient):
    turb, turb_slope = _noise_field(p, t, seed, dtype, gradient, v["octaves"], 2.0, 0.5, True)
    axis = AXIS_INDEX[v["axis"]]
    phase = 2 * np.pi * v["frequency"] * p[:, axis] + v["strength"] * turb
    profile = 0.5 + 0.5 * np.sin(phase)
    height = profile ** v["sharpness"]
    slope = None
    if turb_slope is not None:
        phase_slope = v["strength"] * turb_slope.astype(np.float64)
        phase_slope[:, axis] += 2 * np.pi * v["frequency"]
        # d(s^k) = k s^(k-1) ds; at a vein's centre s = 0 and ds = 0 together (cos = 0): the limit is finite
        # for k >= 1/2 and the cusp's one-sided slope is kept at 0 there.
        factor = v["sharpness"] * np.power(np.maximum(profile, 1e-12), v["sharpness"] - 1) * 0.5 * np.cos(phase)
        slope = phase_slope * factor[:, None]
    return _two_colors(height, v["color_vein"], v["color_base"]), v["specular"], 1.0, height, slope


def _wood(p, v, t, seed, dtype, gradient):
    radius = np.hypot(p[:, 0], p[:, 1])
    stretch = np.array([1.0, 1.0, 0.25])
    wobble, wobble_slope = _noise_field(p * stretch, t, seed, dtype, gradient)
    ring = radius * v["rings"] + v["strength"] * wobble
    fraction = ring - np.floor(ring)
    early, late = smoothstep(0.0, 0.6, fraction), smoothstep(0.6, 1.0, fraction)
    height = early * (1.0 - late)
    slope = None
    if wobble_slope is not None:
        ring_slope = v["strength"] * wobble_slope.astype(np.float64) * stretch
        outward = np.zeros_like(p)
        np.divide(p[:, :2], radius[:, None], out=outward[:, :2], where=radius[:, None] > 0)
        ring_slope += v["rings"] * outward
        profile_slope = _smoothstep_slope(0.0, 0.6, fraction) * (1.0 - late) - early * _smoothstep_slope(0.6, 1.0,
                                                                                                          fraction)
        slope = ring_slope * profile_slope[:, None]
    return _two_colors(height, v["color_dark"], v["color_light"]), v["specular"], 1.0, height, slope


def _granite(p, v, t, seed, dtype, gradient):
    amplitude = _amplitude(v["octaves"], 0.5)
    turb, turb_slope = _noise_field(p * 4.0, t, seed, dtype, gradient, v["octaves"], 2.0, 0.5, True)
    turb = turb / amplitude
    low, high = v["threshold"] - 0.05, v["threshold"] + 0.05
    speckle = smoothstep(low, high, turb)
    base_noise, base_slope = _noise_field(p, t, seed, dtype, gradient)
    base = 0.5 + 0.5 * base_noise
    color = _lerp(speckle[:, None], _two_colors(base, v["color_low"], v["color_high"]), np.asarray(v["color_speckle"]))
    # The height: the mottled base, with the speckles as pits down to 0.
    height = np.clip(base, 0.0, 1.0) * (1.0 - speckle)
    slope = None
    if turb_slope is not None:
        speckle_slope = _smoothstep_slope(low, high, turb)[:, None] * (4.0 / amplitude) * turb_slope
        slope = 0.5 * base_slope * ((base > 0) & (base < 1))[:, None] * (1.0 - speckle)[:, None]
        slope -= np.clip(base, 0.0, 1.0)[:, None] * speckle_slope
    return color, v["specular"], 1.0, height, slope


def _checker(p, v, t, seed, dtype, gradient):
    parity = (np.floor(p[:, 0]) + np.floor(p[:, 1]) + np.floor(p[:, 2])) % 2
    return _two_colors(parity, v["color_a"], v["color_b"]), v["specular"], 1.0, parity, None


def _stripes(p, v, t, seed, dtype, gradient):
    coordinate = p[:, AXIS_INDEX[v["axis"]]] * v["frequency"] + t * v["speed"]
    gap = (coordinate - np.floor(coordinate)) >= v["duty"]
    color = np.where(gap[:, None], np.asarray(v["color_gap"]), np.asarray(v["color_stripe"]))
    return color, v["specular"], np.where(gap, v["gap_alpha"], 1.0), (~gap).astype(np.float64), None


def _dashes(p, v, t, seed, dtype, gradient):
    along = p[:, AXIS_INDEX[v["axis"]]] * v["frequency"] + t * v["speed"]
    across = p[:, AXIS_INDEX[v["across"]]]
    dash = ((along - np.floor(along)) < v["duty"]) & (np.abs(across - v["offset"]) <= v["width"] / 2)
    color = np.where(dash[:, None], np.asarray(v["color_dash"]), np.asarray(v["color_background"]))
    return color, v["specular"], np.where(dash, 1.0, v["background_alpha"]), dash.astype(np.float64), None


_WHITE, _BLACK = (1.0, 1.0, 1.0), (0.0, 0.0, 0.0)
_AXES = ("X", "Y", "Z")

TEXTURES = {spec.name: spec for spec in (
    TextureSpec("NOISE", "Noise", "Perlin's improved noise between two colours",
                (_scale(), _color("color_low", _BLACK, "Colour where the noise is lowest"),
                 _color("color_high", _WHITE, "Colour where the noise is highest"), _specular()), _noise_texture),
    TextureSpec("FBM", "fBm", "Fractional Brownian motion: octaves of noise, each finer and fainter",
                (_scale(), _octaves(), _lacunarity(), _gain(), _color("color_low", _BLACK, "Colour of the lows"),
                 _color("color_high", _WHITE, "Colour of the highs"), _specular()), _fbm_texture),
    TextureSpec("TURBULENCE", "Turbulence", "Perlin's turbulence: the sum of absolute noise octaves",
                (_scale(), _octaves(), _lacunarity(), _gain(), _color("color_low", _BLACK, "Colour of calm areas"),
                 _color("color_high", _WHITE, "Colour of turbulent areas"), _specular()), _turbulence_texture),
    TextureSpec("MARBLE", "Marble", "Veins of sin(x + turbulence), as carved from a block of marble",
                (_scale(), _octaves(5), Param("axis", "enum", "X", items=_AXES, description="Direction across veins"),
                 Param("frequency", "float", 2.0, 0.0, 1e3, "Veins per unit along the axis"),
                 Param("strength", "float", 5.0, 0.0, 100.0, "How much turbulence bends the veins"),
                 Param("sharpness", "float", 0.5, 0.05, 10.0, "Exponent on the vein profile: below 1, thin veins"),
                 _color("color_vein", (0.05, 0.05, 0.08), "Colour of the veins"),
                 _color("color_base", (0.85, 0.83, 0.8), "Colour of the stone"), _specular(0.7)), _marble),
    TextureSpec("WOOD", "Wood", "Growth rings around the Z axis, wobbled by noise",
                (_scale(), Param("rings", "float", 8.0, 0.0, 1e3, "Rings per unit of radius"),
                 Param("strength", "float", 1.5, 0.0, 100.0, "How much noise bends the rings"),
                 _color("color_dark", (0.18, 0.08, 0.03), "Colour of the late wood"),
                 _color("color_light", (0.55, 0.32, 0.14), "Colour of the early wood"), _specular(0.3)), _wood),
    TextureSpec("GRANITE", "Granite", "Speckles where fine turbulence exceeds a threshold, on a mottled base",
                (_scale(), _octaves(4), Param("threshold", "float", 0.35, 0.0, 1.0, "Turbulence level of a speckle"),
                 _color("color_low", (0.35, 0.35, 0.36), "Darker base"),
                 _color("color_high", (0.6, 0.58, 0.57), "Lighter base"),
                 _color("color_speckle", (0.05, 0.05, 0.05), "Colour of the speckles"), _specular(0.6)), _granite),
    TextureSpec("CHECKER", "3D Checker", "Cubes of two colours filling space",
                (_scale(), _color("color_a", _WHITE, "First colour"), _color("color_b", _BLACK, "Second colour"),
                 _specular()), _checker),
    TextureSpec("STRIPES", "Stripes", "Parallel stripes across an axis, like a pedestrian crossing",
                (_scale(), Param("axis", "enum", "X", items=_AXES, description="Direction across the stripes"),
                 Param("frequency", "float", 4.0, 0.0, 1e3, "Stripes per unit"),
                 Param("duty", "float", 0.5, 0.0, 1.0, "Share of each period that is stripe"),
                 Param("speed", "float", 0.0, -1e3, 1e3, "Periods the stripes move per unit of time"),
                 _color("color_stripe", _WHITE, "Stripe colour"), _color("color_gap", (0.02, 0.02, 0.02), "Gap colour"),
                 Param("gap_alpha", "float", 1.0, 0.0, 1.0, "Opacity of the gaps (0: cut out)"), _specular()),
                _stripes),
    TextureSpec("DASHES", "Dashes", "A dashed line along one axis, of a given width across another",
                (_scale(), Param("axis", "enum", "X", items=_AXES, description="Direction of the line"),
                 Param("across", "enum", "Y", items=_AXES, description="Direction of the line's width"),
                 Param("frequency", "float", 2.0, 0.0, 1e3, "Dashes per unit"),
                 Param("duty", "float", 0.5, 0.0, 1.0, "Share of each period that is dash"),
                 Param("width", "float", 0.1, 0.0, 1e3, "Width of the line"),
                 Param("offset", "float", 0.0, -1e3, 1e3, "Position of the line's centre across it"),
                 Param("speed", "float", 0.0, -1e3, 1e3, "Periods the dashes move per unit of time"),
                 _color("color_dash", _WHITE, "Dash colour"),
                 _color("color_background", (0.05, 0.05, 0.05), "Background colour"),
                 Param("background_alpha", "float", 1.0, 0.0, 1.0, "Opacity of the background"), _specular()),
                _dashes),
)}


def texture_spec(name: str) -> TextureSpec:
    """The :class:`TextureSpec` called ``name``, or an error listing the textures there are."""
    try:
        return TEXTURES[name]
    except KeyError:
        raise OptionError(f"There is no texture {name!r}; choose one of {', '.join(TEXTURES)}") from None
