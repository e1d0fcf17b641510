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

from ..core import bake, files, images, meshdata
from ..core.errors import MeshError, TexturyError
from . import materials, mesh_io

FORMATS = {
    "PNG8": (".png", 8), "PNG16": (".png", 16), "EXR_HALF": (".exr", "half"), "EXR_FLOAT": (".exr", "float"),
}
CHANNEL_FILES = ("COLOR", "SPECULAR", "ALPHA")


@dataclass
class BakeInput:
    """What the bake needs from one object, read on the main thread."""

    name: str
    positions: np.ndarray
    triangles: np.ndarray
    triangle_uvs: np.ndarray


def read_bake_input(obj, uv_layer: str) -> BakeInput:
    """The object's triangles in object space and their UVs from ``uv_layer`` (or the active UV map)."""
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
    mesh.calc_loop_triangles()
    corners = np.empty(len(mesh.loop_triangles) * 3, dtype=np.int32)
    mesh.loop_triangles.foreach_get("loops", corners)
    corners = corners.reshape(-1, 3)
    arrays.name = obj.name
    meshdata.validate(arrays)  # NaN on a vertex a face uses is an error; on a loose one it is ignored
    if not np.isfinite(uv).all():
        raise MeshError(f"The UV map '{name}' of '{obj.name}' holds NaN or infinite values")
    return BakeInput(obj.name, arrays.positions, arrays.corner_vert[corners], uv[corners])


def output_paths(folder, object_name: str, texture: str, image_format: str, channels, frame=None) -> dict:
    """File per channel: ``<folder>/<object>_<texture>_<channel>[_<frame>]<ext>``."""
    suffix = FORMATS[image_format][0]
    stem = f"{bpy.path.clean_name(object_name)}_{texture.lower()}"
    frame_part = "" if frame is None else f"_{frame:04d}"
    return {channel: Path(folder) / f"{stem}_{channel.lower()}{frame_part}{suffix}" for channel in channels}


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
        if channel == "COLOR":
            written[channel] = images.write_image(path, image[:, :, :3], kind="color", bits=bits)
        elif channel == "SPECULAR":
            written[channel] = images.write_image(path, image[:, :, 3:4], kind="data", bits=bits)
        else:
            written[channel] = images.write_image(path, image[:, :, 4:5], kind="data", bits=bits)
    return written


def bake_frames(source: BakeInput, texture: str, params, resolution, supersample, margin, times, folder,
                image_format, channels, progress=None, seed=None, threads=None, name=None, scale_mode="OBJECT"):
    """Bake ``source`` at each time in ``times`` (a list of (frame or None, t)) and write the files, named
    after ``name`` (default: the object). ``scale_mode``: see :data:`bake.SCALE_MODES`.

    ``returns [(frame, {channel: path})]``. ``progress(fraction)`` may return False to cancel. Every file's
    place is checked before the first is written (a name taken by a folder stops the bake before it
    starts, not halfway through a sequence).
    """
    planned = [output_paths(folder, name or source.name, texture, image_format, channels, frame)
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
                                     progress=chunk_progress, scale_mode=scale_mode)
        results.append((frame, write_channels(image, planned[index], image_format)))
    return results


def wire_material(obj, files: dict, uv_layer: str, extension: str = "REPEAT", every_material: bool = False):
    """Load the written files as Blender images with the right colour space and wire them into the
    object's Principled BSDF (Base Color, Specular, Alpha) through the UV map ``uv_layer``: its active
    material's, or with ``every_material`` every one's (emission too: the batch's previews show the new
    texture on the whole object). ``returns (material, {channel: image})``, the active one."""
    chosen, targets = materials.target_materials(obj, every_material)
    loaded = {}
    for channel, path in files.items():
        image = bpy.data.images.load(str(path), check_existing=True)
        image.reload()
        image.colorspace_settings.name = "sRGB" if channel == "COLOR" else "Non-Color"
        loaded[channel] = image
    for material in targets:
        _wire_one(obj, material, loaded, uv_layer, extension, every_material)
    return chosen, loaded


def _wire_one(obj, material, images: dict, uv_layer: str, extension: str, emission: bool) -> None:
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
        tree.links.new(node.outputs["Color"], bsdf.inputs[sockets[channel]])
        if emission and channel == "COLOR":
            materials.show_in_emission(bsdf, node)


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
