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

from .errors import OptionError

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
        self.p = np.concatenate([permutation, permutation]).astype(np.int64)
        hashed = _GRADIENTS[self.p & 15]
        self.gx, self.gy, self.gz = (np.ascontiguousarray(hashed[:, k]) for k in range(3))


_TABLES: dict = {}


def _tables(seed) -> _Tables:
    if seed not in _TABLES:
        _TABLES[seed] = _Tables(seed)
    return _TABLES[seed]


def fade(t):
    """Perlin's quintic ease curve ``6t^5 - 15t^4 + 10t^3``."""
    return t * t * t * (t * (t * 6 - 15) + 10)


def _lerp(t, a, b):
    return a + t * (b - a)


def _perlin_chunk(points: np.ndarray, tables: _Tables) -> np.ndarray:
    p, gx, gy, gz = tables.p, tables.gx, tables.gy, tables.gz
    x, y, z = points[:, 0], points[:, 1], points[:, 2]
    fx, fy, fz = np.floor(x), np.floor(y), np.floor(z)
    xi, yi, zi = (fx.astype(np.int64) & 255), (fy.astype(np.int64) & 255), (fz.astype(np.int64) & 255)
    x, y, z = x - fx, y - fy, z - fz
    u, v, w = fade(x), fade(y), fade(z)
    a = p[xi] + yi
    aa, ab = p[a] + zi, p[a + 1] + zi
    b = p[xi + 1] + yi
    ba, bb = p[b] + zi, p[b + 1] + zi
    x1, y1, z1 = x - 1, y - 1, z - 1

    def grad(h, px, py, pz):
        return gx[h] * px + gy[h] * py + gz[h] * pz

    return _lerp(
        w,
        _lerp(v, _lerp(u, grad(aa, x, y, z), grad(ba, x1, y, z)), _lerp(u, grad(ab, x, y1, z), grad(bb, x1, y1, z))),
        _lerp(v, _lerp(u, grad(aa + 1, x, y, z1), grad(ba + 1, x1, y, z1)),
              _lerp(u, grad(ab + 1, x, y1, z1), grad(bb + 1, x1, y1, z1))),
    )


def perlin(points, seed=None) -> np.ndarray:
    """Perlin's improved noise (2002), value for value his reference implementation in float64.

    ``points : (n, 3)``, ``returns (n,) float64`` in about [-1, 1]; zero at every integer lattice point.
    ``seed``: None for Perlin's permutation, an integer for a reshuffled one.
    """
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    tables = _tables(seed)
    out = np.empty(points.shape[0])
    for first in range(0, points.shape[0], _CHUNK):
        out[first:first + _CHUNK] = _perlin_chunk(points[first:first + _CHUNK], tables)
    return out


def noise(points, t=0.0, seed=None) -> np.ndarray:
    """Noise in space and time: at integer times the reference noise, shifted by ``t * offset``; between
    them the two neighbouring slices blended by Perlin's fade, so the texture moves smoothly.

    ``points : (n, 3)``, ``t`` a number; ``returns (n,) float64``. ``noise(p, 0) == perlin(p)``.
    """
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    step = np.floor(t)
    fraction = float(t - step)
    here = perlin(points + step * _TIME_OFFSET, seed) if step else perlin(points, seed)
    if fraction == 0.0:
        return here
    there = perlin(points + (step + 1) * _TIME_OFFSET, seed)
    return _lerp(fade(fraction), here, there)


def fbm(points, octaves=6, lacunarity=2.0, gain=0.5, t=0.0, seed=None) -> np.ndarray:
    """Fractional Brownian motion: ``sum_i gain^i * noise(lacunarity^i * p)`` over ``octaves`` octaves."""
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    total = np.zeros(points.shape[0])
    for octave in range(int(octaves)):
        total += gain ** octave * noise(points * lacunarity ** octave, t, seed)
    return total


def turbulence(points, octaves=6, lacunarity=2.0, gain=0.5, t=0.0, seed=None) -> np.ndarray:
    """Perlin's turbulence: ``sum_i gain^i * |noise(lacunarity^i * p)|``."""
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    total = np.zeros(points.shape[0])
    for octave in range(int(octaves)):
        total += gain ** octave * np.abs(noise(points * lacunarity ** octave, t, seed))
    return total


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
        params = dict(params or {})
        known = {p.name for p in self.params}
        unknown = sorted(set(params) - known)
        if unknown:
            raise OptionError(f"{self.name} has no parameter {', '.join(unknown)}; it takes {', '.join(sorted(known))}")
        return {p.name: p.check(params.get(p.name, p.default)) for p in self.params}

    def evaluate(self, points, params=None, t=0.0, seed=None):
        """``returns (color (n, 3), specular (n,), alpha (n,))`` float32 at ``points : (n, 3)``."""
        values = self.resolve(params)
        points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        color, specular, alpha = self.function(points * values["scale"], values, t, seed)
        n = points.shape[0]
        specular = np.broadcast_to(np.asarray(specular, dtype=np.float32), (n,))
        alpha = np.broadcast_to(np.asarray(alpha, dtype=np.float32), (n,))
        return color.astype(np.float32), np.ascontiguousarray(specular), np.ascontiguousarray(alpha)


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


def _noise_texture(p, v, t, seed):
    value = 0.5 + 0.5 * noise(p, t, seed)
    return _two_colors(value, v["color_low"], v["color_high"]), v["specular"], 1.0


def _fbm_texture(p, v, t, seed):
    total = fbm(p, v["octaves"], v["lacunarity"], v["gain"], t, seed)
    value = 0.5 + 0.5 * total / _amplitude(v["octaves"], v["gain"])
    return _two_colors(value, v["color_low"], v["color_high"]), v["specular"], 1.0


def _turbulence_texture(p, v, t, seed):
    total = turbulence(p, v["octaves"], v["lacunarity"], v["gain"], t, seed)
    value = total / _amplitude(v["octaves"], v["gain"])
    return _two_colors(value, v["color_low"], v["color_high"]), v["specular"], 1.0


def _marble(p, v, t, seed):
    turb = turbulence(p, v["octaves"], 2.0, 0.5, t, seed)
    value = 0.5 + 0.5 * np.sin(2 * np.pi * v["frequency"] * p[:, AXIS_INDEX[v["axis"]]] + v["strength"] * turb)
    value = value ** v["sharpness"]
    return _two_colors(value, v["color_vein"], v["color_base"]), v["specular"], 1.0


def _wood(p, v, t, seed):
    radius = np.hypot(p[:, 0], p[:, 1])
    ring = radius * v["rings"] + v["strength"] * noise(p * np.array([1.0, 1.0, 0.25]), t, seed)
    fraction = ring - np.floor(ring)
    value = smoothstep(0.0, 0.6, fraction) * (1.0 - smoothstep(0.6, 1.0, fraction))
    return _two_colors(value, v["color_dark"], v["color_light"]), v["specular"], 1.0


def _granite(p, v, t, seed):
    turb = turbulence(p * 4.0, v["octaves"], 2.0, 0.5, t, seed) / _amplitude(v["octaves"], 0.5)
    speckle = smoothstep(v["threshold"] - 0.05, v["threshold"] + 0.05, turb)
    base = _two_colors(0.5 + 0.5 * noise(p, t, seed), v["color_low"], v["color_high"])
    return _lerp(speckle[:, None], base, np.asarray(v["color_speckle"])), v["specular"], 1.0


def _checker(p, v, t, seed):
    parity = (np.floor(p[:, 0]) + np.floor(p[:, 1]) + np.floor(p[:, 2])) % 2
    return _two_colors(parity, v["color_a"], v["color_b"]), v["specular"], 1.0


def _stripes(p, v, t, seed):
    coordinate = p[:, AXIS_INDEX[v["axis"]]] * v["frequency"] + t * v["speed"]
    gap = (coordinate - np.floor(coordinate)) >= v["duty"]
    color = np.where(gap[:, None], np.asarray(v["color_gap"]), np.asarray(v["color_stripe"]))
    return color, v["specular"], np.where(gap, v["gap_alpha"], 1.0)


def _dashes(p, v, t, seed):
    along = p[:, AXIS_INDEX[v["axis"]]] * v["frequency"] + t * v["speed"]
    across = p[:, AXIS_INDEX[v["across"]]]
    dash = ((along - np.floor(along)) < v["duty"]) & (np.abs(across - v["offset"]) <= v["width"] / 2)
    color = np.where(dash[:, None], np.asarray(v["color_dash"]), np.asarray(v["color_background"]))
    return color, v["specular"], np.where(dash, 1.0, v["background_alpha"])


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
