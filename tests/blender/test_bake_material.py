# SPDX-License-Identifier: GPL-3.0-or-later
"""Materials made of Blender's own nodes baked with NumPy (textury.bake_material), against Cycles' EMIT
bake of the same socket at one sample, texel by texel. Textury's samples are put where Cycles' are
((i + 0.501) / W, (j + 0.502) / H) for the per-node comparisons; the operator itself bakes texel centres."""

import math

import bpy
import numpy as np
import pytest

from addon.blender import node_bake
from addon.core.io import images
from addon.core.texture import shadernodes
from tests.blender.helpers import load_sample, select_only
from tests.blender.test_bump_maps import _cycles_normal_bake, _interior, _plane

SIZE = 128
CYCLES_SAMPLES = (0.501, 0.502)  # where a Cycles bake samples each texel (BLENDER_NOTES)


def _stable(values, mask, jump=0.02):
    """``mask`` where ``values (S, S, C)`` are smooth round each texel (second differences along both axes
    under ``jump`` times the value's size): away from a step (a checker's edge, a floor), where two samples
    a thousandth of a texel apart may fall on either side of it."""
    padded = np.pad(values, ((1, 1), (1, 1), (0, 0)), mode="edge")
    centre = padded[1:-1, 1:-1]
    across = np.abs(padded[1:-1, :-2] - 2 * centre + padded[1:-1, 2:])
    down = np.abs(padded[:-2, 1:-1] - 2 * centre + padded[2:, 1:-1])
    size = np.maximum(1.0, np.abs(centre))
    return mask & ((np.maximum(across, down) / size).max(axis=2) < jump)


def _globe():
    obj = load_sample("globe")
    obj.data.shade_smooth()
    return obj


def _material(obj):
    material = bpy.data.materials.new("Nodes")
    if material.node_tree is None:  # 5.x materials have their nodes from the start
        material.use_nodes = True
    obj.data.materials.clear()
    obj.data.materials.append(material)
    tree = material.node_tree
    bsdf = next(n for n in tree.nodes if n.type == "BSDF_PRINCIPLED")
    return material, tree, bsdf


def _socket(sockets, identifier):
    """A node's socket by its identifier (names repeat: the Mix node has three inputs called A)."""
    return next(socket for socket in sockets if socket.identifier == identifier)


def _add(tree, kind, **props):
    node = tree.nodes.new(kind)
    for key, value in props.items():
        prop = node.bl_rna.properties[key]
        if prop.type == "ENUM" and value not in prop.enum_items.keys():
            pytest.skip(f"this Blender's {kind.removeprefix('ShaderNode')} has no {key} {value}")
        setattr(node, key, value)
    return node


def _inputs(tree):
    """Values that vary over both meshes: x, y, z of the object coordinates times 3 (and shifted), and two
    colours from them."""
    coord = _add(tree, "ShaderNodeTexCoord")
    scale = _add(tree, "ShaderNodeVectorMath", operation="MULTIPLY_ADD")
    tree.links.new(coord.outputs["Object"], scale.inputs[0])
    scale.inputs[1].default_value = (3.0, 2.5, 2.0)
    scale.inputs[2].default_value = (0.2, -0.1, 0.4)
    split = _add(tree, "ShaderNodeSeparateXYZ")
    tree.links.new(scale.outputs["Vector"], split.inputs[0])
    first = _add(tree, "ShaderNodeCombineXYZ")
    tree.links.new(split.outputs["X"], first.inputs["Y"])
    first.inputs["X"].default_value = 0.6
    tree.links.new(coord.outputs["Generated"], first.inputs["Z"])  # the vector's mean
    second = coord.outputs["Generated"]
    return {"coord": coord, "vector": scale.outputs["Vector"], "x": split.outputs["X"], "y": split.outputs["Y"],
            "z": split.outputs["Z"], "colour_a": first.outputs["Vector"], "colour_b": second}


def _math(operation, clamp=False):
    def build(tree, feed):
        node = _add(tree, "ShaderNodeMath", operation=operation, use_clamp=clamp)
        for socket, name in zip(node.inputs, ("x", "y", "z"), strict=True):
            tree.links.new(feed[name], socket)
        return node.outputs["Value"]
    return build


def _vector_math(operation, output="Vector"):
    def build(tree, feed):
        node = _add(tree, "ShaderNodeVectorMath", operation=operation)
        tree.links.new(feed["vector"], node.inputs[0])
        tree.links.new(feed["colour_a"], node.inputs[1])
        tree.links.new(feed["colour_b"], node.inputs[2])
        tree.links.new(feed["x"], _socket(node.inputs, "Scale"))
        return _socket(node.outputs, output)
    return build


def _mix(data_type, blend="MIX", uniform=True, clamp_result=False):
    def build(tree, feed):
        node = _add(tree, "ShaderNodeMix", data_type=data_type, blend_type=blend, clamp_result=clamp_result)
        if data_type == "VECTOR" and not uniform:
            node.factor_mode = "NON_UNIFORM"
            tree.links.new(feed["colour_b"], _socket(node.inputs, "Factor_Vector"))
        else:  # beyond 0..1: the factor is clamped
            tree.links.new(feed["x"], _socket(node.inputs, "Factor_Float"))
        suffix = {"FLOAT": "Float", "VECTOR": "Vector", "RGBA": "Color"}[data_type]
        tree.links.new(feed["y" if data_type == "FLOAT" else "colour_a"], _socket(node.inputs, f"A_{suffix}"))
        tree.links.new(feed["z" if data_type == "FLOAT" else "colour_b"], _socket(node.inputs, f"B_{suffix}"))
        return _socket(node.outputs, f"Result_{suffix}")
    return build


def _map_range(kind, clamp=True, reversed_range=False):
    def build(tree, feed):
        node = _add(tree, "ShaderNodeMapRange", interpolation_type=kind, clamp=clamp)
        tree.links.new(feed["x"], _socket(node.inputs, "Value"))
        low, high = (2.0, -1.0) if reversed_range else (-1.0, 2.0)
        for identifier, value in (("From Min", low), ("From Max", high), ("To Min", 0.25), ("To Max", 3.0),
                                  ("Steps", 5.0)):
            _socket(node.inputs, identifier).default_value = value
        return _socket(node.outputs, "Result")
    return build


def _map_range_vector(kind, clamp=True):
    def build(tree, feed):
        node = _add(tree, "ShaderNodeMapRange", data_type="FLOAT_VECTOR", interpolation_type=kind, clamp=clamp)
        tree.links.new(feed["vector"], _socket(node.inputs, "Vector"))
        for identifier, value in (("From_Min_FLOAT3", (-1.0, 2.0, -0.5)), ("From_Max_FLOAT3", (2.0, -1.0, 1.5)),
                                  ("To_Min_FLOAT3", (0.25, 0.0, -1.0)), ("To_Max_FLOAT3", (3.0, 1.0, 2.0)),
                                  ("Steps_FLOAT3", (5.0, 3.0, 4.0))):
            _socket(node.inputs, identifier).default_value = value
        return _socket(node.outputs, "Vector")
    return build


def _single(kind, output, link_to=None, **props):
    def build(tree, feed):
        node = _add(tree, kind, **props)
        for identifier, feed_name in (link_to or {}).items():
            tree.links.new(feed[feed_name], _socket(node.inputs, identifier))
        if kind == "ShaderNodeTexChecker":
            _socket(node.inputs, "Scale").default_value = 1.2  # cells larger than the steps' surroundings
        return _socket(node.outputs, output)
    return build


def _ramp(interpolation, colour_mode="RGB", hue="NEAR"):
    def build(tree, feed):
        node = _add(tree, "ShaderNodeValToRGB")
        ramp = node.color_ramp
        ramp.color_mode = colour_mode
        if colour_mode != "RGB":
            ramp.hue_interpolation = hue
        ramp.interpolation = interpolation
        ramp.elements[0].position, ramp.elements[0].color = 0.1, (0.9, 0.2, 0.1, 1.0)
        ramp.elements[1].position, ramp.elements[1].color = 0.8, (0.1, 0.3, 1.0, 0.5)
        middle = ramp.elements.new(0.45)
        middle.color = (0.2, 0.9, 0.3, 0.8)
        gradient = _add(tree, "ShaderNodeTexGradient")
        tree.links.new(feed["coord"].outputs["Generated"], gradient.inputs["Vector"])
        tree.links.new(gradient.outputs["Fac"], node.inputs["Fac"])
        return node.outputs["Color"]
    return build


def _noise(dimensions, kind="FBM", normalize=True, distortion=0.0, output="Fac", implicit=False, scale=1.7,
           detail=3.5):
    def build(tree, feed):
        node = _add(tree, "ShaderNodeTexNoise", noise_dimensions=dimensions, noise_type=kind, normalize=normalize)
        if not implicit:
            tree.links.new(feed["vector"], _socket(node.inputs, "Vector"))
        tree.links.new(feed["x"], _socket(node.inputs, "W"))
        for identifier, value in (("Scale", scale), ("Detail", detail), ("Roughness", 0.6), ("Lacunarity", 2.1),
                                  ("Offset", 0.8), ("Gain", 1.2), ("Distortion", distortion)):
            _socket(node.inputs, identifier).default_value = value
        return _socket(node.outputs, output)
    return build


def _voronoi(dimensions, feature="F1", metric="EUCLIDEAN", output="Distance", detail=0.0, normalize=False):
    def build(tree, feed):
        node = _add(tree, "ShaderNodeTexVoronoi", voronoi_dimensions=dimensions, feature=feature, distance=metric)
        if hasattr(node, "normalize"):
            node.normalize = normalize
        tree.links.new(feed["vector"], _socket(node.inputs, "Vector"))
        tree.links.new(feed["x"], _socket(node.inputs, "W"))
        for identifier, value in (("Scale", 1.3), ("Detail", detail), ("Roughness", 0.55), ("Lacunarity", 2.2),
                                  ("Smoothness", 0.6), ("Exponent", 1.7), ("Randomness", 0.9)):
            if any(socket.identifier == identifier for socket in node.inputs):
                _socket(node.inputs, identifier).default_value = value
        return _socket(node.outputs, output)
    return build


def _wave(kind="BANDS", direction="X", profile="SIN", distortion=0.0):
    def build(tree, feed):
        node = _add(tree, "ShaderNodeTexWave", wave_type=kind, wave_profile=profile,
                    **({"bands_direction": direction} if kind == "BANDS" else {"rings_direction": direction}))
        tree.links.new(feed["vector"], _socket(node.inputs, "Vector"))
        for identifier, value in (("Scale", 0.6), ("Distortion", distortion), ("Detail", 2.5), ("Detail Scale", 1.4),
                                  ("Detail Roughness", 0.55), ("Phase Offset", 0.3)):
            _socket(node.inputs, identifier).default_value = value
        return _socket(node.outputs, "Fac")
    return build


def _magic(depth):
    def build(tree, feed):
        node = _add(tree, "ShaderNodeTexMagic", turbulence_depth=depth)
        tree.links.new(feed["vector"], _socket(node.inputs, "Vector"))
        _socket(node.inputs, "Scale").default_value = 0.7
        _socket(node.inputs, "Distortion").default_value = 1.3
        return _socket(node.outputs, "Color")
    return build


def _brick(output="Color"):
    def build(tree, feed):
        node = _add(tree, "ShaderNodeTexBrick", offset=0.4, offset_frequency=2, squash=0.8, squash_frequency=3)
        tree.links.new(feed["vector"], _socket(node.inputs, "Vector"))
        tree.links.new(feed["colour_a"], _socket(node.inputs, "Color1"))
        for identifier, value in (("Scale", 1.5), ("Mortar Size", 0.05), ("Mortar Smooth", 0.4), ("Bias", 0.1),
                                  ("Brick Width", 0.6), ("Row Height", 0.3)):
            _socket(node.inputs, identifier).default_value = value
        return _socket(node.outputs, output)
    return build


def _colour_as_float(tree, feed):
    """A colour into a float socket: Blender takes its luminance (the running Blender's weights)."""
    colour = _add(tree, "ShaderNodeCombineColor")
    for name, value in (("Red", "x"), ("Green", "y"), ("Blue", "z")):
        tree.links.new(feed[value], _socket(colour.inputs, name))
    add = _add(tree, "ShaderNodeMath", operation="ADD")
    tree.links.new(colour.outputs["Color"], add.inputs[0])
    add.inputs[1].default_value = 0.0
    return add.outputs["Value"]


def _image_texture(kind="BYTE", interpolation="Linear", extension="REPEAT", output="Color", projection="FLAT",
                   blend=0.0, smooth=False):
    """An Image Texture node on a 24 x 16 image of random texels (8-bit sRGB, or float data), read through
    the UVs scaled and moved past the square, so that its extension shows."""
    def build(tree, feed):
        rng = np.random.default_rng(7)
        image = bpy.data.images.new(f"Random {kind}", 24, 16, alpha=True, float_buffer=kind == "FLOAT")
        image.colorspace_settings.name = "sRGB" if kind == "BYTE" else "Non-Color"  # before the pixels: it
        pixels = rng.random((16, 24, 4), dtype=np.float32)                        # regenerates the image
        if smooth:  # waves a few texels long: what a blend of three lookups can be compared on
            v, u = np.mgrid[0:16, 0:24] / 4.0
            pixels[:, :, :3] = np.stack([0.5 + 0.4 * np.sin(u), 0.5 + 0.4 * np.cos(v), 0.5 + 0.3 * np.sin(u + v)], 2)
        pixels[:, :, 3] = 1.0
        image.pixels.foreach_set(pixels.ravel())
        node = _add(tree, "ShaderNodeTexImage", interpolation=interpolation, extension=extension,
                    projection=projection, projection_blend=blend)
        node.image = image
        if projection != "FLAT":  # round the object's box centre
            tree.links.new(feed["coord"].outputs["Generated"], _socket(node.inputs, "Vector"))
            return _socket(node.outputs, output)
        mapping = _add(tree, "ShaderNodeMapping", vector_type="POINT")
        tree.links.new(feed["coord"].outputs["UV"], mapping.inputs["Vector"])
        _socket(mapping.inputs, "Scale").default_value = (1.7, 1.5, 1.0)
        _socket(mapping.inputs, "Location").default_value = (-0.35, -0.2, 0.0)
        tree.links.new(mapping.outputs["Vector"], _socket(node.inputs, "Vector"))
        return _socket(node.outputs, output)
    return build


def _translucent_image(kind, read_alpha: bool):
    """An Image Texture node on a 24 x 16 image of random texels with random alpha (a row fully transparent,
    one opaque): ``kind`` 'BYTE' (8-bit sRGB), 'BYTE_DATA', 'FLOAT' (linear colour) or 'FLOAT_DATA'. Its
    Color alone, or (``read_alpha``) mixed half and half with its Alpha, which Cycles then reads, so that
    it divides the colour by the alpha."""
    def build(tree, feed):
        rng = np.random.default_rng(11)
        image = bpy.data.images.new(f"Translucent {kind}", 24, 16, alpha=True, float_buffer=kind.startswith("FLOAT"))
        image.colorspace_settings.name = "Non-Color" if kind.endswith("DATA") else "sRGB"  # before the pixels
        pixels = rng.random((16, 24, 4), dtype=np.float32)
        pixels[0, :, 3], pixels[1, :, 3] = 0.0, 1.0
        image.pixels.foreach_set(pixels.ravel())
        node = _add(tree, "ShaderNodeTexImage", interpolation="Linear", extension="REPEAT")
        node.image = image
        tree.links.new(feed["coord"].outputs["UV"], _socket(node.inputs, "Vector"))
        if not read_alpha:
            return node.outputs["Color"]
        mix = _add(tree, "ShaderNodeMix", data_type="RGBA", blend_type="MIX")
        _socket(mix.inputs, "Factor_Float").default_value = 0.5
        tree.links.new(node.outputs["Color"], mix.inputs[6])
        tree.links.new(node.outputs["Alpha"], mix.inputs[7])
        return mix.outputs[2]
    return build


def _rgb_curves(extend="EXTRAPOLATED"):
    def build(tree, feed):
        node = _add(tree, "ShaderNodeRGBCurve")
        mapping = node.mapping
        mapping.extend = extend
        mapping.curves[0].points.new(0.3, 0.6)
        mapping.curves[1].points.new(0.5, 0.2)
        mapping.curves[3].points.new(0.7, 0.85)
        mapping.update()
        tree.links.new(feed["colour_b"], _socket(node.inputs, "Color"))
        _socket(node.inputs, "Fac").default_value = 0.9
        return _socket(node.outputs, "Color")
    return build


def _white_noise(dimensions, output="Value"):
    """White noise of coordinates snapped to a grid of quarters (a hash of exact float bits: it matches
    Cycles where its input does, bit for bit)."""
    def build(tree, feed):
        snap = _add(tree, "ShaderNodeVectorMath", operation="SNAP")
        tree.links.new(feed["vector"], snap.inputs[0])
        snap.inputs[1].default_value = (0.25, 0.25, 0.25)
        w = _add(tree, "ShaderNodeMath", operation="FLOOR")
        tree.links.new(feed["x"], w.inputs[0])
        node = _add(tree, "ShaderNodeTexWhiteNoise", noise_dimensions=dimensions)
        tree.links.new(snap.outputs["Vector"], _socket(node.inputs, "Vector"))
        tree.links.new(w.outputs["Value"], _socket(node.inputs, "W"))
        return _socket(node.outputs, output)
    return build


def _texture_coordinate(output):
    return lambda tree, feed: feed["coord"].outputs[output]


CASES = {
    **{f"math {op.lower()}": _math(op) for op in shadernodes.MATH},
    "math add clamped": _math("ADD", clamp=True),
    **{f"vector math {op.lower()}": _vector_math(op) for op in shadernodes.VECTOR_MATH},
    **{f"vector math {op.lower()}": _vector_math(op, "Value") for op in shadernodes.VECTOR_MATH_VALUES},
    "mix float": _mix("FLOAT"), "mix vector": _mix("VECTOR"), "mix vector non-uniform": _mix("VECTOR", uniform=False),
    **{f"mix colour {blend.lower()}": _mix("RGBA", blend) for blend in (
        "MIX", "DARKEN", "MULTIPLY", "BURN", "LIGHTEN", "SCREEN", "DODGE", "ADD", "OVERLAY", "SOFT_LIGHT",
        "LINEAR_LIGHT", "DIFFERENCE", "EXCLUSION", "SUBTRACT", "DIVIDE", "HUE", "SATURATION", "COLOR", "VALUE")},
    "mix colour add clamped": _mix("RGBA", "ADD", clamp_result=True),
    **{f"map range {kind.lower()}": _map_range(kind) for kind in ("LINEAR", "STEPPED", "SMOOTHSTEP", "SMOOTHERSTEP")},
    "map range linear unclamped reversed": _map_range("LINEAR", clamp=False, reversed_range=True),
    "map range smoothstep reversed": _map_range("SMOOTHSTEP", reversed_range=True),
    **{f"map range vector {kind.lower()}": _map_range_vector(kind) for kind in ("LINEAR", "STEPPED", "SMOOTHSTEP",
                                                                              "SMOOTHERSTEP")},
    "clamp min max": _single("ShaderNodeClamp", "Result", {"Value": "x", "Min": "y", "Max": "z"}, clamp_type="MINMAX"),
    "clamp range": _single("ShaderNodeClamp", "Result", {"Value": "x", "Min": "y", "Max": "z"}, clamp_type="RANGE"),
    "invert": _single("ShaderNodeInvert", "Color", {"Fac": "x", "Color": "colour_a"}),
    "separate colour hsv": _single("ShaderNodeSeparateColor", "Red", {"Color": "colour_b"}, mode="HSV"),
    "combine colour hsv": _single("ShaderNodeCombineColor", "Color", {"Green": "x"}, mode="HSV"),
    # a hue below 0 and above 1: Cycles' conversion puts it in its last sector
    "combine colour hsv any hue": _single("ShaderNodeCombineColor", "Color", {"Red": "x", "Green": "z"},
                                          mode="HSV"),
    **{f"gradient {kind.lower()}": _single("ShaderNodeTexGradient", "Color", {"Vector": "vector"}, gradient_type=kind)
       for kind in ("LINEAR", "QUADRATIC", "EASING", "DIAGONAL", "RADIAL", "QUADRATIC_SPHERE", "SPHERICAL")},
    "checker": _single("ShaderNodeTexChecker", "Color", {"Vector": "vector", "Color1": "colour_a"}),
    **{f"colour ramp {kind.lower()}": _ramp(kind) for kind in ("LINEAR", "EASE", "CONSTANT", "B_SPLINE",
                                                                "CARDINAL")},
    **{f"colour ramp {mode.lower()} {hue.lower()}": _ramp("LINEAR", mode, hue) for mode in ("HSV", "HSL")
       for hue in ("NEAR", "FAR", "CW", "CCW")},
    **{f"texture coordinate {out.lower()}": _texture_coordinate(out) for out in ("Generated", "Normal", "UV",
                                                                                "Object")},
    "geometry position": _single("ShaderNodeNewGeometry", "Position"),
    "geometry normal": _single("ShaderNodeNewGeometry", "Normal"),
    **{f"mapping {kind.lower()}": _single("ShaderNodeMapping", "Vector", {"Vector": "vector"}, vector_type=kind)
       for kind in ("POINT", "TEXTURE", "VECTOR", "NORMAL")},
    **{f"noise {d.lower()} {kind.lower()}": _noise(d, kind) for d in ("1D", "2D", "3D", "4D")
       for kind in ("FBM", "MULTIFRACTAL", "HYBRID_MULTIFRACTAL", "RIDGED_MULTIFRACTAL", "HETERO_TERRAIN")},
    **{f"noise {d.lower()} colour distorted": _noise(d, distortion=0.7, output="Color") for d in ("1D", "2D", "3D",
                                                                                                "4D")},
    "noise 3d fbm not normalized": _noise("3D", normalize=False),
    "noise 3d generated by default": _noise("3D", implicit=True, output="Color"),
    **{f"white noise {d.lower()} {out.lower()}": _white_noise(d, out) for d in ("1D", "2D", "3D", "4D")
       for out in ("Value", "Color")},
    **{f"voronoi {d.lower()} {feature.lower()} {out.lower()}": _voronoi(d, feature, output=out)
       for d in ("2D", "3D") for feature, outs in (("F1", ("Distance", "Color", "Position")),
                                                  ("F2", ("Distance", "Color", "Position")),
                                                  ("SMOOTH_F1", ("Distance", "Color", "Position")),
                                                  ("DISTANCE_TO_EDGE", ("Distance",)),
                                                  ("N_SPHERE_RADIUS", ("Radius",))) for out in outs},
    **{f"voronoi 3d f1 {metric.lower()}": _voronoi("3D", "F1", metric) for metric in ("MANHATTAN", "CHEBYCHEV",
                                                                                      "MINKOWSKI")},
    "voronoi 3d f1 fractal normalized": _voronoi("3D", "F1", detail=2.5, normalize=True),
    **{f"voronoi 4d {feature.lower()} {out.lower()}": _voronoi("4D", feature, output=out) for feature, out in (
        ("F1", "Distance"), ("F1", "Color"), ("F1", "W"), ("F2", "Position"), ("SMOOTH_F1", "Distance"),
        ("DISTANCE_TO_EDGE", "Distance"), ("N_SPHERE_RADIUS", "Radius"))},
    "voronoi 2d f2 fractal": _voronoi("2D", "F2", detail=1.5),
    "voronoi 3d distance to edge fractal": _voronoi("3D", "DISTANCE_TO_EDGE", detail=1.5, normalize=True),
    "colour into a float": _colour_as_float,
    "rgb curves extrapolated": _rgb_curves("EXTRAPOLATED"), "rgb curves horizontal": _rgb_curves("HORIZONTAL"),
    **{f"image {kind.lower()} {interpolation.lower()} {extension.lower()}": _image_texture(kind, interpolation,
                                                                                           extension)
       for kind in ("BYTE", "FLOAT") for interpolation in ("Linear", "Closest", "Cubic")
       for extension in ("REPEAT", "EXTEND", "CLIP", "MIRROR")},
    "image byte smart repeat": _image_texture("BYTE", "Smart", "REPEAT"),
    **{f"image translucent {kind.lower()}{' with its alpha' if read else ''}": _translucent_image(kind, read)
       for kind in ("BYTE", "BYTE_DATA", "FLOAT", "FLOAT_DATA") for read in (False, True)},
    **{f"image {projection.lower()} projection": _image_texture("FLOAT", projection=projection)
       for projection in ("SPHERE", "TUBE", "BOX")},
    **{f"image box projection blend {blend}": _image_texture("FLOAT", projection="BOX", blend=blend, smooth=True)
       for blend in (0.2, 0.7)},
    "image alpha": _image_texture(output="Alpha"),
    "hue saturation value": _single("ShaderNodeHueSaturation", "Color", {"Color": "colour_b", "Hue": "x",
                                                                         "Saturation": "y", "Value": "z"}),
    **{f"wave bands {d.lower()} {profile.lower()}": _wave("BANDS", d, profile) for d in ("X", "Y", "Z", "DIAGONAL")
       for profile in ("SIN", "SAW", "TRI")},
    **{f"wave rings {d.lower()}": _wave("RINGS", d) for d in ("X", "Y", "Z", "SPHERICAL")},
    "wave bands distorted": _wave("BANDS", "X", "SIN", distortion=2.0),
    **{f"magic depth {depth}": _magic(depth) for depth in (0, 1, 2, 5, 10)},
    "brick colour": _brick("Color"), "brick fac": _brick("Fac"),
}


# Step functions whose steps can be as small as an input (a/b's floor, where b is small) or as steep as
# a pole (the tangent): float32 (Cycles) and float64 (Textury) put some steps a hair apart, so a texel
# beside one may differ by its height. For these, 99 % of the smooth texels must agree.
STEPPY = {"math snap", "math floored_modulo", "math modulo", "math wrap", "math compare", "math tangent",
          "vector math snap", "vector math modulo", "vector math wrap", "vector math tangent"}


def _cycles_emit(obj, tree, socket):
    """Cycles' EMIT bake of ``socket`` (an Emission shader fed by it as the material's output), 1 sample,
    no margin: ``returns (values (S, S, 3), reached (S, S))``."""
    scene = bpy.context.scene
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = 1
    before = [n for n in tree.nodes if n.type == "OUTPUT_MATERIAL" and n.is_active_output]
    emission = tree.nodes.new("ShaderNodeEmission")
    output = tree.nodes.new("ShaderNodeOutputMaterial")
    tree.links.new(socket, emission.inputs["Color"])
    emission.inputs["Strength"].default_value = 1.0
    tree.links.new(emission.outputs[0], output.inputs["Surface"])
    output.is_active_output = True
    target = bpy.data.images.new("Cycles Emit", SIZE, SIZE, float_buffer=True, alpha=True)
    target.pixels.foreach_set(np.zeros(SIZE * SIZE * 4, dtype=np.float32))
    node = tree.nodes.new("ShaderNodeTexImage")
    node.image = target
    tree.nodes.active = node
    select_only(obj)
    assert bpy.ops.object.bake(type="EMIT", margin=0, use_clear=False) == {"FINISHED"}
    pixels = np.empty(SIZE * SIZE * 4, dtype=np.float32)
    target.pixels.foreach_get(pixels)
    for made in (emission, output, node):
        tree.nodes.remove(made)
    for old in before:
        old.is_active_output = True
    bpy.data.images.remove(target)
    pixels = pixels.reshape(SIZE, SIZE, 4)
    return pixels[:, :, :3], pixels[:, :, 3] > 0


# Cases with steps (a floor, a cell's edge, a seam): compared away from them (see _stable); the others are
# continuous and compared on every texel both bakers reach.
STEPS = ("floor", "ceil", "round", "trunc", "math fract", "vector math fraction", "modulo", "snap", "wrap",
         "compare", "less_than", "greater_than", "sign", "tangent", "checker", "constant", "stepped", "white noise",
         "radial", "divide", "hue", "saturation", "colour color", "colour value", "separate colour hsv",
         "faceforward", "power", "logarithm", "inverse_sqrt", "dodge", "burn", "refract", "vector math normalize",
         "reflect", "project", "pingpong", "voronoi", "saw", "tri", "brick", "image")


def _has_steps(case: str) -> bool:
    return any(word in case for word in STEPS)


def _compare(obj, tree, bsdf, socket, tmp_path, quantile=1.0, steps=True, varied=False):
    """Textury's bake of ``socket`` (through the Principled input of its type) at Cycles' sample positions
    against Cycles': ``returns (largest difference over the difference allowed, share of texels compared)``."""
    kind = node_bake.SOCKET_TYPES[socket.type]
    name = "Roughness" if kind == "VALUE" else "Base Color"
    tree.links.new(socket, bsdf.inputs[name])
    plan = node_bake.read_material(obj.active_material)
    assert not plan.unsupported, plan.problems()
    written = node_bake.bake_material(obj, plan, "", (SIZE, SIZE), 1, 0, tmp_path, "EXR_FLOAT",
                                      sample_offset=CYCLES_SAMPLES)
    ours = images.read_image(written[name], kind="data")
    ours = np.repeat(ours[:, :, :1], 3, axis=2) if kind == "VALUE" else ours[:, :, :3]
    reference, reached = _cycles_emit(obj, tree, socket)
    if varied:  # a case whose every texel is alike would compare nothing worth comparing
        assert reference[reached].std() > 0.05
    compared = _interior(reached & written.coverage)
    if steps:
        compared = _stable(reference, compared)
    # Allowed: 1e-4 of the value's size, and a thousandth of a texel's worth of its change (where each
    # baker puts a sample on a curved mesh agrees to about that: both interpolate in floating point).
    padded = np.pad(reference, ((1, 1), (1, 1), (0, 0)), mode="edge")
    change = np.max([np.abs(padded[1 + dy:padded.shape[0] - 1 + dy, 1 + dx:padded.shape[1] - 1 + dx] - reference)
                     for dy, dx in ((-1, 0), (1, 0), (0, -1), (0, 1))], axis=0)
    allowed = 1e-4 * np.maximum(1.0, np.abs(reference)) + 1e-3 * change
    error = (np.abs(ours - reference) / allowed).max(axis=2)
    return float(np.quantile(error[compared], quantile)), float(compared.sum() / max(reached.sum(), 1))


@pytest.mark.parametrize("case", list(CASES))
@pytest.mark.parametrize("mesh", ["plane", "globe"])
def test_each_node_bakes_as_cycles_bakes_it(scene, tmp_path, case, mesh):
    obj = _plane() if mesh == "plane" else _globe()
    _, tree, bsdf = _material(obj)
    socket = CASES[case](tree, _inputs(tree))
    if case.startswith("voronoi 4d") and bpy.app.version < (5, 0, 0):
        # 4.x hashes 4D cells by their float bits in a way not matched yet: named as unsupported there.
        tree.links.new(socket, bsdf.inputs["Base Color"])
        assert "(TexVoronoi)" in node_bake.read_material(obj.active_material).problems()
        return
    error, share = _compare(obj, tree, bsdf, socket, tmp_path, 0.99 if case in STEPPY else 1.0, _has_steps(case),
                            varied=case.startswith("image") and "alpha" not in case)
    assert share > (0.03 if _has_steps(case) else 0.3), f"only {share:.0%} of the texels could be compared"
    assert error <= 1.0, f"{case} on the {mesh}: {error:.2f} times the difference allowed"


def test_the_operator_bakes_every_input_and_wires_a_copy(scene, tmp_path):
    """textury.bake_material on a plane whose Base Color, Roughness and Metallic come from nodes (through a
    node group and a reroute): one map per input at texel centres, named after the object and material,
    colour sRGB and data Non-Color; a copy of the material shows them; the original is kept."""
    obj = _plane()
    material, tree, bsdf = _material(obj)
    feed = _inputs(tree)
    group_tree = bpy.data.node_groups.new("Shaping", "ShaderNodeTree")
    group_tree.interface.new_socket("In", in_out="INPUT", socket_type="NodeSocketFloat")
    group_tree.interface.new_socket("Out", in_out="OUTPUT", socket_type="NodeSocketFloat")
    inside_in, inside_out = group_tree.nodes.new("NodeGroupInput"), group_tree.nodes.new("NodeGroupOutput")
    sine = group_tree.nodes.new("ShaderNodeMath")
    sine.operation = "SINE"
    group_tree.links.new(inside_in.outputs[0], sine.inputs[0])
    group_tree.links.new(sine.outputs[0], inside_out.inputs[0])
    group = tree.nodes.new("ShaderNodeGroup")
    group.node_tree = group_tree
    reroute = tree.nodes.new("NodeReroute")
    tree.links.new(feed["x"], reroute.inputs[0])
    tree.links.new(reroute.outputs[0], group.inputs[0])
    tree.links.new(group.outputs[0], bsdf.inputs["Roughness"])
    gradient = _add(tree, "ShaderNodeTexGradient", gradient_type="RADIAL")
    tree.links.new(feed["vector"], gradient.inputs["Vector"])
    tree.links.new(gradient.outputs["Color"], bsdf.inputs["Base Color"])
    tree.links.new(feed["y"], bsdf.inputs["Metallic"])
    reference, reached = _cycles_emit(obj, tree, group.outputs[0])
    select_only(obj)
    assert bpy.ops.textury.bake_material(resolution=(SIZE, SIZE), margin=4, output_folder=str(tmp_path),
                                         image_format="EXR_FLOAT") == {"FINISHED"}
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["Plane_Nodes_base_color.exr", "Plane_Nodes_metallic.exr", "Plane_Nodes_roughness.exr"]
    roughness = images.read_image(tmp_path / "Plane_Nodes_roughness.exr", kind="data")[:, :, 0]
    inner = _interior(reached)
    # Texel centres against Cycles' samples a thousandth of a texel away: the sine's slope times that.
    assert np.abs(roughness - reference[:, :, 0])[inner].max() < 1e-3
    assert obj.active_material.name == "Nodes Baked" and bpy.data.materials.get("Nodes") is material
    copy_bsdf = node_bake.principled_of(obj.active_material)
    shown = {link.to_socket.name: link.from_node.image for link in obj.active_material.node_tree.links
             if link.to_node == copy_bsdf and link.from_node.type == "TEX_IMAGE"}
    assert set(shown) == {"Base Color", "Metallic", "Roughness"}
    assert shown["Base Color"].colorspace_settings.name == "sRGB"
    assert shown["Roughness"].colorspace_settings.name == "Non-Color"
    assert bsdf.inputs["Roughness"].links[0].from_node == group  # the original is untouched


def test_unsupported_nodes_are_named_with_the_input_they_feed(scene, tmp_path, capsys):
    obj = _plane()
    _, tree, bsdf = _material(obj)
    magic4d = _add(tree, "ShaderNodeTexVoronoi", voronoi_dimensions="1D")
    magic4d.name = "Cells Here"
    tree.links.new(magic4d.outputs["Distance"], bsdf.inputs["Roughness"])
    cells = _add(tree, "ShaderNodeTexVoronoi", voronoi_dimensions="1D")  # 2D to 4D only, so far
    tree.links.new(cells.outputs["Color"], bsdf.inputs["Base Color"])
    select_only(obj)
    with pytest.raises(RuntimeError) as caught:
        bpy.ops.textury.bake_material(resolution=(32, 32), output_folder=str(tmp_path))
    message = str(caught.value)
    assert "Roughness is fed by 'Cells Here' (TexVoronoi)" in message and "Base Color is fed by" in message
    assert "Traceback" not in message and not list(tmp_path.iterdir())


def test_an_image_texture_it_cannot_read_is_named_with_the_reason(scene, tmp_path):
    obj = _plane()
    _, tree, bsdf = _material(obj)
    lost = _add(tree, "ShaderNodeTexImage")
    lost.name = "Lost Scan"
    missing = tmp_path / "gone.png"
    image = bpy.data.images.new("Gone", 4, 4)
    image.source, image.filepath = "FILE", str(missing)  # a file that is not there: Blender loads no pixels
    lost.image = image
    tree.links.new(lost.outputs["Color"], bsdf.inputs["Base Color"])
    empty = _add(tree, "ShaderNodeTexImage")
    empty.name = "No Picture"
    tree.links.new(empty.outputs["Color"], bsdf.inputs["Roughness"])
    select_only(obj)
    out = tmp_path / "out"
    out.mkdir()
    with pytest.raises(RuntimeError) as caught:
        bpy.ops.textury.bake_material(resolution=(32, 32), output_folder=str(out))
    message = str(caught.value)
    assert f"'Lost Scan' (TexImage: its image 'Gone' has no pixels: the file '{missing}' is missing" in message
    assert "Roughness is fed by 'No Picture' (TexImage: no image)" in message
    assert "Traceback" not in message and not list(out.iterdir())


def test_a_material_without_a_tree_or_a_principled_bsdf_is_refused(scene, tmp_path):
    obj = _plane()
    _, tree, bsdf = _material(obj)
    select_only(obj)
    with pytest.raises(RuntimeError, match="nothing to bake"):
        bpy.ops.textury.bake_material(resolution=(32, 32), output_folder=str(tmp_path))
    tree.nodes.remove(bsdf)
    with pytest.raises(RuntimeError, match="has no Principled BSDF"):
        bpy.ops.textury.bake_material(resolution=(32, 32), output_folder=str(tmp_path))
    assert math.isfinite(0.0) and not list(tmp_path.iterdir())


def _normal_angles(obj, plan, tmp_path):
    """``plan``'s normal map baked at Cycles' sample positions against Cycles' NORMAL bake of the material:
    ``returns (angles (k,) degrees, Cycles' normals (k, 3))`` on the texels both reach, away from the
    islands' borders."""
    from addon.core.texture import bump  # noqa: PLC0415

    written = node_bake.bake_material(obj, plan, "", (SIZE, SIZE), 1, 0, tmp_path, "EXR_FLOAT",
                                      sample_offset=CYCLES_SAMPLES)
    ours = images.read_image(written["Normal"], kind="data")[:, :, :3]
    reference, reached = _cycles_normal_bake(obj, obj.data.uv_layers.active.name, "TANGENT")
    inner = _interior(reached & written.coverage)
    a, b = bump.decode(ours[inner]), bump.decode(reference[inner])
    return np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", a, b), -1.0, 1.0))), b


def _bumped(tree, bsdf, feed, source: str, invert=False, strength=1.0):
    bump_node = _add(tree, "ShaderNodeBump", invert=invert)
    _socket(bump_node.inputs, "Distance").default_value = 0.1
    _socket(bump_node.inputs, "Strength").default_value = strength
    if source == "noise":  # features tens of texels across: what a bake at this resolution resolves
        height = _noise("3D", scale=0.35, detail=1.5)(tree, feed)
    else:  # a smooth ramp through Math: h = sin(x)
        height = _math("SINE")(tree, feed)
    tree.links.new(height, _socket(bump_node.inputs, "Height"))
    tree.links.new(bump_node.outputs["Normal"], bsdf.inputs["Normal"])


@pytest.mark.parametrize(("mesh", "source", "invert"), [("plane", "noise", False), ("globe", "noise", False),
                                                         ("plane", "sine", True), ("globe", "sine", False)])
def test_a_bump_node_fed_by_a_tree_bakes_into_cycles_normal_map(scene, tmp_path, mesh, source, invert):
    """The Normal input fed by a Bump node whose height is a node tree: Textury's tangent-space normal map
    against Cycles' NORMAL bake of the material, texel by texel (mean angle under half a degree)."""
    obj = _plane() if mesh == "plane" else _globe()
    _, tree, bsdf = _material(obj)
    _bumped(tree, bsdf, _inputs(tree), source, invert)
    plan = node_bake.read_material(obj.active_material)
    assert not plan.unsupported and plan.bump is not None and not plan.targets
    angles, b = _normal_angles(obj, plan, tmp_path)
    tilt = np.degrees(np.arccos(np.clip(b[:, 2], -1.0, 1.0)))
    assert tilt.mean() > 1.0  # the bump is there to be matched
    assert angles.mean() < 0.5 and np.quantile(angles, 0.99) < 3.0, (angles.mean(), np.quantile(angles, 0.99))


@pytest.mark.parametrize(("mesh", "source", "strength"), [("globe", "noise", 0.5), ("plane", "sine", 0.25),
                                                           ("globe", "sine", 0.0)])
def test_a_bump_node_s_strength_blends_as_cycles_blends_it(scene, tmp_path, mesh, source, strength):
    """A Bump node's Strength between 0 and 1 blends the bumped normal with the shading one: Textury's
    map against Cycles' NORMAL bake (mean angle under half a degree), tilted less than at Strength 1."""
    obj = _plane() if mesh == "plane" else _globe()
    _, tree, bsdf = _material(obj)
    _bumped(tree, bsdf, _inputs(tree), source, strength=strength)
    plan = node_bake.read_material(obj.active_material)
    assert not plan.unsupported and plan.bump.strength == pytest.approx(strength)
    angles, b = _normal_angles(obj, plan, tmp_path)
    tilt = np.degrees(np.arccos(np.clip(b[:, 2], -1.0, 1.0)))
    assert angles.mean() < 0.5 and np.quantile(angles, 0.99) < 3.0, (angles.mean(), np.quantile(angles, 0.99))
    if strength == 0.0:
        assert tilt.mean() < 0.5  # the shading normal alone: a flat map
    else:
        bump_node = next(n for n in tree.nodes if n.bl_idname == "ShaderNodeBump")
        _socket(bump_node.inputs, "Strength").default_value = 1.0
        full = node_bake.read_material(obj.active_material)
        _, stronger = _normal_angles(obj, full, tmp_path / "full")
        assert tilt.mean() < np.degrees(np.arccos(np.clip(stronger[:, 2], -1.0, 1.0))).mean()


def test_the_operator_wires_the_baked_normal_map_through_a_normal_map_node(scene, tmp_path):
    obj = _plane()
    _, tree, bsdf = _material(obj)
    _bumped(tree, bsdf, _inputs(tree), "noise")
    select_only(obj)
    assert bpy.ops.textury.bake_material(resolution=(32, 32), output_folder=str(tmp_path)) == {"FINISHED"}
    assert [p.name for p in tmp_path.iterdir()] == ["Plane_Nodes_normal.png"]
    copy = obj.active_material
    normal_link = node_bake.principled_of(copy).inputs["Normal"].links[0]
    assert normal_link.from_node.type == "NORMAL_MAP" and normal_link.from_node.space == "TANGENT"


# Node kinds the random trees draw from: (type, properties, float-output choice), continuous ones (a random
# tree with steps could put a step anywhere; the per-node cases cover those).
RANDOM_NODES = (
    ("ShaderNodeMath", {"operation": ("ADD", "MULTIPLY", "SINE", "COSINE", "MULTIPLY_ADD", "SMOOTH_MIN",
                                      "ABSOLUTE", "MINIMUM", "MAXIMUM", "ARCTAN2", "TANH")}),
    ("ShaderNodeVectorMath", {"operation": ("ADD", "SUBTRACT", "MULTIPLY", "CROSS_PRODUCT", "SCALE", "SINE",
                                            "ABSOLUTE", "MINIMUM", "DOT_PRODUCT", "LENGTH", "DISTANCE")}),
    ("ShaderNodeMix", {"data_type": ("FLOAT", "VECTOR", "RGBA"), "blend_type": ("MIX", "MULTIPLY", "SCREEN",
                                                                                 "ADD", "DARKEN", "LIGHTEN",
                                                                                 "OVERLAY", "SOFT_LIGHT")}),
    ("ShaderNodeMapRange", {"interpolation_type": ("LINEAR", "SMOOTHSTEP", "SMOOTHERSTEP")}),
    ("ShaderNodeClamp", {"clamp_type": ("MINMAX", "RANGE")}),
    ("ShaderNodeInvert", {}),
    ("ShaderNodeTexGradient", {"gradient_type": ("LINEAR", "QUADRATIC", "EASING", "DIAGONAL", "SPHERICAL")}),
    ("ShaderNodeTexNoise", {"noise_dimensions": ("2D", "3D"), "noise_type": ("FBM", "HETERO_TERRAIN")}),
    ("ShaderNodeSeparateXYZ", {}),
    ("ShaderNodeCombineXYZ", {}),
    ("ShaderNodeMapping", {"vector_type": ("POINT", "VECTOR")}),
)


def _random_tree(tree, feed, rng):
    """3 to 12 nodes drawn from :data:`RANDOM_NODES`, each input linked (at random) to an earlier output
    or left at a random value: ``returns`` the last node's first linkable output."""
    outputs = [feed[name] for name in ("vector", "x", "y", "z", "colour_a", "colour_b")]
    last = None
    for _ in range(rng.randint(3, 12)):
        kind, choices = RANDOM_NODES[rng.randrange(len(RANDOM_NODES))]
        node = _add(tree, kind, **{key: rng.choice(values) for key, values in choices.items()})
        for socket in node.inputs:
            if not socket.enabled or socket.type not in ("VALUE", "VECTOR", "RGBA"):
                continue
            if rng.random() < 0.6:
                tree.links.new(rng.choice(outputs), socket)
            elif socket.type == "VALUE":
                socket.default_value = rng.uniform(-1.5, 2.5) if socket.name not in ("Detail",) else rng.uniform(0, 3)
        made = [socket for socket in node.outputs if socket.enabled and socket.type in ("VALUE", "VECTOR", "RGBA")]
        outputs += made
        last = made[0]
    return last


@pytest.mark.parametrize("seed", range(24))
def test_random_trees_bake_as_cycles_bakes_them(scene, tmp_path, seed):
    import random  # noqa: PLC0415

    obj = _plane() if seed % 3 else _globe()
    _, tree, bsdf = _material(obj)
    socket = _random_tree(tree, _inputs(tree), random.Random(seed))
    error, share = _compare(obj, tree, bsdf, socket, tmp_path, 1.0, steps=False)
    assert share > 0.05, f"only {share:.0%} of the texels could be compared"
    assert error <= 1.0, f"tree {seed}: {error:.2f} times the difference allowed"


def test_unsupported_inputs_bake_with_cycles_when_asked_and_the_material_comes_back(scene, tmp_path, capsys):
    obj = _plane()
    material, tree, bsdf = _material(obj)
    feed = _inputs(tree)
    wave = _add(tree, "ShaderNodeTexVoronoi", voronoi_dimensions="1D")  # not evaluated by Textury (yet)
    tree.links.new(feed["x"], _socket(wave.inputs, "W"))
    tree.links.new(wave.outputs["Color"], bsdf.inputs["Roughness"])
    gradient = _add(tree, "ShaderNodeTexGradient", gradient_type="DIAGONAL")
    tree.links.new(feed["vector"], gradient.inputs["Vector"])
    tree.links.new(gradient.outputs["Color"], bsdf.inputs["Base Color"])
    reference, reached = _cycles_emit(obj, tree, wave.outputs["Color"])
    nodes_before = sorted(n.name for n in tree.nodes)
    select_only(obj)
    assert bpy.ops.textury.bake_material(resolution=(SIZE, SIZE), margin=0, output_folder=str(tmp_path),
                                         image_format="EXR_FLOAT", fallback="CYCLES") == {"FINISHED"}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["Plane_Nodes_base_color.exr", "Plane_Nodes_roughness.exr"]
    roughness = images.read_image(tmp_path / "Plane_Nodes_roughness.exr", kind="data")[:, :, 0]
    # Cycles' own values, the colour taken as a float the way Blender converts it (its luminance)
    luminance = shadernodes.LUMINANCE_5 if bpy.app.version >= (5, 0, 0) else shadernodes.LUMINANCE
    np.testing.assert_allclose(roughness[reached], reference[reached] @ luminance, atol=2e-6)
    assert sorted(n.name for n in tree.nodes) == nodes_before  # the original material as it was
    assert bsdf.inputs["Roughness"].links[0].from_node == wave
    assert obj.active_material.name == "Nodes Baked"


@pytest.mark.parametrize(("mesh", "strength", "space"), [
    ("plane", 1.0, "TANGENT"), ("globe", 1.0, "TANGENT"), ("plane", 0.5, "TANGENT"), ("globe", 0.3, "TANGENT"),
    ("globe", 1.6, "TANGENT"), ("plane", 1.0, "OBJECT"), ("plane", 0.5, "WORLD"), ("plane", 1.0, "BLENDER_OBJECT"),
    ("plane", 0.7, "BLENDER_WORLD")])
def test_a_normal_map_node_bakes_into_cycles_normal_map(scene, tmp_path, mesh, strength, space):
    """An image normal map through a Normal Map node (tangent space on the UV map baked through, or object
    or world space on a turned plane): the baked map against Cycles' NORMAL bake of the material (at
    Strength 1 in tangent space the same normals, re-encoded; otherwise read and blended as Cycles does)."""
    from addon.core.texture import bump  # noqa: PLC0415

    obj = _plane() if mesh == "plane" else _globe()
    if space != "TANGENT":  # object and world space differ on a turned object
        obj.rotation_euler = (0.5, 0.0, 0.3)
        bpy.context.view_layer.update()
    _, tree, bsdf = _material(obj)
    side = 32
    v, u = np.mgrid[0:side, 0:side] / side
    tilted = np.stack([0.4 * np.sin(6.0 * u), 0.3 * np.cos(5.0 * v), np.ones_like(u)], axis=2).reshape(-1, 3)
    if space == "WORLD" or space == "BLENDER_WORLD":  # about the turned plane's own normal, in world space
        tilted = tilted @ np.asarray(obj.matrix_world.to_3x3()).T
    if space.startswith("BLENDER_"):  # Blender's own convention stores y and z negated
        tilted = tilted * np.array([1.0, -1.0, -1.0])
    colours = np.concatenate([bump.encode(tilted / np.linalg.norm(tilted, axis=1, keepdims=True)),
                              np.ones((side * side, 1), dtype=np.float32)], axis=1)
    image = bpy.data.images.new("Normals", side, side, float_buffer=True)
    image.colorspace_settings.name = "Non-Color"  # before the pixels: changing it regenerates the image
    image.pixels.foreach_set(colours.ravel())
    texture = _add(tree, "ShaderNodeTexImage")
    texture.image = image
    normal_map = _add(tree, "ShaderNodeNormalMap", space=space)
    normal_map.uv_map = obj.data.uv_layers.active.name
    normal_map.inputs["Strength"].default_value = strength
    tree.links.new(texture.outputs["Color"], normal_map.inputs["Color"])
    tree.links.new(normal_map.outputs["Normal"], bsdf.inputs["Normal"])
    plan = node_bake.read_material(obj.active_material)
    if strength > 1.0:  # Cycles bends the overshooting normals by the view: named, not guessed
        assert "Strength or one above 1" in plan.problems()
        return
    assert not plan.unsupported and plan.normal_map is not None
    angles, b = _normal_angles(obj, plan, tmp_path)
    tilt = np.degrees(np.arccos(np.clip(b[:, 2], -1, 1))).mean()
    assert tilt > 5.0 * min(strength, 1.0)  # the map tilts them
    assert angles.mean() < 0.05 and angles.max() < 0.5, (angles.mean(), angles.max())
    if strength != 1.0:  # the Strength changed them: the map made at Strength 1 is another
        full = images.read_image(node_bake.bake_material(obj, node_bake.read_material(obj.active_material), "",
                                                         (SIZE, SIZE), 1, 0, tmp_path / "one", "EXR_FLOAT")["Normal"],
                                 kind="data")
        assert full.shape[:2] == (SIZE, SIZE)
        normal_map.inputs["Strength"].default_value = 1.0
        one = images.read_image(node_bake.bake_material(obj, node_bake.read_material(obj.active_material), "",
                                                        (SIZE, SIZE), 1, 0, tmp_path / "two", "EXR_FLOAT")["Normal"],
                                kind="data")
        assert np.abs(one - full).max() > 0.05


def test_the_cycles_fallback_bakes_through_the_uv_map_asked_for(scene, tmp_path):
    """With a UV map that is not the active one, the inputs Cycles bakes land in that map's layout too (as
    Textury's do), and the active UV map is the same afterwards."""
    obj = _plane()
    other = obj.data.uv_layers.new(name="Half")
    uv = np.empty(len(obj.data.loops) * 2, dtype=np.float32)
    obj.data.uv_layers["UVMap"].data.foreach_get("uv", uv)
    other.data.foreach_set("uv", uv * 0.5)  # the same layout in the lower left quarter
    obj.data.uv_layers.active = obj.data.uv_layers["UVMap"]
    _, tree, bsdf = _material(obj)
    cells = _add(tree, "ShaderNodeTexVoronoi", voronoi_dimensions="1D")  # baked by Cycles
    tree.links.new(_inputs(tree)["x"], _socket(cells.inputs, "W"))
    tree.links.new(cells.outputs["Distance"], bsdf.inputs["Roughness"])
    select_only(obj)
    assert bpy.ops.textury.bake_material(resolution=(32, 32), margin=0, output_folder=str(tmp_path),
                                         image_format="EXR_FLOAT", fallback="CYCLES", uv_layer="Half") == {"FINISHED"}
    roughness = images.read_image(tmp_path / "Plane_Nodes_roughness.exr", kind="data")[:, :, 0]
    assert np.abs(roughness[:16, :16]).max() > 0 and not roughness[20:, 20:].any()  # only the quarter
    assert obj.data.uv_layers.active.name == "UVMap"
