# SPDX-License-Identifier: GPL-3.0-or-later
"""Baking solid textures from Blender objects: mesh to triangles, the NumPy bake, files, material.

The operator and the batch pipeline call :func:`read_bake_input`, :func:`bake_frames` and
:func:`wire_material`; nothing of the bake itself is done here.
"""

import math
from dataclasses import dataclass
from pathlib import Path

import bpy
import numpy as np

from ..core import meshdata
from ..core.errors import MeshError, TexturyError
from ..core.io import files, images
from ..core.texture import bake, bump
from . import materials, mesh_io

FORMATS = {
    "PNG8": (".png", 8), "PNG16": (".png", 16), "EXR_HALF": (".exr", "half"), "EXR_FLOAT": (".exr", "float"),
}
CHANNEL_FILES = ("COLOR", "SPECULAR", "ALPHA", "HEIGHT", "NORMAL")


@dataclass
class BakeInput:
    """What the bake needs from one object, read on the main thread; for normal maps also the corner
    normals ``(m, 3, 3)``, the UV map's tangents ``(m, 3, 3)`` and signs ``(m, 3)`` (tangent space), and
    the object's linear transform to world space ``(3, 3)``."""

    name: str
    positions: np.ndarray
    triangles: np.ndarray
    triangle_uvs: np.ndarray
    corner_normals: np.ndarray | None = None
    corner_tangents: np.ndarray | None = None
    corner_signs: np.ndarray | None = None
    matrix: np.ndarray | None = None

    def normal_bake(self, settings) -> "bump.NormalBake | None":
        """The normal map's inputs for :class:`bump.BumpSettings` ``settings`` (None: no normal map)."""
        if settings is None:
            return None
        return bump.NormalBake(self.corner_normals, self.corner_tangents, self.corner_signs, self.matrix,
                               settings.distance, settings.space, settings.green)


def read_bake_input(obj, uv_layer: str, normal_space: str | None = None) -> BakeInput:
    """The object's triangles in object space and their UVs from ``uv_layer`` (or the active UV map); with
    ``normal_space`` ('TANGENT' or 'OBJECT') what a normal map needs too."""
    if obj.type != "MESH":
        raise MeshError(f"'{obj.name}' is not a mesh; only meshes can be baked")
    mesh = obj.data
    if len(mesh.polygons) == 0:
        raise MeshError(f"Baking needs a mesh with faces; '{obj.name}' has none")
    name = uv_layer or (mesh.uv_layers.active.name if mesh.uv_layers.active else "")
    uv = mesh_io.read_uv(mesh, name) if name else None
    if uv is None:
        raise MeshError(f"'{obj.name}' has no UV map '{name or '(none)'}'; map it first (Texture Mapping)")
    arrays = mesh_io.read_mesh(mesh)
    corners = mesh_io.loop_triangles(mesh)
    arrays.name = obj.name
    meshdata.validate(arrays)  # NaN on a vertex a face uses is an error; on a loose one it is ignored
    if not np.isfinite(uv).all():
        raise MeshError(f"The UV map '{name}' of '{obj.name}' holds NaN or infinite values")
    source = BakeInput(obj.name, arrays.positions, arrays.corner_vert[corners], uv[corners])
    if normal_space is not None:
        corner_normals = mesh_io.read_corner_normals(mesh)
        if not np.isfinite(corner_normals).all():
            raise MeshError(f"'{obj.name}' has corner normals that are not numbers; recalculate its normals")
        source.corner_normals = corner_normals[corners]
        if normal_space == "TANGENT":
            source.corner_tangents, source.corner_signs = mesh_io.read_tangents(mesh, name, corners, corner_normals,
                                                                                arrays, uv)
        source.matrix = np.array(obj.matrix_world.to_3x3(), dtype=np.float64)
        if abs(np.linalg.det(source.matrix)) < 1e-12 or not np.isfinite(source.matrix).all():
            raise MeshError(f"'{obj.name}' is scaled to nothing along some axis; its normals are undefined")
    return source


def output_paths(folder, object_name: str, texture: str, image_format: str, channels, frame=None,
                 green: str = "OPENGL") -> dict:
    """File per channel: ``<folder>/<object>_<texture>_<channel>[_<frame>]<ext>``; a DirectX normal map
    says so (``..._normal_dx``)."""
    suffix = FORMATS[image_format][0]
    stem = f"{files.safe_name(object_name)}_{files.safe_name(texture).lower()}"
    frame_part = "" if frame is None else f"_{frame:04d}"

    def word(channel):
        return "normal_dx" if channel == "NORMAL" and green == "DIRECTX" else channel.lower()

    return {channel: Path(folder) / f"{stem}_{word(channel)}{frame_part}{suffix}" for channel in channels}


def resolve_folder(folder: str) -> Path:
    """An output folder from a Blender path (``//`` is the .blend's folder, refused while the file is unsaved:
    Blender deletes its temporary folder at quit), created and checked for writing."""
    blend = str(Path(bpy.data.filepath).parent) if bpy.data.filepath else None
    return files.ensure_folder(files.output_folder(folder, blend))


def write_channels(image: np.ndarray, paths: dict, image_format: str) -> dict:
    """Write the baked channels to their files (colour sRGB-encoded in PNG, data maps Non-Color)."""
    bits = FORMATS[image_format][1]
    written = {}
    for channel, path in paths.items():
        first, last = CHANNEL_COLUMNS[channel]
        written[channel] = images.write_image(path, image[:, :, first:last],
                                              kind="color" if channel == "COLOR" else "data", bits=bits)
    return written


# Where each file's values lie in the bake's image (bake.CHANNELS, then bake.NORMAL_CHANNELS).
CHANNEL_COLUMNS = {"COLOR": (0, 3), "SPECULAR": (3, 4), "ALPHA": (4, 5), "HEIGHT": (5, 6), "NORMAL": (6, 9)}


def bake_frames(source: BakeInput, texture: str, params, resolution, supersample, margin, times, folder,
                image_format, channels, progress=None, seed=None, threads=None, name=None, scale_mode="OBJECT",
                bump_settings=None, memory_limit=None):
    """Bake ``source`` at each time in ``times`` (a list of (frame or None, t)) and write the files, named
    after ``name`` (default: the object). ``scale_mode``: see :data:`bake.SCALE_MODES`; with 'NORMAL' in
    ``channels``, ``bump_settings`` (:class:`bump.BumpSettings`) say how (``source`` read with its space).

    ``returns [(frame, {channel: path})]``. ``progress(fraction)`` may return False to cancel. Every file's
    place is checked before the first is written (a name taken by a folder stops the bake before it
    starts, not halfway through a sequence). ``memory_limit``: bytes the bake may use (default: a share
    of the memory free now, see :func:`bake.check_request`).
    """
    if "NORMAL" in channels and bump_settings is None:
        raise TexturyError("A normal map needs its bump settings (distance, space, green channel)")
    settings = bump_settings if "NORMAL" in channels else None
    green = settings.green if settings else "OPENGL"
    planned = [output_paths(folder, name or source.name, texture, image_format, channels, frame, green)
               for frame, _ in times]
    files.check_targets([path for paths in planned for path in paths.values()])
    results = []
    for index, (frame, t) in enumerate(times):
        def chunk_progress(done, total, index=index):
            if progress is None:
                return True
            return progress((index + done / max(total, 1)) / len(times))

        image, _ = bake.bake_texture(source.positions, source.triangles, source.triangle_uvs, texture, params,
                                     resolution, supersample, margin, t, seed=seed, threads=threads,
                                     progress=chunk_progress, scale_mode=scale_mode,
                                     normals=source.normal_bake(settings), memory_limit=memory_limit)
        results.append((frame, write_channels(image, planned[index], image_format)))
    return results


def wire_material(obj, files: dict, uv_layer: str, extension: str = "REPEAT", every_material: bool = False,
                  bump_settings=None):
    """Load the written files as Blender images with the right colour space and wire them into the
    object's Principled BSDF (Base Color, Specular, Alpha; a normal map through a Normal Map node in its
    space, ``bump_settings``, into Normal; a height map is loaded, not wired) through the UV map
    ``uv_layer``: its active material's, or with ``every_material`` every one's (emission too: the batch's
    previews show the new texture on the whole object). ``returns (material, {channel: image})``, the
    active one."""
    chosen, targets = materials.target_materials(obj, every_material)
    loaded = {}
    for channel, path in files.items():
        image = bpy.data.images.load(str(path), check_existing=True)
        image.reload()
        image.colorspace_settings.name = "sRGB" if channel == "COLOR" else "Non-Color"
        loaded[channel] = image
    for material in targets:
        _wire_one(obj, material, loaded, uv_layer, extension, every_material, bump_settings)
    return chosen, loaded


def _wire_one(obj, material, images: dict, uv_layer: str, extension: str, emission: bool, bump_settings) -> None:
    tree = material.node_tree
    bsdf = materials.principled(material)
    specular_socket = "Specular IOR Level" if "Specular IOR Level" in bsdf.inputs else "Specular"
    sockets = {"COLOR": "Base Color", "SPECULAR": specular_socket, "ALPHA": "Alpha"}
    uv_node = tree.nodes.get(materials.UV_NODE) or tree.nodes.new("ShaderNodeUVMap")
    uv_node.name = uv_node.label = materials.UV_NODE
    uv_node.uv_map = uv_layer or (obj.data.uv_layers.active.name if obj.data.uv_layers.active else "")
    uv_node.location = (bsdf.location.x - 600, bsdf.location.y)
    for row, (channel, image) in enumerate(images.items()):
        node_name = f"Textury {channel.title()}"
        node = tree.nodes.get(node_name) or tree.nodes.new("ShaderNodeTexImage")
        node.name = node.label = node_name
        node.image = image
        node.extension = extension
        node.location = (bsdf.location.x - 320, bsdf.location.y - 280 * row)
        tree.links.new(uv_node.outputs["UV"], node.inputs["Vector"])
        if channel == "NORMAL":
            materials.wire_normal_map(tree, node, bsdf, uv_node.uv_map, bump_settings.space,
                                      bump_settings.green == "DIRECTX")
        elif channel in sockets:
            tree.links.new(node.outputs["Color"], bsdf.inputs[sockets[channel]])
        if emission and channel == "COLOR":
            materials.show_in_emission(bsdf, node)


# A height image read (up to four float channels), its height, padded copy and two slopes in double
# precision, and the slopes handed to the bake in single precision.
HEIGHT_BYTES_PER_TEXEL = 16 + 4 + 3 * 8 + 8
# Blender's luminance of linear Rec.709 colour (what a colour image feeds the Bump node with).
LUMINANCE = np.array([0.2126, 0.7152, 0.0722], dtype=np.float32)


def read_height_image(path: str) -> np.ndarray:
    """A height image's values as stored (Non-Color, as height maps are): ``returns (H, W) float32``, row 0
    at v = 0; a colour image counts by its luminance. Missing, unreadable, empty or non-finite images and
    images of other than 1 or 3 channels are refused with a message naming the file."""
    if not path:
        raise TexturyError("Choose the height image to turn into a normal map")
    absolute = bpy.path.abspath(path)
    # Reading it and its slopes holds about HEIGHT_BYTES_PER_TEXEL a texel: refused before its pixels are
    # read when that is more than the memory free (or than the largest bake).
    free = bake.available_memory()
    limit = bake.MAX_SIDE * bake.MAX_SIDE
    if free is not None:
        limit = min(limit, int(free * bake.MEMORY_SHARE) // HEIGHT_BYTES_PER_TEXEL)
    pixels = images.read_image(absolute, kind="data", max_texels=limit)
    channels = pixels.shape[2]
    if channels == 1:
        height = pixels[:, :, 0]
    elif channels == 3:
        height = pixels @ LUMINANCE
    else:
        raise TexturyError(f"The height image '{path}' has {channels} channels; a height image has 1 (grey) or "
                           "3 (colour, taken by its luminance)")
    if not np.isfinite(height).all():
        raise TexturyError(f"The height image '{path}' holds NaN or infinite values")
    return np.ascontiguousarray(height)


def bake_height(source: BakeInput, height: np.ndarray, stem: str, bump_settings, resolution, margin, folder,
                image_format, progress=None, threads=None) -> dict:
    """Bake a height image (laid out in ``source``'s UV map) into the normal map
    ``<folder>/<object>_<stem>_normal<ext>`` (``_normal_dx`` for DirectX): ``returns {'NORMAL': path}``.
    ``progress(fraction)`` may return False to cancel."""
    paths = output_paths(folder, source.name, stem, image_format, ["NORMAL"], None, bump_settings.green)
    files.check_targets(list(paths.values()))

    def chunk_progress(done, total):
        return True if progress is None else progress(done / max(total, 1))

    image, _ = bake.bake_height_image(source.positions, source.triangles, source.triangle_uvs, height,
                                      source.normal_bake(bump_settings), resolution, 1, margin, threads=threads,
                                      progress=chunk_progress)
    bits = FORMATS[image_format][1]
    return {"NORMAL": images.write_image(paths["NORMAL"], image, kind="data", bits=bits)}


def frame_times(animate: bool, frame_start: int, frame_end: int, time_per_frame: float, still_time: float):
    """The (frame, t) pairs to bake: one still at ``still_time``, or every frame of the range at
    ``t = frame * time_per_frame``."""
    if not math.isfinite(still_time):
        raise TexturyError(f"The time must be a finite number, not {still_time}")
    if not animate:
        return [(None, still_time)]
    if frame_start < 0:
        raise TexturyError(f"Frames start at 0 or later, not {frame_start}")
    if not (math.isfinite(time_per_frame) and time_per_frame >= 0):
        raise TexturyError(f"The time per frame must be 0 or more, not {time_per_frame}")
    if frame_end < frame_start:
        raise TexturyError(f"The frame range {frame_start} to {frame_end} is empty")
    if frame_end - frame_start >= 10000:
        raise TexturyError("Bake at most 10000 frames at once")
    return [(frame, frame * time_per_frame) for frame in range(frame_start, frame_end + 1)]
