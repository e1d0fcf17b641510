# SPDX-License-Identifier: GPL-3.0-or-later
"""Baking a material's own node tree with NumPy (``textury.bake_material``): the tree read into
:mod:`addon.core.texture.shadernodes` (node groups and reroutes flattened, muted nodes passed through), each
connected input of its Principled BSDF evaluated at every bake sample, one map per input, and a copy of
the material wired to the maps."""

import dataclasses
from collections.abc import Mapping
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

import bpy
import numpy as np

from ..core.errors import MeshError, TexturyError
from ..core.io import files
from ..core.texture import bake, bump, shadernodes
from . import baking, materials, mesh_io

# The Principled BSDF inputs baked: (socket name, socket type, file word, colour image or data).
INPUTS = (("Base Color", "RGBA", "base_color", True), ("Metallic", "VALUE", "metallic", False),
          ("Roughness", "VALUE", "roughness", False), ("Alpha", "VALUE", "alpha", False),
          ("Emission Color", "RGBA", "emission_color", True), ("Emission Strength", "VALUE", "emission_strength",
                                                                 False))
SOCKET_TYPES = {"VALUE": "VALUE", "INT": "VALUE", "BOOLEAN": "VALUE", "VECTOR": "VECTOR", "RGBA": "RGBA"}
# Node properties the kernels read, by node type.
PROPS = {
    "ShaderNodeMath": ("operation", "use_clamp"),
    "ShaderNodeVectorMath": ("operation",),
    "ShaderNodeMix": ("data_type", "factor_mode", "clamp_factor", "clamp_result", "blend_type"),
    "ShaderNodeMapRange": ("data_type", "interpolation_type", "clamp"),
    "ShaderNodeClamp": ("clamp_type",),
    "ShaderNodeSeparateColor": ("mode",),
    "ShaderNodeCombineColor": ("mode",),
    "ShaderNodeUVMap": ("uv_map",),
    "ShaderNodeMapping": ("vector_type",),
    "ShaderNodeTexGradient": ("gradient_type",),
    "ShaderNodeTexNoise": ("noise_dimensions", "noise_type", "normalize"),
    "ShaderNodeTexWhiteNoise": ("noise_dimensions",),
    "ShaderNodeBump": ("invert",),
    "ShaderNodeNormalMap": ("space", "uv_map"),
    "ShaderNodeTexVoronoi": ("voronoi_dimensions", "feature", "distance", "normalize"),
    "ShaderNodeTexWave": ("wave_type", "bands_direction", "rings_direction", "wave_profile"),
    "ShaderNodeTexMagic": ("turbulence_depth",),
    "ShaderNodeTexBrick": ("offset", "offset_frequency", "squash", "squash_frequency"),
    "ShaderNodeTexImage": ("interpolation", "extension", "projection", "projection_blend"),
}
# A texture's coordinates where its Vector is not linked: the Generated ones, as Blender reads them.
GENERATED = shadernodes.Link("Textury Generated", "Generated", "VECTOR")


class BumpPlan(NamedTuple):
    """A Bump node feeding Normal: the Link of its height, its Distance and Filter Width, ``sign`` (-1 when
    inverted) and Strength."""

    height: object
    distance: float
    filter_width: float
    sign: float
    strength: float


class NormalMapPlan(NamedTuple):
    """A Normal Map node feeding Normal: the Link feeding its Color, its UV map, Strength and space."""

    colour: object
    uv_map: str
    strength: float
    space: str

    @property
    def through_frames(self) -> bool:
        """Whether its normal must be read and blended through the frames (anything but a tangent-space
        map at Strength 1, whose colour is already the baked map's normal)."""
        return self.strength != 1.0 or self.space != "TANGENT"


@dataclass
class MaterialPlan:
    """A material read for baking: its ``nodes``, the Principled inputs fed by a tree (``targets``:
    input name -> :class:`shadernodes.Link`), those Textury cannot evaluate (``unsupported``: input name
    -> node descriptions) and those linked from something it does not bake at all (``skipped``)."""

    material: object
    bsdf: object
    nodes: dict = field(default_factory=dict)
    targets: dict = field(default_factory=dict)
    unsupported: dict = field(default_factory=dict)
    bump: BumpPlan | None = None  # when a Bump node feeds Normal
    normal_map: NormalMapPlan | None = None  # when a Normal Map node fed by a tree feeds Normal

    def problems(self) -> str:
        """What stops the bake, for people ('' when nothing does)."""
        return "; ".join(f"{name} is fed by {', '.join(found)}" for name, found in self.unsupported.items())


class _Reader:
    """Reads a node tree into :class:`shadernodes.Node` s, following reroutes, groups and muted nodes."""

    def __init__(self):
        self.nodes = {}

    def source(self, socket, path=()):
        """What feeds the input ``socket`` (a :class:`shadernodes.Link` or its constant value) inside the
        group nodes ``path`` (outermost first)."""
        links = [link for link in socket.links if link.is_valid and not link.is_muted]
        if not links:
            return _constant(socket)
        link = links[0]
        node, out = link.from_node, link.from_socket
        if node.type == "REROUTE":
            return self.source(node.inputs[0], path)
        if node.type == "GROUP_INPUT":
            if not path:
                return _constant(socket)
            group = path[-1]
            outer = next(s for s in group.inputs if s.identifier == out.identifier)
            return self.source(outer, path[:-1])
        if node.type == "GROUP" and node.node_tree is not None:
            output = next((n for n in node.node_tree.nodes if n.type == "GROUP_OUTPUT" and n.is_active_output),
                          None) or next((n for n in node.node_tree.nodes if n.type == "GROUP_OUTPUT"), None)
            if output is None:
                return _constant(socket)
            inner = next(s for s in output.inputs if s.identifier == out.identifier)
            return self.source(inner, (*path, node))
        if node.mute:
            through = next((l.from_socket for l in node.internal_links if l.to_socket == out), None)
            return self.source(through, path) if through is not None else _constant(socket)
        key = "/".join([*(group.name for group in path), node.name])
        if key not in self.nodes:
            self.nodes[key] = None  # a cycle through this node ends here
            self.nodes[key] = self.read_node(node, key, path)
        return shadernodes.Link(key, out.identifier, SOCKET_TYPES.get(out.type, out.type))

    def read_node(self, node, key: str, path) -> shadernodes.Node:
        props = {name: getattr(node, name) for name in PROPS.get(node.bl_idname, ()) if hasattr(node, name)}
        for dimensions in ("noise_dimensions", "voronoi_dimensions"):
            if dimensions in props:
                props["dimensions"] = props.pop(dimensions)
        if node.bl_idname == "ShaderNodeRGB":
            props["color"] = tuple(node.outputs[0].default_value)
        elif node.bl_idname == "ShaderNodeValue":
            props["value"] = float(node.outputs[0].default_value)
        elif node.bl_idname == "ShaderNodeValToRGB":
            ramp = node.color_ramp
            # The table Cycles reads, filled as Blender fills it: its own evaluation at i / 256, every
            # interpolation and colour mode; read through without interpolation when Constant.
            props["supported"] = True
            props["interpolate"] = ramp.interpolation != "CONSTANT"
            size = shadernodes.RAMP_TABLE
            props["table"] = np.array([ramp.evaluate(i / (size - 1)) for i in range(size)], dtype=np.float64)
        elif node.bl_idname == "ShaderNodeRGBCurve":
            props.update(_curve_props(node.mapping))
        inputs = {}
        for socket in node.inputs:  # hidden ones too: a kernel reads every input it has (as Cycles does)
            if socket.type in SOCKET_TYPES:
                inputs[socket.identifier] = (SOCKET_TYPES[socket.type], self.source(socket, path)
                                             if socket.enabled else _constant(socket))
        if node.bl_idname == "ShaderNodeTexImage":
            props.update(_image_props(node))
        if node.bl_idname == "ShaderNodeHueSaturation":
            props["hue_wrap"] = "FRACT" if bpy.app.version >= (5, 0, 0) else "FMOD"
        if node.bl_idname == "ShaderNodeTexVoronoi":
            # Blender 5.0 hashes Voronoi cells with PCG; 4.x with lookup3 on their float bits.
            props["cell_hash"] = "PCG" if bpy.app.version >= (5, 0, 0) else "LOOKUP3"
            # Its octaves are one loop for every sample.
            props["octaves_constant"] = not any(isinstance(inputs.get(name, (None, None))[1], shadernodes.Link)
                                                for name in ("Detail", "Roughness", "Lacunarity"))
        if node.bl_idname in shadernodes.IMPLICIT_GENERATED and "Vector" in inputs and not isinstance(
                inputs["Vector"][1], shadernodes.Link):
            self.nodes.setdefault(GENERATED.node, shadernodes.Node(GENERATED.node, "ShaderNodeTexCoord"))
            inputs["Vector"] = ("VECTOR", GENERATED)
        if node.bl_idname == "ShaderNodeTexImage" and not isinstance(inputs["Vector"][1], shadernodes.Link):
            self.nodes.setdefault(GENERATED.node, shadernodes.Node(GENERATED.node, "ShaderNodeTexCoord"))
            inputs["Vector"] = ("VECTOR", shadernodes.Link(GENERATED.node, "UV", "VECTOR"))  # its implicit UV
        return shadernodes.Node(key, node.bl_idname if node.type != "GROUP" else "ShaderNodeGroup", props, inputs)


class BakedMaps(dict):
    """The maps written, input name -> path; ``coverage (H, W) bool``: the texels a sample reached."""

    coverage = None


def _curve_props(mapping) -> dict:
    """The table Blender fills for Cycles from an RGB Curves node's mapping: each channel's curve after the
    combined (C) curve, at 257 points over the clipping range, by Blender's own ``CurveMapping.evaluate``."""
    if not mapping.use_clip:
        return {"supported": False}
    mapping.initialize()
    low, high = float(mapping.clip_min_x), float(mapping.clip_max_x)
    size = shadernodes.RAMP_TABLE
    table = np.empty((size, 3), dtype=np.float64)
    combined = mapping.curves[3]
    for i in range(size):
        t = low + i / (size - 1) * (high - low)
        c = mapping.evaluate(combined, t)
        table[i] = [mapping.evaluate(mapping.curves[k], c) for k in range(3)]
    return {"supported": True, "table": table, "range": (low, high), "extrapolate": mapping.extend == "EXTRAPOLATED"}


# The Image Texture projections evaluated.
PROJECTIONS = ("FLAT", "SPHERE", "TUBE", "BOX")


def _image_props(node) -> dict:
    """What the Image Texture kernel needs of the node's image: its pixels (read here, on the main thread)
    and how to decode them; ``supported`` False (and the node named) for what it does not compute: no
    image, a byte image in a colour space other than sRGB, linear or data (or a
    translucent linear one), premultiplied or channel-packed alpha, a sequence or a movie."""
    image = node.image
    why = None
    if image is None:
        why = "no image"
    elif image.source not in ("FILE", "GENERATED"):
        why = f"a {image.source.lower().replace('_', ' ')} image"
    elif node.projection not in PROJECTIONS:
        why = f"{node.projection.lower()} projection"
    elif node.interpolation not in shadernodes.IMAGE_FILTERS:
        why = f"{node.interpolation.lower()} interpolation"
    elif image.size[0] <= 0 or image.size[1] <= 0:
        why = f"its image '{image.name}' has no pixels: the file '{image.filepath}' is missing or unreadable"
    if why is not None:
        return {"supported": False, "why": why}
    width, height = image.size
    pixels = np.empty(width * height * image.channels, dtype=np.float32)
    image.pixels.foreach_get(pixels)
    pixels = pixels.reshape(height, width, image.channels)
    if image.channels < 4:
        pixels = np.concatenate([pixels[:, :, :3] if image.channels >= 3 else np.repeat(pixels[:, :, :1], 3, 2),
                                 np.ones((height, width, 1), dtype=np.float32)], axis=2)
    settings = image.colorspace_settings
    data, srgb = bool(settings.is_data), settings.name == "sRGB"
    translucent = bool((pixels[:, :, 3] < 1.0).any())
    linear = settings.name in ("Linear Rec.709", "Linear")
    if not (image.is_float or srgb or data or linear):
        return {"supported": False, "why": f"a byte image in the colour space '{settings.name}'"}
    if translucent and image.alpha_mode != "STRAIGHT":
        return {"supported": False, "why": f"{image.alpha_mode.lower().replace('_', ' ')} alpha"}
    if translucent and linear and not image.is_float:
        return {"supported": False, "why": "a translucent byte image in a linear colour space"}
    if translucent and not data:
        # Cycles associates a colour image's alpha as it loads it: a byte one in its 8 bits, encoded and
        # rounded down; a float one (Blender keeps float images linear) in floats from Blender 5.0 on,
        # where 4.x takes its float buffer as associated already.
        if image.is_float:
            if bpy.app.version >= (5, 0, 0):
                pixels[:, :, :3] *= pixels[:, :, 3:]
        else:
            eight = np.round(pixels * 255.0)
            pixels[:, :, :3] = np.floor(eight[:, :, :3] * eight[:, :, 3:] / 255.0) / 255.0
    return {"supported": True, "pixels": pixels, "decode_after": srgb and not image.is_float,
            "unassociate": translucent and not data}


def _constant(socket):
    if socket is None or not hasattr(socket, "default_value"):
        return 0.0
    value = socket.default_value
    return float(value) if isinstance(value, (int, float, bool)) else tuple(value)


def principled_of(material):
    """The Principled BSDF that the material's active output shows (directly), or None."""
    if material is None or material.node_tree is None:
        return None
    tree = material.node_tree
    outputs = [n for n in tree.nodes if n.type == "OUTPUT_MATERIAL"]
    output = next((n for n in outputs if n.is_active_output), outputs[0] if outputs else None)
    if output is None or not output.inputs["Surface"].is_linked:
        return materials.principled(material)
    node = output.inputs["Surface"].links[0].from_node
    return node if node.type == "BSDF_PRINCIPLED" else materials.principled(material)


def read_material(material) -> MaterialPlan:
    """The material's Principled BSDF inputs that a node tree feeds, read for baking: raises
    :class:`TexturyError` when it has no Principled BSDF."""
    bsdf = principled_of(material)
    if bsdf is None:
        raise TexturyError(f"The material '{material.name if material else '(none)'}' has no Principled BSDF "
                           "to bake")
    reader = _Reader()
    plan = MaterialPlan(material, bsdf)
    for name, _, _, _ in INPUTS:
        socket = bsdf.inputs.get(name)
        if socket is None or not socket.is_linked:
            continue
        target = reader.source(socket)
        if not isinstance(target, shadernodes.Link):
            continue
        plan.targets[name] = target
    normal = bsdf.inputs.get("Normal")
    if normal is not None and normal.is_linked:
        _read_bump(plan, reader, reader.source(normal))
    plan.nodes = reader.nodes
    for name, target in plan.targets.items():
        found = shadernodes.unsupported(plan.nodes, target)
        if found:
            plan.unsupported[name] = found
    if plan.bump is not None and isinstance(plan.bump.height, shadernodes.Link):
        found = shadernodes.unsupported(plan.nodes, plan.bump.height)
        if found:
            plan.unsupported["Normal"] = found
    if plan.normal_map is not None:
        found = shadernodes.unsupported(plan.nodes, plan.normal_map.colour)
        if found:
            plan.unsupported["Normal"] = found
    return plan


def _read_bump(plan: MaterialPlan, reader, source) -> None:
    """The Normal input: a Bump node (a constant Strength and Distance, its own Normal unlinked) fed by a
    height tree is baked into a tangent-space normal map; anything else is named as unsupported."""
    node = reader.nodes.get(source.node) if isinstance(source, shadernodes.Link) else None
    if node is not None and node.type == "ShaderNodeNormalMap":
        _read_normal_map(plan, node)
        return
    if node is None or node.type != "ShaderNodeBump":
        kind = node.type.removeprefix("ShaderNode") if node is not None else "a constant"
        plan.unsupported["Normal"] = [f"'{node.name if node else 'Normal'}' ({kind}; only a Bump node fed by a height "
                                      "tree is baked into a normal map)"]
        return
    strength, distance, normal = (node.inputs.get(name, ("VALUE", None))[1] for name in ("Strength", "Distance",
                                                                                         "Normal"))
    if isinstance(strength, shadernodes.Link) or isinstance(distance, shadernodes.Link) or isinstance(
            normal, shadernodes.Link):
        plan.unsupported["Normal"] = [f"'{node.name}' (Bump with a linked Strength, Distance or Normal)"]
        return
    height = node.inputs["Height"][1]
    if not isinstance(height, shadernodes.Link):
        return  # a constant height bumps nothing
    # Blender 4.3 and newer differentiate over the Filter Width (a share of a pixel); 4.2 over a whole one.
    width = node.inputs.get("Filter Width", ("VALUE", 1.0))[1]
    if isinstance(width, shadernodes.Link):
        plan.unsupported["Normal"] = [f"'{node.name}' (Bump with a linked Filter Width)"]
        return
    plan.bump = BumpPlan(height, float(distance), max(float(width), 1e-3), -1.0 if node.props.get("invert") else 1.0,
                         max(float(strength if strength is not None else 1.0), 0.0))


def _read_normal_map(plan: MaterialPlan, node) -> None:
    """A Normal Map node (a constant Strength from 0 to 1), a tangent-space one on the UV map baked
    through: at Strength 1 its colour is the normal in the very frame the baked map is in, so the map is
    that colour made a unit normal again; at another Strength, or in object or world space, the normal is
    read and blended with the shading one as Cycles does (:func:`bump.normal_map_colours`)."""
    strength, colour = node.inputs["Strength"][1], node.inputs["Color"][1]
    if isinstance(strength, shadernodes.Link) or float(strength) > 1.0:
        # Above 1 the blend overshoots and Cycles bends what then faces away from the view: not matched.
        plan.unsupported["Normal"] = [f"'{node.name}' (Normal Map with a linked Strength or one above 1)"]
        return
    if not isinstance(colour, shadernodes.Link):
        return  # a constant colour: every normal the same, nothing to bake from a tree
    plan.normal_map = NormalMapPlan(colour, node.props.get("uv_map", ""), max(float(strength), 0.0),
                                    node.props.get("space", "TANGENT"))


def read_samples_source(obj, uv_layer: str, normal_space: str = "OBJECT"):
    """Main thread: the object's bake input (:func:`baking.read_bake_input` in ``normal_space``: 'TANGENT'
    when a normal map is bumped) and the corner values a tree may read (every UV map, object positions and
    normals, generated coordinates); ``returns (bake input, corner values, uv names, active uv, object to
    world (4, 4))``."""
    source = baking.read_bake_input(obj, uv_layer, normal_space)
    mesh = obj.data
    corners = mesh_io.loop_triangles(mesh)
    values = {"object": source.positions[source.triangles], "normal": source.corner_normals}
    names = []
    for layer in mesh.uv_layers:
        uv = mesh_io.read_uv(mesh, layer.name)
        values[f"uv:{layer.name}"] = np.concatenate([uv[corners], np.zeros((*corners.shape, 1))], axis=2)
        names.append(layer.name)
    active = mesh.uv_layers.active.name if mesh.uv_layers.active else (names[0] if names else "")
    location = np.array(mesh.texspace_location, dtype=np.float64)
    size = np.array(mesh.texspace_size, dtype=np.float64)
    low, span = location - size, np.where(size != 0, 2 * size, 1.0)
    values["generated"] = (values["object"] - low) / span
    matrix = np.array(obj.matrix_world, dtype=np.float64)
    return source, values, names, active, matrix


def bake_material(obj, plan: MaterialPlan, uv_layer: str, resolution, supersample: int, margin: int, folder,
                  image_format: str, progress=None, threads=None, sample_offset=(0.5, 0.5),
                  skip_unsupported: bool = False, named_after: str | None = None) -> dict:
    """Every supported input of ``plan`` baked over ``obj``'s UV map into ``folder``:
    ``<named_after>_<material>_<input><ext>`` (by default the object's name; colour inputs sRGB, the
    others Non-Color; a Bump node's height into a tangent-space normal map, OpenGL green, ``..._normal``);
    ``returns`` :class:`BakedMaps` (input name -> path). Raises :class:`TexturyError` when an input is fed
    by a node Textury cannot evaluate (naming each), before anything is written; with ``skip_unsupported``
    those inputs are left out (for :func:`cycles_fallback`)."""
    if plan.unsupported and not skip_unsupported:
        raise TexturyError(f"'{plan.material.name}' cannot be baked by Textury: {plan.problems()}")
    if not plan.targets and plan.bump is None and plan.normal_map is None:
        if skip_unsupported and plan.unsupported:
            return BakedMaps()
        raise TexturyError(f"No input of '{plan.material.name}''s Principled BSDF is fed by a node tree; "
                           "there is nothing to bake")
    bumped = plan.bump is not None and "Normal" not in plan.unsupported
    mapped = plan.normal_map if plan.normal_map is not None and "Normal" not in plan.unsupported else None
    framed = mapped is not None and mapped.through_frames
    source, values, names, active, matrix = read_samples_source(obj, uv_layer, "TANGENT" if bumped or framed
                                                                else "OBJECT")
    rotation, shift = matrix[:3, :3], matrix[:3, 3]
    normal_matrix = np.linalg.inv(rotation).T
    order = [(name, kind, word, colour) for name, kind, word, colour in INPUTS if name in plan.targets
             and name not in plan.unsupported]
    widths = [3 if kind == "RGBA" else 1 for _, kind, _, _ in order]
    stem = material_stem(obj, plan, named_after)
    suffix, bits = baking.FORMATS[image_format]
    paths = {name: Path(folder) / f"{stem}_{word}{suffix}" for name, _, word, _ in order}
    if (plan.bump is not None or plan.normal_map is not None) and "Normal" not in plan.unsupported:
        paths["Normal"] = Path(folder) / f"{stem}_normal{suffix}"
    files.check_targets(list(paths.values()))

    def samples_of(sampled):
        def derive(name, samples):  # each read (interpolated, transformed) only when a node of the tree reads it
            if name in ("generated", "object"):
                return sampled[name]
            if name == "position":
                return samples.object @ rotation.T + shift
            if name == "normal":
                return _unit(sampled["normal"])
            return _unit(samples.normal @ normal_matrix.T)

        return shadernodes.Samples(
            derive=derive, count=len(sampled.bary), uv=_UVMaps(sampled, names), active_uv=active,
            luminance=shadernodes.LUMINANCE_5 if bpy.app.version >= (5, 0, 0) else shadernodes.LUMINANCE)

    def function(sampled):
        evaluator = shadernodes.Evaluator(plan.nodes, samples_of(sampled))
        columns = []
        for name, kind, _, _ in order:
            target = plan.targets[name]
            value = shadernodes.convert(evaluator.output(target), target.kind, kind, evaluator.samples.luminance)
            columns.append(value.reshape(-1, 1 if kind == "VALUE" else 3))
        return np.column_stack(columns)

    # The passes over the samples: a bumped material's other maps bake in the bump's pass.
    share = 1.0 / max(1, 1 if bumped else bool(order) + (mapped is not None))

    def chunk_progress(done, total, first=0.0):
        return True if progress is None else progress(first + share * done / max(total, 1))

    from ..core.io import images  # noqa: PLC0415

    if mapped is not None and mapped.space == "TANGENT":
        node_uv, baked_uv = mapped.uv_map or active, uv_layer or active
        if node_uv != baked_uv:  # before any map is written
            raise TexturyError(f"'{plan.material.name}''s Normal Map reads the UV map '{node_uv}' and the bake goes "
                               f"through '{baked_uv}': bake through the Normal Map's UV map")
    written = BakedMaps()
    # Each map is encoded and written on a thread of its own while the next one bakes (OpenImageIO lets go
    # of Python's lock as it encodes); every map is written, or the first error raised, before this returns.
    with ThreadPoolExecutor(len(paths) or 1, thread_name_prefix="textury-write") as writer:
        pending = {}

        def write_maps(image):  # the input maps' channels, first in ``image``
            first = 0
            for (name, _, _, colour), width in zip(order, widths, strict=True):
                pending[name] = writer.submit(images.write_image, paths[name], image[:, :, first:first + width],
                                              kind="color" if colour else "data", bits=bits)
                first += width

        if bumped:  # with the other maps, when there are any, in one pass
            normals = dataclasses.replace(
                source.normal_bake(bump.BumpSettings(plan.bump.distance, "TANGENT", "OPENGL")),
                strength=plan.bump.strength)

            def height_of(sampled):
                return shadernodes.evaluate(plan.nodes, plan.bump.height, samples_of(sampled), "VALUE")

            image, coverage = bake.bake_attribute_bump(
                source.positions, source.triangles, source.triangle_uvs, values, height_of, normals, resolution,
                supersample, margin, threads=threads, sample_offset=sample_offset,
                filter_width=plan.bump.filter_width, sign=plan.bump.sign,
                progress=chunk_progress,
                attributes=function if order else None, attribute_channels=sum(widths) if order else 0)
            written.coverage = coverage
            write_maps(image)
            pending["Normal"] = writer.submit(images.write_image, paths["Normal"], image[:, :, -3:], kind="data",
                                              bits=bits)
        elif order:
            image, coverage = bake.bake_attributes(
                source.positions, source.triangles, source.triangle_uvs, values, function, sum(widths), resolution,
                supersample, margin, threads=threads, progress=chunk_progress, sample_offset=sample_offset)
            written.coverage = coverage
            write_maps(image)
        if mapped is not None:
            def colour_of(sampled):
                return shadernodes.evaluate(plan.nodes, mapped.colour, samples_of(sampled), "RGBA")

            if framed:
                colours, coverage = bake.bake_attribute_normal_map(
                    source.positions, source.triangles, source.triangle_uvs, values, colour_of,
                    source.normal_bake(bump.BumpSettings(1.0, "TANGENT", "OPENGL")), mapped.strength, resolution,
                    supersample, margin, threads=threads, sample_offset=sample_offset, space=mapped.space,
                    progress=lambda done, total: chunk_progress(done, total, 1.0 - share))
            else:
                colours, coverage = bake.bake_attributes(
                    source.positions, source.triangles, source.triangle_uvs, values,
                    lambda sampled: bump.encode(bump.decode(colour_of(sampled))), 3, resolution, supersample,
                    margin, threads=threads, sample_offset=sample_offset,
                    progress=lambda done, total: chunk_progress(done, total, 1.0 - share))
            written.coverage = coverage if written.coverage is None else written.coverage
            pending["Normal"] = writer.submit(images.write_image, paths["Normal"], colours, kind="data", bits=bits)
        for name, future in pending.items():
            written[name] = future.result()
    return written


def material_stem(obj, plan: MaterialPlan, name: str | None = None) -> str:
    """What a material's maps are named after: ``<name or object>_<material>``, made safe."""
    return f"{files.safe_name(name or obj.name)}_{files.safe_name(plan.material.name)}"


def cycles_fallback(obj, plan: MaterialPlan, resolution, margin: int, folder, image_format: str,
                    uv_layer: str = "") -> dict:
    """Main thread: the inputs of ``plan`` Textury cannot evaluate baked by Cycles instead (one sample: an
    Emission bake of what feeds each, a tangent-space NORMAL bake for Normal) through ``uv_layer`` (empty:
    the active one), into the same file names; the material, the scene's engine and samples and the active
    UV map are as they were afterwards. ``returns {input: path}``."""
    from ..core.io import images  # noqa: PLC0415

    scene = bpy.context.scene
    tree = plan.material.node_tree
    width, height = resolution
    stem = material_stem(obj, plan)
    suffix, bits = baking.FORMATS[image_format]
    kept = (scene.render.engine, scene.cycles.samples, tree.nodes.active, obj.data.uv_layers.active)
    active_output = next((n for n in tree.nodes if n.type == "OUTPUT_MATERIAL" and n.is_active_output), None)
    written = {}
    target = bpy.data.images.new(f".Textury Cycles {stem}", width, height, float_buffer=True, alpha=True)
    image_node = tree.nodes.new("ShaderNodeTexImage")
    image_node.image = target
    try:
        scene.render.engine = "CYCLES"
        scene.cycles.samples = 1
        if uv_layer:  # Cycles bakes through, and takes its tangents from, the active UV map
            obj.data.uv_layers.active = obj.data.uv_layers[uv_layer]
        for other in bpy.context.view_layer.objects:
            other.select_set(other == obj)
        bpy.context.view_layer.objects.active = obj
        for name in plan.unsupported:
            colour = name != "Normal" and next(c for n, _, _, c in INPUTS if n == name)
            word = "normal" if name == "Normal" else next(w for n, _, w, _ in INPUTS if n == name)
            temporary = [] if name == "Normal" else _emission_output(tree, plan.bsdf.inputs[name], colour)
            try:
                tree.nodes.active = image_node
                bpy.ops.object.bake(type="NORMAL" if name == "Normal" else "EMIT", margin=margin,
                                    normal_space="TANGENT")
            finally:
                for node in temporary:
                    tree.nodes.remove(node)
                if active_output is not None:
                    active_output.is_active_output = True
            pixels = np.empty(width * height * 4, dtype=np.float32)
            target.pixels.foreach_get(pixels)
            pixels = pixels.reshape(height, width, 4)
            data = name == "Normal" or not colour
            written[name] = images.write_image(Path(folder) / f"{stem}_{word}{suffix}",
                                               pixels[:, :, :1] if data and name != "Normal" else pixels[:, :, :3],
                                               kind="data" if data else "color", bits=bits)
    except RuntimeError as error:
        raise TexturyError(f"Cycles could not bake '{plan.material.name}': {str(error).strip()}") from None
    finally:
        tree.nodes.remove(image_node)
        scene.render.engine, scene.cycles.samples = kept[0], kept[1]
        tree.nodes.active = kept[2]
        if kept[3] is not None:
            obj.data.uv_layers.active = kept[3]
        bpy.data.images.remove(target)
    return written


def _emission_output(tree, socket, colour: bool) -> list:
    """A temporary active Material Output showing what feeds ``socket`` as emission (through a float
    socket when the input is a float, so that Blender converts it as the input would): ``returns`` the
    nodes made."""
    emission = tree.nodes.new("ShaderNodeEmission")
    output = tree.nodes.new("ShaderNodeOutputMaterial")
    made = [emission, output]
    feeding = socket.links[0].from_socket
    if not colour:
        as_float = tree.nodes.new("ShaderNodeMath")
        made.append(as_float)
        tree.links.new(feeding, as_float.inputs[0])
        as_float.inputs[1].default_value = 0.0
        feeding = as_float.outputs[0]
    tree.links.new(feeding, emission.inputs["Color"])
    tree.links.new(emission.outputs[0], output.inputs["Surface"])
    output.is_active_output = True
    return made


class _UVMaps(Mapping):
    """The bake's interpolated UV maps by name (``uv:<name>`` of its samples), each read when a node does."""

    def __init__(self, sampled, names):
        self.sampled, self.names = sampled, list(names)

    def __getitem__(self, name):
        if name not in self.names:
            raise KeyError(name)
        return self.sampled[f"uv:{name}"]

    def __iter__(self):
        return iter(self.names)

    def __len__(self):
        return len(self.names)


def _unit(vectors):
    length = np.linalg.norm(vectors, axis=1, keepdims=True)
    return np.divide(vectors, length, out=np.zeros_like(vectors), where=length > 0)


def wired_copy(obj, plan: MaterialPlan, written: dict, uv_layer: str):
    """A copy of the material (``<name> Baked``; the original is kept) whose Principled BSDF reads the
    baked maps through ``uv_layer``, made the object's material in the original's slots: ``returns`` it."""
    copy = plan.material.copy()
    copy.name = f"{plan.material.name} Baked"
    tree = copy.node_tree
    bsdf = principled_of(copy)
    uv_node = tree.nodes.new("ShaderNodeUVMap")
    uv_node.name = uv_node.label = materials.UV_NODE
    uv_node.uv_map = uv_layer or (obj.data.uv_layers.active.name if obj.data.uv_layers.active else "")
    uv_node.location = (bsdf.location.x - 700, bsdf.location.y)
    for row, (name, path) in enumerate(written.items()):
        if name == "Normal":
            image = bpy.data.images.load(str(path), check_existing=False)
            image.colorspace_settings.name = "Non-Color"
            node = tree.nodes.new("ShaderNodeTexImage")
            node.name = node.label = "Textury Normal"
            node.image = image
            node.location = (bsdf.location.x - 400, bsdf.location.y - 280 * row)
            tree.links.new(uv_node.outputs["UV"], node.inputs["Vector"])
            for link in list(bsdf.inputs["Normal"].links):
                tree.links.remove(link)
            materials.wire_normal_map(tree, node, bsdf, uv_node.uv_map, "TANGENT", False)
            continue
        colour = next(c for n, _, _, c in INPUTS if n == name)
        image = bpy.data.images.load(str(path), check_existing=False)
        image.colorspace_settings.name = "sRGB" if colour else "Non-Color"
        node = tree.nodes.new("ShaderNodeTexImage")
        node.name = node.label = f"Textury {name}"
        node.image = image
        node.location = (bsdf.location.x - 400, bsdf.location.y - 280 * row)
        tree.links.new(uv_node.outputs["UV"], node.inputs["Vector"])
        socket = bsdf.inputs[name]
        for link in list(socket.links):
            tree.links.remove(link)
        tree.links.new(node.outputs["Color"], socket)
    for slot in obj.material_slots:
        if slot.material == plan.material:
            slot.material = copy
    return copy


def check_object(obj):
    """The object's active material, or :class:`MeshError` saying why it cannot be baked."""
    if obj is None or obj.type != "MESH":
        raise MeshError("Bake Material needs a mesh object")
    if obj.active_material is None:
        raise MeshError(f"'{obj.name}' has no material to bake")
    return obj.active_material
