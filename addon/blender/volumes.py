# SPDX-License-Identifier: GPL-3.0-or-later
"""Hypertextures in Blender: OpenVDB (the one adapter to it), signed distances from meshes, .vdb files and
the Volume object that renders them.

OpenVDB's Python module comes with Blender: in a full Blender it is on ``sys.path``; in the headless
``bpy`` module it lies in Blender's own ``<version>/python/lib/pythonX.Y/site-packages`` (which is not on
the path), and is loaded from there by file. Blender 4.2's ``bpy`` module ships none: then hypertextures
are unavailable and :func:`openvdb` says why.
"""

import importlib.util
import os
import re
import shutil
import sys
from pathlib import Path

import bpy
import numpy as np

from ..core.errors import DependencyError, MeshError
from ..core.io import files
from ..core.texture import hypertexture
from . import materials, mesh_io

_MODULE = {}


def openvdb():
    """OpenVDB's Python module, or :class:`DependencyError` saying that this Blender lacks it."""
    if "module" in _MODULE:
        return _MODULE["module"]
    try:
        import openvdb as module  # noqa: PLC0415  (a full Blender has it on the path)
    except ImportError:
        module = None
        version = f"python{sys.version_info.major}.{sys.version_info.minor}"
        folder = Path(bpy.utils.resource_path("LOCAL")) / "python" / "lib" / version / "site-packages"
        for candidate in sorted(folder.glob("openvdb*.so")) + sorted(folder.glob("openvdb*.pyd")):
            spec = importlib.util.spec_from_file_location("openvdb", candidate)
            module = importlib.util.module_from_spec(spec)
            spec.loader.exec_module(module)
            break
    if module is None:
        raise DependencyError(f"Hypertextures need OpenVDB's Python module, and Blender {bpy.app.version_string} "
                              "does not ship one here (Blender 4.2's bpy module has none; Blender 5.x has it)")
    _MODULE["module"] = module
    return module


def available() -> str | None:
    """None when hypertextures can be baked here, else the reason they cannot."""
    try:
        openvdb()
    except DependencyError as error:
        return str(error)
    return None


def _transform(vdb, origin, voxel):
    matrix = [[voxel, 0, 0, 0], [0, voxel, 0, 0], [0, 0, voxel, 0], [*map(float, origin), 1.0]]
    return vdb.createLinearTransform(matrix)


def read_triangles(obj):
    """The mesh's object-space positions ``(n, 3) float32`` and triangles ``(m, 3) int32``."""
    if obj.type != "MESH":
        raise MeshError(f"'{obj.name}' is not a mesh; hypertextures grow on meshes")
    mesh = obj.data
    if len(mesh.polygons) == 0:
        raise MeshError(f"A hypertexture needs a mesh with faces; '{obj.name}' has none")
    arrays = mesh_io.read_mesh(mesh)
    if not np.isfinite(arrays.positions).all():
        raise MeshError(f"'{obj.name}' has vertices with NaN or infinite coordinates")
    return np.ascontiguousarray(arrays.positions, dtype=np.float32), arrays.corner_vert[mesh_io.loop_triangles(mesh)]


def signed_distance(positions, triangles, origin, shape, voxel, outside):
    """OpenVDB's mesh-to-level-set over the grid ``shape`` whose first voxel's centre is ``origin``: the
    distance to the mesh in object units, negative inside, exact within ``outside`` of the surface (and
    three voxels inside); further out it is the band's edge. ``returns (nx, ny, nz) float32``."""
    vdb = openvdb()
    band = int(np.ceil(outside / voxel)) + 2
    grid = vdb.FloatGrid.createLevelSetFromPolygons(np.asarray(positions, dtype=np.float32),
                                                    triangles=np.asarray(triangles, dtype=np.int32),
                                                    transform=_transform(vdb, origin, voxel),
                                                    exBandWidth=float(band), inBandWidth=3.0)
    dense = np.empty(shape, dtype=np.float32)
    grid.copyToArray(dense, ijk=(0, 0, 0))
    return dense


def write_vdb(path: Path, origin, voxel, density, temperature=None) -> Path:
    """``density`` (and ``temperature``) as fog-volume grids named 'density' and 'temperature' in
    ``path``, with the grid's voxel size and origin, written atomically."""
    vdb = openvdb()
    grids = []
    for name, values in (("density", density), ("temperature", temperature)):
        if values is None:
            continue
        grid = vdb.FloatGrid()
        grid.copyFromArray(np.ascontiguousarray(values, dtype=np.float32), ijk=(0, 0, 0), tolerance=1e-6)
        grid.transform = _transform(vdb, origin, voxel)
        grid.gridClass = vdb.GridClass.FOG_VOLUME
        grid.name = name
        grids.append(grid)
    with files.atomic_write(path) as temporary:
        vdb.write(str(temporary), grids=grids)
    return Path(path)


def read_vdb(path: Path, name: str):
    """A grid of a .vdb file: ``returns (values (nx, ny, nz) float32 from index (0, 0, 0) to its active
    bounding box's far corner, the grid)``."""
    vdb = openvdb()
    grid = vdb.read(str(path), name)
    (_, _, _), (i, j, k) = grid.evalActiveVoxelBoundingBox()
    values = np.zeros((i + 1, j + 1, k + 1), dtype=np.float32)
    grid.copyToArray(values, ijk=(0, 0, 0))
    return values, grid


def bake(obj, name: str, params, voxel: float, times, folder: Path, progress=None, threads=None, prepared=None,
         stem=None):
    """Bake the hypertexture ``name`` round ``obj``: ``returns [(frame or None, path)]``. ``times`` is a
    list of (frame or None, t); ``prepared`` the mesh read on the main thread (:func:`read_triangles`);
    files are named ``<stem>[_<frame>].vdb``, by default ``<object>_<hypertexture>``."""
    spec = hypertexture.hypertexture_spec(name)
    values = spec.resolve(params)
    positions, triangles = prepared if prepared is not None else read_triangles(obj)
    shell = float(values[spec.shell])
    origin, shape = hypertexture.grid_shape(positions.min(axis=0), positions.max(axis=0), voxel, shell + 2 * voxel)
    hypertexture.check_grid(shape, spec.hot, threads=threads)
    stem = stem or f"{files.safe_name(obj.name)}_{name.lower()}"
    planned = [(frame, Path(folder) / (f"{stem}.vdb" if frame is None else f"{stem}_{frame:04d}.vdb"))
               for frame, _ in times]
    files.check_targets([path for _, path in planned])
    distance = signed_distance(positions, triangles, origin, shape, voxel, shell + voxel)
    written = []
    for index, ((frame, path), (_, t)) in enumerate(zip(planned, times, strict=True)):
        def slab_progress(done, total, index=index):
            return True if progress is None else progress((index + done / total) / len(times))

        density, temperature = hypertexture.densities(spec, distance, origin, voxel, values, t,
                                                      progress=slab_progress, threads=threads)
        written.append((frame, write_vdb(path, origin, voxel, density, temperature)))
    return written


VOLUME_SUFFIX = "Hypertexture"
# The files Blender has been shown this session (resolved paths): it keeps the grids it has read from a
# path until the .blend is reopened, so a file rewritten by a re-bake must reach it under another name.
_SHOWN: set = set()


def fresh_paths(written):
    """The paths a Volume should read ``written`` [(frame or None, path)] through so that Blender reads
    the files as they are now: the files themselves the first time, else hidden links beside them
    (``.<name>.v<n>[_<frame>].vdb``, the same file under a name Blender has not read; a copy where the
    file system has no hard links). Links no volume reads any more are removed. ``returns`` the list."""
    if not any(Path(path).resolve() in _SHOWN for _, path in written):
        _SHOWN.update(Path(path).resolve() for _, path in written)
        return written
    folder = Path(written[0][1]).parent
    base = _base_name(*written[0])
    pattern = re.compile(rf"^\.{re.escape(base)}\.v(\d+)(_\d{{4}})?\.vdb$")
    in_use = {match.group(1) for volume in bpy.data.volumes
              if (match := pattern.match(Path(bpy.path.abspath(volume.filepath)).name))}
    versions = [match.group(1) for old in folder.iterdir() if (match := pattern.match(old.name))]
    for old in folder.iterdir():
        match = pattern.match(old.name)
        if match and match.group(1) not in in_use:
            old.unlink(missing_ok=True)
    version = max([int(v) for v in versions] + [0]) + 1
    aliased = []
    for frame, path in written:
        alias = folder / (f".{base}.v{version}.vdb" if frame is None else f".{base}.v{version}_{frame:04d}.vdb")
        try:
            os.link(path, alias)
        except OSError:
            shutil.copy2(path, alias)
        _SHOWN.add(alias.resolve())
        aliased.append((frame, alias))
    return aliased


def _base_name(frame, path) -> str:
    stem = Path(path).stem
    return stem if frame is None else stem[:-5]  # without "_0001"



# Optical depth across the shell where the density is 1: the shell reads as a soft layer (fur, moss)
# over the surface seen head on, and thickens at the silhouette, where rays cross it at a grazing angle;
# Blender's Density counts per unit of distance.
SHELL_OPACITY = 20.0
# Blackbody intensity where the temperature grid is 1 (fire glows at 1800 K, brighter where it is hotter).
FIRE_BRIGHTNESS = 10.0


def add_volume(obj, name: str, written, values: dict):
    """A Volume object beside ``obj`` loading the baked .vdb (a sequence when there are frames), with a
    Principled Volume material (density from the 'density' grid, scaled so that the shell's depth, from
    the hypertexture's resolved ``values``, holds :data:`SHELL_OPACITY`; emission from 'temperature' for
    fire); a second bake replaces the first one's object instead of adding another. ``returns`` the
    object."""
    spec = hypertexture.hypertexture_spec(name)
    label, hot, shell = spec.label, spec.hot, float(values[spec.shell])
    object_name = f"{obj.name} {label} {VOLUME_SUFFIX}"
    volume_object = bpy.data.objects.get(object_name)
    written = fresh_paths(written)
    first_frame, first_path = written[0]
    data = bpy.data.volumes.new(object_name)
    data.filepath = str(first_path)
    if first_frame is not None:
        data.is_sequence = True
        data.frame_start = first_frame
        data.frame_duration = len(written)
    if volume_object is None or volume_object.type != "VOLUME":
        volume_object = bpy.data.objects.new(object_name, data)
        for collection in obj.users_collection:
            collection.objects.link(volume_object)
    else:
        old = volume_object.data
        volume_object.data = data
        if old.users == 0:
            bpy.data.volumes.remove(old)
    volume_object.matrix_world = obj.matrix_world.copy()
    data.materials.append(_volume_material(object_name, hot, SHELL_OPACITY / max(shell, 1e-9),
                                           COLOURS.get(name, (0.75, 0.7, 0.6))))
    return volume_object


# The volume's scattering colour per hypertexture.
COLOURS = {"SOFT_SHELL": (0.8, 0.8, 0.85), "FUR": (0.45, 0.3, 0.18), "MOSS": (0.2, 0.45, 0.1),
           "FIRE": (0.8, 0.35, 0.1)}


def _volume_material(name: str, hot: bool, scale: float, colour):
    material = materials.node_material(name)
    tree = material.node_tree
    density = tree.nodes.new("ShaderNodeAttribute")
    density.attribute_name = "density"
    volume = tree.nodes.new("ShaderNodeVolumePrincipled")
    output = tree.nodes.new("ShaderNodeOutputMaterial")
    thicker = tree.nodes.new("ShaderNodeMath")
    thicker.operation = "MULTIPLY"
    thicker.inputs[1].default_value = scale
    tree.links.new(density.outputs["Fac"], thicker.inputs[0])
    tree.links.new(thicker.outputs["Value"], volume.inputs["Density"])
    volume.inputs["Color"].default_value = (*colour, 1.0)
    if hot:
        temperature = tree.nodes.new("ShaderNodeAttribute")
        temperature.attribute_name = "temperature"
        brighter = tree.nodes.new("ShaderNodeMath")
        brighter.operation = "MULTIPLY"
        brighter.inputs[1].default_value = FIRE_BRIGHTNESS
        tree.links.new(temperature.outputs["Fac"], brighter.inputs[0])
        tree.links.new(brighter.outputs["Value"], volume.inputs["Blackbody Intensity"])
        volume.inputs["Temperature"].default_value = 1800.0
    tree.links.new(volume.outputs["Volume"], output.inputs["Volume"])
    return material
