# SPDX-License-Identifier: GPL-3.0-or-later
"""Blender shader node trees evaluated with NumPy, node by node, value for value what Cycles computes.

A tree is plain data here (:class:`Node`, read from Blender by ``addon/blender/node_bake.py`` with node
groups and reroutes flattened): each node has its Blender type (``bl_idname``), its properties and its
inputs, each either a constant or a :class:`Link` to another node's output. :func:`evaluate` computes one
output at a chunk of samples (:class:`Samples`: the texture coordinates a bake point has), every node
vectorised over the chunk and computed once however many nodes read it. The formulas are Cycles' (its
SVM node definitions are the specification; see CONVENTIONS.md section 8); Blender's implicit socket
conversions apply where a link joins sockets of different types.

Values: a float socket is ``(n,)`` float64, a vector or colour socket ``(n, 3)`` float64 (colours are
linear RGB; their alpha is not carried, as in Cycles' SVM).
"""

from dataclasses import dataclass, field

import numpy as np

from .. import colour
from ..errors import TexturyError
from . import cyclesnoise, sampling

__all__ = ["Link", "Node", "Samples", "convert", "Evaluator", "evaluate", "unsupported", "rgb_to_hsv", "hsv_to_rgb",
           "euler_matrix", "LUMINANCE", "LUMINANCE_5", "RAMP_TABLE", "IMAGE_FILTERS", "IMPLICIT_GENERATED"]

# Cycles' luminance of linear Rec.709 (what a colour plugged into a float socket becomes): Blender 4.x's
# colour configuration gives the sRGB standard's rounded weights, 5.x's (ACES-based) the exact ones.
LUMINANCE = np.array([0.2126729, 0.7151522, 0.0721750])
LUMINANCE_5 = np.array([0.2126390059, 0.7151686788, 0.0721923154])
# Cycles evaluates a Color Ramp through a table of this many entries, interpolated linearly.
RAMP_TABLE = 257


@dataclass(frozen=True)
class Link:
    """An input fed by ``node``'s output ``socket`` (its identifier), of socket type ``kind``
    ('VALUE', 'VECTOR' or 'RGBA')."""

    node: str
    socket: str
    kind: str


@dataclass
class Node:
    """One node: its ``name``, ``type`` (Blender's ``bl_idname``), ``props`` (the properties its kernel
    reads) and ``inputs``: socket identifier -> ``(socket type, Link or constant)``."""

    name: str
    type: str
    props: dict = field(default_factory=dict)
    inputs: dict = field(default_factory=dict)


class Samples:
    """What a bake point knows, ``(n, 3)`` float64 each: ``generated`` (the object's box mapped to 0..1),
    ``object`` (object-space position), ``normal`` (object-space shading normal), ``position`` and
    ``world_normal`` (world space), ``uv`` (UV map name -> ``(n, 3)``, z = 0) and ``active_uv`` (the name
    an empty UV map name means; a mapping). Any of the arrays may be left out and given by ``derive(name,
    samples)`` when a node first reads it (a tree without Geometry or a normal computes none); ``count`` is then the
    number of samples."""

    def __init__(self, generated=None, object=None, normal=None, position=None, world_normal=None, uv=None,
                 active_uv: str = "", luminance=LUMINANCE, derive=None, count=None):
        self.uv, self.active_uv = uv if uv is not None else {}, active_uv
        self.luminance, self._derive = luminance, derive
        self._given = {"generated": generated, "object": object, "normal": normal, "position": position,
                       "world_normal": world_normal}
        self._count = count

    def _get(self, name: str) -> np.ndarray:
        if self._given[name] is None and self._derive is not None:
            self._given[name] = self._derive(name, self)
        return self._given[name]

    generated = property(lambda self: self._get("generated"))
    object = property(lambda self: self._get("object"))
    normal = property(lambda self: self._get("normal"))
    position = property(lambda self: self._get("position"))
    world_normal = property(lambda self: self._get("world_normal"))

    @property
    def count(self) -> int:
        return self._count if self._count is not None else self.object.shape[0]

    def uv_map(self, name: str) -> np.ndarray:
        name = name or self.active_uv
        if name not in self.uv:
            raise TexturyError(f"the material reads the UV map '{name}', which the mesh does not have")
        return self.uv[name]


def convert(value: np.ndarray, source: str, target: str, luminance=LUMINANCE) -> np.ndarray:
    """Blender's implicit conversion between socket types: a float spreads to a vector or colour, a
    vector becomes the mean of its components, a colour its ``luminance``; vectors and colours pass as
    they are."""
    if source == target or {source, target} == {"VECTOR", "RGBA"}:
        return value
    if source == "VALUE":
        return np.repeat(value[:, None], 3, axis=1)
    if target != "VALUE":
        raise TexturyError(f"a {source} socket cannot feed a {target} socket")
    return value @ luminance if source == "RGBA" else value.mean(axis=1)


class Evaluator:
    """Evaluates outputs of ``nodes`` (name -> :class:`Node`) at ``samples``; each node runs once."""

    def __init__(self, nodes: dict, samples: Samples):
        self.nodes = nodes
        self.samples = samples
        self.done = {}
        # The outputs some node reads: a kernel may leave out the others (a Noise's Color when only its Fac
        # is read); one asked for later (a bake target) has its node run again with it.
        self.read = {(source.node, source.socket) for node in nodes.values()
                     for _, source in node.inputs.values() if isinstance(source, Link)}
        self.octaves = cyclesnoise.Octaves()  # Noise octaves Noise nodes of the same points share

    def output(self, link: Link) -> np.ndarray:
        done = self.done.get(link.node)
        if done is None or link.socket not in done:
            node = self.nodes[link.node]
            kernel = KERNELS.get(node.type)
            if kernel is None:
                raise TexturyError(f"Textury cannot evaluate the node '{node.name}' ({node.type})")
            self.read.add((link.node, link.socket))
            self.done[link.node] = done = kernel(node, _Inputs(self, node), self.samples)
        return done[link.socket]

    def value(self, source, kind: str, want: str) -> np.ndarray:
        """An input's value (a :class:`Link` or a constant of socket type ``kind``) as type ``want``."""
        n = self.samples.count
        if isinstance(source, Link):
            return convert(self.output(source), source.kind, want, self.samples.luminance)
        if kind == "VALUE":
            constant = np.full(n, float(source))
        else:
            constant = np.broadcast_to(np.asarray(source, dtype=np.float64)[:3], (n, 3))
        return convert(constant, kind, want, self.samples.luminance)


class _Inputs:
    """A node's inputs as its kernel asks for them: ``inputs.get(identifier, type)``."""

    def __init__(self, evaluator: Evaluator, node: Node):
        self.evaluator, self.node = evaluator, node

    def get(self, identifier: str, want: str) -> np.ndarray:
        kind, source = self.node.inputs[identifier]
        return self.evaluator.value(source, kind, want)

    def read(self, socket: str) -> bool:
        """Whether the node's output ``socket`` is read by some node of the tree (or was asked for)."""
        return (self.node.name, socket) in self.evaluator.read

    def linked(self, identifier: str) -> bool:
        return isinstance(self.node.inputs.get(identifier, (None, None))[1], Link)


def evaluate(nodes: dict, target: Link, samples: Samples, want: str | None = None) -> np.ndarray:
    """The output ``target`` of the tree ``nodes`` at ``samples`` (as type ``want``, default its own)."""
    return convert(Evaluator(nodes, samples).output(target), target.kind, want or target.kind, samples.luminance)


def unsupported(nodes: dict, target: Link) -> list[str]:
    """The nodes feeding ``target`` that Textury cannot evaluate (names with their types), in the order
    met; an empty list means the whole sub-tree can be baked."""
    found, seen, stack = [], set(), [target.node]
    while stack:
        name = stack.pop()
        if name in seen:
            continue
        seen.add(name)
        node = nodes[name]
        if node.type not in KERNELS or not _props_supported(node):
            why = node.props.get("why")  # what the reader found wrong, where it says
            found.append(f"'{node.name}' ({node.type.removeprefix('ShaderNode')}{': ' + why if why else ''})")
        stack += [source.node for _, source in node.inputs.values() if isinstance(source, Link)]
    return found


def _props_supported(node: Node) -> bool:
    check = PROPERTY_CHECKS.get(node.type)
    return check is None or check(node.props)


# --- Safe arithmetic as Cycles defines it -------------------------------------------------------------

def _safe_divide(a, b):
    return np.divide(a, b, out=np.zeros(np.broadcast(a, b).shape), where=b != 0)


def _safe_pow(a, b):
    bad = (a < 0) & (b != np.floor(b))
    with np.errstate(all="ignore"):
        result = np.power(a, b)
    return np.where(bad | ~np.isfinite(result), 0.0, result)


def _safe_log(a, b):
    good = (a > 0) & (b > 0)
    with np.errstate(all="ignore"):
        result = _safe_divide(np.log(np.where(good, a, 1.0)), np.log(np.where(good, b, 2.0)))
    return np.where(good, result, 0.0)


def _wrap(value, high, low):
    span = high - low
    with np.errstate(all="ignore"):
        wrapped = value - span * np.floor(_safe_divide(value - low, span))
    return np.where(span != 0, wrapped, low)


def _pingpong(a, scale):
    with np.errstate(all="ignore"):
        fraction = _safe_divide(a - scale, scale * 2)
        result = np.abs((fraction - np.floor(fraction)) * scale * 2 - scale)
    return np.where(scale != 0, result, 0.0)


def _smooth_min(a, b, k):
    h = _safe_divide(np.maximum(k - np.abs(a - b), 0.0), k)
    return np.where(k != 0, np.minimum(a, b) - h * h * h * k / 6.0, np.minimum(a, b))


def _modulo(a, b):
    with np.errstate(all="ignore"):
        result = np.fmod(a, np.where(b != 0, b, 1.0))
    return np.where(b != 0, result, 0.0)


def _floored_modulo(a, b):
    return np.where(b != 0, a - np.floor(_safe_divide(a, b)) * b, 0.0)


def _sign(a):
    return np.sign(a)


MATH = {
    "ADD": lambda a, b, c: a + b,
    "SUBTRACT": lambda a, b, c: a - b,
    "MULTIPLY": lambda a, b, c: a * b,
    "DIVIDE": lambda a, b, c: _safe_divide(a, b),
    "MULTIPLY_ADD": lambda a, b, c: a * b + c,
    "POWER": lambda a, b, c: _safe_pow(a, b),
    "LOGARITHM": lambda a, b, c: _safe_log(a, b),
    "SQRT": lambda a, b, c: np.sqrt(np.maximum(a, 0.0)),
    "INVERSE_SQRT": lambda a, b, c: _safe_divide(1.0, np.sqrt(np.maximum(a, 0.0))),
    "ABSOLUTE": lambda a, b, c: np.abs(a),
    "RADIANS": lambda a, b, c: a * (np.pi / 180.0),
    "DEGREES": lambda a, b, c: a * (180.0 / np.pi),
    "MINIMUM": lambda a, b, c: np.minimum(a, b),
    "MAXIMUM": lambda a, b, c: np.maximum(a, b),
    "LESS_THAN": lambda a, b, c: (a < b).astype(np.float64),
    "GREATER_THAN": lambda a, b, c: (a > b).astype(np.float64),
    "SIGN": lambda a, b, c: _sign(a),
    "COMPARE": lambda a, b, c: (np.abs(a - b) <= np.maximum(c, 1e-5)).astype(np.float64),
    "SMOOTH_MIN": lambda a, b, c: _smooth_min(a, b, c),
    "SMOOTH_MAX": lambda a, b, c: -_smooth_min(-a, -b, c),
    "ROUND": lambda a, b, c: np.floor(a + 0.5),
    "FLOOR": lambda a, b, c: np.floor(a),
    "CEIL": lambda a, b, c: np.ceil(a),
    "TRUNC": lambda a, b, c: np.trunc(a),
    "FRACT": lambda a, b, c: a - np.floor(a),
    "MODULO": lambda a, b, c: _modulo(a, b),
    "FLOORED_MODULO": lambda a, b, c: _floored_modulo(a, b),
    "WRAP": lambda a, b, c: _wrap(a, b, c),
    "SNAP": lambda a, b, c: np.floor(_safe_divide(a, b)) * b,
    "PINGPONG": lambda a, b, c: _pingpong(a, b),
    "SINE": lambda a, b, c: np.sin(a),
    "COSINE": lambda a, b, c: np.cos(a),
    "TANGENT": lambda a, b, c: np.tan(a),
    "SINH": lambda a, b, c: np.sinh(np.clip(a, -700, 700)),
    "COSH": lambda a, b, c: np.cosh(np.clip(a, -700, 700)),
    "TANH": lambda a, b, c: np.tanh(a),
    "ARCSINE": lambda a, b, c: np.arcsin(np.clip(a, -1.0, 1.0)),
    "ARCCOSINE": lambda a, b, c: np.arccos(np.clip(a, -1.0, 1.0)),
    "ARCTANGENT": lambda a, b, c: np.arctan(a),
    "ARCTAN2": lambda a, b, c: np.arctan2(a, b),
    "EXPONENT": lambda a, b, c: np.exp(np.minimum(a, 700.0)),
}


def _math(node, inputs, samples):
    a, b, c = (inputs.get(name, "VALUE") for name in ("Value", "Value_001", "Value_002"))
    with np.errstate(all="ignore"):
        result = MATH[node.props["operation"]](a, b, c)
    if node.props.get("use_clamp"):
        result = np.clip(result, 0.0, 1.0)
    return {"Value": _finite(result)}


def _finite(values):
    """Cycles keeps no NaN or infinity in a node's output: they become 0."""
    return np.where(np.isfinite(values), values, 0.0)


def _dot(a, b):
    return np.einsum("ij,ij->i", a, b)


def _normalize(a):
    length = np.sqrt(_dot(a, a))
    return _safe_divide(a, length[:, None])


def _refract(incident, normal, eta):
    cosine = _dot(normal, incident)
    k = 1.0 - eta * eta * (1.0 - cosine * cosine)
    out = eta[:, None] * incident - (eta * cosine + np.sqrt(np.maximum(k, 0.0)))[:, None] * normal
    return np.where((k < 0)[:, None], 0.0, out)


VECTOR_MATH = {
    "ADD": lambda a, b, c, s: a + b,
    "SUBTRACT": lambda a, b, c, s: a - b,
    "MULTIPLY": lambda a, b, c, s: a * b,
    "DIVIDE": lambda a, b, c, s: _safe_divide(a, b),
    "MULTIPLY_ADD": lambda a, b, c, s: a * b + c,
    "CROSS_PRODUCT": lambda a, b, c, s: np.cross(a, b),
    "PROJECT": lambda a, b, c, s: _safe_divide(_dot(a, b), _dot(b, b))[:, None] * b,
    "REFLECT": lambda a, b, c, s: a - 2.0 * _dot(_normalize(b), a)[:, None] * _normalize(b),
    "REFRACT": lambda a, b, c, s: _refract(a, _normalize(b), s),
    "FACEFORWARD": lambda a, b, c, s: np.where((_dot(c, b) < 0)[:, None], a, -a),
    "SCALE": lambda a, b, c, s: a * s[:, None],
    "NORMALIZE": lambda a, b, c, s: _normalize(a),
    "SNAP": lambda a, b, c, s: np.floor(_safe_divide(a, b)) * b,
    "FLOOR": lambda a, b, c, s: np.floor(a),
    "CEIL": lambda a, b, c, s: np.ceil(a),
    "MODULO": lambda a, b, c, s: _modulo(a, b),
    "WRAP": lambda a, b, c, s: _wrap(a, b, c),
    "FRACTION": lambda a, b, c, s: a - np.floor(a),
    "ABSOLUTE": lambda a, b, c, s: np.abs(a),
    "POWER": lambda a, b, c, s: _safe_pow(a, b),
    "SIGN": lambda a, b, c, s: np.sign(a),
    "MINIMUM": lambda a, b, c, s: np.minimum(a, b),
    "MAXIMUM": lambda a, b, c, s: np.maximum(a, b),
    "SINE": lambda a, b, c, s: np.sin(a),
    "COSINE": lambda a, b, c, s: np.cos(a),
    "TANGENT": lambda a, b, c, s: np.tan(a),
}
VECTOR_MATH_VALUES = {
    "DOT_PRODUCT": lambda a, b: _dot(a, b),
    "DISTANCE": lambda a, b: np.sqrt(_dot(a - b, a - b)),
    "LENGTH": lambda a, b: np.sqrt(_dot(a, a)),
}


def _vector_math(node, inputs, samples):
    a, b, c = (inputs.get(name, "VECTOR") for name in ("Vector", "Vector_001", "Vector_002"))
    operation = node.props["operation"]
    n = samples.count
    with np.errstate(all="ignore"):
        if operation in VECTOR_MATH_VALUES:
            value = VECTOR_MATH_VALUES[operation](a, b)
            return {"Value": _finite(value), "Vector": np.zeros((n, 3))}
        scale = inputs.get("Scale", "VALUE")
        vector = VECTOR_MATH[operation](a, b, c, scale)
    return {"Vector": _finite(vector), "Value": np.zeros(n)}


# --- Colour blending (Cycles' svm_mix) ----------------------------------------------------------------

def rgb_to_hsv(rgb):
    """``(n, 3)`` linear RGB to hue, saturation, value as Cycles converts them."""
    high = rgb.max(axis=1)
    low = rgb.min(axis=1)
    delta = high - low
    saturation = np.where(high != 0, _safe_divide(delta, high), 0.0)
    r, g, b = rgb.T
    safe = np.where(delta != 0, delta, 1.0)
    cr, cg, cb = (high - r) / safe, (high - g) / safe, (high - b) / safe
    hue = np.where(r == high, cb - cg, np.where(g == high, 2.0 + cr - cb, 4.0 + cg - cr)) / 6.0
    hue = np.where(hue < 0, hue + 1.0, hue)
    hue = np.where(saturation != 0, hue, 0.0)
    return np.column_stack([hue, saturation, high])


def hsv_to_rgb(hsv):
    """Hue, saturation, value back to ``(n, 3)`` RGB, as Cycles converts them."""
    h, s, v = hsv.T
    h = np.where(h == 1.0, 0.0, h) * 6.0
    i = np.floor(h)
    f = h - i
    p, q, t = v * (1 - s), v * (1 - s * f), v * (1 - s * (1 - f))
    choices = [np.column_stack(parts) for parts in ((v, t, p), (q, v, p), (p, v, t), (p, q, v), (t, p, v),
                                                     (v, p, q))]
    index = np.where((i >= 0) & (i <= 4), i, 5).astype(np.int64)  # Cycles' last branch takes the rest
    rgb = np.choose(index[:, None], choices)
    return np.where((s == 0)[:, None], np.column_stack([v, v, v]), rgb)


def _blend(kind, t, c1, c2):
    tm = 1.0 - t
    tc = t[:, None]
    tmc = tm[:, None]
    if kind == "MIX":
        return tmc * c1 + tc * c2
    if kind == "ADD":
        return c1 + tc * c2
    if kind == "MULTIPLY":
        return c1 * (tmc + tc * c2)
    if kind == "SCREEN":
        return 1.0 - (tmc + tc * (1.0 - c2)) * (1.0 - c1)
    if kind == "OVERLAY":
        return np.where(c1 < 0.5, c1 * (tmc + 2.0 * tc * c2), 1.0 - (tmc + 2.0 * tc * (1.0 - c2)) * (1.0 - c1))
    if kind == "SUBTRACT":
        return c1 - tc * c2
    if kind == "DIVIDE":
        return np.where(c2 != 0, tmc * c1 + tc * _safe_divide(c1, c2), c1)
    if kind == "DIFFERENCE":
        return tmc * c1 + tc * np.abs(c1 - c2)
    if kind == "EXCLUSION":
        return np.maximum(tmc * c1 + tc * (c1 + c2 - 2.0 * c1 * c2), 0.0)
    if kind == "DARKEN":
        return tmc * c1 + tc * np.minimum(c1, c2)
    if kind == "LIGHTEN":
        return tmc * c1 + tc * np.maximum(c1, c2)
    if kind == "DODGE":
        tmp = 1.0 - tc * c2
        dodged = np.where(tmp <= 0, 1.0, np.minimum(_safe_divide(c1, tmp), 1.0))
        return np.where(c1 != 0, dodged, c1)
    if kind == "BURN":
        tmp = tmc + tc * c2
        return np.where(tmp <= 0, 0.0, np.clip(1.0 - _safe_divide(1.0 - c1, tmp), 0.0, 1.0))
    if kind == "SOFT_LIGHT":
        screen = 1.0 - (1.0 - c2) * (1.0 - c1)
        return tmc * c1 + tc * ((1.0 - c1) * c2 * c1 + c1 * screen)
    if kind == "LINEAR_LIGHT":
        return c1 + tc * (2.0 * c2 - 1.0)
    if kind in ("HUE", "SATURATION", "VALUE", "COLOR"):
        return _blend_hsv(kind, t, c1, c2)
    raise TexturyError(f"Textury does not know the blend mode {kind}")


def _blend_hsv(kind, t, c1, c2):
    hsv1, hsv2 = rgb_to_hsv(c1), rgb_to_hsv(c2)
    tc, tmc = t[:, None], (1.0 - t)[:, None]
    if kind == "VALUE":
        hsv1[:, 2] = (1.0 - t) * hsv1[:, 2] + t * hsv2[:, 2]
        return hsv_to_rgb(hsv1)
    if kind == "SATURATION":
        changed = hsv1.copy()
        changed[:, 1] = (1.0 - t) * hsv1[:, 1] + t * hsv2[:, 1]
        return np.where((hsv1[:, 1] != 0)[:, None], hsv_to_rgb(changed), c1)
    # HUE and COLOR: the second colour's hue (and saturation), where it has any
    changed = hsv1.copy()
    changed[:, 0] = hsv2[:, 0]
    if kind == "COLOR":
        changed[:, 1] = hsv2[:, 1]
    mixed = tmc * c1 + tc * hsv_to_rgb(changed)
    return np.where((hsv2[:, 1] != 0)[:, None], mixed, c1)


def _mix(node, inputs, samples):
    kind = node.props["data_type"]
    n = samples.count
    zeros = {"Result_Float": np.zeros(n), "Result_Vector": np.zeros((n, 3)), "Result_Color": np.zeros((n, 3))}
    if kind == "VECTOR" and node.props.get("factor_mode") == "NON_UNIFORM":
        factor = inputs.get("Factor_Vector", "VECTOR")
        if node.props.get("clamp_factor", True):
            factor = np.clip(factor, 0.0, 1.0)
    else:
        factor = inputs.get("Factor_Float", "VALUE")
        if node.props.get("clamp_factor", True):
            factor = np.clip(factor, 0.0, 1.0)
    if kind == "FLOAT":
        a, b = inputs.get("A_Float", "VALUE"), inputs.get("B_Float", "VALUE")
        return {**zeros, "Result_Float": (1.0 - factor) * a + factor * b}
    if kind == "VECTOR":
        a, b = inputs.get("A_Vector", "VECTOR"), inputs.get("B_Vector", "VECTOR")
        weight = factor if factor.ndim == 2 else factor[:, None]
        return {**zeros, "Result_Vector": (1.0 - weight) * a + weight * b}
    a, b = inputs.get("A_Color", "RGBA"), inputs.get("B_Color", "RGBA")
    result = _blend(node.props.get("blend_type", "MIX"), factor, a, b)
    if node.props.get("clamp_result"):
        result = np.clip(result, 0.0, 1.0)
    return {**zeros, "Result_Color": result}


# --- Ranges, colours and vectors ----------------------------------------------------------------------

def _smoothstep(low, high, x):
    t = _safe_divide(x - low, high - low)
    shaped = t * t * (3.0 - 2.0 * t)
    return np.where(x < low, 0.0, np.where(x >= high, 1.0, shaped))


def _smootherstep(low, high, x):
    t = np.clip(_safe_divide(x - low, high - low), 0.0, 1.0)
    return t * t * t * (t * (t * 6.0 - 15.0) + 10.0)


def _map_range_values(kind, value, low, high, to_low, to_high, steps, clamp):
    """Map Range's formula on arrays of one shape (floats, or vectors component by component)."""
    factor = _safe_divide(value - low, high - low)
    if kind == "STEPPED":
        factor = np.where(steps > 0, _safe_divide(np.floor(factor * (steps + 1.0)), steps), 0.0)
    elif kind == "SMOOTHSTEP":
        factor = np.where(low > high, 1.0 - _smoothstep(high, low, value), _smoothstep(low, high, value))
    elif kind == "SMOOTHERSTEP":
        factor = np.where(low > high, 1.0 - _smootherstep(high, low, value), _smootherstep(low, high, value))
    result = to_low + factor * (to_high - to_low)
    if clamp and kind in ("LINEAR", "STEPPED"):
        result = np.where(to_low > to_high, np.clip(result, to_high, to_low), np.clip(result, to_low, to_high))
    return result


def _map_range(node, inputs, samples):
    kind = node.props.get("interpolation_type", "LINEAR")
    clamp = bool(node.props.get("clamp"))
    n = samples.count
    if node.props.get("data_type", "FLOAT") == "FLOAT_VECTOR":
        names = ("Vector", "From_Min_FLOAT3", "From_Max_FLOAT3", "To_Min_FLOAT3", "To_Max_FLOAT3", "Steps_FLOAT3")
        vector = _map_range_values(kind, *(inputs.get(name, "VECTOR") for name in names), clamp)
        return {"Result": np.zeros(n), "Vector": vector}
    names = ("Value", "From Min", "From Max", "To Min", "To Max", "Steps")
    result = _map_range_values(kind, *(inputs.get(name, "VALUE") for name in names), clamp)
    return {"Result": result, "Vector": np.zeros((n, 3))}


def _clamp(node, inputs, samples):
    value, low, high = (inputs.get(name, "VALUE") for name in ("Value", "Min", "Max"))
    if node.props.get("clamp_type", "MINMAX") == "RANGE":
        return {"Result": np.where(low > high, np.clip(value, high, low), np.clip(value, low, high))}
    return {"Result": np.minimum(np.maximum(value, low), high)}


def _invert(node, inputs, samples):
    factor = inputs.get("Fac", "VALUE")[:, None]
    color = inputs.get("Color", "RGBA")
    return {"Color": (1.0 - factor) * color + factor * (1.0 - color)}


def _separate_xyz(node, inputs, samples):
    vector = inputs.get("Vector", "VECTOR")
    return {"X": vector[:, 0], "Y": vector[:, 1], "Z": vector[:, 2]}


def _combine_xyz(node, inputs, samples):
    return {"Vector": np.column_stack([inputs.get(name, "VALUE") for name in ("X", "Y", "Z")])}


def _separate_color(node, inputs, samples):
    color = inputs.get("Color", "RGBA")
    if node.props.get("mode", "RGB") == "HSV":
        color = rgb_to_hsv(color)
    return {"Red": color[:, 0], "Green": color[:, 1], "Blue": color[:, 2]}


def _combine_color(node, inputs, samples):
    color = np.column_stack([inputs.get(name, "VALUE") for name in ("Red", "Green", "Blue")])
    if node.props.get("mode", "RGB") == "HSV":
        color = hsv_to_rgb(color)
    return {"Color": color}


def _rgb(node, inputs, samples):
    return {"Color": np.broadcast_to(np.asarray(node.props["color"][:3], dtype=np.float64), (samples.count, 3))}


def _value(node, inputs, samples):
    return {"Value": np.full(samples.count, float(node.props["value"]))}


def _read_outputs(inputs, outputs: dict) -> dict:
    """The outputs (name -> function giving the array) some node reads, computed; the others left out."""
    return {name: make() for name, make in outputs.items() if inputs.read(name)}


def _texture_coordinate(node, inputs, samples):
    zeros = lambda: np.zeros((samples.count, 3))  # noqa: E731
    return _read_outputs(inputs, {
        "Generated": lambda: samples.generated, "Normal": lambda: samples.normal,
        "UV": lambda: samples.uv_map(""), "Object": lambda: samples.object, "Camera": zeros, "Window": zeros,
        "Reflection": zeros})


def _uv_map(node, inputs, samples):
    return {"UV": samples.uv_map(node.props.get("uv_map", ""))}


def _geometry(node, inputs, samples):
    vectors = lambda: np.zeros((samples.count, 3))  # noqa: E731
    values = lambda: np.zeros(samples.count)  # noqa: E731
    return _read_outputs(inputs, {
        "Position": lambda: samples.position, "Normal": lambda: samples.world_normal, "Tangent": vectors,
        "True Normal": lambda: samples.world_normal, "Incoming": vectors, "Parametric": vectors,
        "Backfacing": values, "Pointiness": values, "Random Per Island": values})


def euler_matrix(rotation):
    """``(n, 3)`` XYZ Euler angles to ``(n, 3, 3)`` rotation matrices (X applied first), as Blender's."""
    x, y, z = rotation.T
    cx, sx, cy, sy, cz, sz = np.cos(x), np.sin(x), np.cos(y), np.sin(y), np.cos(z), np.sin(z)
    matrix = np.empty((rotation.shape[0], 3, 3))
    matrix[:, 0] = np.column_stack([cy * cz, sy * sx * cz - cx * sz, sy * cx * cz + sx * sz])
    matrix[:, 1] = np.column_stack([cy * sz, sy * sx * sz + cx * cz, sy * cx * sz - sx * cz])
    matrix[:, 2] = np.column_stack([-sy, cy * sx, cy * cx])
    return matrix


def _mapping(node, inputs, samples):
    vector = inputs.get("Vector", "VECTOR")
    kind = node.props.get("vector_type", "POINT")
    location = inputs.get("Location", "VECTOR") if kind in ("POINT", "TEXTURE") else 0.0
    rotation = euler_matrix(inputs.get("Rotation", "VECTOR"))
    scale = inputs.get("Scale", "VECTOR")
    if kind == "TEXTURE":  # the inverse transform: (R^-1 (v - location)) / scale
        turned = np.einsum("nji,nj->ni", rotation, vector - location)
        return {"Vector": _safe_divide(turned, scale)}
    if kind == "NORMAL":
        return {"Vector": _normalize(np.einsum("nij,nj->ni", rotation, _safe_divide(vector, scale)))}
    return {"Vector": np.einsum("nij,nj->ni", rotation, vector * scale) + location}


def _checker(node, inputs, samples):
    p = inputs.get("Vector", "VECTOR") * inputs.get("Scale", "VALUE")[:, None]
    p = (p + 0.000001) * 0.999999
    cells = np.abs(np.floor(p)).astype(np.int64) % 2
    fac = ((cells[:, 0] == cells[:, 1]) == cells[:, 2].astype(bool)).astype(np.float64)
    first, second = inputs.get("Color1", "RGBA"), inputs.get("Color2", "RGBA")
    return {"Color": np.where(fac[:, None] == 1.0, first, second), "Fac": fac}


def _gradient(node, inputs, samples):
    p = inputs.get("Vector", "VECTOR")
    x, y = p[:, 0], p[:, 1]
    kind = node.props.get("gradient_type", "LINEAR")
    if kind == "LINEAR":
        value = x
    elif kind == "QUADRATIC":
        value = np.maximum(x, 0.0) ** 2
    elif kind == "EASING":
        r = np.clip(x, 0.0, 1.0)
        value = 3.0 * r * r - 2.0 * r * r * r
    elif kind == "DIAGONAL":
        value = (x + y) * 0.5
    elif kind == "RADIAL":
        value = np.arctan2(y, x) / (2.0 * np.pi) + 0.5
    else:
        r = np.maximum(0.999999 - np.sqrt(_dot(p, p)), 0.0)
        value = r * r if kind == "QUADRATIC_SPHERE" else r
    value = np.clip(value, 0.0, 1.0)
    return {"Fac": value, "Color": np.repeat(value[:, None], 3, axis=1)}


def _ramp_lookup(table, f, interpolate: bool, extrapolate: bool):
    """Cycles' lookup of a ramp table ``(size, k)`` at ``f (n,)``: clamped to 0..1 (or carried on along
    the end entries' slope with ``extrapolate``), then interpolated between entries."""
    size = len(table)
    fc = np.clip(f, 0.0, 1.0) * (size - 1)
    index = np.clip(np.nan_to_num(fc).astype(np.int64), 0, size - 1)
    t = fc - index
    result = table[index]
    if interpolate:
        following = table[np.minimum(index + 1, size - 1)]
        result = np.where((t > 0)[:, None], (1.0 - t)[:, None] * result + t[:, None] * following, result)
    if extrapolate:
        low = table[0] + (table[0] - table[1]) * (-f * (size - 1))[:, None]
        high = table[-1] + (table[-1] - table[-2]) * ((f - 1.0) * (size - 1))[:, None]
        result = np.where((f < 0)[:, None], low, np.where((f > 1)[:, None], high, result))
    return result


def _rgb_curves(node, inputs, samples):
    """RGB Curves through the table Blender fills for Cycles (``props['table']`` (257, 3) over
    ``props['range']``), each channel looked up in its own column, mixed by Fac."""
    colour = inputs.get("Color", "RGBA")
    factor = inputs.get("Fac", "VALUE")[:, None]
    low, high = node.props["range"]
    relative = (colour - low) / (high - low)
    table = node.props["table"]
    extrapolate = bool(node.props.get("extrapolate"))
    curved = np.column_stack([_ramp_lookup(table, relative[:, k], True, extrapolate)[:, k] for k in range(3)])
    return {"Color": (1.0 - factor) * colour + factor * curved}


def _color_ramp(node, inputs, samples):
    """A Color Ramp through its table (``props['table']`` (257, 4) RGBA at ``i / 256``, filled by Blender's
    own evaluation), interpolated between entries unless Constant, as Cycles reads it."""
    table = node.props["table"]
    f = np.clip(inputs.get("Fac", "VALUE"), 0.0, 1.0) * (len(table) - 1)
    index = np.clip(f.astype(np.int64), 0, len(table) - 1)
    t = f - index
    result = table[index]
    if node.props.get("interpolate", True):
        following = table[np.minimum(index + 1, len(table) - 1)]
        result = np.where((t > 0)[:, None], (1.0 - t)[:, None] * result + t[:, None] * following, result)
    return {"Color": result[:, :3], "Alpha": result[:, 3]}


def _dimensions(node, inputs, scaled: bool = True):
    """The point a 1D to 4D texture node reads: (n, d) float32 of its Vector (and W), times its Scale
    when it has one and ``scaled``."""
    d = int(node.props.get("dimensions", "3D")[0])
    vector = inputs.get("Vector", "VECTOR").astype(np.float32)
    w = inputs.get("W", "VALUE").astype(np.float32)
    columns = {1: [w], 2: [vector[:, 0], vector[:, 1]], 3: [vector[:, 0], vector[:, 1], vector[:, 2]],
               4: [vector[:, 0], vector[:, 1], vector[:, 2], w]}[d]
    point = np.column_stack(columns).astype(np.float32)
    if scaled and "Scale" in node.inputs:
        point = point * inputs.get("Scale", "VALUE").astype(np.float32)[:, None]
    return point


def _noise(node, inputs, samples):
    point = _dimensions(node, inputs)
    parameters = [inputs.get(name, "VALUE").astype(np.float32) for name in (
        "Detail", "Roughness", "Lacunarity", "Offset", "Gain", "Distortion")]
    colour_read = inputs.read("Color")
    # What the node's points are made of: another Noise node reading the same shares their octaves.
    key = (node.props.get("dimensions", "3D"),) + tuple(
        repr(node.inputs.get(name, (None, None))[1]) for name in ("Vector", "W", "Scale", "Distortion"))
    value, colour = cyclesnoise.noise_texture(point, node.props.get("noise_type", "FBM"), *parameters,
                                              normalize=bool(node.props.get("normalize", True)), color=colour_read,
                                              shared=(inputs.evaluator.octaves, key))
    if not colour_read:  # its two more fractals are left out
        return {"Fac": value.astype(np.float64)}
    return {"Fac": value.astype(np.float64), "Color": colour.astype(np.float64)}


def _white_noise(node, inputs, samples):
    value, colour = cyclesnoise.white_noise(_dimensions(node, inputs))
    return {"Value": value.astype(np.float64), "Color": colour.astype(np.float64)}


def _voronoi(node, inputs, samples):
    vector = _dimensions(node, inputs, scaled=False)  # the Voronoi scales it itself (its Position is unscaled)
    d = vector.shape[1]
    values = {name: inputs.get(name, "VALUE").astype(np.float32) for name in (
        "Scale", "Detail", "Roughness", "Lacunarity", "Smoothness", "Exponent", "Randomness")}
    distance, colour, position, radius = cyclesnoise.voronoi_texture(
        vector, node.props.get("feature", "F1"), node.props.get("distance", "EUCLIDEAN"), values["Scale"],
        float(values["Detail"][0]) if values["Detail"].size else 0.0,
        float(values["Roughness"][0]) if values["Roughness"].size else 0.5,
        float(values["Lacunarity"][0]) if values["Lacunarity"].size else 2.0,
        values["Smoothness"], values["Exponent"], values["Randomness"], bool(node.props.get("normalize", False)),
        node.props.get("cell_hash", "PCG"), extras=any(inputs.read(name) for name in ("Color", "Position", "W")))
    outputs = {"Distance": np.asarray(distance, dtype=np.float64), "Radius": np.asarray(radius, dtype=np.float64)}
    if colour is not None:  # left out when nobody reads the colour or position
        position = np.asarray(position, dtype=np.float64)
        outputs.update({"Color": np.asarray(colour, dtype=np.float64), "Position": position[:, :3],
                        "W": position[:, 3] if d == 4 else np.zeros(samples.count)})
    return outputs


def _hue_saturation(node, inputs, samples):
    colour = inputs.get("Color", "RGBA")
    factor = inputs.get("Fac", "VALUE")[:, None]
    hsv = rgb_to_hsv(colour)
    hue = hsv[:, 0] + inputs.get("Hue", "VALUE") + 0.5
    # Blender 5.0 wraps the hue into [0, 1); 4.x takes C's fmod, negative below 0 (then the conversion
    # back puts it in its last sector).
    hsv[:, 0] = np.fmod(hue, 1.0) if node.props.get("hue_wrap") == "FMOD" else hue - np.floor(hue)
    hsv[:, 1] = np.clip(hsv[:, 1] * inputs.get("Saturation", "VALUE"), 0.0, 1.0)
    hsv[:, 2] = hsv[:, 2] * inputs.get("Value", "VALUE")
    mixed = factor * hsv_to_rgb(hsv) + (1.0 - factor) * colour
    return {"Color": np.maximum(mixed, 0.0)}


def _wave(node, inputs, samples):
    p = (inputs.get("Vector", "VECTOR").astype(np.float32) * inputs.get("Scale", "VALUE").astype(np.float32)[:, None])
    p = (p + np.float32(0.000001)) * np.float32(0.999999)
    if node.props.get("wave_type", "BANDS") == "BANDS":
        direction = node.props.get("bands_direction", "X")
        n = (p.sum(axis=1) * np.float32(10.0) if direction == "DIAGONAL" else
             p[:, "XYZ".index(direction)] * np.float32(20.0))
    else:
        direction = node.props.get("rings_direction", "X")
        ring = p.copy()
        if direction != "SPHERICAL":
            ring[:, "XYZ".index(direction)] = 0.0
        n = np.sqrt((ring * ring).sum(axis=1)) * np.float32(20.0)
    n = n + inputs.get("Phase Offset", "VALUE").astype(np.float32)
    distortion = inputs.get("Distortion", "VALUE").astype(np.float32)
    if np.any(distortion != 0):
        scale = inputs.get("Detail Scale", "VALUE").astype(np.float32)
        detail = inputs.get("Detail", "VALUE").astype(np.float32)
        roughness = inputs.get("Detail Roughness", "VALUE").astype(np.float32)
        fbm = cyclesnoise.fbm(p * scale[:, None], detail, roughness, np.full_like(detail, 2.0), True)
        n = np.where(distortion != 0, n + distortion * (fbm * np.float32(2.0) - np.float32(1.0)), n)
    profile = node.props.get("wave_profile", "SIN")
    if profile == "SIN":
        value = 0.5 + 0.5 * np.sin(n - np.float32(np.pi / 2))
    elif profile == "SAW":
        n = n / np.float32(2 * np.pi)
        value = n - np.floor(n)
    else:
        n = n / np.float32(2 * np.pi)
        value = np.abs(n - np.floor(n + 0.5)) * 2.0
    value = value.astype(np.float64)
    return {"Fac": value, "Color": np.repeat(value[:, None], 3, axis=1)}


def _magic(node, inputs, samples):
    p = inputs.get("Vector", "VECTOR").astype(np.float32)
    scale = inputs.get("Scale", "VALUE").astype(np.float32)
    distortion = inputs.get("Distortion", "VALUE").astype(np.float32)
    depth = int(node.props.get("turbulence_depth", 2))
    px, py, pz = (np.fmod(p[:, k], np.float32(2 * np.pi)) for k in range(3))
    x = np.sin((px + py + pz) * 5.0 * scale)
    y = np.cos((-px + py - pz) * 5.0 * scale)
    z = -np.cos((-px - py + pz) * 5.0 * scale)
    steps = (("y", lambda x, y, z: -np.cos(x - y + z)), ("x", lambda x, y, z: np.cos(x - y - z)),
             ("z", lambda x, y, z: np.sin(-x - y - z)), ("x", lambda x, y, z: -np.cos(-x + y - z)),
             ("y", lambda x, y, z: -np.sin(-x + y + z)), ("y", lambda x, y, z: -np.cos(-x + y + z)),
             ("x", lambda x, y, z: np.cos(x + y + z)), ("z", lambda x, y, z: np.sin(x + y - z)),
             ("x", lambda x, y, z: -np.cos(-x - y + z)), ("y", lambda x, y, z: -np.sin(x - y + z)))
    if depth > 0:
        x, y, z = x * distortion, y * distortion, z * distortion
        for axis, step in steps[:min(depth, 10)]:
            value = step(x, y, z) * distortion
            x, y, z = (value if axis == "x" else x), (value if axis == "y" else y), (value if axis == "z" else z)
    twice = np.where(distortion != 0, distortion * 2.0, 1.0)
    colour = np.column_stack([0.5 - x / twice, 0.5 - y / twice, 0.5 - z / twice]).astype(np.float64)
    return {"Color": colour, "Fac": colour.mean(axis=1)}


def _brick_noise(n):
    with np.errstate(over="ignore"):
        n = (n.astype(np.uint32) + np.uint32(1013)) & np.uint32(0x7FFFFFFF)
        n = (n >> np.uint32(13)) ^ n
        nn = (n * (n * n * np.uint32(60493) + np.uint32(19990303)) + np.uint32(1376312589)) & np.uint32(0x7FFFFFFF)
    return np.float32(0.5) * (nn.astype(np.float32) / np.float32(1073741824.0))


def _brick(node, inputs, samples):
    p = inputs.get("Vector", "VECTOR").astype(np.float32) * inputs.get("Scale", "VALUE").astype(np.float32)[:, None]
    size, smooth, bias, width, height = (inputs.get(name, "VALUE").astype(np.float32) for name in (
        "Mortar Size", "Mortar Smooth", "Bias", "Brick Width", "Row Height"))
    offset_amount = np.float32(node.props.get("offset", 0.5))
    offset_frequency = int(node.props.get("offset_frequency", 2))
    squash_amount = np.float32(node.props.get("squash", 1.0))
    squash_frequency = int(node.props.get("squash_frequency", 2))
    row = np.floor(p[:, 1] / height).astype(np.int64)
    offset = np.zeros_like(width)
    if offset_frequency and squash_frequency:
        width = np.where(row % squash_frequency != 0, width, width * squash_amount)
        offset = np.where(row % offset_frequency != 0, np.float32(0.0), width * offset_amount)
    brick = np.floor((p[:, 0] + offset) / width).astype(np.int64)
    x = (p[:, 0] + offset) - width * brick
    y = p[:, 1] - height * row
    key = ((row << 16) + (brick & 0xFFFF)) & 0xFFFFFFFF
    tint = np.clip(_brick_noise(key) + bias, 0.0, 1.0)
    nearest = np.minimum(np.minimum(x, y), np.minimum(width - x, height - y))
    with np.errstate(all="ignore"):
        t = np.clip((1.0 - nearest / size) / smooth, 0.0, 1.0)
    mortar = np.where(nearest >= size, 0.0, np.where(smooth == 0, 1.0, t * t * (3.0 - 2.0 * t)))
    first, second, mortar_colour = (inputs.get(name, "RGBA") for name in ("Color1", "Color2", "Mortar"))
    tinted = np.where((mortar != 1.0)[:, None], (1.0 - tint)[:, None] * first + tint[:, None] * second, first)
    colour = tinted * (1.0 - mortar)[:, None] + mortar_colour * mortar[:, None]
    return {"Color": colour, "Fac": mortar.astype(np.float64)}


# An Image Texture node's extension as the sampler's wrap mode, and its interpolation as its filter.
IMAGE_WRAPS = {"REPEAT": "REPEAT", "EXTEND": "CLAMP", "CLIP": "BLACK", "MIRROR": "MIRROR"}
# Cycles interpolates Smart as Cubic (a cubic B-spline).
IMAGE_FILTERS = {"Linear": "BILINEAR", "Closest": "NEAREST", "Cubic": "BICUBIC", "Smart": "BICUBIC"}


def _image_projection(vector, projection: str) -> np.ndarray:
    """An Image Texture's UVs from its Vector: Flat takes x and y; Sphere and Tube first remap the vector's
    0..1 box to -1..1, then take the longitude ``u = 1/2 - atan2(x, y) / 2π`` (Sphere) or
    ``(1 - atan2(x/r, y/r)/π) / 2`` with ``r = |(x, y)|`` (Tube) and the latitude ``v = 1 - acos(z/|p|)/π``
    (Sphere) or ``(z + 1)/2`` (Tube); 0 where the vector is on the axis. Single precision, as Cycles."""
    if projection == "FLAT":
        return vector[:, :2]
    co = (vector.astype(np.float32) - np.float32(0.5)) * np.float32(2.0)
    x, y, z = co[:, 0], co[:, 1], co[:, 2]
    with np.errstate(all="ignore"):
        if projection == "SPHERE":
            length = x * x + y * y + z * z
            u = np.where((x == 0) & (y == 0), np.float32(0.0),
                         np.float32(0.5) - np.arctan2(x, y) * np.float32(1.0 / (2.0 * np.pi)))
            v = np.float32(1.0) - np.arccos(np.clip(z / np.sqrt(length), -1.0, 1.0)) * np.float32(1.0 / np.pi)
            on = length > 0
        else:
            radius = np.sqrt(x * x + y * y)
            u = (np.float32(1.0) - np.arctan2(x / radius, y / radius) * np.float32(1.0 / np.pi)) * np.float32(0.5)
            v = (z + np.float32(1.0)) * np.float32(0.5)
            on = radius > 0
    return np.column_stack([np.where(on, u, 0.0), np.where(on, v, 0.0)]).astype(np.float64)


def _image_lookup(node, uv, alpha_read: bool):
    """One lookup of an Image Texture's image at ``uv``: ``returns (colour (n, 3), alpha (n,))``, the colour
    divided by the alpha again where the node's Alpha output is read, then an 8-bit sRGB image decoded."""
    values = sampling.sample(node.props["pixels"], uv, IMAGE_WRAPS[node.props.get("extension", "REPEAT")],
                             IMAGE_FILTERS[node.props.get("interpolation", "Linear")])
    rgb = values[:, :3]
    if node.props.get("unassociate") and alpha_read:
        # Where the Alpha output is read, Cycles divides the (associated) colour by it, as a straight one.
        alpha = values[:, 3:4]
        rgb = np.where((alpha != 0) & (alpha != 1), rgb / np.where(alpha != 0, alpha, 1.0), rgb)
    if node.props.get("decode_after"):
        rgb = colour.srgb_to_linear(rgb)
    return rgb, values[:, 3]


def _box_weights(normal, blend: float) -> np.ndarray:
    """Box projection: how much each of the X, Y and Z faces' lookups counts, ``(n, 3)``, from the
    object-space ``normal``'s absolute components made to sum to 1 (a point of a triangle whose corners
    are the faces): a face alone near its corner, two blended along an edge, three in the middle, over
    ``blend``; Cycles' zones and formulas."""
    with np.errstate(all="ignore"):
        n = np.abs(normal)
        n = n / n.sum(axis=1, keepdims=True)
    # A zero or broken normal (a collapsed face) reads the X face alone, rather than putting NaN in the map.
    n = np.where(np.isfinite(n).all(axis=1, keepdims=True), n, np.array([1.0, 0.0, 0.0]))
    x, y, z = n.T
    limit = 0.5 * (1.0 + blend)
    weight = np.zeros_like(n)
    single = [(x > limit * (x + y)) & (x > limit * (x + z))]
    single.append(~single[0] & (y > limit * (x + y)) & (y > limit * (y + z)))
    single.append(~single[0] & ~single[1] & (z > limit * (x + z)) & (z > limit * (y + z)))
    rest = ~(single[0] | single[1] | single[2])
    for axis, chosen in enumerate(single):
        weight[chosen, axis] = 1.0
    if blend <= 0.0:
        weight[rest, 0] = 1.0  # no valid choice: one side
        return weight
    with np.errstate(all="ignore"):
        xy = rest & (z < (1.0 - limit) * (y + x))
        yz = rest & ~xy & (x < (1.0 - limit) * (y + z))
        xz = rest & ~xy & ~yz & (y < (1.0 - limit) * (x + z))
        three = rest & ~xy & ~yz & ~xz
        share = lambda a, b: np.clip((a / (a + b) - 0.5 * (1.0 - blend)) / blend, 0.0, 1.0)  # noqa: E731
        for mask, (first, second) in ((xy, (0, 1)), (yz, (1, 2)), (xz, (0, 2))):
            w = share(n[mask, first], n[mask, second])
            weight[mask, first], weight[mask, second] = w, 1.0 - w
        weight[three] = ((2.0 - limit) * n[three] + (limit - 1.0)) / (2.0 * limit - 1.0)
    return weight


def _image(node, inputs, samples):
    """An Image Texture node: the image (``props['pixels']`` (H, W, 4), row 0 at the bottom, a colour
    image's alpha already associated) sampled with the project's sampler at the UVs; an 8-bit sRGB image
    is interpolated as stored and decoded after, as Cycles does (a float image is linear already); the
    colour divided by the alpha again where the Alpha output is read. Box projection blends up to three
    lookups by the object-space normal (:func:`_box_weights`)."""
    vector = inputs.get("Vector", "VECTOR")
    alpha_read = inputs.read("Alpha")
    projection = node.props.get("projection", "FLAT")
    if projection != "BOX":
        rgb, alpha = _image_lookup(node, _image_projection(vector, projection), alpha_read)
    else:
        normal = samples.normal
        weights = _box_weights(normal, float(node.props.get("projection_blend", 0.0)))
        x, y, z = vector.T
        # Each face's UVs, mirrored so that no face's image is flipped (Cycles' choice).
        faces = (np.column_stack([np.where(normal[:, 0] < 0, 1.0 - y, y), z]),
                 np.column_stack([np.where(normal[:, 1] > 0, 1.0 - x, x), z]),
                 np.column_stack([np.where(normal[:, 2] > 0, 1.0 - y, y), x]))
        rgb, alpha = np.zeros((len(vector), 3)), np.zeros(len(vector))
        for axis, uv in enumerate(faces):
            used = weights[:, axis] > 0
            if used.any():
                face_rgb, face_alpha = _image_lookup(node, uv[used], alpha_read)
                rgb[used] += weights[used, axis, None] * face_rgb
                alpha[used] += weights[used, axis] * face_alpha
    return {"Color": np.asarray(rgb, dtype=np.float64), "Alpha": np.asarray(alpha, dtype=np.float64)}


KERNELS = {
    "ShaderNodeMath": _math, "ShaderNodeVectorMath": _vector_math, "ShaderNodeMix": _mix,
    "ShaderNodeMapRange": _map_range, "ShaderNodeClamp": _clamp, "ShaderNodeInvert": _invert,
    "ShaderNodeSeparateXYZ": _separate_xyz, "ShaderNodeCombineXYZ": _combine_xyz,
    "ShaderNodeSeparateColor": _separate_color, "ShaderNodeCombineColor": _combine_color,
    "ShaderNodeRGB": _rgb, "ShaderNodeValue": _value, "ShaderNodeTexCoord": _texture_coordinate,
    "ShaderNodeUVMap": _uv_map, "ShaderNodeNewGeometry": _geometry, "ShaderNodeMapping": _mapping,
    "ShaderNodeTexChecker": _checker, "ShaderNodeTexGradient": _gradient, "ShaderNodeValToRGB": _color_ramp,
    "ShaderNodeTexNoise": _noise, "ShaderNodeTexWhiteNoise": _white_noise, "ShaderNodeTexVoronoi": _voronoi,
    "ShaderNodeHueSaturation": _hue_saturation, "ShaderNodeTexWave": _wave, "ShaderNodeTexMagic": _magic,
    "ShaderNodeTexBrick": _brick, "ShaderNodeTexImage": _image, "ShaderNodeRGBCurve": _rgb_curves,
}
# Texture nodes whose unlinked Vector reads the Generated coordinates (Blender's implicit input).
IMPLICIT_GENERATED = ("ShaderNodeTexNoise", "ShaderNodeTexChecker", "ShaderNodeTexGradient",
                      "ShaderNodeTexVoronoi", "ShaderNodeTexWave", "ShaderNodeTexMagic", "ShaderNodeTexBrick")
# Property values a kernel does not compute yet: such a node is unsupported (named, not guessed).
PROPERTY_CHECKS = {
    "ShaderNodeMath": lambda props: props.get("operation") in MATH,
    "ShaderNodeVectorMath": lambda props: props.get("operation") in VECTOR_MATH or props.get("operation")
    in VECTOR_MATH_VALUES,
    "ShaderNodeMix": lambda props: props.get("data_type") in ("FLOAT", "VECTOR", "RGBA"),
    "ShaderNodeMapRange": lambda props: props.get("data_type", "FLOAT") in ("FLOAT", "FLOAT_VECTOR"),
    "ShaderNodeSeparateColor": lambda props: props.get("mode", "RGB") in ("RGB", "HSV"),
    "ShaderNodeCombineColor": lambda props: props.get("mode", "RGB") in ("RGB", "HSV"),
    "ShaderNodeValToRGB": lambda props: props.get("supported", False),
    "ShaderNodeTexNoise": lambda props: props.get("noise_type", "FBM") in cyclesnoise.FRACTALS,
    "ShaderNodeTexImage": lambda props: props.get("supported", False),
    "ShaderNodeRGBCurve": lambda props: props.get("supported", False),
    "ShaderNodeTexVoronoi": lambda props: (props.get("dimensions") in ("2D", "3D") or (
        props.get("dimensions") == "4D" and props.get("cell_hash") == "PCG")) and props.get("feature") in
    cyclesnoise.VORONOI_FEATURES and props.get("distance") in cyclesnoise.VORONOI_METRICS and props.get(
        "octaves_constant", True),
}
