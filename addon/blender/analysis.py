# SPDX-License-Identifier: GPL-3.0-or-later
"""Analysing an object's UV map and the mappings Textury could give it (``textury.analyze``)."""

from dataclasses import dataclass

import numpy as np

from ..core import meshdata
from ..core.errors import MeshError
from ..core.uv import auto, developability, distortion, mapping
from . import mesh_io

DEFAULT_COLOUR_ATTRIBUTE = "Textury Distortion"


@dataclass
class Analysis:
    """What the panel and the report show: ``lines`` of text; ``measured`` the UV map's per-face metrics
    (None when the mesh has no UV map); ``recommendation`` AUTO's choice (None when candidates were not
    tried or none qualified)."""

    object_name: str
    layer: str
    lines: list
    measured: distortion.Distortion | None
    recommendation: str | None


def read(obj, uv_layer: str = ""):
    """Main thread: ``returns (arrays, layer name or '', corner UVs or None, seams)`` of a mesh object."""
    if obj is None or obj.type != "MESH":
        raise MeshError("Analyse needs a mesh object; make one active")
    mesh = obj.data
    arrays = mesh_io.read_mesh(mesh, normals=True, edges=True)
    arrays.name = obj.name
    if not arrays.n_faces:
        raise MeshError(f"'{obj.name}' has no faces to analyse")
    meshdata.validate(arrays)
    layer = uv_layer or (mesh.uv_layers.active.name if mesh.uv_layers.active else "")
    if uv_layer and uv_layer not in mesh.uv_layers:
        raise MeshError(f"'{obj.name}' has no UV map '{uv_layer}'")
    uv = mesh_io.read_uv(mesh, layer) if layer else None
    return arrays, layer, uv, mesh_io.read_seams(mesh)


def analyse(arrays, layer, uv, seams, candidates: bool = True, budget: float = auto.DEFAULT_BUDGET,
            progress=None) -> Analysis:
    """Any thread: developability, the UV map's distortion and (with ``candidates``) every mapping AUTO
    would try. ``returns`` :class:`Analysis`."""
    mesh_edges = arrays.mesh_edges()
    surface = developability.analyse(arrays.positions, arrays.corner_vert, arrays.face_start, seams,
                                     mesh_edges=mesh_edges)
    lines = [f"Surface: {surface.describe()}"]
    measured = None
    if uv is not None:
        if not np.isfinite(uv).all():
            lines.append(f"UV map '{layer}': has NaN or infinite coordinates")
        else:
            cancel = None if progress is None else (lambda: progress(0.0) is False)
            measured = distortion.measure(arrays.positions, arrays.corner_vert, arrays.face_start, uv,
                                          cancel=cancel, mesh_edges=mesh_edges, triangles=arrays.triangles())
            ratio = auto.seam_ratio(arrays, uv, measured, mesh_edges)
            lines.append(f"UV map '{layer}': {measured.summary().describe()}; seams {ratio:.2f}")
    else:
        lines.append("No UV map yet")
    recommendation = None
    if candidates:
        found, _ = auto.evaluate(arrays, mapping.MappingOptions(), seams, budget, progress, surface=surface,
                                 count_overlaps=True)
        lines += [f"  {candidate.line()}" for candidate in found]
        chosen = auto.best(found)
        if chosen is not None:
            recommendation = chosen.mapping
            lines.append(f"Auto would choose {chosen.name} (score {chosen.score:.3f})")
        else:
            lines.append("Auto finds no mapping without flipped faces")
    return Analysis(arrays.name, layer, lines, measured, recommendation)


def write_colours(obj, measured: distortion.Distortion, metric: str, name: str = DEFAULT_COLOUR_ATTRIBUTE) -> str:
    """Main thread: the per-face distortion colours into the face colour attribute ``name`` (created when
    missing, and made the active colour so the viewport's Attribute colour shows it). ``returns`` its name."""
    mesh = obj.data
    mesh_io.check_layer_name(mesh, name, "FLOAT_COLOR", "FACE")
    colours = distortion.face_colours(measured, metric)
    attribute = mesh.attributes.get(name) or mesh.attributes.new(name, "FLOAT_COLOR", "FACE")
    attribute.data.foreach_set("color", np.ascontiguousarray(colours.reshape(-1)))
    mesh.attributes.active_color_name = attribute.name
    mesh.update()
    return name

