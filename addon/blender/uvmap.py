# SPDX-License-Identifier: GPL-3.0-or-later
"""Mapping whole Blender objects: the one function the operator and the batch pipeline both call."""

from dataclasses import dataclass

import bpy

from ..core.errors import MeshError
from ..core.uv import auto, distortion, mapping
from . import mesh_io

DEFAULT_LAYER = "UVMap"


def mesh_objects(objects):
    """The mesh objects among ``objects`` and the names of the others: ``returns (meshes, skipped)``."""
    meshes = [obj for obj in objects if obj.type == "MESH"]
    skipped = [obj.name for obj in objects if obj.type != "MESH"]
    return meshes, skipped


def unique_mesh_objects(objects) -> list:
    """One object per distinct mesh among ``objects`` (linked duplicates are processed once); a clear
    error when there is no mesh at all."""
    meshes, _ = mesh_objects(objects)
    if not meshes:
        raise MeshError("Select a mesh object: there is no mesh among the selected objects")
    unique, seen = [], set()
    for obj in meshes:
        if obj.data.name not in seen:
            seen.add(obj.data.name)
            unique.append(obj)
    return unique


def layer_name(mesh, requested: str) -> str:
    """The UV layer to write: the requested name, else the active layer, else 'UVMap'."""
    if requested:
        return requested
    active = mesh.uv_layers.active
    return active.name if active is not None else DEFAULT_LAYER


@dataclass
class MappingJob:
    """One mesh to map, read on the main thread: everything the computation needs, no Blender data."""

    object_name: str
    mesh_name: str
    layer: str
    arrays: object
    face_mask: object
    current: object
    seams: object


def plan_mapping(objects, options: mapping.MappingOptions, uv_layer: str = "", selected_only: bool = False):
    """Read every distinct mesh among ``objects`` (Object Mode data): ``returns [MappingJob]``."""
    needs_normals = options.auto or options.mapping in ("CUBE", "CYLINDRICAL")
    unwraps = options.auto or options.mapping in ("UNFOLD", "ATLAS")  # these need edges and seams
    jobs = []
    for obj in unique_mesh_objects(objects):
        mesh = obj.data
        name = layer_name(mesh, uv_layer)
        mesh_io.check_layer_name(mesh, name, "FLOAT2")
        arrays = mesh_io.read_mesh(mesh, normals=needs_normals, edges=unwraps)
        arrays.name = obj.name
        face_mask = current = None
        if selected_only:
            face_mask = mesh_io.selected_faces(mesh)
            current = mesh_io.read_uv(mesh, name)
        seams = mesh_io.read_seams(mesh) if unwraps and options.respect_seams else None
        jobs.append(MappingJob(obj.name, mesh.name, name, arrays, face_mask, current, seams))
    return jobs


@dataclass(frozen=True)
class Compute:
    """How to compute a mapping: the options, AUTO's time budget (seconds per mesh) and the resolution its
    overlap check judges at (see :mod:`addon.core.uv.auto`)."""

    options: mapping.MappingOptions
    budget: float = auto.DEFAULT_BUDGET
    resolution: int = distortion.OVERLAP_RESOLUTION


def compute_mapping(jobs, settings: Compute, progress=None):
    """The UVs of every job, touching no Blender data (safe on a worker thread): ``returns [(uv, report)]``.

    ``progress(fraction)`` may return False to cancel (:class:`InterruptedError`).
    """
    options = settings.options
    results = []
    for index, job in enumerate(jobs):
        def job_progress(fraction, index=index):
            return True if progress is None else progress((index + fraction) / len(jobs))
        if options.auto:
            results.append(_auto(job.arrays, options, job.face_mask, job.current, job.seams, settings.budget,
                                 job_progress, settings.resolution))
        else:
            results.append(mapping.map_mesh(job.arrays, options, job.face_mask, job.current, job.seams,
                                            job_progress))
    return results


def write_mapping(jobs, results):
    """Write the computed UVs (main thread): ``returns [(object name, layer name, MappingReport)]``."""
    meshes = [bpy.data.meshes.get(job.mesh_name) for job in jobs]
    for job, mesh in zip(jobs, meshes, strict=True):  # all there, or nothing is written
        if mesh is None:
            raise MeshError(f"The mesh of '{job.object_name}' is gone; nothing was written")
    for job, mesh, (uv, _) in zip(jobs, meshes, results, strict=True):
        mesh_io.write_uv(mesh, job.layer, uv)
    return [(job.object_name, job.layer, report) for job, (_, report) in zip(jobs, results, strict=True)]


def map_objects(objects, options: mapping.MappingOptions, uv_layer: str = "", selected_only: bool = False,
                budget: float = auto.DEFAULT_BUDGET, progress=None, resolution: int = distortion.OVERLAP_RESOLUTION):
    """Compute and write the mapping for every mesh among ``objects`` (Object Mode data).

    Everything is computed first and written only when every mesh succeeded, so a bad mesh changes
    nothing. A mesh shared by several objects is mapped once. With ``selected_only`` only the faces
    selected in Edit Mode change. ``options.auto``: AUTO (see :mod:`addon.core.uv.auto`) within ``budget``
    seconds per mesh; its reason joins the report's notes. ``returns [(object name, layer name,
    MappingReport)]``; raises :class:`~addon.core.errors.TexturyError` with a message for people.
    """
    jobs = plan_mapping(objects, options, uv_layer, selected_only)
    return write_mapping(jobs, compute_mapping(jobs, Compute(options, budget, resolution), progress))


def _auto(arrays, options, face_mask, current, seams, budget, progress, resolution):
    """AUTO on the mesh, or on Edit Mode's selected faces alone (the other corners keep ``current``)."""
    target, corner_index = arrays, None
    if face_mask is not None and not face_mask.all():
        if not face_mask.any():
            return current, mapping.MappingReport(notes=["no faces selected"])
        target, corner_index = mapping.select_faces(arrays, face_mask)
    choice = auto.choose(target, options, seams, budget, progress, resolution=resolution)
    report = choice.report
    report.notes.append(f"AUTO chose {choice.reason}")
    if corner_index is None:
        return choice.corner_uv, report
    current[corner_index] = choice.corner_uv
    return current, report


def solid_objects(objects, attribute: str):
    """Write solid-texture coordinates (x, y, z -> u, v, w over the bounding box) into a corner attribute.

    ``returns [(object name, corner count)]``; computed for all meshes before any is written.
    """
    planned = []
    for obj in unique_mesh_objects(objects):
        mesh = obj.data
        mesh_io.check_layer_name(mesh, attribute, "FLOAT_VECTOR")
        arrays = mesh_io.read_mesh(mesh)
        arrays.name = obj.name
        planned.append((obj, mesh, mapping.solid_corners(arrays)))
    for _, mesh, values in planned:
        mesh_io.write_corner_vectors(mesh, attribute, values)
    return [(obj.name, values.shape[0]) for obj, _, values in planned]
